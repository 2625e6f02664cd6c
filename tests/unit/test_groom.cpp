// Tests of the groom stage (Theorem 4.2): each move of the seed's proof played where it must be,
// the checker's five verdicts on corpus-like inputs, grading constants, locality of the work.
#include "collarmesh/groom.hpp"
#include "collarmesh/groom_check.hpp"

#include "plc_support.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

using namespace collarmesh;

namespace {

Plc plc_of(std::vector<Point3> points, std::vector<std::pair<PointId, PointId>> segments) {
  Plc plc;
  plc.points = std::move(points);
  for (auto [a, b] : segments)
    plc.segments.push_back({std::min(a, b), std::max(a, b), -1});
  plc.expects_volume = false;
  return plc;
}

struct Run {
  GroomedPlc g;
  GroomStats st;
  GroomVerdict v;
};

Run run(const Plc& plc, double theta11 = 60, const Parameters& p = {}) {
  Run r;
  r.g = groom(plc, p, &r.st);
  r.v = check_groomed(r.g, p, theta11);
  std::printf("moves 1..5: %llu %llu %llu %llu %llu, points %zu, C0 %.4g C1 %.4g, %.3f s\n",
              (unsigned long long)r.st.moves[1], (unsigned long long)r.st.moves[2],
              (unsigned long long)r.st.moves[3], (unsigned long long)r.st.moves[4],
              (unsigned long long)r.st.moves[5], r.g.dt.size(), r.v.c0, r.v.c1, r.st.seconds);
  EXPECT_TRUE(r.v.all_hold()) << r.v.summary();
  return r;
}

double length(const Plc& plc, std::uint32_t s) {
  const Point3 &a = plc.points[plc.segments[s].a], &b = plc.points[plc.segments[s].b];
  return std::hypot(a.x - b.x, a.y - b.y, a.z - b.z);
}

std::array<std::uint64_t, 6> moves(std::uint64_t m1, std::uint64_t m2, std::uint64_t m3,
                                   std::uint64_t m4, std::uint64_t m5) {
  return {0, m1, m2, m3, m4, m5};
}

} // namespace

TEST(Groom, RefusesInconsistentParameters) {
  Parameters p;
  p.gamma_p = 2.3;
  try {
    groom(plc_of({{0, 0, 0}, {1, 0, 0}}, {{0, 1}}), p);
    FAIL() << "no throw";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("5.53 <= gamma_p^2"), std::string::npos) << e.what();
  }
}

TEST(Groom, NoMoveAfterInitialSplits) {
  // An L of two unit segments: lfs0 = 1 everywhere, d = 1 / 2.4, and nothing is too close.
  const auto r = run(plc_of({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}}, {{0, 1}, {0, 2}}));
  EXPECT_EQ(r.st.moves, moves(0, 0, 0, 0, 0));
  EXPECT_EQ(r.st.initial_splits, 4u);
  EXPECT_EQ(r.g.dt.size(), 7u);
  EXPECT_DOUBLE_EQ(r.g.d[0], 1 / 2.4);
}

TEST(Groom, Move3Alone) {
  // A = 0, B = 4 on the x axis, isolated input point Q = -2.4: d(A) = 1, d(B) = 4 / 2.4, the
  // middle subsegment (1, 2.333) is longer than A's end subsegment: move 3 splits it once; Q is
  // 3.4 from (1,0,0), beyond gamma_e * 4/3 = 2.93, so move 5 does not fire.
  const auto r = run(plc_of({{0, 0, 0}, {4, 0, 0}, {-2.4, 0, 0}}, {{0, 1}}));
  EXPECT_EQ(r.st.moves, moves(0, 0, 1, 0, 0));
}

TEST(Groom, Move1Alone) {
  // A = 0, B = (2, 0, 0); C = (0, 2, 0), D = (0, 1, -2). lfs0(A) = |AC| = 2, d(A) = 2 / 2.4;
  // the Steiner point of CD next to D, D + d(D) (C - D) / |CD| with d(D) = |DA| / 2.4, is
  // (0, 1.4167, -1.1667): 1.835 from A, inside gamma_p d(A) = 2, on no segment of A. Move 1
  // halves d(A) (gamma_p d(A) = 1 < 1.835) and nothing else is close or unbalanced.
  const auto r = run(plc_of({{0, 0, 0}, {2, 0, 0}, {0, 2, 0}, {0, 1, -2}}, {{0, 1}, {2, 3}}));
  EXPECT_EQ(r.st.moves, moves(1, 0, 0, 0, 0));
  EXPECT_DOUBLE_EQ(r.g.d[0], 1 / 2.4);
}

// Moves 2 and 4 need a point between two non-end subsegments: after the initial splits each
// segment has one non-end subsegment, so another move must split it first and these two cannot
// be the only ones played. Each configuration below plays the move under test, with the exact
// counts of the others asserted too (and move 1 once more, with a move 5).
TEST(Groom, Move1WithMove5) {
  // A second segment's first Steiner point comes within gamma_p d(A) of A (with one move 5).
  const auto r =
      run(plc_of({{0, 0, 0}, {2, 0, 0}, {-1.5, -2.5, 0.3}, {-1.5, 0.5, 0.3}}, {{0, 1}, {2, 3}}));
  EXPECT_EQ(r.st.moves, moves(1, 0, 0, 0, 1));
}

