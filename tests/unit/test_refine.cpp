// Tests of the refine stage (engine/refine) and of the collar region it shares with verify:
// groom, collar and refine small PLCs, and judge the result with check_mesh.
#include "collarmesh/collar_region.hpp"
#include "collarmesh/mesh_check.hpp"
#include "collarmesh/refine.hpp"

#include "plc_support.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>

using namespace collarmesh;

namespace {

struct Refined {
  test::Analyzed a;
  std::vector<std::vector<std::array<PointId, 3>>> tri;
  TetMesh mesh;
  RefineStats stats;
};

void refine_soup(Refined& r, const SurfaceSoup& soup, const RefineOptions& o = {},
                 const importers::BuildOptions& b = {}) {
  r.a = test::analyze(soup, b);
  ASSERT_TRUE(r.a.issues().empty()) << r.a.issues()[0].message;
  for (const auto& f : r.a.tri)
    r.tri.push_back(f.triangles);
  Parameters p;
  CollaredPlc c = collar(groom(r.a.plc(), p), r.tri, p);
  r.mesh = refine(c, r.tri, p, o, &r.stats);
}

double volume(const Point3& a, const Point3& b, const Point3& c, const Point3& d) {
  using namespace geom;
  return std::fabs(dot(sub(b, a), cross(sub(c, a), sub(d, a)))) / 6;
}

// A wedge: the unit square at z = 0 and a facet rising to z = h at x = 1.
SurfaceSoup wedge(double h) {
  return test::soup_of({{0, 0, 0}, {0, 1, 0}, {1, 0, 0}, {1, 1, 0}, {1, 0, h}, {1, 1, h}},
                       {{0, 2, 3, 1}, {0, 4, 5, 1}, {0, 2, 4}, {1, 3, 5}, {2, 3, 5, 4}});
}

} // namespace

TEST(SmallAngles, CubeHasNoneAWedgeHasItsEdgeAndItsEnds) {
  Refined cube;
  cube.a = test::analyze(test::cube_triangles());
  for (const auto& f : cube.a.tri)
    cube.tri.push_back(f.triangles);
  const SmallAngles c = small_angles(cube.a.plc(), cube.tri);
  EXPECT_EQ(c.sharp_segments, 0u);
  EXPECT_EQ(c.sharp_points, 0u);

  Refined w;
  w.a = test::analyze(wedge(0.1));
  ASSERT_TRUE(w.a.issues().empty());
  for (const auto& f : w.a.tri)
    w.tri.push_back(f.triangles);
  const SmallAngles s = small_angles(w.a.plc(), w.tri);
  // The 5.7-degree edge x = 0 and the segments meeting it at 5.7 degrees at its ends; at the top
  // corners (1, 0, 0.1) and (1, 1, 0.1) the slanted segments meet the vertical ones at 84.3.
  EXPECT_GE(s.sharp_segments, 3u);
  EXPECT_EQ(s.sharp_points, 4u);
}

TEST(CollarRegion, BallsOfTheSharpSubsegmentsAndPoints) {
  Plc plc;
  plc.points = {{0, 0, 0}, {1, 0, 0}};
  plc.segments = {{0, 1, -1}};
  SmallAngles sharp;
  sharp.segment = {1};
  sharp.point = {1, 0};
  const CollarRegion r =
      CollarRegion::of(plc, sharp, {{{0, 0, 0}, {0.25, 0, 0}, {0.5, 0, 0}, {1, 0, 0}}});
  EXPECT_EQ(r.balls(), 4u);                  // three subsegments, one sharp point
  EXPECT_TRUE(r.contains({0.75, 0.37, 0}));  // within 0.75 |pq| = 0.375 of (0.75, 0, 0)
  EXPECT_FALSE(r.contains({0.75, 0.38, 0})); // not
  EXPECT_TRUE(r.contains({0, 0, 0.37}));     // within 1.5 d(p) = 0.375 of point 0
  EXPECT_FALSE(r.contains({2, 0, 0}));
}

