// collarmesh engine, domain stage (`engine/domain`, DESIGN.md step 6): which tetrahedra of a
// conforming Delaunay tetrahedralization are the domain, and in which region.
//
// A face lies on facet f when each of its corners belongs to f (an input point of f, a vertex on
// a segment of f, a collar or facet vertex of f — the Delaunay layer's vertex kinds say which),
// its centroid is inside f (f's triangulation, in f's plane), and, when f is not convex, no edge
// of f's boundary enters it (a face across a notch of f has its corners and centroid on f).
// Tetrahedra are flood-filled across the faces on no facet, but not through a tetrahedron flat on
// a facet (four corners on it, centroid inside it); tetrahedra with four corners on one facet have
// no volume and are never kept. A component that reaches the convex hull through a face on no
// facet is outside (for PLCs that close a volume); a component holding a volume hole point is a
// hole; the others are regions: the attribute of the region seed inside, or, unseeded, numbered
// after the largest seed attribute. The mesh keeps every facet face that bounds a kept
// tetrahedron, with the facet's marker.
#pragma once

#include "collarmesh/delaunay.hpp"
#include "collarmesh/plc.hpp"
#include "collarmesh/tet_mesh.hpp"

#include <array>
#include <cstdint>
#include <vector>

namespace collarmesh {

struct DomainReport {
  std::size_t components = 0;    ///< of tetrahedra connected across faces on no facet
  std::size_t outside = 0;       ///< tetrahedra outside the volume, removed
  std::size_t in_holes = 0;      ///< tetrahedra in volume holes, removed
  std::size_t kept = 0;          ///< tetrahedra of the domain
  std::size_t regions = 0;       ///< regions among the kept tetrahedra
  std::size_t facet_faces = 0;   ///< faces found on facets
  std::size_t seeds_outside = 0; ///< region seeds in no tetrahedron or in a removed one
  /// Components no seed lies in, removed as holes because the input seeds every region
  /// (Plc::seeds_every_region; their tetrahedra count in `in_holes`). Not with a seed outside:
  /// then no component is taken for a void.
  std::size_t voids = 0;
  /// Tetrahedra whose four corners lie on one facet: flat but for the rounding of constructed
  /// points, between two triangulations of the same piece of facet; removed (the faces on either
  /// side cover the facet, and the rest stays Delaunay). Also those flat across a hole or notch
  /// of their facet: no volume either. The flood fill passes through the faces of both kinds
  /// that lie on no facet, as through any face.
  std::size_t flat_on_facet = 0;
};

/// How a cell lies on the facets (FacetMembership::flat_on_facet).
enum class FlatCell {
  none,  ///< not with its four corners on one facet
  wall,  ///< four corners on facet f and centroid inside f (mostly on f: the phases that split
         ///< flat cells on internal facets take these; the fill looks at each face)
  across ///< four corners on f and centroid outside f: flat across a hole or notch
};

/// Which facets the vertices and faces of a tetrahedralization of P' lie on: the rule above,
/// from the vertex kinds and the facets' triangulations. Shared by the domain and the
/// refinement, which must agree on what a facet face is.
class FacetMembership {
public:
  FacetMembership(const Plc& plc, const std::vector<std::vector<std::array<PointId, 3>>>& tri);
  /// The facets vertex v lies on (sorted): all facets of an input point or segment, the one
  /// facet of a collar or facet vertex, none for a free vertex.
  const std::vector<std::uint32_t>& facets_of(const delaunay::VertexInfo& v) const;
  /// The facet face (a, b, c) lies on, or -1.
  std::int32_t facet_of_face(const delaunay::Delaunay& dt, delaunay::VertexId a,
                             delaunay::VertexId b, delaunay::VertexId c) const;
  /// Whether the four corners of a cell lie on one facet, and if so whether its centroid is
  /// inside it; the facet in *facet when not FlatCell::none. Either way the cell has no volume
  /// but for rounding, and the domain keeps it out of the mesh (DomainReport::flat_on_facet).
  FlatCell flat_on_facet(const delaunay::Delaunay& dt, const delaunay::CellVertices& c,
                         std::uint32_t* facet = nullptr) const;
  /// Whether x, a point near facet f's plane, lies inside f (in one of its triangles).
  bool inside_facet(std::uint32_t f, const Point3& x) const;
  const std::vector<std::uint32_t>& segment_facets(std::uint32_t s) const {
    return segment_facets_[s];
  }
  const std::vector<std::uint32_t>& point_facets(PointId p) const { return point_facets_[p]; }

private:
  /// An edge of a facet's boundary (an edge of one triangle of its triangulation only), and the
  /// segment it is, or -1.
  struct BoundaryEdge {
    PointId p, q;
    std::int32_t segment;
  };
  bool boundary_enters(std::uint32_t f, const delaunay::Delaunay& dt,
                       const std::array<delaunay::VertexId, 3>& face) const;

  const Plc& plc_;
  const std::vector<std::vector<std::array<PointId, 3>>>& tri_;
  std::vector<std::vector<std::uint32_t>> point_facets_, segment_facets_, single_;
  /// Per facet: whether it is convex (every boundary corner's angle below pi: no face with its
  /// corners on the facet can leave it), the coordinate its plane drops to 2D, and its boundary.
  std::vector<char> convex_;
  std::vector<int> drop_;
  std::vector<std::vector<BoundaryEdge>> boundary_;
  std::vector<std::uint32_t> none_;
  /// Per facet of more than kGridAbove triangles: its triangles bucketed by their boxes in the
  /// facet's 2D coordinates (drop_), so that inside_facet tests those near x only. On
  /// bug32596_abc_0_13.step a loop over all of them was 21% of a conformity round (perf).
  struct TriangleGrid {
    double x0 = 0, y0 = 0, size = 0; // lower corner and bucket side
    int nx = 0, ny = 0;              // 0: no grid, test every triangle
    Point3 origin, normal;           // a point of the facet and its unit normal
    double slack = 0;                // what the facet's triangles stray from its plane, and more
    std::vector<std::uint32_t> first, items; // bucket b: items[first[b] .. first[b + 1])
  };
  static constexpr std::size_t kGridAbove = 16;
  std::vector<TriangleGrid> grid_;
  void build_grid(std::uint32_t f);
};

/// Tags every finite cell of `dt` with its region: 0 outside the domain or in a hole, k > 0 for
/// region `regions[k - 1]` (the region ids classify_domain gives). Answers the report; the
/// domain's mesh, which classify_domain would give on `dt` as it is now, in `*mesh` if given.
DomainReport tag_domain(delaunay::Delaunay& dt, const Plc& plc,
                        const std::vector<std::vector<std::array<PointId, 3>>>& facet_triangles,
                        std::vector<std::int32_t>& regions, TetMesh* mesh = nullptr);

/// The domain of `dt` (a Delaunay tetrahedralization of P' that conforms to `plc`'s facets).
/// `facet_triangles[f]` triangulates facet f on PLC points (the importer's).
TetMesh classify_domain(const delaunay::Delaunay& dt, const Plc& plc,
                        const std::vector<std::vector<std::array<PointId, 3>>>& facet_triangles,
                        DomainReport* report = nullptr);

} // namespace collarmesh
