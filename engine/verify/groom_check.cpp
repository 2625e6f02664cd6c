// Verify: check of Theorem 4.2 (i)-(v) on a groomed PLC, by spatial search and by brute force
// (see groom_check.hpp).
#include "collarmesh/groom_check.hpp"

#include "kd_points.hpp"

#include <CGAL/AABB_segment_primitive.h>
#include <CGAL/AABB_traits.h>
#include <CGAL/AABB_tree.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Simple_cartesian.h>
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <iterator>
#include <memory>
#include <vector>

namespace collarmesh {

namespace {

constexpr double kSlack = 1e-12;

struct V3 {
  double x, y, z;
};
V3 sub(const Point3& a, const Point3& b) {
  return {a.x - b.x, a.y - b.y, a.z - b.z};
}
double dot(V3 a, V3 b) {
  return a.x * b.x + a.y * b.y + a.z * b.z;
}
double dist(const Point3& a, const Point3& b) {
  V3 d = sub(a, b);
  return std::sqrt(dot(d, d));
}
std::string str(const Point3& p) {
  return fmt::format("({:.6g}, {:.6g}, {:.6g})", p.x, p.y, p.z);
}

// Distance from x to the closed segment ab, and the parameter of the nearest point on the line.
double seg_dist(const Point3& x, const Point3& a, const Point3& b, double* t_line = nullptr) {
  const V3 ab = sub(b, a), ax = sub(x, a);
  const double l2 = dot(ab, ab);
  double t = l2 > 0 ? dot(ax, ab) / l2 : 0;
  if (t_line) *t_line = t;
  t = std::clamp(t, 0.0, 1.0);
  const Point3 c{a.x + t * ab.x, a.y + t * ab.y, a.z + t * ab.z};
  return dist(x, c);
}
double line_dist(const Point3& x, const Point3& a, const Point3& b) {
  const V3 ab = sub(b, a), ax = sub(x, a);
  const double l2 = dot(ab, ab);
  const double t = l2 > 0 ? dot(ax, ab) / l2 : 0;
  const Point3 c{a.x + t * ab.x, a.y + t * ab.y, a.z + t * ab.z};
  return dist(x, c);
}

void record(GroomItemVerdict& v, double ratio, const std::function<std::string()>& what) {
  ++v.checked;
  const bool bad = ratio > 1 + kSlack;
  if (bad) {
    ++v.failures;
    v.holds = false;
  }
  if (ratio > v.worst_ratio || v.worst.empty()) {
    v.worst_ratio = std::max(v.worst_ratio, ratio);
    v.worst = what();
  }
}

std::string line(const char* name, const GroomItemVerdict& v) {
  return fmt::format("{}: {} ({} checked, {} failures, worst ratio {:.6g}: {})\n", name,
                     v.holds ? "holds" : "FAILS", v.checked, v.failures, v.worst_ratio, v.worst);
}

// ---- spatial search -------------------------------------------------------------------------
using K = CGAL::Exact_predicates_inexact_constructions_kernel;
// The segment tree only gathers candidates (a box a little larger than the ball); each is then
// measured with seg_dist. Exact box-segment tests would buy nothing there, and cost a quarter of
// a large check, so the tree runs on plain doubles.
using KBox = CGAL::Simple_cartesian<double>;

using verify_detail::KPoint;
using verify_detail::kpoint;
using verify_detail::KTree;
using verify_detail::points_near;

// The nearest point of `pts` (indexed by the tree's ids) to x among those `accept` takes, exact:
// balls of radius r0, 2 r0, ... until one holds an accepted point (then none outside is nearer)
// or the ball covers everything (`span`). Returns {HUGE_VAL, 0} when no point is accepted.
template <class Accept>
std::pair<double, std::uint32_t> nearest_accepted(const KTree& tree, const std::vector<Point3>& pts,
                                                  const Point3& x, double r0, double span,
                                                  Accept accept) {
  std::vector<KPoint> found;
  double r = r0 > 0 ? r0 : span * 1e-6;
  if (!(r > 0)) r = 1;
  for (;;) {
    points_near(tree, x, r, found);
    double best = HUGE_VAL;
    std::uint32_t bq = 0;
    for (const auto& k : found) {
      const double d = dist(x, pts[k.id]);
      // ties to the lowest index, as the brute force's first strictly nearest
      if (d <= r && (d < best || (d == best && k.id < bq)) && accept(k.id)) best = d, bq = k.id;
    }
    if (best < HUGE_VAL) return {best, bq};
    if (r > 2 * span) return {HUGE_VAL, 0};
    r *= 2;
  }
}

double span_of(const std::vector<Point3>& pts) {
  if (pts.empty()) return 0;
  Point3 lo = pts[0], hi = pts[0];
  for (const auto& q : pts) {
    lo = {std::min(lo.x, q.x), std::min(lo.y, q.y), std::min(lo.z, q.z)};
    hi = {std::max(hi.x, q.x), std::max(hi.y, q.y), std::max(hi.z, q.z)};
  }
  return dist(lo, hi);
}

// What check() asks of the points of P'; brute force or spatial search.
struct Searcher {
  virtual ~Searcher() = default;
  virtual double lfs1(const Point3& x, double hint) = 0;
  /// Nearest point of P' (index into `all`) to x with accept(q); {HUGE_VAL, 0} if none.
  virtual std::pair<double, std::size_t>
  nearest(const Point3& x, double r0, const std::function<bool(std::size_t)>& accept) = 0;
  /// Nearest input point other than i: its distance, HUGE_VAL if none.
  virtual double lfs0(std::size_t i, double r0) = 0;
};

} // namespace

struct Lfs1Index::Impl {
  const Plc& plc;
  KTree points;
  std::vector<KBox::Segment_3> segs;
  using Primitive =
      CGAL::AABB_segment_primitive<KBox, std::vector<KBox::Segment_3>::const_iterator>;
  using Tree = CGAL::AABB_tree<CGAL::AABB_traits<KBox, Primitive>>;
  Tree tree;
  double span = 0;

