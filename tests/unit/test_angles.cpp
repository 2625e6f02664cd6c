// Tests of the import stage's angle measurement (seed, section 2), against angles computed here
// from the node coordinates by other means.
#include "plc_support.hpp"
#include "readers.hpp"
#include "test_support.hpp"

#include <cmath>

using namespace collarmesh;
using namespace collarmesh::test;

namespace {
constexpr double kDeg = 180.0 / M_PI;
double angle(const Point3& a, const Point3& b) {
  const double d = a.x * b.x + a.y * b.y + a.z * b.z;
  const double la = std::sqrt(a.x * a.x + a.y * a.y + a.z * a.z);
  const double lb = std::sqrt(b.x * b.x + b.y * b.y + b.z * b.z);
  return std::acos(std::clamp(d / (la * lb), -1.0, 1.0)) * kDeg;
}
Point3 sub(const Point3& a, const Point3& b) {
  return {a.x - b.x, a.y - b.y, a.z - b.z};
}
} // namespace

TEST(Angles, Cube) {
  const auto a = analyze(cube_triangles());
  EXPECT_NEAR(a.angles.segment_segment.min_deg, 90, 1e-12);
  EXPECT_NEAR(a.angles.segment_facet.min_deg, 90, 1e-12);
  EXPECT_NEAR(a.angles.facet_facet.min_deg, 90, 1e-12);
  EXPECT_EQ(a.angles.facet_facet_point.count, 0u); // facets at a corner all share a segment
  EXPECT_NEAR(a.angles.theta_star_deg(), 60, 0);
}

TEST(Angles, RegularTetrahedron) {
  std::vector<Point3> p = {{1, 1, 1}, {1, -1, -1}, {-1, 1, -1}, {-1, -1, 1}};
  const auto a = analyze(soup_of(p, {{0, 1, 2}, {0, 3, 1}, {0, 2, 3}, {1, 3, 2}}));
  EXPECT_TRUE(a.issues().empty());
  EXPECT_NEAR(a.angles.segment_segment.min_deg, 60, 1e-9);
  EXPECT_NEAR(a.angles.facet_facet.min_deg, std::acos(1.0 / 3) * kDeg, 1e-9);
  EXPECT_NEAR(a.angles.segment_facet.min_deg, std::acos(1 / std::sqrt(3.0)) * kDeg, 1e-9);
  EXPECT_EQ(a.angles.segment_segment.count, 12u);
}

TEST(Angles, FacetsSharingOnlyAPoint) {
  // Two triangles meeting at the origin only: one in z=0, one tilted by 30 degrees about y.
  const double c = std::cos(M_PI / 6), s = std::sin(M_PI / 6);
  std::vector<Point3> p = {{0, 0, 0}, {1, 0.2, 0}, {1, 1, 0}, {-c, 0.2, s}, {-c, 1, s}};
  auto soup = soup_of(p, {{0, 1, 2}, {0, 3, 4}});
  importers::BuildOptions o;
  o.allow_open = true;
  const auto a = analyze(soup, o);
  ASSERT_EQ(a.angles.facet_facet_point.count, 1u);
  // The least angle between the two sectors, by sampling both (independent of the code's method).
  double best = 180;
  const int n = 2000;
  for (int i = 0; i <= n; ++i)
    for (int j = 0; j <= n; j += 10) {
      const double t = double(i) / n, u = double(j) / n;
      Point3 d1{p[1].x + t * (p[2].x - p[1].x), p[1].y + t * (p[2].y - p[1].y), 0};
      Point3 d2{p[3].x + u * (p[4].x - p[3].x), p[3].y + u * (p[4].y - p[3].y),
                p[3].z + u * (p[4].z - p[3].z)};
      best = std::min(best, angle(d1, d2));
    }
  EXPECT_NEAR(a.angles.facet_facet_point.min_deg, best, 0.05);
  EXPECT_LE(a.angles.facet_facet_point.min_deg, best + 1e-9);
}

TEST(AnglesCorpus, WedgeDihedralFromItsCoordinates) {
  COLLARMESH_CORPUS_OR_SKIP(probe, "testingdrafts/wedge-1.smesh");
  for (int k : {1, 2, 5, 7, 10}) {
    const auto soup =
        importers::read_tetgen(corpus("testingdrafts/wedge-" + std::to_string(k) + ".smesh"));
    const auto a = analyze(soup);
    ASSERT_TRUE(a.issues().empty());
    // The tilted facet rises by z over a run of x from the shared segment on the y axis.
    const Point3 top = soup.points[4];
    const double expected = std::atan2(top.z, top.x) * kDeg;
    EXPECT_NEAR(a.angles.facet_facet.min_deg, expected, 1e-9) << "wedge-" << k;
    EXPECT_NEAR(a.angles.facet_facet_segment.min_deg, expected, 1e-9);
    // The files set z = sin(K degrees) at x = 1, so the dihedral is atan(sin K), not K.
    EXPECT_NEAR(top.z, std::sin(k / kDeg), 1e-15);
  }
}

TEST(AnglesCorpus, SpikeApexFromItsCoordinates) {
  COLLARMESH_CORPUS_OR_SKIP(probe, "testingdrafts/spike-1-10.smesh");
  for (const char* name : {"spike-1-10", "spike-2-7", "spike-10-4", "spike-5-10"}) {
    const auto soup =
        importers::read_tetgen(corpus(std::string("testingdrafts/") + name + ".smesh"));
    const auto a = analyze(soup);
    ASSERT_TRUE(a.issues().empty()) << name;
    const std::size_t apex = soup.points.size() - 1, nbase = apex;
    // Least angle between two apex edges, over all pairs.
    double least = 180;
    for (std::size_t i = 0; i < nbase; ++i)
      for (std::size_t j = i + 1; j < nbase; ++j)
        least = std::min(least, angle(sub(soup.points[i], soup.points[apex]),
                                      sub(soup.points[j], soup.points[apex])));
    EXPECT_NEAR(a.angles.segment_segment.min_deg, least, 1e-9) << name;
    // Side faces that share only the apex: the least is across the narrowest side face between
    // them, i.e. the same least apex angle (for 4 or more sides).
    EXPECT_NEAR(a.angles.facet_facet_point.min_deg, least, 1e-9) << name;
  }
}

TEST(AnglesCorpus, SlitFromItsCoordinates) {
  COLLARMESH_CORPUS_OR_SKIP(probe, "testingdrafts/slit-1.smesh");
  for (int k : {1, 2, 5, 7, 10}) {
    const auto soup =
        importers::read_tetgen(corpus("testingdrafts/slit-" + std::to_string(k) + ".smesh"));
    const auto a = analyze(soup);
    ASSERT_TRUE(a.issues().empty()) << k;
    // The slit: its bottom edge (nodes 8, 9) and its mouth (nodes 10 and 12) at the top.
    const Point3 b = soup.points[8], l = soup.points[10], r = soup.points[12];
    const double half = (r.x - l.x) / 2, depth = l.z - b.z;
    const double expected = 2 * std::atan2(half, depth) * kDeg;
    EXPECT_NEAR(a.angles.facet_facet_segment.min_deg, expected, 1e-9) << "slit-" << k;
  }
}
