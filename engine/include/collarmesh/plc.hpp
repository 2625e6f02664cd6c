// collarmesh public types: the piecewise linear complex (seed, Definition 2.1).
//
// The PLC is what the engine meshes: points, segments and planar facets with holes, plus the
// volume holes and region seeds of the domain. Every element keeps the source element it came
// from (a B-rep face or edge, an OBJ group, a TetGen facet), so that markers reach the mesh.
#pragma once

#include "collarmesh/geometry.hpp"
#include "collarmesh/surface_soup.hpp"

#include <algorithm>
#include <cstdint>
#include <map>
#include <utility>
#include <vector>

namespace collarmesh {

using PointId = std::uint32_t;

/// A segment of the PLC: an edge of a facet boundary, or a feature curve piece.
struct Segment {
  PointId a = 0, b = 0;    ///< a < b
  std::int32_t curve = -1; ///< index into Plc::sources of the feature curve (B-rep edge), or -1
};

/// A planar facet in TetGen's sense: `polygons[0]` is the outer boundary, further polygons are
/// inner boundaries (loops of 3 or more points), segments (2) or points (1) inside the facet;
/// `holes` holds one point inside each hole.
struct Facet {
  std::vector<std::vector<PointId>> polygons;
  std::vector<Point3> holes;
  std::int32_t marker = 0;
  std::int32_t source = -1;                  ///< index into Plc::sources, or -1
  std::vector<std::uint32_t> input_polygons; ///< indices of the soup polygons it was built from
  Point3 normal;                             ///< unit normal, oriented as its source polygons
  long line = 0;                             ///< line in the input file, where known
};

struct Plc {
  std::vector<Point3> points;
  std::vector<std::uint32_t> point_markers; ///< empty, or one per point
  std::vector<Segment> segments;
  std::vector<Facet> facets;
  std::vector<Point3> holes; ///< volume holes
  std::vector<RegionSeed> regions;
  std::vector<Source> sources;
  bool expects_volume = true;
  /// The source seeds every region of material (CAD: one seed per solid, all placed): a
  /// component of the volume that no seed lies in is then a void of a solid (an inner shell),
  /// not material, and the domain removes it as a hole.
  bool seeds_every_region = false;
};

/// The segment with endpoints {a, b}, keyed by (min, max) of its endpoints.
inline std::map<std::pair<PointId, PointId>, std::uint32_t> segment_index(const Plc& plc) {
  std::map<std::pair<PointId, PointId>, std::uint32_t> of;
  for (std::uint32_t s = 0; s < plc.segments.size(); ++s)
    of[std::minmax(plc.segments[s].a, plc.segments[s].b)] = s;
  return of;
}

} // namespace collarmesh
