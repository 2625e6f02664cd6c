// Command line: `collarmesh mesh INPUT -o OUT`, the whole pipeline: import, groom (Theorem 4.2),
// collar (seed 4.3), refine (engine/refine), domain; writes the mesh and a one-line summary, or
// the full report with --json; --verify runs `collarmesh verify`'s check on the result.
#pragma once

#include "groom.hpp"

#include "collarmesh/mesh_check.hpp"
#include "collarmesh/refine.hpp"

#include <nlohmann/json.hpp>

#include <string>

namespace collarmesh::cli {

struct MeshOptions {
  GroomOptions groom; ///< input, parameters (mu among them), groom vertex guard, progress
  std::string output; ///< .mesh, .node (with .ele, .face), .vtu, .msh, .inp
  int order = 1;      ///< element order of the file: 1, or 2 (10-node tetrahedra)
  RefineOptions refine;
  bool verify = false;   ///< check the result as `collarmesh verify` does
  double time_limit = 0; ///< seconds from the start; 0: none. Past it the run stops (exit 8)
};

/// The whole subcommand; returns the exit code.
int mesh_command(MeshOptions options, bool json);

} // namespace collarmesh::cli
