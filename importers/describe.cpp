// Import stage: how messages name points and facets (declared in plc_builder.hpp). Its own
// file so that the facet triangulation, which the CAD reader uses too, needs no PLC build.
#include "plc_builder.hpp"

#include <fmt/format.h>

namespace collarmesh::importers {

std::string format_point(const Point3& p) {
  return fmt::format("({:.9g}, {:.9g}, {:.9g})", p.x, p.y, p.z);
}

std::string describe_facet(const Plc& plc, std::size_t f) {
  const Facet& facet = plc.facets[f];
  std::string s = fmt::format("facet {}", f);
  std::vector<std::string> parts;
  if (facet.source >= 0 && facet.source < static_cast<std::int32_t>(plc.sources.size())) {
    const Source& src = plc.sources[facet.source];
    parts.push_back(src.name.empty()
                        ? fmt::format("{} {}", to_string(src.kind), src.id)
                        : fmt::format("{} {} '{}'", to_string(src.kind), src.id, src.name));
  }
  if (facet.marker != 0) parts.push_back(fmt::format("marker {}", facet.marker));
  if (facet.line > 0) parts.push_back(fmt::format("line {}", facet.line));
  if (facet.source < 0 && !facet.input_polygons.empty()) {
    if (facet.input_polygons.size() == 1)
      parts.push_back(fmt::format("input face {}", facet.input_polygons[0]));
    else
      parts.push_back(fmt::format("input faces {}..", facet.input_polygons[0]));
  }
  if (!parts.empty()) {
    s += " (";
    for (std::size_t i = 0; i < parts.size(); ++i)
      s += (i ? ", " : "") + parts[i];
    s += ")";
  }
  return s;
}

} // namespace collarmesh::importers
