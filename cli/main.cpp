// Command line: `collarmesh`, the subcommands and the exit codes.
#include "groom.hpp"
#include "inspect.hpp"
#include "interrupt.hpp"
#include "mesh.hpp"
#include "report.hpp"
#include "verify.hpp"

#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include <cstdio>
#include <new>

#include <unistd.h>

using collarmesh::ExitCode;

namespace {

const char* kExitCodes = R"(Exit codes:
  0  success (for inspect: the file is a valid PLC)
  1  internal error in collarmesh (please report it)
  2  bad command line
  3  unreadable file: missing, not readable, unknown type, or its reader crashed
  4  malformed file: it breaks its format (file:line: what)
  5  invalid PLC: the file reads but violates Definition 2.1 (which elements, where)
  6  verdict failed: groom, an item of Theorem 4.2 does not hold on the groomed PLC; verify
     (and mesh --verify), the mesh is not Delaunay or does not conform to the input
  7  stopped at a limit: the vertex guard (--max-points, --max-vertices) ended the run
  8  stopped at the time limit (mesh --time-limit); nothing is written
  130, 143  interrupted by Ctrl-C (SIGINT) or SIGTERM; no output file is left, whole or in part)";

const char* kWeldHelp =
    "Points closer than this fraction of the diagonal are one point (default 1e-10; for "
    "coordinates read as 32-bit floats, at least 16 float roundings of the largest coordinate)";

// The options of import and PLC build every subcommand reading an input takes.
// The seed's parameters (DESIGN.md, "Parameters"); the engine rejects an inconsistent set and
// names the inequality that fails.
void add_parameter_options(CLI::App* sub, collarmesh::Parameters& p) {
  sub->add_option("--beta", p.beta, "Balance of adjacent non-end subsegments (Theorem 4.2 iii)")
      ->capture_default_str();
  sub->add_option("--gamma-p", p.gamma_p, "Isolation of input points (Theorem 4.2 v)")
      ->capture_default_str();
  sub->add_option("--gamma-e", p.gamma_e,
                  "Isolation of points between an end and a non-end subsegment (Theorem 4.2 iv)")
      ->capture_default_str();
  sub->add_option("--gamma-n", p.gamma_n,
                  "Isolation of points between non-end subsegments (Theorem 4.2 iv)")
      ->capture_default_str();
  sub->add_option("--phi", p.phi_deg, "Lens angle, degrees (Lemma 4.3)")->capture_default_str();
  sub->add_option("--alpha", p.alpha_deg, "Cap angle, degrees (Definition 4.4, Claim 4.6)")
      ->capture_default_str();
}

void add_import_options(CLI::App* sub, collarmesh::cli::InspectOptions& o, bool& merge,
                        bool& no_merge) {
  sub->add_option("--deflection", o.read.deflection,
                  "CAD: absolute chord deflection of curved faces and edges (default: relative)")
      ->check(CLI::NonNegativeNumber);
  sub->add_option("--relative-deflection", o.read.relative_deflection,
                  "CAD: chord deflection as a fraction of the bounding box diagonal")
      ->capture_default_str()
      ->check(CLI::Range(1e-7, 0.5));
  sub->add_option("--angular-deflection", o.read.angular_deflection,
                  "CAD: angular deflection of the tessellation, radians")
      ->capture_default_str()
      ->check(CLI::Range(0.01, 1.5));
  sub->add_option("--cad-timeout", o.read.cad_timeout_seconds,
                  "CAD: seconds after which the OpenCASCADE reader is stopped")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  sub->add_option("--weld-tolerance", o.build.weld_tolerance, kWeldHelp)
      ->check(CLI::Range(0.0, 1e-3));
  sub->add_option("--coplanar-tolerance", o.build.coplanar_tolerance,
                  "Planarity tolerance of facets and of the coplanar merge, fraction of the "
                  "diagonal (default 1e-9; for coordinates read as 32-bit floats, at least 64 "
                  "float roundings of the largest coordinate); merged facets' corners are moved "
                  "onto their planes")
      ->check(CLI::Range(0.0, 1e-3));
  sub->add_flag("--merge-coplanar", merge,
                "Merge adjacent coplanar polygons of one source into facets (default for "
                "surface meshes and CAD)");
  sub->add_flag("--no-merge-coplanar", no_merge,
                "Keep every input polygon a facet (default for TetGen files)");
  sub->add_flag("--allow-open", o.build.allow_open,
                "Accept a surface that does not close a volume");
}

