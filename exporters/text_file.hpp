// Exporters: what the text writers share: the output file (output_files.hpp), the names of
// regions and facet markers in FEM formats, and the element face of a triangle.
#pragma once

#include "output_files.hpp"

#include "collarmesh/tet_mesh.hpp"

#include <array>
#include <cstdint>
#include <cstdio>
#include <map>
#include <string>
#include <vector>

namespace collarmesh::exporters {

/// The name of region `region` in a FEM file: "Region<id>".
std::string region_name(std::int32_t region);
/// The name of facet marker `marker`: the mesh's (its B-rep face, "Face8"), else "Marker<m>".
std::string marker_name(const TetMesh& mesh, std::int32_t marker);

/// The tetrahedra of each region, and the triangles of each facet marker (0 where the mesh has
/// none), in sorted order of region and marker: the blocks of the FEM formats.
using Groups = std::map<std::int32_t, std::vector<std::size_t>>;
Groups tets_by_region(const TetMesh& mesh);
Groups triangles_by_marker(const TetMesh& mesh);

/// For each of mesh.triangles, a tetrahedron of the mesh that has it as a face and which corner
/// of that tetrahedron is off it ({tet, corner}); {-1, -1} for a triangle no tetrahedron has.
std::vector<std::array<std::int64_t, 2>> triangle_tets(const TetMesh& mesh);

} // namespace collarmesh::exporters
