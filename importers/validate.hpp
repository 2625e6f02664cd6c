// Import stage: validation of Definition 2.1 of the seed. Each failure is an Issue that names the
// elements (with their sources) and where they are; nothing is repaired.
#pragma once

#include "facet_triangulation.hpp"
#include "plc_builder.hpp"

#include <vector>

namespace collarmesh::importers {

struct ValidationOptions {
  double planarity_tolerance_abs = 0; ///< distance from a facet's plane allowed to its corners
  std::size_t max_reported_per_check = 20;
};

struct ValidationSummary {
  std::size_t non_planar = 0, intersections = 0, degenerate = 0, open_edges = 0, duplicates = 0;
  double max_planarity_deviation = 0; ///< over all facets
};

/// Checks planarity, degenerate and duplicate facets, intersections between features other than
/// in shared boundaries (triangles, loose segments and isolated points, exact predicates), and,
/// when `plc.expects_volume`, edges that bound only one facet. Appends to `issues` (at most
/// max_reported_per_check of each kind, then one line with the count).
ValidationSummary validate_plc(const Plc& plc, const std::vector<FacetTriangulation>& tri,
                               const ValidationOptions& options, std::vector<Issue>& issues);

} // namespace collarmesh::importers
