// collarmesh engine, delaunay stage (`engine/delaunay`), used by refine and verify: circumcentres
// and radius-edge ratios of tetrahedra that stay right where doubles do not.
//
// The double-precision solution (geometry.hpp) is wrong by far more than rounding for a nearly
// flat tetrahedron: four nearly cocircular points across a thin wedge (wedge-5.smesh) had their
// circumcentre put 2 units away on the wrong side, where the exact one is 0.03 away inside
// the domain; the refiner then split facets the tetrahedron's circumsphere never reached. Both
// the refinement and `collarmesh verify` read circumcentres from here, so that what one
// refines or leaves is what the other judges.
#pragma once

#include "collarmesh/geometry.hpp"

namespace collarmesh {

/// The circumcentre of tetrahedron abcd by CGAL's Robust_filtered_construct_circumcenter_3:
/// the double solution where the exact in-sphere predicate confirms it lies strictly inside the
/// circumsphere, else the exact construction (rounded to doubles). Not finite when abcd is
/// exactly flat. Any orientation.
Point3 robust_circumcentre(const Point3& a, const Point3& b, const Point3& c, const Point3& d);

/// Circumradius (from robust_circumcentre) over shortest edge; HUGE_VAL for an exactly flat
/// tetrahedron or one with a repeated corner.
double robust_radius_edge_ratio(const Point3& a, const Point3& b, const Point3& c, const Point3& d);

} // namespace collarmesh
