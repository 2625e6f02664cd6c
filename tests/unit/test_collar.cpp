// Tests of the collar stage (seed 4.2-4.3): cap points at alpha, Claim 4.6's obtuse meeting of
// join and cap arcs over a sweep of segment ratios, gate arcs between a cap point and the circle
// d(p), point arcs below 2 pi / 3, and closed collar curves on whole PLCs.
#include "collarmesh/collar.hpp"
#include "collarmesh/groom.hpp"

#include "../../engine/collar/arcs.hpp"
#include "plc_support.hpp"
#include "readers.hpp"
#include "test_support.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <random>

using namespace collarmesh;
using namespace collarmesh::collar_detail;

namespace {

constexpr double kAlpha = 75 * M_PI / 180;

double angle_at(const Point3& vertex, const Point3& a, const Point3& b) {
  return std::acos(dot(unit(sub(a, vertex)), unit(sub(b, vertex))));
}

// An arc through the given end points of `circle`, in the plane z = 0, the way passing `via`.
CollarArc arc(const Circle& circle, const Point3& from, const Point3& to, const Point3& via) {
  CollarArc a;
  a.center = circle.center;
  a.radius = circle.radius;
  a.e1 = unit(sub(from, circle.center));
  a.e2 = unit(cross({0, 0, 1}, a.e1));
  auto ang = [&](const Point3& x) {
    double t = std::atan2(dot(sub(x, a.center), a.e2), dot(sub(x, a.center), a.e1));
    return t < 0 ? t + 2 * M_PI : t;
  };
  if (ang(via) > ang(to)) a.e2 = mul(-1, a.e2);
  a.sweep = ang(to);
  return a;
}

// The minor arc of `circle` between two of its points (a join arc: both points on one side).
CollarArc minor_arc(const Circle& circle, const Point3& from, const Point3& to) {
  return arc(circle, from, to,
             add(circle.center, mul(circle.radius, unit(sub(mid(from, to), circle.center)))));
}

std::vector<std::vector<std::array<PointId, 3>>> triangles_of(const test::Analyzed& a) {
  std::vector<std::vector<std::array<PointId, 3>>> t;
  for (const auto& f : a.tri)
    t.push_back(f.triangles);
  return t;
}

CollaredPlc collar_of(const SurfaceSoup& soup) {
  const auto a = test::analyze(soup);
  EXPECT_TRUE(a.issues().empty());
  return collar(groom(a.built.plc, {}), triangles_of(a), {});
}

// Every collar point ends exactly two arcs of its facet, and every arc's ends are the points it
// names: the arcs of each facet form closed curves.
void expect_closed_curves(const CollaredPlc& c) {
  std::map<std::uint32_t, int> ends;
  const double scale = 1e-9;
  for (const auto& a : c.arcs) {
    ++ends[a.from];
    ++ends[a.to];
    const Point3 s = a.at(0), e = a.at(a.sweep);
    EXPECT_LT(norm(sub(s, c.points[a.from])), scale * (1 + a.radius)) << to_string(a.kind);
    EXPECT_LT(norm(sub(e, c.points[a.to])), scale * (1 + a.radius)) << to_string(a.kind);
    EXPECT_GT(a.sweep, 0) << to_string(a.kind);
    EXPECT_LE(a.sweep, M_PI) << to_string(a.kind);
    if (a.kind == ArcKind::point) {
      EXPECT_LE(a.sweep, 2 * M_PI / 3 + 1e-12);
    }
    EXPECT_EQ(c.point_facet[a.from], a.facet);
    EXPECT_EQ(c.point_facet[a.to], a.facet);
  }
  for (std::uint32_t p = 0; p < c.points.size(); ++p)
    EXPECT_EQ(ends[p], 2) << "collar point " << p << " of facet " << c.point_facet[p];
}

} // namespace

TEST(Collar, CapPointsSubtendAlphaAtTheMidpoint) {
  const Point3 x0{0, 0, 0}, x1{2, 0, 0}, u{0, 1, 0};
  const auto cp = cap_points(x0, x1, u, kAlpha);
  const Point3 m{1, 0, 0};
  EXPECT_NEAR(angle_at(m, cp[0], x0), kAlpha, 1e-14);
  EXPECT_NEAR(angle_at(m, cp[1], x1), kAlpha, 1e-14);
  EXPECT_NEAR(norm(sub(cp[0], m)), 1, 1e-15); // on the diametral circle
  EXPECT_GT(cp[0].y, 0);                      // on the side u
}

