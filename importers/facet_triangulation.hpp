// Import stage: the triangulation of each planar facet in its own plane (CGAL's constrained
// Delaunay triangulation), used by the validator, the angle measurement and the volume.
//
// The facet is projected onto the coordinate plane its normal is most aligned with, which
// needs no arithmetic, so CGAL's exact 2D predicates decide on the input's own numbers.
#pragma once

#include "collarmesh/plc.hpp"
#include "plc_builder.hpp"

#include <array>
#include <vector>

namespace collarmesh::importers {

struct FacetTriangulation {
  /// Triangles of the facet (holes and exterior removed), counter-clockwise seen from the side
  /// the facet's normal points to. No Steiner points: corners are PLC points.
  std::vector<std::array<PointId, 3>> triangles;
  bool ok = false; ///< false if the facet could not be triangulated (an issue says why)
};

/// Triangulates every facet; a facet whose boundaries cross or touch other than at shared
/// corners gets an Issue and an empty triangulation.
std::vector<FacetTriangulation> triangulate_facets(const Plc& plc, std::vector<Issue>& issues);

/// A point strictly inside the simple polygon `loop` (lying in a plane with normal `normal`),
/// for TetGen's facet hole points. Returns false if the loop encloses no area.
bool point_inside_loop(const std::vector<Point3>& loop, const Point3& normal, Point3& inside);

/// Triangulates a planar region with holes: `loops` (indices into `points`, any orientation)
/// are its outer boundary, the loop of largest area, and the boundaries of its holes, none
/// crossing another. `tris` index into `points`, counter-clockwise seen from where `normal`
/// points. No new points. False if the loops cross or a hole encloses no area.
bool triangulate_region(const std::vector<Point3>& points,
                        const std::vector<std::vector<std::size_t>>& loops, const Point3& normal,
                        std::vector<std::array<std::size_t, 3>>& tris);

/// Triangulates a simple polygon lying in the plane z = 0 (a face's (u, v) as x, y): `tris`
/// index into `loop` and turn as the loop does. No new points. False if it encloses no area or
/// cannot be triangulated.
bool triangulate_plane_loop(const std::vector<Point3>& loop,
                            std::vector<std::array<std::size_t, 3>>& tris);

/// Triangulates a closed polygon in space that need not be planar, with no new points: the
/// constrained Delaunay triangulation of its projection on its Newell plane when that is a
/// simple polygon, else CGAL's hole filling (triangles of least area); `tris` index into
/// `loop`. False if it cannot.
bool triangulate_polygon_3d(const std::vector<Point3>& loop,
                            std::vector<std::array<std::size_t, 3>>& tris);

/// Half the width of the slab, normal to `normal`, that holds the points: their distance from
/// the mid-plane of that slab.
double planarity_deviation(const std::vector<Point3>& pts, const Point3& normal);

/// Newell's normal of a polygon (not normalised: its length is twice the area).
Point3 newell_normal(const std::vector<Point3>& loop);

/// The normal of the thinner of two slabs that hold a polygon's corners: normal to Newell's
/// plane, or to the plane fitted to the corners by least squares; unit length, on the side of
/// Newell's normal (zero if that is zero). Newell's normal weighs the corners by the area they
/// span, so a polygon with a thin notch, planar but for 32-bit rounding, is tilted by the notch's
/// rounding (cgal/mpi.off, polygon 44: 5.5e-5 from Newell's plane, 3.5e-6 from the fitted one).
Point3 flattest_normal(const std::vector<Point3>& loop);

/// Sum over facets of (1/3) c.A, the divergence theorem with each facet oriented by its normal:
/// the enclosed volume when facets are oriented outward (surface meshes, CAD). Facets of a
/// B-rep face between two solids are left out: the result is the volume of the union.
double enclosed_volume(const Plc& plc, const std::vector<FacetTriangulation>& tri);
/// Total area of the facets.
double total_area(const Plc& plc, const std::vector<FacetTriangulation>& tri);

} // namespace collarmesh::importers
