// Tests of the import stage's PLC build: welding, coplanar merge (with holes, without drift,
// never across an edge of three or more polygons), segments, and what is counted.
#include "plane_snap.hpp"
#include "plc_support.hpp"
#include "readers.hpp"
#include "test_support.hpp"

#include <cmath>
#include <set>

using namespace collarmesh;
using namespace collarmesh::test;

TEST(PlcBuilder, CubeTrianglesMergeIntoSixFacets) {
  const auto a = analyze(cube_triangles());
  EXPECT_TRUE(a.issues().empty()) << a.issues()[0].message;
  EXPECT_EQ(a.plc().points.size(), 8u);
  EXPECT_EQ(a.plc().facets.size(), 6u);
  EXPECT_EQ(a.plc().segments.size(), 12u);
  EXPECT_EQ(a.built.report.polygons_merged, 12u);
  EXPECT_NEAR(importers::enclosed_volume(a.plc(), a.tri), 1.0, 1e-15);
}

// A PLC whose two corners coincide (a segment of no length, triangles of collinear corners) is
// reported, not handed to CGAL's intersections, which take neither (fuzz_read_off ended in
// "internal error: CGAL ERROR: assertion violation" there).
TEST(PlcBuilder, ValidationReportsCoincidentCornersWithoutIntersectingThem) {
  auto a = analyze(cube_triangles());
  ASSERT_TRUE(a.issues().empty());
  Plc plc = a.plc();
  const Segment s = plc.segments[0];
  plc.points[s.b] = plc.points[s.a];
  std::vector<importers::Issue> issues;
  importers::ValidationOptions vo;
  vo.planarity_tolerance_abs = 1e-9;
  EXPECT_NO_THROW(importers::validate_plc(plc, a.tri, vo, issues));
  std::size_t segment_issues = 0, triangle_issues = 0;
  for (const auto& i : issues)
    if (i.check == "degenerate") {
      segment_issues += i.message.find("segment 0:") == 0;
      triangle_issues += i.message.find("collinear corners") != std::string::npos;
    }
  EXPECT_EQ(segment_issues, 1u);
  EXPECT_GE(triangle_issues, 2u) << "the two triangles on that edge, at least";
}

TEST(PlcBuilder, NoMergeForPlcFiles) {
  auto soup = cube_triangles();
  soup.is_plc = true;
  const auto a = analyze(soup);
  EXPECT_EQ(a.plc().facets.size(), 12u);
  EXPECT_EQ(a.plc().segments.size(), 18u);
}

TEST(PlcBuilder, TwoCubesSharingAFaceKeepElevenFacets) {
  // cubes.off's shape: the shared face's four edges each bound three polygons.
  auto left = cube_triangles(0);
  auto right = cube_triangles(1);
  SurfaceSoup soup = left;
  const std::uint32_t base = static_cast<std::uint32_t>(soup.points.size());
  soup.points.insert(soup.points.end(), right.points.begin(), right.points.end());
  for (std::size_t i = 0; i < right.polygons.size(); ++i) {
    if (i == 8 || i == 9) continue; // the right cube's x=1 face is the left cube's x=1 face
    auto p = right.polygons[i];
    for (auto& v : p.loops[0])
      v += base;
    soup.polygons.push_back(p);
  }
  const auto a = analyze(soup);
  EXPECT_TRUE(a.issues().empty()) << a.issues()[0].message;
  EXPECT_EQ(a.built.report.points_welded, 4u);
  EXPECT_EQ(a.plc().points.size(), 12u);
  EXPECT_EQ(a.plc().facets.size(), 11u);
  EXPECT_EQ(a.plc().segments.size(), 20u);
  // The shared face is one facet with the corners x = 1.
  int shared = 0;
  for (const auto& f : a.plc().facets) {
    bool all_x1 = true;
    for (auto v : f.polygons[0])
      all_x1 &= a.plc().points[v].x == 1;
    shared += all_x1;
  }
  EXPECT_EQ(shared, 1);
  // Three facets at each edge of the shared face, at 90 degrees: no angle below 90.
  EXPECT_NEAR(a.angles.facet_facet.min_deg, 90, 1e-12);
}

