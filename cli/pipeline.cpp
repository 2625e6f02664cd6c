// The meshing pipeline as one call (see pipeline.hpp).
#include "pipeline.hpp"

#include "brep_surfaces.hpp"

#include "collarmesh/circumsphere.hpp"
#include "collarmesh/collar.hpp"

#include <fmt/format.h>

#include <chrono>
#include <cmath>
#include <memory>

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

json angle_json(const AngleStat& a) {
  if (a.count == 0) return nullptr;
  return a.min_deg;
}

} // namespace

MeshRun run_mesh(const MeshOptions& options, const PipelineHooks& hooks) {
  const auto t0 = std::chrono::steady_clock::now();
  // Every report passes here: it tells the caller, then honours a cancellation.
  auto report = [&](const std::string& stage, std::size_t points, std::size_t queued,
                    std::size_t total = 0) {
    if (hooks.progress) hooks.progress({stage, points, queued, total, since(t0)});
    if (hooks.cancelled && hooks.cancelled()) throw MeshCancelled(stage);
  };
  MeshRun run;
  run.file = options.groom.inspect.file;
  run.mu = options.groom.params.mu;

  report("read", 0, 0);
  GroomOptions go = options.groom;
  go.progress = false;
  go.on_progress = [&](const GroomProgress& p) { report("groom", p.points, 0); };
  GroomResult g = run_groom(go);
  if (!g.groomed_ok) throw PlcInvalid(std::move(g.inspected));
  if (!g.verdict.all_hold())
    throw GroomVerdictFailed(
        fmt::format("{}: groom verdict failed:\n{}", run.file, g.verdict.summary()));
  run.seconds_groom = since(t0);
  run.angles = g.inspected.angles;
  run.theta_star_deg = g.inspected.angles.theta_star_deg();
  for (const auto& t : g.inspected.triangulations)
    run.facet_triangles.push_back(t.triangles);
  run.groomed_points = g.groomed.dt.size();
  run.brep = std::move(g.inspected.soup.brep);

  report("collar", run.groomed_points, 0);
  CollaredPlc c = collar(std::move(g.groomed), run.facet_triangles, options.groom.params,
                         options.refine.max_points);
  run.arcs = c.arcs.size();
  run.input_points = c.groomed.plc.points.size();

  RefineOptions ro = options.refine;
  ro.progress = [&](const RefineProgress& p) {
    report(fmt::format("refine ({})", p.phase), p.vertices, p.queued);
  };
  report("refine", c.points.size(), 0);
  run.mesh = refine(c, run.facet_triangles, options.groom.params, ro, &run.stats);
  if (run.mesh.tets.empty()) {
    // Never answer an empty mesh as if it were one: the domain stage found no tetrahedron inside.
    const auto& d = run.stats.domain;
    throw std::runtime_error(fmt::format(
        "{}: the domain is empty ({} tetrahedra outside, {} in volume holes, {} flat on a facet, "
        "{} components): the facets do not enclose a volume in the tetrahedralization",
        run.file, d.outside, d.in_holes, d.flat_on_facet, d.components));
  }
  // Markers of facets from a B-rep face are named after it, as FreeCAD names faces.
  const Plc& plc = c.groomed.plc;
  for (const auto& f : plc.facets)
    if (f.source >= 0 && std::size_t(f.source) < plc.sources.size() &&
        plc.sources[std::size_t(f.source)].kind == SourceKind::brep_face) {
      const auto id = plc.sources[std::size_t(f.source)].id;
      run.mesh.marker_names[f.marker] = fmt::format("Face{}", id);
      run.marker_face[f.marker] = int(id);
    }

  // Quality of the mesh, and where the poor tetrahedra are.
  report("quality", run.mesh.points.size(), 0);
  std::vector<std::vector<Point3>> seg_points;
  for (const auto& gs : c.groomed.segments)
    seg_points.push_back(gs.points);
  const CollarRegion region = CollarRegion::of(plc, run.stats.sharp, seg_points);
  const CollarTetrahedra in_collar(region, plc, run.facet_triangles);
  const auto& p = run.mesh.points;
  for (const auto& t : run.mesh.tets) {
    const double r = robust_radius_edge_ratio(p[t[0]], p[t[1]], p[t[2]], p[t[3]]);
    run.max_radius_edge = std::max(run.max_radius_edge, r);
    run.min_dihedral_deg =
        std::min(run.min_dihedral_deg, min_dihedral_deg(p[t[0]], p[t[1]], p[t[2]], p[t[3]]));
    if (r <= run.mu) continue;
    ++run.above;
    const Point3 x = robust_circumcentre(p[t[0]], p[t[1]], p[t[2]], p[t[3]]);
    const Point3 centroid =
        geom::mul(0.25, geom::add(geom::add(p[t[0]], p[t[1]]), geom::add(p[t[2]], p[t[3]])));
    if (in_collar.contains(centroid, x)) ++run.above_in_collar;
  }

  run.seconds_total = since(t0);
  if (options.verify) {
    MeshCheckOptions mo;
    mo.mu = run.mu;
    mo.sliver_deg = options.refine.min_dihedral_deg > 0 ? options.refine.min_dihedral_deg : 5;
    mo.progress = [&](const char* check, std::size_t done, std::size_t total) {
      report(fmt::format("verify ({})", check), done, 0, total);
    };
    run.verdict = check_mesh(plc, run.facet_triangles, run.mesh, mo);
    run.verified = true;
  }
  run.plc = std::move(c.groomed.plc);
  return run;
}

