// collarmesh public types: plain geometric values shared by every stage.
//
// Kept free of CGAL so that headers of readers, the CLI and the Python module stay light; the
// stages convert to CGAL's exact-predicate kernel where they compute.
#pragma once

#include <array>
#include <cmath>
#include <cstdint>

namespace collarmesh {

/// A point (or vector) in 3-space, double precision as read from the input.
struct Point3 {
  double x = 0, y = 0, z = 0;

  friend bool operator==(const Point3& a, const Point3& b) {
    return a.x == b.x && a.y == b.y && a.z == b.z;
  }
  friend bool operator!=(const Point3& a, const Point3& b) { return !(a == b); }
  friend bool operator<(const Point3& a, const Point3& b) {
    if (a.x != b.x) return a.x < b.x;
    if (a.y != b.y) return a.y < b.y;
    return a.z < b.z;
  }
};

inline bool is_finite(const Point3& p) {
  return std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z);
}

/// Axis-aligned bounding box; empty until a point is added.
struct Box3 {
  Point3 min{HUGE_VAL, HUGE_VAL, HUGE_VAL};
  Point3 max{-HUGE_VAL, -HUGE_VAL, -HUGE_VAL};

  bool empty() const { return min.x > max.x; }
  void add(const Point3& p) {
    min = {std::fmin(min.x, p.x), std::fmin(min.y, p.y), std::fmin(min.z, p.z)};
    max = {std::fmax(max.x, p.x), std::fmax(max.y, p.y), std::fmax(max.z, p.z)};
  }
  double diagonal() const {
    if (empty()) return 0;
    return std::sqrt((max.x - min.x) * (max.x - min.x) + (max.y - min.y) * (max.y - min.y) +
                     (max.z - min.z) * (max.z - min.z));
  }
};