TEST(PlcBuilder, AnnulusMergesIntoOneFacetWithAHole) {
  // A 4x4 square with a 2x2 hole, as 8 triangles.
  std::vector<Point3> p = {{0, 0, 0}, {4, 0, 0}, {4, 4, 0}, {0, 4, 0},
                           {1, 1, 0}, {3, 1, 0}, {3, 3, 0}, {1, 3, 0}};
  auto soup = soup_of(
      p, {{0, 1, 5}, {0, 5, 4}, {1, 2, 6}, {1, 6, 5}, {2, 3, 7}, {2, 7, 6}, {3, 0, 4}, {3, 4, 7}});
  const auto a = analyze(soup, [] {
    importers::BuildOptions o;
    o.allow_open = true;
    return o;
  }());
  EXPECT_TRUE(a.issues().empty()) << a.issues()[0].message;
  ASSERT_EQ(a.plc().facets.size(), 1u);
  const auto& f = a.plc().facets[0];
  ASSERT_EQ(f.polygons.size(), 2u);
  EXPECT_EQ(f.polygons[0].size(), 4u);
  ASSERT_EQ(f.holes.size(), 1u);
  EXPECT_GT(f.holes[0].x, 1);
  EXPECT_LT(f.holes[0].x, 3);
  EXPECT_GT(f.holes[0].y, 1);
  EXPECT_LT(f.holes[0].y, 3);
  EXPECT_NEAR(importers::total_area(a.plc(), a.tri), 12, 1e-12);
}

TEST(PlcBuilder, InteriorPointsOfMergedFacetsAreCounted) {
  std::vector<Point3> p = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {0.5, 0.5, 0}};
  auto soup = soup_of(p, {{0, 1, 4}, {1, 2, 4}, {2, 3, 4}, {3, 0, 4}});
  importers::BuildOptions o;
  o.allow_open = true;
  const auto a = analyze(soup, o);
  EXPECT_EQ(a.plc().facets.size(), 1u);
  EXPECT_EQ(a.built.report.interior_points_removed, 1u);
  EXPECT_EQ(a.plc().points.size(), 4u);
}

TEST(PlcBuilder, GentleCurveDoesNotDriftIntoOneFacet) {
  // A strip bent by 1e-7 per step: each neighbour is coplanar with the last within the
  // tolerance, but not with the first, so the merge must stop.
  std::vector<Point3> p;
  std::vector<std::vector<std::uint32_t>> faces;
  const int n = 50;
  for (int i = 0; i <= n; ++i) {
    const double z = 1e-7 * i * i;
    p.push_back({double(i), 0, z});
    p.push_back({double(i), 1, z});
  }
  for (std::uint32_t i = 0; i < n; ++i) {
    faces.push_back({2 * i, 2 * i + 2, 2 * i + 3});
    faces.push_back({2 * i, 2 * i + 3, 2 * i + 1});
  }
  importers::BuildOptions o;
  o.allow_open = true;
  const auto a = analyze(soup_of(p, faces), o);
  EXPECT_GT(a.plc().facets.size(), 2u);
  EXPECT_EQ(a.validation.non_planar, 0u);
}

TEST(PlcBuilder, WeldToleranceIsRelativeAndReported) {
  auto soup = cube_triangles();
  soup.points.push_back({1e-12, 0, 0}); // a near-duplicate of point 0
  soup.polygons[0].loops[0][0] = 8;
  const auto a = analyze(soup);
  EXPECT_EQ(a.built.report.points_welded, 1u);
  EXPECT_NEAR(a.built.report.weld_tolerance_abs, 1e-10 * std::sqrt(3.0), 1e-20);
  EXPECT_EQ(a.plc().points.size(), 8u);
}