  explicit Impl(const Plc& p) : plc(p) {
    std::vector<KPoint> kp;
    for (std::size_t i = 0; i < plc.points.size(); ++i)
      kp.push_back(kpoint(plc.points[i], std::uint32_t(i)));
    points.insert(kp.begin(), kp.end());
    points.build();
    for (const auto& s : plc.segments) {
      const Point3 &a = plc.points[s.a], &b = plc.points[s.b];
      segs.emplace_back(KBox::Point_3(a.x, a.y, a.z), KBox::Point_3(b.x, b.y, b.z));
    }
    if (!segs.empty()) {
      tree.insert(segs.begin(), segs.end());
      tree.build();
    }
    span = span_of(plc.points);
  }

  struct Feature {
    double d;
    bool segment;
    std::uint32_t id;
  };
  bool disjoint(const Feature& f, const Feature& g) const {
    if (!f.segment && !g.segment) return f.id != g.id;
    if (f.segment && g.segment) {
      const auto &A = plc.segments[f.id], &B = plc.segments[g.id];
      return !(A.a == B.a || A.a == B.b || A.b == B.a || A.b == B.b);
    }
    const auto& s = plc.segments[f.segment ? f.id : g.id];
    const std::uint32_t i = f.segment ? g.id : f.id;
    return s.a != i && s.b != i;
  }

