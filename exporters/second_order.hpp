// Exporters: second-order (10-node) tetrahedra from a linear mesh, for the FEM formats (.inp,
// .msh, .vtu). One midside node per edge, shared by the elements around it.
#pragma once

#include "collarmesh/tet_mesh.hpp"

#include <array>
#include <cstdint>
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
};

/// The 10-node tetrahedra of `mesh`, each midside node at the midpoint of its edge (exact for
/// planar facets; on a curved B-rep face it lies on the chord, not on the surface: the
/// projection onto the face is not implemented yet).
QuadraticMesh second_order(const TetMesh& mesh);

/// The edges of a tetrahedron in QuadraticMesh's order, as pairs of corner positions.
inline constexpr std::array<std::array<int, 2>, 6> kTetEdges = {
    {{0, 1}, {1, 2}, {2, 0}, {0, 3}, {1, 3}, {2, 3}}};

} // namespace collarmesh::exporters