// Claim 4.6: with alpha >= arccos(1/beta), the join arc of (p, q), (q, s) meets the cap arcs of
// both at an obtuse angle, for every ratio 1 <= |pq| / |qs| <= beta (and its mirror).
TEST(Collar, JoinMeetsCapsObtuselyForRatiosUpToBeta) {
  const double beta = Parameters{}.beta;
  ASSERT_GE(kAlpha, std::acos(1 / beta));
  const Point3 u{0, 1, 0};
  double least = M_PI;
  for (int k = 0; k <= 400; ++k) {
    const double ratio = std::pow(beta, k / 200.0 - 1); // 1/beta .. beta
    const Point3 p{-ratio, 0, 0}, q{0, 0, 0}, s{1, 0, 0};
    const auto c1 = cap_points(p, q, u, kAlpha), c2 = cap_points(q, s, u, kAlpha);
    const Circle j = join_circle(p, q, s, kAlpha);
    // The join sphere passes through both cap points next to q (the cosine rule).
    EXPECT_NEAR(norm(sub(c1[1], j.center)), j.radius, 1e-14 * (1 + ratio));
    EXPECT_NEAR(norm(sub(c2[0], j.center)), j.radius, 1e-14 * (1 + ratio));
    const CollarArc a1 =
        arc({mid(p, q), ratio / 2}, c1[0], c1[1], add(mid(p, q), mul(ratio / 2, u)));
    const CollarArc a2 = arc({mid(q, s), 0.5}, c2[0], c2[1], add(mid(q, s), mul(0.5, u)));
    const CollarArc jn = minor_arc(j, c1[1], c2[0]);
    const double at1 = meeting_angle(a1, false, jn, true), at2 = meeting_angle(jn, false, a2, true);
    EXPECT_GE(at1, M_PI / 2) << "ratio " << ratio;
    EXPECT_GE(at2, M_PI / 2) << "ratio " << ratio;
    least = std::min({least, at1, at2});
  }
  std::printf("least meeting angle over ratios 1/beta..beta: %.4f deg\n", least * 180 / M_PI);
  // Below the claim's threshold the extreme ratio meets acutely.
  for (double deg : {70.0, 60.0, 45.0}) {
    const double low = deg * M_PI / 180;
    double worst = M_PI;
    for (double ratio : {beta, 1 / beta}) {
      const Point3 p{-ratio, 0, 0}, q{0, 0, 0}, s{1, 0, 0};
      const auto c1 = cap_points(p, q, u, low), c2 = cap_points(q, s, u, low);
      const CollarArc a1 =
          arc({mid(p, q), ratio / 2}, c1[0], c1[1], add(mid(p, q), mul(ratio / 2, u)));
      const CollarArc a2 = arc({mid(q, s), 0.5}, c2[0], c2[1], add(mid(q, s), mul(0.5, u)));
      const CollarArc jn = minor_arc(join_circle(p, q, s, low), c1[1], c2[0]);
      worst =
          std::min({worst, meeting_angle(a1, false, jn, true), meeting_angle(jn, false, a2, true)});
    }
    std::printf("alpha %.0f deg, ratio beta: least meeting angle %.4f deg\n", deg,
                worst * 180 / M_PI);
    EXPECT_LT(worst, M_PI / 2) << "alpha " << deg;
  }
}

TEST(Collar, GateRunsFromTheCapPointToTheCircleOfD) {
  const Point3 a{0, 0, 0}, q{1, 0, 0}, s{1.6, 0, 0}, u{0, 1, 0};
  const Circle g = gate_circle(q, s, kAlpha);
  const auto cp = cap_points(q, s, u, kAlpha);
  EXPECT_NEAR(norm(sub(cp[0], q)), g.radius, 1e-15); // the gate sphere meets (q, s) in its cap
  const Point3 end = gate_end(a, 1.0, q, g.radius, u);
  EXPECT_NEAR(norm(sub(end, a)), 1.0, 1e-15);
  EXPECT_NEAR(norm(sub(end, q)), g.radius, 1e-15);
  EXPECT_GT(end.y, 0);
}

TEST(Collar, CubeCurvesAreClosed) {
  const auto c = collar_of(test::cube_triangles());
  expect_closed_curves(c);
  std::map<ArcKind, int> kinds;
  for (const auto& a : c.arcs)
    ++kinds[a.kind];
  // Each of the 6 facets: 4 sides with 2 gates each, and one point arc at each of its corners.
  EXPECT_EQ(kinds[ArcKind::gate], 6 * 4 * 2);
  EXPECT_EQ(kinds[ArcKind::point], 6 * 4);
  EXPECT_GT(kinds[ArcKind::cap], 0);
  // The collar points are vertices of the tetrahedralization, as collar points of their facet.
  for (std::size_t i = 0; i < c.points.size(); ++i) {
    const auto& in = c.groomed.dt.info(c.point_vertex[i]);
    EXPECT_EQ(in.kind, delaunay::VertexKind::collar_point);
    EXPECT_EQ(std::uint32_t(in.feature), c.point_facet[i]);
  }
  EXPECT_TRUE(c.groomed.dt.is_valid());
}

