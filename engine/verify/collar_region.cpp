// Verify stage, shared with the refinement: small input angles and the collar region (see
// collar_region.hpp). Reads the PLC; builds its own search trees; touches nothing else.
#include "collarmesh/collar_region.hpp"

#include <CGAL/AABB_traits.h>
#include <CGAL/AABB_tree.h>
#include <CGAL/AABB_triangle_primitive.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <unordered_map>

namespace collarmesh {

using namespace geom;

// The balls' radius over |p q| (and over 2 d(p)). Measured on the corpus wedges, slits and spikes
// (collarmesh mesh, by hand, 2026-12-14): 1 leaves 14-24% of the tetrahedra above mu = 2, 0.75
// about half as many and still finishes in seconds, 0.5 fewer again but wedge-5 did not finish
// in a minute.
constexpr double kScale = 0.75;

SmallAngles small_angles(const Plc& plc,
                         const std::vector<std::vector<std::array<PointId, 3>>>& tri,
                         double below_deg) {
  SmallAngles out;
  out.below_deg = below_deg;
  out.segment.assign(plc.segments.size(), 0);
  out.point.assign(plc.points.size(), 0);
  // An angle within kAngleSlack radians of the bound counts as at it: a right angle of a part
  // given in rotated or single-precision coordinates is 90 degrees only to their rounding
  // (cgal/am.off's are 89.999995), and calling it sharp would hand its edges to the adaptive
  // rule, which the same part in exact coordinates does not need.
  constexpr double kAngleSlack = 1e-6;
  const double cos_below = std::cos(below_deg * M_PI / 180) + kAngleSlack;
  const auto segment_of = segment_index(plc);

  // Dihedral angles: the half-plane directions of the facet triangles on each segment.
  std::vector<std::vector<std::pair<std::uint32_t, Point3>>> sides(plc.segments.size());
  for (std::uint32_t f = 0; f < tri.size(); ++f)
    for (const auto& t : tri[f])
      for (int k = 0; k < 3; ++k) {
        const PointId a = t[k], b = t[(k + 1) % 3], w = t[(k + 2) % 3];
        const auto it = segment_of.find({std::min(a, b), std::max(a, b)});
        if (it == segment_of.end()) continue;
        const Segment& sg = plc.segments[it->second];
        const Point3 dir = unit(sub(plc.points[sg.b], plc.points[sg.a]));
        const Point3 aw = sub(plc.points[w], plc.points[sg.a]);
        sides[it->second].push_back({f, unit(sub(aw, mul(dot(aw, dir), dir)))});
      }
  out.folds.assign(plc.segments.size(), {});
  for (std::uint32_t s = 0; s < sides.size(); ++s)
    for (std::size_t i = 0; i < sides[s].size(); ++i)
      for (std::size_t j = i + 1; j < sides[s].size(); ++j)
        if (sides[s][i].first != sides[s][j].first &&
            dot(sides[s][i].second, sides[s][j].second) > cos_below) {
          out.segment[s] = 1;
          const Point3 &a = sides[s][i].second, &b = sides[s][j].second;
          out.folds[s].push_back({a, b, norm(cross(a, b))});
        }

  // Angles between segments at their shared points.
  std::vector<std::vector<std::uint32_t>> at(plc.points.size());
  for (std::uint32_t s = 0; s < plc.segments.size(); ++s) {
    at[plc.segments[s].a].push_back(s);
    at[plc.segments[s].b].push_back(s);
  }
  for (PointId p = 0; p < at.size(); ++p)
    for (std::size_t i = 0; i < at[p].size(); ++i)
      for (std::size_t j = i + 1; j < at[p].size(); ++j) {
        auto away = [&](std::uint32_t s) {
          const Segment& sg = plc.segments[s];
          return unit(sub(plc.points[sg.a == p ? sg.b : sg.a], plc.points[p]));
        };
        if (dot(away(at[p][i]), away(at[p][j])) > cos_below) {
          out.segment[at[p][i]] = out.segment[at[p][j]] = 1;
          out.point[p] = 1;
        }
      }
  out.sharp_segments = std::size_t(std::count(out.segment.begin(), out.segment.end(), 1));
  out.sharp_points = std::size_t(std::count(out.point.begin(), out.point.end(), 1));
  return out;
}

// Balls by radius class: class L holds radii in [2^L, 2^(L+1)), hashed into a grid of cells of
// side 2^(L+2) by their centres. A ball of class L that holds x has its centre within 2^(L+1)
// of x in each coordinate: in one of the 2 x 2 x 2 cells around x. A segment's balls are
// replaced in place when the refinement splits it (no rebuild of the others).
struct CollarRegion::Impl {
  struct Ball {
    Point3 center;
    double radius = 0;
    int level = 0;
    std::int32_t wedge = -1; // a fold's ball holds only the points of its wedge
  };
  // A fold's dihedral wedge: the points whose direction from the segment's line (origin, unit
  // axis) lies between the half-plane directions a and b, to an angle of kWedgeSlack (the
  // refinement asks at points computed on the facets, the wedge's sides).
  struct Wedge {
    Point3 origin, axis, a, b;
    double sine; // of the angle between a and b
  };
  static constexpr double kWedgeSlack = 1e-7;
  std::vector<Wedge> wedges;
  std::vector<std::vector<std::uint32_t>> segment_wedges; // per segment: its folds' wedges
  bool in_wedge(const Point3& x, const Wedge& w) const {
    const Point3 v = sub(x, w.origin);
    const Point3 r = sub(v, mul(dot(v, w.axis), w.axis));
    const double len = norm(r);
    if (!(len > 0)) return true; // on the segment's line
    const double turn = dot(cross(w.a, w.b), w.axis) >= 0 ? 1 : -1;
    const double slack = -kWedgeSlack * len;
    return dot(r, geom::add(w.a, w.b)) > 0 && turn * dot(cross(w.a, r), w.axis) >= slack &&
           turn * dot(cross(r, w.b), w.axis) >= slack;
  }
  struct Cell {
    int level;
    std::int64_t i, j, k;
    bool operator==(const Cell& o) const {
      return level == o.level && i == o.i && j == o.j && k == o.k;
    }
  };
  struct CellHash {
    std::size_t operator()(const Cell& c) const {
      std::uint64_t h = std::uint64_t(c.level) * 0x9E3779B97F4A7C15ull;
      for (std::int64_t v : {c.i, c.j, c.k})
        h = (h ^ std::uint64_t(v)) * 0x100000001B3ull + (h >> 29);
      return std::size_t(h);
    }
  };
  std::vector<Ball> balls;
  std::unordered_map<Cell, std::vector<std::uint32_t>, CellHash> grid;
  // Per class: live balls, and a box holding the centres of all it ever had (a box that only
  // grows is still a box around the live ones): a query skips the classes whose box is beyond
  // reach. Small classes sit near the sharp features, and most queries are far from most.
  struct Level {
    std::size_t live = 0;
    Point3 lo{HUGE_VAL, HUGE_VAL, HUGE_VAL}, hi{-HUGE_VAL, -HUGE_VAL, -HUGE_VAL};
  };
  std::map<int, Level> levels;
  std::size_t count = 0;

