// Tests of the groom stage's parameters: the defaults of DESIGN.md are consistent, and each
// inequality of the seed, broken alone, is named.
#include "collarmesh/parameters.hpp"

#include <gtest/gtest.h>

#include <cmath>

using namespace collarmesh;

namespace {
std::string only_violation(const Parameters& p) {
  const auto v = check_parameters(p);
  EXPECT_EQ(v.size(), 1u);
  return v.empty() ? "" : v[0].inequality;
}
} // namespace

TEST(GroomParameters, DefaultsAreConsistent) {
  EXPECT_TRUE(check_parameters(Parameters{}).empty());
  EXPECT_TRUE(mu_warning(Parameters{}).size() > 0); // mu = 2 is accepted with a warning
}

TEST(GroomParameters, EachInequalityIsNamed) {
  Parameters p;
  p.beta = 2;
  // beta = 2 breaks beta > 2 (Claim 4.6's bound is then not checked: arccos(1/2) = 60 < 75).
  EXPECT_NE(only_violation(p).find("beta > 2"), std::string::npos);

  p = {};
  p.gamma_p = 2.3; // 5.29 < 5.53
  EXPECT_NE(only_violation(p).find("5.53 <= gamma_p^2"), std::string::npos);

  p = {};
  p.gamma_e = 2.0; // 5.76 >= 5; and 2 * 2 * 0.5 = 2 >= 1 still holds
  EXPECT_NE(only_violation(p).find("gamma_p^2 < gamma_e^2 + 1"), std::string::npos);

  p = {};
  p.gamma_n = 2.9; // 2 * 2.9 * 0.5 = 2.9 < 3
  EXPECT_NE(only_violation(p).find("2 gamma_n sin(phi) >= beta"), std::string::npos);

  p = {};
  p.alpha_deg = 70; // arccos(1/3) = 70.53
  EXPECT_NE(only_violation(p).find("alpha >= arccos(1 / beta)"), std::string::npos);

  p = {};
  p.phi_deg = 10; // 2 * 2.2 * sin 10 = 0.76 < 1 and 2 * 3 * sin 10 = 1.04 < 3
  const auto v = check_parameters(p);
  ASSERT_EQ(v.size(), 2u);
  EXPECT_NE(v[0].inequality.find("2 gamma_e sin(phi) >= 1"), std::string::npos);
  EXPECT_NE(v[1].inequality.find("2 gamma_n sin(phi) >= beta"), std::string::npos);
}

TEST(GroomParameters, MuAboveTwoHasNoWarning) {
  Parameters p;
  p.mu = 2.1;
  EXPECT_TRUE(mu_warning(p).empty());
}

TEST(GroomParameters, GradingBounds) {
  const auto g = grading_bounds(Parameters{}, 90); // theta capped at 60 degrees
  EXPECT_DOUBLE_EQ(g.c0, 4.8);
  EXPECT_NEAR(g.c1, 2 + 2 * 3 * 5.8 / std::sin(M_PI / 3), 1e-12);
  EXPECT_GT(grading_bounds(Parameters{}, 1).c1, g.c1);
}