// The vertex guard: a collar that would pass it inserts nothing and says how many it needed.
TEST(Collar, VertexGuardStopsBeforeInserting) {
  const auto a = test::analyze(test::cube_triangles());
  const auto whole = collar(groom(a.built.plc, {}), triangles_of(a), {});
  const std::size_t needed = whole.groomed.dt.size();
  EXPECT_EQ(collar(groom(a.built.plc, {}), triangles_of(a), {}, needed).groomed.dt.size(), needed);
  try {
    collar(groom(a.built.plc, {}), triangles_of(a), {}, needed - 1);
    FAIL() << "the guard did not stop the collar";
  } catch (const CollarLimitReached& e) {
    EXPECT_EQ(e.points(), needed);
    EXPECT_NE(std::string(e.what()).find("vertex guard"), std::string::npos) << e.what();
  }
}

TEST(Collar, OneDegreeWedgeCurvesAreClosed) {
  const double z = std::sin(M_PI / 180);
  const auto c =
      collar_of(test::soup_of({{0, 0, 0}, {0, 1, 0}, {1, 0, 0}, {1, 1, 0}, {1, 0, z}, {1, 1, z}},
                              {{0, 2, 3, 1}, {0, 4, 5, 1}, {0, 2, 4}, {1, 3, 5}, {2, 3, 5, 4}}));
  expect_closed_curves(c);
  // Join and cap arcs meet obtusely everywhere on the groomed wedge (Claim 4.6, with the balance
  // the groomer guarantees).
  std::map<std::uint32_t, std::vector<std::pair<std::size_t, bool>>> at;
  for (std::size_t i = 0; i < c.arcs.size(); ++i) {
    at[c.arcs[i].from].push_back({i, true});
    at[c.arcs[i].to].push_back({i, false});
  }
  std::size_t checked = 0;
  for (const auto& [p, list] : at) {
    ASSERT_EQ(list.size(), 2u);
    const auto& a = c.arcs[list[0].first];
    const auto& b = c.arcs[list[1].first];
    if (!((a.kind == ArcKind::join) ^ (b.kind == ArcKind::join))) continue;
    if (a.kind != ArcKind::cap && b.kind != ArcKind::cap) continue;
    EXPECT_GE(meeting_angle(a, list[0].second, b, list[1].second), M_PI / 2);
    ++checked;
  }
  EXPECT_GT(checked, 0u);
}

// A reflex corner: the L prism's bottom and top facets have a 270-degree corner at (1, 1),
// where the point arc's middle direction runs along an edge of the facet's triangulation.
TEST(Collar, ReflexCornerCurvesAreClosed) {
  expect_closed_curves(collar_of(test::l_prism()));
}

// TetGen's example.poly has facets whose corners a point arc's middle direction leaves along an
// edge of the facet's triangulation: those directions are inside the facet (one arc was
// missing there before, and four on occ23010.step).
TEST(Collar, ExamplePolyCurvesAreClosed) {
  COLLARMESH_CORPUS_OR_SKIP(path, "tetgen/example.poly");
  expect_closed_curves(collar_of(importers::read_any(path)));
}

// The pieces split the collar without overlap, and the collar is a band along the boundary:
// random points of each cube facet lie in at most one piece (up to shared edges), points next
// to an edge's middle lie in the collar, the facet's centre does not.
TEST(Collar, PiecesTileABandAlongTheBoundary) {
  const auto c = collar_of(test::cube_triangles());
  const Plc& plc = c.groomed.plc;
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(0, 1);
  std::size_t in = 0, total = 0;
  for (std::uint32_t f = 0; f < plc.facets.size(); ++f) {
    // The facet is a unit square: corners from its outer polygon.
    const auto& poly = plc.facets[f].polygons[0];
    ASSERT_EQ(poly.size(), 4u);
    const Point3 o = plc.points[poly[0]];
    const Point3 a = sub(plc.points[poly[1]], o), b = sub(plc.points[poly[3]], o);
    auto at = [&](double s, double t) { return add(o, add(mul(s, a), mul(t, b))); };
    for (int k = 0; k < 4000; ++k) {
      const Point3 x = at(u(rng), u(rng));
      int pieces = 0;
      for (const auto& arc : c.arcs)
        pieces += arc.facet == f && in_collar_piece(arc, plc.facets[f].normal, x);
      EXPECT_LE(pieces, 1) << "facet " << f << " at " << x.x << " " << x.y << " " << x.z;
      in += pieces > 0;
      ++total;
    }
    EXPECT_FALSE(in_collar(c, f, at(0.5, 0.5)));
    EXPECT_TRUE(in_collar(c, f, at(0.5, 0.01)));
    EXPECT_TRUE(in_collar(c, f, at(0.01, 0.5)));
  }
  // The band's share of each unit square, measured.
  std::printf("collar: %.3f of the cube's facets\n", double(in) / double(total));
  EXPECT_GT(in, total / 20);
  EXPECT_LT(in, total * 3 / 4);
}
