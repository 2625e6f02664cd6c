// Verify stage, shared with the refinement: small input angles and the collar region (see
// collar_region.hpp). Reads the PLC; builds its own search trees; touches nothing else.
#include "collarmesh/collar_region.hpp"

#include "kd_points.hpp"

#include <algorithm>
#include <cmath>
#include <map>

namespace collarmesh {

using namespace geom;
using namespace verify_detail;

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
  const double cos_below = std::cos(below_deg * M_PI / 180);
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

struct CollarRegion::Impl {
  // Balls by radius class: level L holds radii in [2^L, 2^(L+1)).
  struct Level {
    std::vector<Point3> centers;
    std::vector<double> radii;
    std::unique_ptr<KTree> tree; // built on first query after a change
  };
  std::map<int, Level> levels;
  std::size_t count = 0;
};

CollarRegion::CollarRegion() : impl_(std::make_unique<Impl>()) {}
CollarRegion::~CollarRegion() = default;
CollarRegion::CollarRegion(CollarRegion&&) noexcept = default;
CollarRegion& CollarRegion::operator=(CollarRegion&&) noexcept = default;

void CollarRegion::add_ball(const Point3& center, double radius) {
  if (!(radius > 0)) return;
  auto& l = impl_->levels[int(std::floor(std::log2(radius)))];
  l.centers.push_back(center);
  l.radii.push_back(radius);
  l.tree.reset();
  ++impl_->count;
}

bool CollarRegion::contains(const Point3& x) const {
  std::vector<KPoint> near;
  for (auto& [level, l] : impl_->levels) {
    if (!l.tree) {
      l.tree = std::make_unique<KTree>();
      fill(*l.tree, l.centers);
    }
    points_near(*l.tree, x, std::ldexp(1.0, level + 1), near);
    for (const KPoint& k : near)
      if (dist(x, l.centers[k.id]) <= l.radii[k.id]) return true;
  }
  return false;
}

std::size_t CollarRegion::balls() const {
  return impl_->count;
}

CollarRegion CollarRegion::of(const Plc& plc, const SmallAngles& sharp,
                              const std::vector<std::vector<Point3>>& segment_points) {
  CollarRegion r;
  std::vector<double> d(plc.points.size(), 0);
  for (std::uint32_t s = 0; s < plc.segments.size() && s < segment_points.size(); ++s) {
    const auto& x = segment_points[s];
    if (x.size() < 2) continue;
    const Segment& sg = plc.segments[s];
    for (auto [p, len] :
         {std::pair{sg.a, dist(x[0], x[1])}, std::pair{sg.b, dist(x[x.size() - 2], x.back())}})
      if (d[p] == 0 || len < d[p]) d[p] = len;
    if (!sharp.segment[s]) continue;
    for (std::size_t i = 0; i + 1 < x.size(); ++i)
      r.add_ball(mid(x[i], x[i + 1]), kScale * dist(x[i], x[i + 1]));
  }
  for (PointId p = 0; p < plc.points.size(); ++p)
    if (sharp.point[p] && d[p] > 0) r.add_ball(plc.points[p], 2 * kScale * d[p]);
  return r;
}

} // namespace collarmesh
