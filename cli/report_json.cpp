// Command line: the inspect report as one JSON object whose keys say what they hold.
#include "report.hpp"

#include <cmath>

namespace collarmesh::cli {

using json = nlohmann::ordered_json;

namespace {

json point(const Point3& p) {
  return json::array({p.x, p.y, p.z});
}

json angle_stat(const AngleStat& s) {
  json j;
  j["count"] = s.count;
  j["min_deg"] = s.count ? json(s.min_deg) : json(nullptr);
  j["histogram_10deg"] = s.histogram;
  json worst = json::array();
  for (const auto& w : s.worst)
    worst.push_back({{"deg", w.degrees}, {"where", point(w.where)}, {"what", w.what}});
  j["worst"] = worst;
  return j;
}

} // namespace

json to_json(const InputError& e) {
  json j;
  j["error"] = {{"kind", to_string(e.kind())},
                {"exit_code", static_cast<int>(exit_code_of(e.kind()))},
                {"file", e.file()},
                {"line", e.line()},
                {"message", e.what()}};
  return j;
}

json to_json(const InspectResult& r) {
  const Plc& plc = r.built.plc;
  const auto& b = r.built.report;
  json j;
  j["file"] = r.soup.file;
  j["format"] = r.soup.format;
  j["valid"] = r.valid();
  j["counts"] = {{"points", plc.points.size()},    {"segments", plc.segments.size()},
                 {"facets", plc.facets.size()},    {"volume_holes", plc.holes.size()},
                 {"regions", plc.regions.size()},  {"sources", plc.sources.size()},
                 {"input_points", b.input_points}, {"input_polygons", b.input_polygons}};
  Box3 box;
  for (const auto& p : plc.points)
    box.add(p);
  j["bounding_box"] = {
      {"min", point(box.min)}, {"max", point(box.max)}, {"diagonal", box.diagonal()}};
  j["tolerances"] = {
      {"weld_relative", r.built.report.weld_tolerance_abs / (b.diagonal > 0 ? b.diagonal : 1)},
      {"weld_abs", b.weld_tolerance_abs},
      {"weld_single_precision", b.weld_single_precision},
      {"coplanar_relative", b.coplanar_tolerance_abs / (b.diagonal > 0 ? b.diagonal : 1)},
      {"coplanar_abs", b.coplanar_tolerance_abs},
      {"coplanar_single_precision", b.coplanar_single_precision}};
  j["build"] = {{"merged_coplanar", b.merged_coplanar},
                {"points_welded", b.points_welded},
                {"repeated_corners_removed", b.repeated_corners_removed},
                {"polygons_collapsed", b.polygons_collapsed},
                {"polygons_merged", b.polygons_merged},
                {"non_planar_polygons_split", b.non_planar_polygons_split},
                {"max_split_deviation", b.max_split_deviation},
                {"interior_points_removed", b.interior_points_removed},
                {"unused_points_removed", b.unused_points_removed},
                {"isolated_points", b.isolated_points},
                {"curve_segments_off_facets", b.curve_segments_off_facets},
                {"points_flattened", b.points_flattened},
                {"max_flatten_move", b.max_flatten_move},
                {"flatten_refused", b.flatten_refused},
                {"facets_split_not_flat", b.facets_split_not_flat}};
  j["reader_notes"] = r.soup.notes;
  json vol = {{"enclosed", r.volume_known ? json(r.volume) : json(nullptr)}, {"area", r.area}};
  if (!r.volume_known)
    vol["note"] = "TetGen facets carry no orientation: the enclosed volume is not computed";
  if (r.soup.reference_volume >= 0) {
    vol["reference"] = r.soup.reference_volume;
    vol["relative_difference"] =
        r.soup.reference_volume > 0
            ? std::fabs(r.volume - r.soup.reference_volume) / r.soup.reference_volume
            : 0.0;
  }
  j["volume"] = vol;
  json issues = json::array();
  for (const auto& i : r.built.issues)
    issues.push_back({{"check", i.check}, {"message", i.message}, {"where", point(i.where)}});
  const auto& v = r.validation;
  j["validation"] = {{"valid", r.valid()},
                     {"non_planar", v.non_planar},
                     {"intersections", v.intersections},
                     {"degenerate", v.degenerate},
                     {"open_edges", v.open_edges},
                     {"duplicates", v.duplicates},
                     {"max_planarity_deviation", v.max_planarity_deviation},
                     {"issues", issues}};
  json ff = angle_stat(r.angles.facet_facet);
  ff["sharing_segment"] = angle_stat(r.angles.facet_facet_segment);
  ff["sharing_point"] = angle_stat(r.angles.facet_facet_point);
  j["angles"] = {{"segment_segment", angle_stat(r.angles.segment_segment)},
                 {"segment_facet", angle_stat(r.angles.segment_facet)},
                 {"facet_facet", ff},
                 {"theta_star_deg", r.angles.theta_star_deg()}};
  j["seconds"] = {{"read", r.seconds_read},
                  {"build", r.seconds_build},
                  {"validate", r.seconds_validate},
                  {"angles", r.seconds_angles}};
  return j;
}

} // namespace collarmesh::cli
