// Tests of engine/delaunay: CGAL's Delaunay tetrahedralization behind collarmesh's interface
// (vertex infos and dense ids, hints, conflict zones without insertion, nearest vertices, cell
// tags, work counters; robust circumcentres).
#include "collarmesh/delaunay.hpp"

#include "collarmesh/circumsphere.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <limits>
#include <random>
#include <set>
#include <stdexcept>
#include <utility>
#include <vector>

using namespace collarmesh;
using namespace collarmesh::delaunay;

namespace {

// The unit cube's corners (corner i has coordinates (i & 1, (i >> 1) & 1, (i >> 2) & 1)) and,
// as vertex 8, its center.
std::vector<Point3> cube_and_center() {
  std::vector<Point3> p;
  for (int i = 0; i < 8; ++i)
    p.push_back({double(i & 1), double((i >> 1) & 1), double((i >> 2) & 1)});
  p.push_back({0.5, 0.5, 0.5});
  return p;
}

std::vector<VertexInfo> input_infos(std::size_t n) {
  std::vector<VertexInfo> infos(n);
  for (std::size_t i = 0; i < n; ++i)
    infos[i] = {VertexKind::input_point, std::int32_t(i), 0};
  return infos;
}

Delaunay cube_delaunay() {
  Delaunay dt;
  const auto p = cube_and_center();
  dt.insert_many(p, input_infos(p.size()));
  return dt;
}

std::vector<Point3> random_points(std::size_t n, unsigned seed, double lo = 0, double hi = 1) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(lo, hi);
  std::vector<Point3> p(n);
  for (auto& q : p)
    q = {u(rng), u(rng), u(rng)};
  return p;
}

double distance2(const Point3& a, const Point3& b) {
  return (a.x - b.x) * (a.x - b.x) + (a.y - b.y) * (a.y - b.y) + (a.z - b.z) * (a.z - b.z);
}

// The edges of the triangulation as pairs of points (so that triangulations with different ids
// compare), found through `neighbours`.
std::set<std::pair<Point3, Point3>> edge_set(const Delaunay& dt) {
  std::set<std::pair<Point3, Point3>> edges;
  for (VertexId v = 0; v < dt.size(); ++v)
    for (VertexId w : dt.neighbours(v))
      if (v < w) edges.insert(std::minmax(dt.point(v), dt.point(w)));
  return edges;
}

std::set<CellVertices> sorted_cells(const Delaunay& dt) {
  std::set<CellVertices> cells;
  for (auto c : dt.cells()) {
    std::sort(c.begin(), c.end());
    cells.insert(c);
  }
  return cells;
}

// Six times the signed volume of (a, b, c, d) in doubles: only for well-separated points.
double volume6(const Point3& a, const Point3& b, const Point3& c, const Point3& d) {
  const double ux = b.x - a.x, uy = b.y - a.y, uz = b.z - a.z;
  const double vx = c.x - a.x, vy = c.y - a.y, vz = c.z - a.z;
  const double wx = d.x - a.x, wy = d.y - a.y, wz = d.z - a.z;
  return ux * (vy * wz - vz * wy) - uy * (vx * wz - vz * wx) + uz * (vx * wy - vy * wx);
}

} // namespace

TEST(Delaunay, EmptyLayer) {
  Delaunay dt;
  EXPECT_EQ(dt.size(), 0u);
  EXPECT_EQ(dt.dimension(), -1);
  EXPECT_EQ(dt.nearest_vertex({0, 0, 0}), none);
  EXPECT_FALSE(dt.find({0, 0, 0}).has_value());
  EXPECT_TRUE(dt.conflict_zone({0, 0, 0}).vertices.empty());
  EXPECT_EQ(dt.number_of_cells(), 0u);
  EXPECT_TRUE(dt.is_valid());
}

