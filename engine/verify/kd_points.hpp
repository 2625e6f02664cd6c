// Verify stage, private: points in a CGAL Kd_tree, found in balls. The checks gather candidates
// here and measure each one themselves, so a fuzzy search that returns a few too many is fine.
#pragma once

#include "collarmesh/geometry.hpp"

#include <CGAL/Fuzzy_sphere.h>
#include <CGAL/Kd_tree.h>
#include <CGAL/Orthogonal_k_neighbor_search.h>
#include <CGAL/Search_traits.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <iterator>
#include <vector>

namespace collarmesh::verify_detail {

/// A point of a Kd_tree: coordinates and the index of the point in its caller's list.
struct KPoint {
  double c[3];
  std::uint32_t id;
};
struct KCoords {
  using result_type = const double*;
  const double* operator()(const KPoint& p) const { return p.c; }
  const double* operator()(const KPoint& p, int) const { return p.c + 3; }
};
using KTraits = CGAL::Search_traits<double, KPoint, const double*, KCoords, CGAL::Dimension_tag<3>>;
using KTree = CGAL::Kd_tree<KTraits>;
using KSphere = CGAL::Fuzzy_sphere<KTraits>;

inline KPoint kpoint(const Point3& x, std::uint32_t id = 0) {
  return {{x.x, x.y, x.z}, id};
}

/// Fills `tree` with `pts`, ids their indices (a Kd_tree can be neither copied nor moved).
inline void fill(KTree& tree, const std::vector<Point3>& pts) {
  std::vector<KPoint> k;
  k.reserve(pts.size());
  for (std::size_t i = 0; i < pts.size(); ++i)
    k.push_back(kpoint(pts[i], static_cast<std::uint32_t>(i)));
  tree.insert(k.begin(), k.end());
  tree.build();
}

/// The points of `tree` within distance r of x (a superset: the caller filters with distances).
inline void points_near(const KTree& tree, const Point3& x, double r, std::vector<KPoint>& out) {
  out.clear();
  tree.search(std::back_inserter(out), KSphere(kpoint(x), r * (1 + 1e-9) + 1e-300, 0));
}

/// The distance from x to the nearest point of `tree` other than the one with id `self`
/// (HUGE_VAL when there is none): CGAL's k-nearest search, k = 2.
inline double nearest_other(const KTree& tree, const Point3& x, std::uint32_t self) {
  const CGAL::Orthogonal_k_neighbor_search<KTraits> search(tree, kpoint(x), 2);
  double best = HUGE_VAL;
  for (auto it = search.begin(); it != search.end(); ++it)
    if (it->first.id != self) best = std::min(best, std::sqrt(it->second));
  return best;
}

} // namespace collarmesh::verify_detail
