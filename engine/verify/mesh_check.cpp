// Verify: the judge of a tetrahedral mesh against its input PLC (see mesh_check.hpp). It reads
// only the PLC, the facet triangulations and the mesh; it shares with the mesher only the
// collar region's definition and CGAL's robust circumcentres (collarmesh/circumsphere.hpp).
#include "collarmesh/mesh_check.hpp"

#include "collarmesh/circumsphere.hpp"
#include "collarmesh/collar_region.hpp"

#include "kd_points.hpp"

#include <CGAL/Box_intersection_d/Box_with_info_d.h>
#include <CGAL/Exact_predicates_exact_constructions_kernel.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/box_intersection_d.h>
#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <numeric>

namespace collarmesh {

namespace {

using K = CGAL::Exact_predicates_inexact_constructions_kernel;
using EK = CGAL::Exact_predicates_exact_constructions_kernel;
using verify_detail::KPoint;
using verify_detail::KTree;

using namespace geom;

std::string str(const Point3& p) {
  return fmt::format("({:.6g}, {:.6g}, {:.6g})", p.x, p.y, p.z);
}
K::Point_3 kp(const Point3& p) {
  return {p.x, p.y, p.z};
}

// Distance from x to the closed segment ab.
double segment_distance(const Point3& x, const Point3& a, const Point3& b) {
  const Point3 ab = sub(b, a), ax = sub(x, a);
  const double l2 = dot(ab, ab);
  const double t = l2 > 0 ? std::clamp(dot(ax, ab) / l2, 0.0, 1.0) : 0;
  return dist(x, {a.x + t * ab.x, a.y + t * ab.y, a.z + t * ab.z});
}

// Distance from x to the closed triangle abc (Ericson's closest point on a triangle).
double triangle_distance(const Point3& x, const Point3& a, const Point3& b, const Point3& c) {
  const Point3 ab = sub(b, a), ac = sub(c, a), ap = sub(x, a);
  const double d1 = dot(ab, ap), d2 = dot(ac, ap);
  if (d1 <= 0 && d2 <= 0) return dist(x, a);
  const Point3 bp = sub(x, b);
  const double d3 = dot(ab, bp), d4 = dot(ac, bp);
  if (d3 >= 0 && d4 <= d3) return dist(x, b);
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) return segment_distance(x, a, b);
  const Point3 cp = sub(x, c);
  const double d5 = dot(ab, cp), d6 = dot(ac, cp);
  if (d6 >= 0 && d5 <= d6) return dist(x, c);
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) return segment_distance(x, a, c);
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && d4 - d3 >= 0 && d5 - d6 >= 0) return segment_distance(x, b, c);
  const double denom = 1 / (va + vb + vc);
  const double v = vb * denom, w = vc * denom;
  return dist(x, {a.x + ab.x * v + ac.x * w, a.y + ab.y * v + ac.y * w, a.z + ab.z * v + ac.z * w});
}

using Progress = std::function<void(const char*, std::size_t, std::size_t)>;

// Reports `done` of `total` to `progress` every 2^15 elements, so that the callback costs
// nothing measurable; the caller throttles what it prints.
void tick(const Progress& progress, const char* check, std::size_t done, std::size_t total) {
  if (progress && (done & 0x7fff) == 0) progress(check, done, total);
}

// ---- (a) Delaunay ---------------------------------------------------------------------------

