// Command line: `collarmesh verify`, run_verify and its reports.
#include "verify.hpp"

#include "groom.hpp" // kExitGroomVerdictFailed, the code of a failed verdict
#include "report.hpp"

#include <fmt/format.h>

#include <chrono>
#include <cstdio>
#include <string_view>

#include <unistd.h>

namespace collarmesh::cli {

using json = nlohmann::ordered_json;

std::function<void(const char*, std::size_t, std::size_t)> verify_progress_line() {
  const auto t0 = std::chrono::steady_clock::now();
  auto last = t0 - std::chrono::seconds(1);
  return [t0, last](const char* check, std::size_t done, std::size_t total) mutable {
    const auto now = std::chrono::steady_clock::now();
    if (now - last < std::chrono::milliseconds(250)) return;
    last = now;
    const double s = std::chrono::duration<double>(now - t0).count();
    const char* what = std::string_view(check) == "grading" ? "vertices" : "tetrahedra";
    if (total > 0)
      fmt::print(stderr, "\r\033[Kverify ({}): {:.0f}% of {} {}, {:.0f} s", check,
                 100.0 * double(done) / double(total), total, what, s);
    else
      fmt::print(stderr, "\r\033[Kverify ({}): {:.0f} s", check, s);
    std::fflush(stderr);
  };
}

VerifyResult run_verify(const VerifyOptions& options) {
  VerifyResult r;
  r.inspected = run_inspect(options.inspect);
  const auto t0 = std::chrono::steady_clock::now();
  r.mesh = importers::read_tet_mesh(options.mesh);
  r.seconds_read_mesh =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (!r.inspected.valid()) return r;
  std::vector<std::vector<std::array<PointId, 3>>> tri;
  for (const auto& t : r.inspected.triangulations)
    tri.push_back(t.triangles);
  r.verdict = check_mesh(r.inspected.built.plc, tri, r.mesh, options.check);
  r.checked = true;
  return r;
}

json to_json(const VerifyResult& r) {
  json j;
  j["input"] = r.inspected.soup.file;
  j["mesh"] = r.mesh.file;
  j["mesh_format"] = r.mesh.format;
  j["counts"] = {{"vertices", r.mesh.points.size()},
                 {"tetrahedra", r.mesh.tets.size()},
                 {"triangles_listed", r.mesh.triangles.size()}};
  j["valid_input"] = r.inspected.valid();
  if (!r.checked) return j;
  const auto& v = r.verdict;
  j["holds"] = v.holds();
  j["delaunay"] = {{"holds", v.delaunay.holds},
                   {"tetrahedra", v.delaunay.tets},
                   {"not_delaunay", v.delaunay.not_delaunay},
                   {"fraction_not_delaunay", v.delaunay.fraction_not_delaunay},
                   {"flat", v.delaunay.flat},
                   {"first_offender", v.delaunay.worst}};
  j["conformity"] = {{"holds", v.conformity.holds},
                     {"facets", v.conformity.facets},
                     {"facets_failing", v.conformity.facets_failing},
                     {"facets_outside", v.conformity.facets_outside},
                     {"worst_facet_relative_error", v.conformity.worst_facet_error},
                     {"worst_facet", v.conformity.worst_facet},
                     {"segments", v.conformity.segments},
                     {"segments_failing", v.conformity.segments_failing},
                     {"segments_outside", v.conformity.segments_outside},
                     {"worst_segment_relative_error", v.conformity.worst_segment_error},
                     {"worst_segment", v.conformity.worst_segment},
                     {"failing_facets", v.conformity.failing_facets},
                     {"failing_segments", v.conformity.failing_segments}};
  json hist = json::object();
  for (std::size_t b = 0; b < v.quality.histogram.size(); ++b) {
    const double lo = QualityReport::bin_lows[b];
    const std::string key = b + 1 < v.quality.histogram.size()
                                ? fmt::format("[{:g},{:g})", lo, QualityReport::bin_lows[b + 1])
                                : fmt::format("[{:g},inf)", lo);
    hist[key] = v.quality.histogram[b];
  }
  j["quality"] = {{"mu", v.quality.mu},
                  {"radius_edge_histogram", hist},
                  {"above_mu", v.quality.above_mu},
                  {"fraction_above_mu", v.quality.fraction_above_mu},
                  {"max_radius_edge", v.quality.max_ratio},
                  {"worst", v.quality.worst},
                  {"min_dihedral_deg", v.quality.min_dihedral_deg},
                  {"max_dihedral_deg", v.quality.max_dihedral_deg},
                  {"sliver_deg", v.quality.sliver_deg},
                  {"slivers", v.quality.slivers},
                  {"slivers_in_collar", v.quality.slivers_in_collar},
                  {"above_mu_in_collar", v.quality.above_mu_in_collar},
                  {"first_above_mu_outside_collar", v.quality.first_outside_collar},
                  {"sharp_segments", v.quality.sharp.sharp_segments},
                  {"sharp_points", v.quality.sharp.sharp_points}};
  if (v.grading.computed)
    j["grading"] = {{"computed", true},
                    {"nn_over_lfs_min", v.grading.min_ratio},
                    {"nn_over_lfs_median", v.grading.median_ratio},
                    {"nn_over_lfs_max", v.grading.max_ratio},
                    {"smallest", v.grading.smallest}};
  else
    j["grading"] = {{"computed", false}, {"why_not", v.grading.why_not}};
  j["seconds"] = {{"read_input", r.inspected.seconds_read + r.inspected.seconds_build},
                  {"read_mesh", r.seconds_read_mesh},
                  {"check", v.seconds}};
  return j;
}

void print_text(const VerifyResult& r, std::FILE* out) {
  fmt::print(out, "{} against {}\n", r.mesh.file, r.inspected.soup.file);
  fmt::print(out, "  mesh      {} vertices, {} tetrahedra ({})\n", r.mesh.points.size(),
             r.mesh.tets.size(), r.mesh.format);
  if (!r.checked) return;
  const auto& v = r.verdict;
  std::string lines = v.summary();
  for (std::size_t at = 0;
       (at = lines.find('\n', at)) != std::string::npos && at + 1 < lines.size();)
    lines.insert(at + 1, "  "), at += 3;
  fmt::print(out, "  {}", lines);
  const auto& q = v.quality;
  fmt::print(out,
             "  (c) quality: {} of {} tetrahedra above mu ({:.3g}%), radius-edge up to "
             "{:.6g}; dihedral angles {:.3g} to {:.3g} deg; {} of those above mu in the collar "
             "region ({} sharp segments, {} sharp points)\n",
             q.above_mu, v.delaunay.tets, 100 * q.fraction_above_mu, q.max_ratio,
             q.min_dihedral_deg, q.max_dihedral_deg, q.above_mu_in_collar, q.sharp.sharp_segments,
             q.sharp.sharp_points);
  if (!q.first_outside_collar.empty())
    fmt::print(out, "      first above mu outside the collar region: {}\n", q.first_outside_collar);
  fmt::print(out,
             "      slivers: {} tetrahedra with a dihedral angle below {:g} deg ({} in the collar "
             "region)\n",
             q.slivers, q.sliver_deg, q.slivers_in_collar);
  fmt::print(out, "      radius-edge");
  for (std::size_t b = 0; b < q.histogram.size(); ++b)
    fmt::print(out, "  [{:g},{}): {}", QualityReport::bin_lows[b],
               b + 1 < q.histogram.size() ? fmt::format("{:g}", QualityReport::bin_lows[b + 1])
                                          : std::string("inf"),
               q.histogram[b]);
  fmt::print(out, "\n");
  if (v.grading.computed)
    fmt::print(out,
               "  (d) grading: nearest vertex / lfs at the vertices: min {:.3g}, median "
               "{:.3g}, max {:.3g} (smallest: {})\n",
               v.grading.min_ratio, v.grading.median_ratio, v.grading.max_ratio,
               v.grading.smallest);
  else
    fmt::print(out, "  (d) grading: not computed: {}\n", v.grading.why_not);
  fmt::print(out, "  verdict   {}\n", v.holds() ? "Delaunay and conforming" : "FAILS");
  fmt::print(out, "  seconds   read mesh {:.3f}, check {:.3f}\n", r.seconds_read_mesh, v.seconds);
}

int verify_command(VerifyOptions options, bool as_json) {
  const bool progress = isatty(fileno(stderr)) != 0;
  if (progress) options.check.progress = verify_progress_line();
  const VerifyResult r = run_verify(options);
  if (progress) fmt::print(stderr, "\r\033[K");
  if (as_json)
    std::puts(to_json(r).dump(2).c_str());
  else
    print_text(r, stdout);
  if (!r.checked) return report_invalid_plc(options.inspect.file, r.inspected);
  if (!r.verdict.holds()) {
    fmt::print(stderr, "collarmesh: error: {}: the mesh fails its verdict:\n{}", options.mesh,
               r.verdict.summary());
    return kExitGroomVerdictFailed;
  }
  return 0;
}

} // namespace collarmesh::cli