// A cube far from the origin with a tolerance far below its coordinates (the weld's grid index
// of a point was its coordinate over the tolerance: 1e6 / 1.7e-16 overflowed the integer, and
// the cell hash's products overflowed on fuzz_read_step's mutation of a corpus part, 200 over
// 1.44e-9): the near-duplicate is still welded and nothing else, and under UBSan (the sanitized
// suite) no overflow is reported.
TEST(PlcBuilder, WeldFarFromTheOriginWithATinyTolerance) {
  auto soup = cube_triangles();
  for (auto& p : soup.points)
    p = {p.x + 1e6, p.y - 3e6, p.z + 2e6};
  const Point3 a = soup.points[0];
  soup.points.push_back({a.x, a.y + 1e-8, a.z}); // 1e-8 from point 0 (ulp of 3e6: 4.7e-10)
  soup.polygons[0].loops[0][0] = 8;
  importers::BuildOptions o;
  o.weld_tolerance = 1e-16; // 1.7e-16 absolute on the unit cube's diagonal, 1e-8 here...
  const auto tiny = analyze(soup, o);
  EXPECT_EQ(tiny.built.report.points_welded, 0u); // ...is above it: kept, as a point of its own
  o.weld_tolerance = 1e-8;                        // 1.7e-8 absolute
  const auto welded = analyze(soup, o);
  EXPECT_EQ(welded.built.report.points_welded, 1u);
  EXPECT_EQ(welded.plc().points.size(), 8u);
  EXPECT_TRUE(welded.issues().empty()) << welded.issues()[0].message;
}

// Single-precision data (OpenMesh's readers): points a few float roundings apart are one point,
// and a sliver the weld closes is removed and counted, not reported as degenerate (step.off).
TEST(PlcBuilder, SinglePrecisionWeldClosesSlivers) {
  auto sliver_cube = [] {
    auto soup = cube_triangles();
    // Polygon 0 (a, b, c) becomes (a, x, c) and (x, b, c), x three roundings from a.
    const auto tri = soup.polygons[0].loops[0];
    const Point3 a = soup.points[tri[0]];
    soup.points.push_back({a.x + 3 * std::ldexp(1.0, -24), a.y, a.z});
    const std::uint32_t x = std::uint32_t(soup.points.size() - 1);
    auto second = soup.polygons[0];
    soup.polygons[0].loops[0] = {tri[0], x, tri[2]};
    second.loops[0] = {x, tri[1], tri[2]};
    soup.polygons.push_back(second);
    return soup;
  };
  auto soup = sliver_cube();
  soup.single_precision = true;
  const auto a = analyze(soup);
  EXPECT_TRUE(a.built.report.weld_single_precision);
  EXPECT_NEAR(a.built.report.weld_tolerance_abs, 16 * std::ldexp(1.0, -24), 1e-20);
  EXPECT_EQ(a.built.report.points_welded, 1u);
  EXPECT_EQ(a.built.report.polygons_collapsed, 1u);
  EXPECT_TRUE(a.issues().empty()) << a.issues()[0].message;
  EXPECT_EQ(a.plc().facets.size(), 6u);

  // Double-precision data, or a tolerance the user gave: the point stays.
  soup.single_precision = false;
  EXPECT_EQ(analyze(soup).built.report.points_welded, 0u);
  soup.single_precision = true;
  importers::BuildOptions o;
  o.weld_tolerance = 1e-10;
  const auto b = analyze(soup, o);
  EXPECT_FALSE(b.built.report.weld_single_precision);
  EXPECT_EQ(b.built.report.points_welded, 0u);
}

TEST(PlcBuilder, UnusedSurfacePointsAreCountedNotKept) {
  auto soup = cube_triangles();
  soup.points.push_back({5, 5, 5});
  const auto a = analyze(soup);
  EXPECT_EQ(a.built.report.unused_points_removed, 1u);
  EXPECT_EQ(a.plc().points.size(), 8u);
}

TEST(PlcBuilder, PlcIsolatedPointsAreFeatures) {
  auto soup = cube_triangles();
  soup.is_plc = true;
  soup.keeps_isolated_points = true;
  soup.points.push_back({0.5, 0.5, 0.5});
  const auto a = analyze(soup);
  EXPECT_EQ(a.built.report.isolated_points, 1u);
  EXPECT_EQ(a.plc().points.size(), 9u);
  EXPECT_TRUE(a.issues().empty());
}

