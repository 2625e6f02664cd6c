// Exporters: TetGen .poly writer for a PLC.
#include "poly_writer.hpp"

#include "output_files.hpp"

#include <fmt/format.h>
#include <fmt/os.h>

#include <set>
#include <stdexcept>

namespace collarmesh::exporters {

void write_poly(const Plc& plc, const std::string& path, const std::string& comment) {
  std::string s;
  auto out = std::back_inserter(s);
  fmt::format_to(out, "# TetGen .poly written by collarmesh{}{}\n", comment.empty() ? "" : ": ",
                 comment);
  const bool markers = !plc.point_markers.empty();
  fmt::format_to(out, "# part 1: nodes\n{} 3 0 {}\n", plc.points.size(), markers ? 1 : 0);
  for (std::size_t i = 0; i < plc.points.size(); ++i) {
    const Point3& p = plc.points[i];
    fmt::format_to(out, "{} {:.17g} {:.17g} {:.17g}", i, p.x, p.y, p.z);
    if (markers) fmt::format_to(out, " {}", plc.point_markers[i]);
    s += '\n';
  }

  // Segments on no facet become facets of one two-corner polygon, as TetGen reads them.
  std::set<std::pair<PointId, PointId>> on_facets;
  for (const auto& f : plc.facets)
    for (const auto& l : f.polygons) {
      if (l.size() < 2) continue;
      const std::size_t edges = l.size() == 2 ? 1 : l.size();
      for (std::size_t k = 0; k < edges; ++k) {
        PointId a = l[k], b = l[(k + 1) % l.size()];
        on_facets.emplace(std::min(a, b), std::max(a, b));
      }
    }
  std::vector<const Segment*> loose;
  for (const auto& seg : plc.segments)
    if (!on_facets.count({seg.a, seg.b})) loose.push_back(&seg);

  fmt::format_to(out, "# part 2: facets\n{} 1\n", plc.facets.size() + loose.size());
  for (std::size_t fi = 0; fi < plc.facets.size(); ++fi) {
    const Facet& f = plc.facets[fi];
    fmt::format_to(out, "{} {} {}", f.polygons.size(), f.holes.size(), f.marker);
    if (f.source >= 0 && f.source < static_cast<std::int32_t>(plc.sources.size()))
      fmt::format_to(out, "  # facet {}: {} {}", fi, to_string(plc.sources[f.source].kind),
                     plc.sources[f.source].id);
    s += '\n';
    for (const auto& l : f.polygons) {
      fmt::format_to(out, "{}", l.size());
      for (PointId v : l)
        fmt::format_to(out, " {}", v);
      s += '\n';
    }
    for (std::size_t h = 0; h < f.holes.size(); ++h)
      fmt::format_to(out, "{} {:.17g} {:.17g} {:.17g}\n", h + 1, f.holes[h].x, f.holes[h].y,
                     f.holes[h].z);
  }
  for (const Segment* seg : loose)
    fmt::format_to(out, "1 0 0  # segment on no facet\n2 {} {}\n", seg->a, seg->b);

  fmt::format_to(out, "# part 3: volume holes\n{}\n", plc.holes.size());
  for (std::size_t h = 0; h < plc.holes.size(); ++h)
    fmt::format_to(out, "{} {:.17g} {:.17g} {:.17g}\n", h + 1, plc.holes[h].x, plc.holes[h].y,
                   plc.holes[h].z);
  fmt::format_to(out, "# part 4: regions\n{}\n", plc.regions.size());
  for (std::size_t r = 0; r < plc.regions.size(); ++r) {
    const RegionSeed& g = plc.regions[r];
    fmt::format_to(out, "{} {:.17g} {:.17g} {:.17g} {:.17g} {:.17g}\n", r + 1, g.at.x, g.at.y,
                   g.at.z, g.attribute, g.max_volume);
  }

  TextFile file(path);
  std::fwrite(s.data(), 1, s.size(), file.get());
  file.close(); // checks that the whole of s was written
}

} // namespace collarmesh::exporters