TEST(Delaunay, CubeCenterIsJoinedToAllCorners) {
  const Delaunay dt = cube_delaunay();
  ASSERT_EQ(dt.size(), 9u);
  EXPECT_EQ(dt.dimension(), 3);
  EXPECT_TRUE(dt.is_valid());
  EXPECT_EQ(dt.neighbours(8), (std::vector<VertexId>{0, 1, 2, 3, 4, 5, 6, 7}));
  // The center splits the cube into 6 square pyramids, each cut by one diagonal of its face
  // (the cube's corners and the center are cospherical five at a time: CGAL's symbolic
  // perturbation chooses the diagonal).
  EXPECT_EQ(dt.number_of_cells(), 12u);
  EXPECT_EQ(edge_set(dt).size(), 8u + 12u + 6u);
  for (VertexId c = 0; c < 8; ++c) {
    EXPECT_TRUE(dt.is_edge(c, 8));
    EXPECT_TRUE(dt.is_edge(8, c));
    EXPECT_FALSE(dt.is_edge(c, c));
    EXPECT_FALSE(dt.is_edge(c, 7 - c)) << "a space diagonal goes through the center";
    for (int bit = 0; bit < 3; ++bit)
      EXPECT_TRUE(dt.is_edge(c, c ^ (1u << bit))) << "cube edge";
  }
  // Each face (fixed bit, fixed value) has exactly one of its two diagonals.
  for (int bit = 0; bit < 3; ++bit)
    for (VertexId value = 0; value < 2; ++value) {
      std::vector<VertexId> face;
      for (VertexId c = 0; c < 8; ++c)
        if (((c >> bit) & 1u) == value) face.push_back(c);
      int diagonals = 0;
      for (std::size_t i = 0; i < 4; ++i)
        for (std::size_t j = i + 1; j < 4; ++j)
          if (const VertexId x = face[i] ^ face[j]; (x & (x - 1)) != 0) // two coordinates differ
            diagonals += dt.is_edge(face[i], face[j]);
      EXPECT_EQ(diagonals, 1) << "face bit " << bit << " = " << value;
    }
  // Every cell has the center; the corners' neighbours are symmetric.
  const auto star = dt.incident_cells(8);
  EXPECT_EQ(star.size(), 12u);
  for (const auto& c : dt.cells())
    EXPECT_NE(std::find(c.begin(), c.end(), 8u), c.end());
  for (VertexId v = 0; v < 9; ++v)
    for (VertexId w : dt.neighbours(v))
      EXPECT_TRUE(dt.is_edge(w, v));
}

TEST(Delaunay, IdsAreDenseInInsertionOrder) {
  Delaunay dt;
  const auto p = random_points(100, 7);
  for (std::size_t i = 0; i < p.size(); ++i) {
    const auto r = dt.insert(p[i], {VertexKind::free, -1, 0}, i == 0 ? none : VertexId(i - 1));
    EXPECT_TRUE(r.inserted);
    EXPECT_EQ(r.id, VertexId(i));
    EXPECT_EQ(dt.point(r.id), p[i]);
  }
  // insert_many: ids in the order of the input, not of the spatial sort.
  const auto q = random_points(300, 8, 2, 3);
  const auto ids = dt.insert_many(q, input_infos(q.size()));
  ASSERT_EQ(ids.size(), q.size());
  for (std::size_t i = 0; i < q.size(); ++i) {
    EXPECT_EQ(ids[i], VertexId(100 + i));
    EXPECT_EQ(dt.point(ids[i]), q[i]);
    EXPECT_EQ(dt.info(ids[i]).feature, std::int32_t(i));
  }
  EXPECT_EQ(dt.size(), 400u);
  EXPECT_TRUE(dt.is_valid());
}

TEST(Delaunay, InsertingAnExistingPointReturnsItsVertex) {
  Delaunay dt = cube_delaunay();
  const auto before = sorted_cells(dt);
  const auto r = dt.insert({1, 1, 0}, {VertexKind::free, 99, 0.5});
  EXPECT_FALSE(r.inserted);
  EXPECT_EQ(r.id, 3u);
  EXPECT_EQ(dt.size(), 9u);
  EXPECT_EQ(dt.info(3).kind, VertexKind::input_point) << "the existing info is kept";
  EXPECT_EQ(dt.info(3).feature, 3);
  EXPECT_EQ(sorted_cells(dt), before);
  // With a hint, too, and in insert_many (repeats within the list and with existing vertices).
  EXPECT_EQ(dt.insert({0.5, 0.5, 0.5}, {}, 0).id, 8u);
  const auto ids = dt.insert_many({{2, 2, 2}, {0, 0, 1}, {2, 2, 2}, {3, 3, 3}}, input_infos(4));
  EXPECT_EQ(ids, (std::vector<VertexId>{9, 4, 9, 10}));
  EXPECT_EQ(dt.size(), 11u);
  EXPECT_EQ(dt.find({2, 2, 2}), std::optional<VertexId>(9));
  EXPECT_EQ(dt.find({0, 0, 1}, 8), std::optional<VertexId>(4));
  EXPECT_FALSE(dt.find({0.25, 0.5, 0.5}).has_value());
}