TEST(PlcBuilder, CollapsedPolygonIsAnIssueNotDropped) {
  auto soup = cube_triangles();
  soup.polygons.push_back({});
  soup.polygons.back().loops = {{0, 1, 1}};
  const auto a = analyze(soup);
  EXPECT_TRUE(a.has_issue("degenerate"));
}

TEST(PlcBuilder, NonPlanarSurfacePolygonIsSplitIntoTriangles) {
  std::vector<Point3> p = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0.01}, {0, 1, 0}, {0.5, 0.5, -1}};
  const auto a = analyze(soup_of(p, {{0, 1, 2, 3}, {0, 1, 4}, {1, 2, 4}, {2, 3, 4}, {3, 0, 4}}));
  EXPECT_TRUE(a.issues().empty()) << a.issues()[0].message;
  EXPECT_EQ(a.built.report.non_planar_polygons_split, 1u);
  // The quad's Newell normal tilts toward the raised corner; its slab is under 0.005 thick.
  EXPECT_GT(a.built.report.max_split_deviation, 1e-3);
  EXPECT_LT(a.built.report.max_split_deviation, 0.005);
  EXPECT_EQ(a.plc().facets.size(), 6u);
  for (const auto& f : a.plc().facets)
    EXPECT_EQ(f.input_polygons.size(), 1u);
}

TEST(PlcBuilder, HoleTouchingTheOuterBoundaryGetsItsHolePoint) {
  // A 4x4 square with a triangular hole whose corner touches the outer boundary at (2, 0):
  // traced from the triangles, outer boundary and hole are one loop through (2, 0) twice.
  std::vector<Point3> p = {{0, 0, 0}, {2, 0, 0}, {4, 0, 0}, {4, 4, 0},
                           {0, 4, 0}, {3, 2, 0}, {1, 2, 0}};
  auto soup = soup_of(p, {{0, 1, 6}, {1, 2, 5}, {2, 3, 5}, {3, 4, 6}, {3, 6, 5}, {4, 0, 6}});
  importers::BuildOptions o;
  o.allow_open = true;
  const auto a = analyze(soup, o);
  EXPECT_TRUE(a.issues().empty()) << a.issues()[0].message;
  ASSERT_EQ(a.plc().facets.size(), 1u);
  EXPECT_EQ(a.plc().facets[0].polygons.size(), 2u);
  EXPECT_EQ(a.plc().facets[0].holes.size(), 1u);
  EXPECT_NEAR(importers::total_area(a.plc(), a.tri), 16 - 2, 1e-12); // the hole's area is 2
}

namespace {
double smallest_angle_deg(const std::vector<Point3>& p,
                          const std::vector<std::array<std::size_t, 3>>& tris) {
  double least = 180;
  for (const auto& t : tris)
    for (int k = 0; k < 3; ++k) {
      const Point3 &a = p[t[k]], &b = p[t[(k + 1) % 3]], &c = p[t[(k + 2) % 3]];
      const Point3 u{b.x - a.x, b.y - a.y, b.z - a.z}, v{c.x - a.x, c.y - a.y, c.z - a.z};
      const double cosine =
          (u.x * v.x + u.y * v.y + u.z * v.z) /
          std::sqrt((u.x * u.x + u.y * u.y + u.z * u.z) * (v.x * v.x + v.y * v.y + v.z * v.z));
      least = std::min(least, std::acos(cosine) * 180 / M_PI);
    }
  return least;
}
} // namespace

