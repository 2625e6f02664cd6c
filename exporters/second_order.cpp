// Exporters: second-order tetrahedra (see second_order.hpp).
#include "second_order.hpp"

#include <algorithm>
#include <unordered_map>

namespace collarmesh::exporters {

namespace {

std::uint64_t edge_key(std::uint32_t a, std::uint32_t b) {
  return (std::uint64_t(std::min(a, b)) << 32) | std::max(a, b);
}

double det3(const std::array<std::array<double, 3>, 3>& j) {
  return j[0][0] * (j[1][1] * j[2][2] - j[1][2] * j[2][1]) -
         j[0][1] * (j[1][0] * j[2][2] - j[1][2] * j[2][0]) +
         j[0][2] * (j[1][0] * j[2][1] - j[1][1] * j[2][0]);
}

// The Jacobian determinant of the 10-node tetrahedron `e` at barycentric point `l`.
double jacobian(const std::vector<Point3>& x, const std::array<std::uint32_t, 10>& e,
                const std::array<double, 4>& l) {
  // Gradients of the barycentric coordinates in the reference tetrahedron (xi, eta, zeta).
  static constexpr double dl[4][3] = {{-1, -1, -1}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  std::array<std::array<double, 3>, 3> j{};
  auto add = [&](const Point3& p, const double g[3]) {
    const double c[3] = {p.x, p.y, p.z};
    for (int a = 0; a < 3; ++a)
      for (int b = 0; b < 3; ++b)
        j[std::size_t(a)][std::size_t(b)] += c[a] * g[b];
  };
  for (std::size_t i = 0; i < 4; ++i) {
    double g[3];
    for (int b = 0; b < 3; ++b)
      g[b] = (4 * l[i] - 1) * dl[i][b];
    add(x[e[i]], g);
  }
  for (std::size_t k = 0; k < kTetEdges.size(); ++k) {
    const auto i = std::size_t(kTetEdges[k][0]), n = std::size_t(kTetEdges[k][1]);
    double g[3];
    for (int b = 0; b < 3; ++b)
      g[b] = 4 * (l[i] * dl[n][b] + l[n] * dl[i][b]);
    add(x[e[4 + k]], g);
  }
  return det3(j);
}

// Whether the curved element keeps a Jacobian of the straight one's sign and at least a tenth
// of its size at its corners and at the four Gauss points of C3D10 (where solvers check it).
bool well_shaped(const std::vector<Point3>& x, const std::array<std::uint32_t, 10>& e) {
  const Point3 &a = x[e[0]], &b = x[e[1]], &c = x[e[2]], &d = x[e[3]];
  const Point3 u = geom::sub(b, a), v = geom::sub(c, a), w = geom::sub(d, a);
  const double straight = geom::dot(geom::cross(u, v), w);
  constexpr double g1 = 0.5854101966249685, g2 = 0.1381966011250105;
  static constexpr std::array<std::array<double, 4>, 8> at = {{{1, 0, 0, 0},
                                                               {0, 1, 0, 0},
                                                               {0, 0, 1, 0},
                                                               {0, 0, 0, 1},
                                                               {g1, g2, g2, g2},
                                                               {g2, g1, g2, g2},
                                                               {g2, g2, g1, g2},
                                                               {g2, g2, g2, g1}}};
  for (const auto& l : at)
    if (!(jacobian(x, e, l) / straight >= 0.1)) return false;
  return true;
}

} // namespace

QuadraticMesh second_order(const TetMesh& m, const BoundaryMidside& on_boundary) {
  QuadraticMesh q;
  q.points = m.points;
  std::unordered_map<std::uint64_t, std::uint32_t> midside;
  midside.reserve(m.tets.size() * 2);
  // The boundary edges first, each with the markers on its two sides, so that a node shared
  // with the tetrahedra is placed once, where the boundary says.
  const bool markers = m.triangle_marker.size() == m.triangles.size();
  if (on_boundary && markers) {
    std::unordered_map<std::uint64_t, std::array<std::int32_t, 2>> sides;
    sides.reserve(m.triangles.size() * 2);
    std::vector<std::uint64_t> order;
    for (std::size_t t = 0; t < m.triangles.size(); ++t)
      for (int k = 0; k < 3; ++k) {
        const std::uint32_t a = m.triangles[t][std::size_t(k)];
        const std::uint32_t b = m.triangles[t][std::size_t((k + 1) % 3)];
        const std::int32_t mk = m.triangle_marker[t];
        const auto [it, fresh] = sides.try_emplace(edge_key(a, b), std::array{mk, mk});
        if (fresh)
          order.push_back(edge_key(a, b));
        else if (it->second[0] == it->second[1])
          it->second[1] = mk;
      }
    for (const std::uint64_t key : order) {
      const auto a = std::uint32_t(key >> 32), b = std::uint32_t(key & 0xffffffffu);
      const auto& s = sides[key];
      midside.emplace(key, std::uint32_t(q.points.size()));
      q.points.push_back(on_boundary(s[0], s[1], m.points[a], m.points[b]));
      const Point3 mid = geom::mul(0.5, geom::add(m.points[a], m.points[b]));
      if (!(q.points.back() == mid)) q.moved.push_back(std::uint32_t(q.points.size() - 1));
    }
  }
  auto node = [&](std::uint32_t a, std::uint32_t b) {
    const auto [it, fresh] = midside.try_emplace(edge_key(a, b), std::uint32_t(q.points.size()));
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
  if (q.moved.empty()) return q;

  // A moved node may fold a thin element (a sliver at the surface, a node moved across the
  // chord of a short edge): such an element's moved nodes go back to their edges' midpoints, and
  // again until every element around a moved node is well shaped. Nodes only ever go back, so
  // this ends.
  std::vector<char> is_moved(q.points.size(), 0);
  for (const auto n : q.moved)
    is_moved[n] = 1;
  std::vector<std::size_t> curved;
  for (std::size_t t = 0; t < q.tets.size(); ++t)
    for (std::size_t k = 4; k < 10; ++k)
      if (is_moved[q.tets[t][k]]) {
        curved.push_back(t);
        break;
      }
  for (bool changed = true; changed;) {
    changed = false;
    for (const std::size_t t : curved) {
      const auto& e = q.tets[t];
      if (well_shaped(q.points, e)) continue;
      for (std::size_t k = 0; k < kTetEdges.size(); ++k)
        if (is_moved[e[4 + k]]) {
          const Point3& a = q.points[e[std::size_t(kTetEdges[k][0])]];
          const Point3& b = q.points[e[std::size_t(kTetEdges[k][1])]];
          q.points[e[4 + k]] = geom::mul(0.5, geom::add(a, b));
          is_moved[e[4 + k]] = 0;
          ++q.moved_back;
          changed = true;
        }
    }
  }
  q.moved.erase(
      std::remove_if(q.moved.begin(), q.moved.end(), [&](std::uint32_t n) { return !is_moved[n]; }),
      q.moved.end());
  return q;
}

} // namespace collarmesh::exporters