  // What updates need: the sharp flags, each segment's end points and balls, the segments at
  // each point with the lengths of their end subsegments there.
  std::vector<char> sharp_segment, sharp_point;
  std::vector<std::array<PointId, 2>> ends;
  std::vector<std::array<double, 2>> end_length; // at ends[s][0], ends[s][1]; 0: none
  std::vector<std::vector<std::uint32_t>> at_point;
  std::vector<Point3> points;
  // Per sharp segment, per subsegment, its ball and then one per fold (stride 1 + folds); -1:
  // none.
  std::vector<std::vector<std::int64_t>> segment_balls;
  std::vector<std::int64_t> point_ball; // -1: none

  static Cell cell_of(int level, const Point3& x, double side) {
    return {level, std::int64_t(std::floor(x.x / side)), std::int64_t(std::floor(x.y / side)),
            std::int64_t(std::floor(x.z / side))};
  }
  static double side_of(int level) { return std::ldexp(1.0, level + 2); }

  std::int64_t add(const Point3& center, double radius, std::int32_t wedge = -1) {
    if (!(radius > 0)) return -1;
    Ball b{center, radius, int(std::floor(std::log2(radius))), wedge};
    const auto id = std::uint32_t(balls.size());
    grid[cell_of(b.level, center, side_of(b.level))].push_back(id);
    Level& l = levels[b.level];
    ++l.live;
    l.lo = {std::min(l.lo.x, center.x), std::min(l.lo.y, center.y), std::min(l.lo.z, center.z)};
    l.hi = {std::max(l.hi.x, center.x), std::max(l.hi.y, center.y), std::max(l.hi.z, center.z)};
    ++count;
    balls.push_back(b);
    return id;
  }
  void remove(std::uint32_t id) {
    const Ball& b = balls[id];
    auto it = grid.find(cell_of(b.level, b.center, side_of(b.level)));
    auto& ids = it->second;
    ids.erase(std::find(ids.begin(), ids.end(), id));
    if (ids.empty()) grid.erase(it);
    if (--levels[b.level].live == 0) levels.erase(b.level);
    --count;
  }
  void set_point_ball(PointId p) {
    if (point_ball[p] >= 0) remove(std::uint32_t(point_ball[p]));
    point_ball[p] = -1;
    if (!sharp_point[p]) return;
    double d = 0;
    for (std::uint32_t s : at_point[p])
      for (int e = 0; e < 2; ++e)
        if (ends[s][e] == p && end_length[s][e] > 0 && (d == 0 || end_length[s][e] < d))
          d = end_length[s][e];
    if (d > 0) point_ball[p] = add(points[p], 2 * kScale * d);
  }
  void set_segment(std::uint32_t s, const std::vector<Point3>& x) {
    for (std::int64_t id : segment_balls[s])
      if (id >= 0) remove(std::uint32_t(id));
    segment_balls[s].clear();
    end_length[s] = {0, 0};
    if (x.size() < 2) return;
    end_length[s] = {dist(x[0], x[1]), dist(x[x.size() - 2], x.back())};
    if (sharp_segment[s])
      for (std::size_t i = 0; i + 1 < x.size(); ++i)
        add_subsegment_balls(s, x, i, segment_balls[s].end());
  }
  std::size_t stride(std::uint32_t s) const { return 1 + segment_wedges[s].size(); }
  // The balls of subsegment i of segment s, inserted in its list at `at`: the ball 0.75 |pq|
  // about its midpoint, and in each fold's wedge the ball out to where the wedge is 0.75 |pq|
  // thick, 0.75 |pq| / sin(angle) (the same ball at a right angle).
  void add_subsegment_balls(std::uint32_t s, const std::vector<Point3>& x, std::size_t i,
                            std::vector<std::int64_t>::iterator at) {
    const Point3 m = mid(x[i], x[i + 1]);
    const double r = kScale * dist(x[i], x[i + 1]);
    std::vector<std::int64_t> ids{add(m, r)};
    for (std::uint32_t w : segment_wedges[s]) {
      const double sine = wedges[w].sine;
      ids.push_back(sine < 1 ? add(m, r / sine, std::int32_t(w)) : -1);
    }
    segment_balls[s].insert(at, ids.begin(), ids.end());
  }
};

CollarRegion::CollarRegion() : impl_(std::make_unique<Impl>()) {}
CollarRegion::~CollarRegion() = default;
CollarRegion::CollarRegion(CollarRegion&&) noexcept = default;
CollarRegion& CollarRegion::operator=(CollarRegion&&) noexcept = default;

void CollarRegion::add_ball(const Point3& center, double radius) {
  impl_->add(center, radius);
}

bool CollarRegion::contains(const Point3& x) const {
  // A point not finite (the circumcentre of a flat tetrahedron) lies in no ball, and its grid
  // cell would be a cast of NaN or infinity to an integer: undefined.
  if (!std::isfinite(x.x) || !std::isfinite(x.y) || !std::isfinite(x.z)) return false;
  const Impl& I = *impl_;
  for (const auto& [level, l] : I.levels) {
    const double side = Impl::side_of(level), reach = std::ldexp(1.0, level + 1);
    if (x.x < l.lo.x - reach || x.x > l.hi.x + reach || x.y < l.lo.y - reach ||
        x.y > l.hi.y + reach || x.z < l.lo.z - reach || x.z > l.hi.z + reach)
      continue;
    const Impl::Cell lo = Impl::cell_of(level, sub(x, {reach, reach, reach}), side);
    const Impl::Cell hi = Impl::cell_of(level, add(x, {reach, reach, reach}), side);
    for (std::int64_t i = lo.i; i <= hi.i; ++i)
      for (std::int64_t j = lo.j; j <= hi.j; ++j)
        for (std::int64_t k = lo.k; k <= hi.k; ++k) {
          const auto it = I.grid.find({level, i, j, k});
          if (it == I.grid.end()) continue;
          for (std::uint32_t id : it->second) {
            const Impl::Ball& b = I.balls[id];
            if (dist(x, b.center) > b.radius) continue;
            if (b.wedge < 0 || I.in_wedge(x, I.wedges[std::size_t(b.wedge)])) return true;
          }
        }
  }
  return false;
}

std::size_t CollarRegion::balls() const {
  return impl_->count;
}

CollarRegion CollarRegion::of(const Plc& plc, const SmallAngles& sharp,
                              const std::vector<std::vector<Point3>>& segment_points) {
  CollarRegion r;
  Impl& I = *r.impl_;
  I.sharp_segment = sharp.segment;
  I.sharp_point = sharp.point;
  I.sharp_segment.resize(plc.segments.size(), 0);
  I.sharp_point.resize(plc.points.size(), 0);
  I.points = plc.points;
  I.ends.resize(plc.segments.size());
  I.end_length.assign(plc.segments.size(), {0, 0});
  I.at_point.assign(plc.points.size(), {});
  I.segment_balls.assign(plc.segments.size(), {});
  I.segment_wedges.assign(plc.segments.size(), {});
  for (std::uint32_t s = 0; s < plc.segments.size() && s < sharp.folds.size(); ++s) {
    const Point3& a = plc.points[plc.segments[s].a];
    const Point3 axis = unit(sub(plc.points[plc.segments[s].b], a));
    for (const auto& f : sharp.folds[s]) {
      I.segment_wedges[s].push_back(std::uint32_t(I.wedges.size()));
      I.wedges.push_back({a, axis, f.side_a, f.side_b, std::max(f.sin_angle, 1e-12)});
    }
  }
  I.point_ball.assign(plc.points.size(), -1);
  for (std::uint32_t s = 0; s < plc.segments.size(); ++s) {
    I.ends[s] = {plc.segments[s].a, plc.segments[s].b};
    I.at_point[plc.segments[s].a].push_back(s);
    I.at_point[plc.segments[s].b].push_back(s);
    if (s < segment_points.size()) I.set_segment(s, segment_points[s]);
  }
  for (PointId p = 0; p < plc.points.size(); ++p)
    I.set_point_ball(p);
  return r;
}

void CollarRegion::split_subsegment(std::uint32_t s, std::size_t i,
                                    const std::vector<Point3>& points) {
  Impl& I = *impl_;
  if (I.sharp_segment[s]) {
    auto& ids = I.segment_balls[s];
    const std::size_t k = I.stride(s);
    const auto first = ids.begin() + long(i * k);
    for (auto it = first; it != first + long(k); ++it)
      if (*it >= 0) I.remove(std::uint32_t(*it));
    const auto at = ids.erase(first, first + long(k));
    const long pos = at - ids.begin();
    I.add_subsegment_balls(s, points, i, at);
    I.add_subsegment_balls(s, points, i + 1, ids.begin() + pos + long(k));
  }
  // An end subsegment split: the end point's ball shrinks with it.
  if (i == 0) {
    I.end_length[s][0] = dist(points[0], points[1]);
    I.set_point_ball(I.ends[s][0]);
  }
  if (i + 3 == points.size()) {
    I.end_length[s][1] = dist(points[points.size() - 2], points.back());
    I.set_point_ball(I.ends[s][1]);
  }
}

void CollarRegion::update_segment(std::uint32_t s, const std::vector<Point3>& points) {
  Impl& I = *impl_;
  I.set_segment(s, points);
  I.set_point_ball(I.ends[s][0]);
  I.set_point_ball(I.ends[s][1]);
}

// ---- tetrahedra ------------------------------------------------------------------------------

struct CollarTetrahedra::Impl {
  using K = CGAL::Exact_predicates_inexact_constructions_kernel;
  using Triangles = std::vector<K::Triangle_3>;
  using Primitive = CGAL::AABB_triangle_primitive<K, Triangles::const_iterator>;
  using Tree = CGAL::AABB_tree<CGAL::AABB_traits<K, Primitive>>;

