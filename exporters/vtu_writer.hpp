// Export: VTK XML UnstructuredGrid (.vtu, ASCII) of points and cells with integer data, for
// ParaView. The stages' --dump files are written with it.
#pragma once

#include "collarmesh/geometry.hpp"

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

namespace collarmesh::exporters {

/// VTK cell types used here.
enum class VtkCell : std::uint8_t {
  line = 3,
  poly_line = 4,
  triangle = 5,
  tetra = 10,
  quadratic_triangle = 22,
  quadratic_tetra = 24
};

struct VtuGrid {
  std::vector<Point3> points;
  std::vector<std::pair<VtkCell, std::vector<std::size_t>>> cells; ///< type and point ids
  /// Named integer arrays, one value per point / per cell.
  std::vector<std::pair<std::string, std::vector<std::int64_t>>> point_data, cell_data;
  std::vector<std::pair<std::string, std::vector<double>>> cell_reals; ///< one value per cell
};

/// Writes `grid` to `path`; throws std::runtime_error when the file cannot be written, or
/// std::invalid_argument when an array's length or a point id does not fit.
void write_vtu(const VtuGrid& grid, const std::string& path);

} // namespace collarmesh::exporters
