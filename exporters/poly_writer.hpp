// Exporters: a PLC as a TetGen .poly file, so that any mesher can run on exactly our PLC.
#pragma once

#include "collarmesh/plc.hpp"

#include <string>

namespace collarmesh::exporters {

/// Writes `plc` as a TetGen .poly (nodes numbered from 0, facets with their polygons, hole points
/// and markers, segments that lie on no facet as two-corner polygons, volume holes, regions).
/// Coordinates are written with 17 significant digits, so reading the file back gives the same
/// numbers. Throws std::runtime_error naming the file if it cannot be written.
void write_poly(const Plc& plc, const std::string& path, const std::string& comment = "");

} // namespace collarmesh::exporters