TEST(Delaunay, InfosAreStoredAndRetrieved) {
  Delaunay dt;
  const std::vector<VertexInfo> infos = {{VertexKind::input_point, 4, 0},
                                         {VertexKind::on_segment, 17, 0.25},
                                         {VertexKind::collar_point, 3, 0},
                                         {VertexKind::on_facet, 5, 0},
                                         {VertexKind::free, -1, 0}};
  const auto p = random_points(infos.size(), 11);
  for (std::size_t i = 0; i < p.size(); ++i)
    dt.insert(p[i], infos[i]);
  for (VertexId v = 0; v < dt.size(); ++v) {
    EXPECT_EQ(dt.info(v).kind, infos[v].kind);
    EXPECT_EQ(dt.info(v).feature, infos[v].feature);
    EXPECT_EQ(dt.info(v).parameter, infos[v].parameter);
  }
  dt.set_info(4, {VertexKind::on_facet, 8, 0});
  EXPECT_EQ(dt.info(4).kind, VertexKind::on_facet);
  EXPECT_EQ(dt.info(4).feature, 8);
  const VertexInfo defaults;
  EXPECT_EQ(defaults.kind, VertexKind::free);
  EXPECT_EQ(defaults.feature, -1);
}

TEST(Delaunay, ConflictsNearACornerContainIt) {
  const Delaunay dt = cube_delaunay();
  // Inside the cube, near corner 0.
  const auto inside = dt.conflict_zone({0.05, 0.05, 0.05});
  EXPECT_TRUE(std::binary_search(inside.vertices.begin(), inside.vertices.end(), 0u));
  EXPECT_TRUE(std::binary_search(inside.vertices.begin(), inside.vertices.end(), 8u));
  EXPECT_GT(inside.finite_cells, 0u);
  EXPECT_EQ(inside.infinite_cells, 0u);
  EXPECT_EQ(dt.conflict_cells({0.05, 0.05, 0.05}), inside.finite_cells);
  EXPECT_EQ(dt.conflict_vertices({0.05, 0.05, 0.05}, 8), inside.vertices);
  // Just outside, near corner 0: it sees the three faces at corner 0.
  const auto outside = dt.conflict_zone({-0.01, -0.01, -0.01}, 7);
  EXPECT_TRUE(std::binary_search(outside.vertices.begin(), outside.vertices.end(), 0u));
  EXPECT_EQ(outside.infinite_cells, 6u);
}

TEST(Delaunay, FarPointsConflictOnlyWithInfiniteCells) {
  const Delaunay dt = cube_delaunay();
  // Far beyond corner 7: outside every circumsphere, it sees the faces x = 1, y = 1, z = 1
  // (two hull triangles each), whose vertices are every corner but 0.
  const auto zone = dt.conflict_zone({100, 100, 100});
  EXPECT_EQ(zone.finite_cells, 0u);
  EXPECT_EQ(dt.conflict_cells({100, 100, 100}), 0u);
  EXPECT_EQ(zone.infinite_cells, 6u);
  EXPECT_EQ(zone.vertices, (std::vector<VertexId>{1, 2, 3, 4, 5, 6, 7}));
  // Far beyond the face x = 0: one face, two infinite cells.
  const auto face = dt.conflict_zone({-1000, 0.5, 0.5}, 1);
  EXPECT_EQ(face.finite_cells, 0u);
  EXPECT_EQ(face.infinite_cells, 2u);
  EXPECT_EQ(face.vertices, (std::vector<VertexId>{0, 2, 4, 6}));
  // An existing vertex has an empty zone.
  const auto at_vertex = dt.conflict_zone({1, 0, 1});
  EXPECT_TRUE(at_vertex.vertices.empty());
  EXPECT_EQ(at_vertex.finite_cells + at_vertex.infinite_cells, 0u);
}

TEST(Delaunay, ConflictVerticesAreTheNeighboursAfterInsertion) {
  const auto p = random_points(400, 21);
  const auto candidates = random_points(60, 22, -0.5, 1.5); // inside and outside the hull
  Delaunay base;
  base.insert_many(p, input_infos(p.size()));
  for (const auto& c : candidates) {
    const auto zone = base.conflict_zone(c, base.nearest_vertex(c));
    EXPECT_EQ(base.conflict_zone(c).vertices, zone.vertices) << "hints change nothing";
    Delaunay after;
    after.insert_many(p, input_infos(p.size()));
    const auto r = after.insert(c, {});
    ASSERT_TRUE(r.inserted);
    EXPECT_EQ(after.neighbours(r.id), zone.vertices);
    // The cells destroyed are replaced by the new vertex's star: counts agree (Euler).
    std::size_t finite_star = after.incident_cells(r.id).size();
    EXPECT_EQ(after.number_of_cells(), base.number_of_cells() - zone.finite_cells + finite_star);
  }
}