void check_delaunay(const TetMesh& mesh, const KTree& tree, const Progress& progress,
                    DelaunayVerdict& v) {
  v.tets = mesh.tets.size();
  std::vector<KPoint> near;
  for (std::size_t t = 0; t < mesh.tets.size(); ++t) {
    tick(progress, "Delaunay", t, mesh.tets.size());
    const auto& c = mesh.tets[t];
    const K::Point_3 p[4] = {kp(mesh.points[c[0]]), kp(mesh.points[c[1]]), kp(mesh.points[c[2]]),
                             kp(mesh.points[c[3]])};
    if (CGAL::orientation(p[0], p[1], p[2], p[3]) == CGAL::COPLANAR) {
      if (v.flat++ == 0 && v.worst.empty())
        v.worst = fmt::format("tetrahedron {} ({} {} {} {}) is flat: its corners are coplanar", t,
                              c[0], c[1], c[2], c[3]);
      continue;
    }
    // The exact circumcenter, enclosed in CGAL's interval box: the search radius below bounds
    // the distance from the box's center to any point strictly inside the exact sphere.
    const EK::Point_3 e[4] = {{p[0].x(), p[0].y(), p[0].z()},
                              {p[1].x(), p[1].y(), p[1].z()},
                              {p[2].x(), p[2].y(), p[2].z()},
                              {p[3].x(), p[3].y(), p[3].z()}};
    const EK::Point_3 cc = CGAL::circumcenter(e[0], e[1], e[2], e[3]);
    const auto ix = CGAL::to_interval(cc.x()), iy = CGAL::to_interval(cc.y()),
               iz = CGAL::to_interval(cc.z());
    const Point3 mid{(ix.first + ix.second) / 2, (iy.first + iy.second) / 2,
                     (iz.first + iz.second) / 2};
    const double box = std::hypot(ix.second - ix.first, iy.second - iy.first, iz.second - iz.first);
    const double r = (dist(mid, mesh.points[c[0]]) + 2 * box) * (1 + 1e-12) + 1e-300;
    verify_detail::points_near(tree, mid, r, near);
    for (const KPoint& q : near) {
      if (q.id == c[0] || q.id == c[1] || q.id == c[2] || q.id == c[3]) continue;
      if (CGAL::side_of_bounded_sphere(p[0], p[1], p[2], p[3], kp(mesh.points[q.id])) !=
          CGAL::ON_BOUNDED_SIDE)
        continue;
      if (v.not_delaunay++ == 0)
        v.worst = fmt::format("tetrahedron {} ({} {} {} {}): vertex {} at {} is inside its "
                              "circumsphere (center {}, radius {:.6g})",
                              t, c[0], c[1], c[2], c[3], q.id, str(mesh.points[q.id]), str(mid),
                              dist(mid, mesh.points[c[0]]));
      break;
    }
  }
  v.fraction_not_delaunay = v.tets ? double(v.not_delaunay) / double(v.tets) : 0;
  v.holds = v.not_delaunay == 0 && v.flat == 0 && v.tets > 0;
  if (v.tets == 0) v.worst = "the mesh has no tetrahedra";
}

// ---- (b) conformity -------------------------------------------------------------------------

using Box = CGAL::Box_intersection_d::Box_with_info_d<double, 3, std::uint32_t,
                                                      CGAL::Box_intersection_d::ID_EXPLICIT>;

CGAL::Bbox_3 bbox_of(std::initializer_list<Point3> pts, double grow) {
  CGAL::Bbox_3 b;
  for (const auto& p : pts)
    b += CGAL::Bbox_3(p.x, p.y, p.z, p.x, p.y, p.z);
  return {b.xmin() - grow, b.ymin() - grow, b.zmin() - grow,
          b.xmax() + grow, b.ymax() + grow, b.zmax() + grow};
}

constexpr std::uint32_t no_tet = std::numeric_limits<std::uint32_t>::max();

// A point in a facet's plane, and the frame that takes points there.
struct Flat {
  double u, v;
};
struct FacetFrame {
  Point3 o{0, 0, 0}, n{0, 0, 1}, e1{1, 0, 0}, e2{0, 1, 0};
  FacetFrame() = default;
  FacetFrame(const Point3& origin, const Point3& normal) : o(origin), n(unit(normal)) {
    e1 = unit(cross(n, Point3{1, 0, 0}));
    if (norm(e1) < 0.5) e1 = unit(cross(n, Point3{0, 1, 0}));
    e2 = cross(n, e1);
  }
  double height(const Point3& x) const { return dot(sub(x, o), n); }
  Flat flat(const Point3& x) const { return {dot(sub(x, o), e1), dot(sub(x, o), e2)}; }
};
double signed_area(const std::array<Flat, 3>& t) {
  return ((t[1].u - t[0].u) * (t[2].v - t[0].v) - (t[1].v - t[0].v) * (t[2].u - t[0].u)) / 2;
}
// The area of the intersection of two counter-clockwise triangles: the first clipped by the
// half-planes of the second's edges (Sutherland and Hodgman).
double overlap_area(const std::array<Flat, 3>& a, const std::array<Flat, 3>& b) {
  std::vector<Flat> poly(a.begin(), a.end()), next;
  for (int k = 0; k < 3 && !poly.empty(); ++k) {
    const Flat p = b[k], q = b[(k + 1) % 3];
    auto side = [&](const Flat& x) {
      return (q.u - p.u) * (x.v - p.v) - (q.v - p.v) * (x.u - p.u);
    };
    next.clear();
    for (std::size_t i = 0; i < poly.size(); ++i) {
      const Flat& x = poly[i];
      const Flat& y = poly[(i + 1) % poly.size()];
      const double sx = side(x), sy = side(y);
      if (sx >= 0) next.push_back(x);
      if ((sx >= 0) != (sy >= 0)) {
        const double t = sx / (sx - sy);
        next.push_back({x.u + t * (y.u - x.u), x.v + t * (y.v - x.v)});
      }
    }
    poly.swap(next);
  }
  double s = 0;
  for (std::size_t i = 0; i < poly.size(); ++i) {
    const Flat& x = poly[i];
    const Flat& y = poly[(i + 1) % poly.size()];
    s += x.u * y.v - x.v * y.u;
  }
  return poly.size() < 3 ? 0 : s / 2;
}

