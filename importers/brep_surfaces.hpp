// Import stage, for the exporters: the true surface of a CAD part, read back from
// SurfaceSoup::brep, so that the midside nodes of 10-node tetrahedra on a curved B-rep face or
// edge lie on it rather than on the chord of the tessellation. In-process: a BREP that
// OpenCASCADE wrote itself reads safely (cad_reader.cpp's child process guards its readers of
// foreign files).
#pragma once

#include "collarmesh/geometry.hpp"

#include <memory>
#include <string>

namespace collarmesh::importers {

class BrepSurfaces {
public:
  /// Throws std::runtime_error when `brep` does not read as a shape.
  explicit BrepSurfaces(const std::string& brep);
  ~BrepSurfaces();
  BrepSurfaces(const BrepSurfaces&) = delete;
  BrepSurfaces& operator=(const BrepSurfaces&) = delete;

  int faces() const; ///< face ids are 1 to faces(), in TopExp::MapShapes order (brep_face ids)
  bool planar(int face) const;

  /// The midside node of the mesh edge (a, b) whose boundary triangles lie on faces f and g
  /// (f == g inside one face): on the B-rep edge the two faces share when they differ, on face
  /// f otherwise. The chord's midpoint where that is a plane or a line, where the ids are out of
  /// range, or where the projection fails or would move the point by more than half of |ab| (a
  /// far part of the surface, not this edge's).
  Point3 midside(int f, int g, const Point3& a, const Point3& b) const;

private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

} // namespace collarmesh::importers