TEST(Delaunay, ConflictCellVisitsAreTheConflictZoneAndStopWhenAsked) {
  const auto p = random_points(400, 23);
  Delaunay dt;
  dt.insert_many(p, input_infos(p.size()));
  // Inside and outside the hull; below, in a cube whose corners are cospherical: the symbolic
  // perturbation must pick the cells CGAL's find_conflicts picks.
  auto candidates = random_points(60, 24, -0.5, 1.5);
  candidates.push_back(p[3]); // a vertex: nothing to visit
  for (const auto& c : candidates) {
    // CGAL's find_conflicts (behind conflict_zone) is the reference.
    const auto zone = dt.conflict_zone(c);
    std::size_t infinite = 0;
    auto expected = dt.conflict_cell_list(c, none, &infinite);
    EXPECT_EQ(expected.size(), zone.finite_cells);
    EXPECT_EQ(infinite, zone.infinite_cells);
    std::vector<VertexId> seen; // finite vertices of every conflict cell, infinite ones too
    dt.for_each_conflict_cell(c, none, [&](const CellVertices& cell, bool) {
      for (VertexId v : cell)
        if (v != none) seen.push_back(v);
      return true;
    });
    std::sort(seen.begin(), seen.end());
    seen.erase(std::unique(seen.begin(), seen.end()), seen.end());
    EXPECT_EQ(seen, zone.vertices);
    for (auto& cell : expected)
      std::sort(cell.begin(), cell.end());
    std::sort(expected.begin(), expected.end());
    std::vector<CellVertices> finite;
    std::size_t inf = 0;
    const bool all = dt.for_each_conflict_cell(c, none, [&](const CellVertices& cell, bool is_inf) {
      if (is_inf) {
        ++inf;
        EXPECT_EQ(std::count(cell.begin(), cell.end(), none), 1);
        return true;
      }
      finite.push_back(cell);
      std::sort(finite.back().begin(), finite.back().end());
      return true;
    });
    std::sort(finite.begin(), finite.end());
    EXPECT_EQ(finite, expected);
    EXPECT_EQ(inf, infinite);
    EXPECT_EQ(all, !expected.empty() || infinite > 0);
    // Stopping at the first cell visits one.
    std::size_t visited = 0;
    const bool stopped = !dt.for_each_conflict_cell(c, none, [&](const CellVertices&, bool) {
      ++visited;
      return false;
    });
    EXPECT_TRUE(stopped);
    EXPECT_EQ(visited, expected.empty() && infinite == 0 ? 0u : 1u);
  }
  EXPECT_TRUE(dt.is_valid());
  Delaunay cube = cube_delaunay();
  std::size_t n = 0;
  cube.for_each_conflict_cell({0.25, 0.5, 0.5}, none, [&](const CellVertices&, bool) {
    ++n;
    return true;
  });
  EXPECT_EQ(n, cube.conflict_zone({0.25, 0.5, 0.5}).finite_cells);
}

// A walk started at a cell the caller holds finds what a walk from a vertex finds, and stops
// when asked; the segment walk's last cell, by its reference, is where the next search around
// the segment's end starts.
TEST(Delaunay, WalksFromAHeldCellAnswerAsFromAVertex) {
  const auto p = random_points(400, 31);
  Delaunay dt;
  dt.insert_many(p, input_infos(p.size()));
  std::vector<std::pair<CellVertices, Delaunay::CellRef>> cells;
  dt.for_each_cell([&](const CellVertices& c, std::uint32_t&, Delaunay::CellRef ref) {
    if (cells.size() < 40) cells.push_back({c, ref});
  });
  const auto targets = random_points(cells.size(), 32, -0.2, 1.2);
  for (std::size_t i = 0; i < cells.size(); ++i) {
    const auto& [c, ref] = cells[i];
    Point3 g{0, 0, 0};
    for (VertexId v : c)
      g = {g.x + dt.point(v).x / 4, g.y + dt.point(v).y / 4, g.z + dt.point(v).z / 4};
    bool hull_v = false, hull_c = false;
    Delaunay::CellRef last;
    const auto from_vertex = dt.cells_along(g, targets[i], c[0], 100000, &hull_v);
    std::vector<CellVertices> from_cell;
    dt.for_each_cell_along(
        g, targets[i], Near{none, &c, ref}, 100000,
        [&](const CellVertices& cell) {
          from_cell.push_back(cell);
          return true;
        },
        &hull_c, &last);
    EXPECT_EQ(from_cell, from_vertex);
    // Stopped after its first cell, the walk's last cell is that one.
    Delaunay::CellRef first;
    std::size_t visited = 0;
    dt.for_each_cell_along(
        g, targets[i], Near{none, &c, ref}, 100000,
        [&](const CellVertices&) {
          ++visited;
          return false;
        },
        nullptr, &first);
    EXPECT_EQ(visited, 1u);
    EXPECT_TRUE(dt.cell_tag(from_cell.front(), first).has_value());
    EXPECT_EQ(hull_c, hull_v);
    ASSERT_FALSE(from_cell.empty());
    EXPECT_TRUE(dt.cell_tag(from_cell.back(), last).has_value());
    // Around the target, from that last cell.
    auto sorted_list = [](std::vector<CellVertices> v) {
      for (auto& x : v)
        std::sort(x.begin(), x.end());
      std::sort(v.begin(), v.end());
      return v;
    };
    std::size_t inf_v = 0, inf_c = 0;
    const auto zone_v = sorted_list(dt.conflict_cell_list(targets[i], none, &inf_v));
    const auto zone_c =
        sorted_list(dt.conflict_cell_list(targets[i], Near{c[0], &from_cell.back(), last}, &inf_c));
    EXPECT_EQ(zone_c, zone_v);
    EXPECT_EQ(inf_c, inf_v);
  }
}

