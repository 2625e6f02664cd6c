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
// - And, where two facets through a sharp segment make a dihedral angle theta below 90 degrees
//   (a fold), the part of the dihedral wedge between them that lies within 0.75 |p q| / sin theta
//   of a subsegment's midpoint: out to where the wedge is 0.75 |p q| thick, as thin as the
//   subsegment's own ball. A tetrahedron across such a wedge has corners on both facets and a
//   radius-edge ratio of about its size over the wedge's thickness there; making it good would
//   take vertices at the wedge's thickness all over both facets, a size the local feature size
//   (of features that do not meet) does not ask for (bm2_ec_lever-A.stp: a cylinder tangent to a
//   plane, tessellated 0.78 degrees apart). At right angles this is the ball above.
// A tetrahedron lies in the collar region when its circumcentre does, or when the segment from
// its centroid to its circumcentre crosses an input facet and the point where it first crosses
// one does (CollarTetrahedra). A circumcentre beyond a facet is dealt with at that point: the
// refinement splits the subfacet there (Shewchuk's rule), or leaves the tetrahedron when the
// point is in the region. A flat tetrahedron across a fold (two facets a small angle apart
// along a segment) lies by the segment with its circumcentre far out beyond a facet.
#pragma once

#include "collarmesh/plc.hpp"

#include <array>
#include <cstdint>
#include <memory>
#include <vector>

namespace collarmesh {

/// Two facets through a segment at a dihedral angle below the bound: the unit directions of
/// their half-planes, perpendicular to the segment, and the sine of the angle between them.
struct Fold {
  Point3 side_a, side_b;
  double sin_angle = 1;
};

struct SmallAngles {
  double below_deg = 90;
  std::vector<char> segment;            ///< per input segment: sharp
  std::vector<std::vector<Fold>> folds; ///< per input segment: its dihedral angles below the bound
  std::vector<char> point;              ///< per input point: sharp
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

/// Whether tetrahedra lie in the collar region (the file's comment says when): the region and
/// the input's facets, searched along the segment from a tetrahedron's centroid to its
/// circumcentre (a CGAL AABB tree of the facet triangles, built at the first query that needs
/// it). `facet_triangles[f]` triangulates facet f on PLC points, as for small_angles.
class CollarTetrahedra {
public:
  CollarTetrahedra(const CollarRegion& region, const Plc& plc,
                   const std::vector<std::vector<std::array<PointId, 3>>>& facet_triangles);
  ~CollarTetrahedra();
  CollarTetrahedra(CollarTetrahedra&&) noexcept;

  bool contains(const Point3& centroid, const Point3& circumcentre) const;

private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

} // namespace collarmesh