// A split segment's balls are replaced in place: the region is the one built from scratch on
// the new points, at the segment's balls and at its end points' (whose d(p) shrank).
TEST(CollarRegion, UpdateOfASplitSegmentIsTheRegionBuiltAnew) {
  Plc plc;
  plc.points = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  plc.segments = {{0, 1, -1}, {0, 2, -1}};
  SmallAngles sharp;
  sharp.segment = {1, 0};
  sharp.point = {1, 1, 0};
  const std::vector<Point3> before = {{0, 0, 0}, {0.5, 0, 0}, {1, 0, 0}};
  const std::vector<Point3> after = {{0, 0, 0}, {0.25, 0, 0}, {0.5, 0, 0}, {1, 0, 0}};
  const std::vector<Point3> other = {{0, 0, 0}, {0, 1, 0}};
  CollarRegion r = CollarRegion::of(plc, sharp, {before, other});
  EXPECT_EQ(r.balls(), 4u);              // two subsegments, points 0 and 1
  EXPECT_TRUE(r.contains({0, 0, 0.74})); // 1.5 d(0) = 0.75 before the split
  r.update_segment(0, after);
  const CollarRegion fresh = CollarRegion::of(plc, sharp, {after, other});
  EXPECT_EQ(r.balls(), fresh.balls());
  for (double z = 0; z < 1; z += 1.0 / 64)
    for (double x = -0.5; x < 1.5; x += 1.0 / 64)
      ASSERT_EQ(r.contains({x, 0.1, z}), fresh.contains({x, 0.1, z})) << x << " " << z;
  EXPECT_FALSE(r.contains({0, 0, 0.74})); // 1.5 d(0) = 0.375 now
  EXPECT_TRUE(r.contains({0, 0, 0.37}));
  // The same split told as one subsegment's, then the last subsegment split too.
  CollarRegion q = CollarRegion::of(plc, sharp, {before, other});
  q.split_subsegment(0, 0, after);
  const std::vector<Point3> last = {{0, 0, 0}, {0.25, 0, 0}, {0.5, 0, 0}, {0.75, 0, 0}, {1, 0, 0}};
  q.split_subsegment(0, 2, last);
  const CollarRegion fresh2 = CollarRegion::of(plc, sharp, {last, other});
  EXPECT_EQ(q.balls(), fresh2.balls());
  for (double z = 0; z < 1; z += 1.0 / 64)
    for (double x = -0.5; x < 1.5; x += 1.0 / 64)
      ASSERT_EQ(q.contains({x, 0.1, z}), fresh2.contains({x, 0.1, z})) << x << " " << z;
}

// In a fold (two facets 2 degrees apart along the segment) the region reaches, inside the
// dihedral wedge only, out to where the wedge is as thick as the subsegment's ball, 0.75 |pq| /
// sin(2 degrees); the sides count as inside. A split keeps it the region built anew.
TEST(CollarRegion, FoldWedgeReachesOutToWhereItIsAsThickAsTheBall) {
  Plc plc;
  plc.points = {{0, 0, 0}, {1, 0, 0}};
  plc.segments = {{0, 1, -1}};
  const double t = 2 * M_PI / 180;
  SmallAngles sharp;
  sharp.segment = {1};
  sharp.point = {0, 0};
  sharp.folds = {{{{0, 1, 0}, {0, std::cos(t), std::sin(t)}, std::sin(t)}}};
  const std::vector<Point3> before = {{0, 0, 0}, {0.5, 0, 0}, {1, 0, 0}};
  CollarRegion r = CollarRegion::of(plc, sharp, {before});
  EXPECT_EQ(r.balls(), 4u);                 // per subsegment its ball and its wedge's
  const double reach = 0.375 / std::sin(t); // 10.7 from (0.25, 0, 0)
  EXPECT_TRUE(r.contains({0.25, 5, 0.05})); // 0.57 degrees up from the side (0, 1, 0)
  EXPECT_TRUE(r.contains({0.25, 5, 0}));    // on that side
  EXPECT_TRUE(r.contains({0.25, 5 * std::cos(t), 5 * std::sin(t)})); // on the other
  EXPECT_FALSE(r.contains({0.25, 5, -0.05}));                        // below the wedge
  EXPECT_FALSE(r.contains({0.25, 5, 0.2}));                          // 2.3 degrees up: above it
  EXPECT_FALSE(r.contains({0.25, -5, 0}));                           // the opposite wedge
  EXPECT_TRUE(r.contains({0.25, reach - 0.01, 0.1}));
  EXPECT_FALSE(r.contains({0.25, reach + 0.01, 0.1}));
  EXPECT_TRUE(r.contains({-8.5, 6, 0.06})); // 10.61 from the first subsegment's midpoint
  const std::vector<Point3> after = {{0, 0, 0}, {0.25, 0, 0}, {0.5, 0, 0}, {1, 0, 0}};
  r.split_subsegment(0, 0, after);
  const CollarRegion fresh = CollarRegion::of(plc, sharp, {after});
  EXPECT_EQ(r.balls(), fresh.balls());
  for (double y = -1; y < 12; y += 1.0 / 8)
    for (double x = -0.5; x < 1.5; x += 1.0 / 16)
      ASSERT_EQ(r.contains({x, y, 0.01 * y}), fresh.contains({x, y, 0.01 * y})) << x << " " << y;
  EXPECT_FALSE(r.contains({-8.5, 6, 0.06})); // halves reach 5.4; the last one 10.74, not 11.03
}