TEST(Delaunay, CellReferencesFindTheirCellUntilItIsDestroyed) {
  const auto p = random_points(200, 25);
  Delaunay dt;
  dt.insert_many(p, input_infos(p.size()));
  std::vector<std::pair<CellVertices, Delaunay::CellRef>> refs;
  dt.for_each_cell([&](const CellVertices& c, std::uint32_t& tag, Delaunay::CellRef ref) {
    tag = 3;
    refs.push_back({c, ref});
  });
  ASSERT_EQ(refs.size(), dt.number_of_cells());
  for (const auto& [c, ref] : refs) {
    auto reversed = c;
    std::reverse(reversed.begin(), reversed.end());
    EXPECT_EQ(dt.cell_tag(reversed, ref), std::optional<std::uint32_t>(3));
  }
  EXPECT_TRUE(dt.set_cell_tag(refs[0].first, refs[0].second, 5));
  EXPECT_EQ(dt.cell_tag(refs[0].first), std::optional<std::uint32_t>(5));
  // across(): the cell opposite each corner, as the incident cells say.
  for (std::size_t i = 0; i < 20; ++i) {
    const auto& [c, ref] = refs[i];
    const auto a = dt.across(c, ref);
    ASSERT_TRUE(a.has_value());
    for (int k = 0; k < 4; ++k) {
      const VertexId u = c[(k + 1) % 4], v = c[(k + 2) % 4], w = c[(k + 3) % 4];
      VertexId expected = none;
      for (const auto& n : dt.incident_cells(u))
        if (std::count(n.begin(), n.end(), v) && std::count(n.begin(), n.end(), w) &&
            !std::count(n.begin(), n.end(), c[k]))
          for (VertexId x : n)
            if (x != u && x != v && x != w) expected = x;
      EXPECT_EQ((*a)[k].opposite, expected);
      // and its reference finds that cell, with its tag
      if (expected == none) {
        EXPECT_EQ((*a)[k].ref.cell, nullptr);
      } else {
        const CellVertices n{u, v, w, expected};
        EXPECT_EQ(dt.cell_tag(n, (*a)[k].ref), dt.cell_tag(n));
        EXPECT_EQ(dt.cell_tag(n, (*a)[k].ref), std::optional<std::uint32_t>((*a)[k].tag));
      }
    }
  }
  // An insertion destroys its conflict cells: their references answer no cell, the others
  // still find theirs (with the new cells reusing freed slots).
  const Point3 q{0.5, 0.5, 0.5};
  auto gone = dt.conflict_cell_list(q);
  for (auto& c : gone)
    std::sort(c.begin(), c.end());
  ASSERT_TRUE(dt.insert(q, {}).inserted);
  std::size_t destroyed = 0;
  for (const auto& [c, ref] : refs) {
    auto key = c;
    std::sort(key.begin(), key.end());
    const bool was_gone = std::find(gone.begin(), gone.end(), key) != gone.end();
    EXPECT_EQ(dt.cell_tag(c, ref).has_value(), !was_gone);
    EXPECT_EQ(dt.cell_tag(c, ref), dt.cell_tag(c));
    destroyed += was_gone;
  }
  EXPECT_EQ(destroyed, gone.size());
  EXPECT_FALSE(dt.across(gone[0]).has_value());
}

TEST(Delaunay, NearestVertexMatchesBruteForce) {
  const auto p = random_points(2000, 31);
  const auto queries = random_points(200, 32, -0.2, 1.2);
  Delaunay dt;
  dt.insert_many(p, input_infos(p.size()));
  std::mt19937 rng(33);
  for (const auto& q : queries) {
    double best = std::numeric_limits<double>::infinity();
    for (const auto& x : p)
      best = std::min(best, distance2(q, x));
    const VertexId v = dt.nearest_vertex(q);
    ASSERT_NE(v, none);
    EXPECT_EQ(distance2(q, dt.point(v)), best);
    const VertexId hint = VertexId(rng() % p.size());
    EXPECT_EQ(distance2(q, dt.point(dt.nearest_vertex(q, hint))), best) << "hint " << hint;
  }
  // A vertex is its own nearest vertex.
  for (VertexId v = 0; v < 50; ++v)
    EXPECT_EQ(dt.nearest_vertex(dt.point(v), 1999 - v), v);
}

