// collarmesh public types: the surface soup, what every reader produces (DESIGN.md, step 1).
//
// A soup is the input as its file gave it: points and polygons, nothing welded or merged, each
// polygon tagged with the source element it came from. `plc_builder` turns a soup into a Plc.
#pragma once

#include "collarmesh/geometry.hpp"

#include <cstdint>
#include <string>
#include <vector>

namespace collarmesh {

/// What a source element is, so that every facet, segment and region of the PLC (and later of
/// the mesh) can be traced back to the file.
enum class SourceKind : std::uint8_t {
  plc_facet,  ///< a facet of a TetGen .poly/.smesh (id = its index, marker = its marker)
  mesh_face,  ///< a face of a surface mesh with no groups (OFF, STL, PLY; id = face index)
  obj_group,  ///< an OBJ group (`g` / `o`); name = group name
  medit_ref,  ///< a Medit .mesh triangle/quad reference number
  brep_face,  ///< a B-rep face of a CAD part (id = index in TopExp::MapShapes order, 1-based)
  brep_edge,  ///< a B-rep edge (same numbering)
  brep_solid, ///< a B-rep solid (same numbering)
};

const char* to_string(SourceKind k);

/// One source element. Polygons, curves and regions refer to these by index.
struct Source {
  SourceKind kind = SourceKind::mesh_face;
  std::int64_t id = 0;
  std::string name; ///< group name; for a B-rep face its surface type ("plane", ...); may be empty
  /// brep_face: the solids (their brep_solid ids) it bounds; two for a face between regions.
  std::vector<std::int64_t> solids;
};

/// A planar polygon, possibly with holes, in TetGen's sense: `loops[0]` is the outer boundary;
/// further loops are inner boundaries. A loop of 2 points is a segment inside the facet, of 1
/// point a point inside it. Which inner regions are holes is said by `hole_points`, one point
/// inside each hole, as in TetGen's facets.
struct SoupPolygon {
  std::vector<std::vector<std::uint32_t>> loops;
  std::vector<Point3> hole_points;
  std::int32_t marker = 0;  ///< boundary marker, kept as the facet marker
  std::int32_t source = -1; ///< index into SurfaceSoup::sources, -1 if none
  long line = 0;            ///< line in the file where it was read, 0 if unknown
};

/// A polyline of points the source says is one feature curve (a B-rep edge). The PLC keeps each
/// of its pieces as a segment and records the source.
struct SoupCurve {
  std::vector<std::uint32_t> points;
  std::int32_t source = -1;
};

/// A region seed: a point inside a region, with TetGen's attribute and volume bound.
struct RegionSeed {
  Point3 at;
  double attribute = 0;
  double max_volume = -1; ///< <= 0: none
  std::int32_t source = -1;
};

struct SurfaceSoup {
  std::string file;   ///< path as given by the user
  std::string format; ///< "poly", "smesh", "off", "step", ...
  std::vector<Point3> points;
  std::vector<std::uint32_t> point_markers; ///< empty, or one per point
  std::vector<SoupPolygon> polygons;
  std::vector<SoupCurve> curves;
  std::vector<Source> sources;
  std::vector<Point3> holes; ///< volume holes
  std::vector<RegionSeed> regions;

  /// The file is a PLC already (TetGen formats): its facets are kept as given, not merged.
  bool is_plc = false;
  /// A closed volume is expected (surface meshes, CAD solids): open edges are errors.
  bool expects_volume = true;
  /// Points that the file lists but no polygon uses are features of the PLC (TetGen formats)
  /// rather than leftovers (surface meshes, where they are reported and dropped).
  bool keeps_isolated_points = false;
  /// The coordinates passed through 32-bit floats (OpenMesh's readers): each is known to about
  /// 6e-8 of its magnitude, and the weld's default tolerance follows (plc_builder).
  bool single_precision = false;
  /// Every region of material has a seed in `regions` (CAD: every solid's was placed), so a
  /// component without one is a void (Plc::seeds_every_region).
  bool seeds_every_region = false;
  /// Reference volume of the solids, where the source knows it (CAD: OpenCASCADE's GProp).
  double reference_volume = -1;
  /// CAD: the B-rep as read (healed and fused), in OpenCASCADE's BREP text without
  /// triangulations; its TopExp::MapShapes numbering is the sources' (brep_face ids). Kept for
  /// the true surface of curved faces (second-order nodes). Empty for other formats.
  std::string brep;
  /// Notes from the reader a user should see (healing applied, faces skipped and why, ...).
  std::vector<std::string> notes;
};

} // namespace collarmesh