void check_conformity(std::vector<std::vector<std::uint32_t>>& seg_vertices, const Plc& plc,
                      const std::vector<std::vector<std::array<PointId, 3>>>& tri,
                      const TetMesh& mesh, double tol, double max_error, ConformityVerdict& v) {
  const auto& P = mesh.points;
  // The mesh's faces, each once with the (one or two) tetrahedra on it, and its edges: one pass
  // each, every array reserved to its size, so that the peak is the larger pass, not their sum
  // (the check's memory was the verdict's limit: 22.6 GB on 40 million tetrahedra).
  std::vector<std::array<std::uint32_t, 3>> faces;
  std::vector<std::array<std::uint32_t, 2>> face_tets;
  {
    std::vector<std::pair<std::array<std::uint32_t, 3>, std::uint32_t>> all;
    all.reserve(4 * mesh.tets.size());
    for (std::uint32_t i = 0; i < mesh.tets.size(); ++i) {
      const auto& t = mesh.tets[i];
      for (int k = 0; k < 4; ++k) {
        std::array<std::uint32_t, 3> f{t[(k + 1) % 4], t[(k + 2) % 4], t[(k + 3) % 4]};
        std::sort(f.begin(), f.end());
        all.push_back({f, i});
      }
    }
    std::sort(all.begin(), all.end());
    std::size_t unique = 0;
    for (std::size_t i = 0; i < all.size(); ++i)
      unique += i == 0 || all[i].first != all[i - 1].first;
    faces.reserve(unique);
    face_tets.reserve(unique);
    for (std::size_t i = 0; i < all.size(); ++i) {
      if (!faces.empty() && faces.back() == all[i].first) {
        face_tets.back()[1] = all[i].second;
        continue;
      }
      faces.push_back(all[i].first);
      face_tets.push_back({all[i].second, no_tet});
    }
  }
  std::vector<std::array<std::uint32_t, 2>> edges;
  edges.reserve(6 * mesh.tets.size());
  for (const auto& t : mesh.tets)
    for (int a = 0; a < 4; ++a)
      for (int b = a + 1; b < 4; ++b)
        edges.push_back({std::min(t[a], t[b]), std::max(t[a], t[b])});
  std::sort(edges.begin(), edges.end());
  edges.erase(std::unique(edges.begin(), edges.end()), edges.end());
  edges.shrink_to_fit();

  // Facets: covered area against the area of their triangulation.
  v.facets = plc.facets.size();
  std::vector<double> covered(plc.facets.size(), 0), facet_area(plc.facets.size(), 0);
  std::vector<double> covered_plus(plc.facets.size(), 0), covered_minus(plc.facets.size(), 0);
  std::vector<Box> facet_boxes, face_boxes;
  // A facet is planar within the importer's coplanar tolerance, not exactly (polygons merged as
  // coplanar, coordinates read as floats): a point lies on it when it is within the facet's own
  // thickness of its plane (twice its corners' largest distance from that plane, for the points
  // refinement placed on planes of its triangles) or within `tol`, whichever is larger. Areas
  // are measured in the facet's plane: a mesh face counts with its part inside the facet.
  std::vector<double> facet_tol(plc.facets.size(), tol);
  std::vector<FacetFrame> frame(plc.facets.size());
  std::vector<std::vector<std::array<Flat, 3>>> flat_tri(plc.facets.size());
  for (std::uint32_t f = 0; f < plc.facets.size(); ++f) {
    CGAL::Bbox_3 b;
    if (tri[f].empty()) continue;
    frame[f] = FacetFrame(plc.points[tri[f][0][0]], plc.facets[f].normal);
    double thick = 0;
    for (const auto& t : tri[f])
      for (PointId c : t)
        thick = std::max(thick, std::fabs(frame[f].height(plc.points[c])));
    facet_tol[f] = std::max(tol, 2 * thick);
    for (const auto& t : tri[f]) {
      const Point3 &a = plc.points[t[0]], &bb = plc.points[t[1]], &c = plc.points[t[2]];
      std::array<Flat, 3> ft{frame[f].flat(a), frame[f].flat(bb), frame[f].flat(c)};
      if (signed_area(ft) < 0) std::swap(ft[1], ft[2]);
      facet_area[f] += signed_area(ft);
      flat_tri[f].push_back(ft);
      b += bbox_of({a, bb, c}, facet_tol[f]);
    }
    facet_boxes.emplace_back(b, f);
  }
  face_boxes.reserve(faces.size());
  for (std::uint32_t i = 0; i < faces.size(); ++i)
    face_boxes.emplace_back(bbox_of({P[faces[i][0]], P[faces[i][1]], P[faces[i][2]]}, tol), i);
  auto on_facet = [&](const Box& face_box, const Box& facet_box) {
    const auto& fc = faces[face_box.info()];
    const std::uint32_t f = facet_box.info();
    const FacetFrame& fr = frame[f];
    for (int k = 0; k < 3; ++k)
      if (std::fabs(fr.height(P[fc[k]])) > facet_tol[f]) return;
    // A facet planar only within its thickness can carry a layer of slivers as thin (their
    // corners on it at slightly different heights): a face counts when a tetrahedron on it is
    // not such a sliver, so that the layer counts once, at its face toward the domain. Each
    // side's count is kept too (the faces with a tetrahedron that is not flat on that side):
    // a flat layer between two regions has faces toward both, and is counted twice above.
    auto sliver = [&](std::uint32_t t) {
      for (std::uint32_t c : mesh.tets[t])
        if (std::fabs(fr.height(P[c])) > facet_tol[f]) return false;
      return true;
    };
    // The side of the facet's plane where tetrahedron t lies: its corner off the face.
    auto above = [&](std::uint32_t t) {
      double h = 0;
      for (std::uint32_t c : mesh.tets[t])
        if (c != fc[0] && c != fc[1] && c != fc[2]) h = fr.height(P[c]);
      return h > 0;
    };
    const auto& ft = face_tets[face_box.info()];
    const bool flat0 = sliver(ft[0]), flat1 = ft[1] == no_tet || sliver(ft[1]);
    if (flat0 && flat1) return;
    bool on_plus = false, on_minus = false;
    for (int k = 0; k < 2; ++k)
      if (ft[k] != no_tet && !(k == 0 ? flat0 : flat1)) (above(ft[k]) ? on_plus : on_minus) = true;
    std::array<Flat, 3> face{fr.flat(P[fc[0]]), fr.flat(P[fc[1]]), fr.flat(P[fc[2]])};
    if (signed_area(face) < 0) std::swap(face[1], face[2]);
    auto lo = [](const std::array<Flat, 3>& t, auto c) {
      return std::min({c(t[0]), c(t[1]), c(t[2])});
    };
    auto hi = [](const std::array<Flat, 3>& t, auto c) {
      return std::max({c(t[0]), c(t[1]), c(t[2])});
    };
    auto u = [](const Flat& x) { return x.u; };
    auto w = [](const Flat& x) { return x.v; };
    const double u0 = lo(face, u), u1 = hi(face, u), w0 = lo(face, w), w1 = hi(face, w);
    for (const auto& t : flat_tri[f])
      if (lo(t, u) <= u1 && u0 <= hi(t, u) && lo(t, w) <= w1 && w0 <= hi(t, w)) {
        const double a = overlap_area(face, t);
        covered[f] += a;
        if (on_plus) covered_plus[f] += a;
        if (on_minus) covered_minus[f] += a;
      }
  };
  CGAL::box_intersection_d(face_boxes.begin(), face_boxes.end(), facet_boxes.begin(),
                           facet_boxes.end(), on_facet);
  // A facet no mesh face covers at all may lie outside the meshed volume, a tetrahedron on
  // neither side (a wall between a volume hole and the outside, say): it bounds nothing of the
  // mesh. Then no tetrahedron holds any point of it; tested at its triangles' centroids.
  auto in_some_tet = [&](const Point3& x) {
    for (const auto& t : mesh.tets) {
      const K::Point_3 p[4] = {kp(P[t[0]]), kp(P[t[1]]), kp(P[t[2]]), kp(P[t[3]])};
      const auto o = CGAL::orientation(p[0], p[1], p[2], p[3]);
      if (o == CGAL::COPLANAR) continue;
      bool in = true;
      for (int k = 0; k < 4 && in; ++k) {
        K::Point_3 q[4] = {p[0], p[1], p[2], p[3]};
        q[k] = kp(x);
        in = CGAL::orientation(q[0], q[1], q[2], q[3]) != -o;
      }
      if (in) return true;
    }
    return false;
  };
  for (std::uint32_t f = 0; f < plc.facets.size(); ++f) {
    // (At most three triangles: a facet with no face on it at all is wholly inside or outside
    // unless the mesh is broken there, and each test walks all tetrahedra.)
    if (covered[f] == 0 && !tri[f].empty() &&
        std::none_of(tri[f].begin(), tri[f].begin() + long(std::min<std::size_t>(3, tri[f].size())),
                     [&](const std::array<PointId, 3>& t) {
                       const Point3 &a = plc.points[t[0]], &b = plc.points[t[1]],
                                    &c = plc.points[t[2]];
                       return in_some_tet(
                           {(a.x + b.x + c.x) / 3, (a.y + b.y + c.y) / 3, (a.z + b.z + c.z) / 3});
                     })) {
      ++v.facets_outside;
      continue;
    }
    // Covered once, or on each side where the domain meets it once (and on the other not at
    // all, or once too): a flat layer between two regions (cocircular points on two coplanar
    // facets across a segment, step/trj2_as1-ug-214.stp) is covered once from each side, and
    // twice by the faces with a tetrahedron that is not flat.
    const double area = facet_area[f];
    auto off = [&](double c) { return area > 0 ? std::fabs(c - area) / area : 1.0; };
    auto off_or_none = [&](double c) {
      return area > 0 ? std::min(std::fabs(c - area), std::fabs(c)) / area : 1.0;
    };
    double err = off(covered[f]);
    if (err > max_error) {
      const double by_plus = std::max(off(covered_plus[f]), off_or_none(covered_minus[f]));
      const double by_minus = std::max(off(covered_minus[f]), off_or_none(covered_plus[f]));
      if (std::min(by_plus, by_minus) < err) {
        err = std::min(by_plus, by_minus);
        covered[f] = by_plus <= by_minus ? covered_plus[f] : covered_minus[f];
      }
    }
    auto says = [&]() {
      return fmt::format("facet {}{}: area {:.17g}, covered by mesh faces {:.17g}", f,
                         plc.facets[f].line ? fmt::format(" (line {})", plc.facets[f].line)
                                            : std::string(),
                         facet_area[f], covered[f]);
    };
    if (err > max_error && ++v.facets_failing <= 20) v.failing_facets.push_back(says());
    if (err > v.worst_facet_error || v.worst_facet.empty()) {
      v.worst_facet_error = std::max(v.worst_facet_error, err);
      v.worst_facet = says();
    }
  }

  // Segments: covered length against their length.
  v.segments = plc.segments.size();
  std::vector<double> seg_covered(plc.segments.size(), 0);
  std::vector<Box> seg_boxes, edge_boxes;
  for (std::uint32_t s = 0; s < plc.segments.size(); ++s)
    seg_boxes.emplace_back(
        bbox_of({plc.points[plc.segments[s].a], plc.points[plc.segments[s].b]}, tol), s);
  for (std::uint32_t i = 0; i < edges.size(); ++i)
    edge_boxes.emplace_back(bbox_of({P[edges[i][0]], P[edges[i][1]]}, tol), i);
  auto on_segment = [&](const Box& edge_box, const Box& seg_box) {
    const auto& e = edges[edge_box.info()];
    const Segment& s = plc.segments[seg_box.info()];
    const Point3 &a = plc.points[s.a], &b = plc.points[s.b];
    if (segment_distance(P[e[0]], a, b) > tol || segment_distance(P[e[1]], a, b) > tol) return;
    seg_covered[seg_box.info()] += dist(P[e[0]], P[e[1]]);
    seg_vertices[seg_box.info()].push_back(e[0]);
    seg_vertices[seg_box.info()].push_back(e[1]);
  };
  CGAL::box_intersection_d(edge_boxes.begin(), edge_boxes.end(), seg_boxes.begin(), seg_boxes.end(),
                           on_segment);
  for (std::uint32_t s = 0; s < plc.segments.size(); ++s) {
    const Point3 &a = plc.points[plc.segments[s].a], &b = plc.points[plc.segments[s].b];
    if (seg_covered[s] == 0 && !in_some_tet(mid(a, b))) {
      ++v.segments_outside;
      continue;
    }
    const double len = dist(a, b);
    const double err = len > 0 ? std::fabs(seg_covered[s] - len) / len : 1;
    auto says = [&]() {
      return fmt::format("segment {} ({} to {}): length {:.17g}, covered by mesh edges {:.17g}", s,
                         str(plc.points[plc.segments[s].a]), str(plc.points[plc.segments[s].b]),
                         len, seg_covered[s]);
    };
    if (err > max_error && ++v.segments_failing <= 20) v.failing_segments.push_back(says());
    if (err > v.worst_segment_error || v.worst_segment.empty()) {
      v.worst_segment_error = std::max(v.worst_segment_error, err);
      v.worst_segment = says();
    }
  }
  v.holds = v.facets_failing == 0 && v.segments_failing == 0;
}