  double operator()(const Point3& x, double hint) const {
    double r = hint > 0 ? hint : span * 1e-3;
    if (!(r > 0)) r = 1;
    std::vector<KPoint> near;
    std::vector<Primitive::Id> hits;
    std::vector<Feature> f;
    for (;;) {
      f.clear();
      points_near(points, x, r, near);
      for (const auto& k : near) {
        const double d = dist(x, plc.points[k.id]);
        if (d <= r) f.push_back({d, false, k.id});
      }
      if (!segs.empty()) {
        hits.clear();
        const double e = r * (1 + 1e-6) + 1e-300;
        tree.all_intersected_primitives(
            KBox::Iso_cuboid_3(x.x - e, x.y - e, x.z - e, x.x + e, x.y + e, x.z + e),
            std::back_inserter(hits));
        for (const auto& h : hits) {
          const auto s = std::uint32_t(h - segs.begin());
          const double d =
              seg_dist(x, plc.points[plc.segments[s].a], plc.points[plc.segments[s].b]);
          if (d <= r) f.push_back({d, true, s});
        }
      }
      std::sort(f.begin(), f.end(), [](const Feature& a, const Feature& b) { return a.d < b.d; });
      // The first feature disjoint from a nearer one gives min over disjoint pairs of max(d, d').
      for (std::size_t k = 1; k < f.size(); ++k)
        for (std::size_t j = 0; j < k; ++j)
          if (disjoint(f[j], f[k])) return f[k].d;
      if (r > 2 * span + 1) return HUGE_VAL; // the ball holds every feature
      r *= 2;
    }
  }
};

Lfs1Index::Lfs1Index(const Plc& plc) : impl_(std::make_unique<Impl>(plc)) {}
Lfs1Index::~Lfs1Index() = default;
double Lfs1Index::operator()(const Point3& x, double hint) const {
  return (*impl_)(x, hint);
}

namespace {

struct BruteSearcher : Searcher {
  const Plc& plc;
  const std::vector<Point3>& all;
  BruteSearcher(const Plc& p, const std::vector<Point3>& a) : plc(p), all(a) {}
  double lfs1(const Point3& x, double) override { return collarmesh::lfs1(plc, x); }
  std::pair<double, std::size_t> nearest(const Point3& x, double,
                                         const std::function<bool(std::size_t)>& accept) override {
    double best = HUGE_VAL;
    std::size_t bq = 0;
    for (std::size_t q = 0; q < all.size(); ++q) {
      if (!accept(q)) continue;
      const double d = dist(x, all[q]);
      if (d < best) best = d, bq = q;
    }
    return {best, bq};
  }
  double lfs0(std::size_t i, double) override {
    double best = HUGE_VAL;
    for (std::size_t q = 0; q < plc.points.size(); ++q)
      if (q != i) best = std::min(best, dist(plc.points[i], plc.points[q]));
    return best;
  }
};

struct FastSearcher : Searcher {
  const Plc& plc;
  const std::vector<Point3>& all;
  Lfs1Index index;
  KTree tree_all, tree_input;
  double span;
  FastSearcher(const Plc& p, const std::vector<Point3>& a) : plc(p), all(a), index(p) {
    std::vector<KPoint> k;
    for (std::size_t q = 0; q < all.size(); ++q)
      k.push_back(kpoint(all[q], std::uint32_t(q)));
    tree_all.insert(k.begin(), k.end());
    tree_all.build();
    k.clear();
    for (std::size_t q = 0; q < plc.points.size(); ++q)
      k.push_back(kpoint(plc.points[q], std::uint32_t(q)));
    tree_input.insert(k.begin(), k.end());
    tree_input.build();
    span = span_of(all);
  }
  double lfs1(const Point3& x, double hint) override { return index(x, hint); }
  std::pair<double, std::size_t> nearest(const Point3& x, double r0,
                                         const std::function<bool(std::size_t)>& accept) override {
    const auto [d, q] = nearest_accepted(tree_all, all, x, r0, span, accept);
    return {d, q};
  }
  double lfs0(std::size_t i, double r0) override {
    return nearest_accepted(tree_input, plc.points, plc.points[i], r0, span,
                            [&](std::uint32_t q) { return q != i; })
        .first;
  }
};

GroomVerdict check(const GroomedPlc& g, const Parameters& p, double theta11_deg, bool fast);

} // namespace

std::string GroomVerdict::summary() const {
  return line("(i) point location", point_location) + line("(ii) grading", grading) +
         line("(iii) beta-balance", balance) + line("(iv) gamma-isolation", isolation) +
         line("(v) input point isolation", input_isolation) +
         fmt::format("C0 = {:.6g} (bound {:.6g}), C1 = {:.6g} (bound {:.6g})\n", c0, bounds.c0, c1,
                     bounds.c1);
}

double lfs1(const Plc& plc, const Point3& x) {
  // Features: input points 0..n-1, then segments.
  const std::size_t n = plc.points.size(), m = plc.segments.size();
  std::vector<double> dp(n), ds(m);
  for (std::size_t i = 0; i < n; ++i)
    dp[i] = dist(x, plc.points[i]);
  for (std::size_t s = 0; s < m; ++s)
    ds[s] = seg_dist(x, plc.points[plc.segments[s].a], plc.points[plc.segments[s].b]);
  double best = HUGE_VAL;
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t j = i + 1; j < n; ++j)
      best = std::min(best, std::max(dp[i], dp[j]));
    for (std::size_t s = 0; s < m; ++s)
      if (plc.segments[s].a != i && plc.segments[s].b != i)
        best = std::min(best, std::max(dp[i], ds[s]));
  }
  for (std::size_t s = 0; s < m; ++s)
    for (std::size_t u = s + 1; u < m; ++u) {
      const auto &A = plc.segments[s], &B = plc.segments[u];
      if (A.a == B.a || A.a == B.b || A.b == B.a || A.b == B.b) continue;
      best = std::min(best, std::max(ds[s], ds[u]));
    }
  return best;
}

