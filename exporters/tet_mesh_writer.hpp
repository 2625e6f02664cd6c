// Exporters: a tetrahedral mesh as Medit .mesh, TetGen .node/.ele/.face, VTK .vtu, Gmsh .msh
// 4.1 and Abaqus/CalculiX .inp, the formats `collarmesh mesh -o` writes; `collarmesh verify`
// reads the first two back, FEM tools and meshio all of them.
#pragma once

#include "second_order.hpp"

#include "collarmesh/tet_mesh.hpp"

#include <string>

namespace collarmesh::exporters {

/// Medit .mesh (MeshVersionFormatted 2): Vertices, Tetrahedra (reference: region, 0 without),
/// Triangles (reference: marker, 0 without). 17 significant digits.
void write_medit_mesh(const TetMesh& mesh, const std::string& path);

/// TetGen .node, .ele (with the region as attribute when there is one) and .face (with markers)
/// beside `path`'s stem: "out.node" or "out" writes out.node, out.ele, out.face. Numbered from 0.
void write_tetgen_mesh(const TetMesh& mesh, const std::string& path);

/// VTK .vtu: the tetrahedra (10-node for order 2) with cell data `region` and `radius_edge`
/// (circumradius over shortest edge, as `verify` computes it, of the corners; -1 if flat), then
/// the listed boundary triangles (6-node for order 2) with cell data `facet_marker` (-1 on the
/// tetrahedra; their `region` is -1).
void write_vtu_mesh(const TetMesh& mesh, const std::string& path, int order = 1,
                    const BoundaryMidside& midside = {});

/// Gmsh .msh 4.1, ASCII: a volume entity and a physical group per region ("Region<id>"), a
/// surface entity and a physical group per facet marker (named by marker_name: "Face8");
/// tetrahedra numbered from 1 in the mesh's order, then the triangles. Order 2: 10-node
/// tetrahedra and 6-node triangles.
void write_gmsh_msh(const TetMesh& mesh, const std::string& path, int order = 1,
                    const BoundaryMidside& midside = {});

/// Abaqus / CalculiX .inp: *NODE (NSET NALL), *ELEMENT C3D4 (C3D10 for order 2) with an ELSET
/// per region ("Region<id>") and EALL, and per facet marker a node set named after it and an
/// element-face surface "<name>_S".
void write_abaqus_inp(const TetMesh& mesh, const std::string& path, int order = 1,
                      const BoundaryMidside& midside = {});

/// Throws std::invalid_argument, as write_tet_mesh would, when `path`'s type or `order` is not
/// one it writes: a caller checks before the work that makes the mesh.
void check_mesh_type(const std::string& path, int order = 1);

/// By the extension of `path`: .mesh, .node / .ele, .vtu, .msh, .inp. Order 2 is for .vtu, .msh
/// and .inp. Throws std::invalid_argument for any other type or order, std::runtime_error naming
/// the file when it cannot be written.
void write_tet_mesh(const TetMesh& mesh, const std::string& path, int order = 1,
                    const BoundaryMidside& midside = {});

} // namespace collarmesh::exporters
