// collarmesh public types: the angle report of a PLC (seed, section 2).
//
// theta*_{1,1}: between two segments at a shared point; theta*_{1,2}: between a segment and a
// facet at a shared point; theta*_{2,2}: between two facets, measured in the plane normal to a
// segment they share, or, for facets that share only a point z, as the least angle at z between
// a direction into one and a direction into the other. The groomer and the collar depend on
// them; the mesh's poor tetrahedra are expected only near the small ones.
#pragma once

#include "collarmesh/geometry.hpp"

#include <array>
#include <cmath>
#include <string>
#include <vector>

namespace collarmesh {

struct AnglePlace {
  double degrees = 0;
  Point3 where;     ///< the shared point, or the midpoint of the shared segment
  std::string what; ///< which elements, with their sources
};

struct AngleStat {
  std::size_t count = 0;                   ///< pairs measured
  double min_deg = NAN;                    ///< NaN when no pair exists
  std::array<std::size_t, 18> histogram{}; ///< 10-degree bins from 0 to 180
  std::vector<AnglePlace> worst;           ///< the smallest, ascending
};

struct AngleReport {
  AngleStat segment_segment;     ///< theta*_{1,1}
  AngleStat segment_facet;       ///< theta*_{1,2}
  AngleStat facet_facet;         ///< theta*_{2,2}, both cases together
  AngleStat facet_facet_segment; ///< facets sharing a segment (dihedral angle)
  AngleStat facet_facet_point;   ///< facets sharing only a point
  /// theta* = min of the three, capped at 60 degrees as the seed's bounds are (theta* <= pi/3).
  double theta_star_deg() const;
};

} // namespace collarmesh
