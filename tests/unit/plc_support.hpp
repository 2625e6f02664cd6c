// Tests: build, triangulate, validate and measure a soup in one call, and soups made by hand.
#pragma once

#include "angles.hpp"
#include "facet_triangulation.hpp"
#include "plc_builder.hpp"
#include "validate.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <string>
#include <vector>

namespace collarmesh::test {

struct Analyzed {
  importers::BuildResult built;
  std::vector<importers::FacetTriangulation> tri;
  importers::ValidationSummary validation;
  AngleReport angles;
  const Plc& plc() const { return built.plc; }
  const std::vector<importers::Issue>& issues() const { return built.issues; }
  bool has_issue(const std::string& check) const {
    for (const auto& i : built.issues)
      if (i.check == check) return true;
    return false;
  }
};

inline Analyzed analyze(const SurfaceSoup& soup, const importers::BuildOptions& options = {}) {
  Analyzed a;
  a.built = importers::build_plc(soup, options);
  a.tri = importers::triangulate_facets(a.built.plc, a.built.issues);
  importers::ValidationOptions vo;
  vo.planarity_tolerance_abs = a.built.report.coplanar_tolerance_abs;
  a.validation = importers::validate_plc(a.built.plc, a.tri, vo, a.built.issues);
  a.angles = importers::measure_angles(a.built.plc, a.tri, 5);
  return a;
}

/// A soup of polygons given by corner indices, as a surface mesh reader makes it.
inline SurfaceSoup soup_of(std::vector<Point3> points,
                           std::vector<std::vector<std::uint32_t>> faces, bool is_plc = false) {
  SurfaceSoup s;
  s.file = "(test)";
  s.format = is_plc ? "poly" : "off";
  s.is_plc = is_plc;
  s.keeps_isolated_points = is_plc;
  s.points = std::move(points);
  for (auto& f : faces) {
    SoupPolygon p;
    p.loops.push_back(std::move(f));
    s.polygons.push_back(std::move(p));
  }
  return s;
}

/// A prism over an L of three unit squares (corners (0,0), (2,0), (2,1), (1,1), (1,2), (0,2)),
/// height 1: bottom and top facets with a reflex corner at (1, 1), six side quadrilaterals.
inline SurfaceSoup l_prism() {
  const std::vector<Point3> l = {{0, 0, 0}, {2, 0, 0}, {2, 1, 0}, {1, 1, 0}, {1, 2, 0}, {0, 2, 0}};
  std::vector<Point3> pts = l;
  for (const auto& p : l)
    pts.push_back({p.x, p.y, 1});
  std::vector<std::vector<std::uint32_t>> faces = {{5, 4, 3, 2, 1, 0}, {6, 7, 8, 9, 10, 11}};
  for (std::uint32_t i = 0; i < 6; ++i)
    faces.push_back({i, (i + 1) % 6, (i + 1) % 6 + 6, i + 6});
  return soup_of(pts, faces);
}

/// The unit cube [0,1]^3 as 12 outward triangles, shifted by (dx, 0, 0).
inline SurfaceSoup cube_triangles(double dx = 0, double size = 1) {
  std::vector<Point3> p;
  for (int i = 0; i < 8; ++i)
    p.push_back({dx + size * (i & 1), size * ((i >> 1) & 1), size * ((i >> 2) & 1)});
  return soup_of(p, {{0, 2, 3},
                     {0, 3, 1},
                     {4, 5, 7},
                     {4, 7, 6},
                     {0, 1, 5},
                     {0, 5, 4},
                     {2, 6, 7},
                     {2, 7, 3},
                     {0, 4, 6},
                     {0, 6, 2},
                     {1, 3, 7},
                     {1, 7, 5}});
}

/// The unit cube with each face cut into an n x n grid, turned by a generic rotation (0.3 rad
/// about z, then 0.5 rad about x) when `rotate`: coordinates that are exact only when it is not.
/// As a PLC (`triangles` false): one facet per face, its boundary through the 4n grid points on
/// its edges (collinear segments). As a surface mesh: two triangles per grid square, the
/// coordinates rounded to floats when `to_float`, as OpenMesh's readers give them.
inline SurfaceSoup grid_cube(int n, bool rotate, bool triangles = false, bool to_float = false) {
  std::vector<Point3> pts;
  std::map<std::array<int, 3>, std::uint32_t> id;
  auto at = [&](std::array<int, 3> c) {
    const auto [it, fresh] = id.emplace(c, std::uint32_t(pts.size()));
    if (fresh) {
      double x = double(c[0]) / n, y = double(c[1]) / n, z = double(c[2]) / n;
      if (rotate) {
        const double a = 0.3, b = 0.5;
        const double x1 = x * std::cos(a) - y * std::sin(a), y1 = x * std::sin(a) + y * std::cos(a);
        x = x1;
        y = y1 * std::cos(b) - z * std::sin(b);
        z = y1 * std::sin(b) + z * std::cos(b);
      }
      if (to_float) x = float(x), y = float(y), z = float(z);
      pts.push_back({x, y, z});
    }
    return it->second;
  };
  std::vector<std::vector<std::uint32_t>> faces;
  for (int axis = 0; axis < 3; ++axis)
    for (int side : {0, n}) {
      auto corner = [&](int u, int v) {
        std::array<int, 3> c{};
        c[axis] = side;
        c[(axis + 1) % 3] = u;
        c[(axis + 2) % 3] = v;
        return at(c);
      };
      // Outward: counter-clockwise seen from outside.
      const bool flip = side == 0;
      if (triangles) {
        for (int u = 0; u < n; ++u)
          for (int v = 0; v < n; ++v) {
            const auto a = corner(u, v), b = corner(u + 1, v), c = corner(u + 1, v + 1),
                       d = corner(u, v + 1);
            faces.push_back(flip ? std::vector<std::uint32_t>{a, c, b}
                                 : std::vector<std::uint32_t>{a, b, c});
            faces.push_back(flip ? std::vector<std::uint32_t>{a, d, c}
                                 : std::vector<std::uint32_t>{a, c, d});
          }
      } else {
        std::vector<std::uint32_t> loop;
        for (int i = 0; i < n; ++i)
          loop.push_back(corner(i, 0));
        for (int j = 0; j < n; ++j)
          loop.push_back(corner(n, j));
        for (int i = 0; i < n; ++i)
          loop.push_back(corner(n - i, n));
        for (int j = 0; j < n; ++j)
          loop.push_back(corner(0, n - j));
        if (flip) std::reverse(loop.begin(), loop.end());
        faces.push_back(loop);
      }
    }
  SurfaceSoup s = soup_of(pts, faces, !triangles);
  s.single_precision = to_float;
  return s;
}

} // namespace collarmesh::test
