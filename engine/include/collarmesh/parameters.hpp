// collarmesh public types: the parameters of the groomer, the collar and the refinement, and
// the constraints the seed puts on them (Theorem 4.2, Lemma 4.3, Claim 4.6; DESIGN.md,
// "Parameters").
#pragma once

#include <string>
#include <vector>

namespace collarmesh {

struct Parameters {
  double beta = 3;       ///< balance of adjacent non-end subsegments (Theorem 4.2 iii)
  double gamma_p = 2.4;  ///< isolation of input points (v)
  double gamma_e = 2.2;  ///< isolation of points between an end and a non-end subsegment (iv)
  double gamma_n = 3;    ///< isolation of points between non-end subsegments (iv)
  double phi_deg = 30;   ///< lens angle (Lemma 4.3, Definition 4.9)
  double alpha_deg = 75; ///< cap angle (Definition 4.4, Claim 4.6)
  double mu = 2;         ///< radius-edge bound of the refinement
};

/// One constraint of the seed the parameters break: which inequality, and its two sides.
struct ParameterViolation {
  std::string inequality; ///< e.g. "5.53 <= gamma_p^2 < gamma_e^2 + 1 (Theorem 4.2)"
  std::string values;     ///< e.g. "gamma_p^2 = 5.29 < 5.53"
};

/// The seed's constraints that `p` breaks; empty when the set is consistent. mu at or below 2
/// is not a violation (termination is then not guaranteed: see mu_warning).
std::vector<ParameterViolation> check_parameters(const Parameters& p);

/// A warning for mu <= 2, empty otherwise.
std::string mu_warning(const Parameters& p);

/// The grading constants of Theorem 4.2: C0 = 2 gamma_p and
/// C1 = max(2 beta / (beta - 2), 2 + 2 max(gamma_n, gamma_e) (1 + C0) / sin theta*_{1,1}),
/// with theta*_{1,1} capped at 60 degrees as in the seed.
struct GradingBounds {
  double c0 = 0, c1 = 0;
};
GradingBounds grading_bounds(const Parameters& p, double theta11_deg);

} // namespace collarmesh
