// Exporters: the tetrahedral mesh writers (see tet_mesh_writer.hpp).
#include "tet_mesh_writer.hpp"

#include "second_order.hpp"
#include "text_file.hpp"
#include "vtu_writer.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <stdexcept>

namespace collarmesh::exporters {

namespace {

std::string stem_of(const std::string& path) {
  const auto slash = path.find_last_of('/');
  const auto dot = path.find_last_of('.');
  return dot != std::string::npos && (slash == std::string::npos || dot > slash)
             ? path.substr(0, dot)
             : path;
}

std::string extension_of(const std::string& path) {
  const std::string stem = stem_of(path);
  std::string e = path.size() > stem.size() ? path.substr(stem.size() + 1) : std::string();
  std::transform(e.begin(), e.end(), e.begin(), [](unsigned char c) { return std::tolower(c); });
  return e;
}

} // namespace

void write_medit_mesh(const TetMesh& m, const std::string& path) {
  TextFile out(path);
  std::FILE* f = out.get();
  fmt::print(f, "MeshVersionFormatted 2\nDimension 3\n\nVertices\n{}\n", m.points.size());
  for (const auto& p : m.points)
    fmt::print(f, "{:.17g} {:.17g} {:.17g} 0\n", p.x, p.y, p.z);
  fmt::print(f, "\nTetrahedra\n{}\n", m.tets.size());
  for (std::size_t t = 0; t < m.tets.size(); ++t)
    fmt::print(f, "{} {} {} {} {}\n", m.tets[t][0] + 1, m.tets[t][1] + 1, m.tets[t][2] + 1,
               m.tets[t][3] + 1, m.tet_region.empty() ? 0 : m.tet_region[t]);
  if (!m.triangles.empty()) {
    fmt::print(f, "\nTriangles\n{}\n", m.triangles.size());
    for (std::size_t t = 0; t < m.triangles.size(); ++t)
      fmt::print(f, "{} {} {} {}\n", m.triangles[t][0] + 1, m.triangles[t][1] + 1,
                 m.triangles[t][2] + 1, m.triangle_marker.empty() ? 0 : m.triangle_marker[t]);
  }
  fmt::print(f, "\nEnd\n");
  out.close();
}

void write_tetgen_mesh(const TetMesh& m, const std::string& path) {
  const std::string stem = stem_of(path);
  OutputBatch batch; // the three files appear together
  {
    TextFile out(stem + ".node");
    fmt::print(out.get(), "# written by collarmesh\n{} 3 0 0\n", m.points.size());
    for (std::size_t i = 0; i < m.points.size(); ++i)
      fmt::print(out.get(), "{} {:.17g} {:.17g} {:.17g}\n", i, m.points[i].x, m.points[i].y,
                 m.points[i].z);
    out.close();
  }
  {
    TextFile out(stem + ".ele");
    const bool regions = !m.tet_region.empty();
    fmt::print(out.get(), "{} 4 {}\n", m.tets.size(), regions ? 1 : 0);
    for (std::size_t t = 0; t < m.tets.size(); ++t) {
      fmt::print(out.get(), "{} {} {} {} {}", t, m.tets[t][0], m.tets[t][1], m.tets[t][2],
                 m.tets[t][3]);
      if (regions) fmt::print(out.get(), " {}", m.tet_region[t]);
      fmt::print(out.get(), "\n");
    }
    out.close();
  }
  if (!m.triangles.empty()) {
    TextFile out(stem + ".face");
    const bool markers = !m.triangle_marker.empty();
    fmt::print(out.get(), "{} {}\n", m.triangles.size(), markers ? 1 : 0);
    for (std::size_t t = 0; t < m.triangles.size(); ++t) {
      fmt::print(out.get(), "{} {} {} {}", t, m.triangles[t][0], m.triangles[t][1],
                 m.triangles[t][2]);
      if (markers) fmt::print(out.get(), " {}", m.triangle_marker[t]);
      fmt::print(out.get(), "\n");
    }
    out.close();
  }
  batch.commit();
}

void write_vtu_mesh(const TetMesh& m, const std::string& path, int order,
                    const BoundaryMidside& midside) {
  const bool quadratic = order == 2;
  const QuadraticMesh q = quadratic ? second_order(m, midside) : QuadraticMesh{};
  VtuGrid g;
  g.points = quadratic ? q.points : m.points;
  std::vector<std::int64_t> region, marker;
  std::vector<double> ratio;
  for (std::size_t t = 0; t < m.tets.size(); ++t) {
    const auto& c = m.tets[t];
    if (quadratic)
      g.cells.push_back({VtkCell::quadratic_tetra, {q.tets[t].begin(), q.tets[t].end()}});
    else
      g.cells.push_back({VtkCell::tetra, {c[0], c[1], c[2], c[3]}});
    region.push_back(m.tet_region.empty() ? 0 : m.tet_region[t]);
    marker.push_back(-1);
    const double r =
        radius_edge_ratio(m.points[c[0]], m.points[c[1]], m.points[c[2]], m.points[c[3]]);
    ratio.push_back(std::isfinite(r) ? r : -1); // -1: a flat tetrahedron
  }
  for (std::size_t t = 0; t < m.triangles.size(); ++t) {
    const auto& c = m.triangles[t];
    if (quadratic)
      g.cells.push_back(
          {VtkCell::quadratic_triangle, {q.triangles[t].begin(), q.triangles[t].end()}});
    else
      g.cells.push_back({VtkCell::triangle, {c[0], c[1], c[2]}});
    region.push_back(-1);
    marker.push_back(m.triangle_marker.empty() ? 0 : m.triangle_marker[t]);
    ratio.push_back(-1);
  }
  g.cell_data = {{"region", region}, {"facet_marker", marker}};
  g.cell_reals = {{"radius_edge", ratio}};
  write_vtu(g, path);
}

void check_mesh_type(const std::string& path, int order) {
  const std::string e = extension_of(path);
  if (e != "mesh" && e != "node" && e != "ele" && e != "vtu" && e != "msh" && e != "inp")
    throw std::invalid_argument(fmt::format("{}: unknown mesh type '.{}'; collarmesh writes .mesh, "
                                            ".node (with .ele, .face), .vtu, .msh, .inp",
                                            path, e));
  if (order != 1 && order != 2)
    throw std::invalid_argument(fmt::format("{}: element order {} (1 or 2)", path, order));
  if (order == 2 && e != "vtu" && e != "msh" && e != "inp")
    throw std::invalid_argument(fmt::format(
        "{}: second-order tetrahedra are written to .inp, .msh and .vtu, not '.{}'", path, e));
}

void write_tet_mesh(const TetMesh& mesh, const std::string& path, int order,
                    const BoundaryMidside& midside) {
  check_mesh_type(path, order);
  const std::string e = extension_of(path);
  if (e == "mesh") return write_medit_mesh(mesh, path);
  if (e == "node" || e == "ele") return write_tetgen_mesh(mesh, path);
  if (e == "vtu") return write_vtu_mesh(mesh, path, order, midside);
  if (e == "msh") return write_gmsh_msh(mesh, path, order, midside);
  return write_abaqus_inp(mesh, path, order, midside);
}

} // namespace collarmesh::exporters
