// collarmesh engine, refine stage (`engine/refine`, DESIGN.md step 5): Delaunay refinement of the
// collared PLC into a conforming Delaunay mesh whose tetrahedra have radius-edge ratio at most mu
// outside the collar region (collar_region.hpp). engine/refine/README.md states each rule and
// why it keeps termination.
//
// Three phases on the live tetrahedralization of the collared P':
// 1. conformity: every subsegment (consecutive vertices of an input segment) must be a Delaunay
//    edge, and every subfacet (a triangle of the 2D Delaunay triangulation of a facet's vertices,
//    inside the facet) a Delaunay face or covered by Delaunay faces on the facet. A missing
//    subsegment is split at its parametric midpoint; a missing subfacet at its circumcentre,
//    unless that encroaches a subsegment (split it) or an arc (split the arc at its middle).
// 2. quality: the domain's tetrahedra (engine/domain) with radius-edge ratio above mu, or larger
//    than the size bounds, worst first: the circumcentre is inserted unless it lies in the collar
//    region (the adaptive rule: the tetrahedron is left and counted), or unless it encroaches a
//    subsegment, an arc or a subfacet, or would remove a subfacet (that element is split
//    instead, and the tetrahedron tried again). Conformity is restored after every insertion
//    before the next tetrahedron is tried.
// 3. slivers: tetrahedra with a dihedral angle below RefineOptions::min_dihedral_deg, by the
//    centre of their largest face's circumcircle under the rules of 2, a bounded number of tries.
// A subsegment split re-grooms locally (the balance of Theorem 4.2 (iii) with its neighbours)
// and replaces the cap and join arcs of the split subsegment.
#pragma once

#include "collarmesh/collar.hpp"
#include "collarmesh/collar_region.hpp"
#include "collarmesh/domain.hpp"
#include "collarmesh/tet_mesh.hpp"

#include <functional>
#include <stdexcept>
#include <string>