exporters::BoundaryMidside boundary_midside(const MeshRun& run) {
  if (run.brep.empty()) return {};
  auto surfaces = std::make_shared<importers::BrepSurfaces>(run.brep);
  return [surfaces, faces = run.marker_face](std::int32_t marker, std::int32_t other,
                                             const Point3& a, const Point3& b) {
    const auto f = faces.find(marker), g = faces.find(other);
    if (f == faces.end() || g == faces.end()) return geom::mul(0.5, geom::add(a, b));
    return surfaces->midside(f->second, g->second, a, b);
  };
}

json to_json(const MeshRun& r) {
  json j;
  j["file"] = r.file;
  j["mu"] = r.mu;
  j["counts"] = {{"input_points", r.input_points},
                 {"groomed_points", r.groomed_points},
                 {"arcs", r.arcs},
                 {"vertices", r.mesh.points.size()},
                 {"tetrahedra", r.mesh.tets.size()},
                 {"boundary_triangles", r.mesh.triangles.size()},
                 {"regions", r.stats.domain.regions}};
  j["angles"] = {{"theta_star_deg", r.theta_star_deg},
                 {"theta11_deg", angle_json(r.angles.segment_segment)},
                 {"theta12_deg", angle_json(r.angles.segment_facet)},
                 {"theta22_deg", angle_json(r.angles.facet_facet)}};
  j["quality"] = {{"above_mu", r.above},
                  {"fraction_above_mu", r.fraction_above()},
                  {"above_mu_in_collar", r.above_in_collar},
                  {"max_radius_edge", r.max_radius_edge},
                  {"min_dihedral_deg", r.min_dihedral_deg}};
  j["refine"] = stats_json(r.stats);
  const auto& d = r.stats.domain;
  j["domain"] = {{"components", d.components},
                 {"flat_on_facet", d.flat_on_facet},
                 {"outside", d.outside},
                 {"in_holes", d.in_holes},
                 {"kept", d.kept},
                 {"seeds_outside", d.seeds_outside},
                 {"voids", d.voids}};
  j["seconds"] = {{"groom", r.seconds_groom}, {"mesh", r.seconds_total}};
  if (r.verified) {
    const auto& v = r.verdict;
    j["verify"] = {{"holds", v.holds()},
                   {"delaunay", v.delaunay.holds},
                   {"not_delaunay", v.delaunay.not_delaunay},
                   {"conformity", v.conformity.holds},
                   {"facets_failing", v.conformity.facets_failing},
                   {"segments_failing", v.conformity.segments_failing},
                   {"min_dihedral_deg", v.quality.min_dihedral_deg},
                   {"slivers", v.quality.slivers},
                   {"slivers_in_collar", v.quality.slivers_in_collar},
                   {"summary", v.summary()}};
  }
  return j;
}

} // namespace collarmesh::cli
