// Import stage (CAD): faces ruled by straight lines, tessellated in strips between rulings.
// See ruled_strips.hpp for why and what it touches.
#include "ruled_strips.hpp"

#include <BRepAdaptor_Surface.hxx>
#include <BRep_Tool.hxx>
#include <ElSLib.hxx>
#include <Geom2d_Curve.hxx>
#include <Poly_PolygonOnTriangulation.hxx>
#include <Poly_Triangulation.hxx>
#include <TopExp.hxx>
#include <TopExp_Explorer.hxx>
#include <TopoDS.hxx>
#include <TopoDS_Edge.hxx>
#include <TopoDS_Face.hxx>

#include <algorithm>
#include <cmath>
#include <set>

namespace collarmesh::importers {

/// A side of a face's triangulation on segment k of edge e: node_a is lines[e][k] (parameter
/// ta), node_b lines[e][k + 1] (tb); `pcurve` is the edge's curve on the face.
struct RuledStrips::Segment {
  int e = 0, k = 0;
  int node_a = 0, node_b = 0;
  double ta = 0, tb = 0;
  Handle(Geom2d_Curve) pcurve;
};

/// A face cut in strips: its boundary loop as two chains of triangulation nodes, both running
/// in increasing u (chain a in the loop's direction, chain b against it), with the segment
/// between each two nodes. The loop runs a[0] .. a.back(), [ruling], b.back() .. b[0],
/// [ruling], a[0]; a ruling may be absent (the chains then share their end node).
struct RuledStrips::Face {
  TopoDS_Face face;
  BRepAdaptor_Surface surface;
  std::vector<int> a, b;
  std::vector<std::uint32_t> a_pt, b_pt; // the nodes' points (of the edge polylines)
  std::vector<double> ua, ub;
  std::vector<Segment> a_seg, b_seg;
  double eps = 0; // rulings closer in u are one
};

/// A point of a chain with the added points between its nodes: a node of the triangulation, or
/// an added point (node < 0, t its edge parameter).
struct RuledStrips::ChainPoint {
  double u;
  double t;
  int node;
  std::uint32_t point;
};

namespace {

std::pair<std::uint32_t, std::uint32_t> unordered(std::uint32_t p, std::uint32_t q) {
  return {std::min(p, q), std::max(p, q)};
}

bool is_ruled(GeomAbs_SurfaceType type) {
  return type == GeomAbs_Cylinder || type == GeomAbs_Cone;
}

/// The u of the ruling through p (its angle about the axis), the one nearest `near`. The
/// triangulation's own u of a node is that of the edge's curve on the face, which may be off
/// the node's 3D point by the edge's tolerance (a circle written as a B-spline): the rulings
/// must go through the points, for the quads to be planar.
double ruling_u(const BRepAdaptor_Surface& surface, const gp_Pnt& p, double near) {
  double u = 0, v = 0;
  if (surface.GetType() == GeomAbs_Cylinder)
    ElSLib::CylinderParameters(surface.Cylinder().Position(), surface.Cylinder().Radius(), p, u, v);
  else
    ElSLib::ConeParameters(surface.Cone().Position(), surface.Cone().RefRadius(),
                           surface.Cone().SemiAngle(), p, u, v);
  const double period = 2 * M_PI;
  return u + period * std::round((near - u) / period);
}

} // namespace

RuledStrips::~RuledStrips() = default;

const std::vector<RuledStrips::Insertion>* RuledStrips::insertions(int e, int k) const {
  auto it = inserted_.find({e, k});
  return it == inserted_.end() ? nullptr : &it->second;
}

RuledStrips::RuledStrips(const TopTools_IndexedMapOfShape& faces,
                         const TopTools_IndexedMapOfShape& edges,
                         const std::vector<char>& degenerated,
                         const std::vector<std::vector<std::uint32_t>>& lines,
                         const AddPoint& add_point) {
  const int nf = faces.Extent();
  faces_.resize(nf + 1);

  // --- which faces, and their chains
  for (int f = 1; f <= nf; ++f) {
    const TopoDS_Face& face = TopoDS::Face(faces(f));
    BRepAdaptor_Surface surface(face, Standard_False);
    if (!is_ruled(surface.GetType())) continue;
    TopLoc_Location loc;
    const Handle(Poly_Triangulation)& tri = BRep_Tool::Triangulation(face, loc);
    if (tri.IsNull() || tri->NbTriangles() == 0 || !tri->HasUVNodes()) continue;

    // The sides of the triangulation on the face's edges (a seam comes twice, with two polygons).
    const TopoDS_Face forward = TopoDS::Face(face.Oriented(TopAbs_FORWARD));
    std::map<std::pair<int, int>, Segment> side_segment;
    bool usable = true;
    for (TopExp_Explorer ex(forward, TopAbs_EDGE); ex.More() && usable; ex.Next()) {
      const TopoDS_Edge& edge = TopoDS::Edge(ex.Current());
      const int e = edges.FindIndex(edge);
      const Handle(Poly_PolygonOnTriangulation)& poly =
          BRep_Tool::PolygonOnTriangulation(edge, tri, loc);
      if (e == 0 || degenerated[e] || poly.IsNull() || !poly->HasParameters() ||
          lines[e].size() != static_cast<std::size_t>(poly->NbNodes())) {
        usable = false;
        break;
      }
      double first = 0, last = 0;
      Handle(Geom2d_Curve) pcurve = BRep_Tool::CurveOnSurface(edge, forward, first, last);
      if (pcurve.IsNull()) {
        usable = false;
        break;
      }
      for (int k = 1; k < poly->NbNodes(); ++k) {
        Segment s{e,
                  k - 1,
                  poly->Node(k),
                  poly->Node(k + 1),
                  poly->Parameter(k),
                  poly->Parameter(k + 1),
                  pcurve};
        side_segment[{std::min(s.node_a, s.node_b), std::max(s.node_a, s.node_b)}] = s;
      }
    }
    if (!usable) continue;

    // The boundary: directed sides whose reverse no triangle has, one loop.
    std::set<std::pair<int, int>> sides;
    for (int t = 1; t <= tri->NbTriangles(); ++t) {
      int n[3];
      tri->Triangle(t).Get(n[0], n[1], n[2]);
      for (int i = 0; i < 3; ++i)
        sides.insert({n[i], n[(i + 1) % 3]});
    }
    std::map<int, int> next;
    for (const auto& [p, q] : sides)
      if (!sides.count({q, p}) && !next.emplace(p, q).second) usable = false;
    if (!usable || next.size() < 3) continue;
    std::vector<int> loop{next.begin()->first};
    while (loop.size() <= next.size()) {
      auto it = next.find(loop.back());
      if (it == next.end()) break;
      if (it->second == loop.front()) break;
      loop.push_back(it->second);
    }
    if (loop.size() != next.size() || next.at(loop.back()) != loop.front()) continue; // holes
    const std::size_t n = loop.size();
    std::vector<const Segment*> seg(n);
    for (std::size_t i = 0; i < n && usable; ++i) {
      const int p = loop[i], q = loop[(i + 1) % n];
      auto it = side_segment.find({std::min(p, q), std::max(p, q)});
      if (it == side_segment.end())
        usable = false;
      else
        seg[i] = &it->second;
    }
    if (!usable) continue;

    // Two u-monotone chains, with at most one ruling side between them at either end.
    std::vector<double> u(n);
    double umin = HUGE_VAL, umax = -HUGE_VAL;
    for (std::size_t i = 0; i < n; ++i) {
      u[i] = tri->UVNode(loop[i]).X();
      umin = std::min(umin, u[i]);
      umax = std::max(umax, u[i]);
    }
    if (!(umax > umin)) continue;
    const double eps = 1e-9 * (umax - umin);
    std::vector<int> sign(n);
    for (std::size_t i = 0; i < n; ++i) {
      const double du = u[(i + 1) % n] - u[i];
      sign[i] = du > eps ? 1 : du < -eps ? -1 : 0;
    }
    // Start at the first side of the increasing run.
    std::size_t start = n;
    int up_runs = 0;
    for (std::size_t i = 0; i < n; ++i)
      if (sign[i] == 1 && sign[(i + n - 1) % n] != 1) {
        start = i;
        ++up_runs;
      }
    if (up_runs != 1) continue;
    std::size_t i = start;
    std::vector<std::size_t> up, down;
    int rulings_max = 0, rulings_min = 0;
    for (; sign[i % n] == 1 && up.size() < n; ++i)
      up.push_back(i % n);
    for (; sign[i % n] == 0 && rulings_max < 2; ++i)
      ++rulings_max;
    for (; sign[i % n] == -1 && down.size() < n; ++i)
      down.push_back(i % n);
    for (; sign[i % n] == 0 && rulings_min < 2 && i % n != start; ++i)
      ++rulings_min;
    if (i % n != start || down.empty() || rulings_max > 1 || rulings_min > 1 ||
        up.size() + down.size() + rulings_max + rulings_min != n)
      continue;

    auto rec = std::make_unique<Face>();
    rec->face = face;
    rec->surface.Initialize(face, Standard_False);
    rec->eps = eps;
    const gp_Trsf trsf = loc.Transformation();
    auto node_u = [&](std::size_t s) {
      return ruling_u(rec->surface, tri->Node(loop[s]).Transformed(trsf), u[s]);
    };
    for (std::size_t s : up) {
      rec->a.push_back(loop[s]);
      rec->ua.push_back(node_u(s));
      rec->a_seg.push_back(*seg[s]);
    }
    rec->a.push_back(loop[(up.back() + 1) % n]);
    rec->ua.push_back(node_u((up.back() + 1) % n));
    // Chain b runs against the loop: from the end of the decreasing run back to its start.
    for (auto it = down.rbegin(); it != down.rend(); ++it) {
      rec->b.push_back(loop[(*it + 1) % n]);
      rec->ub.push_back(node_u((*it + 1) % n));
      rec->b_seg.push_back(*seg[*it]);
    }
    rec->b.push_back(loop[down.front()]);
    rec->ub.push_back(node_u(down.front()));
    auto points_of = [&](const std::vector<int>& nodes, const std::vector<Segment>& segs) {
      std::vector<std::uint32_t> pts;
      for (std::size_t i = 0; i < nodes.size(); ++i) {
        const Segment& s = i < segs.size() ? segs[i] : segs.back();
        pts.push_back(lines[s.e][nodes[i] == s.node_a ? s.k : s.k + 1]);
      }
      return pts;
    };
    rec->a_pt = points_of(rec->a, rec->a_seg);
    rec->b_pt = points_of(rec->b, rec->b_seg);
    faces_[f] = std::move(rec);
  }

  // --- points may be added only on edges whose faces are all planar (they are triangulated
  // anew from their loops) or cut in strips: another face's triangles would have to be split,
  // and on a curved surface a split triangle may fold.
  std::vector<char> edge_open(edges.Extent() + 1, 1);
  for (int f = 1; f <= nf; ++f) {
    const TopoDS_Face& face = TopoDS::Face(faces(f));
    if (faces_[f] || BRepAdaptor_Surface(face, Standard_False).GetType() == GeomAbs_Plane) continue;
    for (TopExp_Explorer ex(face, TopAbs_EDGE); ex.More(); ex.Next())
      edge_open[edges.FindIndex(ex.Current())] = 0;
  }

  // --- the points each chain needs at the other's rulings. Points added for one face lie on
  // the chains of others, so the faces are gone through again until none adds a point.
  struct Pending {
    std::pair<int, int> key;
    bool ascending;
    Insertion at;
    double tolerance;
  };
  // The edge parameter of a chain point on segment s.
  auto t_on = [&](const ChainPoint& p, const Segment& s) {
    if (p.node < 0) return p.t;
    auto slid = slid_.find(p.point);
    if (slid != slid_.end()) return slid->second.t;
    return p.node == s.node_a ? s.ta : s.tb;
  };
  // The parameter on segment s where the edge crosses the ruling at u (u between the ends').
  auto crossing = [&](const Segment& s, double t0, double t1, double u, double eps, double& t) {
    double lo = t0, hi = t1;
    const bool up = s.pcurve->Value(t1).X() > s.pcurve->Value(t0).X();
    for (int k = 0; k < 200; ++k) {
      const double mid = 0.5 * (lo + hi);
      if (mid == lo || mid == hi) break;
      ((s.pcurve->Value(mid).X() < u) == up ? lo : hi) = mid;
    }
    t = 0.5 * (lo + hi);
    return std::fabs(s.pcurve->Value(t).X() - u) <= 10 * eps;
  };

  // --- nodes inside an edge's polyline that lie near another chain's ruling slide along their
  // edge onto it: the two curves then share that ruling, where an added point would have cut
  // off a strip as narrow as their offset (a B-spline's node 0.04 degrees from a circle's).
  for (int f = 1; f <= nf; ++f) {
    if (!faces_[f]) continue;
    Face& face = *faces_[f];
    auto slide_chain = [&](std::vector<double>& us, const std::vector<std::uint32_t>& pts,
                           const std::vector<Segment>& segs, const std::vector<double>& other) {
      for (std::size_t i = 1; i + 1 < us.size(); ++i) {
        const Segment &before = segs[i - 1], &after = segs[i];
        const auto& line = lines[after.e];
        if (before.e != after.e || !edge_open[after.e] || pts[i] == line.front() ||
            pts[i] == line.back() || slid_.count(pts[i]))
          continue;
        const double gap = std::min(us[i] - us[i - 1], us[i + 1] - us[i]);
        auto it = std::lower_bound(other.begin(), other.end(), us[i]);
        double nearest = HUGE_VAL;
        if (it != other.end()) nearest = *it;
        if (it != other.begin() && std::fabs(*(it - 1) - us[i]) < std::fabs(nearest - us[i]))
          nearest = *(it - 1);
        const double offset = std::fabs(nearest - us[i]);
        if (!(offset > face.eps && offset < 0.25 * gap)) continue;
        // Between the neighbours' parameters on this edge.
        const double t_lo = std::min({before.ta, before.tb, after.ta, after.tb});
        const double t_hi = std::max({before.ta, before.tb, after.ta, after.tb});
        double t = 0;
        if (!crossing(after, t_lo, t_hi, nearest, face.eps, t)) continue;
        const gp_Pnt where = face.surface.Value(nearest, after.pcurve->Value(t).Y());
        slid_[pts[i]] = {t, where};
        us[i] = nearest;
      }
    };
    std::vector<double> sorted_b(face.ub), sorted_a;
    std::sort(sorted_b.begin(), sorted_b.end());
    slide_chain(face.ua, face.a_pt, face.a_seg, sorted_b);
    sorted_a = face.ua;
    std::sort(sorted_a.begin(), sorted_a.end());
    slide_chain(face.ub, face.b_pt, face.b_seg, sorted_a);
  }
  // Other faces with a slid node on their chains see it at its new u.
  for (int f = 1; f <= nf; ++f) {
    if (!faces_[f]) continue;
    Face& face = *faces_[f];
    auto update = [&](std::vector<double>& us, const std::vector<std::uint32_t>& pts) {
      for (std::size_t i = 0; i < us.size(); ++i) {
        auto it = slid_.find(pts[i]);
        if (it != slid_.end()) us[i] = ruling_u(face.surface, it->second.where, us[i]);
      }
    };
    update(face.ua, face.a_pt);
    update(face.ub, face.b_pt);
  }

  for (int round = 0; round < 4; ++round) {
    std::size_t added_this_round = 0;
    for (int f = 1; f <= nf; ++f) {
      if (!faces_[f]) continue;
      const Face& face = *faces_[f];
      std::vector<ChainPoint> ca, cb;
      std::vector<const Segment*> sa, sb;
      expand(face, true, ca, sa);
      expand(face, false, cb, sb);
      std::vector<double> rulings;
      for (const auto& p : ca)
        rulings.push_back(p.u);
      for (const auto& p : cb)
        rulings.push_back(p.u);
      std::sort(rulings.begin(), rulings.end());
      std::vector<double> merged;
      for (double r : rulings)
        if (merged.empty() || r > merged.back() + face.eps) merged.push_back(r);

      std::vector<Pending> pending;
      bool ok = true;
      auto fill = [&](const std::vector<ChainPoint>& chain,
                      const std::vector<const Segment*>& segs) {
        for (std::size_t i = 0; i + 1 < chain.size() && ok; ++i) {
          const ChainPoint &p = chain[i], &q = chain[i + 1];
          const Segment& s = *segs[i];
          if (!edge_open[s.e]) continue;
          // A ruling within a thousandth of the segment from its end is left out: the piece it
          // would cut off would be a feature of that size (two B-rep vertices a modelling
          // precision apart in u), where the unaligned zigzag is only a triangle there.
          const double close = std::max(face.eps, 1e-3 * (q.u - p.u));
          auto it = std::upper_bound(merged.begin(), merged.end(), p.u + close);
          for (; it != merged.end() && *it < q.u - close; ++it) {
            double t = 0;
            if (!crossing(s, t_on(p, s), t_on(q, s), *it, face.eps, t)) {
              ok = false;
              break;
            }
            // On the ruling through the chain's u, where the edge crosses it.
            const gp_Pnt where = face.surface.Value(*it, s.pcurve->Value(t).Y());
            const TopoDS_Edge& edge = TopoDS::Edge(edges(s.e));
            pending.push_back({{s.e, s.k}, s.ta < s.tb, {t, 0, where}, BRep_Tool::Tolerance(edge)});
          }
        }
      };
      fill(ca, sa);
      fill(cb, sb);
      if (!ok) {
        continue; // no point added for it this round; its strips zigzag where unaligned
      }
      for (auto& p : pending) {
        p.at.point = add_point(p.at.where, p.tolerance);
        auto& list = inserted_[p.key];
        auto pos =
            std::upper_bound(list.begin(), list.end(), p.at.t, [&](double t, const Insertion& x) {
              return p.ascending ? t < x.t : t > x.t;
            });
        list.insert(pos, p.at);
      }
      added_this_round += pending.size();
    }
    points_added_ += added_this_round;
    if (added_this_round == 0) break;
  }
  for (const auto& [key, list] : inserted_) {
    const auto& line = lines[key.first];
    segment_of_ends_[unordered(line[key.second], line[key.second + 1])] = {key.first, key.second,
                                                                           line[key.second]};
  }
  for (int f = 1; f <= nf; ++f)
    faces_cut_ += faces_[f] ? 1 : 0;
}

void RuledStrips::expand(const Face& face, bool chain_a, std::vector<ChainPoint>& out,
                         std::vector<const Segment*>& out_seg) const {
  const auto& nodes = chain_a ? face.a : face.b;
  const auto& pts = chain_a ? face.a_pt : face.b_pt;
  const auto& us = chain_a ? face.ua : face.ub;
  const auto& segs = chain_a ? face.a_seg : face.b_seg;
  out.clear();
  out_seg.clear();
  for (std::size_t i = 0; i < nodes.size(); ++i) {
    out.push_back({us[i], 0, nodes[i], pts[i]});
    if (i + 1 == nodes.size()) break;
    const Segment* s = &segs[i];
    out_seg.push_back(s);
    if (const auto* ins = insertions(s->e, s->k)) {
      auto add = [&](const Insertion& x) {
        out.push_back(
            {ruling_u(face.surface, x.where, s->pcurve->Value(x.t).X()), x.t, -1, x.point});
        out_seg.push_back(s);
      };
      if (s->node_a == nodes[i])
        for (const auto& x : *ins)
          add(x);
      else
        for (auto it = ins->rbegin(); it != ins->rend(); ++it)
          add(*it);
    }
  }
}

std::vector<PointTriangle> RuledStrips::strips(int f) const {
  std::vector<PointTriangle> out;
  if (f <= 0 || f >= static_cast<int>(faces_.size()) || !faces_[f]) return out;
  const Face& face = *faces_[f];
  std::vector<ChainPoint> ca, cb;
  std::vector<const Segment*> unused;
  expand(face, true, ca, unused);
  expand(face, false, cb, unused);
  std::vector<std::uint32_t> a, b;
  std::vector<double> ua, ub;
  for (const auto& p : ca) {
    a.push_back(p.point);
    ua.push_back(p.u);
  }
  for (const auto& p : cb) {
    b.push_back(p.point);
    ub.push_back(p.u);
  }
  // Zip the chains in increasing u: a quad where both have a node on one ruling, else a
  // triangle. Triangles run with the loop (a forward, b backward), as BRepMesh's did.
  auto emit = [&](std::uint32_t p, std::uint32_t q, std::uint32_t r) {
    if (p != q && q != r && r != p) out.push_back({p, q, r});
  };
  const std::size_t m = a.size() - 1, n = b.size() - 1;
  std::size_t i = 0, j = 0;
  while (i < m || j < n) {
    if (i < m && j < n && std::fabs(ua[i + 1] - ub[j + 1]) <= face.eps) {
      emit(a[i], a[i + 1], b[j + 1]);
      emit(a[i], b[j + 1], b[j]);
      ++i;
      ++j;
    } else if (j == n || (i < m && ua[i + 1] < ub[j + 1])) {
      emit(a[i], a[i + 1], b[j]);
      ++i;
    } else {
      emit(a[i], b[j + 1], b[j]);
      ++j;
    }
  }
  return out;
}

std::vector<std::pair<std::uint32_t, gp_Pnt>> RuledStrips::slid_points() const {
  std::vector<std::pair<std::uint32_t, gp_Pnt>> out;
  for (const auto& [point, slide] : slid_)
    out.emplace_back(point, slide.where);
  return out;
}

std::vector<std::uint32_t> RuledStrips::chain_points(int f) const {
  std::vector<std::uint32_t> out;
  if (f <= 0 || f >= static_cast<int>(faces_.size()) || !faces_[f]) return out;
  out = faces_[f]->a_pt;
  out.insert(out.end(), faces_[f]->b_pt.begin(), faces_[f]->b_pt.end());
  return out;
}

gp_Pnt RuledStrips::onto_surface(int f, const gp_Pnt& p) const {
  const BRepAdaptor_Surface& surface = faces_[f]->surface;
  double u = 0, v = 0;
  if (surface.GetType() == GeomAbs_Cylinder) {
    const gp_Cylinder c = surface.Cylinder();
    ElSLib::CylinderParameters(c.Position(), c.Radius(), p, u, v);
    return ElSLib::CylinderValue(u, v, c.Position(), c.Radius());
  }
  const gp_Cone c = surface.Cone();
  ElSLib::ConeParameters(c.Position(), c.RefRadius(), c.SemiAngle(), p, u, v);
  return ElSLib::ConeValue(u, v, c.Position(), c.RefRadius(), c.SemiAngle());
}

int RuledStrips::boundary_with_insertions(const std::vector<PointTriangle>& triangles,
                                          std::vector<std::vector<std::uint32_t>>& loops) const {
  loops.clear();
  if (segment_of_ends_.empty()) return 0;
  std::set<std::pair<std::uint32_t, std::uint32_t>> sides;
  for (const auto& t : triangles)
    for (int i = 0; i < 3; ++i)
      sides.insert({t[i], t[(i + 1) % 3]});
  std::map<std::uint32_t, std::uint32_t> next;
  bool touched = false;
  for (const auto& [p, q] : sides) {
    if (sides.count({q, p})) continue;
    if (!next.emplace(p, q).second) return -1; // the boundary touches itself at p
    touched = touched || segment_of_ends_.count(unordered(p, q));
  }
  if (!touched) return 0;
  std::set<std::uint32_t> done;
  for (const auto& [start, unused] : next) {
    if (done.count(start)) continue;
    std::vector<std::uint32_t> loop;
    std::uint32_t p = start;
    do {
      done.insert(p);
      loop.push_back(p);
      auto it = next.find(p);
      if (it == next.end()) return -1;
      const std::uint32_t q = it->second;
      auto s = segment_of_ends_.find(unordered(p, q));
      if (s != segment_of_ends_.end()) {
        const auto& ins = *insertions(s->second.e, s->second.k);
        if (s->second.first == p)
          for (const auto& x : ins)
            loop.push_back(x.point);
        else
          for (auto x = ins.rbegin(); x != ins.rend(); ++x)
            loop.push_back(x->point);
      }
      p = q;
    } while (p != start && loop.size() <= 2 * next.size() + points_added_);
    if (p != start) return -1;
    loops.push_back(std::move(loop));
  }
  return 1;
}

void RuledStrips::insert_into_lines(std::vector<std::vector<std::uint32_t>>& lines) const {
  // Back to front within each line, so that earlier segments' positions stay valid.
  for (auto it = inserted_.rbegin(); it != inserted_.rend(); ++it) {
    auto& line = lines[it->first.first];
    std::vector<std::uint32_t> pts;
    for (const auto& x : it->second)
      pts.push_back(x.point);
    line.insert(line.begin() + it->first.second + 1, pts.begin(), pts.end());
  }
}

} // namespace collarmesh::importers
