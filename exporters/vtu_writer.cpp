// Export: the .vtu writer (see vtu_writer.hpp).
#include "vtu_writer.hpp"

#include "output_files.hpp"

#include <fmt/format.h>

#include <cstdio>
#include <stdexcept>

namespace collarmesh::exporters {

void write_vtu(const VtuGrid& g, const std::string& path) {
  for (const auto& [name, values] : g.point_data)
    if (values.size() != g.points.size())
      throw std::invalid_argument(fmt::format("vtu: point array {} has {} values for {} points",
                                              name, values.size(), g.points.size()));
  for (const auto& [name, values] : g.cell_data)
    if (values.size() != g.cells.size())
      throw std::invalid_argument(fmt::format("vtu: cell array {} has {} values for {} cells", name,
                                              values.size(), g.cells.size()));
  for (const auto& [name, values] : g.cell_reals)
    if (values.size() != g.cells.size())
      throw std::invalid_argument(fmt::format("vtu: cell array {} has {} values for {} cells", name,
                                              values.size(), g.cells.size()));
  for (const auto& c : g.cells)
    for (auto id : c.second)
      if (id >= g.points.size())
        throw std::invalid_argument(
            fmt::format("vtu: a cell uses point {} of {}", id, g.points.size()));
  TextFile out(path);
  std::FILE* f = out.get();
  fmt::print(f, "<?xml version=\"1.0\"?>\n<VTKFile type=\"UnstructuredGrid\" version=\"0.1\" "
                "byte_order=\"LittleEndian\">\n  <UnstructuredGrid>\n");
  fmt::print(f, "    <Piece NumberOfPoints=\"{}\" NumberOfCells=\"{}\">\n", g.points.size(),
             g.cells.size());
  auto arrays = [&](const char* tag,
                    const std::vector<std::pair<std::string, std::vector<std::int64_t>>>& data) {
    fmt::print(f, "      <{}{}>\n", tag,
               data.empty() ? std::string() : fmt::format(" Scalars=\"{}\"", data[0].first));
    for (const auto& [name, values] : data) {
      fmt::print(f, "        <DataArray type=\"Int64\" Name=\"{}\" format=\"ascii\">\n", name);
      for (auto v : values)
        fmt::print(f, "{}\n", v);
      fmt::print(f, "        </DataArray>\n");
    }
    fmt::print(f, "      </{}>\n", tag);
  };
  arrays("PointData", g.point_data);
  fmt::print(f, "      <CellData{}>\n",
             g.cell_data.empty() ? std::string()
                                 : fmt::format(" Scalars=\"{}\"", g.cell_data[0].first));
  for (const auto& [name, values] : g.cell_data) {
    fmt::print(f, "        <DataArray type=\"Int64\" Name=\"{}\" format=\"ascii\">\n", name);
    for (auto v : values)
      fmt::print(f, "{}\n", v);
    fmt::print(f, "        </DataArray>\n");
  }
  for (const auto& [name, values] : g.cell_reals) {
    fmt::print(f, "        <DataArray type=\"Float64\" Name=\"{}\" format=\"ascii\">\n", name);
    for (auto v : values)
      fmt::print(f, "{:.17g}\n", v);
    fmt::print(f, "        </DataArray>\n");
  }
  fmt::print(f, "      </CellData>\n");
  fmt::print(f, "      <Points>\n        <DataArray type=\"Float64\" NumberOfComponents=\"3\" "
                "format=\"ascii\">\n");
  for (const auto& p : g.points)
    fmt::print(f, "{:.17g} {:.17g} {:.17g}\n", p.x, p.y, p.z);
  fmt::print(f, "        </DataArray>\n      </Points>\n      <Cells>\n        <DataArray "
                "type=\"Int64\" Name=\"connectivity\" format=\"ascii\">\n");
  for (const auto& c : g.cells) {
    for (std::size_t i = 0; i < c.second.size(); ++i)
      fmt::print(f, i ? " {}" : "{}", c.second[i]);
    fmt::print(f, "\n");
  }
  fmt::print(f, "        </DataArray>\n        <DataArray type=\"Int64\" Name=\"offsets\" "
                "format=\"ascii\">\n");
  std::size_t offset = 0;
  for (const auto& c : g.cells)
    fmt::print(f, "{}\n", offset += c.second.size());
  fmt::print(f, "        </DataArray>\n        <DataArray type=\"UInt8\" Name=\"types\" "
                "format=\"ascii\">\n");
  for (const auto& c : g.cells)
    fmt::print(f, "{}\n", static_cast<int>(c.first));
  fmt::print(f, "        </DataArray>\n      </Cells>\n    </Piece>\n  </UnstructuredGrid>\n"
                "</VTKFile>\n");
  out.close();
}

} // namespace collarmesh::exporters