namespace collarmesh {

struct RefineProgress {
  const char* phase = ""; ///< "conform", "quality", "slivers", then "flat cell" and "retag"
  std::size_t vertices = 0;
  std::size_t queued = 0; ///< elements waiting in the queues
  double seconds = 0;
};

struct RefineOptions {
  double max_edge = 0;   ///< longest edge allowed in the domain; 0: no bound
  double max_volume = 0; ///< largest tetrahedron volume; 0: no bound (regions may set their own)
  std::size_t max_points = 5'000'000; ///< the vertex guard (RefineLimitReached)
  /// Rebuild the cap and join arcs of a split subsegment on its halves on every segment, not
  /// only on sharp ones (an angle below 90 degrees at them), where they always are. Off by
  /// default: on segments whose angles are all 90 degrees or more the rebuilt caps cascade
  /// (tests/data/box-with-hole.poly passes 100k vertices with it, 1.2k without), and there the
  /// refinement needs no protection; their arcs are dropped and that part of the facet is
  /// refined as free area (engine/refine/README.md).
  bool rebuild_arcs = false;
  /// Slivers: tetrahedra of the domain whose smallest dihedral angle is below this (degrees)
  /// after the quality phase are tried by the centre of their largest face's circumcircle under
  /// the quality phase's rules: an element it encroaches is split instead, and in the collar
  /// region the sliver is left (engine/refine/README.md, phase 3); 0: no such phase.
  double min_dihedral_deg = 5;
  std::function<void(const RefineProgress&)> progress; ///< about four times a second; may be empty
};

struct RefineStats {
  std::size_t subsegment_splits = 0; ///< missing or encroached subsegments split
  std::size_t regroom_splits = 0;    ///< subsegments split to restore balance (Theorem 4.2 iii)
  /// Subsegments that were to be split but whose midpoint rounds onto an end: left whole (the
  /// mesh may then not conform there; verify says).
  std::size_t subsegments_too_short = 0;
  std::size_t arc_splits = 0;
  /// Collar fan triangles (p, a, b) at an input point p halved on their circle instead of a
  /// subsegment at p split (the SOS strategy; engine/refine/README.md)
  std::size_t fan_splits = 0;
  /// Subfacets of a facet's collar that a vertex encroached from an arc's lens: that arc was
  /// split instead (the SOS strategy; engine/refine/README.md)
  std::size_t collar_arc_splits = 0;
  std::size_t subfacet_splits = 0; ///< circumcentres of subfacets inserted
  std::size_t subfacet_fallbacks =
      0;                         ///< subfacets whose circumcentre left the facet, split at centroid
  std::size_t circumcentres = 0; ///< tetrahedron circumcentres inserted
  std::size_t rejected = 0;      ///< tetrahedron circumcentres rejected (an element split instead)
  std::size_t left_in_collar = 0; ///< poor tetrahedra left by the adaptive rule, at the end
  /// Times the adaptive rule left a poor tetrahedron whose circumcentre's conflict zone had more
  /// cells than it searches for a reason to reject it (none among them)
  std::size_t left_large_zone = 0;
  /// Times the adaptive rule left a poor tetrahedron whose circumcentre lies further from it
  /// than the walk there goes in the region (more cells than kRegionWalkCells in refine.cpp)
  std::size_t left_far = 0;
  /// Times a poor tetrahedron was left because its circumcentre lies beyond a subfacet that
  /// neither the circumcentre nor a corner off that facet encroaches (splitting that subfacet
  /// would not remove it); outside the adaptive rule, so `verify` (c) reports those still there.
  std::size_t left_beyond = 0;
  /// Times a poor tetrahedron's circumcentre lay beyond a subfacet that it, or a corner off that
  /// facet, encroaches, so that subfacet was split instead (phase 2's beyond rule)
  std::size_t beyond_splits = 0;
  std::size_t left_unsplittable = 0; ///< poor tetrahedra whose circumcentre is outside the hull
  /// Poor tetrahedra left after their circumcentre was rejected kMaxRejections times (the
  /// splits made for them did not remove them); outside the collar region, so reported.
  std::size_t left_stuck = 0;
  std::size_t flat_split = 0; ///< flat tetrahedra on internal facets split in the plane
  /// Points inserted for poor tetrahedra found only when the domain was tagged anew at the end.
  std::size_t retag_points = 0;
  /// Faces on no facet with cells of two different region tags on their sides, found when the
  /// cells made since conformity was last restored are tagged: where the tags kept up during
  /// the refinement have drifted from the flood fill's (engine/refine/README.md). 0 when they
  /// are consistent.
  std::size_t tag_clashes = 0;
  /// Phase 3: slivers found when it starts, their face centres inserted, those rejected (a
  /// subsegment, arc or subfacet encroached, or a facet between), and slivers at the end.
  std::size_t slivers_found = 0, sliver_points = 0, slivers_rejected = 0, slivers_left = 0;
  /// subfacets found missing by a scan of every facet after the conformity queue ran dry (split
  /// points that encroached, and were split instead, with no later split reaching them), and the
  /// scans that found any
  std::size_t subfacets_rescanned = 0, rescans = 0;
  std::size_t arcs_replaced = 0; ///< arcs of split subsegments rebuilt on the halves
  std::size_t arcs_dropped = 0;  ///< arcs of split end subsegments and gates, not rebuilt
  std::size_t vertices = 0, tets = 0;
  double conform_seconds = 0, quality_seconds = 0;
  SmallAngles sharp;
  DomainReport domain;
};

/// Thrown at the vertex guard; what() says where the refinement was working.
class RefineLimitReached : public std::runtime_error {
public:
  RefineLimitReached(const std::string& what, std::size_t points, Point3 where,
                     std::string phase = "")
      : std::runtime_error(what), points_(points), where_(where), phase_(std::move(phase)) {}
  std::size_t points() const { return points_; }
  const Point3& where() const { return where_; }      ///< the last element it split
  const std::string& phase() const { return phase_; } ///< as RefineProgress::phase
private:
  std::size_t points_;
  Point3 where_;
  std::string phase_;
};

/// Refines `c` (the collar's output, its tetrahedralization in place) and answers the domain's
/// mesh. `facet_triangles[f]` triangulates facet f on PLC points (the importer's). `p.mu` is
/// the radius-edge bound.
TetMesh refine(CollaredPlc& c,
               const std::vector<std::vector<std::array<PointId, 3>>>& facet_triangles,
               const Parameters& p, const RefineOptions& options = {},
               RefineStats* stats = nullptr);

} // namespace collarmesh
