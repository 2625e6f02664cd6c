// Exporters: second-order tetrahedra (see second_order.hpp).
#include "second_order.hpp"

#include <algorithm>
#include <unordered_map>

namespace collarmesh::exporters {

QuadraticMesh second_order(const TetMesh& m) {
  QuadraticMesh q;
  q.points = m.points;
  std::unordered_map<std::uint64_t, std::uint32_t> midside;
  midside.reserve(m.tets.size() * 2);
  auto node = [&](std::uint32_t a, std::uint32_t b) {
    const std::uint64_t key = (std::uint64_t(std::min(a, b)) << 32) | std::max(a, b);
    const auto [it, fresh] = midside.try_emplace(key, std::uint32_t(q.points.size()));
    if (fresh) {
      const Point3 &p = m.points[a], &r = m.points[b];
      q.points.push_back({(p.x + r.x) / 2, (p.y + r.y) / 2, (p.z + r.z) / 2});
    }
    return it->second;
  };
  q.tets.reserve(m.tets.size());
  for (const auto& t : m.tets) {
    std::array<std::uint32_t, 10> e{t[0], t[1], t[2], t[3]};
    for (std::size_t k = 0; k < kTetEdges.size(); ++k)
      e[4 + k] = node(t[std::size_t(kTetEdges[k][0])], t[std::size_t(kTetEdges[k][1])]);
    q.tets.push_back(e);
  }
  q.triangles.reserve(m.triangles.size());
  for (const auto& t : m.triangles)
    q.triangles.push_back({t[0], t[1], t[2], node(t[0], t[1]), node(t[1], t[2]), node(t[2], t[0])});
  return q;
}

} // namespace collarmesh::exporters