// A tetrahedron lies in the region when its circumcentre does, or when the segment from its
// centroid to its circumcentre first crosses a facet at a point in the region (a flat
// tetrahedron by a fold's segment, its circumcentre far out beyond the facet).
TEST(CollarTetrahedra, CircumcentreBeyondAFacetCountsWhereTheWayToItCrossesTheFacet) {
  Plc plc;
  plc.points = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {1, 1, 0}};
  plc.segments = {{0, 1, -1}};
  SmallAngles sharp;
  sharp.segment = {1};
  sharp.point = {0, 0, 0, 0};
  // One ball, radius 0.375 about (0.5, 0, 0); one facet, the unit square in z = 0.
  const CollarRegion r = CollarRegion::of(plc, sharp, {{{0, 0, 0}, {0.5, 0, 0}, {1, 0, 0}}});
  const CollarTetrahedra in(r, plc, {{{0, 1, 3}, {0, 3, 2}}});
  EXPECT_TRUE(in.contains({0.9, 0.9, 1}, {0.5, 0.1, 0.1}));     // the circumcentre is in the ball
  EXPECT_TRUE(in.contains({0.5, 0.1, 0.05}, {0.5, 0.1, -5}));   // crosses z = 0 at (0.5, 0.1)
  EXPECT_FALSE(in.contains({0.5, 0.6, 0.05}, {0.5, 0.6, -5}));  // crosses it outside the ball
  EXPECT_FALSE(in.contains({2.5, 0.1, 0.05}, {2.5, 0.1, -5}));  // misses the facet
  EXPECT_FALSE(in.contains({0.5, 0.1, 0.5}, {0.5, 0.1, 0.45})); // short of the facet
}

TEST(Refine, CubeIsDelaunayConformingAndHasNoPoorTetrahedron) {
  Refined r;
  refine_soup(r, test::cube_triangles());
  const MeshVerdict v = check_mesh(r.a.plc(), r.tri, r.mesh);
  EXPECT_TRUE(v.holds()) << v.summary();
  EXPECT_EQ(v.quality.above_mu, 0u);
  EXPECT_EQ(r.stats.left_in_collar, 0u);
  EXPECT_GT(r.mesh.tets.size(), 0u);
  // The tags kept up cell by cell never met across a face on no facet.
  EXPECT_EQ(r.stats.tag_clashes, 0u);
}

TEST(Refine, MaxVolumeBoundsEveryTetrahedron) {
  Refined r;
  RefineOptions o;
  o.max_volume = 0.001;
  refine_soup(r, test::cube_triangles(), o);
  double vmax = 0;
  for (const auto& t : r.mesh.tets)
    vmax = std::max(vmax, volume(r.mesh.points[t[0]], r.mesh.points[t[1]], r.mesh.points[t[2]],
                                 r.mesh.points[t[3]]));
  EXPECT_LE(vmax, 0.001);
  EXPECT_TRUE(check_mesh(r.a.plc(), r.tri, r.mesh).holds());
}

