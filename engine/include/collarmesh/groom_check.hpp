// collarmesh engine, verify: an independent check of the groomer's output against the five
// items of the seed's Theorem 4.2. check_groomed answers with CGAL's spatial search (a Kd_tree
// over P' and over P, an AABB tree of the input segments: exact nearest points found in growing
// balls), check_groomed_brute_force by brute force (quadratic: for tests and small inputs); the
// two check the same things and give the same verdicts, counts and worst ratios. Neither uses
// the groomer's tetrahedralization for its searches.
//
// Lengths and distances are recomputed from the points; comparisons allow a relative slack of
// 1e-12 for the rounding of recomputed lengths. Collinearity in (iv) is geometric: q is collinear
// to the input segment containing p when q lies on that segment's line within 1e-12 of its length.
#pragma once

#include "collarmesh/groom.hpp"

#include <cstddef>
#include <memory>
#include <string>

namespace collarmesh {

/// One item of Theorem 4.2: whether it holds, and its worst offender.
struct GroomItemVerdict {
  bool holds = true;
  /// measured / allowed for the worst offender (above 1 means the item fails; for (ii) the
  /// worst of lfs1/|s| over its bound); 0 when nothing was measured.
  double worst_ratio = 0;
  std::string worst;       ///< the worst offender: which points / segments, where, the numbers
  std::size_t checked = 0; ///< how many cases were checked
  std::size_t failures = 0;
};

struct GroomVerdict {
  GroomItemVerdict point_location;  ///< (i)
  GroomItemVerdict grading;         ///< (ii), against grading_bounds(p, theta11)
  GroomItemVerdict balance;         ///< (iii)
  GroomItemVerdict isolation;       ///< (iv)
  GroomItemVerdict input_isolation; ///< (v)
  double c0 = 0; ///< measured: max of lfs1(p) / |s| over end subsegments s at input points p
  double c1 = 0; ///< measured: max of lfs1(p) / |s| over subsegments s at points p not in P
  GradingBounds bounds;
  bool all_hold() const {
    return point_location.holds && grading.holds && balance.holds && isolation.holds &&
           input_isolation.holds;
  }
  std::string summary() const;
};

/// lfs1 (seed, Definition 2.3) of x for the input PLC: the radius of the smallest ball centred
/// at x meeting two disjoint input features of dimension <= 1 (points and segments). Brute force.
/// Two features are disjoint when they are two different input points, a point that is not an
/// endpoint of the segment, or two segments with no common endpoint. HUGE_VAL when no such pair.
double lfs1(const Plc& plc, const Point3& x);

/// The same lfs1, with a Kd_tree of the input points and an AABB tree of the input segments:
/// features are gathered in balls of growing radius until two disjoint ones lie in the ball;
/// the value is the brute force's, bit for bit.
class Lfs1Index {
public:
  explicit Lfs1Index(const Plc& plc);
  ~Lfs1Index();
  Lfs1Index(const Lfs1Index&) = delete;
  Lfs1Index& operator=(const Lfs1Index&) = delete;
  /// lfs1(x); `hint` > 0 is a first guess of the radius (any positive value gives the same answer).
  double operator()(const Point3& x, double hint = 0) const;

private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// Checks `g` against Theorem 4.2 (i)-(v); theta11_deg is the PLC's theta*_{1,1} in degrees
/// (for the bound C1 of (ii)). Spatial search: O(n log n) for graded inputs.
GroomVerdict check_groomed(const GroomedPlc& g, const Parameters& p, double theta11_deg = 60);

/// The same check by brute force, O(n^2): for tests of check_groomed.
GroomVerdict check_groomed_brute_force(const GroomedPlc& g, const Parameters& p,
                                       double theta11_deg = 60);

} // namespace collarmesh
