// collarmesh engine, collar stage (`engine/collar`): the arcs of the seed's sections 4.2 and
// 4.3, built on the groomer's output, that cut every facet into the collar (along its boundary)
// and the free area the refinement splits.
//
// Per facet F and per side of each input segment s that F lies on (one side for a boundary
// segment, two for a segment inside F), with s's groomed points x_0 = a, x_1, ..., x_k = b:
// - a cap arc on every non-end subsegment (x_i, x_{i+1}), 1 <= i <= k - 2: the arc of its
//   diametral circle in F between its two alpha-cap points on that side (Definition 4.4);
// - a join arc at every x_i between two non-end subsegments: the circle of the alpha-join sphere
//   of (x_{i-1}, x_i), (x_i, x_{i+1}) (Definition 4.5), from the cap point of the first to the cap
//   point of the second, over x_i;
// - a gate arc at x_1 (and x_{k-1}), the point between an end and a non-end subsegment: the
//   circle of the gate sphere (centre x_1, radius |x_1 x_2| sin(alpha/2), Definition 4.8), from
//   the cap point of (x_1, x_2) to the circle of radius |a x_1| = d(a) around a;
// - point arcs around each input point p of F's boundary: the circle of radius d(p) around p in
//   F, between the gate arcs' ends, inside F, cut into arcs of at most 2 pi / 3 (item 4); around
//   an input point inside F whose segments all leave F, the whole circle in three arcs (item 5).
// The seed's items 1 and 2 say "end segment" where the construction needs the non-end ones:
// Claim 4.6 bounds the ratio of the two segments by beta, which only item (iii) of Theorem 4.2
// (the balance of non-end subsegments) provides, and gate arcs (item 3) already close the collar
// next to the end subsegments. engine/collar/README.md says more.
//
// The arcs' end points (cap points, gate ends, cuts of point arcs) are added to P' and to the
// Delaunay tetrahedralization as collar points of their facet.
#pragma once

#include "collarmesh/groom.hpp"
#include "collarmesh/parameters.hpp"

#include <array>
#include <cstdint>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

namespace collarmesh {

enum class ArcKind : std::uint8_t { cap, join, gate, point };
const char* to_string(ArcKind k);

/// A circular arc in a facet's plane: from `center + radius e1` through increasing angle
/// t in [0, sweep] to its other end, the point at angle t being center + radius (cos t e1 +
/// sin t e2).
struct CollarArc {
  ArcKind kind = ArcKind::cap;
  std::uint32_t facet = 0;
  std::int32_t segment = -1; ///< the input segment (cap, join, gate), or -1
  /// cap: the subsegment index i of (x_i, x_{i+1}); join and gate: the index i of x_i; point: -1
  std::int32_t index = -1;
  std::int32_t point = -1; ///< the input point (gate, point), or -1
  Point3 center, e1, e2;
  double radius = 0, sweep = 0;
  std::uint32_t from = 0, to = 0; ///< its end points, indices into CollaredPlc::points
  /// The arc's piece of the collar is the polygon: the arc from `from` to `to`, then `closing`,
  /// then back to `from` (cap: x_{i+1}, x_i; join: x_i; gate: the input point, x_1; point: the
  /// input point). It is star-shaped from `anchor` (cap: the subsegment's midpoint; join: x_i;
  /// gate: x_1; point: the input point).
  std::vector<Point3> closing;
  Point3 anchor;

  Point3 at(double t) const {
    return {center.x + radius * (std::cos(t) * e1.x + std::sin(t) * e2.x),
            center.y + radius * (std::cos(t) * e1.y + std::sin(t) * e2.y),
            center.z + radius * (std::cos(t) * e1.z + std::sin(t) * e2.z)};
  }
};

struct CollaredPlc {
  GroomedPlc groomed;         ///< P' with the collar points added to its tetrahedralization
  std::vector<Point3> points; ///< the collar points
  std::vector<std::uint32_t> point_facet;       ///< the facet of each
  std::vector<delaunay::VertexId> point_vertex; ///< its vertex in groomed.dt
  std::vector<CollarArc> arcs;
};

/// x moved away from the midpoint of pq, by as little as it takes, until it is strictly outside
/// the diametral ball of pq (CGAL's exact side_of_bounded_sphere). Cap points are constructed on
/// that sphere; rounded inside it, one would encroach its own subsegment, and a subsegment with
/// cap points on its sphere all around (a segment inside a facet, or in three facets) need not be
/// a Delaunay edge. Strictly outside, the diametral ball is empty and the subsegment is an edge.
Point3 off_diametral_ball(const Point3& x, const Point3& p, const Point3& q);

/// The polygon of arc a's piece of the collar (see CollarArc::closing), its arc sampled every
/// at most `step` radians.
std::vector<Point3> collar_piece(const CollarArc& a, double step = M_PI / 36);

/// Whether x, a point of the plane (normal `normal`) of arc a's facet, lies in a's piece of the
/// collar: its straight polygon, or the circular segment between its arc and the chord.
bool in_collar_piece(const CollarArc& a, const Point3& normal, const Point3& x);

/// Whether x, a point of facet f's plane, lies in f's collar: in the piece of one of its arcs
/// (the straight polygon of the piece, or the circular segment between its arc and the chord).
bool in_collar(const CollaredPlc& c, std::uint32_t facet, const Point3& x);

/// Thrown by collar() when P' and the collar points together pass the vertex guard; nothing is
/// inserted then.
class CollarLimitReached : public std::runtime_error {
public:
  CollarLimitReached(const std::string& what, std::size_t points)
      : std::runtime_error(what), points_(points) {}
  std::size_t points() const { return points_; } ///< points of P' and the collar together

private:
  std::size_t points_;
};

/// Builds the collar of every facet. `facet_triangles[f]` triangulates facet f on PLC points
/// (the importer's facet triangulation): it tells which side of a segment F lies on, and which
/// angles around an input point are inside F. When P' and the collar points would pass
/// `max_points`, throws CollarLimitReached before inserting any collar point.
CollaredPlc collar(GroomedPlc&& groomed,
                   const std::vector<std::vector<std::array<PointId, 3>>>& facet_triangles,
                   const Parameters& p,
                   std::size_t max_points = std::numeric_limits<std::size_t>::max());

} // namespace collarmesh
