// Exporters: Gmsh .msh 4.1 (ASCII), with a volume entity and physical group per region and a
// surface entity and physical group per facet marker, so that a solver reading the file (or
// FreeCAD's FEM, or gmsh itself) finds the regions and the boundary faces by name.
#include "tet_mesh_writer.hpp"

#include "second_order.hpp"
#include "text_file.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <map>

namespace collarmesh::exporters {

namespace {

struct Box {
  double lo[3] = {HUGE_VAL, HUGE_VAL, HUGE_VAL}, hi[3] = {-HUGE_VAL, -HUGE_VAL, -HUGE_VAL};
  void add(const Point3& p) {
    const double c[3] = {p.x, p.y, p.z};
    for (int i = 0; i < 3; ++i)
      lo[i] = std::min(lo[i], c[i]), hi[i] = std::max(hi[i], c[i]);
  }
};

} // namespace

void write_gmsh_msh(const TetMesh& m, const std::string& path, int order,
                    const BoundaryMidside& midside) {
  const bool quadratic = order == 2;
  const QuadraticMesh q = quadratic ? second_order(m, midside) : QuadraticMesh{};
  const std::vector<Point3>& points = quadratic ? q.points : m.points;
  const int per_tet = quadratic ? 10 : 4, per_tri = quadratic ? 6 : 3;
  auto tet_node = [&](std::size_t t, int k) {
    // Gmsh's 10-node tetrahedron lists the last two edges as (2,3), (1,3).
    static constexpr int gmsh_of_vtk[10] = {0, 1, 2, 3, 4, 5, 6, 7, 9, 8};
    return quadratic ? q.tets[t][std::size_t(gmsh_of_vtk[k])] : m.tets[t][std::size_t(k)];
  };
  auto tri_node = [&](std::size_t t, int k) {
    return quadratic ? q.triangles[t][std::size_t(k)] : m.triangles[t][std::size_t(k)];
  };

  // Entities: one volume per region, one surface per marker, tags from 1 in sorted order.
  const Groups regions = tets_by_region(m);
  const Groups markers = triangles_by_marker(m);

  TextFile out(path);
  std::FILE* f = out.get();
  fmt::print(f, "$MeshFormat\n4.1 0 8\n$EndMeshFormat\n");
  fmt::print(f, "$PhysicalNames\n{}\n", regions.size() + markers.size());
  int tag = 0;
  for (const auto& r : regions)
    fmt::print(f, "3 {} \"{}\"\n", ++tag, region_name(r.first));
  tag = 0;
  for (const auto& s : markers)
    fmt::print(f, "2 {} \"{}\"\n", ++tag, marker_name(m, s.first));
  fmt::print(f, "$EndPhysicalNames\n");

  fmt::print(f, "$Entities\n0 0 {} {}\n", markers.size(), regions.size());
  // Each entity: its tag, its box, its one physical group (of the same tag), no boundary.
  auto entities = [&](const Groups& groups, const auto& corners_of) {
    int tag = 0;
    for (const auto& group : groups) {
      Box b;
      for (auto e : group.second)
        for (auto v : corners_of(e))
          b.add(m.points[v]);
      ++tag;
      fmt::print(f, "{} {:.17g} {:.17g} {:.17g} {:.17g} {:.17g} {:.17g} 1 {} 0\n", tag, b.lo[0],
                 b.lo[1], b.lo[2], b.hi[0], b.hi[1], b.hi[2], tag);
    }
  };
  entities(markers, [&](std::size_t t) { return m.triangles[t]; });
  entities(regions, [&](std::size_t t) { return m.tets[t]; });
  fmt::print(f, "$EndEntities\n");

  // Nodes, all in one block on the first volume (tags 1..n, in the mesh's order).
  const std::size_t n = points.size();
  fmt::print(f, "$Nodes\n1 {} 1 {}\n3 1 0 {}\n", n, n, n);
  for (std::size_t i = 0; i < n; ++i)
    fmt::print(f, "{}\n", i + 1);
  for (const auto& p : points)
    fmt::print(f, "{:.17g} {:.17g} {:.17g}\n", p.x, p.y, p.z);
  fmt::print(f, "$EndNodes\n");

  // Elements: tetrahedra numbered 1..T as in the mesh, then triangles T+1.., one block per
  // entity.
  const std::size_t total = m.tets.size() + m.triangles.size();
  fmt::print(f, "$Elements\n{} {} 1 {}\n", regions.size() + markers.size(), total, total);
  tag = 0;
  for (const auto& r : regions) {
    fmt::print(f, "3 {} {} {}\n", ++tag, quadratic ? 11 : 4, r.second.size());
    for (auto t : r.second) {
      fmt::print(f, "{}", t + 1);
      for (int k = 0; k < per_tet; ++k)
        fmt::print(f, " {}", tet_node(t, k) + 1);
      fmt::print(f, "\n");
    }
  }
  tag = 0;
  for (const auto& s : markers) {
    fmt::print(f, "2 {} {} {}\n", ++tag, quadratic ? 9 : 2, s.second.size());
    for (auto t : s.second) {
      fmt::print(f, "{}", m.tets.size() + t + 1);
      for (int k = 0; k < per_tri; ++k)
        fmt::print(f, " {}", tri_node(t, k) + 1);
      fmt::print(f, "\n");
    }
  }
  fmt::print(f, "$EndElements\n");
  out.close();
}

} // namespace collarmesh::exporters
