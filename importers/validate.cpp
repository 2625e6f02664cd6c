// Import stage: validation of a PLC against Definition 2.1, with CGAL's exact predicates and its
// box intersection for the pairs worth testing.
#include "validate.hpp"

#include <CGAL/Exact_predicates_exact_constructions_kernel.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/box_intersection_d.h>
#include <CGAL/intersections.h>

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <unordered_map>

namespace collarmesh::importers {

namespace {

using K = CGAL::Exact_predicates_inexact_constructions_kernel;
using EK = CGAL::Exact_predicates_exact_constructions_kernel;
using P3 = K::Point_3;

P3 cg(const Point3& p) {
  return {p.x, p.y, p.z};
}
EK::Point_3 ecg(const Point3& p) {
  return {p.x, p.y, p.z};
}

// A feature for the intersection test: a facet triangle, a loose segment or an isolated point.
struct Feature {
  enum Kind { triangle, segment, point } kind;
  std::array<PointId, 3> v;
  std::int64_t owner; // facet index for triangles, segment index, point index
};

using Box = CGAL::Box_intersection_d::Box_with_handle_d<double, 3, const Feature*,
                                                        CGAL::Box_intersection_d::ID_EXPLICIT>;

class Reporter {
public:
  Reporter(std::vector<Issue>& issues, std::size_t cap) : issues_(issues), cap_(cap) {}
  void add(const std::string& check, const std::string& message, const Point3& where) {
    std::size_t& n = count_[check];
    if (n++ < cap_) issues_.push_back({check, message, where});
  }
  void close() {
    for (const auto& [check, n] : count_)
      if (n > cap_)
        issues_.push_back(
            {check, fmt::format("... and {} more '{}' problems", n - cap_, check), {}});
  }
  std::size_t count(const std::string& check) const {
    auto it = count_.find(check);
    return it == count_.end() ? 0 : it->second;
  }

private:
  std::vector<Issue>& issues_;
  std::size_t cap_;
  std::map<std::string, std::size_t> count_;
};

int shared_corners(const Feature& a, const Feature& b, int na, int nb, PointId* shared) {
  int k = 0;
  for (int i = 0; i < na; ++i)
    for (int j = 0; j < nb; ++j)
      if (a.v[i] == b.v[j]) shared[k++] = a.v[i];
  return k;
}

// Triangle-triangle: do they meet other than in the corners or edge they share?
bool triangles_intersect(const Plc& plc, const Feature& a, const Feature& b) {
  PointId s[3];
  const int k = shared_corners(a, b, 3, 3, s);
  auto pa = [&](int i) { return cg(plc.points[a.v[i]]); };
  auto pb = [&](int i) { return cg(plc.points[b.v[i]]); };
  if (k == 0)
    return CGAL::do_intersect(K::Triangle_3(pa(0), pa(1), pa(2)),
                              K::Triangle_3(pb(0), pb(1), pb(2)));
  if (k == 3) return true; // the same triangle twice: overlapping facets
  auto other = [&](const Feature& f, int skip_count) {
    std::vector<PointId> rest;
    for (int i = 0; i < 3; ++i)
      if (std::find(s, s + skip_count, f.v[i]) == s + skip_count) rest.push_back(f.v[i]);
    return rest;
  };
  if (k == 2) {
    // A shared edge: they overlap only if coplanar with both third corners on one side.
    const P3 p = cg(plc.points[s[0]]), q = cg(plc.points[s[1]]);
    const P3 c = cg(plc.points[other(a, 2)[0]]), d = cg(plc.points[other(b, 2)[0]]);
    return CGAL::coplanar(p, q, c, d) && CGAL::coplanar_orientation(p, q, c, d) == CGAL::POSITIVE;
  }
  // One shared corner: they meet beyond it iff an opposite edge of one meets the other.
  const auto ra = other(a, 1), rb = other(b, 1);
  const K::Triangle_3 ta(pa(0), pa(1), pa(2)), tb(pb(0), pb(1), pb(2));
  return CGAL::do_intersect(K::Segment_3(cg(plc.points[ra[0]]), cg(plc.points[ra[1]])), tb) ||
         CGAL::do_intersect(K::Segment_3(cg(plc.points[rb[0]]), cg(plc.points[rb[1]])), ta);
}

// Is an exact intersection object only the shared corner `c` (or empty)?
template <class Result> bool only_corner(const Result& r, const EK::Point_3& c) {
  if (!r) return true;
  if (const EK::Point_3* p = boost::get<EK::Point_3>(&*r)) return *p == c;
  return false;
}

// Segment against a triangle or a segment, or a point against either, with shared corners.
bool features_intersect(const Plc& plc, const Feature& a, const Feature& b) {
  const int na = a.kind == Feature::triangle ? 3 : a.kind == Feature::segment ? 2 : 1;
  const int nb = b.kind == Feature::triangle ? 3 : b.kind == Feature::segment ? 2 : 1;
  if (na == 3 && nb == 3) return triangles_intersect(plc, a, b);
  PointId s[3];
  const int k = shared_corners(a, b, na, nb, s);
  if (na == 1 || nb == 1) {
    if (k > 0) return false;
    const Feature& p = na == 1 ? a : b;
    const Feature& o = na == 1 ? b : a;
    const P3 x = cg(plc.points[p.v[0]]);
    if (o.kind == Feature::point) return false;
    if (o.kind == Feature::segment)
      return K::Segment_3(cg(plc.points[o.v[0]]), cg(plc.points[o.v[1]])).has_on(x);
    return CGAL::do_intersect(
        K::Triangle_3(cg(plc.points[o.v[0]]), cg(plc.points[o.v[1]]), cg(plc.points[o.v[2]])), x);
  }
  const Feature& seg = na == 2 ? a : b;
  const Feature& o = na == 2 ? b : a;
  const EK::Segment_3 es(ecg(plc.points[seg.v[0]]), ecg(plc.points[seg.v[1]]));
  if (k == 2) return o.kind == Feature::segment; // the same segment twice; an edge of the triangle
  if (o.kind == Feature::segment) {
    const EK::Segment_3 eo(ecg(plc.points[o.v[0]]), ecg(plc.points[o.v[1]]));
    if (k == 0) return CGAL::do_intersect(es, eo);
    return !only_corner(CGAL::intersection(es, eo), ecg(plc.points[s[0]]));
  }
  const EK::Triangle_3 et(ecg(plc.points[o.v[0]]), ecg(plc.points[o.v[1]]),
                          ecg(plc.points[o.v[2]]));
  if (k == 0) return CGAL::do_intersect(es, et);
  return !only_corner(CGAL::intersection(es, et), ecg(plc.points[s[0]]));
}

std::string describe_feature(const Plc& plc, const Feature& f) {
  switch (f.kind) {
  case Feature::triangle:
    return describe_facet(plc, static_cast<std::size_t>(f.owner));
  case Feature::segment:
    return fmt::format("segment {} {}-{}", f.owner, format_point(plc.points[f.v[0]]),
                       format_point(plc.points[f.v[1]]));
  case Feature::point:
    return fmt::format("point {} {}", f.owner, format_point(plc.points[f.v[0]]));
  }
  return "";
}

Point3 centroid(const Plc& plc, const Feature& f) {
  const int n = f.kind == Feature::triangle ? 3 : f.kind == Feature::segment ? 2 : 1;
  Point3 c{0, 0, 0};
  for (int i = 0; i < n; ++i) {
    c.x += plc.points[f.v[i]].x / n;
    c.y += plc.points[f.v[i]].y / n;
    c.z += plc.points[f.v[i]].z / n;
  }
  return c;
}

std::uint64_t edge_key(PointId a, PointId b) {
  if (a > b) std::swap(a, b);
  return (static_cast<std::uint64_t>(a) << 32) | b;
}

} // namespace

ValidationSummary validate_plc(const Plc& plc, const std::vector<FacetTriangulation>& tri,
                               const ValidationOptions& options, std::vector<Issue>& issues) {
  ValidationSummary sum;
  Reporter rep(issues, options.max_reported_per_check);

  // Planarity: every corner within the tolerance of the facet's plane, the mid-plane of the
  // slab normal to the facet's normal that holds its corners.
  for (std::size_t f = 0; f < plc.facets.size(); ++f) {
    const Facet& facet = plc.facets[f];
    const Point3& n = facet.normal;
    double lo = HUGE_VAL, hi = -HUGE_VAL;
    for (const auto& l : facet.polygons)
      for (PointId v : l) {
        const double d = n.x * plc.points[v].x + n.y * plc.points[v].y + n.z * plc.points[v].z;
        lo = std::min(lo, d);
        hi = std::max(hi, d);
      }
    const double mid = (lo + hi) / 2;
    double worst = 0;
    PointId worst_v = facet.polygons[0][0];
    for (const auto& l : facet.polygons)
      for (PointId v : l) {
        const double dev =
            std::fabs(n.x * plc.points[v].x + n.y * plc.points[v].y + n.z * plc.points[v].z - mid);
        if (dev > worst) {
          worst = dev;
          worst_v = v;
        }
      }
    sum.max_planarity_deviation = std::max(sum.max_planarity_deviation, worst);
    if (n.x == 0 && n.y == 0 && n.z == 0) {
      rep.add("degenerate", describe_facet(plc, f) + ": its corners are collinear (no plane)",
              plc.points[worst_v]);
    } else if (worst > options.planarity_tolerance_abs) {
      rep.add("non_planar",
              fmt::format("{}: not planar: corner {} {} lies {:.3g} from the facet's plane "
                          "(tolerance {:.3g})",
                          describe_facet(plc, f), worst_v, format_point(plc.points[worst_v]), worst,
                          options.planarity_tolerance_abs),
              plc.points[worst_v]);
    }
  }

  // Duplicate facets: the same corners, in any order.
  {
    std::map<std::vector<PointId>, std::size_t> seen;
    for (std::size_t f = 0; f < plc.facets.size(); ++f) {
      std::vector<PointId> key;
      for (const auto& l : plc.facets[f].polygons)
        key.insert(key.end(), l.begin(), l.end());
      std::sort(key.begin(), key.end());
      auto [it, fresh] = seen.emplace(key, f);
      if (!fresh)
        rep.add("duplicate",
                fmt::format("{} and {} have the same corners", describe_facet(plc, it->second),
                            describe_facet(plc, f)),
                plc.points[key[0]]);
    }
  }

  // Intersections between features of different facets, loose segments and isolated points.
  std::vector<Feature> features;
  std::unordered_map<std::uint64_t, int> tri_edges;
  std::vector<char> point_used(plc.points.size(), 0);
  // CGAL's intersections take no triangle of collinear corners and no segment of no length:
  // such an element is a problem of its own, and is left out of the intersection tests (its
  // edges and corners still count as used).
  for (std::size_t f = 0; f < tri.size(); ++f)
    for (const auto& t : tri[f].triangles) {
      for (int i = 0; i < 3; ++i) {
        ++tri_edges[edge_key(t[i], t[(i + 1) % 3])];
        point_used[t[i]] = 1;
      }
      const P3 a = cg(plc.points[t[0]]), b = cg(plc.points[t[1]]), c = cg(plc.points[t[2]]);
      if (CGAL::collinear(a, b, c)) {
        rep.add("degenerate",
                fmt::format("{}: a triangle of its triangulation has collinear corners {}, {} "
                            "and {}",
                            describe_facet(plc, f), t[0], t[1], t[2]),
                plc.points[t[0]]);
        continue;
      }
      features.push_back({Feature::triangle, t, static_cast<std::int64_t>(f)});
    }
  for (std::size_t s = 0; s < plc.segments.size(); ++s) {
    const Segment& seg = plc.segments[s];
    point_used[seg.a] = point_used[seg.b] = 1;
    if (plc.points[seg.a] == plc.points[seg.b]) {
      rep.add("degenerate",
              fmt::format("segment {}: its endpoints {} and {} are at the same place {}", s, seg.a,
                          seg.b, format_point(plc.points[seg.a])),
              plc.points[seg.a]);
      continue;
    }
    if (tri_edges.count(edge_key(seg.a, seg.b))) continue;
    features.push_back({Feature::segment, {seg.a, seg.b, 0}, static_cast<std::int64_t>(s)});
  }
  for (std::size_t p = 0; p < plc.points.size(); ++p)
    if (!point_used[p])
      features.push_back(
          {Feature::point, {static_cast<PointId>(p), 0, 0}, static_cast<std::int64_t>(p)});

  std::vector<Box> boxes;
  boxes.reserve(features.size());
  for (const auto& f : features) {
    const int n = f.kind == Feature::triangle ? 3 : f.kind == Feature::segment ? 2 : 1;
    CGAL::Bbox_3 b = cg(plc.points[f.v[0]]).bbox();
    for (int i = 1; i < n; ++i)
      b += cg(plc.points[f.v[i]]).bbox();
    boxes.emplace_back(b, &f);
  }
  // One problem per pair of elements (facets, segments, points), however many of their
  // triangles meet: the count and one place are enough to find it.
  struct Hit {
    const Feature* a;
    const Feature* b;
    std::size_t pairs = 0;
  };
  std::map<std::array<std::int64_t, 4>, Hit> hits;
  auto callback = [&](const Box& ba, const Box& bb) {
    const Feature* a = ba.handle();
    const Feature* b = bb.handle();
    if (a->kind == Feature::triangle && b->kind == Feature::triangle && a->owner == b->owner)
      return;
    if (!features_intersect(plc, *a, *b)) return;
    std::array<std::int64_t, 4> key{a->kind, a->owner, b->kind, b->owner};
    if (std::make_pair(key[0], key[1]) > std::make_pair(key[2], key[3])) {
      std::swap(a, b);
      key = {a->kind, a->owner, b->kind, b->owner};
    }
    Hit& h = hits.try_emplace(key, Hit{a, b, 0}).first->second;
    ++h.pairs;
  };
  CGAL::box_self_intersection_d(boxes.begin(), boxes.end(), callback);
  for (const auto& [key, h] : hits) {
    const Point3 where = centroid(plc, *h.a);
    rep.add(
        "intersection",
        fmt::format("{} and {} intersect other than in their shared boundary, near {}{}",
                    describe_feature(plc, *h.a), describe_feature(plc, *h.b), format_point(where),
                    h.pairs > 1 ? fmt::format(" ({} pairs of their triangles meet)", h.pairs) : ""),
        where);
  }

  // A closed volume: every boundary edge of a facet is shared with another facet (or the same
  // facet's other side, for a segment inside it).
  if (plc.expects_volume) {
    std::unordered_map<std::uint64_t, std::pair<int, std::size_t>> sides;
    for (std::size_t f = 0; f < tri.size(); ++f) {
      std::unordered_map<std::uint64_t, int> local;
      for (const auto& t : tri[f].triangles)
        for (int i = 0; i < 3; ++i)
          ++local[edge_key(t[i], t[(i + 1) % 3])];
      for (const auto& [key, n] : local)
        if (n == 1) {
          auto& s = sides[key];
          ++s.first;
          s.second = f;
        }
    }
    std::vector<std::pair<std::uint64_t, std::size_t>> open;
    for (const auto& [key, s] : sides)
      if (s.first == 1) open.emplace_back(key, s.second);
    std::sort(open.begin(), open.end());
    for (const auto& [key, f] : open) {
      const Point3& a = plc.points[key >> 32];
      const Point3& b = plc.points[key & 0xffffffffu];
      rep.add("open",
              fmt::format("open surface: the edge {}-{} bounds only {}, but a closed volume is "
                          "expected (pass --allow-open for a surface that encloses nothing)",
                          format_point(a), format_point(b), describe_facet(plc, f)),
              a);
    }
  }

  if (plc.expects_volume && plc.facets.empty())
    rep.add("open", "no facet: nothing encloses a volume",
            plc.points.empty() ? Point3{} : plc.points[0]);

  sum.non_planar = rep.count("non_planar");
  sum.intersections = rep.count("intersection");
  sum.degenerate = rep.count("degenerate");
  sum.open_edges = rep.count("open");
  sum.duplicates = rep.count("duplicate");
  rep.close();
  return sum;
}

} // namespace collarmesh::importers