int code(ExitCode c) {
  return static_cast<int>(c);
}

} // namespace

int main(int argc, char** argv) {
  collarmesh::cli::install_interrupt_handlers();
  CLI::App app{"collarmesh: conforming Delaunay tetrahedral meshes of CAD parts, surface meshes "
               "and PLCs, after \"Robust three dimensional Delaunay refinement\"."};
  app.footer(kExitCodes);
  app.require_subcommand(1);
  app.set_version_flag("--version", "collarmesh 0.1.0");

  collarmesh::cli::InspectOptions io;
  bool json = false;
  bool merge = false, no_merge = false;
  auto* inspect = app.add_subcommand(
      "inspect",
      "Read FILE, build and validate its PLC, and report counts, tolerances and angles.");
  inspect
      ->add_option("FILE", io.file,
                   std::string("Input: ") + collarmesh::importers::known_extensions())
      ->required();
  inspect->add_flag("--json", json, "Print the report as one JSON object");
  inspect->add_option("--write-plc", io.write_plc, "Write the PLC as a TetGen .poly file");
  add_import_options(inspect, io, merge, no_merge);
  inspect->add_option("--worst", io.worst, "How many of the smallest angles to list")
      ->capture_default_str();

  collarmesh::cli::GroomOptions go;
  auto* groom = app.add_subcommand(
      "groom",
      "Read FILE, build and validate its PLC, groom its segments (Theorem 4.2) and check the "
      "five items of the theorem: verdicts, C0, C1, Steiner points, moves, time.");
  groom
      ->add_option("FILE", go.inspect.file,
                   std::string("Input: ") + collarmesh::importers::known_extensions())
      ->required();
  groom->add_flag("--json", json, "Print the report as one JSON object");
  groom->add_option("--dump", go.dump,
                    "Write the groomed points and subsegments as a VTK .vtu file (ParaView)");
  groom->add_option("--dump-collar", go.dump_collar,
                    "Also build the collar (seed 4.3) on the groomed PLC and write its arcs "
                    "(polylines) and pieces (triangles) as a VTK .vtu file");
  groom
      ->add_option("--max-points", go.max_points,
                   "Vertex guard: stop (exit 7) when the groomed PLC would pass this many points")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  add_parameter_options(groom, go.params);
  add_import_options(groom, go.inspect, merge, no_merge);

  collarmesh::cli::VerifyOptions vo;
  auto* verify = app.add_subcommand(
      "verify", "Check MESH against INPUT's PLC: (a) Delaunay, with exact predicates, against "
                "every mesh vertex; (b) conformity to every facet and segment; (c) quality; "
                "(d) grading. Exit 0 when (a) and (b) hold.");
  verify
      ->add_option("INPUT", vo.inspect.file,
                   std::string("The input the mesh was made from: ") +
                       collarmesh::importers::known_extensions())
      ->required();
  verify->add_option("MESH", vo.mesh, "The mesh: .mesh (Medit), .node/.ele (TetGen)")->required();
  verify->add_flag("--json", json, "Print the report as one JSON object");
  verify->add_option("--mu", vo.check.mu, "Radius-edge bound the quality report counts against")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  verify
      ->add_option("--sliver-angle", vo.check.sliver_deg,
                   "The quality report counts tetrahedra with a dihedral angle below this "
                   "(degrees) as slivers")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 70.5));
  verify
      ->add_option("--on-tolerance", vo.check.on_tolerance,
                   "A mesh vertex within this fraction of the diagonal of a facet's plane or a "
                   "segment lies on it")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 1e-3));
  add_import_options(verify, vo.inspect, merge, no_merge);

  collarmesh::cli::MeshOptions mo;
  auto* mesh = app.add_subcommand(
      "mesh", "Mesh INPUT: groom (Theorem 4.2), collar (seed 4.3), Delaunay refinement to "
              "radius-edge mu outside the collar region, domain; write OUT and a one-line "
              "summary (vertices, tetrahedra, fraction above mu, time).");
  mesh->add_option("INPUT", mo.groom.inspect.file,
                   std::string("Input: ") + collarmesh::importers::known_extensions())
      ->required();
  mesh->add_option("-o,--output", mo.output,
                   "The mesh: .mesh (Medit), .node (TetGen .node/.ele/.face), .vtu (ParaView), "
                   ".msh (Gmsh 4.1), .inp (Abaqus, CalculiX)")
      ->required();
  mesh->add_option("--order", mo.order,
                   "Element order: 1 (4-node tetrahedra) or 2 (10-node, for .inp, .msh and .vtu; "
                   "midside nodes at the edges' midpoints, on the true surface for curved faces "
                   "of CAD input)")
      ->capture_default_str()
      ->check(CLI::Range(1, 2));
  mesh->add_flag("--json", json, "Print the full report as one JSON object");
  mesh->add_flag("--verify", mo.verify,
                 "Check the mesh as `collarmesh verify` does (exit 6 if not Delaunay or not "
                 "conforming)");
  mesh->add_option("--mu", mo.groom.params.mu,
                   "Radius-edge bound (termination is claimed above 2; at or below 2 a warning)")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  mesh->add_option("--max-edge", mo.refine.max_edge, "Longest edge in the domain (0: no bound)")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  mesh->add_option("--max-volume", mo.refine.max_volume,
                   "Largest tetrahedron volume (0: no bound; TetGen region seeds may set their "
                   "own)")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  mesh->add_option("--min-dihedral", mo.refine.min_dihedral_deg,
                   "Slivers: after the quality phase, tetrahedra with a dihedral angle below this "
                   "(degrees) are removed by the refinement's rules, outside the collar region "
                   "(0: not tried)")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 30.0));
  mesh->add_option("--max-points,--max-vertices", mo.refine.max_points,
                   "Vertex guard: stop (exit 7) when the mesh would pass this many vertices")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  mesh->add_option("--time-limit", mo.time_limit,
                   "Stop (exit 8, nothing written) when meshing has taken this many seconds "
                   "(0: no limit); checked about four times a second while grooming, refining "
                   "and verifying")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  add_parameter_options(mesh, mo.groom.params);
  add_import_options(mesh, mo.groom.inspect, merge, no_merge);

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int rc = app.exit(e);
    return rc == 0 ? 0 : code(ExitCode::usage);
  }
  if (merge && no_merge) {
    fmt::print(stderr, "collarmesh: --merge-coplanar and --no-merge-coplanar exclude each other\n");
    return code(ExitCode::usage);
  }
  for (auto* b : {&io.build, &go.inspect.build, &vo.inspect.build, &mo.groom.inspect.build}) {
    if (merge) b->merge_coplanar = true;
    if (no_merge) b->merge_coplanar = false;
  }

  try {
    if (inspect->parsed()) {
      const auto r = collarmesh::cli::run_inspect(io);
      if (json)
        std::puts(collarmesh::cli::to_json(r).dump(2).c_str());
      else
        collarmesh::cli::print_text(r, stdout);
      if (!r.valid()) return collarmesh::cli::report_invalid_plc(io.file, r);
      return 0;
    }
    if (verify->parsed()) return collarmesh::cli::verify_command(vo, json);
    if (mesh->parsed()) {
      mo.groom.progress = isatty(fileno(stderr)) != 0;
      mo.groom.max_points = mo.refine.max_points;
      return collarmesh::cli::mesh_command(mo, json);
    }
    if (groom->parsed()) {
      go.progress = isatty(fileno(stderr)) != 0;
      return collarmesh::cli::groom_command(go, json);
    }
  } catch (const collarmesh::InputError& e) {
    if (json) std::puts(collarmesh::cli::to_json(e).dump(2).c_str());
    fmt::print(stderr, "collarmesh: error: {}\n", e.what());
    return code(exit_code_of(e.kind()));
  } catch (const std::bad_alloc&) {
    fmt::print(stderr, "collarmesh: error: out of memory\n");
    return code(ExitCode::internal);
  } catch (const std::exception& e) {
    fmt::print(stderr, "collarmesh: internal error: {}\n", e.what());
    return code(ExitCode::internal);
  }
  return code(ExitCode::internal);
}