TEST(Delaunay, HintsAndBulkInsertionGiveTheSameTriangulation) {
  const auto p = random_points(1500, 41);
  Delaunay plain, hinted, bulk;
  std::mt19937 rng(42);
  for (std::size_t i = 0; i < p.size(); ++i) {
    plain.insert(p[i], {});
    hinted.insert(p[i], {}, i == 0 ? none : VertexId(rng() % i));
  }
  bulk.insert_many(p, input_infos(p.size()));
  const auto edges = edge_set(plain);
  EXPECT_GT(edges.size(), 5 * p.size());
  EXPECT_EQ(edge_set(hinted), edges);
  EXPECT_EQ(edge_set(bulk), edges);
  // Same ids (input order) in all three, so the cells compare by id.
  EXPECT_EQ(sorted_cells(hinted), sorted_cells(plain));
  EXPECT_EQ(sorted_cells(bulk), sorted_cells(plain));
  // The degenerate cube: the perturbation does not depend on the order either.
  const auto cube = cube_and_center();
  Delaunay forward, backward = cube_delaunay();
  for (auto it = cube.rbegin(); it != cube.rend(); ++it)
    forward.insert(*it, {});
  EXPECT_EQ(edge_set(forward), edge_set(backward));
}

TEST(Delaunay, CellsArePositivelyOrientedAndCarryTags) {
  const auto p = random_points(300, 51);
  Delaunay dt;
  dt.insert_many(p, input_infos(p.size()));
  std::size_t n = 0;
  dt.for_each_cell([&](const CellVertices& c, std::uint32_t& tag) {
    EXPECT_EQ(tag, 0u) << "new cells have tag 0";
    EXPECT_GT(volume6(dt.point(c[0]), dt.point(c[1]), dt.point(c[2]), dt.point(c[3])), 0);
    tag = 7;
    ++n;
  });
  EXPECT_EQ(n, dt.number_of_cells());
  const auto all = dt.cells();
  ASSERT_FALSE(all.empty());
  auto c = all[0];
  std::reverse(c.begin(), c.end());
  EXPECT_EQ(dt.cell_tag(c), std::optional<std::uint32_t>(7)) << "any vertex order";
  EXPECT_TRUE(dt.set_cell_tag(c, 9));
  EXPECT_EQ(dt.cell_tag(all[0]), std::optional<std::uint32_t>(9));
  EXPECT_FALSE(dt.cell_tag({0, 0, 1, 2}).has_value());
  EXPECT_FALSE(dt.set_cell_tag({0, 0, 1, 2}, 1));

  // An insertion: the new vertex's cells have tag 0, the others keep theirs.
  const Point3 q{0.5, 0.5, 0.5};
  const auto zone = dt.conflict_zone(q);
  const auto r = dt.insert(q, {});
  ASSERT_TRUE(r.inserted);
  std::size_t fresh = 0, kept = 0;
  dt.for_each_cell([&](const CellVertices& cell, std::uint32_t& tag) {
    if (std::find(cell.begin(), cell.end(), r.id) != cell.end()) {
      EXPECT_EQ(tag, 0u);
      ++fresh;
    } else {
      EXPECT_TRUE(tag == 7 || tag == 9);
      ++kept;
    }
  });
  EXPECT_EQ(kept, n - zone.finite_cells);
  EXPECT_EQ(fresh, dt.incident_cells(r.id).size());
}

TEST(Delaunay, CellNeighboursAreTheCellsAcrossEachFaceAndLeaveTheTags) {
  const auto p = random_points(400, 53);
  Delaunay dt;
  dt.insert_many(p, input_infos(p.size()));
  std::uint32_t t = 0;
  dt.for_each_cell([&](const CellVertices&, std::uint32_t& tag) { tag = 1000 + t++; });
  const auto cells = dt.cells();
  const auto n = dt.cell_neighbours();
  ASSERT_EQ(n.size(), cells.size());
  std::size_t hull = 0;
  for (std::uint32_t c = 0; c < cells.size(); ++c)
    for (int k = 0; k < 4; ++k) {
      if (n[c][k] == delaunay::none) {
        ++hull;
        continue;
      }
      ASSERT_LT(n[c][k], cells.size());
      const auto& d = cells[n[c][k]];
      // The cell across shares the face opposite corner k, not the corner, and points back.
      for (int j = 1; j < 4; ++j)
        EXPECT_NE(std::find(d.begin(), d.end(), cells[c][(k + j) % 4]), d.end());
      EXPECT_EQ(std::find(d.begin(), d.end(), cells[c][k]), d.end());
      EXPECT_EQ(std::count(n[n[c][k]].begin(), n[n[c][k]].end(), c), 1);
    }
  // Random points in a cube: hull faces are few, but there are some.
  EXPECT_GT(hull, 0u);
  EXPECT_LT(hull, cells.size());
  t = 0;
  dt.for_each_cell([&](const CellVertices&, std::uint32_t& tag) { EXPECT_EQ(tag, 1000 + t++); });
}

