// Python module `collarmesh` (pybind11): the meshing pipeline of `collarmesh mesh`
// (cli/pipeline.hpp) for Python callers, the FreeCAD workbench first among them. It meshes a
// file or a shape given as a BREP string and answers arrays and the report; the GIL is released
// while meshing, a progress callback is told where the run is, and a CancelToken (or the
// callback returning False) stops the run cleanly.
#include "pipeline.hpp"
#include "second_order.hpp"
#include "tet_mesh_writer.hpp"

#include "collarmesh/errors.hpp"

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <atomic>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <optional>
#include <string>

#include <unistd.h>

namespace py = pybind11;
using namespace collarmesh;

namespace {

/// Set from any thread (a GUI's cancel button) while another meshes.
struct CancelToken {
  std::atomic<bool> flag{false};
};

// The Python exceptions, made at import.
PyObject* g_error = nullptr;
PyObject* g_input_error = nullptr;
PyObject* g_limit_reached = nullptr;
PyObject* g_cancelled = nullptr;

/// Keyword options, as the CLI's `mesh` takes them.
cli::MeshOptions mesh_options(const std::string& file, const py::kwargs& kw, int& order,
                              std::string& output) {
  cli::MeshOptions o;
  o.groom.inspect.file = file;
  auto& p = o.groom.params;
  auto& read = o.groom.inspect.read;
  const std::map<std::string, double*> reals = {{"mu", &p.mu},
                                                {"max_edge", &o.refine.max_edge},
                                                {"max_size", &o.refine.max_edge},
                                                {"max_volume", &o.refine.max_volume},
                                                {"min_dihedral", &o.refine.min_dihedral_deg},
                                                {"deflection", &read.deflection},
                                                {"relative_deflection", &read.relative_deflection},
                                                {"angular_deflection", &read.angular_deflection},
                                                {"cad_timeout", &read.cad_timeout_seconds},
                                                {"beta", &p.beta},
                                                {"gamma_p", &p.gamma_p},
                                                {"gamma_e", &p.gamma_e},
                                                {"gamma_n", &p.gamma_n},
                                                {"phi", &p.phi_deg},
                                                {"alpha", &p.alpha_deg}};
  for (auto item : kw) {
    const auto key = item.first.cast<std::string>();
    const py::handle v = item.second;
    if (auto it = reals.find(key); it != reals.end())
      *it->second = v.cast<double>();
    else if (key == "weld_tolerance")
      o.groom.inspect.build.weld_tolerance = v.cast<double>();
    else if (key == "max_points")
      o.refine.max_points = v.cast<std::size_t>();
    else if (key == "order")
      order = v.cast<int>();
    else if (key == "output")
      output = v.is_none() ? std::string() : v.cast<std::string>();
    else if (key == "verify")
      o.verify = v.cast<bool>();
    else if (key != "progress" && key != "cancel")
      throw py::type_error("collarmesh.mesh: unknown option '" + key + "'");
  }
  if (order != 1 && order != 2) throw py::value_error("collarmesh.mesh: order must be 1 or 2");
  o.groom.max_points = o.refine.max_points;
  o.order = order;
  o.output = output;
  return o;
}

template <class T, std::size_t N>
py::array_t<std::int64_t> rows(const std::vector<std::array<T, N>>& v) {
  py::array_t<std::int64_t> a({v.size(), N});
  auto m = a.mutable_unchecked<2>();
  for (std::size_t i = 0; i < v.size(); ++i)
    for (std::size_t k = 0; k < N; ++k)
      m(py::ssize_t(i), py::ssize_t(k)) = std::int64_t(v[i][k]);
  return a;
}

py::array_t<double> point_rows(const std::vector<Point3>& v) {
  py::array_t<double> a({v.size(), std::size_t(3)});
  auto m = a.mutable_unchecked<2>();
  for (std::size_t i = 0; i < v.size(); ++i) {
    m(py::ssize_t(i), 0) = v[i].x;
    m(py::ssize_t(i), 1) = v[i].y;
    m(py::ssize_t(i), 2) = v[i].z;
  }
  return a;
}

py::array_t<std::int64_t> column(const std::vector<std::int32_t>& v) {
  py::array_t<std::int64_t> a(py::ssize_t(v.size()));
  auto m = a.mutable_unchecked<1>();
  for (std::size_t i = 0; i < v.size(); ++i)
    m(py::ssize_t(i)) = v[i];
  return a;
}

py::dict result_dict(const cli::MeshRun& run, int order, const exporters::BoundaryMidside& midside,
                     const std::string& warning) {
  py::dict d;
  const TetMesh& mesh = run.mesh;
  if (order == 2) {
    const auto q = exporters::second_order(mesh, midside);
    d["points"] = point_rows(q.points);
    d["tetrahedra"] = rows(q.tets);
    d["triangles"] = rows(q.triangles);
    d["midside_on_surface"] = q.moved.size();
    d["midside_moved_back"] = q.moved_back;
  } else {
    d["points"] = point_rows(mesh.points);
    d["tetrahedra"] = rows(mesh.tets);
    d["triangles"] = rows(mesh.triangles);
  }
  d["order"] = order;
  d["regions"] = column(mesh.tet_region);
  d["triangle_markers"] = column(mesh.triangle_marker);
  py::dict names;
  for (const auto& [marker, name] : mesh.marker_names)
    names[py::int_(marker)] = name;
  d["marker_names"] = names;
  py::dict report = py::module_::import("json").attr("loads")(cli::to_json(run).dump());
  py::list warnings;
  if (!warning.empty()) warnings.append(warning);
  report["warnings"] = warnings;
  d["report"] = report;
  return d;
}

/// Runs the pipeline on `file` without the GIL; progress and cancellation through `kw`. Errors
/// name the input `shown` where that is given (a BREP string's temporary file).
py::dict run(const std::string& file, const py::kwargs& kw, const std::string& shown = "") {
  int order = 1;
  std::string output;
  cli::MeshOptions options = mesh_options(file, kw, order, output);
  if (!output.empty()) {
    try {
      exporters::check_mesh_type(output, order);
    } catch (const std::invalid_argument& e) {
      throw py::value_error(e.what());
    }
  }
  py::object progress = kw.contains("progress") ? py::object(kw["progress"]) : py::none();
  CancelToken* token = nullptr;
  if (kw.contains("cancel") && !kw["cancel"].is_none()) token = kw["cancel"].cast<CancelToken*>();

  // A callback's own exception stops the run and is raised again once it has unwound.
  std::optional<py::error_already_set> callback_error;
  bool stopped_by_callback = false;
  cli::PipelineHooks hooks;
  if (!progress.is_none())
    hooks.progress = [&](const cli::PipelineProgress& p) {
      py::gil_scoped_acquire gil;
      try {
        py::dict info;
        info["stage"] = p.stage;
        info["points"] = p.points;
        info["queued"] = p.queued;
        info["total"] = p.total;
        info["seconds"] = p.seconds;
        py::object answer = progress(info);
        if (!answer.is_none() && !answer.cast<bool>()) stopped_by_callback = true;
      } catch (py::error_already_set& e) {
        callback_error.emplace(std::move(e));
      }
    };
  hooks.cancelled = [&] {
    return stopped_by_callback || callback_error.has_value() ||
           (token && token->flag.load(std::memory_order_relaxed));
  };

  // Raises `type` with `message`, the input named as the caller knows it.
  auto raise = [&](PyObject* type, std::string message) {
    for (std::size_t at = 0; !shown.empty() && (at = message.find(file, at)) != std::string::npos;
         at += shown.size())
      message.replace(at, file.size(), shown);
    py::gil_scoped_acquire gil;
    PyErr_SetString(type, message.c_str());
    throw py::error_already_set();
  };
  cli::MeshRun result;
  exporters::BoundaryMidside midside; // read from the B-rep once, for the file and the arrays
  {
    py::gil_scoped_release nogil;
    try {
      result = cli::run_mesh(options, hooks);
      if (order == 2) midside = cli::boundary_midside(result);
      if (!output.empty()) {
        result.mesh.file = output;
        exporters::write_tet_mesh(result.mesh, output, order, midside);
      }
    } catch (const cli::MeshCancelled& e) {
      if (!callback_error) raise(g_cancelled, file + ": " + e.what());
    } catch (const InputError& e) {
      raise(g_input_error, e.what());
    } catch (const cli::PlcInvalid& e) {
      const auto& issues = e.inspected.built.issues;
      raise(g_input_error, file + ": not a valid PLC (" + std::to_string(issues.size()) +
                               " problems); first: [" + issues.front().check + "] " +
                               issues.front().message);
    } catch (const GroomLimitReached& e) {
      raise(g_limit_reached, file + ": " + e.what());
    } catch (const CollarLimitReached& e) {
      raise(g_limit_reached, file + ": " + e.what());
    } catch (const RefineLimitReached& e) {
      raise(g_limit_reached, file + ": " + e.what());
    } catch (const std::invalid_argument& e) {
      raise(PyExc_ValueError, e.what());
    } catch (const py::error_already_set&) {
      throw;
    } catch (const std::exception& e) {
      raise(g_error, e.what());
    }
  }
  if (callback_error) throw *callback_error;
  return result_dict(result, order, midside, mu_warning(options.groom.params));
}

/// A BREP string meshed through a file of its own, which the CAD reader's child process reads.
py::dict run_brep(const std::string& brep, const py::kwargs& kw) {
  namespace fs = std::filesystem;
  std::string dir = (fs::temp_directory_path() / "collarmesh-XXXXXX").string();
  if (!::mkdtemp(dir.data()))
    throw std::runtime_error("collarmesh.mesh_brep: cannot make a temporary folder");
  const fs::path path = fs::path(dir) / "shape.brep";
  struct Cleanup {
    std::string dir;
    ~Cleanup() {
      std::error_code ec;
      fs::remove_all(dir, ec);
    }
  } cleanup{dir};
  {
    std::ofstream out(path, std::ios::binary);
    out << brep;
    if (!out) throw std::runtime_error("collarmesh.mesh_brep: cannot write " + path.string());
  }
  return run(path.string(), kw, "BREP string");
}

} // namespace

