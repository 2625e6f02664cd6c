// Command line: `collarmesh groom`, import a file, groom its PLC (Theorem 4.2), check the five
// items of the theorem, report them; `--dump` writes the groomed points and subsegments as VTK.
#pragma once

#include "inspect.hpp"

#include "collarmesh/collar.hpp"
#include "collarmesh/groom.hpp"
#include "collarmesh/groom_check.hpp"
#include "collarmesh/parameters.hpp"

#include <nlohmann/json.hpp>

#include <cstdio>
#include <functional>
#include <string>

namespace collarmesh::cli {

/// Exit code of `groom` when a verdict of Theorem 4.2 fails (documented in main.cpp's footer).
constexpr int kExitGroomVerdictFailed = 6;

struct GroomOptions {
  InspectOptions inspect;
  Parameters params;
  std::string dump; ///< .vtu output; empty: none
  /// .vtu of the collar built on the groomed PLC (arcs as polylines, their pieces as
  /// triangles); empty: none.
  std::string dump_collar;
  std::size_t max_points = GroomControl{}.max_points; ///< the vertex guard
  bool progress = false;                              ///< a progress line on stderr while grooming
  /// Told instead of the progress line when set (the pipeline's hooks); may throw to stop.
  std::function<void(const GroomProgress&)> on_progress;
};

struct GroomResult {
  InspectResult inspected;
  bool groomed_ok = false; ///< false when the PLC is invalid (nothing groomed)
  GroomedPlc groomed;
  GroomStats stats;
  GroomVerdict verdict;
  double theta11_deg = 60; ///< the input's theta*_{1,1}, capped at 60
  double seconds_check = 0;
};

/// Runs run_inspect, then, for a valid PLC, groom and check_groomed. Throws InputError as
/// run_inspect does, std::invalid_argument for inconsistent parameters, GroomLimitReached at
/// the vertex guard.
GroomResult run_groom(const GroomOptions& options);

nlohmann::ordered_json to_json(const GroomResult& r);
void print_text(const GroomResult& r, std::FILE* out);

/// VTK XML UnstructuredGrid (ASCII): the points of P' (point data `kind`: 0 input point, 1 on a
/// segment) and the subsegments as VTK_LINE cells (cell data `segment`: input segment id).
/// The collar's: each arc as VTK_LINEs, its piece as VTK_TRIANGLEs (cell data `arc_kind`:
/// 0 cap, 1 join, 2 gate, 3 point; `facet`; `piece`: 0 the arc, 1 a triangle of its piece).
void write_vtu(const GroomedPlc& g, const std::string& path);
void write_collar_vtu(const CollaredPlc& c, const std::string& path);

/// The whole subcommand: runs, prints (JSON or text), dumps; returns the exit code.
int groom_command(const GroomOptions& options, bool json);

} // namespace collarmesh::cli
