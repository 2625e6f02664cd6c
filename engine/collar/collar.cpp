// Collar stage: the arcs of the seed's section 4.3 on the groomed PLC (see collar.hpp). It adds
// collar points to P' and its tetrahedralization; it changes nothing else of the groomer's
// output.
#include "collarmesh/collar.hpp"

#include "arcs.hpp"

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <stdexcept>
#include <string>

namespace collarmesh {

const char* to_string(ArcKind k) {
  switch (k) {
  case ArcKind::cap:
    return "cap";
  case ArcKind::join:
    return "join";
  case ArcKind::gate:
    return "gate";
  case ArcKind::point:
    return "point";
  }
  return "cap";
}

namespace {

using namespace collar_detail;
constexpr double kTwoPi = 2 * M_PI;

// The angle of x around `center` in the frame (e1, e2), in [0, 2 pi).
double angle_in(const Point3& x, const Point3& center, const Point3& e1, const Point3& e2) {
  const Point3 v = sub(x, center);
  double t = std::atan2(dot(v, e2), dot(v, e1));
  if (t < 0) t += kTwoPi;
  return t;
}

class Collarer {
public:
  Collarer(CollaredPlc& c, const std::vector<std::vector<std::array<PointId, 3>>>& tri,
           const Parameters& p, std::size_t max_points)
      : c_(c), g_(c.groomed), plc_(c.groomed.plc), tri_(tri), alpha_(p.alpha_deg * M_PI / 180),
        max_points_(max_points) {}

  void run() {
    if (tri_.size() != plc_.facets.size())
      throw std::invalid_argument("collar: one triangulation per facet is needed");
    const auto segment_of = segment_index(plc_);
    for (std::uint32_t f = 0; f < plc_.facets.size(); ++f) {
      gate_ends_.clear();
      for (const auto& t : tri_[f])
        for (int k = 0; k < 3; ++k) {
          const PointId a = t[k], b = t[(k + 1) % 3], w = t[(k + 2) % 3];
          const auto it = segment_of.find({std::min(a, b), std::max(a, b)});
          if (it != segment_of.end()) side(f, it->second, w);
        }
      for (const auto& [p, ends] : gate_ends_)
        point_arcs(f, p, ends);
      isolated_points(f);
    }
    insert_all();
  }

private:
  CollaredPlc& c_;
  GroomedPlc& g_;
  const Plc& plc_;
  const std::vector<std::vector<std::array<PointId, 3>>>& tri_;
  double alpha_;
  std::size_t max_points_;
  std::map<PointId, std::vector<std::uint32_t>> gate_ends_; // per input point, in this facet

  // A collar point; its vertex comes when all are known (insert_all), so that they go into the
  // triangulation in spatial order: one by one, along the segments, each insertion's cavity
  // crossed the long cells over the facets (anchor.off: a million collar points, 37% of the time
  // by perf). The triangulation and the ids are the same either way.
  std::uint32_t add_point(const Point3& x, std::uint32_t facet) {
    c_.points.push_back(x);
    c_.point_facet.push_back(facet);
    c_.point_vertex.push_back(delaunay::none);
    return std::uint32_t(c_.points.size() - 1);
  }

  void insert_all() {
    const std::size_t before = g_.dt.size();
    if (before + c_.points.size() > max_points_)
      throw CollarLimitReached(
          fmt::format("collar stopped at the vertex guard: the {} points of the groomed PLC and "
                      "its {} collar points (on {} arcs) pass {}",
                      before, c_.points.size(), c_.arcs.size(), max_points_),
          before + c_.points.size());
    std::vector<delaunay::VertexInfo> infos;
    infos.reserve(c_.points.size());
    for (std::uint32_t f : c_.point_facet)
      infos.push_back({delaunay::VertexKind::collar_point, std::int32_t(f), 0});
    const auto ids = g_.dt.insert_many(c_.points, infos);
    for (std::size_t i = 0; i < ids.size(); ++i) {
      // New vertices are numbered in the order of first occurrence: any other id is a collar
      // point that was a vertex already, or another collar point.
      if (ids[i] != before + i)
        throw std::logic_error("collar: a collar point of facet " +
                               std::to_string(c_.point_facet[i]) + " is already a vertex");
      c_.point_vertex[i] = ids[i];
    }
  }

