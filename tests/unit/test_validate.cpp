// Tests of the import stage's validation (Definition 2.1): each kind of failure is found, named
// with its elements, and a valid PLC passes.
#include "plc_support.hpp"
#include "test_support.hpp"

using namespace collarmesh;
using namespace collarmesh::test;

namespace {
std::string first_message(const Analyzed& a, const std::string& check) {
  for (const auto& i : a.issues())
    if (i.check == check) return i.message;
  return "";
}
SurfaceSoup two_cubes(double dx, double dy = 0, double dz = 0) {
  auto s = cube_triangles();
  auto t = cube_triangles();
  const std::uint32_t base = static_cast<std::uint32_t>(s.points.size());
  for (auto p : t.points)
    s.points.push_back({p.x + dx, p.y + dy, p.z + dz});
  for (auto poly : t.polygons) {
    for (auto& v : poly.loops[0])
      v += base;
    s.polygons.push_back(poly);
  }
  return s;
}
} // namespace

TEST(Validate, CubeIsValid) {
  const auto a = analyze(cube_triangles());
  EXPECT_TRUE(a.issues().empty());
}

TEST(Validate, DisjointCubesAreValid) {
  const auto a = analyze(two_cubes(2));
  EXPECT_TRUE(a.issues().empty()) << a.issues()[0].message;
}

TEST(Validate, OverlappingCubesIntersect) {
  const auto a = analyze(two_cubes(0.5, 0.25, 0.25));
  ASSERT_TRUE(a.has_issue("intersection"));
  EXPECT_NE(first_message(a, "intersection").find("intersect other than in their shared boundary"),
            std::string::npos);
}

TEST(Validate, TouchingCubesWithoutSharedCornersIntersect) {
  // Face to face contact with the corners offset: the faces overlap, not in a shared boundary.
  const auto a = analyze(two_cubes(1, 0.5, 0));
  EXPECT_TRUE(a.has_issue("intersection"));
}

TEST(Validate, NonPlanarFacetIsNamed) {
  std::vector<Point3> p = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0.01}, {0, 1, 0}, {0.5, 0.5, -1}};
  // A PLC file claims its facets planar (a surface mesh's non-planar polygon is split instead).
  auto soup = soup_of(p, {{0, 1, 2, 3}, {0, 1, 4}, {1, 2, 4}, {2, 3, 4}, {3, 0, 4}}, true);
  const auto a = analyze(soup);
  ASSERT_TRUE(a.has_issue("non_planar"));
  EXPECT_NE(first_message(a, "non_planar").find("facet 0"), std::string::npos);
}

TEST(Validate, OpenBoxIsOpen) {
  auto soup = cube_triangles();
  soup.polygons.resize(10); // drop the x=1 face
  const auto a = analyze(soup);
  EXPECT_TRUE(a.has_issue("open"));
  EXPECT_EQ(a.validation.open_edges, 4u);
  importers::BuildOptions o;
  o.allow_open = true;
  EXPECT_TRUE(analyze(soup, o).issues().empty());
}

TEST(Validate, CollinearFacetIsDegenerate) {
  auto soup = cube_triangles();
  soup.points.push_back({2, 0, 0});
  soup.points.push_back({3, 0, 0});
  soup.polygons.push_back({});
  soup.polygons.back().loops = {{8, 9, 1}};
  const auto a = analyze(soup);
  EXPECT_TRUE(a.has_issue("degenerate"));
}

TEST(Validate, DuplicateFacet) {
  auto soup = cube_triangles();
  soup.is_plc = true;
  soup.polygons.push_back(soup.polygons[0]);
  const auto a = analyze(soup);
  EXPECT_TRUE(a.has_issue("duplicate"));
}

TEST(Validate, SelfCrossingPolygon) {
  std::vector<Point3> p = {{0, 0, 0}, {1, 1, 0}, {1, 0, 0}, {0, 1, 0}};
  auto soup = soup_of(p, {{0, 1, 2, 3}}, true);
  soup.expects_volume = false;
  const auto a = analyze(soup);
  EXPECT_TRUE(a.has_issue("intersection"));
}

TEST(Validate, TJunctionIsAnIntersection) {
  // Two unit squares side by side, the right one split at the midpoint of the shared edge only
  // on its side.
  std::vector<Point3> p = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0},  {0, 1, 0},
                           {2, 0, 0}, {2, 1, 0}, {1, 0.5, 0}};
  auto soup = soup_of(p, {{0, 1, 2, 3}, {1, 4, 5, 2, 6}}, true);
  soup.expects_volume = false;
  const auto a = analyze(soup);
  EXPECT_TRUE(a.has_issue("intersection"));
}

TEST(Validate, PointOnAFacetIsAnIntersection) {
  auto soup = cube_triangles();
  soup.is_plc = true;
  soup.keeps_isolated_points = true;
  soup.points.push_back({0.5, 0.5, 0});
  const auto a = analyze(soup);
  ASSERT_TRUE(a.has_issue("intersection"));
  EXPECT_NE(first_message(a, "intersection").find("point 8"), std::string::npos);
}

TEST(Validate, SegmentPiercingAFacet) {
  auto soup = cube_triangles();
  soup.is_plc = true;
  soup.points.push_back({0.5, 0.5, -0.5});
  soup.points.push_back({0.5, 0.5, 0.5});
  soup.polygons.push_back({});
  soup.polygons.back().loops = {{8, 9}};
  const auto a = analyze(soup);
  EXPECT_TRUE(a.has_issue("intersection"));
}

TEST(Validate, SegmentMeetingAFacetAtACornerIsValid) {
  auto soup = cube_triangles();
  soup.is_plc = true;
  soup.points.push_back({-1, -1, -1});
  soup.polygons.push_back({});
  soup.polygons.back().loops = {{0, 8}};
  const auto a = analyze(soup);
  EXPECT_TRUE(a.issues().empty()) << a.issues()[0].message;
}