// The adaptive rule: a thin wedge terminates, stays Delaunay and conforming, and the
// tetrahedra the rule left lie in the collar region by verify's own count.
TEST(Refine, WedgeOfOneDegreeLeavesPoorTetrahedraInTheCollarRegion) {
  Refined r;
  refine_soup(r, wedge(std::tan(M_PI / 180)));
  const MeshVerdict v = check_mesh(r.a.plc(), r.tri, r.mesh);
  EXPECT_TRUE(v.holds()) << v.summary();
  EXPECT_GT(r.stats.left_in_collar, 0u);
  // Some were left because the walk to their circumcentre in the region went too far
  // (kRegionWalkCells): they are in the region by verify's count too.
  EXPECT_GT(r.stats.left_far, 0u);
  EXPECT_EQ(r.stats.tag_clashes, 0u);
  EXPECT_GE(v.quality.above_mu_in_collar, r.stats.left_in_collar);
  // Those outside are the ones counted apart (stuck, or beyond the hull), not silently lost.
  EXPECT_LE(v.quality.above_mu - v.quality.above_mu_in_collar,
            r.stats.left_stuck + r.stats.left_unsplittable)
      << v.quality.first_outside_collar;
}

double smallest_dihedral(const TetMesh& m) {
  double least = 180;
  for (const auto& t : m.tets)
    least = std::min(
        least, min_dihedral_deg(m.points[t[0]], m.points[t[1]], m.points[t[2]], m.points[t[3]]));
  return least;
}

// The sliver test's one arccosine (of the least cosine) gives exactly the least of the six
// angles, on shapes from regular to flat but for rounding: the phase would otherwise judge
// cells other than verify does.
TEST(Refine, MinDihedralIsTheLeastOfTheSixAngles) {
  std::uint64_t state = 12345;
  auto next = [&]() { // a fixed sequence in [0, 1)
    state = state * 6364136223846793005ull + 1442695040888963407ull;
    return double(state >> 11) / double(1ull << 53);
  };
  std::vector<std::array<Point3, 4>> tets = {
      {Point3{1, 1, 1}, Point3{1, -1, -1}, Point3{-1, 1, -1}, Point3{-1, -1, 1}},  // regular
      {Point3{0, 0, 0}, Point3{1, 0, 0}, Point3{1, 1, 0}, Point3{0, 1, 1e-17}},    // flat
      {Point3{0, 0, 0}, Point3{1, 0, 0}, Point3{0, 1, 0}, Point3{0.3, 0.3, 1e-9}}, // cap
      {Point3{0, 0, 0}, Point3{1, 0, 0}, Point3{0, 1, 0}, Point3{0, 0, 1}}};       // corner
  for (int i = 0; i < 20000; ++i) {
    std::array<Point3, 4> t;
    const double squash = std::pow(10.0, -12 * next()); // down to flat but for rounding
    for (auto& p : t)
      p = Point3{next(), next(), squash * next()};
    tets.push_back(t);
  }
  for (const auto& t : tets) {
    const auto six = dihedral_angles_deg(t[0], t[1], t[2], t[3]);
    EXPECT_EQ(min_dihedral_deg(t[0], t[1], t[2], t[3]), *std::min_element(six.begin(), six.end()));
  }
}

// Phase 3: the cube's mesh has slivers below 5 degrees that the radius-edge bound does not see
// (nearly cocircular corners: the collar is mirror-symmetric about each edge); the sliver phase
// removes them, and the mesh stays Delaunay, conforming and within mu.
TEST(Refine, SliverPhaseRemovesTheCubesSlivers) {
  Refined without;
  RefineOptions off;
  off.min_dihedral_deg = 0;
  refine_soup(without, test::cube_triangles(), off);
  EXPECT_LT(smallest_dihedral(without.mesh), 5.0);
  EXPECT_EQ(without.stats.slivers_found, 0u);

  Refined r;
  refine_soup(r, test::cube_triangles()); // default: 5 degrees
  EXPECT_GT(r.stats.slivers_found, 0u);
  EXPECT_GT(r.stats.sliver_points, 0u);
  EXPECT_EQ(r.stats.slivers_left, 0u);
  EXPECT_GE(smallest_dihedral(r.mesh), 5.0);
  const MeshVerdict v = check_mesh(r.a.plc(), r.tri, r.mesh);
  EXPECT_TRUE(v.holds()) << v.summary();
  EXPECT_EQ(v.quality.above_mu, 0u);
  EXPECT_GE(v.quality.min_dihedral_deg, 5.0);
}