PYBIND11_MODULE(collarmesh, m) {
  m.doc() = "collarmesh: conforming Delaunay tetrahedral meshes of good quality for CAD parts, "
            "surface meshes and PLCs (after 'Robust three dimensional Delaunay refinement').";
  g_error = PyErr_NewException("collarmesh.Error", PyExc_RuntimeError, nullptr);
  g_input_error = PyErr_NewException("collarmesh.InputError", g_error, nullptr);
  g_limit_reached = PyErr_NewException("collarmesh.LimitReached", g_error, nullptr);
  g_cancelled = PyErr_NewException("collarmesh.Cancelled", g_error, nullptr);
  m.attr("Error") = py::handle(g_error);
  m.attr("InputError") = py::handle(g_input_error);
  m.attr("LimitReached") = py::handle(g_limit_reached);
  m.attr("Cancelled") = py::handle(g_cancelled);
  m.attr("__version__") = COLLARMESH_VERSION;

  py::class_<CancelToken>(m, "CancelToken",
                          "Stops a run of mesh() or mesh_brep() from any thread: pass it as "
                          "cancel=, call cancel(); the run raises collarmesh.Cancelled.")
      .def(py::init<>())
      .def("cancel", [](CancelToken& t) { t.flag = true; })
      .def_property_readonly("cancelled", [](const CancelToken& t) { return t.flag.load(); });

  static const char* kOptions = R"(
Options (keywords; the defaults are `collarmesh mesh`'s):
  mu=2.0            radius-edge bound (at most 2: termination is not guaranteed)
  max_edge=0        longest edge in the domain, 0: no bound (max_size is the same)
  max_volume=0      largest tetrahedron volume, 0: no bound
  min_dihedral=5    slivers below this angle (degrees) are tried after the quality phase
  max_points=5e6    vertex guard: raises LimitReached beyond it
  order=1           1: 4-node tetrahedra; 2: 10-node (midside nodes at the edges' midpoints,
                    on the true surface for curved faces and edges of CAD input)
  deflection=0      CAD: absolute chord deflection (0: relative_deflection of the diagonal)
  relative_deflection=0.002, angular_deflection=0.35, cad_timeout=600
  weld_tolerance, beta, gamma_p, gamma_e, gamma_n, phi, alpha   grooming (see --help)
  verify=False      check the mesh as `collarmesh verify` does; report["verify"]
  output=None       also write the mesh to this file (.mesh .node .vtu .msh .inp)
  progress=None     callable(info: dict with stage, points, queued, total, seconds);
                    return False to stop the run (Cancelled)
  cancel=None       a CancelToken
Returns a dict: points (n x 3), tetrahedra (m x 4, or m x 10 in VTK/Abaqus node order),
regions (m), triangles (k x 3 or k x 6) and triangle_markers (k) of the boundary,
marker_names {marker: "Face8"}, order, and report (the dict `collarmesh mesh --json` prints,
with "warnings": mu at most 2, ...).
Raises InputError (unreadable, malformed or invalid input), LimitReached, Cancelled, Error.)";
  m.def(
      "defaults",
      [] {
        const cli::MeshOptions o;
        const auto& p = o.groom.params;
        const auto& read = o.groom.inspect.read;
        py::dict d;
        d["mu"] = p.mu;
        d["max_edge"] = o.refine.max_edge;
        d["max_volume"] = o.refine.max_volume;
        d["min_dihedral"] = o.refine.min_dihedral_deg;
        d["max_points"] = o.refine.max_points;
        d["order"] = o.order;
        d["deflection"] = read.deflection;
        d["relative_deflection"] = read.relative_deflection;
        d["angular_deflection"] = read.angular_deflection;
        d["cad_timeout"] = read.cad_timeout_seconds;
        d["beta"] = p.beta;
        d["gamma_p"] = p.gamma_p;
        d["gamma_e"] = p.gamma_e;
        d["gamma_n"] = p.gamma_n;
        d["phi"] = p.phi_deg;
        d["alpha"] = p.alpha_deg;
        return d;
      },
      "defaults(): the options' defaults, as mesh() takes them (`collarmesh mesh`'s).");
  m.def(
      "mesh", [](const std::string& path, const py::kwargs& kw) { return run(path, kw); },
      py::arg("path"),
      (std::string("mesh(path, **options): mesh an input file (") + importers::known_extensions() +
       ").\n" + kOptions)
          .c_str());
  m.def("mesh_brep", &run_brep, py::arg("brep"),
        (std::string("mesh_brep(brep, **options): mesh a shape given as an OpenCASCADE BREP "
                     "string (FreeCAD: shape.exportBrepToString()).\n") +
         kOptions)
            .c_str());
}
