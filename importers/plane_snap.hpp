// Import stage, shared by the CAD reader and the PLC build (DESIGN.md steps 1 and 2): puts the
// points of planar facets onto their planes. Data written with a tolerance (a B-rep's vertices
// and edges, coordinates rounded to 32-bit floats) is planar only within it; the mesher needs
// its facets flat to rounding, or its Delaunay tetrahedralization fills them with slivers.
#pragma once

#include "collarmesh/geometry.hpp"

#include <cstddef>
#include <vector>

namespace collarmesh::importers {

/// The plane n . x = c, n of unit length.
struct PlaneEquation {
  Point3 n;
  double c = 0;
};

struct SnapResult {
  std::size_t moved = 0;   ///< points put onto their planes
  double largest = 0;      ///< the longest move
  std::size_t refused = 0; ///< points whose move would exceed their tolerance, take them off a
                           ///< plane left out, or put them where another point is: left where
                           ///< they are
};

/// Moves each point p to the nearest point of all the planes in planes_of[p] (their
/// intersection; of at most three independent planes, a plane nearly parallel to the chosen ones
/// or to their line is left out), if that is within tolerance[p], leaves no plane of the list
/// farther from it than before and puts it on no other point it was apart from. Points with no
/// plane stay.
SnapResult snap_to_planes(std::vector<Point3>& points,
                          const std::vector<std::vector<PlaneEquation>>& planes_of,
                          const std::vector<double>& tolerance);

} // namespace collarmesh::importers
