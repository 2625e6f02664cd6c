// Groom stage: the constraints of the seed on the parameters, and the grading constants.
#include "collarmesh/parameters.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

namespace collarmesh {

namespace {
constexpr double kRad = M_PI / 180;
// The non-strict inequalities are met with equality by the defaults (2 gamma_n sin 30 = beta):
// sin's rounding must not turn that into a violation.
bool at_least(double a, double b) {
  return a >= b - 1e-12 * std::fabs(b);
}
} // namespace

std::vector<ParameterViolation> check_parameters(const Parameters& p) {
  std::vector<ParameterViolation> v;
  auto need = [&](bool ok, const char* inequality, std::string values) {
    if (!ok) v.push_back({inequality, std::move(values)});
  };
  need(p.beta > 2, "beta > 2 (Theorem 4.2)", fmt::format("beta = {:g}", p.beta));
  need(p.gamma_p > 0 && p.gamma_e > 0 && p.gamma_n > 0,
       "gamma_p, gamma_e, gamma_n > 0 (Theorem 4.2)",
       fmt::format("gamma_p = {:g}, gamma_e = {:g}, gamma_n = {:g}", p.gamma_p, p.gamma_e,
                   p.gamma_n));
  const double gp2 = p.gamma_p * p.gamma_p, ge2 = p.gamma_e * p.gamma_e;
  need(at_least(gp2, 5.53), "5.53 <= gamma_p^2 (Theorem 4.2)",
       fmt::format("gamma_p^2 = {:.4g} < 5.53", gp2));
  need(gp2 < ge2 + 1, "gamma_p^2 < gamma_e^2 + 1 (Theorem 4.2)",
       fmt::format("gamma_p^2 = {:.4g} >= gamma_e^2 + 1 = {:.4g}", gp2, ge2 + 1));
  need(p.phi_deg > 0 && p.phi_deg < 90, "0 < phi < 90 degrees",
       fmt::format("phi = {:g} degrees", p.phi_deg));
  const double s = std::sin(p.phi_deg * kRad);
  need(at_least(2 * p.gamma_e * s, 1), "2 gamma_e sin(phi) >= 1 (Lemma 4.3)",
       fmt::format("2 gamma_e sin(phi) = {:.4g} < 1", 2 * p.gamma_e * s));
  need(at_least(2 * p.gamma_n * s, p.beta), "2 gamma_n sin(phi) >= beta (Lemma 4.3)",
       fmt::format("2 gamma_n sin(phi) = {:.4g} < beta = {:g}", 2 * p.gamma_n * s, p.beta));
  need(p.alpha_deg > 0 && p.alpha_deg < 90, "0 < alpha < 90 degrees (Definition 4.4)",
       fmt::format("alpha = {:g} degrees", p.alpha_deg));
  if (p.beta > 2) {
    const double least = std::acos(1 / p.beta) / kRad;
    need(at_least(p.alpha_deg, least), "alpha >= arccos(1 / beta) (Claim 4.6)",
         fmt::format("alpha = {:g} < arccos(1 / {:g}) = {:.4f} degrees", p.alpha_deg, p.beta,
                     least));
  }
  need(p.mu > 0, "mu > 0", fmt::format("mu = {:g}", p.mu));
  return v;
}

std::string mu_warning(const Parameters& p) {
  if (p.mu > 2) return {};
  return fmt::format("mu = {:g} is at most 2: the refinement's termination is not guaranteed "
                     "(the vertex guard stops a run that runs away)",
                     p.mu);
}

GradingBounds grading_bounds(const Parameters& p, double theta11_deg) {
  GradingBounds g;
  g.c0 = 2 * p.gamma_p;
  const double theta = std::min(theta11_deg, 60.0) * kRad;
  g.c1 = std::max(2 * p.beta / (p.beta - 2),
                  2 + 2 * std::max(p.gamma_n, p.gamma_e) * (1 + g.c0) / std::sin(theta));
  return g;
}

} // namespace collarmesh
