// Import stage: points of planar facets put onto their planes (see plane_snap.hpp).
#include "plane_snap.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <tuple>

namespace collarmesh::importers {

using geom::add;
using geom::cross;
using geom::dot;
using geom::mul;
using geom::norm;

SnapResult snap_to_planes(std::vector<Point3>& points,
                          const std::vector<std::vector<PlaneEquation>>& planes_of,
                          const std::vector<double>& tolerance) {
  SnapResult result;
  // The Gram determinant of unit normals: 0 when they are dependent.
  auto gram_det = [](const std::vector<Point3>& m) {
    if (m.size() == 1) return 1.0;
    if (m.size() == 2) {
      const double d = dot(m[0], m[1]);
      return 1 - d * d;
    }
    return std::pow(dot(m[0], cross(m[1], m[2])), 2);
  };
  const std::vector<Point3> before = points;
  std::vector<double> move(points.size(), 0); // each point's move, 0 where it stays
  std::vector<Point3> n;
  std::vector<double> c;
  for (std::size_t p = 0; p < points.size() && p < planes_of.size(); ++p) {
    if (planes_of[p].empty()) continue;
    // Two choices of at most three independent planes to put the point on exactly: the first
    // ones in their order, and the best-conditioned ones (each next plane the one that leaves
    // the chosen normals farthest from dependent); of the two, the one that leaves the point
    // nearer to all of its planes. In their order, two nearly parallel planes may come before a
    // third across them, and their line is ill-conditioned (cgal/mpi.off: point 18 lies on the
    // bottom quads 41 and 42, 0.16 degrees apart, and on the sides 44 and 48; put on 41, 42 and 44
    // it was far off 48, and both sides were split into needles of 0.0099 degrees).
    const Point3 q = points[p];
    const auto& planes = planes_of[p];
    // The Gram determinant of the chosen planes' normals, with plane `extra` too if given.
    auto conditioning = [&](const std::vector<std::size_t>& chosen,
                            std::size_t extra = std::size_t(-1)) {
      n.clear();
      for (std::size_t k : chosen)
        n.push_back(planes[k].n);
      if (extra != std::size_t(-1)) n.push_back(planes[extra].n);
      return gram_det(n);
    };
    auto in_order = [&] {
      std::vector<std::size_t> chosen;
      for (std::size_t i = 0; i < planes.size() && chosen.size() < 3; ++i)
        if (conditioning(chosen, i) >= 1e-8) chosen.push_back(i);
      return chosen;
    };
    auto best_conditioned = [&] {
      std::vector<std::size_t> chosen;
      std::vector<char> used(planes.size(), 0);
      while (chosen.size() < 3) {
        std::size_t best = planes.size();
        double best_det = 1e-8;
        for (std::size_t i = 0; i < planes.size(); ++i)
          if (const double g = used[i] ? 0 : conditioning(chosen, i); g > best_det) {
            best_det = g;
            best = i;
          }
        if (best == planes.size()) break;
        used[best] = 1;
        chosen.push_back(best);
      }
      return chosen;
    };
    // The smallest move d with n_i . (q + d) = c_i on the chosen planes: d = sum lambda_i n_i,
    // G lambda = r.
    auto solve = [&](const std::vector<std::size_t>& chosen) {
      n.clear();
      c.clear();
      for (std::size_t k : chosen) {
        n.push_back(planes[k].n);
        c.push_back(planes[k].c);
      }
      std::array<double, 3> r{};
      for (std::size_t i = 0; i < n.size(); ++i)
        r[i] = c[i] - dot(n[i], q);
      Point3 d{0, 0, 0};
      if (n.size() == 3) {
        const Point3 a = cross(n[1], n[2]), b = cross(n[2], n[0]), e = cross(n[0], n[1]);
        const double det = dot(n[0], a);
        d = {(r[0] * a.x + r[1] * b.x + r[2] * e.x) / det,
             (r[0] * a.y + r[1] * b.y + r[2] * e.y) / det,
             (r[0] * a.z + r[1] * b.z + r[2] * e.z) / det};
      } else {
        std::array<double, 2> lambda{r[0], 0};
        if (n.size() == 2) {
          const double g = dot(n[0], n[1]), det = 1 - g * g;
          lambda = {(r[0] - g * r[1]) / det, (r[1] - g * r[0]) / det};
        }
        for (std::size_t i = 0; i < n.size(); ++i)
          d = add(d, mul(lambda[i], n[i]));
      }
      return d;
    };
    auto farthest_plane = [&](const Point3& x) {
      double worst = 0;
      for (const PlaneEquation& e : planes)
        worst = std::max(worst, std::fabs(dot(e.n, x) - e.c));
      return worst;
    };
    // The other choice is tried only where the first is ill-conditioned (below 1e-4: chosen
    // planes within about 0.6 degrees of dependent). Elsewhere the nearer choice is not the
    // better one for the facets' splits that follow: always taking it gives
    // cgal/double-torus-example.off one more split and theta* 0.83 degrees against 1.79.
    const std::vector<std::size_t> first = in_order();
    Point3 d = solve(first);
    if (conditioning(first) < 1e-4) {
      const std::vector<std::size_t> other = best_conditioned();
      if (other != first) {
        const Point3 d_other = solve(other);
        if (farthest_plane(add(q, d_other)) < farthest_plane(add(q, d))) d = d_other;
      }
    }
    const double m = norm(d);
    if (m == 0) continue;
    // A plane left out (nearly parallel to the chosen ones, or to their line) must not end
    // farther from the point than it was: the facet it bounds would lose its planarity.
    const Point3 moved = add(q, d);
    const bool worse = std::any_of(planes_of[p].begin(), planes_of[p].end(), [&](const auto& e) {
      const double slack = 8 * std::numeric_limits<double>::epsilon() * (norm(q) + std::fabs(e.c));
      return std::fabs(dot(e.n, moved) - e.c) > std::fabs(dot(e.n, q) - e.c) + slack;
    });
    if (m > tolerance[p] || worse) {
      ++result.refused;
      continue;
    }
    points[p] = moved;
    move[p] = m;
  }
  // A move must not put a point where another one is, when they were apart: two corners of a
  // segment or a facet would coincide (fuzz_read_off: two points 1e-6 apart along a facet's
  // normal, less than its planarity tolerance, put onto its plane made a segment of no length,
  // which CGAL's segment-triangle intersection does not take). Such moves are taken back, until
  // none is left: where all are, the points are as they came, apart.
  std::vector<std::size_t> order(points.size());
  // With no move there is nothing to take back (the rounds of the flatness pass call this once
  // per round, each time for all the points).
  for (bool again = std::any_of(move.begin(), move.end(), [](double m) { return m > 0; }); again;) {
    again = false;
    for (std::size_t i = 0; i < order.size(); ++i)
      order[i] = i;
    std::sort(order.begin(), order.end(), [&](std::size_t i, std::size_t j) {
      return std::tie(points[i].x, points[i].y, points[i].z) <
             std::tie(points[j].x, points[j].y, points[j].z);
    });
    for (std::size_t i = 0; i < order.size();) {
      std::size_t j = i + 1;
      bool apart_before = false;
      while (j < order.size() && points[order[j]] == points[order[i]]) {
        apart_before = apart_before || !(before[order[j]] == before[order[i]]);
        ++j;
      }
      if (apart_before)
        for (std::size_t k = i; k < j; ++k)
          if (move[order[k]] > 0) {
            points[order[k]] = before[order[k]];
            move[order[k]] = 0;
            ++result.refused;
            again = true;
          }
      i = j;
    }
  }
  for (double m : move)
    if (m > 0) {
      result.largest = std::max(result.largest, m);
      ++result.moved;
    }
  return result;
}

} // namespace collarmesh::importers