// ---- (c) quality ----------------------------------------------------------------------------

void report_quality(const TetMesh& mesh, double mu, double sliver_deg, const CollarRegion& region,
                    const CollarTetrahedra& in_collar, const Progress& progress, QualityReport& q) {
  const auto& P = mesh.points;
  q.mu = mu;
  q.sliver_deg = sliver_deg;
  q.collar_known = true;
  for (std::size_t t = 0; t < mesh.tets.size(); ++t) {
    tick(progress, "quality", t, mesh.tets.size());
    const auto& c = mesh.tets[t];
    const Point3 p[4] = {P[c[0]], P[c[1]], P[c[2]], P[c[3]]};
    // A flat tetrahedron has no circumsphere: its ratio is infinite; (a) counts it.
    const double ratio = CGAL::orientation(kp(p[0]), kp(p[1]), kp(p[2]), kp(p[3])) == CGAL::COPLANAR
                             ? HUGE_VAL
                             : robust_radius_edge_ratio(p[0], p[1], p[2], p[3]);
    std::size_t bin = 0;
    while (bin + 1 < q.histogram.size() && ratio >= QualityReport::bin_lows[bin + 1])
      ++bin;
    ++q.histogram[bin];
    if (ratio > mu) {
      ++q.above_mu;
      // A flat tetrahedron has no circumcentre: it is placed by its centroid, as a sliver is.
      const Point3 g = mul(0.25, add(add(p[0], p[1]), add(p[2], p[3])));
      const Point3 x = ratio == HUGE_VAL ? g : robust_circumcentre(p[0], p[1], p[2], p[3]);
      if (in_collar.contains(g, x)) {
        ++q.above_mu_in_collar;
      } else if (q.first_outside_collar.empty()) {
        q.first_outside_collar =
            fmt::format("tetrahedron {} ({} {} {} {}) at {}: radius-edge {:.6g}, "
                        "circumcentre {}",
                        t, c[0], c[1], c[2], c[3], str(p[0]), ratio, str(x));
      }
    }
    if (ratio > q.max_ratio || q.worst.empty()) {
      q.max_ratio = std::max(q.max_ratio, ratio);
      q.worst = fmt::format("tetrahedron {} ({} {} {} {}) at {}: radius-edge {:.6g}", t, c[0], c[1],
                            c[2], c[3], str(p[0]), ratio);
    }
    double least = 180;
    for (double angle : dihedral_angles_deg(p[0], p[1], p[2], p[3])) {
      least = std::min(least, angle);
      q.max_dihedral_deg = std::max(q.max_dihedral_deg, angle);
    }
    q.min_dihedral_deg = std::min(q.min_dihedral_deg, least);
    if (least < sliver_deg) {
      ++q.slivers;
      // The centroid: a sliver's circumcentre is ill-conditioned.
      const Point3 g = mul(0.25, add(add(p[0], p[1]), add(p[2], p[3])));
      if (region.contains(g)) ++q.slivers_in_collar;
    }
  }
  q.fraction_above_mu = mesh.tets.empty() ? 0 : double(q.above_mu) / double(mesh.tets.size());
}

