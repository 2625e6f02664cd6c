// Import stage: measurement of the angles of section 2 of the seed on a built PLC.
#pragma once

#include "collarmesh/angles.hpp"
#include "facet_triangulation.hpp"

namespace collarmesh::importers {

/// Measures theta*_{1,1}, theta*_{1,2} and theta*_{2,2} (both cases) at every place they occur;
/// keeps the `k_worst` smallest of each with their elements and coordinates.
AngleReport measure_angles(const Plc& plc, const std::vector<FacetTriangulation>& tri,
                           std::size_t k_worst = 5);

} // namespace collarmesh::importers
