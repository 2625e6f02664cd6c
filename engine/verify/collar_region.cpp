// Verify stage, shared with the refinement: small input angles and the collar region (see
// collar_region.hpp). Reads the PLC; builds its own search trees; touches nothing else.
#include "collarmesh/collar_region.hpp"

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
  for (std::uint32_t s = 0; s < sides.size(); ++s)
    for (std::size_t i = 0; i < sides[s].size(); ++i)
      for (std::size_t j = i + 1; j < sides[s].size(); ++j)
        if (sides[s][i].first != sides[s][j].first &&
            dot(sides[s][i].second, sides[s][j].second) > cos_below)
          out.segment[s] = 1;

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
  };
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
  std::vector<std::vector<std::int64_t>> segment_balls; // per subsegment of a sharp one; -1: none
  std::vector<std::int64_t> point_ball;                 // -1: none

  static Cell cell_of(int level, const Point3& x, double side) {
    return {level, std::int64_t(std::floor(x.x / side)), std::int64_t(std::floor(x.y / side)),
            std::int64_t(std::floor(x.z / side))};
  }
  static double side_of(int level) { return std::ldexp(1.0, level + 2); }

  std::int64_t add(const Point3& center, double radius) {
    if (!(radius > 0)) return -1;
    Ball b{center, radius, int(std::floor(std::log2(radius)))};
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
        segment_balls[s].push_back(subsegment_ball(x, i));
  }
  std::int64_t subsegment_ball(const std::vector<Point3>& x, std::size_t i) {
    return add(mid(x[i], x[i + 1]), kScale * dist(x[i], x[i + 1]));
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
          for (std::uint32_t id : it->second)
            if (dist(x, I.balls[id].center) <= I.balls[id].radius) return true;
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
    if (ids[i] >= 0) I.remove(std::uint32_t(ids[i]));
    ids[i] = I.subsegment_ball(points, i);
    ids.insert(ids.begin() + long(i) + 1, I.subsegment_ball(points, i + 1));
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

} // namespace collarmesh