  // An arc of the circle (center, radius) in facet f's plane, from point `from` to point `to`,
  // the way that passes `via`.
  void add_arc(ArcKind kind, std::uint32_t f, std::int32_t segment, std::int32_t index,
               std::int32_t point, const Point3& center, double radius, std::uint32_t from,
               std::uint32_t to, const Point3& via) {
    CollarArc a;
    a.kind = kind;
    a.facet = f;
    a.segment = segment;
    a.index = index;
    a.point = point;
    a.center = center;
    a.radius = radius;
    a.from = from;
    a.to = to;
    const Point3 n = unit(plc_.facets[f].normal);
    a.e1 = unit(sub(c_.points[from], center));
    a.e2 = unit(cross(n, a.e1));
    double end = angle_in(c_.points[to], center, a.e1, a.e2);
    if (angle_in(via, center, a.e1, a.e2) > end) {
      a.e2 = mul(-1, a.e2);
      end = angle_in(c_.points[to], center, a.e1, a.e2);
    }
    a.sweep = end;
    c_.arcs.push_back(a);
  }

  // The caps, joins and gates of segment s on the side of facet f where its point w lies.
  void side(std::uint32_t f, std::uint32_t s, PointId w) {
    const auto& gs = g_.segments[s];
    const auto& x = gs.points;
    const std::size_t k = x.size() - 1;
    if (k < 3) throw std::logic_error("collar: segment " + std::to_string(s) + " is not groomed");
    const Point3 dir = unit(sub(x[k], x[0]));
    const Point3 aw = sub(plc_.points[w], x[0]);
    const Point3 u = unit(sub(aw, mul(dot(aw, dir), dir)));
    // Cap points of the non-end subsegments 1 .. k-2: near[i] near x_i, far[i] near x_{i+1}.
    std::vector<std::uint32_t> near(k, 0), far(k, 0);
    for (std::size_t i = 1; i + 1 < k; ++i) {
      auto cp = cap_points(x[i], x[i + 1], u, alpha_);
      for (auto& q : cp)
        q = off_diametral_ball(q, x[i], x[i + 1]);
      near[i] = add_point(cp[0], f);
      far[i] = add_point(cp[1], f);
      const double r = norm(sub(x[i + 1], x[i])) / 2;
      add_arc(ArcKind::cap, f, std::int32_t(s), std::int32_t(i), -1, mid(x[i], x[i + 1]), r,
              near[i], far[i], add(mid(x[i], x[i + 1]), mul(r, u)));
      c_.arcs.back().closing = {x[i + 1], x[i]};
      c_.arcs.back().anchor = mid(x[i], x[i + 1]);
    }
    // Joins over x_i, 2 <= i <= k-2, between two non-end subsegments.
    for (std::size_t i = 2; i + 1 < k; ++i) {
      const Circle j = join_circle(x[i - 1], x[i], x[i + 1], alpha_);
      // Both cap points lie on the side u of the line through the centre: the join arc is the
      // minor arc between them.
      const Point3 chord = mid(c_.points[far[i - 1]], c_.points[near[i]]);
      add_arc(ArcKind::join, f, std::int32_t(s), std::int32_t(i), -1, j.center, j.radius,
              far[i - 1], near[i], add(j.center, mul(j.radius, unit(sub(chord, j.center)))));
      c_.arcs.back().closing = {x[i]};
      c_.arcs.back().anchor = x[i];
    }
    // Gates at x_1 (towards a) and x_{k-1} (towards b).
    const Segment& sg = plc_.segments[s];
    gate(f, s, 1, sg.a, x[0], x[1], x[2], near[1], u);
    gate(f, s, k - 1, sg.b, x[k], x[k - 1], x[k - 2], far[k - 2], u);
  }

