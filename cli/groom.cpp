// Command line: the groom pipeline (inspect, groom, check), its reports and the VTK dump.
#include "groom.hpp"

#include "report.hpp"
#include "vtu_writer.hpp"

#include "collarmesh/collar.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <map>
#include <numeric>
#include <stdexcept>

namespace collarmesh::cli {

using json = nlohmann::ordered_json;

namespace {

double since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// Steiner points per segment in power-of-two buckets: "0", "1", "2-3", "4-7", ...
std::map<std::uint64_t, std::uint64_t> buckets(const std::vector<std::uint32_t>& added) {
  std::map<std::uint64_t, std::uint64_t> h;
  for (auto a : added) {
    std::uint64_t lo = 0;
    if (a > 0) {
      lo = 1;
      while (lo * 2 <= a)
        lo *= 2;
    }
    ++h[lo];
  }
  return h;
}
std::string bucket_name(std::uint64_t lo) {
  return lo <= 1 ? std::to_string(lo) : fmt::format("{}-{}", lo, 2 * lo - 1);
}

json item(const GroomItemVerdict& v) {
  return {{"holds", v.holds},
          {"worst_ratio", v.worst_ratio},
          {"worst", v.worst},
          {"checked", v.checked},
          {"failures", v.failures}};
}

} // namespace

GroomResult run_groom(const GroomOptions& options) {
  const auto bad = check_parameters(options.params);
  if (!bad.empty()) throw std::invalid_argument(bad.front().inequality + ": " + bad.front().values);
  GroomResult r;
  r.inspected = run_inspect(options.inspect);
  if (!r.inspected.valid()) return r;
  const auto& ss = r.inspected.angles.segment_segment;
  r.theta11_deg = ss.count ? std::min(ss.min_deg, 60.0) : 60.0;
  GroomControl control;
  control.max_points = options.max_points;
  if (options.on_progress)
    control.progress = options.on_progress;
  else if (options.progress)
    control.progress = [](const GroomProgress& p) {
      fmt::print(stderr, "\rgroom: {} points, {} moves, {:.0f} s ", p.points, p.moves, p.seconds);
      std::fflush(stderr);
    };
  r.groomed = groom(r.inspected.built.plc, options.params, &r.stats, control);
  if (options.progress) fmt::print(stderr, "\r\033[K");
  const auto t0 = std::chrono::steady_clock::now();
  r.verdict = check_groomed(r.groomed, options.params, r.theta11_deg);
  r.seconds_check = since(t0);
  r.groomed_ok = true;
  return r;
}

json to_json(const GroomResult& r) {
  json j;
  j["file"] = r.inspected.soup.file;
  j["format"] = r.inspected.soup.format;
  j["valid"] = r.inspected.valid();
  if (!r.groomed_ok) {
    j["inspect"] = to_json(r.inspected);
    return j;
  }
  const auto& v = r.verdict;
  const auto& plc = r.groomed.plc;
  j["all_hold"] = v.all_hold();
  j["counts"] = {{"input_points", plc.points.size()},
                 {"segments", plc.segments.size()},
                 {"points", r.groomed.dt.size()}};
  j["theta11_deg"] = r.theta11_deg;
  j["verdicts"] = {{"point_location", item(v.point_location)},
                   {"grading", item(v.grading)},
                   {"balance", item(v.balance)},
                   {"isolation", item(v.isolation)},
                   {"input_isolation", item(v.input_isolation)}};
  j["measured"] = {{"c0", v.c0}, {"c1", v.c1}};
  j["bounds"] = {{"c0", v.bounds.c0}, {"c1", v.bounds.c1}};
  const auto& added = r.stats.points_added;
  json hist = json::object();
  for (auto [lo, count] : buckets(added))
    hist[bucket_name(lo)] = count;
  j["steiner_points"] = {
      {"total", std::accumulate(added.begin(), added.end(), std::uint64_t(0))},
      {"per_segment_max", added.empty() ? 0u : *std::max_element(added.begin(), added.end())},
      {"initial_splits", r.stats.initial_splits},
      {"histogram", hist}};
  j["moves"] = {{"1", r.stats.moves[1]},
                {"2", r.stats.moves[2]},
                {"3", r.stats.moves[3]},
                {"4", r.stats.moves[4]},
                {"5", r.stats.moves[5]}};
  j["full_passes"] = r.stats.full_passes;
  j["move1_edge_test_misses"] = r.stats.move1_edge_test_misses;
  j["seconds"] = {{"read", r.inspected.seconds_read},
                  {"build", r.inspected.seconds_build},
                  {"validate", r.inspected.seconds_validate},
                  {"angles", r.inspected.seconds_angles},
                  {"groom", r.stats.seconds},
                  {"check", r.seconds_check}};
  return j;
}

void print_text(const GroomResult& r, std::FILE* out) {
  if (!r.groomed_ok) {
    print_text(r.inspected, out);
    return;
  }
  const auto& v = r.verdict;
  const auto& plc = r.groomed.plc;
  const auto& added = r.stats.points_added;
  fmt::print(out, "{} ({})\n", r.inspected.soup.file, r.inspected.soup.format);
  fmt::print(out, "  PLC       {} points, {} segments; theta*_1,1 = {:.6g} deg (capped at 60)\n",
             plc.points.size(), plc.segments.size(), r.theta11_deg);
  fmt::print(
      out,
      "  groomed   {} points; {} Steiner points ({} initial splits), at most {} on one segment\n",
      r.groomed.dt.size(), std::accumulate(added.begin(), added.end(), std::uint64_t(0)),
      r.stats.initial_splits, added.empty() ? 0u : *std::max_element(added.begin(), added.end()));
  fmt::print(out, "  per segment ");
  for (auto [lo, count] : buckets(added))
    fmt::print(out, "[{}]: {}  ", bucket_name(lo), count);
  fmt::print(
      out,
      "\n  moves     1: {}  2: {}  3: {}  4: {}  5: {}  ({} full passes; {} moves 1 missed by "
      "the Delaunay edge test, found by the ball search)\n",
      r.stats.moves[1], r.stats.moves[2], r.stats.moves[3], r.stats.moves[4], r.stats.moves[5],
      r.stats.full_passes, r.stats.move1_edge_test_misses);
  fmt::print(out, "  Theorem 4.2:\n");
  std::string s = v.summary();
  std::size_t at = 0;
  while (at < s.size()) {
    const auto nl = s.find('\n', at);
    fmt::print(out, "    {}\n", s.substr(at, nl - at));
    if (nl == std::string::npos) break;
    at = nl + 1;
  }
  fmt::print(out, "  verdict   {}\n", v.all_hold() ? "all five items hold" : "FAILED");
  fmt::print(out,
             "  seconds   read {:.3f}, build {:.3f}, validate {:.3f}, angles {:.3f}, groom {:.3f}, "
             "check {:.3f}\n",
             r.inspected.seconds_read, r.inspected.seconds_build, r.inspected.seconds_validate,
             r.inspected.seconds_angles, r.stats.seconds, r.seconds_check);
}

void write_vtu(const GroomedPlc& g, const std::string& path) {
  const auto& plc = g.plc;
  exporters::VtuGrid grid;
  grid.points = plc.points;
  std::vector<std::int64_t> kind(plc.points.size(), 0), segment;
  for (std::size_t s = 0; s < g.segments.size(); ++s) {
    const auto& gs = g.segments[s];
    const std::size_t k = gs.points.size();
    // Point ids: input points first, then each segment's interior points in order.
    std::vector<std::size_t> ids(k);
    ids[0] = plc.segments[s].a;
    ids[k - 1] = plc.segments[s].b;
    for (std::size_t i = 1; i + 1 < k; ++i) {
      ids[i] = grid.points.size();
      grid.points.push_back(gs.points[i]);
      kind.push_back(1);
    }
    for (std::size_t i = 0; i + 1 < k; ++i) {
      grid.cells.push_back({exporters::VtkCell::line, {ids[i], ids[i + 1]}});
      segment.push_back(std::int64_t(s));
    }
  }
  grid.point_data = {{"kind", kind}};
  grid.cell_data = {{"segment", segment}};
  exporters::write_vtu(grid, path);
}

void write_collar_vtu(const CollaredPlc& c, const std::string& path) {
  exporters::VtuGrid grid;
  std::vector<std::int64_t> kind, facet, piece;
  for (const auto& a : c.arcs) {
    // The arc as a polyline, then its piece of the collar as a fan of triangles from its anchor.
    const auto poly = collar_piece(a);
    const std::size_t arc_points = poly.size() - a.closing.size();
    const std::size_t base = grid.points.size();
    grid.points.insert(grid.points.end(), poly.begin(), poly.end());
    const std::size_t anchor = grid.points.size();
    grid.points.push_back(a.anchor);
    for (std::size_t i = 0; i + 1 < arc_points; ++i) { // VTK_LINEs: every reader knows them
      grid.cells.push_back({exporters::VtkCell::line, {base + i, base + i + 1}});
      kind.push_back(int(a.kind));
      facet.push_back(a.facet);
      piece.push_back(0);
    }
    for (std::size_t i = 0; i < poly.size(); ++i) {
      const std::size_t u = base + i, w = base + (i + 1) % poly.size();
      if (poly[i] == a.anchor || poly[(i + 1) % poly.size()] == a.anchor) continue;
      grid.cells.push_back({exporters::VtkCell::triangle, {anchor, u, w}});
      kind.push_back(int(a.kind));
      facet.push_back(a.facet);
      piece.push_back(1);
    }
  }
  grid.cell_data = {{"arc_kind", kind}, {"facet", facet}, {"piece", piece}};
  exporters::write_vtu(grid, path);
}

int groom_command(const GroomOptions& options, bool as_json) {
  GroomResult r;
  try {
    r = run_groom(options);
  } catch (const std::invalid_argument& e) {
    fmt::print(stderr, "collarmesh: error: inconsistent parameters: {}\n", e.what());
    return static_cast<int>(ExitCode::usage);
  } catch (const GroomLimitReached& e) {
    if (options.progress) fmt::print(stderr, "\n");
    if (as_json) {
      json j;
      j["file"] = options.inspect.file;
      j["stopped"] = {{"reason", "vertex guard"},
                      {"points", e.points()},
                      {"max_points", options.max_points},
                      {"segment", e.segment()},
                      {"shortest_subsegment", e.shortest()},
                      {"shortest_subsegment_at", {e.where().x, e.where().y, e.where().z}},
                      {"message", e.what()}};
      std::puts(j.dump(2).c_str());
    }
    fmt::print(stderr,
               "collarmesh: {}: {}. Raise --max-points to go on, or weld points that "
               "are meant to be one (--weld-tolerance).\n",
               options.inspect.file, e.what());
    return static_cast<int>(ExitCode::limit_reached);
  }
  if (as_json)
    std::puts(to_json(r).dump(2).c_str());
  else
    print_text(r, stdout);
  if (!r.groomed_ok) return report_invalid_plc(options.inspect.file, r.inspected);
  if (!options.dump.empty()) write_vtu(r.groomed, options.dump);
  if (!options.dump_collar.empty()) {
    std::vector<std::vector<std::array<PointId, 3>>> tri;
    for (const auto& t : r.inspected.triangulations)
      tri.push_back(t.triangles);
    const CollaredPlc c = collar(std::move(r.groomed), tri, options.params);
    write_collar_vtu(c, options.dump_collar);
    fmt::print(stderr, "collarmesh: {}: collar of {} arcs and {} collar points written to {}\n",
               options.inspect.file, c.arcs.size(), c.points.size(), options.dump_collar);
  }
  if (!r.verdict.all_hold()) {
    fmt::print(stderr, "collarmesh: error: {}: groom verdict failed:\n{}", options.inspect.file,
               r.verdict.summary());
    return kExitGroomVerdictFailed;
  }
  return 0;
}

} // namespace collarmesh::cli
