// Import stage: the angles of section 2 of the seed, measured on the facets' triangulations.
//
// A facet near a corner z is the union of the sectors of its triangles at z; a segment's
// neighbourhood in a facet is the half-plane of each facet triangle on it. All angles are
// computed with atan2 of a cross and a dot product, accurate also for tiny angles.
#include "angles.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <set>
#include <unordered_map>

namespace collarmesh {

double AngleReport::theta_star_deg() const {
  double t = 60;
  for (const AngleStat* s : {&segment_segment, &segment_facet, &facet_facet})
    if (s->count > 0) t = std::min(t, s->min_deg);
  return t;
}

namespace importers {

namespace {

struct V3 {
  double x, y, z;
};
V3 sub(const Point3& a, const Point3& b) {
  return {a.x - b.x, a.y - b.y, a.z - b.z};
}
V3 sub(const V3& a, const V3& b) {
  return {a.x - b.x, a.y - b.y, a.z - b.z};
}
double dot(const V3& a, const V3& b) {
  return a.x * b.x + a.y * b.y + a.z * b.z;
}
V3 cross(const V3& a, const V3& b) {
  return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
double len(const V3& a) {
  return std::sqrt(dot(a, a));
}
V3 mul(const V3& a, double s) {
  return {a.x * s, a.y * s, a.z * s};
}

constexpr double kDeg = 180.0 / M_PI;

double angle_between(const V3& a, const V3& b) {
  return std::atan2(len(cross(a, b)), dot(a, b));
}

// Least angle between direction d and the sector spanned by u and v (an angle below pi).
double ray_sector_angle(const V3& d, const V3& u, const V3& v) {
  const V3 n = cross(u, v);
  const double nn = len(n);
  if (nn == 0) return std::min(angle_between(d, u), angle_between(d, v));
  const V3 nu = mul(n, 1 / nn);
  const V3 dp = sub(d, mul(nu, dot(d, nu))); // d projected into the sector's plane
  const bool inside = dot(cross(u, dp), nu) >= 0 && dot(cross(dp, v), nu) >= 0 && len(dp) > 0;
  if (inside) return std::atan2(std::fabs(dot(d, nu)), len(dp));
  return std::min(angle_between(d, u), angle_between(d, v));
}

class Collector {
public:
  Collector(AngleStat& stat, std::size_t k) : stat_(stat), k_(k) {}
  // `describe` is called only when the angle is among the k smallest so far.
  template <class Describe> void add(double radians, const Point3& where, Describe describe) {
    const double deg = radians * kDeg;
    ++stat_.count;
    if (!(stat_.min_deg <= deg)) stat_.min_deg = deg;
    const int bin = std::clamp(static_cast<int>(deg / 10), 0, 17);
    ++stat_.histogram[bin];
    if (stat_.worst.size() < k_ || deg < stat_.worst.back().degrees) {
      AnglePlace p{deg, where, describe()};
      auto at = std::upper_bound(stat_.worst.begin(), stat_.worst.end(), deg,
                                 [](double a, const AnglePlace& b) { return a < b.degrees; });
      stat_.worst.insert(at, std::move(p));
      if (stat_.worst.size() > k_) stat_.worst.pop_back();
    }
  }

private:
  AngleStat& stat_;
  std::size_t k_;
};

std::uint64_t edge_key(PointId a, PointId b) {
  if (a > b) std::swap(a, b);
  return (static_cast<std::uint64_t>(a) << 32) | b;
}

Point3 midpoint(const Point3& a, const Point3& b) {
  return {(a.x + b.x) / 2, (a.y + b.y) / 2, (a.z + b.z) / 2};
}

void merge_into(AngleStat& into, const AngleStat& from, std::size_t k) {
  into.count += from.count;
  if (from.count > 0 && !(into.min_deg <= from.min_deg)) into.min_deg = from.min_deg;
  for (std::size_t i = 0; i < into.histogram.size(); ++i)
    into.histogram[i] += from.histogram[i];
  into.worst.insert(into.worst.end(), from.worst.begin(), from.worst.end());
  std::stable_sort(into.worst.begin(), into.worst.end(),
                   [](const AnglePlace& a, const AnglePlace& b) { return a.degrees < b.degrees; });
  if (into.worst.size() > k) into.worst.resize(k);
}

} // namespace

AngleReport measure_angles(const Plc& plc, const std::vector<FacetTriangulation>& tri,
                           std::size_t k_worst) {
  AngleReport report;
  const auto& P = plc.points;

  // Segments at each point, and facet sectors (triangle corners) at each point.
  std::vector<std::vector<std::size_t>> segs_at(P.size());
  std::unordered_map<std::uint64_t, std::size_t> segment_of;
  for (std::size_t s = 0; s < plc.segments.size(); ++s) {
    segs_at[plc.segments[s].a].push_back(s);
    segs_at[plc.segments[s].b].push_back(s);
    segment_of[edge_key(plc.segments[s].a, plc.segments[s].b)] = s;
  }
  struct Sector {
    std::uint32_t facet;
    PointId u, v; // the other corners, counter-clockwise about the facet's normal
  };
  std::vector<std::vector<Sector>> sectors_at(P.size());
  // Facet sides of each segment: (facet, third corner) of each facet triangle on it.
  std::unordered_map<std::uint64_t, std::vector<std::pair<std::uint32_t, PointId>>> sides;
  for (std::uint32_t f = 0; f < tri.size(); ++f)
    for (const auto& t : tri[f].triangles)
      for (int i = 0; i < 3; ++i) {
        const PointId a = t[i], b = t[(i + 1) % 3], c = t[(i + 2) % 3];
        sectors_at[a].push_back({f, b, c});
        const auto key = edge_key(a, b);
        if (segment_of.count(key)) sides[key].emplace_back(f, c);
      }

  auto seg_name = [&](std::size_t s) {
    return fmt::format("segment {} {}-{}", s, format_point(P[plc.segments[s].a]),
                       format_point(P[plc.segments[s].b]));
  };
  auto other_end = [&](std::size_t s, PointId z) {
    return plc.segments[s].a == z ? plc.segments[s].b : plc.segments[s].a;
  };

  // theta*_{1,1}: two segments at a shared point.
  {
    Collector c(report.segment_segment, k_worst);
    for (PointId z = 0; z < P.size(); ++z) {
      const auto& ss = segs_at[z];
      for (std::size_t i = 0; i < ss.size(); ++i)
        for (std::size_t j = i + 1; j < ss.size(); ++j) {
          const double a =
              angle_between(sub(P[other_end(ss[i], z)], P[z]), sub(P[other_end(ss[j], z)], P[z]));
          c.add(a, P[z], [&] {
            return fmt::format("{} and {} at point {}", seg_name(ss[i]), seg_name(ss[j]), z);
          });
        }
    }
  }

  // theta*_{1,2}: a segment and a facet at a shared point, the segment not in the facet.
  {
    Collector c(report.segment_facet, k_worst);
    for (PointId z = 0; z < P.size(); ++z) {
      if (segs_at[z].empty() || sectors_at[z].empty()) continue;
      for (std::size_t s : segs_at[z]) {
        const auto key = edge_key(plc.segments[s].a, plc.segments[s].b);
        std::set<std::uint32_t> own; // facets the segment lies on
        auto it = sides.find(key);
        if (it != sides.end())
          for (const auto& [f, _] : it->second)
            own.insert(f);
        const V3 d = sub(P[other_end(s, z)], P[z]);
        std::map<std::uint32_t, double> best;
        for (const Sector& sec : sectors_at[z]) {
          if (own.count(sec.facet)) continue;
          const double a = ray_sector_angle(d, sub(P[sec.u], P[z]), sub(P[sec.v], P[z]));
          auto [b, fresh] = best.emplace(sec.facet, a);
          if (!fresh) b->second = std::min(b->second, a);
        }
        for (const auto& [f, a] : best)
          c.add(a, P[z], [&, f = f] { // init-captures: C++17 lambdas cannot capture a binding
            return fmt::format("{} and {} at point {}", seg_name(s), describe_facet(plc, f), z);
          });
      }
    }
  }

  // theta*_{2,2}, first case: facets sharing a segment, in the plane normal to it.
  {
    Collector c(report.facet_facet_segment, k_worst);
    for (const auto& [key, list] : sides) {
      const PointId a = static_cast<PointId>(key >> 32),
                    b = static_cast<PointId>(key & 0xffffffffu);
      const V3 s = sub(P[b], P[a]);
      const double ss = dot(s, s);
      std::vector<V3> w(list.size());
      for (std::size_t i = 0; i < list.size(); ++i) {
        const V3 e = sub(P[list[i].second], P[a]);
        w[i] = sub(e, mul(s, dot(e, s) / ss)); // into the facet, normal to the segment
      }
      for (std::size_t i = 0; i < list.size(); ++i)
        for (std::size_t j = i + 1; j < list.size(); ++j) {
          if (list[i].first == list[j].first) continue;
          c.add(angle_between(w[i], w[j]), midpoint(P[a], P[b]), [&, &list = list, key = key] {
            return fmt::format("{} and {} along {}", describe_facet(plc, list[i].first),
                               describe_facet(plc, list[j].first), seg_name(segment_of[key]));
          });
        }
    }
  }

  // theta*_{2,2}, second case: facets that meet at z but share no segment at z.
  {
    Collector c(report.facet_facet_point, k_worst);
    for (PointId z = 0; z < P.size(); ++z) {
      const auto& secs = sectors_at[z];
      if (secs.size() < 2) continue;
      std::set<std::pair<std::uint32_t, std::uint32_t>> share_segment;
      for (std::size_t s : segs_at[z]) {
        auto it = sides.find(edge_key(plc.segments[s].a, plc.segments[s].b));
        if (it == sides.end()) continue;
        for (const auto& [f1, _1] : it->second)
          for (const auto& [f2, _2] : it->second)
            share_segment.emplace(f1, f2);
      }
      std::map<std::pair<std::uint32_t, std::uint32_t>, double> best;
      for (std::size_t i = 0; i < secs.size(); ++i)
        for (std::size_t j = 0; j < secs.size(); ++j) {
          const Sector &si = secs[i], &sj = secs[j];
          if (si.facet >= sj.facet || share_segment.count({si.facet, sj.facet})) continue;
          const V3 u1 = sub(P[si.u], P[z]), v1 = sub(P[si.v], P[z]);
          const V3 u2 = sub(P[sj.u], P[z]), v2 = sub(P[sj.v], P[z]);
          const double a = std::min({ray_sector_angle(u1, u2, v2), ray_sector_angle(v1, u2, v2),
                                     ray_sector_angle(u2, u1, v1), ray_sector_angle(v2, u1, v1)});
          auto [b, fresh] = best.emplace(std::make_pair(si.facet, sj.facet), a);
          if (!fresh) b->second = std::min(b->second, a);
        }
      for (const auto& [pair, a] : best)
        c.add(a, P[z], [&, &pair = pair] {
          return fmt::format("{} and {} at point {} (they share no segment there)",
                             describe_facet(plc, pair.first), describe_facet(plc, pair.second), z);
        });
    }
  }

  merge_into(report.facet_facet, report.facet_facet_segment, k_worst);
  merge_into(report.facet_facet, report.facet_facet_point, k_worst);
  return report;
}

} // namespace importers
} // namespace collarmesh