  // The gate arc of q (point index i of segment s), next to input point p at `pa`, with `next`
  // the other end of q's non-end subsegment and `cap` that subsegment's cap point near q.
  void gate(std::uint32_t f, std::uint32_t s, std::size_t i, PointId p, const Point3& pa,
            const Point3& q, const Point3& next, std::uint32_t cap, const Point3& u) {
    const Circle gc = gate_circle(q, next, alpha_);
    const double d = g_.d[p];
    const std::uint32_t end = add_point(gate_end(pa, d, q, gc.radius, u), f);
    add_arc(ArcKind::gate, f, std::int32_t(s), std::int32_t(i), std::int32_t(p), q, gc.radius, cap,
            end, add(q, mul(gc.radius, u)));
    c_.arcs.back().closing = {pa, q};
    c_.arcs.back().anchor = q;
    gate_ends_[p].push_back(end);
  }

  // Whether direction v from input point p points into facet f: inside the angle at p of one of
  // f's triangles.
  bool into_facet(std::uint32_t f, PointId p, const Point3& v) const {
    const Point3 n = plc_.facets[f].normal;
    for (const auto& t : tri_[f])
      for (int k = 0; k < 3; ++k) {
        if (t[k] != p) continue;
        const Point3 a = sub(plc_.points[t[(k + 1) % 3]], plc_.points[p]);
        const Point3 b = sub(plc_.points[t[(k + 2) % 3]], plc_.points[p]);
        const double whole = dot(n, cross(a, b));
        if (whole == 0) continue;
        // On the edge between two of f's triangles at p is inside f too (a reflex corner).
        if (dot(n, cross(a, v)) * whole >= 0 && dot(n, cross(v, b)) * whole >= 0) return true;
      }
    return false;
  }

  // Arcs of the circle (p, d(p)) in facet f from `from` at angle t0 sweeping `sweep`, cut into
  // arcs of at most 2 pi / 3.
  void cut_circle(std::uint32_t f, PointId p, const Point3& e1, const Point3& e2, double t0,
                  double sweep, std::uint32_t from, std::uint32_t to) {
    const Point3& o = plc_.points[p];
    const double d = g_.d[p];
    const int pieces = std::max(1, int(std::ceil(sweep / (kTwoPi / 3) - 1e-9)));
    auto on = [&](double t) {
      return add(o, mul(d, add(mul(std::cos(t), e1), mul(std::sin(t), e2))));
    };
    std::uint32_t start = from;
    for (int k = 1; k <= pieces; ++k) {
      const double t = t0 + sweep * k / pieces;
      const std::uint32_t end = k == pieces ? to : add_point(on(t), f);
      add_arc(ArcKind::point, f, -1, -1, std::int32_t(p), o, d, start, end,
              on(t0 + sweep * (k - 0.5) / pieces));
      c_.arcs.back().closing = {o};
      c_.arcs.back().anchor = o;
      start = end;
    }
  }

  // Item 4: point arcs around input point p between the gate ends in facet f, inside f.
  void point_arcs(std::uint32_t f, PointId p, const std::vector<std::uint32_t>& ends) {
    const Point3& o = plc_.points[p];
    const Point3 n = unit(plc_.facets[f].normal);
    const Point3 e1 = unit(sub(c_.points[ends[0]], o)), e2 = unit(cross(n, e1));
    std::vector<std::pair<double, std::uint32_t>> at;
    for (std::uint32_t e : ends)
      at.push_back({angle_in(c_.points[e], o, e1, e2), e});
    std::sort(at.begin(), at.end());
    for (std::size_t i = 0; i < at.size(); ++i) {
      const auto& [t0, from] = at[i];
      const auto& [t1, to] = at[(i + 1) % at.size()];
      double sweep = t1 - t0;
      if (sweep <= 0) sweep += kTwoPi;
      const double tm = t0 + sweep / 2;
      const Point3 v = add(mul(std::cos(tm), e1), mul(std::sin(tm), e2));
      if (!into_facet(f, p, v)) continue;
      cut_circle(f, p, e1, e2, t0, sweep, from, to);
    }
  }

