// Command line: `collarmesh mesh` (see mesh.hpp).
#include "mesh.hpp"

#include "interrupt.hpp"
#include "pipeline.hpp"
#include "report.hpp"
#include "tet_mesh_writer.hpp"

#include <fmt/format.h>

#include <chrono>
#include <stdexcept>

namespace collarmesh::cli {

using json = nlohmann::ordered_json;

int mesh_command(MeshOptions options, bool as_json) {
  const auto t0 = std::chrono::steady_clock::now();
  const std::string warning = mu_warning(options.groom.params);
  if (!warning.empty()) fmt::print(stderr, "collarmesh: warning: {}\n", warning);
  const bool progress = options.groom.progress;
  const std::string& file = options.groom.inspect.file;
  try {
    exporters::check_mesh_type(options.output, options.order);
  } catch (const std::invalid_argument& e) {
    fmt::print(stderr, "collarmesh: error: {}\n", e.what());
    return static_cast<int>(ExitCode::usage);
  }
  PipelineHooks hooks;
  PipelineProgress last; // where the run was at its last report, for a stop's report
  hooks.progress = [&last, progress](const PipelineProgress& p) {
    last = p;
    if (!progress) return;
    if (p.total)
      fmt::print(stderr, "\r{}: {:.0f}% of {}, {:.0f} s \033[K", p.stage,
                 100.0 * double(p.points) / double(p.total), p.total, p.seconds);
    else if (p.queued)
      fmt::print(stderr, "\r{}: {} vertices, {} queued, {:.0f} s \033[K", p.stage, p.points,
                 p.queued, p.seconds);
    else
      fmt::print(stderr, "\r{}: {} points, {:.0f} s \033[K", p.stage, p.points, p.seconds);
    std::fflush(stderr);
  };
  // A limit past 1e9 s (30 years) is none, and would overflow the clock's nanoseconds.
  const bool timed = options.time_limit > 0 && options.time_limit < 1e9;
  const auto deadline = t0 + std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                                 std::chrono::duration<double>(timed ? options.time_limit : 0));
  auto past_deadline = [&] { return timed && std::chrono::steady_clock::now() >= deadline; };
  hooks.cancelled = [&] { return interrupt_signal() != 0 || past_deadline(); };
  auto end_line = [&] {
    if (progress) fmt::print(stderr, "\r\033[K");
  };
  // The vertex guard's stop, in the groom, after the collar or in the refinement: exit 7, the
  // report on stderr, and with --json the same as JSON on stdout.
  auto stopped_by_guard = [&](json where, const std::string& what) {
    end_line();
    if (as_json) {
      json j;
      j["file"] = file;
      where["reason"] = "vertex guard";
      where["max_points"] = options.refine.max_points;
      where["message"] = what;
      j["stopped"] = where;
      std::puts(j.dump(2).c_str());
    }
    fmt::print(stderr, "collarmesh: {}: {}. Raise --max-points to go on.\n", file, what);
    return static_cast<int>(ExitCode::limit_reached);
  };
  // Ctrl-C or the time limit, seen at a report: nothing is written. With --json the report of
  // where the run was goes to stdout as the vertex guard's does.
  auto stopped = [&](const std::string& stage) {
    end_line();
    const int signal = interrupt_signal();
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (as_json) {
      json j;
      j["file"] = file;
      j["stopped"] = {{"reason", signal ? "interrupted" : "time limit"},
                      {"stage", stage},
                      {"points", last.points},
                      {"seconds", seconds}};
      if (!signal) j["stopped"]["time_limit"] = options.time_limit;
      std::puts(j.dump(2).c_str());
    }
    if (signal) {
      fmt::print(stderr, "collarmesh: {}: interrupted during {}, at {} points; nothing written\n",
                 file, stage, last.points);
      return 128 + signal;
    }
    fmt::print(stderr,
               "collarmesh: {}: the time limit of {:g} s ended the run during {}, at {} points, "
               "after {:.1f} s; nothing written. Raise --time-limit to go on.\n",
               file, options.time_limit, stage, last.points, seconds);
    return static_cast<int>(ExitCode::time_limit);
  };
  MeshRun run;
  try {
    const InterruptPolled polled;
    run = run_mesh(options, hooks);
  } catch (const MeshCancelled& e) {
    return stopped(e.stage());
  } catch (const std::invalid_argument& e) {
    end_line();
    fmt::print(stderr, "collarmesh: error: inconsistent parameters: {}\n", e.what());
    return static_cast<int>(ExitCode::usage);
  } catch (const PlcInvalid& e) {
    end_line();
    return report_invalid_plc(file, e.inspected);
  } catch (const GroomVerdictFailed& e) {
    end_line();
    fmt::print(stderr, "collarmesh: error: {}", e.what());
    return kExitGroomVerdictFailed;
  } catch (const GroomLimitReached& e) {
    return stopped_by_guard({{"stage", "groom"}, {"points", e.points()}}, e.what());
  } catch (const CollarLimitReached& e) {
    return stopped_by_guard({{"stage", "collar"}, {"points", e.points()}}, e.what());
  } catch (const RefineLimitReached& e) {
    return stopped_by_guard({{"stage", "refine"},
                             {"points", e.points()},
                             {"where", {e.where().x, e.where().y, e.where().z}}},
                            e.what());
  } catch (...) {
    end_line();
    throw;
  }
  // From here a signal ends the process at once (removing what is half written); one that came
  // after the run's last check still means nothing is written.
  if (interrupt_signal()) return stopped(last.stage);
  end_line();
  run.mesh.file = options.output;
  exporters::write_tet_mesh(run.mesh, options.output, options.order,
                            options.order == 2 ? boundary_midside(run)
                                               : exporters::BoundaryMidside{});
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

  if (as_json) {
    json j = to_json(run);
    j["output"] = options.output;
    j["seconds"]["total"] = seconds;
    std::puts(j.dump(2).c_str());
  } else {
    fmt::print("{}: {} vertices, {} tetrahedra, {:.3g}% above mu = {:g} ({} of {} in the collar "
               "region), least dihedral angle {:.3g} deg, {:.2f} s -> {}\n",
               file, run.mesh.points.size(), run.mesh.tets.size(), 100 * run.fraction_above(),
               run.mu, run.above_in_collar, run.above, run.min_dihedral_deg, seconds,
               options.output);
    if (options.verify) fmt::print("{}", run.verdict.summary());
  }
  if (options.verify && !run.verdict.holds()) {
    fmt::print(stderr, "collarmesh: error: {}: the mesh fails its verdict:\n{}", options.output,
               run.verdict.summary());
    return kExitGroomVerdictFailed;
  }
  return 0;
}

} // namespace collarmesh::cli
