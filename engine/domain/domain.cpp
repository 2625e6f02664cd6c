// Domain stage: flood fill of the tetrahedra across faces on no facet (see domain.hpp). It reads
// the tetrahedralization and the PLC; it inserts nothing.
#include "collarmesh/domain.hpp"

#include "collarmesh/geometry.hpp"

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <deque>
#include <iterator>
#include <limits>
#include <map>
#include <stdexcept>

namespace collarmesh {

namespace {

using K = CGAL::Exact_predicates_inexact_constructions_kernel;
using delaunay::VertexKind;
using namespace geom;

K::Point_3 kp(const Point3& p) {
  return {p.x, p.y, p.z};
}

} // namespace

FacetMembership::FacetMembership(const Plc& plc,
                                 const std::vector<std::vector<std::array<PointId, 3>>>& tri)
    : plc_(plc), tri_(tri), point_facets_(plc.points.size()), segment_facets_(plc.segments.size()),
      single_(plc.facets.size()) {
  if (tri.size() != plc.facets.size())
    throw std::invalid_argument("FacetMembership: one triangulation per facet is needed");
  const auto segment_of = segment_index(plc);
  for (std::uint32_t f = 0; f < plc.facets.size(); ++f) {
    single_[f] = {f};
    for (const auto& poly : plc.facets[f].polygons)
      for (std::size_t i = 0; i < poly.size(); ++i) {
        point_facets_[poly[i]].push_back(f);
        if (poly.size() < 2) continue;
        const PointId a = poly[i], b = poly[(i + 1) % poly.size()];
        const auto it = segment_of.find({std::min(a, b), std::max(a, b)});
        if (it != segment_of.end()) segment_facets_[it->second].push_back(f);
      }
  }
  for (auto* lists : {&point_facets_, &segment_facets_})
    for (auto& l : *lists) {
      std::sort(l.begin(), l.end());
      l.erase(std::unique(l.begin(), l.end()), l.end());
    }

  convex_.assign(plc.facets.size(), 0);
  drop_.assign(plc.facets.size(), 2);
  boundary_.resize(plc.facets.size());
  for (std::uint32_t f = 0; f < plc.facets.size(); ++f) {
    const Point3& n = plc.facets[f].normal;
    const double ax = std::abs(n.x), ay = std::abs(n.y), az = std::abs(n.z);
    drop_[f] = ax >= ay && ax >= az ? 0 : (ay >= az ? 1 : 2);
    // The boundary: edges of one triangle only; a corner's angle: the sum of its triangles'.
    std::vector<std::pair<PointId, PointId>> edges;
    std::vector<std::pair<PointId, double>> angles;
    for (const auto& t : tri[f])
      for (int k = 0; k < 3; ++k) {
        const PointId a = t[k], b = t[(k + 1) % 3], c = t[(k + 2) % 3];
        edges.push_back({std::min(a, b), std::max(a, b)});
        const Point3 u = sub(plc.points[b], plc.points[a]), w = sub(plc.points[c], plc.points[a]);
        angles.push_back({a, std::acos(std::clamp(dot(u, w) / (norm(u) * norm(w)), -1.0, 1.0))});
      }
    std::sort(edges.begin(), edges.end());
    std::sort(angles.begin(), angles.end());
    std::vector<PointId> corners;
    for (std::size_t i = 0; i < edges.size();) {
      std::size_t j = i + 1;
      while (j < edges.size() && edges[j] == edges[i])
        ++j;
      if (j - i == 1) {
        const auto [a, b] = edges[i];
        const auto it = segment_of.find({a, b});
        boundary_[f].push_back({a, b, it == segment_of.end() ? -1 : std::int32_t(it->second)});
        corners.push_back(a);
        corners.push_back(b);
      }
      i = j;
    }
    std::sort(corners.begin(), corners.end());
    corners.erase(std::unique(corners.begin(), corners.end()), corners.end());
    // Convex: one piece (as many corners as boundary edges, which one loop has, is not enough
    // for two loops; the angle sum of one loop is (k - 2) pi, of more loops or holes larger) and
    // every corner's angle below pi. A straight corner counts as not convex: the slower test
    // is then exact all the same.
    double sum = 0;
    bool below_pi = true;
    for (std::size_t i = 0; i < angles.size();) {
      std::size_t j = i;
      double a = 0;
      for (; j < angles.size() && angles[j].first == angles[i].first; ++j)
        a += angles[j].second;
      if (std::binary_search(corners.begin(), corners.end(), angles[i].first)) {
        sum += a;
        if (!(a < M_PI - 1e-9)) below_pi = false;
      }
      i = j;
    }
    const double k = double(corners.size());
    convex_[f] = below_pi && corners.size() == boundary_[f].size() &&
                 std::abs(sum - (k - 2) * M_PI) < 1e-6 * k;
  }
  grid_.resize(plc.facets.size());
  for (std::uint32_t f = 0; f < plc.facets.size(); ++f)
    if (tri[f].size() > kGridAbove) build_grid(f);
}

namespace {
std::array<double, 2> dropped(int d, const Point3& p) {
  return d == 0 ? std::array<double, 2>{p.y, p.z}
                : (d == 1 ? std::array<double, 2>{p.z, p.x} : std::array<double, 2>{p.x, p.y});
}
// The bucket of coordinate a on an axis of m buckets of side `size` from o, clamped to the
// grid (in doubles, so that a point far off it does not overflow an int).
int bucket_of(double a, double o, double size, int m) {
  return int(std::clamp(std::floor((a - o) / size), 0.0, double(m - 1)));
}
} // namespace

void FacetMembership::build_grid(std::uint32_t f) {
  TriangleGrid& g = grid_[f];
  const auto& tris = tri_[f];
  const int d = drop_[f];
  double lo[2] = {std::numeric_limits<double>::max(), std::numeric_limits<double>::max()};
  double hi[2] = {-lo[0], -lo[1]};
  for (const auto& t : tris)
    for (PointId p : t) {
      const auto q = dropped(d, plc_.points[p]);
      for (int i = 0; i < 2; ++i)
        lo[i] = std::min(lo[i], q[i]), hi[i] = std::max(hi[i], q[i]);
    }
  g.origin = plc_.points[tris[0][0]];
  g.normal = unit(plc_.facets[f].normal);
  double stray = 0;
  for (const auto& t : tris)
    for (PointId p : t)
      stray = std::max(stray, std::abs(dot(g.normal, sub(plc_.points[p], g.origin))));
  const double diag = std::hypot(hi[0] - lo[0], hi[1] - lo[1]);
  // The test projects x on each triangle's own plane, which strays from the facet's by rounding
  // and the coplanar merge; its barycentric tolerance (1e-12) reaches a little past the edges.
  g.slack = 4 * stray + 1e-6 * diag;
  const int n = int(std::ceil(std::sqrt(double(tris.size()))));
  g.size = std::max(hi[0] - lo[0], hi[1] - lo[1]) / n;
  if (!(g.size > 0)) return; // degenerate: no grid, every triangle is tested
  g.x0 = lo[0], g.y0 = lo[1];
  g.nx = std::max(1, int(std::ceil((hi[0] - lo[0]) / g.size)));
  g.ny = std::max(1, int(std::ceil((hi[1] - lo[1]) / g.size)));
  std::vector<std::vector<std::uint32_t>> buckets(std::size_t(g.nx) * std::size_t(g.ny));
  for (std::uint32_t k = 0; k < tris.size(); ++k) {
    const auto q0 = dropped(d, plc_.points[tris[k][0]]);
    double tl[2] = {q0[0], q0[1]}, th[2] = {q0[0], q0[1]};
    for (int c = 1; c < 3; ++c) {
      const auto q = dropped(d, plc_.points[tris[k][c]]);
      for (int i = 0; i < 2; ++i)
        tl[i] = std::min(tl[i], q[i]), th[i] = std::max(th[i], q[i]);
    }
    const int i0 = bucket_of(tl[0] - g.slack, g.x0, g.size, g.nx);
    const int i1 = bucket_of(th[0] + g.slack, g.x0, g.size, g.nx);
    const int j0 = bucket_of(tl[1] - g.slack, g.y0, g.size, g.ny);
    const int j1 = bucket_of(th[1] + g.slack, g.y0, g.size, g.ny);
    for (int i = i0; i <= i1; ++i)
      for (int j = j0; j <= j1; ++j)
        buckets[std::size_t(j) * std::size_t(g.nx) + std::size_t(i)].push_back(k);
  }
  g.first.assign(1, 0);
  for (const auto& b : buckets) {
    g.items.insert(g.items.end(), b.begin(), b.end());
    g.first.push_back(std::uint32_t(g.items.size()));
  }
}

// Whether an edge of f's boundary enters the open triangle `face`, in f's plane dropped to 2D
// (dropping a coordinate keeps the doubles, so the predicates are exact on what they see). An
// open triangle and a segment are apart exactly when the segment's line or one of the
// triangle's edge lines has them on its two closed sides. A boundary edge with an end at a
// corner of the face (an input point) enters it when it leaves that corner into the face's angle
// there; one through a corner that is a vertex on its segment is skipped: such a corner lies
// on the edge only up to rounding.
bool FacetMembership::boundary_enters(std::uint32_t f, const delaunay::Delaunay& dt,
                                      const std::array<delaunay::VertexId, 3>& face) const {
  using P2 = K::Point_2;
  const int d = drop_[f];
  auto flat = [d](const Point3& p) {
    const auto q = dropped(d, p);
    return P2(q[0], q[1]);
  };
  const P2 t[3] = {flat(dt.point(face[0])), flat(dt.point(face[1])), flat(dt.point(face[2]))};
  const auto o = CGAL::orientation(t[0], t[1], t[2]);
  if (o == CGAL::COLLINEAR) return false;
  const double lo_x = std::min({t[0].x(), t[1].x(), t[2].x()});
  const double hi_x = std::max({t[0].x(), t[1].x(), t[2].x()});
  const double lo_y = std::min({t[0].y(), t[1].y(), t[2].y()});
  const double hi_y = std::max({t[0].y(), t[1].y(), t[2].y()});
  delaunay::VertexInfo in[3];
  for (int k = 0; k < 3; ++k)
    in[k] = dt.info(face[k]);
  for (const BoundaryEdge& e : boundary_[f]) {
    const P2 p = flat(plc_.points[e.p]), q = flat(plc_.points[e.q]);
    // A corner that is a vertex on the edge's segment lies on it only up to rounding: the edge
    // is skipped.
    bool at_corner = false;
    for (const auto& i : in)
      at_corner = at_corner ||
                  (i.kind == VertexKind::on_segment && e.segment >= 0 && i.feature == e.segment);
    if (at_corner) continue;
    for (int k = 0; k < 3 && !at_corner; ++k) {
      if (in[k].kind != VertexKind::input_point) continue;
      const PointId id = PointId(in[k].feature);
      if (id != e.p && id != e.q) continue;
      // The edge starts at this corner, exactly: it enters the face when it leaves the corner
      // into the face's angle there (a flat cell's face across the rim of a hole, its corner on
      // the rim: Domain.FlatCellStraddlingAHoleRimIsNoWall).
      at_corner = true;
      const P2& other = id == e.p ? q : p;
      if ((id == e.p ? p : q) != t[k]) break; // not where the PLC has it: skipped
      const P2 &b = t[(k + 1) % 3], &c = t[(k + 2) % 3];
      if (CGAL::orientation(t[k], b, other) == o && CGAL::orientation(t[k], other, c) == o)
        return true;
    }
    if (at_corner) continue;
    if (std::max(p.x(), q.x()) < lo_x || std::min(p.x(), q.x()) > hi_x ||
        std::max(p.y(), q.y()) < lo_y || std::min(p.y(), q.y()) > hi_y)
      continue;
    bool left = false, right = false;
    for (const P2& v : t) {
      const auto s = CGAL::orientation(p, q, v);
      left = left || s == CGAL::LEFT_TURN;
      right = right || s == CGAL::RIGHT_TURN;
    }
    if (!(left && right)) continue;
    bool apart = false;
    for (int k = 0; k < 3 && !apart; ++k) {
      const P2 &u = t[k], &w = t[(k + 1) % 3];
      apart = CGAL::orientation(u, w, p) != o && CGAL::orientation(u, w, q) != o;
    }
    if (!apart) return true;
  }
  return false;
}

const std::vector<std::uint32_t>& FacetMembership::facets_of(const delaunay::VertexInfo& in) const {
  switch (in.kind) {
  case VertexKind::input_point:
    return point_facets_.at(in.feature);
  case VertexKind::on_segment:
    return segment_facets_.at(in.feature);
  case VertexKind::collar_point:
  case VertexKind::on_facet:
    return single_.at(in.feature);
  case VertexKind::free:
    break;
  }
  return none_;
}

bool FacetMembership::inside_facet(std::uint32_t f, const Point3& x) const {
  auto inside = [&](const std::array<PointId, 3>& t) {
    return inside_triangle(x, plc_.points[t[0]], plc_.points[t[1]], plc_.points[t[2]]);
  };
  const TriangleGrid& g = grid_[f];
  if (g.nx == 0) return std::any_of(tri_[f].begin(), tri_[f].end(), inside);
  // x's projection on the plane lies within x's distance from it of x's own 2D point.
  const double reach = 1.01 * std::abs(dot(g.normal, sub(x, g.origin))) + g.slack;
  const auto q = dropped(drop_[f], x);
  const double a0 = q[0] - reach, a1 = q[0] + reach, b0 = q[1] - reach, b1 = q[1] + reach;
  if (!(a1 >= g.x0 && b1 >= g.y0 && a0 < g.x0 + g.nx * g.size && b0 < g.y0 + g.ny * g.size))
    return false; // off the grid, or NaN
  const int i0 = bucket_of(a0, g.x0, g.size, g.nx), i1 = bucket_of(a1, g.x0, g.size, g.nx);
  const int j0 = bucket_of(b0, g.y0, g.size, g.ny), j1 = bucket_of(b1, g.y0, g.size, g.ny);
  for (int j = j0; j <= j1; ++j)
    for (int i = i0; i <= i1; ++i) {
      const std::size_t b = std::size_t(j) * std::size_t(g.nx) + std::size_t(i);
      for (std::uint32_t k = g.first[b]; k < g.first[b + 1]; ++k)
        if (inside(tri_[f][g.items[k]])) return true;
    }
  return false;
}

std::int32_t FacetMembership::facet_of_face(const delaunay::Delaunay& dt, delaunay::VertexId a,
                                            delaunay::VertexId b, delaunay::VertexId c) const {
  const auto& fa = facets_of(dt.info(a));
  if (fa.empty()) return -1;
  const auto& fb = facets_of(dt.info(b));
  const auto& fc = facets_of(dt.info(c));
  const Point3 &pa = dt.point(a), &pb = dt.point(b), &pc = dt.point(c);
  const Point3 g{(pa.x + pb.x + pc.x) / 3, (pa.y + pb.y + pc.y) / 3, (pa.z + pb.z + pc.z) / 3};
  for (std::uint32_t f : fa)
    if (std::binary_search(fb.begin(), fb.end(), f) &&
        std::binary_search(fc.begin(), fc.end(), f) && inside_facet(f, g) &&
        (convex_[f] || !boundary_enters(f, dt, {a, b, c})))
      return std::int32_t(f);
  return -1;
}

FlatCell FacetMembership::flat_on_facet(const delaunay::Delaunay& dt,
                                        const delaunay::CellVertices& c,
                                        std::uint32_t* facet) const {
  FlatCell flat = FlatCell::none;
  const auto& f0 = facets_of(dt.info(c[0]));
  for (std::uint32_t f : f0) {
    bool all = true;
    for (int k = 1; k < 4 && all; ++k) {
      const auto& fk = facets_of(dt.info(c[k]));
      all = std::binary_search(fk.begin(), fk.end(), f);
    }
    if (!all) continue;
    if (facet != nullptr) *facet = f;
    // Four corners on f and a centroid outside it: flat across a hole or a notch of f, which is
    // no wall (pinion_small.off: such cells over the bore's opening sealed the bore's air in).
    const Point3 &p = dt.point(c[0]), &q = dt.point(c[1]), &r = dt.point(c[2]), &s = dt.point(c[3]);
    if (inside_facet(f, mul(0.25, add(add(p, q), add(r, s))))) return FlatCell::wall;
    flat = FlatCell::across;
  }
  return flat;
}

DomainReport tag_domain(delaunay::Delaunay& dt, const Plc& plc,
                        const std::vector<std::vector<std::array<PointId, 3>>>& tri,
                        std::vector<std::int32_t>& regions, TetMesh* mesh_out) {
  DomainReport rep;
  TetMesh mesh = classify_domain(dt, plc, tri, &rep);
  regions.clear();
  std::map<std::int32_t, std::uint32_t> tag_of;
  // classify_domain keeps the cells of dt.cells() in their order, and for_each_cell visits them
  // in that order: one pass tags them. A search per kept tetrahedron (set_cell_tag) walks a
  // corner's star, and on mpi.off, whose nearly coplanar faces give vertices of huge degree, that
  // ran for more than 5 minutes.
  std::size_t next = 0;
  dt.for_each_cell([&](const delaunay::CellVertices& c, std::uint32_t& tag) {
    tag = 0;
    if (next == mesh.tets.size() || c != mesh.tets[next]) return;
    const auto r = mesh.tet_region[next++];
    auto it = tag_of.find(r);
    if (it == tag_of.end()) {
      regions.push_back(r);
      it = tag_of.emplace(r, std::uint32_t(regions.size())).first;
    }
    tag = it->second;
  });
  if (next != mesh.tets.size())
    throw std::logic_error("collarmesh::tag_domain: the domain's tetrahedra are not the cells in "
                           "their order");
  if (mesh_out != nullptr) *mesh_out = std::move(mesh);
  return rep;
}

TetMesh classify_domain(const delaunay::Delaunay& dt, const Plc& plc,
                        const std::vector<std::vector<std::array<PointId, 3>>>& tri,
                        DomainReport* report) {
  DomainReport local;
  DomainReport& rep = report ? *report : local;
  rep = DomainReport{};
  if (tri.size() != plc.facets.size())
    throw std::invalid_argument("classify_domain: one triangulation per facet is needed");

  const FacetMembership member(plc, tri);

  // Cells, and the triangulation's adjacency between them, which becomes the adjacency across
  // faces on no facet (kNone for the rest); hull faces on no facet lead outside.
  const std::vector<delaunay::CellVertices> cells = dt.cells();
  constexpr std::uint32_t kNone = delaunay::none;
  std::vector<std::array<std::uint32_t, 4>> across = dt.cell_neighbours();
  std::vector<char> touches_hull(cells.size(), 0);
  struct FacetFace {
    std::array<std::uint32_t, 3> v;
    std::int32_t facet;
    std::uint32_t c0, c1; // c1 == c0 on the hull
  };
  std::vector<FacetFace> facet_faces;
  // A tetrahedron flat on a facet (four corners on it) has no volume and is not kept, but it is
  // no wall either: each of its faces is a passage or not by itself, as any face is. Such a cell
  // can straddle the facet's boundary, part over the facet and part over a hole or notch of it
  // (a bore's rim, whose points the collar makes cocircular): as a wall it sealed the bores of
  // bug32596_abc_0_13.step, whose air then counted as inside (6.3% of the volume). Kept, one
  // across a notch, walled in by flat cells on the facet, was a region of its own on
  // pinion_small.off, with an edge along a segment that skipped a vertex on it.
  std::vector<FlatCell> flat(cells.size());
  for (std::uint32_t c = 0; c < cells.size(); ++c)
    flat[c] = member.flat_on_facet(dt, cells[c]);
  // A face with collinear corners (of a flat cell) has no area to pass through, and its
  // centroid, on a segment of the facet's boundary, may round to either side.
  auto no_area = [&](const std::array<std::uint32_t, 3>& v) {
    return CGAL::collinear(kp(dt.point(v[0])), kp(dt.point(v[1])), kp(dt.point(v[2])));
  };
  // Each face once: from the cell of lower index, or from its only cell on the hull. The faces
  // that are no passage are cut from `across` after the pass, which reads it (bit k of
  // closed[c]: the face opposite corner k).
  std::vector<std::uint8_t> closed(cells.size(), 0);
  for (std::uint32_t c0 = 0; c0 < cells.size(); ++c0)
    for (int k = 0; k < 4; ++k) {
      const std::uint32_t n = across[c0][k];
      if (n != kNone && n < c0) continue;
      std::array<std::uint32_t, 3> v{cells[c0][(k + 1) % 4], cells[c0][(k + 2) % 4],
                                     cells[c0][(k + 3) % 4]};
      std::sort(v.begin(), v.end());
      const std::uint32_t c1 = n == kNone ? c0 : n;
      const std::int32_t f = member.facet_of_face(dt, v[0], v[1], v[2]);
      bool passage = false;
      if (f >= 0) {
        facet_faces.push_back({v, f, c0, c1});
      } else if ((flat[c0] != FlatCell::none || flat[c1] != FlatCell::none) && no_area(v)) {
        // no passage
      } else if (c1 == c0) {
        touches_hull[c0] = 1;
      } else {
        passage = true;
      }
      if (passage || n == kNone) continue;
      closed[c0] |= std::uint8_t(1u << k);
      for (int j = 0; j < 4; ++j)
        if (across[n][j] == c0) closed[n] |= std::uint8_t(1u << j);
    }
  for (std::uint32_t c = 0; c < cells.size(); ++c)
    for (int k = 0; k < 4; ++k)
      if (closed[c] & (1u << k)) across[c][k] = kNone;
  closed = {};
  // In the order of their corners, as the output lists them.
  std::sort(facet_faces.begin(), facet_faces.end(),
            [](const FacetFace& a, const FacetFace& b) { return a.v < b.v; });
  rep.facet_faces = facet_faces.size();

  // Components.
  std::vector<std::int32_t> component(cells.size(), -1);
  std::vector<char> component_outside;
  for (std::uint32_t s = 0; s < cells.size(); ++s) {
    if (component[s] >= 0) continue;
    const auto id = std::int32_t(component_outside.size());
    component_outside.push_back(0);
    std::deque<std::uint32_t> q{s};
    component[s] = id;
    while (!q.empty()) {
      const std::uint32_t c = q.front();
      q.pop_front();
      if (touches_hull[c]) component_outside[id] = 1;
      for (std::uint32_t n : across[c])
        if (n != kNone && component[n] < 0) component[n] = id, q.push_back(n);
    }
  }
  rep.components = component_outside.size();
  if (!plc.expects_volume) std::fill(component_outside.begin(), component_outside.end(), 0);

  // The cell holding a point (on its boundary counts), by exact orientation tests.
  auto cell_holding = [&](const Point3& x) -> std::int32_t {
    for (std::uint32_t c = 0; c < cells.size(); ++c) {
      const K::Point_3 p[4] = {kp(dt.point(cells[c][0])), kp(dt.point(cells[c][1])),
                               kp(dt.point(cells[c][2])), kp(dt.point(cells[c][3]))};
      bool in = true;
      for (int k = 0; k < 4 && in; ++k) {
        K::Point_3 q[4] = {p[0], p[1], p[2], p[3]};
        q[k] = kp(x);
        in = CGAL::orientation(q[0], q[1], q[2], q[3]) != CGAL::NEGATIVE;
      }
      if (in) return std::int32_t(c);
    }
    return -1;
  };
  std::vector<char> component_hole(rep.components, 0);
  for (const auto& h : plc.holes) {
    const auto c = cell_holding(h);
    if (c >= 0) component_hole[component[c]] = 1;
  }
  // Regions: seeds first, then the unseeded components in order.
  std::vector<std::int64_t> region(rep.components, std::numeric_limits<std::int64_t>::min());
  std::int64_t next = 0;
  for (const auto& seed : plc.regions) {
    const auto c = cell_holding(seed.at);
    if (c < 0 || component_outside[component[c]] || component_hole[component[c]]) {
      ++rep.seeds_outside;
      continue;
    }
    region[component[c]] = std::int64_t(std::llround(seed.attribute));
    next = std::max(next, region[component[c]] + 1);
  }
  // Every region of material seeded (CAD solids): the cavity of an inner shell is no region.
  if (plc.seeds_every_region && rep.seeds_outside == 0)
    for (std::size_t id = 0; id < rep.components; ++id)
      if (!component_outside[id] && !component_hole[id] &&
          region[id] == std::numeric_limits<std::int64_t>::min()) {
        component_hole[id] = 1;
        ++rep.voids;
      }

  TetMesh mesh;
  mesh.format = "collarmesh";
  mesh.points.reserve(dt.size());
  for (delaunay::VertexId v = 0; v < dt.size(); ++v)
    mesh.points.push_back(dt.point(v));
  std::vector<char> kept(cells.size(), 0);
  std::vector<char> seen_region(rep.components, 0);
  for (std::uint32_t c = 0; c < cells.size(); ++c) {
    const auto id = component[c];
    if (flat[c] != FlatCell::none) {
      ++rep.flat_on_facet;
      continue;
    }
    if (component_outside[id]) {
      ++rep.outside;
      continue;
    }
    if (component_hole[id]) {
      ++rep.in_holes;
      continue;
    }
    if (region[id] == std::numeric_limits<std::int64_t>::min()) region[id] = next++;
    seen_region[id] = 1;
    kept[c] = 1;
    mesh.tets.push_back({cells[c][0], cells[c][1], cells[c][2], cells[c][3]});
    mesh.tet_region.push_back(std::int32_t(region[id]));
  }
  rep.kept = mesh.tets.size();
  rep.regions = std::size_t(std::count(seen_region.begin(), seen_region.end(), 1));
  for (const auto& ff : facet_faces)
    if (kept[ff.c0] || kept[ff.c1]) {
      mesh.triangles.push_back(ff.v);
      mesh.triangle_marker.push_back(plc.facets[ff.facet].marker);
    }
  return mesh;
}

} // namespace collarmesh
