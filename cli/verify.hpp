// Command line: `collarmesh verify INPUT MESH`, the judge of a mesh (ours or another mesher's)
// against the PLC of the input it was made from.
#pragma once

#include "inspect.hpp"

#include "collarmesh/mesh_check.hpp"

#include <nlohmann/json.hpp>

#include <functional>

#include <cstdio>
#include <string>

namespace collarmesh::cli {

struct VerifyOptions {
  InspectOptions inspect; ///< the input and how to read it
  std::string mesh;
  MeshCheckOptions check;
};

struct VerifyResult {
  InspectResult inspected;
  TetMesh mesh;
  MeshVerdict verdict;
  bool checked = false; ///< false when the input is not a valid PLC
  double seconds_read_mesh = 0;
};

/// A progress line for check_mesh on stderr ("verify (Delaunay): 41% of 5327651 tetrahedra, 12
/// s"), at most four times a second; the caller ends it with "\r\033[K".
std::function<void(const char*, std::size_t, std::size_t)> verify_progress_line();

/// Reads the input (as `inspect`) and the mesh, and checks one against the other. Throws
/// InputError for unreadable or malformed files.
VerifyResult run_verify(const VerifyOptions& options);

nlohmann::ordered_json to_json(const VerifyResult& r);
void print_text(const VerifyResult& r, std::FILE* out);

/// The whole subcommand; returns the exit code (0 when (a) and (b) hold, 6 when one fails).
int verify_command(VerifyOptions options, bool json);

} // namespace collarmesh::cli
