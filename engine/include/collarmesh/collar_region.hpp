// collarmesh engine, verify stage (`engine/verify`), shared with the refinement: the small input
// angles and the collar region, where a mesh may keep tetrahedra above the radius-edge bound.
//
// The seed (section 4.3) promises poor tetrahedra "only in well-defined places": near input
// angles too small for Delaunay refinement to resolve. Both the refinement's adaptive rule
// (engine/refine/README.md) and `collarmesh verify` (c) use this one definition, so that what
// the refinement leaves is what the judge accepts, and a foreign mesh is judged by the same rule.
//
// - An input segment is *sharp* when an angle at it is below 90 degrees: the dihedral angle
//   between two facets through it (measured between the half-planes of the facets' triangles on
//   it), or, at one of its endpoints, its angle with another segment there. An input point is
//   sharp when two of its segments meet below 90 degrees. 90 degrees is the angle above which
//   Shewchuk's refinement needs no protection (his bound for radius-edge 2). "Below" means by
//   more than 1e-6 radians: rounded coordinates leave right angles a few ulps short.
// - The collar region is the union of the balls centred at the midpoint of each subsegment
//   (p, q) of a sharp segment, radius 0.75 |p q| (one and a half times the diametral ball: it
//   holds the subsegment's caps and most of their lenses), and of the balls centred at each sharp
//   input point p, radius 1.5 d(p), d(p) the length of the shortest subsegment at p. The factor
//   is measured (collar_region.cpp says how).
// A tetrahedron lies in the collar region when its circumcentre does.
#pragma once

#include "collarmesh/plc.hpp"

#include <array>
#include <cstdint>
#include <memory>
#include <vector>

namespace collarmesh {

struct SmallAngles {
  double below_deg = 90;
  std::vector<char> segment; ///< per input segment: sharp
  std::vector<char> point;   ///< per input point: sharp
  std::size_t sharp_segments = 0, sharp_points = 0;
};

/// The sharp segments and points of `plc`; `facet_triangles[f]` triangulates facet f on PLC
/// points (the importer's), which says on which side of a segment each facet lies.
SmallAngles small_angles(const Plc& plc,
                         const std::vector<std::vector<std::array<PointId, 3>>>& facet_triangles,
                         double below_deg = 90);

/// A union of balls, searched by radius class (a hash grid per power of two of the radius), so
/// that a query looks only at balls of its own scale around it.
class CollarRegion {
public:
  CollarRegion();
  ~CollarRegion();
  CollarRegion(CollarRegion&&) noexcept;
  CollarRegion& operator=(CollarRegion&&) noexcept;

  /// The region of a mesh whose vertices on input segment s are `segment_points[s]`, sorted
  /// along s from its point a to its point b, both ends included.
  static CollarRegion of(const Plc& plc, const SmallAngles& sharp,
                         const std::vector<std::vector<Point3>>& segment_points);

  /// After segment s (of the PLC `of` was given) has the vertices `points`, as in `of`: its balls
  /// and those of its two end points are replaced, the rest kept. The same region as `of` on
  /// the new points.
  void update_segment(std::uint32_t s, const std::vector<Point3>& points);
  /// After subsegment i of segment s was split at `points[i + 1]` (its halves are now i and
  /// i + 1 of `points`): the same as update_segment, in time independent of the segment's
  /// length.
  void split_subsegment(std::uint32_t s, std::size_t i, const std::vector<Point3>& points);

  /// A ball of its own (tests).
  void add_ball(const Point3& center, double radius);
  /// Whether x lies in one of the balls (closed).
  bool contains(const Point3& x) const;
  std::size_t balls() const;

private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

} // namespace collarmesh