namespace {

GroomVerdict check(const GroomedPlc& g, const Parameters& p, double theta11_deg, bool fast) {
  GroomVerdict v;
  v.bounds = grading_bounds(p, theta11_deg);
  const Plc& plc = g.plc;
  const std::size_t n = plc.points.size(), m = plc.segments.size();

  // All points of P', and where each lies: (segment, index) or input point.
  struct Where {
    Point3 x;
    std::int64_t segment; // -1: input point
    std::size_t index;    // index in the segment, or the input point id
  };
  std::vector<Where> all;
  for (std::size_t i = 0; i < n; ++i)
    all.push_back({plc.points[i], -1, i});

  // (i) point location.
  for (std::size_t s = 0; s < m; ++s) {
    const auto& gs = g.segments[s];
    const Point3 &a = plc.points[plc.segments[s].a], &b = plc.points[plc.segments[s].b];
    const double len = dist(a, b);
    const bool ends_ok = gs.t.size() >= 2 && gs.t.front() == 0 && gs.t.back() == 1 &&
                         gs.points.front() == a && gs.points.back() == b &&
                         gs.points.size() == gs.t.size();
    record(v.point_location, ends_ok ? 0 : 2, [&] {
      return fmt::format("segment {}: {}", s,
                         ends_ok ? "ends and sizes agree" : "bad ends or sizes");
    });
    for (std::size_t i = 1; i + 1 < gs.points.size(); ++i) {
      double tl = 0;
      const double d = seg_dist(gs.points[i], a, b, &tl);
      const bool monotone = gs.t[i - 1] < gs.t[i] && gs.t[i] < gs.t[i + 1] && tl > 0 && tl < 1;
      const double ratio = monotone ? d / (1e-12 * len) : 2 + d;
      record(v.point_location, std::max(ratio, 0.0), [&] {
        return fmt::format("point {} of segment {} at {}: distance {:.3g} to the segment (length "
                           "{:.6g}), t = {:.17g}",
                           i, s, str(gs.points[i]), d, len, gs.t[i]);
      });
      all.push_back({gs.points[i], std::int64_t(s), i});
    }
  }
  if (g.dt.size() != all.size()) {
    ++v.point_location.failures;
    v.point_location.holds = false;
    v.point_location.worst =
        fmt::format("tetrahedralization has {} vertices, P' has {}", g.dt.size(), all.size());
  }

  std::vector<Point3> allx;
  allx.reserve(all.size());
  for (const auto& w : all)
    allx.push_back(w.x);
  std::unique_ptr<Searcher> search;
  if (fast)
    search = std::make_unique<FastSearcher>(plc, allx);
  else
    search = std::make_unique<BruteSearcher>(plc, allx);

  // lfs1 of every point of P' on a segment (input points included once).
  std::vector<double> lfs1_input(n, -1);
  auto lfs1_of_input = [&](std::size_t i, double hint) {
    if (lfs1_input[i] < 0) lfs1_input[i] = search->lfs1(plc.points[i], hint);
    return lfs1_input[i];
  };

  for (std::size_t s = 0; s < m; ++s) {
    const auto& gs = g.segments[s];
    const std::size_t k = gs.points.size() - 1;
    std::vector<double> len(k);
    for (std::size_t j = 0; j < k; ++j)
      len[j] = dist(gs.points[j], gs.points[j + 1]);
    // (ii) grading.
    for (std::size_t i = 0; i <= k; ++i) {
      const bool input = i == 0 || i == k;
      const double hint = std::max(i > 0 ? len[i - 1] : 0.0, i < k ? len[i] : 0.0);
      const double l1 = input ? lfs1_of_input(i == 0 ? plc.segments[s].a : plc.segments[s].b, hint)
                              : search->lfs1(gs.points[i], hint);
      for (std::size_t j : {i - 1, i}) {
        if (j >= k) continue; // i - 1 wrapped, or i == k
        const double r = l1 / len[j];
        const double bound = input ? v.bounds.c0 : v.bounds.c1;
        if (input)
          v.c0 = std::max(v.c0, r);
        else
          v.c1 = std::max(v.c1, r);
        record(v.grading, r / bound, [&] {
          const std::string who =
              input ? fmt::format("input point {} (end of segment {})",
                                  i == 0 ? plc.segments[s].a : plc.segments[s].b, s)
                    : fmt::format("Steiner point {} of segment {}", i, s);
          return fmt::format(
              "{} at {}: lfs1 = {:.6g}, subsegment {} length {:.6g}: lfs1/|s| = {:.6g} vs C{} = "
              "{:.6g}",
              who, str(gs.points[i]), l1, j, len[j], r, input ? 0 : 1, bound);
        });
      }
    }
    // (iii) balance.
    for (std::size_t i = 1; i < k; ++i) {
      const bool le = i - 1 == 0, re = i == k - 1;
      double ratio;
      if (!le && !re)
        ratio = std::max(len[i - 1], len[i]) / (p.beta * std::min(len[i - 1], len[i]));
      else if (le && !re)
        ratio = len[i] / len[i - 1];
      else if (re && !le)
        ratio = len[i - 1] / len[i];
      else
        continue;
      record(v.balance, ratio, [&] {
        return fmt::format("point {} of segment {} at {}: subsegments {:.6g} and {:.6g} ({}{})", i,
                           s, str(gs.points[i]), len[i - 1], len[i], le ? "end, " : "",
                           re ? "end" : "non-end");
      });
    }
    // (iv) isolation.
    const Point3 &a = plc.points[plc.segments[s].a], &b = plc.points[plc.segments[s].b];
    const double slen = dist(a, b);
    for (std::size_t i = 1; i < k; ++i) {
      const bool between_nonend = i - 1 != 0 && i != k - 1;
      const double l = std::min(len[i - 1], len[i]);
      const double need = (between_nonend ? p.gamma_n : p.gamma_e) * l;
      // the nearest point not collinear to the segment
      // (not a structured binding: C++17 lambdas, clang's among them, cannot capture one)
      const auto nearest = search->nearest(gs.points[i], 2 * need, [&](std::size_t q) {
        return line_dist(allx[q], a, b) > 1e-12 * slen;
      });
      const double dq = nearest.first;
      const std::size_t wq = nearest.second;
      const double worst = dq < HUGE_VAL ? need / dq : 0;
      record(v.isolation, worst, [&] {
        return fmt::format("point {} of segment {} at {} ({}, l = {:.6g}): point {} at distance "
                           "{:.6g}, needed at least {:.6g}",
                           i, s, str(gs.points[i]),
                           between_nonend ? "between non-end" : "next to an end", l, str(all[wq].x),
                           dist(gs.points[i], all[wq].x), need);
      });
    }
  }

  // (v) input point isolation.
  std::vector<std::vector<std::size_t>> incident(n);
  for (std::size_t s = 0; s < m; ++s) {
    incident[plc.segments[s].a].push_back(s);
    incident[plc.segments[s].b].push_back(s);
  }
  for (std::size_t pi = 0; pi < n; ++pi) {
    if (incident[pi].empty()) continue;
    const Point3& x = plc.points[pi];
    double dmin = HUGE_VAL, dmax = 0;
    for (std::size_t s : incident[pi]) {
      const auto& gs = g.segments[s];
      const double l = plc.segments[s].a == pi
                           ? dist(gs.points[0], gs.points[1])
                           : dist(gs.points[gs.points.size() - 2], gs.points.back());
      dmin = std::min(dmin, l);
      dmax = std::max(dmax, l);
    }
    // all subsegments at p have the same length (up to rounding of the construction: 1e-9)
    const double same = (dmax - dmin) / (1e-9 * dmax);
    const double stored = std::fabs(g.d[pi] - dmax) / (1e-9 * dmax);
    record(v.input_isolation, std::max(same, stored), [&] {
      return fmt::format(
          "input point {} at {}: subsegment lengths {:.17g} .. {:.17g}, d(p) = {:.17g}", pi, str(x),
          dmin, dmax, g.d[pi]);
    });
    // (a)
    // the nearest point not on p's segments
    const auto nearest = search->nearest(x, 2 * p.gamma_p * dmax, [&](std::size_t q) {
      bool on = false;
      if (all[q].segment >= 0)
        on = std::find(incident[pi].begin(), incident[pi].end(), std::size_t(all[q].segment)) !=
             incident[pi].end();
      else
        for (std::size_t s : incident[pi])
          on = on || plc.segments[s].a == all[q].index || plc.segments[s].b == all[q].index;
      return !on;
    });
    const double dq = nearest.first;
    const std::size_t wq = nearest.second;
    const double worst = dq < HUGE_VAL ? p.gamma_p * dmax / dq : 0;
    record(v.input_isolation, worst, [&] {
      return fmt::format("input point {} at {}: point {} at distance {:.6g}, needed at least "
                         "gamma_p d(p) = {:.6g}",
                         pi, str(x), str(all[wq].x), dist(x, all[wq].x), p.gamma_p * dmax);
    });
    // (b) with the groomer's d(p), which the lengths match to 1e-9 (checked above): the initial
    // splits make gamma_p d(p) = lfs0(p) exactly, and the rounding of a split point's
    // coordinates (1e-11 of a subsegment much shorter than its coordinates) would turn that
    // equality into a failure.
    const double lfs0 = search->lfs0(pi, 2 * p.gamma_p * dmax);
    record(v.input_isolation, p.gamma_p * g.d[pi] / lfs0, [&] {
      return fmt::format("input point {} at {}: gamma_p d(p) = {:.17g}, at most lfs0 = {:.17g}", pi,
                         str(x), p.gamma_p * g.d[pi], lfs0);
    });
  }
  return v;
}

} // namespace

GroomVerdict check_groomed(const GroomedPlc& g, const Parameters& p, double theta11_deg) {
  return check(g, p, theta11_deg, true);
}

GroomVerdict check_groomed_brute_force(const GroomedPlc& g, const Parameters& p,
                                       double theta11_deg) {
  return check(g, p, theta11_deg, false);
}

} // namespace collarmesh
