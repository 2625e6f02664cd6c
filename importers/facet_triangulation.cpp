// Import stage: triangulation of planar facets with CGAL's constrained Delaunay triangulation.
#include "facet_triangulation.hpp"

#include <CGAL/Constrained_Delaunay_triangulation_2.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Polygon_mesh_processing/triangulate_hole.h>
#include <CGAL/Triangulation_face_base_with_info_2.h>
#include <CGAL/Triangulation_vertex_base_with_info_2.h>

#include <Eigen/Eigenvalues>
#include <fmt/format.h>

#include <cmath>
#include <deque>

namespace collarmesh::importers {

namespace {

using K = CGAL::Exact_predicates_inexact_constructions_kernel;
using Vb = CGAL::Triangulation_vertex_base_with_info_2<PointId, K>;
struct FaceInfo {
  int state = 0; // 0 unknown, 1 outside, 2 inside
};
using Fbb = CGAL::Triangulation_face_base_with_info_2<FaceInfo, K>;
using Fb = CGAL::Constrained_triangulation_face_base_2<K, Fbb>;
using Tds = CGAL::Triangulation_data_structure_2<Vb, Fb>;
// Any intersection of constraints other than at shared vertices is an invalid facet: make CGAL
// throw rather than insert a Steiner point.
using Cdt =
    CGAL::Constrained_Delaunay_triangulation_2<K, Tds, CGAL::No_constraint_intersection_tag>;

// Which coordinate to drop: the normal's largest component; `flip` when the projection mirrors.
struct Projection {
  int drop = 2;
  bool flip = false;
  K::Point_2 operator()(const Point3& p) const {
    switch (drop) {
    case 0:
      return {p.y, p.z};
    case 1:
      return {p.z, p.x};
    default:
      return {p.x, p.y};
    }
  }
};

Projection projection_for(const Point3& n) {
  Projection pr;
  const double ax = std::fabs(n.x), ay = std::fabs(n.y), az = std::fabs(n.z);
  if (ax >= ay && ax >= az) {
    pr.drop = 0;
    pr.flip = n.x < 0;
  } else if (ay >= az) {
    pr.drop = 1;
    pr.flip = n.y < 0;
  } else {
    pr.drop = 2;
    pr.flip = n.z < 0;
  }
  return pr;
}

// Floods `state` from `start` across unconstrained edges into unknown faces.
void flood(Cdt::Face_handle start, int state) {
  if (start->info().state != 0) return;
  std::deque<Cdt::Face_handle> queue{start};
  start->info().state = state;
  while (!queue.empty()) {
    auto f = queue.front();
    queue.pop_front();
    for (int i = 0; i < 3; ++i) {
      if (f->is_constrained(i)) continue;
      auto g = f->neighbor(i);
      if (g->info().state != 0) continue;
      g->info().state = state;
      queue.push_back(g);
    }
  }
}

// Marks the faces of `cdt` outside (exterior, or reached from a hole point) and inside.
void mark_domain(Cdt& cdt, const std::vector<K::Point_2>& holes) {
  for (auto f : cdt.all_face_handles())
    f->info().state = 0;
  flood(cdt.infinite_face(), 1);
  // Faces around the infinite vertex that the flood did not reach through the hull edges.
  for (auto f : cdt.all_face_handles())
    if (cdt.is_infinite(f)) flood(f, 1);
  for (const auto& h : holes) {
    auto f = cdt.locate(h);
    if (f != nullptr && !cdt.is_infinite(f)) flood(f, 1);
  }
  for (auto f : cdt.finite_face_handles())
    if (f->info().state == 0) f->info().state = 2;
}

// The faces mark_domain found inside, counter-clockwise seen from where the projection's
// normal points (vertex infos).
void inside_triangles(const Cdt& cdt, const Projection& pr,
                      std::vector<std::array<std::size_t, 3>>& tris) {
  for (auto face : cdt.finite_face_handles()) {
    if (face->info().state != 2) continue;
    std::array<std::size_t, 3> t{face->vertex(0)->info(), face->vertex(1)->info(),
                                 face->vertex(2)->info()};
    if (pr.flip) std::swap(t[1], t[2]);
    tris.push_back(t);
  }
}

} // namespace

Point3 newell_normal(const std::vector<Point3>& loop) {
  Point3 n{0, 0, 0};
  const std::size_t k = loop.size();
  for (std::size_t i = 0; i < k; ++i) {
    const Point3& a = loop[i];
    const Point3& b = loop[(i + 1) % k];
    n.x += (a.y - b.y) * (a.z + b.z);
    n.y += (a.z - b.z) * (a.x + b.x);
    n.z += (a.x - b.x) * (a.y + b.y);
  }
  return n;
}

Point3 flattest_normal(const std::vector<Point3>& loop) {
  const Point3 newell = newell_normal(loop);
  const double len = std::sqrt(newell.x * newell.x + newell.y * newell.y + newell.z * newell.z);
  if (!(len > 0)) return {0, 0, 0};
  const Point3 n0{newell.x / len, newell.y / len, newell.z / len};
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  for (const auto& p : loop)
    c += Eigen::Vector3d(p.x, p.y, p.z);
  c /= double(loop.size());
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (const auto& p : loop) {
    const Eigen::Vector3d d = Eigen::Vector3d(p.x, p.y, p.z) - c;
    cov += d * d.transpose();
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(cov);
  if (eig.info() != Eigen::Success) return n0;
  const Eigen::Vector3d v = eig.eigenvectors().col(0); // of the smallest eigenvalue
  Point3 n1{v.x(), v.y(), v.z()};
  if (n1.x * n0.x + n1.y * n0.y + n1.z * n0.z < 0) n1 = {-n1.x, -n1.y, -n1.z};
  return planarity_deviation(loop, n1) < planarity_deviation(loop, n0) ? n1 : n0;
}

bool triangulate_polygon_3d(const std::vector<Point3>& loop,
                            std::vector<std::array<std::size_t, 3>>& tris) {
  // A polygon that is planar but for the rounding of its coordinates projects to a simple
  // polygon on its Newell plane: its constrained Delaunay triangulation there has the largest
  // smallest angle of all its triangulations (hole filling's least area can leave slivers whose
  // angles of hundredths of a degree the groomer then pays for: cgal/mpi.off).
  tris.clear();
  {
    const Projection pr = projection_for(newell_normal(loop));
    Cdt cdt;
    std::vector<Cdt::Vertex_handle> vs;
    bool simple = true;
    try {
      for (std::size_t i = 0; i < loop.size() && simple; ++i) {
        const std::size_t before = cdt.number_of_vertices();
        auto v = cdt.insert(pr(loop[i]));
        if (cdt.number_of_vertices() == before) simple = false; // two corners project together
        v->info() = static_cast<PointId>(i);
        vs.push_back(v);
      }
      for (std::size_t i = 0; i < loop.size() && simple; ++i)
        cdt.insert_constraint(vs[i], vs[(i + 1) % loop.size()]);
    } catch (const std::exception&) {
      simple = false;
    }
    if (simple) {
      mark_domain(cdt, {});
      inside_triangles(cdt, pr, tris);
      if (tris.size() + 2 == loop.size()) return true;
      tris.clear();
    }
  }
  std::vector<K::Point_3> poly;
  for (const auto& p : loop)
    poly.emplace_back(p.x, p.y, p.z);
  struct Triple {
    int a, b, c;
    Triple(int x, int y, int z) : a(x), b(y), c(z) {}
  };
  std::vector<Triple> patch;
  CGAL::Polygon_mesh_processing::triangulate_hole_polyline(poly, std::back_inserter(patch));
  if (patch.size() + 2 != loop.size()) return false;
  for (const auto& t : patch)
    tris.push_back({static_cast<std::size_t>(t.a), static_cast<std::size_t>(t.b),
                    static_cast<std::size_t>(t.c)});
  return true;
}

double planarity_deviation(const std::vector<Point3>& pts, const Point3& normal) {
  const double len = std::sqrt(normal.x * normal.x + normal.y * normal.y + normal.z * normal.z);
  if (len == 0 || pts.empty()) return 0;
  double lo = HUGE_VAL, hi = -HUGE_VAL;
  for (const auto& p : pts) {
    const double d = (normal.x * p.x + normal.y * p.y + normal.z * p.z) / len;
    lo = std::min(lo, d);
    hi = std::max(hi, d);
  }
  return (hi - lo) / 2;
}

std::vector<FacetTriangulation> triangulate_facets(const Plc& plc, std::vector<Issue>& issues) {
  std::vector<FacetTriangulation> out(plc.facets.size());
  for (std::size_t fi = 0; fi < plc.facets.size(); ++fi) {
    const Facet& f = plc.facets[fi];
    const Projection pr = projection_for(f.normal);
    Cdt cdt;
    try {
      // Corners first, so that every PLC point is one CDT vertex.
      bool collision = false;
      for (const auto& poly : f.polygons) {
        for (PointId id : poly) {
          const std::size_t before = cdt.number_of_vertices();
          auto v = cdt.insert(pr(plc.points[id]));
          if (cdt.number_of_vertices() == before && v->info() != id) collision = true;
          v->info() = id;
        }
      }
      if (collision) {
        issues.push_back(
            {"degenerate",
             describe_facet(plc, fi) + ": two of its corners coincide in the facet's plane",
             plc.points[f.polygons[0][0]]});
        continue;
      }
      for (const auto& poly : f.polygons) {
        const std::size_t k = poly.size();
        if (k < 2) continue;
        const std::size_t edges = k == 2 ? 1 : k;
        for (std::size_t i = 0; i < edges; ++i)
          cdt.insert_constraint(pr(plc.points[poly[i]]), pr(plc.points[poly[(i + 1) % k]]));
      }
    } catch (const std::exception&) { // CGAL's Intersection_of_constraints_exception
      issues.push_back(
          {"intersection",
           describe_facet(plc, fi) +
               ": its boundary edges cross, overlap or pass through one of its corners",
           plc.points[f.polygons[0][0]]});
      continue;
    }
    std::vector<K::Point_2> holes;
    for (const auto& h : f.holes)
      holes.push_back(pr(h));
    mark_domain(cdt, holes);
    auto& tris = out[fi].triangles;
    for (auto face : cdt.finite_face_handles()) {
      if (face->info().state != 2) continue;
      std::array<PointId, 3> t{face->vertex(0)->info(), face->vertex(1)->info(),
                               face->vertex(2)->info()};
      if (pr.flip) std::swap(t[1], t[2]);
      tris.push_back(t);
    }
    out[fi].ok = true;
    if (tris.empty())
      issues.push_back({"degenerate", describe_facet(plc, fi) + ": encloses no area",
                        plc.points[f.polygons[0][0]]});
  }
  return out;
}

namespace {
// The closed loop through points[loop[0]], points[loop[1]], ... as constraints of `cdt`, each
// vertex's info its index in `points`. Throws (CGAL's Intersection_of_constraints_exception)
// where the loop crosses a constraint.
void insert_loop(Cdt& cdt, const Projection& pr, const std::vector<Point3>& points,
                 const std::vector<std::size_t>& loop) {
  std::vector<Cdt::Vertex_handle> vs;
  for (std::size_t i : loop) {
    auto v = cdt.insert(pr(points[i]));
    v->info() = static_cast<PointId>(i);
    vs.push_back(v);
  }
  for (std::size_t i = 0; i < vs.size(); ++i)
    cdt.insert_constraint(vs[i], vs[(i + 1) % vs.size()]);
}
} // namespace

bool point_inside_loop(const std::vector<Point3>& loop, const Point3& normal, Point3& inside) {
  const Projection pr = projection_for(normal);
  Cdt cdt;
  std::vector<std::size_t> all(loop.size());
  for (std::size_t i = 0; i < loop.size(); ++i)
    all[i] = i;
  try {
    insert_loop(cdt, pr, loop, all);
  } catch (const std::exception&) {
    return false;
  }
  mark_domain(cdt, {});
  double best = 0;
  bool found = false;
  for (auto face : cdt.finite_face_handles()) {
    if (face->info().state != 2) continue;
    const double a = std::fabs(
        CGAL::area(face->vertex(0)->point(), face->vertex(1)->point(), face->vertex(2)->point()));
    if (a <= best) continue;
    best = a;
    const Point3& p = loop[face->vertex(0)->info()];
    const Point3& q = loop[face->vertex(1)->info()];
    const Point3& r = loop[face->vertex(2)->info()];
    inside = {(p.x + q.x + r.x) / 3, (p.y + q.y + r.y) / 3, (p.z + q.z + r.z) / 3};
    found = true;
  }
  return found;
}

bool triangulate_region(const std::vector<Point3>& points,
                        const std::vector<std::vector<std::size_t>>& loops, const Point3& normal,
                        std::vector<std::array<std::size_t, 3>>& tris) {
  tris.clear();
  if (loops.empty()) return false;
  const Projection pr = projection_for(normal);
  // The outer loop encloses the others: it has the largest area.
  std::size_t outer = 0;
  double largest = -1;
  for (std::size_t l = 0; l < loops.size(); ++l) {
    std::vector<Point3> pts;
    for (std::size_t i : loops[l])
      pts.push_back(points[i]);
    const Point3 n = newell_normal(pts);
    const double a = n.x * n.x + n.y * n.y + n.z * n.z;
    if (a > largest) {
      largest = a;
      outer = l;
    }
  }
  std::vector<K::Point_2> holes;
  for (std::size_t l = 0; l < loops.size(); ++l) {
    if (l == outer) continue;
    std::vector<Point3> pts;
    for (std::size_t i : loops[l])
      pts.push_back(points[i]);
    Point3 inside;
    if (!point_inside_loop(pts, normal, inside)) return false;
    holes.push_back(pr(inside));
  }
  Cdt cdt;
  try {
    for (const auto& loop : loops)
      insert_loop(cdt, pr, points, loop);
  } catch (const std::exception&) {
    return false;
  }
  mark_domain(cdt, holes);
  inside_triangles(cdt, pr, tris);
  return !tris.empty();
}

bool triangulate_plane_loop(const std::vector<Point3>& loop,
                            std::vector<std::array<std::size_t, 3>>& tris) {
  tris.clear();
  const double turn = newell_normal(loop).z; // twice the signed area
  if (loop.size() < 3 || turn == 0) return false;
  std::vector<std::size_t> index(loop.size());
  for (std::size_t i = 0; i < loop.size(); ++i)
    index[i] = i;
  return triangulate_region(loop, {index}, {0, 0, turn > 0 ? 1.0 : -1.0}, tris);
}

namespace {
Point3 cross(const Point3& a, const Point3& b) {
  return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
Point3 sub(const Point3& a, const Point3& b) {
  return {a.x - b.x, a.y - b.y, a.z - b.z};
}
} // namespace

double enclosed_volume(const Plc& plc, const std::vector<FacetTriangulation>& tri) {
  double v = 0;
  for (std::size_t f = 0; f < tri.size(); ++f) {
    // A face between two solids bounds the union on neither side.
    const std::int32_t src = plc.facets[f].source;
    if (src >= 0 && plc.sources[src].solids.size() >= 2) continue;
    for (const auto& t : tri[f].triangles) {
      const Point3& a = plc.points[t[0]];
      const Point3& b = plc.points[t[1]];
      const Point3& c = plc.points[t[2]];
      const Point3 n = cross(b, c);
      v += (a.x * n.x + a.y * n.y + a.z * n.z) / 6.0;
    }
  }
  return v;
}

double total_area(const Plc& plc, const std::vector<FacetTriangulation>& tri) {
  double area = 0;
  for (const auto& ft : tri) {
    for (const auto& t : ft.triangles) {
      const Point3 n =
          cross(sub(plc.points[t[1]], plc.points[t[0]]), sub(plc.points[t[2]], plc.points[t[0]]));
      area += 0.5 * std::sqrt(n.x * n.x + n.y * n.y + n.z * n.z);
    }
  }
  return area;
}

} // namespace collarmesh::importers
