// The meshing pipeline as one call: import, groom (Theorem 4.2), collar (seed 4.3), refine and
// domain (engine/refine, engine/domain), then the quality summary of the result and, on
// request, `verify`'s check. `collarmesh mesh` (mesh.cpp) and the Python module (python/) both
// run it; neither writes files nor prints here: the caller decides what to say.
#pragma once

#include "groom.hpp"
#include "mesh.hpp"
#include "second_order.hpp"

#include "collarmesh/mesh_check.hpp"
#include "collarmesh/refine.hpp"

#include <nlohmann/json.hpp>

#include <functional>
#include <map>
#include <stdexcept>
#include <string>

namespace collarmesh::cli {

/// Where a run is: `stage` is "groom", "refine (conform)", "refine (quality)", ... or "verify";
/// `points` the vertices so far, `queued` the elements waiting (refinement only).
struct PipelineProgress {
  std::string stage;
  std::size_t points = 0;
  std::size_t queued = 0;
  std::size_t total = 0; ///< verify: the elements its check goes through (`points` are done)
  double seconds = 0;    ///< since the run started
};

struct PipelineHooks {
  /// About four times a second while grooming and refining, and once at each stage's start.
  std::function<void(const PipelineProgress&)> progress;
  /// Polled wherever progress is reported and between stages; true ends the run with
  /// MeshCancelled. Called from the meshing thread.
  std::function<bool()> cancelled;
};

/// The run was cancelled through PipelineHooks::cancelled; nothing of it is kept.
class MeshCancelled : public std::runtime_error {
public:
  explicit MeshCancelled(const std::string& stage)
      : std::runtime_error("cancelled during " + stage), stage_(stage) {}
  const std::string& stage() const { return stage_; }

private:
  std::string stage_;
};

/// The input reads but is not a valid PLC (Definition 2.1); `inspected` says why.
class PlcInvalid : public std::runtime_error {
public:
  explicit PlcInvalid(InspectResult r)
      : std::runtime_error(r.built.issues.empty()
                               ? "invalid PLC"
                               : "invalid PLC: " + r.built.issues.front().message),
        inspected(std::move(r)) {}
  InspectResult inspected;
};

/// An item of Theorem 4.2 fails on the groomed PLC (a bug or parameters out of range).
class GroomVerdictFailed : public std::runtime_error {
public:
  using std::runtime_error::runtime_error;
};

/// What a run made: the mesh and everything its report says.
struct MeshRun {
  std::string file;
  double mu = 2;
  double theta_star_deg = 60; ///< the input's smallest angle, capped at 60 (angles.hpp)
  AngleReport angles;
  Plc plc; ///< the groomed PLC, which `verify` checks the mesh against
  std::vector<std::vector<std::array<PointId, 3>>> facet_triangles;
  std::size_t input_points = 0, groomed_points = 0, arcs = 0;
  TetMesh mesh; ///< with region ids, boundary triangles, markers and their B-rep face names
  RefineStats stats;
  /// Quality of the mesh: tetrahedra above mu, those of them in the collar region, the largest
  /// radius-edge ratio and the least dihedral angle.
  std::size_t above = 0, above_in_collar = 0;
  double max_radius_edge = 0, min_dihedral_deg = 180;
  double fraction_above() const {
    return mesh.tets.empty() ? 0 : double(above) / double(mesh.tets.size());
  }
  /// CAD input: the B-rep its facets come from (SurfaceSoup::brep), and the B-rep face of each
  /// facet marker, for second-order nodes on the true surface (boundary_midside).
  std::string brep;
  std::map<std::int32_t, int> marker_face;
  bool verified = false;
  MeshVerdict verdict; ///< when `verified`
  double seconds_groom = 0;
  double seconds_total = 0; ///< to the mesh and its quality summary, without verify
};

/// Runs the pipeline on `options` (its `output` and `order` are not used here). Throws
/// InputError (unreadable, malformed), PlcInvalid, std::invalid_argument (inconsistent
/// parameters), GroomLimitReached, CollarLimitReached, RefineLimitReached (the vertex guard),
/// GroomVerdictFailed, MeshCancelled, and std::runtime_error when the domain is empty.
MeshRun run_mesh(const MeshOptions& options, const PipelineHooks& hooks = {});

/// Where the boundary midside nodes of 10-node tetrahedra go for `run`'s mesh: on the true
/// surface of curved B-rep faces and edges for CAD input (importers/brep_surfaces.hpp; the
/// function keeps the B-rep it reads), at the edges' midpoints otherwise (an empty function).
exporters::BoundaryMidside boundary_midside(const MeshRun& run);

/// The report `mesh --json` prints (without "output" and the total time, which the caller knows).
nlohmann::ordered_json to_json(const MeshRun& run);

} // namespace collarmesh::cli