TEST(PlcBuilder, NonPlanarPolygonSplitKeepsTheLargestSmallestAngle) {
  // Twelve corners of an ellipse (4 by 1), planar but for a lift of 1e-6 at an end of
  // its long axis (where CGAL's hole filling, least area then, was measured to miss the best): all
  // its triangulations have the same area, and the split is the constrained Delaunay one of the
  // projection, whose smallest angle no other triangulation of the twelve corners beats.
  std::vector<Point3> p;
  for (int i = 0; i < 12; ++i)
    p.push_back({4 * std::cos(i * M_PI / 6), std::sin(i * M_PI / 6), i == 0 ? 1e-6 : 0.0});
  std::vector<std::array<std::size_t, 3>> tris;
  ASSERT_TRUE(importers::triangulate_polygon_3d(p, tris));
  ASSERT_EQ(tris.size(), 10u);
  // The best smallest angle over all triangulations of the (convex) polygon, by dynamic
  // programming over its diagonals: best[i][j] for the sub-polygon i..j.
  const std::size_t n = p.size();
  std::vector<std::vector<double>> best(n, std::vector<double>(n, 180));
  for (std::size_t len = 2; len < n; ++len)
    for (std::size_t i = 0; i + len < n; ++i) {
      const std::size_t j = i + len;
      double b = 0;
      for (std::size_t k = i + 1; k < j; ++k)
        b = std::max(b, std::min({best[i][k], best[k][j], smallest_angle_deg(p, {{i, k, j}})}));
      best[i][j] = b;
    }
  EXPECT_NEAR(smallest_angle_deg(p, tris), best[0][n - 1], 1e-6);
  // Every triangle faces the way the loop turns (its normal along +z).
  for (const auto& t : tris) {
    const Point3 &a = p[t[0]], &b = p[t[1]], &c = p[t[2]];
    EXPECT_GT((b.x - a.x) * (c.y - a.y) - (b.y - a.y) * (c.x - a.x), 0);
  }
}

// A flat face written as floats is flat only to their rounding: with the default tolerance of
// double data (1e-9 of the diagonal) its triangles stay apart (or split where a sliver seed's
// tilted plane stops the merge); single-precision data's tolerance follows its roundings, the
// merge tests against the plane fitted so far, and the corners are moved onto the planes.
TEST(PlcBuilder, FloatRoundedFacesMergeAndAreMadeFlat) {
  const SurfaceSoup soup = test::grid_cube(8, true, true, true);
  const auto a = analyze(soup);
  EXPECT_TRUE(a.issues().empty()) << a.issues()[0].message;
  EXPECT_TRUE(a.built.report.coplanar_single_precision);
  EXPECT_EQ(a.plc().facets.size(), 6u);
  EXPECT_EQ(a.plc().points.size(), 12u * 7 + 8u); // the cube edges' grid points
  EXPECT_GT(a.built.report.points_flattened, 0u);
  EXPECT_EQ(a.built.report.flatten_refused, 0u);
  EXPECT_LT(a.validation.max_planarity_deviation, 1e-14);

  // A tolerance the user gave is kept. As double data its facets are merged at that data's
  // tolerance (1e-9 of the diagonal); those within it are put on their planes by moves within
  // twice the tolerance, and the others are not repaired: the validation names them.
  importers::BuildOptions o;
  o.coplanar_tolerance = 1e-12;
  const auto b = analyze(soup, o);
  EXPECT_FALSE(b.built.report.coplanar_single_precision);
  EXPECT_GT(b.plc().facets.size(), 6u);
  SurfaceSoup doubles = soup;
  doubles.single_precision = false;
  const auto d = analyze(doubles);
  EXPECT_LE(d.built.report.max_flatten_move, 2 * d.built.report.coplanar_tolerance_abs);
  EXPECT_EQ(d.built.report.facets_split_not_flat, 0u);
  for (const auto& issue : d.issues())
    EXPECT_NE(issue.message.find("not planar"), std::string::npos) << issue.message;
}