  // Item 5: an input point inside facet f (a point of its own) that ends segments, none in f:
  // the whole circle of radius d(p) in f, in three arcs.
  void isolated_points(std::uint32_t f) {
    for (const auto& poly : plc_.facets[f].polygons) {
      if (poly.size() != 1) continue;
      const PointId p = poly[0];
      if (!(g_.d[p] > 0) || gate_ends_.count(p)) continue;
      const Point3 n = unit(plc_.facets[f].normal);
      Point3 e1 = unit(cross(n, Point3{1, 0, 0}));
      if (norm(e1) < 0.5) e1 = unit(cross(n, Point3{0, 1, 0}));
      const Point3 e2 = unit(cross(n, e1));
      const Point3& o = plc_.points[p];
      const std::uint32_t first = add_point(add(o, mul(g_.d[p], e1)), f);
      cut_circle(f, p, e1, e2, 0, kTwoPi, first, first);
    }
  }
};

} // namespace

Point3 off_diametral_ball(const Point3& x, const Point3& p, const Point3& q) {
  using K = CGAL::Exact_predicates_inexact_constructions_kernel;
  const K::Point_3 kp(p.x, p.y, p.z), kq(q.x, q.y, q.z);
  const Point3 m = mid(p, q), v = sub(x, m);
  Point3 y = x;
  for (double e = 0x1p-52; e < 1e-6; e *= 2) {
    if (CGAL::side_of_bounded_sphere(kp, kq, K::Point_3(y.x, y.y, y.z)) == CGAL::ON_UNBOUNDED_SIDE)
      return y;
    y = add(m, mul(1 + e, v));
  }
  return y;
}

std::vector<Point3> collar_piece(const CollarArc& a, double step) {
  const int n = std::max(1, int(std::ceil(a.sweep / step)));
  std::vector<Point3> poly;
  for (int k = 0; k <= n; ++k)
    poly.push_back(a.at(a.sweep * k / n));
  poly.insert(poly.end(), a.closing.begin(), a.closing.end());
  return poly;
}

bool in_collar_piece(const CollarArc& a, const Point3& normal, const Point3& x) {
  const Point3 n = unit(normal);
  Point3 e1 = unit(cross(n, Point3{1, 0, 0}));
  if (norm(e1) < 0.5) e1 = unit(cross(n, Point3{0, 1, 0}));
  const Point3 e2 = cross(n, e1);
  auto flat = [&](const Point3& p) { return std::array<double, 2>{dot(p, e1), dot(p, e2)}; };
  const auto xf = flat(x);
  const Point3 from = a.at(0), to = a.at(a.sweep), m = a.at(a.sweep / 2);
  // The circular segment between the arc and its chord.
  const Point3 chord = mid(from, to);
  if (norm(sub(x, a.center)) <= a.radius && dot(sub(x, chord), sub(m, chord)) >= 0) return true;
  // The straight polygon: from, to, closing (even-odd rule in the facet's plane).
  std::vector<std::array<double, 2>> poly{flat(from), flat(to)};
  for (const auto& p : a.closing)
    poly.push_back(flat(p));
  bool inside = false;
  for (std::size_t i = 0, j = poly.size() - 1; i < poly.size(); j = i++) {
    const auto &pi = poly[i], &pj = poly[j];
    if ((pi[1] > xf[1]) != (pj[1] > xf[1]) &&
        xf[0] < (pj[0] - pi[0]) * (xf[1] - pi[1]) / (pj[1] - pi[1]) + pi[0])
      inside = !inside;
  }
  return inside;
}

bool in_collar(const CollaredPlc& c, std::uint32_t facet, const Point3& x) {
  const Point3& n = c.groomed.plc.facets.at(facet).normal;
  for (const CollarArc& a : c.arcs)
    if (a.facet == facet && in_collar_piece(a, n, x)) return true;
  return false;
}

CollaredPlc collar(GroomedPlc&& groomed,
                   const std::vector<std::vector<std::array<PointId, 3>>>& facet_triangles,
                   const Parameters& p, std::size_t max_points) {
  CollaredPlc c;
  c.groomed = std::move(groomed);
  Collarer(c, facet_triangles, p, max_points).run();
  return c;
}

} // namespace collarmesh
