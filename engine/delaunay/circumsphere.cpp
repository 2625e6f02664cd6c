// collarmesh engine, delaunay stage: robust circumcentres (collarmesh/circumsphere.hpp).
#include "collarmesh/circumsphere.hpp"

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Robust_weighted_circumcenter_filtered_traits_3.h>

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

} // namespace collarmesh