// Double data planar only within its tolerance (1e-9 of the diagonal) goes through the same
// rounds as single-precision data: a quad with a corner 1e-8 off the plane of the other three
// and a short edge (tests/data/prism-tilted-quad.poly) tilted the collar's points off its
// triangles. Its corners are put on one plane; an exact prism is left as it is.
TEST(PlcBuilder, DoubleDataOffItsPlaneIsMadeFlatExactDataIsNot) {
  auto prism = [](double lift) {
    const std::vector<Point3> q = {
        {0, 10, 0}, {10, 10, 0}, {6.024, 6.024, lift}, {6.0048, 6.024, 0}};
    std::vector<Point3> pts = q;
    for (const auto& p : q)
      pts.push_back({p.x, p.y, 1});
    std::vector<std::vector<std::uint32_t>> faces = {{0, 3, 2, 1}, {4, 5, 6, 7}};
    for (std::uint32_t i = 0; i < 4; ++i)
      faces.push_back({i, (i + 1) % 4, (i + 1) % 4 + 4, i + 4});
    return soup_of(pts, faces, true);
  };
  const auto tilted = analyze(prism(1e-8));
  EXPECT_TRUE(tilted.issues().empty()) << tilted.issues()[0].message;
  EXPECT_FALSE(tilted.built.report.coplanar_single_precision);
  EXPECT_EQ(tilted.plc().facets.size(), 6u);
  EXPECT_GT(tilted.built.report.points_flattened, 0u);
  EXPECT_LE(tilted.built.report.max_flatten_move, 1e-8);
  EXPECT_LT(tilted.validation.max_planarity_deviation, 1e-15);
  const auto exact = analyze(prism(0));
  EXPECT_EQ(exact.built.report.points_flattened, 0u);
  EXPECT_EQ(exact.plc().points[2].z, 0);
}

TEST(PlaneSnap, MovesOntoTheLineOfTwoPlanesRefusesFarMovesAndLeftOutPlanes) {
  using importers::PlaneEquation;
  std::vector<Point3> p{{1e-7, 2e-7, 5}, {1e-3, 0, 5}, {1e-7, 2e-7, 5}, {3, 3, 3}};
  const PlaneEquation x0{{1, 0, 0}, 0}, y0{{0, 1, 0}, 0};
  // Nearly parallel to x = 0 (3e-5 radians): left out of the solve; moving onto x = 0 and
  // y = 0 takes the point off it.
  const double t = 3e-5;
  const PlaneEquation tilted{{std::cos(t), 0, std::sin(t)}, 5 * std::sin(t) + 1e-7};
  const std::vector<std::vector<PlaneEquation>> planes{{x0, y0}, {x0, y0}, {x0, y0, tilted}, {}};
  const auto r = importers::snap_to_planes(p, planes, {1e-6, 1e-6, 1e-6, 1e-6});
  EXPECT_EQ(r.moved, 1u);
  EXPECT_EQ(r.refused, 2u);
  EXPECT_EQ(p[0].x, 0);
  EXPECT_EQ(p[0].y, 0);
  EXPECT_EQ(p[0].z, 5);
  EXPECT_EQ(p[1].x, 1e-3); // a move of 1e-3: beyond the tolerance
  EXPECT_EQ(p[2].x, 1e-7); // would leave the tilted plane 1e-7 farther off
  EXPECT_EQ(p[3].x, 3);    // no plane
  EXPECT_NEAR(r.largest, std::sqrt(5) * 1e-7, 1e-20);
}

// A corner on four planes (cgal/mpi.off's point 18): two nearly parallel ones, A and B, 0.16
// degrees apart, and two across them, X and Y, all four meeting to within 1e-8. Put on the first
// three in order, A, B and X, the point runs along the ill-conditioned line of A and B and ends
// far off Y (the move was refused, and both sides split into needles). The best-conditioned
// three, A, X and Y, leave it within 1e-8 of B.
TEST(PlaneSnap, ChoosesWellConditionedPlanesOverNearlyParallelOnes) {
  using importers::PlaneEquation;
  const double a = 0.002, e = 1e-10;
  const double s = 1 / std::sqrt(1 + a * a);
  const PlaneEquation A{{-a * s, 0, s}, 0};    // z = a x
  const PlaneEquation B{{0, -a * s, s}, 1e-8}; // z = a y, shifted by 1e-8 (data rounding)
  const PlaneEquation X{{1, 0, 0}, 1}, Y{{0, 1, 0}, 1 + e};
  std::vector<Point3> p{{1 + 2e-7, 1 - 1e-7, a + 3e-7}};
  const auto r = importers::snap_to_planes(p, {{A, B, X, Y}}, {1e-6});
  EXPECT_EQ(r.moved, 1u);
  EXPECT_EQ(r.refused, 0u);
  for (const PlaneEquation& plane : {A, B, X, Y})
    EXPECT_LT(std::fabs(geom::dot(plane.n, p[0]) - plane.c), 2e-8);
  EXPECT_EQ(p[0].x, 1);
  EXPECT_EQ(p[0].y, 1 + e);
}

