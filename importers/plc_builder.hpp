// Import stage, PLC build (DESIGN.md step 2): weld, merge coplanar polygons into facets, derive
// segments. What it changes it counts in the report; what it cannot make valid it lists as
// issues for the validator's verdict, never repairing silently.
#pragma once

#include "collarmesh/plc.hpp"
#include "collarmesh/surface_soup.hpp"

#include <optional>
#include <string>
#include <vector>

namespace collarmesh::importers {

/// The default weld tolerance, as a fraction of the diagonal.
constexpr double kDefaultWeldTolerance = 1e-10;
/// The default coplanar tolerance, as a fraction of the diagonal.
constexpr double kDefaultCoplanarTolerance = 1e-9;
/// Single-precision data: the weld joins points closer than this many float roundings (2^-24
/// of the largest coordinate magnitude each). In cgal/step.off, two pairs of points 3 to 4
/// roundings apart make angles of 1.7e-5 degrees that no conforming mesh can afford.
constexpr double kSinglePrecisionRoundings = 16;
/// Single-precision data: a face is flat to this many float roundings. Data that went through
/// float arithmetic before it was written holds more than one rounding: cgal/pinion_small.off's
/// two gear faces, 415 triangles each, have corners up to 29 roundings from their fitted planes.
constexpr double kSinglePrecisionCoplanarRoundings = 64;
/// Single precision: a corner moved onto its facets' planes may move this fraction of its
/// shortest edge (or twice the coplanar tolerance, if that is more).
constexpr double kTangentialMove = 0.01;

struct BuildOptions {
  /// Points closer than this, times the bounding box diagonal, are one point. Unset: 1e-10, and
  /// for single-precision coordinates at least kSinglePrecisionRoundings roundings of a float
  /// at the largest coordinate magnitude (points closer than that are the same point written
  /// twice, as far as the data can tell).
  std::optional<double> weld_tolerance;
  /// Adjacent polygons of one source whose corners lie within this distance, times the
  /// diagonal, of a facet's plane are merged into the facet; also the planarity tolerance the
  /// validator applies to facets. Unset: 1e-9, and for single-precision coordinates at least
  /// kSinglePrecisionCoplanarRoundings roundings of a float at the largest coordinate magnitude
  /// (a flat face written as floats is flat only to that: cgal/am.off's faces, to 1.2e-7 at
  /// 1.7).
  std::optional<double> coplanar_tolerance;
  /// Merge coplanar adjacent polygons. Unset: on for surface meshes and CAD, off for PLC files
  /// (their facets are taken as written).
  std::optional<bool> merge_coplanar;
  /// Accept edges that bound a single facet (no closed volume expected).
  bool allow_open = false;
};

/// One thing that keeps the input from being a valid PLC (or a degenerate element): what, which
/// elements, and where.
struct Issue {
  std::string check;   ///< short key: "degenerate", "non_planar", "intersection", "open", ...
  std::string message; ///< names the elements, with their source
  Point3 where;
};

struct BuildReport {
  double diagonal = 0;
  double weld_tolerance_abs = 0;
  double coplanar_tolerance_abs = 0;
  bool merged_coplanar = false;
  std::size_t input_points = 0;
  std::size_t input_polygons = 0;
  std::size_t points_welded = 0;             ///< input points that became another point
  bool weld_single_precision = false;        ///< the tolerance follows float roundings
  bool coplanar_single_precision = false;    ///< the coplanar one too
  std::size_t polygons_collapsed = 0;        ///< surface polygons the weld left < 3 corners
  std::size_t repeated_corners_removed = 0;  ///< a corner repeated next to itself in a polygon
  std::size_t polygons_merged = 0;           ///< input polygons that joined a facet of several
  std::size_t non_planar_polygons_split = 0; ///< surface mesh polygons split into triangles
  double max_split_deviation = 0;            ///< their largest distance from a plane
  std::size_t interior_points_removed = 0;   ///< points inside merged facets, on no boundary
  std::size_t unused_points_removed = 0;     ///< surface mesh points no polygon uses
  std::size_t isolated_points = 0;           ///< point features kept (PLC formats)
  std::size_t curve_segments_off_facets = 0;
  /// Single-precision data: corners of facets other than triangles moved onto the facets'
  /// planes (fitted to their corners), the longest move, and the points left off (the move
  /// would pass twice the coplanar tolerance, or take them off another of their planes).
  std::size_t points_flattened = 0;
  double max_flatten_move = 0;
  std::size_t flatten_refused = 0;
  /// Single-precision data: facets (merged ones, or polygons of more than three corners) whose
  /// corners could not all be put onto their plane, split again into polygons or triangles.
  std::size_t facets_split_not_flat = 0;
};

struct BuildResult {
  Plc plc;
  BuildReport report;
  std::vector<Issue> issues;
};

BuildResult build_plc(const SurfaceSoup& soup, const BuildOptions& options = {});

/// Writes a point as "(x, y, z)" for messages.
std::string format_point(const Point3& p);
/// Names a facet for messages: "facet 12 (brep_face 7, marker 7, line 40)".
std::string describe_facet(const Plc& plc, std::size_t f);

} // namespace collarmesh::importers