// ---- (d) grading ----------------------------------------------------------------------------

// A feature of the PLC for lfs: a point, a segment or a facet, with the PLC points it holds.
struct Feature {
  int dim;
  std::uint32_t id;
  std::vector<PointId> points; // sorted
};

void report_grading(const Plc& plc, const std::vector<std::vector<std::array<PointId, 3>>>& tri,
                    const TetMesh& mesh, const KTree& tree, double limit, const Progress& progress,
                    GradingReport& g) {
  std::vector<Feature> features;
  for (std::uint32_t i = 0; i < plc.points.size(); ++i)
    features.push_back({0, i, {i}});
  for (std::uint32_t s = 0; s < plc.segments.size(); ++s)
    features.push_back({1,
                        s,
                        {std::min(plc.segments[s].a, plc.segments[s].b),
                         std::max(plc.segments[s].a, plc.segments[s].b)}});
  for (std::uint32_t f = 0; f < plc.facets.size(); ++f) {
    Feature ft{2, f, {}};
    for (const auto& poly : plc.facets[f].polygons)
      ft.points.insert(ft.points.end(), poly.begin(), poly.end());
    std::sort(ft.points.begin(), ft.points.end());
    ft.points.erase(std::unique(ft.points.begin(), ft.points.end()), ft.points.end());
    features.push_back(std::move(ft));
  }
  const double work = double(mesh.points.size()) * double(features.size());
  if (work > limit) {
    g.why_not = fmt::format("{} vertices x {} features is above the brute force's limit {:.3g}",
                            mesh.points.size(), features.size(), limit);
    return;
  }
  auto distance = [&](const Feature& f, const Point3& x) {
    if (f.dim == 0) return dist(x, plc.points[f.id]);
    if (f.dim == 1)
      return segment_distance(x, plc.points[plc.segments[f.id].a],
                              plc.points[plc.segments[f.id].b]);
    double best = HUGE_VAL;
    for (const auto& t : tri[f.id])
      best = std::min(best,
                      triangle_distance(x, plc.points[t[0]], plc.points[t[1]], plc.points[t[2]]));
    return best;
  };
  auto disjoint = [](const Feature& a, const Feature& b) {
    std::size_t i = 0, j = 0;
    while (i < a.points.size() && j < b.points.size()) {
      if (a.points[i] == b.points[j]) return false;
      a.points[i] < b.points[j] ? ++i : ++j;
    }
    return true;
  };
  std::vector<double> ratios;
  ratios.reserve(mesh.points.size());
  std::vector<std::pair<double, std::size_t>> d(features.size());
  for (std::size_t v = 0; v < mesh.points.size(); ++v) {
    tick(progress, "grading", v, mesh.points.size());
    const Point3& x = mesh.points[v];
    for (std::size_t k = 0; k < features.size(); ++k)
      d[k] = {distance(features[k], x), k};
    std::sort(d.begin(), d.end());
    double lfs = HUGE_VAL;
    for (std::size_t k = 1; k < d.size() && lfs == HUGE_VAL; ++k)
      for (std::size_t j = 0; j < k; ++j)
        if (disjoint(features[d[j].second], features[d[k].second])) {
          lfs = d[k].first;
          break;
        }
    if (!(lfs > 0) || lfs == HUGE_VAL) continue;
    // The nearest other vertex. (Balls of radius lfs and up, as this was, held thousands of
    // vertices each in a fine mesh: u.off's check took over 12 minutes.)
    const double nn = verify_detail::nearest_other(tree, x, std::uint32_t(v));
    if (nn == HUGE_VAL) continue;
    const double ratio = nn / lfs;
    if (ratios.empty() || ratio < g.min_ratio) {
      g.min_ratio = ratio;
      g.smallest = fmt::format("vertex {} at {}: nearest vertex {:.6g} away, lfs {:.6g}", v, str(x),
                               nn, lfs);
    }
    ratios.push_back(ratio);
  }
  if (ratios.empty()) {
    g.why_not = "no vertex with a finite, positive lfs";
    return;
  }
  g.computed = true;
  std::sort(ratios.begin(), ratios.end());
  g.max_ratio = ratios.back();
  g.median_ratio = ratios[ratios.size() / 2];
}

} // namespace