// Two points apart along a plane's normal by less than the tolerance would both land on the same
// point of the plane: a segment between them would have no length (fuzz_read_off). The second
// move is taken back, and so is a third point's that lands on the first one's former place.
TEST(PlaneSnap, PutsNoPointWhereAnotherIs) {
  using importers::PlaneEquation;
  const PlaneEquation z0{{0, 0, 1}, 0};
  std::vector<Point3> p{{1, 2, 1e-7}, {1, 2, -2e-7}, {1, 2, 3e-7}, {4, 4, 1e-7}, {4, 4, 1e-7}};
  // Points 3 and 4 are one point twice (a soup): they move together.
  const auto r =
      importers::snap_to_planes(p, {{z0}, {z0}, {z0}, {z0}, {z0}}, {1e-6, 1e-6, 1e-6, 1e-6, 1e-6});
  EXPECT_EQ(r.moved, 2u);
  EXPECT_EQ(r.refused, 3u);
  EXPECT_EQ(p[0].z, 1e-7);
  EXPECT_EQ(p[1].z, -2e-7);
  EXPECT_EQ(p[2].z, 3e-7);
  EXPECT_EQ(p[3].z, 0);
  EXPECT_EQ(p[4].z, 0);
  EXPECT_EQ(r.largest, 1e-7);
  std::vector<Point3> q{{1, 2, 1e-7}, {1, 3, -2e-7}};
  const auto s = importers::snap_to_planes(q, {{z0}, {z0}}, {1e-6, 1e-6});
  EXPECT_EQ(s.moved, 2u);
  EXPECT_EQ(s.refused, 0u);
  EXPECT_EQ(q[0].z, 0);
  EXPECT_EQ(q[1].z, 0);
  EXPECT_EQ(s.largest, 2e-7);
}

// A polygon of more than three corners written as floats is flat only to their rounding too.
TEST(PlcBuilder, FloatRoundedPolygonsAreMadeFlat) {
  SurfaceSoup soup = test::grid_cube(4, true);
  soup.is_plc = false;
  for (auto& p : soup.points)
    p = {float(p.x), float(p.y), float(p.z)};
  soup.single_precision = true;
  const auto a = analyze(soup);
  EXPECT_TRUE(a.issues().empty()) << a.issues()[0].message;
  EXPECT_EQ(a.plc().facets.size(), 6u);
  EXPECT_EQ(a.built.report.polygons_merged, 0u);
  EXPECT_EQ(a.built.report.points_flattened, a.plc().points.size());
  EXPECT_LT(a.validation.max_planarity_deviation, 1e-14);
}

// A curved surface of float quads, each flat only to its roundings, where a corner is on four
// planes that do not meet (cgal/double-torus-example.off): the corners cannot all go onto their
// quads' planes, so those quads are split again into triangles, and every facet ends flat.
TEST(PlcBuilder, FloatQuadsThatCannotBeMadeFlatAreSplit) {
  const int rings = 24, around = 12;
  const double big = 10, small = 3, twist = 2e-6;
  std::vector<Point3> pts;
  for (int i = 0; i < rings; ++i)
    for (int j = 0; j < around; ++j) {
      const double t = 2 * M_PI * i / rings;
      const double f = 2 * M_PI * j / around + twist * std::sin(3 * t + j);
      const double r = big + small * std::cos(f);
      pts.push_back({float(r * std::cos(t)), float(r * std::sin(t)), float(small * std::sin(f))});
    }
  std::vector<std::vector<std::uint32_t>> faces;
  auto id = [&](int i, int j) { return std::uint32_t((i % rings) * around + j % around); };
  for (int i = 0; i < rings; ++i)
    for (int j = 0; j < around; ++j)
      faces.push_back({id(i, j), id(i + 1, j), id(i + 1, j + 1), id(i, j + 1)});
  SurfaceSoup soup = test::soup_of(pts, faces, false);
  soup.single_precision = true;
  const auto a = analyze(soup);
  EXPECT_TRUE(a.issues().empty()) << a.issues()[0].message;
  const auto& r = a.built.report;
  EXPECT_TRUE(r.coplanar_single_precision);
  // The quads are flat to the float tolerance, not to the double one: none was split at once.
  EXPECT_EQ(r.non_planar_polygons_split, 0u);
  EXPECT_GT(r.facets_split_not_flat, 0u);
  EXPECT_GT(a.plc().facets.size(), std::size_t(rings * around));
  EXPECT_LE(a.plc().facets.size(), std::size_t(2 * rings * around));
  EXPECT_LE(a.validation.max_planarity_deviation,
            importers::kDefaultCoplanarTolerance * r.diagonal);
  EXPECT_LE(r.max_flatten_move, 2 * r.coplanar_tolerance_abs);
}

