// Import stage (CAD): faces ruled by straight lines, tessellated in strips between rulings.
// See ruled_strips.hpp for why and what it touches.
#include "ruled_strips.hpp"

#include "facet_triangulation.hpp"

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
#include <gp_Pnt2d.hxx>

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

/// A u-monotone run of a face's boundary loop: triangulation nodes in increasing u, with the
/// segment between each two. `forward`: the loop runs through it in increasing u.
struct RuledStrips::Chain {
  std::vector<int> nodes;
  std::vector<std::uint32_t> pts; // the nodes' points (of the edge polylines)
  std::vector<double> us, vs;     // u of the nodes' rulings; v of their UV nodes (for order)
  std::vector<Segment> segs;
  bool forward = true;
};

/// A face cut in strips: its boundary loop as u-monotone chains, in the loop's order, with at
/// most one ruling side between two (none where the loop turns back at a node). Two chains
/// (chain a forward, chain b against the loop: the loop runs a[0] .. a.back(), [ruling],
/// b.back() .. b[0], [ruling], a[0]) are zipped in one strip; more (a notch cut into the
/// face) are paired in slabs between the u at which chains end.
struct RuledStrips::Face {
  TopoDS_Face face;
  BRepAdaptor_Surface surface;
  std::vector<Chain> chains;
  double eps = 0; // rulings closer in u are one
};

/// A point of a chain with the added points between its nodes: a node of the triangulation, or
/// an added point (node < 0, t its edge parameter).
struct RuledStrips::ChainPoint {
  double u;
  double t;
  int node;
  std::uint32_t point;
  double v = 0; // for the order of chains in a slab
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

    // u-monotone runs, with at most one ruling side between two.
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
    // Start at the first side of an increasing run.
    std::size_t start = n;
    for (std::size_t i = 0; i < n && start == n; ++i)
      if (sign[i] == 1 && sign[(i + n - 1) % n] != 1) start = i;
    if (start == n) continue;
    std::vector<std::pair<int, std::vector<std::size_t>>> runs; // (sign, sides in loop order)
    for (std::size_t k = 0, zeros = 0; k < n && usable; ++k) {
      const std::size_t i = (start + k) % n;
      if (sign[i] == 0) {
        usable = ++zeros <= 1;
        continue;
      }
      if (runs.empty() || zeros > 0 || runs.back().first != sign[i]) runs.push_back({sign[i], {}});
      runs.back().second.push_back(i);
      zeros = 0;
    }
    std::size_t ups = 0;
    for (const auto& r : runs)
      ups += r.first == 1;
    if (!usable || ups == 0 || ups == runs.size()) continue;

