// collarmesh engine, delaunay stage: robust circumcentres (collarmesh/circumsphere.hpp).
#include "collarmesh/circumsphere.hpp"

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Robust_weighted_circumcenter_filtered_traits_3.h>

#include <cmath>
#include <limits>
#include <utility>

namespace collarmesh {

namespace {
using K = CGAL::Exact_predicates_inexact_constructions_kernel;
K::Point_3 kp(const Point3& p) {
  return {p.x, p.y, p.z};
}
} // namespace

Point3 robust_circumcentre(const Point3& a, const Point3& b, const Point3& c, const Point3& d) {
  K::Point_3 p = kp(a), q = kp(b), r = kp(c), s = kp(d);
  const auto o = CGAL::orientation(p, q, r, s);
  if (o == CGAL::COPLANAR) {
    const double nan = std::numeric_limits<double>::quiet_NaN();
    return {nan, nan, nan};
  }
  if (o == CGAL::NEGATIVE) std::swap(r, s); // the construction wants a positive tetrahedron
  static const CGAL::Robust_circumcenter_filtered_traits_3<K> traits;
  const K::Point_3 x = traits.construct_circumcenter_3_object()(p, q, r, s);
  return {x.x(), x.y(), x.z()};
}

double robust_radius_edge_ratio(const Point3& a, const Point3& b, const Point3& c,
                                const Point3& d) {
  using namespace geom;
  const double shortest = std::fmin(std::fmin(std::fmin(dist(a, b), dist(a, c)), dist(a, d)),
                                    std::fmin(std::fmin(dist(b, c), dist(b, d)), dist(c, d)));
  if (!(shortest > 0)) return HUGE_VAL;
  const Point3 x = robust_circumcentre(a, b, c, d);
  const double r = dist(x, a) / shortest;
  return std::isfinite(r) ? r : HUGE_VAL;
}

bool radius_edge_ratio_surely_at_most(const Point3& a, const Point3& b, const Point3& c,
                                      const Point3& d, double bound) {
  using namespace geom;
  const Point3 u = sub(b, a), v = sub(c, a), w = sub(d, a);
  const double uu = dot(u, u), vv = dot(v, v), ww = dot(w, w);
  const Point3 vw = cross(v, w), wu = cross(w, u), uv = cross(u, v);
  const double det = dot(u, vw);
  // Far from flat: |det| at least 1e-4 L^3, L the longest edge at a. The numerator below is then
  // off by a few ulps of L^4 and the determinant by a few of L^3, about 1e-11 of the radius (R is
  // at least L / 2); nearly flat cells, where doubles go wrong, go to the robust construction.
  const double l2 = std::fmax(uu, std::fmax(vv, ww));
  if (!(std::fabs(det) >= 1e-4 * l2 * std::sqrt(l2))) return false; // also NaN
  const Point3 num = add(add(mul(uu, vw), mul(vv, wu)), mul(ww, uv));
  const double radius = norm(num) / (2 * std::fabs(det));
  const double shortest = std::fmin(std::fmin(std::fmin(dist(a, b), dist(a, c)), dist(a, d)),
                                    std::fmin(std::fmin(dist(b, c), dist(b, d)), dist(c, d)));
  if (!(shortest > 0) || !std::isfinite(radius)) return false;
  // robust_radius_edge_ratio measures |x - a| from the rounded circumcentre x: off by a few ulps
  // of a's coordinates, which is much of the radius where the coordinates are large beside it.
  const double far = std::fmax(std::fabs(a.x), std::fmax(std::fabs(a.y), std::fabs(a.z)));
  const double slack = 1e-9 + 1e-15 * (far + radius) / radius;
  return radius / shortest <= bound * (1 - slack);
}

} // namespace collarmesh