// Polygon 44 of cgal/mpi.off: a face with a notch 0.019 wide and 16 long, planar but for 32-bit
// rounding. Newell's normal weighs its corners by area, and the notch tilts it: 1.6e-5 from that
// plane, 3.4e-6 from the one fitted by least squares.
TEST(PlcBuilder, FittedPlaneOfAFloatPolygonWithAThinNotchIsTheFlattest) {
  const std::vector<Point3> corners = {
      {6.0048f, 6.0048f, 6.0048f},     {6.02406f, 6.02406f, -10.008f},
      {6.02406f, 6.00478f, -10.008f},  {6.00601f, 6.0048f, 5.004f},
      {6.01162f, 2.00387f, 0.336254f}, {6.00721f, 2.0024f, 4.00641f},
      {6.00721f, 4.00481f, 4.00481f}};
  const Point3 newell = importers::newell_normal(corners);
  const Point3 fitted = importers::flattest_normal(corners);
  EXPECT_GT(importers::planarity_deviation(corners, newell), 1.5e-5);
  EXPECT_LT(importers::planarity_deviation(corners, fitted), 3.5e-6);
  EXPECT_NEAR(geom::norm(fitted), 1, 1e-15);
  EXPECT_GT(geom::dot(fitted, newell), 0); // on Newell's side
  // A planar polygon: Newell's plane is exact, and kept.
  const std::vector<Point3> square = {{0, 0, 1}, {1, 0, 1}, {1, 1, 1}, {0, 1, 1}};
  EXPECT_EQ(importers::flattest_normal(square).z, 1);
}

// On cgal/mpi.off, point 18 lies on four faces that are not triangles, whose planes do not meet
// in one point, so some must be split. Split all at once (eleven), face 44 fell into triangles,
// and since corner 83 lies on the line from 86 to 26, every triangulation of it has a needle of
// 0.0046 degrees at 18. Split one per corner and round, flattest planes first, four were, 48
// among them (a needle of 0.0099 degrees at 18, where its diagonal from 15 runs beside 44's edge
// to 26). Put on its best-conditioned planes, point 18 keeps both sides whole: what is left is
// the angle of the input's own notch corners, 0.069 degrees.
TEST(PlcBuilder, MpiSplitsFewFacesAndNoNeedle) {
  COLLARMESH_CORPUS_OR_SKIP(probe, "cgal/mpi.off");
  const auto a = analyze(importers::read_any(corpus("cgal/mpi.off")));
  ASSERT_TRUE(a.issues().empty()) << a.issues()[0].message;
  EXPECT_EQ(a.built.report.non_planar_polygons_split, 0u);
  EXPECT_LE(a.built.report.facets_split_not_flat, 3u);
  for (const std::uint32_t side : {44u, 48u}) {
    std::size_t from_side = 0;
    for (const auto& f : a.plc().facets)
      from_side += std::count(f.input_polygons.begin(), f.input_polygons.end(), side);
    EXPECT_EQ(from_side, 1u) << "input polygon " << side;
  }
  EXPECT_GT(a.angles.theta_star_deg(), 0.068);
  // Flat to rounding: quad 42, left 1.3e-9 off its plane at point 18, is split instead.
  EXPECT_LT(a.validation.max_planarity_deviation, 1e-13);
}
