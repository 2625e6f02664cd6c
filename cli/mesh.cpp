// Command line: `collarmesh mesh` (see mesh.hpp).
#include "mesh.hpp"

#include "report.hpp"
#include "tet_mesh_writer.hpp"
#include "verify.hpp"

#include "collarmesh/circumsphere.hpp"
#include "collarmesh/collar.hpp"

#include <fmt/format.h>

#include <chrono>
#include <cmath>
#include <stdexcept>

namespace collarmesh::cli {

using json = nlohmann::ordered_json;

namespace {

double since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

json stats_json(const RefineStats& s) {
  return {{"subsegment_splits", s.subsegment_splits},
          {"regroom_splits", s.regroom_splits},
          {"subsegments_too_short", s.subsegments_too_short},
          {"arc_splits", s.arc_splits},
          {"fan_splits", s.fan_splits},
          {"collar_arc_splits", s.collar_arc_splits},
          {"subfacet_splits", s.subfacet_splits},
          {"subfacet_fallbacks", s.subfacet_fallbacks},
          {"circumcentres", s.circumcentres},
          {"rejected", s.rejected},
          {"left_in_collar", s.left_in_collar},
          {"left_large_zone", s.left_large_zone},
          {"left_far", s.left_far},
          {"left_unsplittable", s.left_unsplittable},
          {"left_beyond", s.left_beyond},
          {"beyond_splits", s.beyond_splits},
          {"left_stuck", s.left_stuck},
          {"flat_split", s.flat_split},
          {"retag_points", s.retag_points},
          {"tag_clashes", s.tag_clashes},
          {"slivers_found", s.slivers_found},
          {"sliver_points", s.sliver_points},
          {"slivers_rejected", s.slivers_rejected},
          {"slivers_left", s.slivers_left},
          {"subfacets_rescanned", s.subfacets_rescanned},
          {"rescans", s.rescans},
          {"arcs_replaced", s.arcs_replaced},
          {"arcs_dropped", s.arcs_dropped},
          {"sharp_segments", s.sharp.sharp_segments},
          {"sharp_points", s.sharp.sharp_points},
          {"seconds_conform", s.conform_seconds},
          {"seconds_quality", s.quality_seconds}};
}

} // namespace

int mesh_command(MeshOptions options, bool as_json) {
  const auto t0 = std::chrono::steady_clock::now();
  const std::string warning = mu_warning(options.groom.params);
  if (!warning.empty()) fmt::print(stderr, "collarmesh: warning: {}\n", warning);
  const bool progress = options.groom.progress;
  try {
    exporters::check_mesh_type(options.output, options.order);
  } catch (const std::invalid_argument& e) {
    fmt::print(stderr, "collarmesh: error: {}\n", e.what());
    return static_cast<int>(ExitCode::usage);
  }
  GroomResult g;
  try {
    g = run_groom(options.groom);
  } catch (const std::invalid_argument& e) {
    fmt::print(stderr, "collarmesh: error: inconsistent parameters: {}\n", e.what());
    return static_cast<int>(ExitCode::usage);
  } catch (const GroomLimitReached& e) {
    if (progress) fmt::print(stderr, "\n");
    fmt::print(stderr, "collarmesh: {}: {}. Raise --max-points to go on.\n",
               options.groom.inspect.file, e.what());
    return static_cast<int>(ExitCode::limit_reached);
  }
  if (!g.groomed_ok) return report_invalid_plc(options.groom.inspect.file, g.inspected);
  if (!g.verdict.all_hold()) {
    fmt::print(stderr, "collarmesh: error: {}: groom verdict failed:\n{}",
               options.groom.inspect.file, g.verdict.summary());
    return kExitGroomVerdictFailed;
  }
  const double groom_seconds = since(t0);
  std::vector<std::vector<std::array<PointId, 3>>> tri;
  for (const auto& t : g.inspected.triangulations)
    tri.push_back(t.triangles);
  const std::size_t groomed_points = g.groomed.dt.size();
  // The vertex guard's stop, after the collar or in the refinement: exit 7, the report on
  // stderr, and with --json the same as JSON on stdout.
  auto stopped_by_guard = [&](json where, const std::string& what) {
    if (progress) fmt::print(stderr, "\n");
    if (as_json) {
      json j;
      j["file"] = options.groom.inspect.file;
      where["reason"] = "vertex guard";
      where["max_points"] = options.refine.max_points;
      where["message"] = what;
      j["stopped"] = where;
      std::puts(j.dump(2).c_str());
    }
    fmt::print(stderr, "collarmesh: {}: {}. Raise --max-points to go on.\n",
               options.groom.inspect.file, what);
    return static_cast<int>(ExitCode::limit_reached);
  };
  CollaredPlc c;
  try {
    c = collar(std::move(g.groomed), tri, options.groom.params, options.refine.max_points);
  } catch (const CollarLimitReached& e) {
    return stopped_by_guard({{"stage", "collar"}, {"points", e.points()}}, e.what());
  }
  const std::size_t arcs = c.arcs.size();

  if (progress)
    options.refine.progress = [](const RefineProgress& p) {
      fmt::print(stderr, "\rrefine ({}): {} vertices, {} queued, {:.0f} s ", p.phase, p.vertices,
                 p.queued, p.seconds);
      std::fflush(stderr);
    };
  RefineStats st;
  TetMesh mesh;
  try {
    mesh = refine(c, tri, options.groom.params, options.refine, &st);
  } catch (const RefineLimitReached& e) {
    return stopped_by_guard({{"stage", "refine"},
                             {"points", e.points()},
                             {"where", {e.where().x, e.where().y, e.where().z}}},
                            e.what());
  }
  if (progress) fmt::print(stderr, "\r\033[K");
  if (mesh.tets.empty()) {
    // Never write an empty mesh as if it were one: the domain stage found no tetrahedron inside.
    throw std::runtime_error(fmt::format(
        "{}: the domain is empty ({} tetrahedra outside, {} in volume holes, {} flat on a facet, "
        "{} components): the facets do not enclose a volume in the tetrahedralization; nothing "
        "written to {}",
        options.groom.inspect.file, st.domain.outside, st.domain.in_holes, st.domain.flat_on_facet,
        st.domain.components, options.output));
  }
  mesh.file = options.output;
  // Markers of facets from a B-rep face are named after it, as FreeCAD names faces.
  for (const auto& f : c.groomed.plc.facets)
    if (f.source >= 0 && std::size_t(f.source) < c.groomed.plc.sources.size() &&
        c.groomed.plc.sources[std::size_t(f.source)].kind == SourceKind::brep_face)
      mesh.marker_names[f.marker] =
          fmt::format("Face{}", c.groomed.plc.sources[std::size_t(f.source)].id);
  exporters::write_tet_mesh(mesh, options.output, options.order);
  const double seconds = since(t0);

  // Quality of what was written, and where the poor tetrahedra are.
  std::size_t above = 0, above_in_collar = 0;
  double worst = 0, least_dihedral = 180;
  std::vector<std::vector<Point3>> seg_points;
  for (const auto& gs : c.groomed.segments)
    seg_points.push_back(gs.points);
  const CollarRegion region = CollarRegion::of(c.groomed.plc, st.sharp, seg_points);
  const CollarTetrahedra in_collar(region, c.groomed.plc, tri);
  for (const auto& t : mesh.tets) {
    const double r = robust_radius_edge_ratio(mesh.points[t[0]], mesh.points[t[1]],
                                              mesh.points[t[2]], mesh.points[t[3]]);
    worst = std::max(worst, r);
    least_dihedral =
        std::min(least_dihedral, min_dihedral_deg(mesh.points[t[0]], mesh.points[t[1]],
                                                  mesh.points[t[2]], mesh.points[t[3]]));
    if (r > options.groom.params.mu) ++above;
    if (r > options.groom.params.mu) {
      const auto& p = mesh.points;
      const Point3 x = robust_circumcentre(p[t[0]], p[t[1]], p[t[2]], p[t[3]]);
      const Point3 g =
          geom::mul(0.25, geom::add(geom::add(p[t[0]], p[t[1]]), geom::add(p[t[2]], p[t[3]])));
      if (in_collar.contains(g, x)) ++above_in_collar;
    }
  }
  const double fraction = mesh.tets.empty() ? 0 : double(above) / double(mesh.tets.size());

  MeshVerdict verdict;
  if (options.verify) {
    MeshCheckOptions mo;
    mo.mu = options.groom.params.mu;
    mo.sliver_deg = options.refine.min_dihedral_deg > 0 ? options.refine.min_dihedral_deg : 5;
    if (progress) mo.progress = verify_progress_line();
    verdict = check_mesh(c.groomed.plc, tri, mesh, mo);
    if (progress) fmt::print(stderr, "\r\033[K");
  }
  if (as_json) {
    json j;
    j["file"] = options.groom.inspect.file;
    j["output"] = options.output;
    j["mu"] = options.groom.params.mu;
    j["counts"] = {{"input_points", c.groomed.plc.points.size()},
                   {"groomed_points", groomed_points},
                   {"arcs", arcs},
                   {"vertices", mesh.points.size()},
                   {"tetrahedra", mesh.tets.size()},
                   {"boundary_triangles", mesh.triangles.size()},
                   {"regions", st.domain.regions}};
    j["quality"] = {{"above_mu", above},
                    {"fraction_above_mu", fraction},
                    {"above_mu_in_collar", above_in_collar},
                    {"max_radius_edge", worst},
                    {"min_dihedral_deg", least_dihedral}};
    j["refine"] = stats_json(st);
    j["domain"] = {{"components", st.domain.components},
                   {"flat_on_facet", st.domain.flat_on_facet},
                   {"outside", st.domain.outside},
                   {"in_holes", st.domain.in_holes},
                   {"kept", st.domain.kept},
                   {"seeds_outside", st.domain.seeds_outside}};
    j["seconds"] = {{"groom", groom_seconds}, {"total", seconds}};
    if (options.verify)
      j["verify"] = {{"holds", verdict.holds()},
                     {"delaunay", verdict.delaunay.holds},
                     {"not_delaunay", verdict.delaunay.not_delaunay},
                     {"conformity", verdict.conformity.holds},
                     {"facets_failing", verdict.conformity.facets_failing},
                     {"segments_failing", verdict.conformity.segments_failing},
                     {"min_dihedral_deg", verdict.quality.min_dihedral_deg},
                     {"slivers", verdict.quality.slivers},
                     {"slivers_in_collar", verdict.quality.slivers_in_collar},
                     {"summary", verdict.summary()}};
    std::puts(j.dump(2).c_str());
  } else {
    fmt::print("{}: {} vertices, {} tetrahedra, {:.3g}% above mu = {:g} ({} of {} in the collar "
               "region), least dihedral angle {:.3g} deg, {:.2f} s -> {}\n",
               options.groom.inspect.file, mesh.points.size(), mesh.tets.size(), 100 * fraction,
               options.groom.params.mu, above_in_collar, above, least_dihedral, seconds,
               options.output);
    if (options.verify) fmt::print("{}", verdict.summary());
  }
  if (options.verify && !verdict.holds()) {
    fmt::print(stderr, "collarmesh: error: {}: the mesh fails its verdict:\n{}", options.output,
               verdict.summary());
    return kExitGroomVerdictFailed;
  }
  return 0;
}

} // namespace collarmesh::cli
