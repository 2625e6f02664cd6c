// collarmesh engine, verify (`engine/verify`): the judge of a tetrahedral mesh against its
// input PLC, ours or another mesher's (DESIGN.md step 7; issue 4, item 4).
//
// (a) Delaunay: every tetrahedron's circumsphere is empty of all mesh vertices. Candidates come
//     from a Kd_tree around the circumcenter, which CGAL's lazy exact kernel encloses in an
//     interval box, so the search radius is an upper bound; each candidate is then decided by
//     the exact in-sphere predicate (Epick's side_of_bounded_sphere). Cospherical vertices are
//     allowed (on the sphere is not inside). Flat tetrahedra (exactly coplanar corners) are
//     counted apart and fail the verdict.
// (b) Conformity: the mesh faces lying on each input facet cover its area, and the mesh edges
//     lying on each input segment cover its length, to a relative error of at most
//     `max_relative_error`. A face lies on a facet when its corners are within the facet's
//     thickness of its plane (a facet is planar within the importer's coplanar tolerance: twice
//     its corners' largest distance from the plane, or `on_tolerance` if larger); it counts with
//     the area of its part inside the facet, measured in the facet's plane, and not when every
//     tetrahedron on it lies within that thickness too (a layer of slivers between two
//     triangulations of a facet that is not exactly planar counts once, at its domain side).
//     A flat layer between two regions has faces toward both: the facet then passes when each
//     side where the domain meets it is covered once (its faces with a tetrahedron that is not
//     flat on that side), the other side once or not at all.
// (c) Quality: radius-edge ratio (circumradius over shortest edge) histogram, count and fraction
//     above mu, dihedral angle range, the worst tetrahedron; and how many tetrahedra above mu
//     lie in the collar region (collar_region.hpp: its circumcentre near a sharp segment or
//     point, at the scale of the mesh's own edges on that segment), with the first that does not.
// (d) Grading: at each vertex the distance to its nearest mesh vertex over lfs (the local
//     feature size of the PLC, by brute force over its points, segments and facets), when
//     vertices times features stays under `lfs_brute_force_limit`.
#pragma once

#include "collarmesh/collar_region.hpp"
#include "collarmesh/plc.hpp"
#include "collarmesh/tet_mesh.hpp"

#include <array>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

namespace collarmesh {

struct MeshCheckOptions {
  double mu = 2; ///< the radius-edge bound the quality report counts against
  /// Distance, times the PLC's bounding box diagonal, within which a mesh vertex lies on a
  /// facet's plane or a segment. Small: a sliver hugging a facet has faces a few 1e-10 of the
  /// diagonal off its plane (step.off), which a looser tolerance would count as covering it
  /// twice; points constructed on a facet are within a few roundings of it.
  double on_tolerance = 1e-12;
  double max_relative_error = 1e-9;   ///< of covered area or length, per facet and segment
  double lfs_brute_force_limit = 2e8; ///< vertices x features above which (d) is skipped
  double sliver_deg = 5;              ///< (c) counts tetrahedra with a dihedral angle below this
  /// Called as each check starts and every few ten thousand elements within it, with the
  /// check's name ("Delaunay", "conformity", "quality", "grading"), elements done and elements
  /// in all (0 when the check has no count); may be empty.
  std::function<void(const char* check, std::size_t done, std::size_t total)> progress;
};

struct DelaunayVerdict {
  bool holds = true;
  std::size_t tets = 0;
  std::size_t not_delaunay = 0; ///< tetrahedra with a vertex strictly inside their circumsphere
  std::size_t flat = 0;         ///< tetrahedra with exactly coplanar corners
  double fraction_not_delaunay = 0;
  std::string worst; ///< the first offender: which tetrahedron, which vertex, where
};

struct ConformityVerdict {
  bool holds = true;
  std::size_t facets = 0, facets_failing = 0;
  /// Facets outside the meshed volume (no mesh face on them, no tetrahedron holding a point of
  /// them: a wall between a volume hole and the outside); they do not fail.
  std::size_t facets_outside = 0;
  std::size_t segments = 0, segments_failing = 0;
  std::size_t segments_outside = 0; ///< likewise: no mesh edge on them, in no tetrahedron
  double worst_facet_error = 0;     ///< |covered - area| / area, largest over facets
  double worst_segment_error = 0;   ///< |covered - length| / length, largest over segments
  std::string worst_facet, worst_segment;
  /// The first failing facets and segments (at most 20 each), as worst_facet says one.
  std::vector<std::string> failing_facets, failing_segments;
};

struct QualityReport {
  /// Radius-edge ratio bins: [0, 1), [1, 1.5), [1.5, 2), [2, 3), [3, 5), [5, 10), [10, inf).
  static constexpr std::array<double, 7> bin_lows{0, 1, 1.5, 2, 3, 5, 10};
  std::array<std::size_t, 7> histogram{};
  double mu = 2; ///< the bound counted against
  std::size_t above_mu = 0;
  double fraction_above_mu = 0;
  double max_ratio = 0;
  double min_dihedral_deg = 180, max_dihedral_deg = 0;
  double sliver_deg = 5;
  /// Tetrahedra with a dihedral angle below sliver_deg (a radius-edge bound does not see them);
  /// of those, how many have their centroid in the collar region.
  std::size_t slivers = 0, slivers_in_collar = 0;
  std::string worst; ///< the tetrahedron of largest radius-edge ratio
  bool collar_known = false;
  std::size_t above_mu_in_collar = 0; ///< of above_mu, those in the region (CollarTetrahedra)
  std::string first_outside_collar;   ///< the first tetrahedron above mu outside it
  SmallAngles sharp;                  ///< the sharp segments and points the region is built on
};

struct GradingReport {
  bool computed = false;
  std::string why_not;                                   ///< when not computed
  double min_ratio = 0, median_ratio = 0, max_ratio = 0; ///< nearest neighbour distance / lfs
  std::string smallest;                                  ///< the vertex of smallest ratio
};

struct MeshVerdict {
  DelaunayVerdict delaunay;
  ConformityVerdict conformity;
  QualityReport quality;
  GradingReport grading;
  double seconds = 0;
  /// (a) and (b): what `collarmesh verify` exits 0 on. Quality is reported, not judged.
  bool holds() const { return delaunay.holds && conformity.holds; }
  std::string summary() const;
};

/// Checks `mesh` against `plc`. `facet_triangles[f]` triangulates facet f on PLC points (the
/// importer's facet triangulation): its area and the inside test of (b) come from it.
MeshVerdict check_mesh(const Plc& plc,
                       const std::vector<std::vector<std::array<PointId, 3>>>& facet_triangles,
                       const TetMesh& mesh, const MeshCheckOptions& options = {});

} // namespace collarmesh
