// Exporters: second-order (10-node) tetrahedra from a linear mesh, for the FEM formats (.inp,
// .msh, .vtu). One midside node per edge, shared by the elements around it.
#pragma once

#include "collarmesh/tet_mesh.hpp"

#include <array>
#include <cstdint>
#include <functional>
#include <vector>

namespace collarmesh::exporters {

/// A mesh of 10-node tetrahedra and 6-node boundary triangles. `points` are the linear mesh's,
/// in its order, then the midside nodes. The node order is VTK's and Abaqus' (C3D10): corners
/// 0-3, then the edges (0,1), (1,2), (2,0), (0,3), (1,3), (2,3); a triangle's corners, then
/// (0,1), (1,2), (2,0).
struct QuadraticMesh {
  std::vector<Point3> points;
  std::vector<std::array<std::uint32_t, 10>> tets;
  std::vector<std::array<std::uint32_t, 6>> triangles;
  /// Boundary midside nodes placed off their edges' midpoints (BoundaryMidside), and those put
  /// back on the midpoint because an element around them would fold.
  std::vector<std::uint32_t> moved;
  std::size_t moved_back = 0;
};

/// Where the midside node of a boundary edge (a, b) goes: `marker` and `other` are the facet
/// markers of the boundary triangles on its two sides (equal inside one facet). Answers the
/// node's position; a caller with the true surface (the B-rep of a CAD part) moves it onto it.
using BoundaryMidside = std::function<Point3(std::int32_t marker, std::int32_t other,
                                             const Point3& a, const Point3& b)>;

/// The 10-node tetrahedra of `mesh`, each midside node at the midpoint of its edge (exact for
/// planar facets), but for the edges of the listed boundary triangles when `on_boundary` is
/// given: there it says where the node goes, unless an element around the node would then have
/// a Jacobian below a tenth of its straight one's at a corner or a Gauss point (then the
/// midpoint).
QuadraticMesh second_order(const TetMesh& mesh, const BoundaryMidside& on_boundary = {});

/// The edges of a tetrahedron in QuadraticMesh's order, as pairs of corner positions.
inline constexpr std::array<std::array<int, 2>, 6> kTetEdges = {
    {{0, 1}, {1, 2}, {2, 0}, {0, 3}, {1, 3}, {2, 3}}};

} // namespace collarmesh::exporters