  const CollarRegion& region;
  Triangles triangles;
  std::unique_ptr<Tree> tree; // at the first query beyond the region

  static K::Point_3 kp(const Point3& p) { return {p.x, p.y, p.z}; }
  const Tree& built() {
    if (!tree) {
      tree = std::make_unique<Tree>(triangles.begin(), triangles.end());
    }
    return *tree;
  }
};

CollarTetrahedra::CollarTetrahedra(
    const CollarRegion& region, const Plc& plc,
    const std::vector<std::vector<std::array<PointId, 3>>>& facet_triangles)
    : impl_(new Impl{region, {}, {}}) {
  for (const auto& tris : facet_triangles)
    for (const auto& t : tris) {
      const Impl::K::Triangle_3 k(Impl::kp(plc.points[t[0]]), Impl::kp(plc.points[t[1]]),
                                  Impl::kp(plc.points[t[2]]));
      if (!k.is_degenerate()) impl_->triangles.push_back(k);
    }
}
CollarTetrahedra::~CollarTetrahedra() = default;
CollarTetrahedra::CollarTetrahedra(CollarTetrahedra&&) noexcept = default;

bool CollarTetrahedra::contains(const Point3& g, const Point3& x) const {
  if (impl_->region.contains(x)) return true;
  const double reach = dist(g, x);
  if (impl_->triangles.empty() || !(reach > 0) || !std::isfinite(reach)) return false;
  using K = Impl::K;
  const auto hit = impl_->built().first_intersection(K::Ray_3(Impl::kp(g), Impl::kp(x)));
  if (!hit) return false;
  Point3 at{};
  if (const auto* p = boost::get<K::Point_3>(&hit->first)) {
    at = {p->x(), p->y(), p->z()};
  } else if (const auto* e = boost::get<K::Segment_3>(&hit->first)) {
    // The ray runs in the facet's plane: it meets the facet first at the end nearer g.
    const K::Point_3& q = CGAL::has_smaller_distance_to_point(Impl::kp(g), e->source(), e->target())
                              ? e->source()
                              : e->target();
    at = {q.x(), q.y(), q.z()};
  } else {
    return false;
  }
  // Beyond x the ray leaves the tetrahedron's concern: x is on this side of every facet.
  if (dist(g, at) > reach) return false;
  return impl_->region.contains(at);
}

} // namespace collarmesh
