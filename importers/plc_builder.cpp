// Import stage, PLC build: weld coincident points, merge coplanar adjacent polygons of one
// source into facets (with their holes), derive the segments, and count everything it changed.
#include "plc_builder.hpp"

#include "facet_triangulation.hpp"
#include "plane_snap.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <map>
#include <numeric>
#include <tuple>
#include <unordered_map>

namespace collarmesh::importers {

namespace {

using geom::add;
using geom::dot;
using geom::norm;
using geom::sub;
Point3 scaled(const Point3& a, double s) {
  return geom::mul(s, a);
}

std::uint64_t edge_key(PointId a, PointId b) {
  if (a > b) std::swap(a, b);
  return (static_cast<std::uint64_t>(a) << 32) | b;
}

// The number of distinct indices in a loop.
std::size_t distinct(std::vector<std::uint32_t> loop) {
  std::sort(loop.begin(), loop.end());
  return std::size_t(std::unique(loop.begin(), loop.end()) - loop.begin());
}

// Welds points closer than `tol` (`box` bounds them) on a hash grid: the first point (in file
// order) of a cluster represents it, so the result does not depend on anything but the input.
// Answers each point's index among the welded points `out`.
std::vector<PointId> weld(const std::vector<Point3>& pts, const Box3& box, double tol,
                          std::vector<Point3>& out) {
  std::vector<PointId> map(pts.size());
  // Grid cells of side `cell`, at least tol (so the 27 cells around a point hold every point
  // within tol of it), counted from the box's lowest corner and at most 2^40 to a side: a cell's
  // index, its neighbours' and their hash stay far from overflow, which a tolerance far below
  // the coordinates' size reached (fuzz_read_step: 200 / 1.44e-9 times the hash's prime).
  const Point3& lo = box.min;
  const double extent =
      box.empty() ? 0 : std::max({box.max.x - lo.x, box.max.y - lo.y, box.max.z - lo.z});
  // Points spread wider than the largest double apart: only exact repeats are welded.
  if (!std::isfinite(extent)) tol = 0;
  if (tol <= 0) {
    std::map<Point3, PointId> seen;
    for (std::size_t i = 0; i < pts.size(); ++i) {
      auto [it, fresh] = seen.emplace(pts[i], static_cast<PointId>(out.size()));
      if (fresh) out.push_back(pts[i]);
      map[i] = it->second;
    }
    return map;
  }
  const double cell = std::max(tol, extent / 0x1p40);
  struct CellHash {
    std::size_t operator()(const std::array<long long, 3>& c) const {
      auto u = [](long long x) { return static_cast<std::uint64_t>(x); }; // wraps, defined
      return std::hash<std::uint64_t>()(u(c[0]) * 73856093u ^ u(c[1]) * 19349663u ^
                                        u(c[2]) * 83492791u);
    }
  };
  std::unordered_map<std::array<long long, 3>, std::vector<PointId>, CellHash> grid;
  auto cell_of = [&](const Point3& p) {
    return std::array<long long, 3>{static_cast<long long>(std::floor((p.x - lo.x) / cell)),
                                    static_cast<long long>(std::floor((p.y - lo.y) / cell)),
                                    static_cast<long long>(std::floor((p.z - lo.z) / cell))};
  };
  for (std::size_t i = 0; i < pts.size(); ++i) {
    const auto c = cell_of(pts[i]);
    PointId found = static_cast<PointId>(-1);
    for (long long dx = -1; dx <= 1 && found == PointId(-1); ++dx)
      for (long long dy = -1; dy <= 1 && found == PointId(-1); ++dy)
        for (long long dz = -1; dz <= 1 && found == PointId(-1); ++dz) {
          auto it = grid.find({c[0] + dx, c[1] + dy, c[2] + dz});
          if (it == grid.end()) continue;
          for (PointId q : it->second)
            if (norm(sub(out[q], pts[i])) <= tol) {
              found = q;
              break;
            }
        }
    if (found == PointId(-1)) {
      found = static_cast<PointId>(out.size());
      out.push_back(pts[i]);
      grid[c].push_back(found);
    }
    map[i] = found;
  }
  return map;
}

// The points at a loop's corners.
std::vector<Point3> corners_of(const std::vector<PointId>& loop, const std::vector<Point3>& at) {
  std::vector<Point3> pts;
  pts.reserve(loop.size());
  for (PointId v : loop)
    pts.push_back(at[v]);
  return pts;
}

// The input polygons, welded, with what the merge needs to know of each.
struct WorkPolygon {
  std::uint32_t origin = 0; // the soup polygon it is (or is a piece of)
  std::vector<std::vector<PointId>> loops;
  Point3 normal; // unit, from the first loop; zero if it has no area
  bool mergeable = false;
};

// Splits each closed loop where it visits a corner a second time: the stretch between the two
// visits is a closed loop of its own.
std::vector<std::vector<PointId>>
split_at_repeated_corners(const std::vector<std::vector<PointId>>& loops) {
  std::vector<std::vector<PointId>> out;
  for (const auto& loop : loops) {
    std::vector<PointId> path;
    std::unordered_map<PointId, std::size_t> at;
    for (PointId v : loop) {
      auto it = at.find(v);
      if (it == at.end()) {
        at.emplace(v, path.size());
        path.push_back(v);
        continue;
      }
      const std::size_t from = it->second;
      if (path.size() - from >= 3)
        out.emplace_back(path.begin() + static_cast<std::ptrdiff_t>(from), path.end());
      for (std::size_t k = from + 1; k < path.size(); ++k)
        at.erase(path[k]);
      path.resize(from + 1);
    }
    if (path.size() >= 3) out.push_back(std::move(path));
  }
  return out;
}

} // namespace

BuildResult build_plc(const SurfaceSoup& soup, const BuildOptions& options) {
  BuildResult result;
  BuildReport& rep = result.report;
  Plc& plc = result.plc;
  rep.input_points = soup.points.size();
  rep.input_polygons = soup.polygons.size();
  plc.expects_volume = soup.expects_volume && !options.allow_open;
  plc.sources = soup.sources;
  plc.holes = soup.holes;
  plc.regions = soup.regions;
  plc.seeds_every_region = soup.seeds_every_region && !soup.regions.empty();

  Box3 box;
  for (const auto& p : soup.points)
    box.add(p);
  rep.diagonal = box.diagonal();
  // Single-precision data is only as exact as its roundings: points closer than a few of them
  // are one point, and a face is flat only to a few of them.
  double rounding = 0; // one float rounding at the largest coordinate magnitude
  if (soup.single_precision) {
    double magnitude = 0;
    for (const auto& p : soup.points)
      magnitude = std::max({magnitude, std::fabs(p.x), std::fabs(p.y), std::fabs(p.z)});
    rounding = std::ldexp(magnitude, -24);
  }
  rep.weld_tolerance_abs = options.weld_tolerance.value_or(kDefaultWeldTolerance) * rep.diagonal;
  if (!options.weld_tolerance && kSinglePrecisionRoundings * rounding > rep.weld_tolerance_abs) {
    rep.weld_tolerance_abs = kSinglePrecisionRoundings * rounding;
    rep.weld_single_precision = true;
  }
  rep.coplanar_tolerance_abs =
      options.coplanar_tolerance.value_or(kDefaultCoplanarTolerance) * rep.diagonal;
  if (!options.coplanar_tolerance &&
      kSinglePrecisionCoplanarRoundings * rounding > rep.coplanar_tolerance_abs) {
    rep.coplanar_tolerance_abs = kSinglePrecisionCoplanarRoundings * rounding;
    rep.coplanar_single_precision = true;
  }
  rep.merged_coplanar = options.merge_coplanar.value_or(!soup.is_plc);

  // 1. Weld.
  std::vector<Point3> welded;
  const std::vector<PointId> wmap = weld(soup.points, box, rep.weld_tolerance_abs, welded);
  rep.points_welded = soup.points.size() - welded.size();

  // 2. Welded polygons; consecutive repeated corners removed and counted, collapses reported.
  // A surface mesh polygon that is not planar has no surface of its own: it is split into
  // triangles (counted); a PLC file's facet claims planarity, so there it stays for the verdict.
  std::vector<WorkPolygon> work;
  work.reserve(soup.polygons.size());
  for (std::uint32_t i = 0; i < soup.polygons.size(); ++i) {
    const SoupPolygon& sp = soup.polygons[i];
    WorkPolygon wp;
    wp.origin = i;
    bool collapsed = false;
    for (const auto& loop : sp.loops) {
      std::vector<PointId> l;
      for (std::uint32_t v : loop) {
        const PointId w = wmap[v];
        if (!l.empty() && l.back() == w) {
          ++rep.repeated_corners_removed;
          continue;
        }
        l.push_back(w);
      }
      if (l.size() > 1 && l.front() == l.back() && loop.size() > 2) {
        l.pop_back();
        ++rep.repeated_corners_removed;
      }
      if (loop.size() >= 3 && l.size() < 3 && !soup.is_plc && distinct(loop) >= 3) {
        collapsed = true; // a sliver the weld closed: it has no area left to mesh
        break;
      }
      if (loop.size() >= 3 && l.size() < 3) {
        result.issues.push_back(
            {"degenerate",
             fmt::format("input polygon {}{}: has fewer than 3 distinct corners (after welding "
                         "points closer than {:.3g})",
                         i, sp.line ? fmt::format(" (line {})", sp.line) : "",
                         rep.weld_tolerance_abs),
             welded[l.empty() ? 0 : l[0]]});
      }
      wp.loops.push_back(std::move(l));
    }
    if (collapsed) {
      ++rep.polygons_collapsed;
      continue;
    }
    std::vector<WorkPolygon> pieces;
    if (!soup.is_plc && wp.loops.size() == 1 && wp.loops[0].size() > 3) {
      const std::vector<Point3> pts = corners_of(wp.loops[0], welded);
      const double dev = planarity_deviation(pts, soup.single_precision ? flattest_normal(pts)
                                                                        : newell_normal(pts));
      if (dev > rep.coplanar_tolerance_abs) {
        std::vector<std::array<std::size_t, 3>> tris;
        if (triangulate_polygon_3d(pts, tris)) {
          ++rep.non_planar_polygons_split;
          rep.max_split_deviation = std::max(rep.max_split_deviation, dev);
          for (const auto& t : tris) {
            WorkPolygon piece;
            piece.origin = i;
            piece.loops = {{wp.loops[0][t[0]], wp.loops[0][t[1]], wp.loops[0][t[2]]}};
            pieces.push_back(std::move(piece));
          }
        }
      }
    }
    if (pieces.empty()) pieces.push_back(std::move(wp));
    for (auto& piece : pieces) {
      if (!piece.loops.empty() && piece.loops[0].size() >= 3) {
        const std::vector<Point3> pts = corners_of(piece.loops[0], welded);
        const Point3 n = newell_normal(pts);
        const double len = norm(n);
        // Noisy corners (single precision) lie closer to a fitted plane than to Newell's.
        if (len > 0)
          piece.normal = soup.single_precision ? flattest_normal(pts) : scaled(n, 1 / len);
        piece.mergeable =
            rep.merged_coplanar && piece.loops.size() == 1 && sp.hole_points.empty() && len > 0;
      }
      work.push_back(std::move(piece));
    }
  }

  // 3. Facets: merge coplanar neighbours of one source across edges two polygons share.
  std::unordered_map<std::uint64_t, std::vector<std::uint32_t>> edge_polygons;
  if (rep.merged_coplanar) {
    for (std::uint32_t i = 0; i < work.size(); ++i) {
      if (!work[i].mergeable) continue;
      const auto& l = work[i].loops[0];
      for (std::size_t k = 0; k < l.size(); ++k)
        edge_polygons[edge_key(l[k], l[(k + 1) % l.size()])].push_back(i);
    }
    // Edges that also bound an unmergeable polygon count for the "exactly two" rule too.
    for (std::uint32_t i = 0; i < work.size(); ++i) {
      if (work[i].mergeable) continue;
      for (const auto& l : work[i].loops) {
        if (l.size() < 2) continue;
        const std::size_t edges = l.size() == 2 ? 1 : l.size();
        for (std::size_t k = 0; k < edges; ++k) {
          auto it = edge_polygons.find(edge_key(l[k], l[(k + 1) % l.size()]));
          if (it != edge_polygons.end()) it->second.push_back(static_cast<std::uint32_t>(-1));
        }
      }
    }
  }

  // The polygons each facet will be made of, and its normal.
  struct Group {
    std::vector<std::uint32_t> members;
    Point3 normal;
    int level = 0;       // 0: merged at the coplanar tolerance; 1: at double data's; 2: apart
    bool flatten = true; // single precision: its corners go onto one plane (or it is split)
  };
  std::vector<char> taken(work.size(), 0);
  // The facet grown from polygon `seed` over polygons not yet taken. Flood across edges with
  // exactly two polygons. Every member is tested against one plane, so that a gently curved
  // surface never drifts into one "planar" facet: the seed polygon's, or if `fitted` the plane
  // fitted to the members taken so far (the sum of their Newell normals, through their
  // area-weighted centroid), since in single-precision data a sliver seed's plane is tilted by
  // the rounding and would cut a flat face short (cgal/am.off: 10 facets for 9 faces). A fitted
  // plane that ends farther than the tolerance from a member's corner is not taken: the flood
  // is redone with the seed's plane.
  auto grow = [&](std::uint32_t seed, double tolerance, bool fitted) {
    const SoupPolygon& sp = soup.polygons[work[seed].origin];
    Group group{{seed}, work[seed].normal};
    std::vector<std::uint32_t>& members = group.members;
    taken[seed] = 1;
    if (!work[seed].mergeable) return group;
    Point3 normal_sum{0, 0, 0}, centroid_sum{0, 0, 0};
    double area_sum = 0;
    PlaneEquation plane{work[seed].normal, 0};
    auto take = [&](const WorkPolygon& w) {
      const std::vector<Point3> pts = corners_of(w.loops[0], welded);
      const Point3 nn = newell_normal(pts);
      const double a = norm(nn);
      Point3 c{0, 0, 0};
      for (const auto& q : pts)
        c = add(c, q);
      c = scaled(c, 1.0 / double(pts.size()));
      normal_sum = add(normal_sum, nn);
      centroid_sum = add(centroid_sum, scaled(c, a));
      area_sum += a;
      const double len = norm(normal_sum);
      if (len > 0 && area_sum > 0) {
        plane.n = scaled(normal_sum, 1 / len);
        plane.c = dot(plane.n, scaled(centroid_sum, 1 / area_sum));
      }
    };
    auto near_plane = [&](const WorkPolygon& w) {
      for (PointId v : w.loops[0])
        if (std::fabs(dot(plane.n, welded[v]) - plane.c) > tolerance) return false;
      return true;
    };
    auto flood = [&](bool fit) {
      for (std::size_t m = 0; m < members.size(); ++m) {
        const auto& l = work[members[m]].loops[0];
        for (std::size_t k = 0; k < l.size(); ++k) {
          const auto& inc = edge_polygons[edge_key(l[k], l[(k + 1) % l.size()])];
          if (inc.size() != 2) continue;
          const std::uint32_t other = inc[0] == members[m] ? inc[1] : inc[0];
          if (other == static_cast<std::uint32_t>(-1) || taken[other]) continue;
          const WorkPolygon& o = work[other];
          const SoupPolygon& osp = soup.polygons[o.origin];
          if (!o.mergeable || osp.source != sp.source || osp.marker != sp.marker ||
              dot(o.normal, plane.n) <= 0 || !near_plane(o))
            continue;
          taken[other] = 1;
          members.push_back(other);
          if (fit) take(o);
        }
      }
    };
    take(work[seed]);
    const PlaneEquation seed_plane = plane;
    flood(fitted);
    // A neighbour turned away while the fitted plane was still a few members' is asked again
    // of the plane of all of them, until none joins.
    for (std::size_t before = 0; fitted && before != members.size();) {
      before = members.size();
      flood(true);
    }
    bool from_fit = false;
    if (fitted && members.size() > 1) {
      if (std::all_of(members.begin(), members.end(),
                      [&](std::uint32_t m) { return near_plane(work[m]); })) {
        group.normal = plane.n; // the fitted plane's, not the seed's
        from_fit = true;
      } else {
        for (std::size_t m = 1; m < members.size(); ++m)
          taken[members[m]] = 0;
        members.resize(1);
        plane = seed_plane;
        flood(false);
      }
    }
    if (!from_fit && members.size() > 1) {
      // The facet's normal is its members' (the sum of their Newell normals), not the seed's:
      // a sliver seed, a tenth of a degree wide, has a normal tilted by its rounding (3e-8 on
      // step/trj2_io1's strips, where the refinement then ran ten times as long).
      Point3 sum{0, 0, 0};
      for (std::uint32_t m : members)
        sum = add(sum, newell_normal(corners_of(work[m].loops[0], welded)));
      if (norm(sum) > 0) group.normal = geom::unit(sum);
    }
    std::sort(members.begin(), members.end());
    return group;
  };
  std::vector<Group> groups;
  for (std::uint32_t seed = 0; seed < work.size(); ++seed)
    if (!taken[seed])
      groups.push_back(grow(seed, rep.coplanar_tolerance_abs, soup.single_precision));

  // 3b. Facets made flat (single-precision data; double data below): the corners of a merged facet,
  // or of a polygon of more than three, lie within the coplanar tolerance of a plane, not on it,
  // and the tetrahedralization of such a noisy plane is full of slivers whose huge circumspheres
  // make every later insertion near it conflict with thousands of cells (cgal/am.off's conformity
  // crawled so). Each corner moves to the nearest point of its facets' planes (the fitted plane of
  // a merged facet, Newell's of a polygon). A facet whose corners cannot all go onto its plane (a
  // corner on more planes than it can meet, as where non-planar quads of a curved surface meet:
  // cgal/double-torus-example.off) is no plane face: it is merged again as double data would be
  // (the seed polygon's plane, 1e-9 of the diagonal), then split into its polygons, and a polygon
  // into triangles, and the moves are solved anew from the points as read, until every facet is
  // flat to rounding (below). Each round splits at least one facet, so the rounds end.

  // Calls visit(v) on every corner of every member of g (a corner shared by members, once each).
  auto corners = [&](const Group& g, auto visit) {
    for (auto m : g.members)
      for (PointId v : work[m].loops[0])
        visit(v);
  };
  auto needs_plane = [&](const Group& g) {
    if (!g.flatten || !(norm(g.normal) > 0)) return false;
    const auto& loops = work[g.members[0]].loops;
    return g.members.size() > 1 || (loops.size() == 1 && loops[0].size() > 3);
  };
  // Half the slab along its normal that holds g's corners, as the validation measures it.
  auto spread_of = [&](const Group& g) {
    double lo = HUGE_VAL, hi = -HUGE_VAL;
    corners(g, [&](PointId v) {
      lo = std::min(lo, dot(g.normal, welded[v]));
      hi = std::max(hi, dot(g.normal, welded[v]));
    });
    return hi - lo;
  };
  // Flat to rounding, a thousandth of the double-precision tolerance: a corner put on three of
  // its planes may end off a fourth that it was farther from before, and the collar and the
  // refinement place points on a facet by its normal, which a facet not flat tilts against its
  // triangles. On cgal/mpi.off quad 42 ended 1.3e-9 out of plane (a needle between its corners 5
  // and 18, 0.019 apart, tilts a triangle 2.8e-7 at the far corner), mesh vertices on it lay up to
  // 1.7e-8 off the plane of three of its corners, and `collarmesh verify` found 3.5 of its 8.0
  // units of area covered. Split, its triangles are flat.
  const double flat = kDefaultCoplanarTolerance * rep.diagonal, flat_to_rounding = 2e-3 * flat;
  // Double data is flat as written, or its facets within the tolerance (1e-9 of the diagonal)
  // are put on their planes, once, by moves within twice the tolerance: a TetGen quad with a
  // corner 1e-8 off the plane of the others and a short edge had 12.5 of its 19.9 units of area
  // covered (tests/data/prism-tilted-quad.poly). Nothing of it is split or moved farther: a
  // facet beyond the tolerance is the input's, and the validation names it.
  // CAD data is left as it is: its reader puts planar faces on the B-rep's planes, and what it
  // leaves within the tolerance (triangles of a curved face merged as one facet: 448 corners on
  // step/bm2_ec_lever-A.stp, 2286 on bug32596_abc_0_13.step) meshes and verifies as written;
  // making those flat changes parts whose checks take hours.
  const bool single = soup.single_precision;
  const bool cad = soup.format == "step" || soup.format == "iges" || soup.format == "brep";
  std::vector<char> within(groups.size(), 1);
  bool noisy = single;
  if (!single && !cad)
    for (std::size_t g = 0; g < groups.size(); ++g) {
      if (!needs_plane(groups[g])) continue;
      const double spread = spread_of(groups[g]);
      within[g] = spread <= 2 * rep.coplanar_tolerance_abs;
      noisy = noisy || (within[g] && spread > flat_to_rounding);
    }
  if (noisy) {
    const std::vector<Point3> original = welded;
    // How far a corner may move: twice the tolerance, or a hundredth of its shortest edge. Where
    // two of its planes meet at a tiny dihedral angle (the quads of a finely faceted gear flank,
    // 0.06 degrees apart on cgal/pinion_small.off) their intersection is ill-conditioned and the
    // move runs along them, tangent to the surface: the shape changes by the move times that
    // angle, and a hundredth of an edge cannot fold a polygon.
    std::vector<double> shortest(welded.size(), HUGE_VAL);
    for (const WorkPolygon& w : work)
      for (const auto& l : w.loops)
        for (std::size_t k = 0; k < l.size(); ++k) {
          const PointId a = l[k], b = l[(k + 1) % l.size()];
          const double e = norm(sub(welded[a], welded[b]));
          shortest[a] = std::min(shortest[a], e);
          shortest[b] = std::min(shortest[b], e);
        }
    std::vector<double> limit(welded.size(), 2 * rep.coplanar_tolerance_abs);
    for (std::size_t v = 0; v < welded.size(); ++v)
      if (single && std::isfinite(shortest[v]))
        limit[v] = std::max(limit[v], kTangentialMove * shortest[v]);
    for (;;) {
      welded = original;
      std::vector<std::vector<PlaneEquation>> planes_of(welded.size());
      for (std::size_t g = 0; g < groups.size(); ++g) {
        if (!needs_plane(groups[g]) || !(single || within[g])) continue;
        double c = 0;
        std::size_t count = 0;
        corners(groups[g], [&](PointId v) {
          c += dot(groups[g].normal, welded[v]);
          ++count;
        });
        c /= double(count);
        corners(groups[g], [&](PointId v) { planes_of[v].push_back({groups[g].normal, c}); });
      }
      const SnapResult snap = snap_to_planes(welded, planes_of, limit);
      rep.points_flattened = snap.moved;
      rep.max_flatten_move = snap.largest;
      rep.flatten_refused = snap.refused;
      // Which facets are flat to rounding now.
      std::vector<char> is_flat(groups.size(), 1);
      std::vector<double> spread(groups.size(), 0);
      for (std::size_t g = 0; g < groups.size(); ++g) {
        if (!needs_plane(groups[g])) continue;
        spread[g] = spread_of(groups[g]);
        is_flat[g] = !(spread[g] > flat_to_rounding);
      }
      if (!single || std::all_of(is_flat.begin(), is_flat.end(), [](char f) { return f; })) break;
      // A facet that is not flat waits while a smaller one that is not flat shares a corner with
      // it: a corner refused its moves by a pair of small polygons at a tiny dihedral angle
      // leaves a large face beside them unflat too (cgal/pinion_small.off: each cap, 415
      // triangles, was split for six corners of its teeth's quads), and splitting the small ones
      // first frees the corner. The smallest facet not flat never waits, so each round splits one.
      // Polygons of one member wait by their corner counts, then their spreads (the least flat
      // first), then their order, so that of the unflat polygons around a corner one splits per
      // round: on cgal/mpi.off eleven were split at once, where each split frees corners of the
      // others, and the split of polygon 44 into triangles made a needle of 0.0046 degrees.
      using Key = std::tuple<std::size_t, std::size_t, double, std::size_t>;
      auto key = [&](std::size_t g) {
        return Key{groups[g].members.size(), work[groups[g].members[0]].loops[0].size(), -spread[g],
                   g};
      };
      const Key none{SIZE_MAX, SIZE_MAX, 0, SIZE_MAX};
      std::vector<Key> smallest_unflat(welded.size(), none);
      for (std::size_t g = 0; g < groups.size(); ++g)
        if (!is_flat[g])
          corners(groups[g],
                  [&](PointId v) { smallest_unflat[v] = std::min(smallest_unflat[v], key(g)); });
      std::vector<char> waits(groups.size(), 0);
      for (std::size_t g = 0; g < groups.size(); ++g)
        if (!is_flat[g])
          corners(groups[g], [&](PointId v) {
            if (smallest_unflat[v] < key(g)) waits[g] = 1;
          });
      welded = original; // the split ones are merged again from the data as read
      std::vector<Group> next;
      for (std::size_t g = 0; g < groups.size(); ++g) {
        Group& group = groups[g];
        if (is_flat[g] || waits[g]) {
          next.push_back(std::move(group));
          continue;
        }
        ++rep.facets_split_not_flat;
        if (group.members.size() > 1 && group.level == 0) {
          // Merged again as double data would be (the seed's plane, its tolerance).
          for (auto m : group.members)
            taken[m] = 0;
          for (auto m : group.members)
            if (!taken[m]) {
              next.push_back(grow(m, flat, false));
              next.back().level = 1;
            }
          continue;
        }
        if (group.members.size() > 1) {
          for (auto m : group.members)
            next.push_back({{m}, work[m].normal, 2});
          continue;
        }
        // One polygon: into triangles (of its unmoved corners), or, if that fails, as it is.
        const std::uint32_t m = group.members[0];
        const std::vector<Point3> pts = corners_of(work[m].loops[0], original);
        std::vector<std::array<std::size_t, 3>> tris;
        if (!triangulate_polygon_3d(pts, tris)) {
          group.flatten = false;
          next.push_back(std::move(group));
          continue;
        }
        const std::vector<PointId> loop = work[m].loops[0];
        for (const auto& t : tris) {
          WorkPolygon piece;
          piece.origin = work[m].origin;
          piece.loops = {{loop[t[0]], loop[t[1]], loop[t[2]]}};
          piece.normal = geom::unit(newell_normal(corners_of(piece.loops[0], original)));
          next.push_back({{static_cast<std::uint32_t>(work.size())}, piece.normal, 2});
          work.push_back(std::move(piece));
        }
      }
      groups = std::move(next);
    }
    // The others (triangles, and polygons left as they were) have moved corners: their normals
    // follow.
    for (Group& group : groups) {
      if (needs_plane(group) || group.members.size() != 1) continue;
      const Point3 n =
          geom::unit(newell_normal(corners_of(work[group.members[0]].loops[0], welded)));
      if (norm(n) > 0) group.normal = n;
    }
  }

  // 3c. The facets: each group's polygons, or the boundary of their union.
  std::vector<char> used_point(welded.size(), 0);
  std::vector<char> boundary_point(welded.size(), 0);
  for (const Group& group : groups) {
    const std::vector<std::uint32_t>& members = group.members;
    const std::uint32_t seed = members[0];
    const SoupPolygon& sp = soup.polygons[work[seed].origin];
    Facet facet;
    facet.marker = sp.marker;
    facet.source = sp.source;
    facet.line = sp.line;
    facet.normal = group.normal;
    for (auto m : members)
      facet.input_polygons.push_back(work[m].origin);
    facet.input_polygons.erase(
        std::unique(facet.input_polygons.begin(), facet.input_polygons.end()),
        facet.input_polygons.end());
    if (members.size() == 1) {
      facet.polygons = work[seed].loops;
      facet.holes = sp.hole_points;
    } else {
      // Boundary: directed member edges whose reverse is not a member edge.
      std::unordered_map<std::uint64_t, int> count;
      for (auto m : members) {
        const auto& l = work[m].loops[0];
        for (std::size_t k = 0; k < l.size(); ++k)
          ++count[edge_key(l[k], l[(k + 1) % l.size()])];
      }
      std::multimap<PointId, PointId> out_edges;
      for (auto m : members) {
        const auto& l = work[m].loops[0];
        for (std::size_t k = 0; k < l.size(); ++k) {
          const PointId a = l[k], b = l[(k + 1) % l.size()];
          if (count[edge_key(a, b)] == 1) out_edges.emplace(a, b);
        }
      }
      // Trace loops; at a corner where the region touches itself, take the outgoing edge that
      // comes first clockwise from the incoming one, so that each loop keeps the facet on its
      // left.
      const Point3 n = facet.normal;
      const Point3 u = std::fabs(n.x) < 0.9 ? Point3{0, -n.z, n.y} : Point3{-n.z, 0, n.x};
      const double ul = norm(u);
      const Point3 e1 = scaled(u, 1 / ul);
      const Point3 e2{n.y * e1.z - n.z * e1.y, n.z * e1.x - n.x * e1.z, n.x * e1.y - n.y * e1.x};
      auto angle_of = [&](PointId a, PointId b) {
        const Point3 d = sub(welded[b], welded[a]);
        return std::atan2(dot(d, e2), dot(d, e1));
      };
      std::vector<std::vector<PointId>> loops;
      while (!out_edges.empty()) {
        auto first = out_edges.begin();
        std::vector<PointId> loop{first->first};
        PointId prev = first->first, cur = first->second;
        out_edges.erase(first);
        while (cur != loop.front()) {
          loop.push_back(cur);
          auto range = out_edges.equal_range(cur);
          if (range.first == range.second) break; // open chain: cannot happen for a region
          auto pick = range.first;
          if (std::next(range.first) != range.second) {
            const double back = angle_of(cur, prev);
            double best = 1e9;
            for (auto it = range.first; it != range.second; ++it) {
              double cw = back - angle_of(cur, it->second);
              while (cw <= 0)
                cw += 2 * M_PI;
              if (cw < best) {
                best = cw;
                pick = it;
              }
            }
          }
          prev = cur;
          cur = pick->second;
          out_edges.erase(pick);
        }
        loops.push_back(std::move(loop));
      }
      // A traced loop that passes a corner twice (a hole touching the outer boundary, or the
      // region touching itself) is split there into simple loops, so that each hole is a loop
      // of its own and gets its hole point.
      loops = split_at_repeated_corners(loops);
      if (loops.empty()) {
        // The members' edges all cancel: two of them cover the same area, as a duplicate
        // polygon does, and their union has no boundary to be a facet. Each stays a facet of
        // its own, for the validation to name (fuzz_read_obj found it: tests/data/fuzz/).
        for (auto m : members) {
          Facet alone = facet;
          alone.input_polygons = {work[m].origin};
          alone.polygons = work[m].loops;
          alone.holes = soup.polygons[work[m].origin].hole_points;
          for (const auto& l : alone.polygons)
            for (PointId v : l)
              used_point[v] = boundary_point[v] = 1;
          plc.facets.push_back(std::move(alone));
        }
        continue;
      }
      rep.polygons_merged += members.size();
      // The outer loop has the largest positive area about the normal; the others are holes.
      std::vector<double> area(loops.size());
      for (std::size_t i = 0; i < loops.size(); ++i) {
        const std::vector<Point3> pts = corners_of(loops[i], welded);
        area[i] = 0.5 * dot(newell_normal(pts), n);
      }
      std::size_t outer = std::max_element(area.begin(), area.end()) - area.begin();
      facet.polygons.push_back(loops[outer]);
      for (std::size_t i = 0; i < loops.size(); ++i) {
        if (i == outer) continue;
        facet.polygons.push_back(loops[i]);
        if (area[i] < 0) {
          const std::vector<Point3> pts = corners_of(loops[i], welded);
          Point3 h;
          if (point_inside_loop(pts, n, h)) facet.holes.push_back(h);
        }
      }
    }
    for (const auto& l : facet.polygons)
      for (PointId v : l)
        used_point[v] = boundary_point[v] = 1;
    for (auto m : members)
      for (const auto& l : work[m].loops)
        for (PointId v : l)
          if (!boundary_point[v]) used_point[v] = 2; // inside a merged facet
    plc.facets.push_back(std::move(facet));
  }

  // Polygons of fewer than 3 corners are segments or points in TetGen's files: they stay as
  // polygons of their facet; a facet made only of such polygons is no facet but features.
  std::vector<Facet> facets;
  std::vector<std::pair<PointId, PointId>> loose_segments;
  std::vector<PointId> loose_points;
  for (auto& f : plc.facets) {
    const bool has_area = std::any_of(f.polygons.begin(), f.polygons.end(),
                                      [](const auto& l) { return l.size() >= 3; });
    if (has_area) {
      facets.push_back(std::move(f));
      continue;
    }
    for (const auto& l : f.polygons) {
      if (l.size() == 2) loose_segments.emplace_back(l[0], l[1]);
      if (l.size() == 1) loose_points.push_back(l[0]);
    }
  }
  plc.facets = std::move(facets);

  // 4. Curves (B-rep edges) map onto segments.
  std::vector<std::pair<std::uint64_t, std::int32_t>> curve_pieces;
  for (const auto& c : soup.curves) {
    for (std::size_t k = 0; k + 1 < c.points.size(); ++k) {
      const PointId a = wmap[c.points[k]], b = wmap[c.points[k + 1]];
      if (a == b) continue;
      curve_pieces.emplace_back(edge_key(a, b), c.source);
      used_point[a] = used_point[b] = 1;
    }
  }

  // 5. Keep used points (and, for PLC files, the isolated point features), renumbered.
  std::vector<PointId> renumber(welded.size(), static_cast<PointId>(-1));
  for (PointId v : loose_points)
    used_point[v] = 1;
  for (const auto& s : loose_segments)
    used_point[s.first] = used_point[s.second] = 1;
  for (std::size_t i = 0; i < welded.size(); ++i) {
    if (used_point[i] == 2) {
      ++rep.interior_points_removed;
      continue;
    }
    if (used_point[i] == 0) {
      if (!soup.keeps_isolated_points) {
        ++rep.unused_points_removed;
        continue;
      }
      ++rep.isolated_points;
    }
    renumber[i] = static_cast<PointId>(plc.points.size());
    plc.points.push_back(welded[i]);
  }
  if (!soup.point_markers.empty()) {
    plc.point_markers.assign(plc.points.size(), 0);
    for (std::size_t i = 0; i < soup.points.size(); ++i)
      if (renumber[wmap[i]] != PointId(-1))
        plc.point_markers[renumber[wmap[i]]] = soup.point_markers[i];
  }
  for (auto& f : plc.facets)
    for (auto& l : f.polygons)
      for (auto& v : l)
        v = renumber[v];

  // 6. Segments: every facet boundary edge, every loose segment and curve piece, once.
  std::map<std::uint64_t, std::size_t> seg_index;
  auto add_segment = [&](PointId a, PointId b) -> std::size_t {
    if (a > b) std::swap(a, b);
    auto [it, fresh] = seg_index.emplace(edge_key(a, b), plc.segments.size());
    if (fresh) plc.segments.push_back({a, b, -1});
    return it->second;
  };
  for (const auto& f : plc.facets)
    for (const auto& l : f.polygons) {
      if (l.size() < 2) continue;
      const std::size_t edges = l.size() == 2 ? 1 : l.size();
      for (std::size_t k = 0; k < edges; ++k)
        add_segment(l[k], l[(k + 1) % l.size()]);
    }
  for (const auto& [a, b] : loose_segments)
    add_segment(renumber[a], renumber[b]);
  for (const auto& [key, source] : curve_pieces) {
    const PointId a = renumber[key >> 32], b = renumber[key & 0xffffffffu];
    const std::size_t before = plc.segments.size();
    const std::size_t s = add_segment(a, b);
    if (plc.segments.size() > before) ++rep.curve_segments_off_facets;
    plc.segments[s].curve = source;
  }
  return result;
}

} // namespace collarmesh::importers
