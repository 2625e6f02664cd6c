// collarmesh engine, groom stage (`engine/groom`): the well graded groomer of the seed's
// Theorem 4.2 (section 4.1).
//
// groom() takes the input PLC, builds the Delaunay tetrahedralization of its points, splits
// every input segment at lfs0(p) / gamma_p from each of its endpoints p, then plays the five
// moves of the seed's proof until none applies. Every new point is the exact parametric midpoint
// of a subsegment of one input segment (parameter (t_i + t_{i+1}) / 2, point a + t (b - a)), so
// that points of P' \ P lie on input segments up to the rounding of that one construction.
// Moves are detected locally: move 1 with the Delaunay edge test of the seed, completed by a
// search of the ball once moves 2-5 are unplayable (the edge test misses some on real inputs),
// moves 4 and 5 with a breadth-first search over Delaunay neighbours restricted to the open ball
// around the point.
// A work list re-checks what a split touched; the groomer stops only after a full pass of checks
// over all points finds no move.
#pragma once

#include "collarmesh/delaunay.hpp"
#include "collarmesh/parameters.hpp"
#include "collarmesh/plc.hpp"

#include <array>
#include <cstdint>
#include <vector>

namespace collarmesh {

/// One input segment after grooming: its points in order from Segment::a (t = 0) to
/// Segment::b (t = 1), t strictly increasing.
struct GroomedSegment {
  std::vector<double> t;                    ///< t[0] = 0 < t[1] < ... < t[k] = 1
  std::vector<Point3> points;               ///< points[i] = a + t[i] (b - a); ends exactly a, b
  std::vector<delaunay::VertexId> vertices; ///< the vertex of each point in `dt`
};

/// The output of Theorem 4.2: (P', S', F) and the Delaunay tetrahedralization of P'.
struct GroomedPlc {
  Plc plc;                              ///< the input, copied
  std::vector<GroomedSegment> segments; ///< one per plc.segments, same order
  /// d(p) per input point (Theorem 4.2 v): the length of the subsegments at p; 0 for an input
  /// point that ends no segment.
  std::vector<double> d;
  std::vector<double> lfs0;                     ///< lfs0 of each input point (0 if alone)
  std::vector<delaunay::VertexId> point_vertex; ///< vertex of each input point in `dt`
  /// Collinear group of each input segment: segments sharing an endpoint and exactly collinear
  /// (CGAL's exact predicate on input points), closed transitively, have the same group.
  std::vector<std::int32_t> collinear_group;
  delaunay::Delaunay dt; ///< Delaunay tetrahedralization of all of P'
};

struct GroomStats {
  std::vector<std::uint32_t> points_added; ///< per input segment (initial splits included)
  std::uint32_t initial_splits = 0;
  std::array<std::uint64_t, 6> moves{}; ///< moves[k]: times move k (1..5) was played
  std::uint64_t full_passes = 0;        ///< full check passes made after the work list emptied
  /// Moves 1 the seed's Delaunay edge test did not see once moves 2-5 were unplayable, found by
  /// the search of the whole ball (the seed argues there are none; the corpus has some).
  std::uint64_t move1_edge_test_misses = 0;
  std::uint64_t predicate_calls = 0; ///< of the tetrahedralization, whole run
  std::uint64_t visits = 0;          ///< of the tetrahedralization, whole run
  double seconds = 0;
};

/// Grooms `plc` (Theorem 4.2). Throws std::invalid_argument, with check_parameters' inequality
/// text, when `p` is inconsistent.
GroomedPlc groom(const Plc& plc, const Parameters& p, GroomStats* stats = nullptr);

} // namespace collarmesh