TEST(Groom, Move2) {
  const auto r = run(plc_of({{0, 0, 0}, {2, 0, 0}, {2, 0.5, 0}}, {{0, 1}}));
  EXPECT_EQ(r.st.moves, moves(0, 1, 3, 1, 0));
}

TEST(Groom, Move4) {
  const auto r = run(plc_of({{0, 0, 0}, {3, 0, 0}, {-0.5, 1, 0}}, {{0, 1}}));
  EXPECT_EQ(r.st.moves, moves(0, 0, 1, 1, 0));
}

TEST(Groom, Move5Alone) {
  // d(A) = 1.25, d(B) = lfs0(B) / 2.4 with lfs0(B) = |B - Q|; Q is within gamma_e |middle| of
  // the Steiner point next to B, not close enough to anything for another move.
  const auto r = run(plc_of({{0, 0, 0}, {3, 0, 0}, {2.5, 1.75, 0}}, {{0, 1}}));
  EXPECT_EQ(r.st.moves, moves(0, 0, 0, 0, 1));
}

TEST(Groom, UnitCube) {
  const auto a = test::analyze(test::cube_triangles());
  const auto r = run(a.built.plc, 60);
  EXPECT_LE(r.v.c0, 2 * Parameters{}.gamma_p);
  std::printf("cube %s", r.v.summary().c_str());
}

namespace {
SurfaceSoup wedge(double z, double dx = 0) {
  return test::soup_of(
      {{dx, 0, 0}, {dx, 1, 0}, {dx + 1, 0, 0}, {dx + 1, 1, 0}, {dx + 1, 0, z}, {dx + 1, 1, z}},
      {{0, 2, 3, 1}, {0, 4, 5, 1}, {0, 2, 4}, {1, 3, 5}, {2, 3, 5, 4}});
}
} // namespace

TEST(Groom, OneDegreeWedge) {
  const auto a = test::analyze(wedge(std::sin(M_PI / 180)));
  ASSERT_FALSE(a.built.plc.segments.empty());
  const auto r = run(a.built.plc, 1);
  EXPECT_LE(r.v.c0, 2 * Parameters{}.gamma_p);
  std::printf("wedge %s", r.v.summary().c_str());
}

TEST(Groom, SkewSegmentsCloseTogether) {
  const auto r =
      run(plc_of({{-1, 0, 0}, {1, 0, 0}, {0, -1, 1e-3}, {0, 1, 1e-3}}, {{0, 1}, {2, 3}}));
  EXPECT_LE(r.v.c0, 2 * Parameters{}.gamma_p);
  EXPECT_GT(r.g.dt.size(), 20u);
  std::printf("skew %s", r.v.summary().c_str());
}

TEST(Groom, WorkIsLocal) {
  auto row = [](int k) {
    SurfaceSoup all;
    for (int i = 0; i < k; ++i) {
      const auto w = wedge(std::sin(M_PI / 180), 10.0 * i);
      const auto base = std::uint32_t(all.points.size());
      all.points.insert(all.points.end(), w.points.begin(), w.points.end());
      for (auto poly : w.polygons) {
        for (auto& l : poly.loops)
          for (auto& c : l)
            c += base;
        all.polygons.push_back(poly);
      }
    }
    all.file = "(test)";
    all.format = "off";
    const auto a = test::analyze(all);
    GroomStats st;
    const auto g = groom(a.built.plc, {}, &st);
    std::printf("row of %d: %zu points, %llu predicate calls, %.3f s\n", k, g.dt.size(),
                (unsigned long long)st.predicate_calls, st.seconds);
    return st.predicate_calls;
  };
  const double c4 = double(row(4)), c8 = double(row(8));
  EXPECT_LE(c8, 2.3 * c4);
  EXPECT_GE(c8, 1.5 * c4);
}

// The vertex guard ends a groom that would pass its limit, and says where the points went: on
// the 1-degree wedge, a segment whose shortest subsegment is far below its length.
TEST(Groom, VertexGuardStopsAndNamesTheAngle) {
  const auto a = test::analyze(wedge(std::sin(M_PI / 180)));
  GroomControl control;
  control.max_points = 300;
  std::size_t reports = 0;
  control.progress = [&](const GroomProgress&) { ++reports; };
  try {
    groom(a.built.plc, {}, nullptr, control);
    FAIL() << "the guard did not stop the groom";
  } catch (const GroomLimitReached& e) {
    EXPECT_EQ(e.points(), 300u);
    ASSERT_LT(e.segment(), a.built.plc.segments.size());
    EXPECT_LT(e.shortest(), 0.05 * length(a.built.plc, e.segment())) << e.what();
    EXPECT_NE(std::string(e.what()).find("vertex guard"), std::string::npos) << e.what();
  }
  // A guard below the input's own point count stops the initial splits, where no segment is
  // split yet (hand.off with --max-points 1000 once threw "no vertex" instead).
  control.max_points = a.built.plc.points.size();
  try {
    groom(a.built.plc, {}, nullptr, control);
    FAIL() << "the guard did not stop the groom";
  } catch (const GroomLimitReached& e) {
    EXPECT_EQ(e.points(), a.built.plc.points.size());
    EXPECT_NE(std::string(e.what()).find("vertex guard"), std::string::npos) << e.what();
  }
  // The whole groom needs about 1200 points: a guard above that does not fire.
  control.max_points = 5000;
  GroomStats st;
  const auto g = groom(a.built.plc, {}, &st, control);
  EXPECT_LT(g.dt.size(), 5000u);
  EXPECT_TRUE(check_groomed(g, {}, 1).all_hold());
}
