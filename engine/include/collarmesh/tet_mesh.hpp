// collarmesh public types: a tetrahedral mesh, as the refinement writes it and as `verify`
// reads it back, ours or another mesher's (TetGen .node/.ele, Medit .mesh).
#pragma once

#include "collarmesh/geometry.hpp"

#include <array>
#include <cstdint>
#include <map>
#include <string>
#include <vector>

namespace collarmesh {

struct TetMesh {
  std::string file;   ///< where it was read from, if it was
  std::string format; ///< "tetgen", "mesh", or empty for a mesh made in memory
  std::vector<Point3> points;
  std::vector<std::array<std::uint32_t, 4>> tets; ///< 0-based point indices
  std::vector<std::int32_t> tet_region;           ///< one per tet, or empty
  /// Boundary (and interface) triangles the file lists, with their markers; may be empty.
  std::vector<std::array<std::uint32_t, 3>> triangles;
  std::vector<std::int32_t> triangle_marker; ///< one per triangle, or empty
  /// The name of a facet marker where the input gives one: its B-rep face ("Face8"), for the
  /// node and surface sets of FEM formats.
  std::map<std::int32_t, std::string> marker_names;
};

} // namespace collarmesh