// The 8 triangles of CGAL's hand.off around its input point 1143 (tests/data/hand-1143.off, read
// as 32-bit floats as the OFF reader does), an open surface. Facets (4, 5, 7) and (4, 6, 2) meet
// at 1.65 degrees sharing only point 4. A collar fan triangle of one, (4, a, b) with a and b on
// its circle around 4, holds a vertex of the other in its equatorial ball; its circumcentre
// encroaches the end subsegments at 4, and splitting them only halved the picture: the
// conformity phase ran past 80000 vertices at point 4 itself. The fan is now halved on its
// circle (the SOS strategy) and the conformity phase ends. The guard still ends this open patch
// later (engine/refine/README.md, "The fold"); its closed form is the next test.
// tests/data/hand-1143.off's points, as the OFF reader reads them (32-bit floats), and its
// triangles.
static std::vector<Point3> hand_1143_points() {
  auto f = [](double v) { return double(float(v)); };
  return {{f(0.252281), f(-0.0528258), f(0.176936)}, {f(0.272219), f(0.0103774), f(0.195095)},
          {f(0.249193), f(-0.0712395), f(0.244956)}, {f(0.232666), f(-0.0507647), f(0.173094)},
          {f(0.246718), f(-0.0295268), f(0.179409)}, {f(0.218797), f(0.0265626), f(0.184945)},
          {f(0.252236), f(-0.0139216), f(0.207271)}, {f(0.248447), f(-0.0303258), f(0.181752)}};
}
static std::vector<std::vector<std::uint32_t>> hand_1143_triangles() {
  return {{0, 1, 4}, {0, 4, 3}, {3, 4, 2}, {4, 5, 7}, {4, 6, 2}, {5, 4, 1}, {6, 4, 7}, {7, 5, 6}};
}

TEST(Refine, FanAtAPointOfFacetsFoldedOverEachOtherIsSplitOnItsCircle) {
  const std::vector<Point3> points = hand_1143_points();
  const SurfaceSoup soup = test::soup_of(points, hand_1143_triangles());
  importers::BuildOptions b;
  b.allow_open = true;
  RefineOptions o;
  o.max_points = 20000;
  Refined r;
  std::string phase;
  Point3 where;
  try {
    refine_soup(r, soup, o, b);
  } catch (const RefineLimitReached& e) {
    phase = e.phase();
    where = e.where();
  }
  EXPECT_GT(r.stats.fan_splits, 0u);
  // "conform" before the fan split, at point 4 itself; "quality" until the fold's wedge joined
  // the collar region, "slivers" since.
  EXPECT_FALSE(phase.empty());
  EXPECT_NE(phase, "conform");
  EXPECT_GT(geom::dist(where, points[4]), 1e-3);
}

// The same 8 triangles closed by a cone (tests/data/hand-1143-cone.off): a solid with hand.off's
// fold, facets (6, 4, 7) and (7, 5, 6) 2.14 degrees apart along segment 6-7. Its quality phase
// ran away along that segment (the guard at 400000 vertices after 130657 subsegment splits); it
// now ends, Delaunay and conforming, every tetrahedron above mu in the collar region. It needs
// each of the collar rules of engine/refine/README.md ("The fold"), measured with each one off
// in turn: without the collar subfacet's arc split, the rebuilt arcs of sharp segments or the
// flat cell rule the guard stops the quality phase; without the scan before the last tagging the
// domain comes out empty; and the split of flat cells on internal facets after the sliver phase
// cascaded while it read drifted tags instead of the flood fill's.
TEST(Refine, FoldOfTwoFacetsTwoDegreesApartKeepsItsCollar) {
  std::vector<Point3> points = hand_1143_points();
  points.push_back({double(float(0.272604651)), double(float(-0.0336628456)),
                    double(float(0.205980928))}); // the apex, point 8
  auto triangles = hand_1143_triangles();
  for (const auto& t : std::vector<std::vector<std::uint32_t>>{
           {1, 0, 8}, {0, 3, 8}, {3, 2, 8}, {2, 6, 8}, {5, 1, 8}, {6, 5, 8}})
    triangles.push_back(t);
  const SurfaceSoup soup = test::soup_of(points, triangles);
  RefineOptions o;
  o.max_points = 200000; // the sliver phase on, as by default
  Refined r;
  ASSERT_NO_THROW(refine_soup(r, soup, o));
  EXPECT_GT(r.stats.collar_arc_splits, 0u);
  EXPECT_GT(r.stats.arcs_replaced, 0u);
  const MeshVerdict v = check_mesh(r.a.plc(), r.tri, r.mesh);
  EXPECT_TRUE(v.holds()) << v.summary();
  EXPECT_GT(v.quality.above_mu, 0u);
  EXPECT_EQ(v.quality.above_mu, v.quality.above_mu_in_collar);
}