std::string MeshVerdict::summary() const {
  std::string s =
      fmt::format("(a) Delaunay: {} ({} tetrahedra, {} not Delaunay ({:.3g}%), {} flat{}{})\n",
                  delaunay.holds ? "holds" : "FAILS", delaunay.tets, delaunay.not_delaunay,
                  100 * delaunay.fraction_not_delaunay, delaunay.flat,
                  delaunay.worst.empty() ? "" : "; first: ", delaunay.worst);
  s += fmt::format("(b) conformity: {} ({} facets, {} failing{}, worst relative error {:.3g}: {}; "
                   "{} segments, {} failing{}, worst {:.3g}: {})\n",
                   conformity.holds ? "holds" : "FAILS", conformity.facets,
                   conformity.facets_failing,
                   conformity.facets_outside
                       ? fmt::format(", {} outside the meshed volume", conformity.facets_outside)
                       : std::string(),
                   conformity.worst_facet_error, conformity.worst_facet, conformity.segments,
                   conformity.segments_failing,
                   conformity.segments_outside
                       ? fmt::format(", {} outside the meshed volume", conformity.segments_outside)
                       : std::string(),
                   conformity.worst_segment_error, conformity.worst_segment);
  return s;
}

MeshVerdict check_mesh(const Plc& plc,
                       const std::vector<std::vector<std::array<PointId, 3>>>& facet_triangles,
                       const TetMesh& mesh, const MeshCheckOptions& options) {
  const auto start = std::chrono::steady_clock::now();
  MeshVerdict v;
  for (const auto& t : mesh.tets)
    for (auto i : t)
      if (i >= mesh.points.size())
        throw std::invalid_argument(fmt::format("check_mesh: vertex {} of a tetrahedron is not "
                                                "one of the mesh's {} points",
                                                i, mesh.points.size()));
  if (facet_triangles.size() != plc.facets.size())
    throw std::invalid_argument("check_mesh: one triangulation per facet is needed");
  Box3 box;
  for (const auto& p : plc.points)
    box.add(p);
  const double tol = options.on_tolerance * box.diagonal();
  KTree tree;
  verify_detail::fill(tree, mesh.points);
  check_delaunay(mesh, tree, options.progress, v.delaunay);
  if (options.progress) options.progress("conformity", 0, 0);
  std::vector<std::vector<std::uint32_t>> seg_vertices(plc.segments.size());
  check_conformity(seg_vertices, plc, facet_triangles, mesh, tol, options.max_relative_error,
                   v.conformity);
  // The collar region of this mesh: its vertices on each sharp segment, in order along it.
  std::vector<std::vector<Point3>> seg_points(plc.segments.size());
  for (std::uint32_t s = 0; s < plc.segments.size(); ++s) {
    auto& ids = seg_vertices[s];
    const Point3 &a = plc.points[plc.segments[s].a], &b = plc.points[plc.segments[s].b];
    const Point3 ab = sub(b, a);
    std::sort(ids.begin(), ids.end());
    ids.erase(std::unique(ids.begin(), ids.end()), ids.end());
    std::vector<std::pair<double, Point3>> along;
    for (auto i : ids)
      along.push_back({dot(sub(mesh.points[i], a), ab), mesh.points[i]});
    std::sort(along.begin(), along.end(),
              [](const auto& x, const auto& y) { return x.first < y.first; });
    for (const auto& [t, x] : along)
      seg_points[s].push_back(x);
    if (seg_points[s].size() < 2) seg_points[s] = {a, b};
  }
  v.quality.sharp = small_angles(plc, facet_triangles);
  const CollarRegion region = CollarRegion::of(plc, v.quality.sharp, seg_points);
  const CollarTetrahedra in_collar(region, plc, facet_triangles);
  report_quality(mesh, options.mu, options.sliver_deg, region, in_collar, options.progress,
                 v.quality);
  report_grading(plc, facet_triangles, mesh, tree, options.lfs_brute_force_limit, options.progress,
                 v.grading);
  v.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return v;
}

} // namespace collarmesh