    auto rec = std::make_unique<Face>();
    rec->face = face;
    rec->surface.Initialize(face, Standard_False);
    rec->eps = eps;
    const gp_Trsf trsf = loc.Transformation();
    auto add_node = [&](Chain& c, std::size_t s) {
      c.nodes.push_back(loop[s]);
      c.us.push_back(ruling_u(rec->surface, tri->Node(loop[s]).Transformed(trsf), u[s]));
      c.vs.push_back(tri->UVNode(loop[s]).Y());
    };
    for (const auto& [run_sign, sides] : runs) {
      Chain c;
      c.forward = run_sign == 1;
      if (c.forward) {
        for (std::size_t s : sides) {
          add_node(c, s);
          c.segs.push_back(*seg[s]);
        }
        add_node(c, (sides.back() + 1) % n);
      } else {
        // Against the loop: from the end of the decreasing run back to its start.
        for (auto it = sides.rbegin(); it != sides.rend(); ++it) {
          add_node(c, (*it + 1) % n);
          c.segs.push_back(*seg[*it]);
        }
        add_node(c, sides.front());
      }
      for (std::size_t i = 0; i < c.nodes.size(); ++i) {
        const Segment& sg = i < c.segs.size() ? c.segs[i] : c.segs.back();
        c.pts.push_back(lines[sg.e][c.nodes[i] == sg.node_a ? sg.k : sg.k + 1]);
      }
      rec->chains.push_back(std::move(c));
    }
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
    // Each chain against the rulings of the others (two: a against b, then b against a).
    for (std::size_t c = 0; c < face.chains.size(); ++c) {
      std::vector<double> others;
      for (std::size_t d = 0; d < face.chains.size(); ++d)
        if (d != c) others.insert(others.end(), face.chains[d].us.begin(), face.chains[d].us.end());
      std::sort(others.begin(), others.end());
      Chain& ch = face.chains[c];
      slide_chain(ch.us, ch.pts, ch.segs, others);
    }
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
    for (Chain& c : face.chains)
      update(c.us, c.pts);
  }

  for (int round = 0; round < 4; ++round) {
    std::size_t added_this_round = 0;
    for (int f = 1; f <= nf; ++f) {
      if (!faces_[f]) continue;
      const Face& face = *faces_[f];
      std::vector<std::vector<ChainPoint>> cp(face.chains.size());
      std::vector<std::vector<const Segment*>> cs(face.chains.size());
      std::vector<double> rulings;
      for (std::size_t c = 0; c < face.chains.size(); ++c) {
        expand(face.chains[c], face.surface, cp[c], cs[c]);
        for (const auto& p : cp[c])
          rulings.push_back(p.u);
      }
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
      for (std::size_t c = 0; c < face.chains.size(); ++c)
        fill(cp[c], cs[c]);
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
  for (int f = 1; f <= nf; ++f) {
    faces_cut_ += faces_[f] ? 1 : 0;
    faces_notched_ += faces_[f] && faces_[f]->chains.size() > 2 ? 1 : 0;
  }
}

void RuledStrips::expand(const Chain& chain, const BRepAdaptor_Surface& surface,
                         std::vector<ChainPoint>& out, std::vector<const Segment*>& out_seg) const {
  out.clear();
  out_seg.clear();
  for (std::size_t i = 0; i < chain.nodes.size(); ++i) {
    out.push_back({chain.us[i], 0, chain.nodes[i], chain.pts[i], chain.vs[i]});
    if (i + 1 == chain.nodes.size()) break;
    const Segment* s = &chain.segs[i];
    out_seg.push_back(s);
    if (const auto* ins = insertions(s->e, s->k)) {
      auto add = [&](const Insertion& x) {
        const gp_Pnt2d uv = s->pcurve->Value(x.t);
        out.push_back({ruling_u(surface, x.where, uv.X()), x.t, -1, x.point, uv.Y()});
        out_seg.push_back(s);
      };
      if (s->node_a == chain.nodes[i])
        for (const auto& x : *ins)
          add(x);
      else
        for (auto it = ins->rbegin(); it != ins->rend(); ++it)
          add(*it);
    }
  }
}

namespace {

using Emit = RuledStrips::Emit;

/// Zips chain a (forward) and chain b (against the loop), both in increasing u, from the side
/// (a[0], b[0]) to the side (a.back(), b.back()): a quad where both have a point on one ruling,
/// else a triangle. Triangles run with the loop, as BRepMesh's did.
void zip(const std::vector<RuledStrips::StripPoint>& a,
         const std::vector<RuledStrips::StripPoint>& b, double eps, const Emit& emit) {
  const std::size_t m = a.size() - 1, n = b.size() - 1;
  std::size_t i = 0, j = 0;
  while (i < m || j < n) {
    if (i < m && j < n && std::fabs(a[i + 1].u - b[j + 1].u) <= eps) {
      emit(a[i].point, a[i + 1].point, b[j + 1].point);
      emit(a[i].point, b[j + 1].point, b[j].point);
      ++i;
      ++j;
    } else if (j == n || (i < m && a[i + 1].u < b[j + 1].u)) {
      emit(a[i].point, a[i + 1].point, b[j].point);
      ++i;
    } else {
      emit(a[i].point, b[j + 1].point, b[j].point);
      ++j;
    }
  }
}

} // namespace

std::vector<PointTriangle> RuledStrips::strips(int f, bool* unpaired) const {
  std::vector<PointTriangle> out;
  if (unpaired != nullptr) *unpaired = false;
  if (f <= 0 || f >= static_cast<int>(faces_.size()) || !faces_[f]) return out;
  const Face& face = *faces_[f];
  std::vector<std::vector<StripPoint>> chains;
  for (const Chain& c : face.chains) {
    std::vector<ChainPoint> cp;
    std::vector<const Segment*> unused;
    expand(c, face.surface, cp, unused);
    chains.emplace_back();
    for (const auto& p : cp)
      chains.back().push_back({p.u, p.v, p.point});
  }
  const Emit emit = [&](std::uint32_t p, std::uint32_t q, std::uint32_t r) {
    if (p != q && q != r && r != p) out.push_back({p, q, r});
  };
  if (chains.size() == 2) {
    zip(chains[0], chains[1], face.eps, emit);
    return out;
  }
  std::vector<bool> forward;
  for (const Chain& c : face.chains)
    forward.push_back(c.forward);
  if (!slabs(chains, forward, face.eps, emit)) {
    if (unpaired != nullptr) *unpaired = true;
    out.clear();
    loop_triangles(chains, forward, out);
  }
  return out;
}

bool RuledStrips::slabs(const std::vector<std::vector<StripPoint>>& chains,
                        const std::vector<bool>& forward, double eps, const Emit& emit) {
  // The u at which a chain ends; between two of them the chains that cross the slab pair off
  // in the order of v, a forward chain with one against the loop, and each pair is zipped.
  std::vector<double> ends;
  for (const auto& c : chains) {
    ends.push_back(c.front().u);
    ends.push_back(c.back().u);
  }
  std::sort(ends.begin(), ends.end());
  std::vector<double> T;
  for (double e : ends)
    if (T.empty() || e > T.back() + eps) T.push_back(e);
  // The point of chain c on the ruling at t: its end there, or the point of the edge there
  // (fill puts none within a thousandth of a segment of its end: that node stands for it).
  auto at = [&](const std::vector<StripPoint>& c, double t, std::size_t& k) {
    k = 0;
    for (std::size_t i = 1; i < c.size(); ++i)
      if (std::fabs(c[i].u - t) < std::fabs(c[k].u - t)) k = i;
    double span = 0;
    if (k > 0) span = std::max(span, c[k].u - c[k - 1].u);
    if (k + 1 < c.size()) span = std::max(span, c[k + 1].u - c[k].u);
    return std::fabs(c[k].u - t) <= std::max(eps, 2e-3 * span);
  };
  // The ends of chains on the ruling at t strictly between v0 and v1, from v0's side.
  auto wall = [&](double t, const StripPoint& p0, const StripPoint& p1) {
    std::vector<StripPoint> w;
    const double lo = std::min(p0.v, p1.v), hi = std::max(p0.v, p1.v);
    for (const auto& c : chains)
      for (const StripPoint* e : {&c.front(), &c.back()})
        if (std::fabs(e->u - t) <= eps && e->v > lo && e->v < hi && e->point != p0.point &&
            e->point != p1.point && std::none_of(w.begin(), w.end(), [&](const StripPoint& x) {
              return x.point == e->point;
            }))
          w.push_back(*e);
    std::sort(w.begin(), w.end(), [&](const StripPoint& x, const StripPoint& y) {
      return std::fabs(x.v - p0.v) < std::fabs(y.v - p0.v);
    });
    w.insert(w.begin(), p0);
    w.push_back(p1);
    return w;
  };
  for (std::size_t s = 0; s + 1 < T.size(); ++s) {
    const double t0 = T[s], t1 = T[s + 1], mid = 0.5 * (t0 + t1);
    struct Piece {
      std::size_t c, i0, i1;
      double v;
    };
    std::vector<Piece> active;
    for (std::size_t c = 0; c < chains.size(); ++c) {
      const auto& ch = chains[c];
      if (ch.front().u > t0 + eps || ch.back().u < t1 - eps) continue;
      Piece p{c, 0, 0, 0};
      if (!at(ch, t0, p.i0) || !at(ch, t1, p.i1) || p.i1 <= p.i0) return false;
      std::size_t k = p.i0;
      while (k + 1 < p.i1 && ch[k + 1].u < mid)
        ++k;
      const StripPoint &x = ch[k], &y = ch[k + 1];
      p.v = y.u > x.u ? x.v + (y.v - x.v) * (mid - x.u) / (y.u - x.u) : x.v;
      active.push_back(p);
    }
    if (active.size() % 2 != 0) return false;
    std::sort(active.begin(), active.end(),
              [](const Piece& x, const Piece& y) { return x.v < y.v; });
    for (std::size_t k = 0; k < active.size(); k += 2) {
      const Piece *pa = &active[k], *pb = &active[k + 1];
      if (forward[pa->c] == forward[pb->c]) return false;
      if (!forward[pa->c]) std::swap(pa, pb);
      std::vector<StripPoint> a(chains[pa->c].begin() + long(pa->i0),
                                chains[pa->c].begin() + long(pa->i1) + 1);
      std::vector<StripPoint> b(chains[pb->c].begin() + long(pb->i0),
                                chains[pb->c].begin() + long(pb->i1) + 1);
      // Ends of other chains on the slab's sides: a fan from the next point of a (left) and the
      // last but one of b (right) takes them in; the zip covers what lies between.
      const auto left = wall(t0, a.front(), b.front());
      const auto right = wall(t1, a.back(), b.back());
      if (left.size() > 2) {
        for (std::size_t i = 0; i + 1 < left.size(); ++i)
          emit(left[i].point, a[1].point, left[i + 1].point);
        a.erase(a.begin());
      }
      const StripPoint apex = b[b.size() - 2];
      if (right.size() > 2) b.pop_back();
      zip(a, b, eps, emit);
      if (right.size() > 2)
        for (std::size_t i = 0; i + 1 < right.size(); ++i)
          emit(right[i].point, right[i + 1].point, apex.point);
    }
  }
  return true;
}

void RuledStrips::loop_triangles(const std::vector<std::vector<StripPoint>>& chains,
                                 const std::vector<bool>& forward,
                                 std::vector<PointTriangle>& out) {
  // The loop with its added points, triangulated in (u, v): no quads, but every point of the
  // edges (the planar faces beside it have them) is a corner.
  std::vector<StripPoint> loop;
  for (std::size_t c = 0; c < chains.size(); ++c) {
    std::vector<StripPoint> pts = chains[c];
    if (!forward[c]) std::reverse(pts.begin(), pts.end());
    for (const auto& p : pts)
      if (loop.empty() || loop.back().point != p.point) loop.push_back(p);
  }
  if (loop.size() > 1 && loop.front().point == loop.back().point) loop.pop_back();
  std::vector<Point3> uv;
  for (const auto& p : loop)
    uv.push_back({p.u, p.v, 0});
  std::vector<std::array<std::size_t, 3>> tris;
  if (!triangulate_plane_loop(uv, tris)) return; // strips() is then empty: see cut()
  for (const auto& t : tris)
    out.push_back({loop[t[0]].point, loop[t[1]].point, loop[t[2]].point});
}

std::vector<std::pair<std::uint32_t, gp_Pnt>> RuledStrips::slid_points() const {
  std::vector<std::pair<std::uint32_t, gp_Pnt>> out;
  for (const auto& [point, slide] : slid_)
    out.emplace_back(point, slide.where);
  return out;
}

bool RuledStrips::cut(int f) const {
  return f > 0 && f < static_cast<int>(faces_.size()) && faces_[f];
}

std::vector<std::uint32_t> RuledStrips::chain_points(int f) const {
  std::vector<std::uint32_t> out;
  if (f <= 0 || f >= static_cast<int>(faces_.size()) || !faces_[f]) return out;
  for (const Chain& c : faces_[f]->chains)
    out.insert(out.end(), c.pts.begin(), c.pts.end());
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