TEST(Delaunay, WorkCountersGrowWithTheQueries) {
  const auto p = random_points(10000, 61);
  Delaunay dt;
  dt.insert_many(p, input_infos(p.size()));
  EXPECT_GT(dt.predicate_calls(), p.size()) << "insertions make predicate calls";
  EXPECT_EQ(dt.visits(), 0u) << "insertions are no visits";
  dt.reset_counters();
  EXPECT_EQ(dt.predicate_calls(), 0u);

  auto grows = [&](auto&& query) {
    const auto before = dt.visits();
    query();
    return dt.visits() - before;
  };
  EXPECT_GT(grows([&] { dt.neighbours(5); }), 0u);
  EXPECT_GT(grows([&] { dt.is_edge(5, 6); }), 0u);
  EXPECT_GT(grows([&] { dt.conflict_zone({0.5, 0.5, 0.5}); }), 0u);
  EXPECT_GT(grows([&] { dt.nearest_vertex({0.5, 0.5, 0.5}); }), 0u);
  EXPECT_GT(grows([&] { dt.find({0.5, 0.5, 0.5}); }), 0u);

  // The counts measure the walks: from a hint next to the query, a walk is much shorter than
  // from the far side of the cloud.
  const Point3 q{0.01, 0.01, 0.01};
  const VertexId near = dt.nearest_vertex(q);
  VertexId far = 0;
  for (VertexId v = 0; v < dt.size(); ++v)
    if (distance2(dt.point(v), q) > distance2(dt.point(far), q)) far = v;
  const auto from_near = grows([&] { dt.nearest_vertex(q, near); });
  const auto from_far = grows([&] { dt.nearest_vertex(q, far); });
  EXPECT_LT(4 * from_near, from_far) << from_near << " vs " << from_far;
  const auto zone_near = grows([&] { dt.conflict_zone(q, near); });
  const auto zone_far = grows([&] { dt.conflict_zone(q, far); });
  EXPECT_LT(2 * zone_near, zone_far) << zone_near << " vs " << zone_far;
  std::cout << "visits from a near / far hint: nearest_vertex " << from_near << " / " << from_far
            << ", conflict_zone " << zone_near << " / " << zone_far << "\n";
  dt.reset_counters();
  EXPECT_EQ(dt.visits(), 0u);
}

TEST(Delaunay, ValidAfterTenThousandHintedInsertions) {
  const auto p = random_points(10000, 71, -1, 1);
  Delaunay dt;
  VertexId last = none;
  for (std::size_t i = 0; i < p.size(); ++i) {
    const auto r = dt.insert(p[i], {VertexKind::free, -1, 0}, last);
    ASSERT_TRUE(r.inserted);
    ASSERT_EQ(r.id, VertexId(i));
    last = r.id;
  }
  EXPECT_EQ(dt.size(), p.size());
  EXPECT_TRUE(dt.is_valid());
  // Euler: a Delaunay tetrahedralization of n random points has about 6.7 n cells.
  EXPECT_GT(dt.number_of_cells(), 6 * p.size());
  EXPECT_LT(dt.number_of_cells(), 7 * p.size());
}

