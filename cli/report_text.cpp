// Command line: the inspect report as text for a terminal.
#include "report.hpp"

#include <fmt/format.h>

#include <cmath>

namespace collarmesh::cli {

namespace {

void print_angle(std::FILE* out, const char* name, const AngleStat& s) {
  if (s.count == 0) {
    fmt::print(out, "  {:<34} none\n", name);
    return;
  }
  fmt::print(out, "  {:<34} min {:.6f} deg over {} pairs\n", name, s.min_deg, s.count);
  fmt::print(out, "  {:<34} ", "");
  for (std::size_t i = 0; i < s.histogram.size(); ++i)
    if (s.histogram[i]) fmt::print(out, "[{}-{}): {}  ", i * 10, i * 10 + 10, s.histogram[i]);
  fmt::print(out, "\n");
  for (const auto& w : s.worst)
    fmt::print(out, "      {:>12.6f} deg  at ({:.6g}, {:.6g}, {:.6g})  {}\n", w.degrees, w.where.x,
               w.where.y, w.where.z, w.what);
}

} // namespace

void print_text(const InspectResult& r, std::FILE* out) {
  const Plc& plc = r.built.plc;
  const auto& b = r.built.report;
  fmt::print(out, "{} ({})\n", r.soup.file, r.soup.format);
  fmt::print(out, "  input     {} points, {} polygons\n", b.input_points, b.input_polygons);
  fmt::print(out, "  PLC       {} points, {} segments, {} facets, {} volume holes, {} regions\n",
             plc.points.size(), plc.segments.size(), plc.facets.size(), plc.holes.size(),
             plc.regions.size());
  Box3 box;
  for (const auto& p : plc.points)
    box.add(p);
  fmt::print(out,
             "  box       ({:.6g}, {:.6g}, {:.6g}) to ({:.6g}, {:.6g}, {:.6g}), diagonal {:.6g}\n",
             box.min.x, box.min.y, box.min.z, box.max.x, box.max.y, box.max.z, box.diagonal());
  fmt::print(
      out,
      "  tolerance weld {:.3g}, coplanar {:.3g} (absolute; {:.1e} and {:.1e} of the diagonal)\n",
      b.weld_tolerance_abs, b.coplanar_tolerance_abs,
      b.diagonal > 0 ? b.weld_tolerance_abs / b.diagonal : 0,
      b.diagonal > 0 ? b.coplanar_tolerance_abs / b.diagonal : 0);
  if (b.weld_single_precision)
    fmt::print(out,
               "  tolerance weld raised to {:g} float roundings at the largest coordinate: the "
               "coordinates are single precision\n",
               importers::kSinglePrecisionRoundings);
  if (b.coplanar_single_precision)
    fmt::print(out,
               "  tolerance coplanar raised to {:g} float roundings at the largest coordinate: "
               "the coordinates are single precision\n",
               importers::kSinglePrecisionCoplanarRoundings);
  fmt::print(out,
             "  build     {} points welded, {} repeated corners removed, coplanar merge {}: {} "
             "polygons into facets of several, {} interior points removed, {} unused points "
             "removed, {} isolated points kept\n",
             b.points_welded, b.repeated_corners_removed, b.merged_coplanar ? "on" : "off",
             b.polygons_merged, b.interior_points_removed, b.unused_points_removed,
             b.isolated_points);
  if (b.polygons_collapsed)
    fmt::print(
        out, "  build     {} polygons the weld left with fewer than 3 corners removed (no area)\n",
        b.polygons_collapsed);
  if (b.non_planar_polygons_split)
    fmt::print(
        out,
        "  build     {} non-planar polygons split into triangles (up to {:.3g} from a plane)\n",
        b.non_planar_polygons_split, b.max_split_deviation);
  if (b.points_flattened || b.flatten_refused)
    fmt::print(
        out,
        "  build     {} corners of facets moved onto the facets' planes, by at most "
        "{:.3g}; {} left off (the move passed both twice the coplanar tolerance and a hundredth "
        "of the corner's shortest edge, or took them off another of their planes)\n",
        b.points_flattened, b.max_flatten_move, b.flatten_refused);
  if (b.facets_split_not_flat)
    fmt::print(out,
               "  build     {} merged facets or polygons split again: their corners could not "
               "all be moved onto one plane\n",
               b.facets_split_not_flat);
  for (const auto& n : r.soup.notes)
    fmt::print(out, "  note      {}\n", n);
  if (r.volume_known)
    fmt::print(out, "  volume    {:.9g} enclosed, area {:.9g}", r.volume, r.area);
  else
    fmt::print(out, "  area      {:.9g} (TetGen facets carry no orientation: no enclosed volume)",
               r.area);
  if (r.soup.reference_volume >= 0)
    fmt::print(out, "; reference {:.9g} (relative difference {:.2e})", r.soup.reference_volume,
               r.soup.reference_volume > 0
                   ? std::fabs(r.volume - r.soup.reference_volume) / r.soup.reference_volume
                   : 0.0);
  fmt::print(out, "\n");
  fmt::print(out, "angles (seed, section 2)\n");
  print_angle(out, "theta*_{1,1} segment-segment", r.angles.segment_segment);
  print_angle(out, "theta*_{1,2} segment-facet", r.angles.segment_facet);
  print_angle(out, "theta*_{2,2} facet-facet", r.angles.facet_facet);
  print_angle(out, "  sharing a segment", r.angles.facet_facet_segment);
  print_angle(out, "  sharing only a point", r.angles.facet_facet_point);
  fmt::print(out, "  theta* = {:.6f} deg\n", r.angles.theta_star_deg());
  if (r.valid()) {
    fmt::print(out, "validation: valid PLC (max planarity deviation {:.3g})\n",
               r.validation.max_planarity_deviation);
  } else {
    fmt::print(out, "validation: NOT a valid PLC ({} problems)\n", r.built.issues.size());
    for (const auto& i : r.built.issues)
      fmt::print(out, "  [{}] {}\n", i.check, i.message);
  }
}

int report_invalid_plc(const std::string& file, const InspectResult& r) {
  const auto& first = r.built.issues.front();
  fmt::print(stderr, "collarmesh: error: {}: not a valid PLC ({} problems); first: [{}] {}\n", file,
             r.built.issues.size(), first.check, first.message);
  return static_cast<int>(ExitCode::invalid_plc);
}

} // namespace collarmesh::cli