// Phase 2's beyond rule: the box [0,4]^3 with the cavity [1.5,2.5]^3 (a hole point at its
// centre). Poor tetrahedra beside the cavity have their circumcentres inside it, beyond a
// cavity facet: the subfacet the walk meets there is split instead (when the circumcentre or a
// corner off the facet encroaches it), and no point goes into the hole. The box's angles are all
// 90 degrees, so nothing above mu may stay.
TEST(Refine, CircumcentresBeyondACavityFacetSplitItsSubfacetInstead) {
  SurfaceSoup soup = test::cube_triangles(0, 4);
  const SurfaceSoup cavity = test::cube_triangles(0, 1);
  const auto base = std::uint32_t(soup.points.size());
  for (const Point3& x : cavity.points)
    soup.points.push_back({x.x + 1.5, x.y + 1.5, x.z + 1.5});
  for (SoupPolygon poly : cavity.polygons) {
    for (auto& i : poly.loops[0])
      i += base;
    soup.polygons.push_back(std::move(poly));
  }
  soup.holes.push_back({2, 2, 2});
  Refined r;
  refine_soup(r, soup);
  const MeshVerdict v = check_mesh(r.a.plc(), r.tri, r.mesh);
  EXPECT_TRUE(v.holds()) << v.summary();
  EXPECT_GT(r.stats.beyond_splits, 0u);
  EXPECT_EQ(r.stats.left_beyond, 0u);
  EXPECT_EQ(v.quality.above_mu, 0u);
  for (const Point3& x : r.mesh.points) // nothing strictly inside the cavity
    EXPECT_FALSE(x.x > 1.5 && x.x < 2.5 && x.y > 1.5 && x.y < 2.5 && x.z > 1.5 && x.z < 2.5);
}

TEST(Refine, VertexGuardStopsCleanly) {
  Refined r;
  RefineOptions o;
  o.max_volume = 1e-6;
  o.max_points = 2000;
  EXPECT_THROW(refine_soup(r, test::cube_triangles(), o), RefineLimitReached);
}

// A rotated cube whose faces' boundaries run through collinear points: its coordinates are
// exact only to rounding. The facets' plane triangulations then have slivers along the
// straight edges, with no area but rounding's; taken for subfacets, their centroids went in on
// the edges' lines and the conformity ran past any vertex guard (50000 here, where the cube
// unturned needs 1477). Its right angles are no small angles either.
TEST(Refine, RotatedCubeWithCollinearSegmentsMeshesAsTheCubeDoes) {
  Refined straight, turned;
  RefineOptions o;
  o.max_points = 20000;
  refine_soup(straight, test::grid_cube(4, false), o);
  refine_soup(turned, test::grid_cube(4, true), o);
  const MeshVerdict v = check_mesh(turned.a.plc(), turned.tri, turned.mesh);
  EXPECT_TRUE(v.holds()) << v.summary();
  EXPECT_EQ(v.quality.above_mu, 0u);
  EXPECT_EQ(v.quality.sharp.sharp_segments, 0u);
  EXPECT_LT(double(turned.mesh.points.size()), 1.2 * double(straight.mesh.points.size()));
}