TEST(Delaunay, LowerDimensions) {
  Delaunay dt;
  dt.insert({0, 0, 0}, {});
  EXPECT_EQ(dt.dimension(), 0);
  EXPECT_TRUE(dt.neighbours(0).empty());
  dt.insert({1, 0, 0}, {});
  dt.insert({2, 0, 0}, {});
  EXPECT_EQ(dt.dimension(), 1);
  EXPECT_EQ(dt.neighbours(1), (std::vector<VertexId>{0, 2}));
  EXPECT_TRUE(dt.is_edge(0, 1));
  EXPECT_FALSE(dt.is_edge(0, 2));
  dt.insert({0, 1, 0}, {});
  EXPECT_EQ(dt.dimension(), 2);
  EXPECT_EQ(dt.number_of_cells(), 0u);
  EXPECT_TRUE(dt.cells().empty());
  EXPECT_TRUE(dt.incident_cells(0).empty());
  EXPECT_EQ(dt.nearest_vertex({1.9, 0.2, 5}), 2u);
  const auto zone = dt.conflict_zone({0.5, 0.5, 1}, 0);
  EXPECT_EQ(zone.vertices, (std::vector<VertexId>{0, 1, 2, 3})) << "every vertex below dim 3";
  EXPECT_EQ(zone.finite_cells, 0u);
  EXPECT_TRUE(dt.is_valid());
  const auto r = dt.insert({0.5, 0.5, 1}, {});
  EXPECT_EQ(dt.dimension(), 3);
  EXPECT_EQ(dt.neighbours(r.id), zone.vertices);
  EXPECT_TRUE(dt.is_valid());
}

TEST(Delaunay, MovedLayerKeepsWorking) {
  Delaunay a = cube_delaunay();
  Delaunay b = std::move(a);
  const auto calls = b.predicate_calls();
  b.insert({0.2, 0.3, 0.4}, {});
  EXPECT_GT(b.predicate_calls(), calls);
  EXPECT_EQ(b.size(), 10u);
  EXPECT_TRUE(b.is_valid());
}

TEST(Delaunay, BadArgumentsThrow) {
  Delaunay dt = cube_delaunay();
  EXPECT_THROW(dt.point(9), std::out_of_range);
  EXPECT_THROW(dt.info(none), std::out_of_range);
  EXPECT_THROW(dt.neighbours(100), std::out_of_range);
  EXPECT_THROW(dt.insert({0.1, 0.1, 0.1}, {}, 42), std::out_of_range);
  EXPECT_THROW(dt.cell_tag({0, 1, 2, 9}), std::out_of_range);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(dt.insert({nan, 0, 0}, {}), std::invalid_argument);
  EXPECT_THROW(dt.conflict_zone({0, HUGE_VAL, 0}), std::invalid_argument);
  EXPECT_THROW(dt.insert_many({{0.3, 0.3, 0.3}}, {}), std::invalid_argument);
  EXPECT_EQ(dt.size(), 9u);
  EXPECT_TRUE(dt.is_valid());
}

// Four nearly cocircular points across the thin wedge of wedge-5.smesh, from a mesh of it: the
// double solution put the circumcentre 2 units away on the wrong side (radius-edge 286), the
// exact one is 0.033 away inside the wedge (radius-edge 4.7).
TEST(Circumsphere, NearlyFlatTetrahedronGetsItsExactCircumcentre) {
  const Point3 a{0.080189829128655021, 0.47843174624145662, 0.0069890041185157242};
  const Point3 b{0.080493818857422308, 0.52156825375854343, 0};
  const Point3 c{0.080493818857422322, 0.47843174624145662, 0};
  const Point3 d{0.080189829128655007, 0.52156825375854343, 0.0069890041185157225};
  const Point3 naive = circumcentre(a, b, c, d);
  EXPECT_LT(naive.x, -1) << "the double solution this guards against";
  const Point3 x = robust_circumcentre(a, b, c, d);
  EXPECT_NEAR(x.x, 0.10477161503795421, 1e-12);
  EXPECT_NEAR(x.y, 0.5, 1e-12);
  EXPECT_NEAR(x.z, 0.0045570862883773152, 1e-12);
  const Point3 y = robust_circumcentre(a, b, d, c); // the other orientation
  EXPECT_EQ(x.x, y.x);
  EXPECT_EQ(x.y, y.y);
  EXPECT_EQ(x.z, y.z);
  EXPECT_NEAR(robust_radius_edge_ratio(a, b, c, d), 4.69, 0.01);
}

TEST(Circumsphere, WellShapedAndFlatTetrahedra) {
  const Point3 a{0, 0, 0}, b{1, 0, 0}, c{0, 1, 0}, d{0, 0, 1};
  const Point3 x = robust_circumcentre(a, b, c, d);
  EXPECT_DOUBLE_EQ(x.x, 0.5);
  EXPECT_DOUBLE_EQ(x.y, 0.5);
  EXPECT_DOUBLE_EQ(x.z, 0.5);
  EXPECT_NEAR(robust_radius_edge_ratio(a, b, c, d), std::sqrt(0.75), 1e-15);
  const Point3 flat{1, 1, 0};
  EXPECT_FALSE(std::isfinite(robust_circumcentre(a, b, c, flat).x));
  EXPECT_EQ(robust_radius_edge_ratio(a, b, c, flat), HUGE_VAL);
  EXPECT_EQ(robust_radius_edge_ratio(a, a, c, d), HUGE_VAL);
}
