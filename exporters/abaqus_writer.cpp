// Exporters: Abaqus / CalculiX .inp: nodes, C3D4 or C3D10 elements in an element set per region,
// and per facet marker a node set and an element-face surface named after it (its B-rep face
// where there is one), which is what a CalculiX job's boundary conditions and loads refer to.
#include "tet_mesh_writer.hpp"

#include "second_order.hpp"
#include "text_file.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <map>

namespace collarmesh::exporters {

namespace {

// Abaqus' faces of a tetrahedron, by the corner off them: corner 4 off S1 (1-2-3), 3 off S2
// (1-4-2), 1 off S3 (2-4-3), 2 off S4 (3-4-1).
int face_number(int corner_off) {
  static constexpr int face_of[4] = {3, 4, 2, 1};
  return face_of[corner_off];
}

// Data lines of at most 16 entries, as CalculiX reads them.
void print_ids(std::FILE* f, const std::vector<std::size_t>& ids) {
  for (std::size_t i = 0; i < ids.size(); ++i)
    fmt::print(f, "{}{}", ids[i], (i + 1) % 16 == 0 || i + 1 == ids.size() ? ",\n" : ", ");
}

} // namespace

void write_abaqus_inp(const TetMesh& m, const std::string& path, int order,
                      const BoundaryMidside& midside) {
  const bool quadratic = order == 2;
  const QuadraticMesh q = quadratic ? second_order(m, midside) : QuadraticMesh{};
  const std::vector<Point3>& points = quadratic ? q.points : m.points;

  TextFile out(path);
  std::FILE* f = out.get();
  fmt::print(f, "** written by collarmesh: {} nodes, {} tetrahedra ({}), {} boundary triangles\n",
             points.size(), m.tets.size(), quadratic ? "C3D10" : "C3D4", m.triangles.size());
  fmt::print(f, "*NODE, NSET=NALL\n");
  for (std::size_t i = 0; i < points.size(); ++i)
    fmt::print(f, "{}, {:.17g}, {:.17g}, {:.17g}\n", i + 1, points[i].x, points[i].y, points[i].z);

  const Groups regions = tets_by_region(m);
  for (const auto& [region, tets] : regions) {
    fmt::print(f, "*ELEMENT, TYPE={}, ELSET={}\n", quadratic ? "C3D10" : "C3D4",
               region_name(region));
    for (auto t : tets) {
      fmt::print(f, "{}", t + 1);
      if (quadratic)
        for (auto v : q.tets[t])
          fmt::print(f, ", {}", v + 1);
      else
        for (auto v : m.tets[t])
          fmt::print(f, ", {}", v + 1);
      fmt::print(f, "\n");
    }
  }
  if (!m.tets.empty()) fmt::print(f, "*ELSET, ELSET=EALL, GENERATE\n1, {}, 1\n", m.tets.size());

  const Groups markers = triangles_by_marker(m);
  const auto owner = triangle_tets(m);
  for (const auto& [marker, tris] : markers) {
    const std::string name = marker_name(m, marker);
    std::vector<std::size_t> nodes;
    for (auto t : tris) {
      for (auto v : m.triangles[t])
        nodes.push_back(v + 1);
      if (quadratic)
        for (int k = 3; k < 6; ++k)
          nodes.push_back(q.triangles[t][std::size_t(k)] + 1);
    }
    std::sort(nodes.begin(), nodes.end());
    nodes.erase(std::unique(nodes.begin(), nodes.end()), nodes.end());
    fmt::print(f, "*NSET, NSET={}\n", name);
    print_ids(f, nodes);
    fmt::print(f, "*SURFACE, NAME={}_S, TYPE=ELEMENT\n", name);
    for (auto t : tris)
      if (owner[t][0] >= 0)
        fmt::print(f, "{}, S{}\n", owner[t][0] + 1, face_number(int(owner[t][1])));
  }
  out.close();
}

} // namespace collarmesh::exporters