/// Vector arithmetic on Point3, for the constructions of every stage (double precision: the
/// decisions are CGAL's exact predicates, never these).
namespace geom {
inline Point3 add(const Point3& a, const Point3& b) {
  return {a.x + b.x, a.y + b.y, a.z + b.z};
}
inline Point3 sub(const Point3& a, const Point3& b) {
  return {a.x - b.x, a.y - b.y, a.z - b.z};
}
inline Point3 mul(double s, const Point3& a) {
  return {s * a.x, s * a.y, s * a.z};
}
inline double dot(const Point3& a, const Point3& b) {
  return a.x * b.x + a.y * b.y + a.z * b.z;
}
inline Point3 cross(const Point3& a, const Point3& b) {
  return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
inline double norm(const Point3& a) {
  return std::sqrt(dot(a, a));
}
inline double dist(const Point3& a, const Point3& b) {
  return norm(sub(a, b));
}
inline Point3 unit(const Point3& a) {
  const double l = norm(a);
  return l > 0 ? mul(1 / l, a) : Point3{};
}
inline Point3 mid(const Point3& a, const Point3& b) {
  return {(a.x + b.x) / 2, (a.y + b.y) / 2, (a.z + b.z) / 2};
}
} // namespace geom

/// Whether x, a point of the plane of triangle abc (within rounding), lies in the closed
/// triangle: its barycentric coordinates, from areas projected on the normal, each above -eps.
/// A construction-level test (double precision), for points already known to be near the plane.
inline bool inside_triangle(const Point3& x, const Point3& a, const Point3& b, const Point3& c,
                            double eps = 1e-12) {
  using namespace geom;
  const Point3 n = cross(sub(b, a), sub(c, a));
  const double nn = dot(n, n);
  if (!(nn > 0)) return false;
  const double u = dot(cross(sub(b, x), sub(c, x)), n) / nn;
  const double w = dot(cross(sub(c, x), sub(a, x)), n) / nn;
  return u >= -eps && w >= -eps && 1 - u - w >= -eps;
}

/// The circumcentre of tetrahedron abcd, solved in double precision (a construction); not
/// finite for a flat tetrahedron.
inline Point3 circumcentre(const Point3& a, const Point3& b, const Point3& c, const Point3& d) {
  using namespace geom;
  const Point3 u = sub(b, a), v = sub(c, a), w = sub(d, a);
  const double det = 2 * dot(u, cross(v, w));
  const Point3 o = mul(1 / det, add(add(mul(dot(u, u), cross(v, w)), mul(dot(v, v), cross(w, u))),
                                    mul(dot(w, w), cross(u, v))));
  return add(a, o);
}

/// The circumcentre of triangle abc (in its plane), in double precision; not finite for a
/// degenerate triangle.
inline Point3 circumcentre(const Point3& a, const Point3& b, const Point3& c) {
  using namespace geom;
  const Point3 u = sub(b, a), v = sub(c, a), n = cross(u, v);
  const double nn = dot(n, n);
  const Point3 o = mul(1 / (2 * nn), cross(sub(mul(dot(u, u), v), mul(dot(v, v), u)), n));
  return add(a, o);
}

/// Circumradius over shortest edge of tetrahedron abcd, the circumcentre solved in double
/// precision; infinite for a flat tetrahedron (decide flatness exactly before trusting a large
/// value) or one with a repeated corner.
inline double radius_edge_ratio(const Point3& a, const Point3& b, const Point3& c,
                                const Point3& d) {
  using namespace geom;
  const Point3 u = sub(b, a), v = sub(c, a), w = sub(d, a);
  const double det = 2 * dot(u, cross(v, w));
  const double shortest =
      std::fmin(std::fmin(std::fmin(norm(u), norm(v)), std::fmin(norm(w), dist(b, c))),
                std::fmin(dist(b, d), dist(c, d)));
  if (det == 0 || !(shortest > 0)) return HUGE_VAL;
  const Point3 o = mul(1 / det, add(add(mul(dot(u, u), cross(v, w)), mul(dot(v, v), cross(w, u))),
                                    mul(dot(w, w), cross(u, v))));
  const double r = norm(o) / shortest;
  return std::isfinite(r) ? r : HUGE_VAL;
}

namespace detail {
/// The outward unit normal of the face of tetrahedron abcd opposite each corner (zero for a
/// face of no area).
inline std::array<Point3, 4> outward_unit_normals(const Point3& a, const Point3& b, const Point3& c,
                                                  const Point3& d) {
  using namespace geom;
  const Point3 p[4] = {a, b, c, d};
  std::array<Point3, 4> n;
  for (int k = 0; k < 4; ++k) {
    const Point3 &x = p[(k + 1) % 4], &y = p[(k + 2) % 4], &z = p[(k + 3) % 4];
    Point3 m = cross(sub(y, x), sub(z, x));
    if (dot(m, sub(p[k], x)) > 0) m = {-m.x, -m.y, -m.z};
    const double l = norm(m);
    n[std::size_t(k)] = l > 0 ? Point3{m.x / l, m.y / l, m.z / l} : Point3{0, 0, 0};
  }
  return n;
}
/// The edge ij of a tetrahedron lies on the faces opposite the other two corners, for the
/// edges ab, ac, ad, bc, bd, cd.
constexpr int kEdgeFaces[6][2] = {{2, 3}, {1, 3}, {1, 2}, {0, 3}, {0, 2}, {0, 1}};
/// The cosine of the outward normals of the faces at edge e, clamped to [-1, 1].
inline double normals_cosine(const std::array<Point3, 4>& n, int e) {
  return std::fmax(-1.0, std::fmin(1.0, geom::dot(n[std::size_t(kEdgeFaces[e][0])],
                                                  n[std::size_t(kEdgeFaces[e][1])])));
}
} // namespace detail

/// The six dihedral angles of tetrahedron abcd, degrees, at edges ab, ac, ad, bc, bd, cd; from
/// the faces' normals in double precision, so that a tetrahedron flat but for rounding has
/// angles of about 0 and 180 (a shape measure, not a decision).
inline std::array<double, 6> dihedral_angles_deg(const Point3& a, const Point3& b, const Point3& c,
                                                 const Point3& d) {
  const auto n = detail::outward_unit_normals(a, b, c, d);
  std::array<double, 6> out{};
  for (int e = 0; e < 6; ++e)
    out[std::size_t(e)] = 180 - std::acos(detail::normals_cosine(n, e)) * 180 / M_PI;
  return out;
}

/// The smallest dihedral angle of tetrahedron abcd, degrees (dihedral_angles_deg). The angle at
/// an edge rises with the cosine of its faces' outward normals, so one arccosine, of the least
/// cosine, gives the smallest: the sliver phase asks this of every new cell.
inline double min_dihedral_deg(const Point3& a, const Point3& b, const Point3& c, const Point3& d) {
  const auto n = detail::outward_unit_normals(a, b, c, d);
  double least = 1;
  for (int e = 0; e < 6; ++e)
    least = std::fmin(least, detail::normals_cosine(n, e));
  return 180 - std::acos(least) * 180 / M_PI;
}

} // namespace collarmesh
