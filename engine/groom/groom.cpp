// Groom stage: the well graded groomer of the seed's Theorem 4.2 (see groom.hpp).
#include "collarmesh/groom.hpp"

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>

#include <algorithm>
#include <cassert>
#include <chrono>
#include <cmath>
#include <deque>
#include <numeric>
#include <stdexcept>
#include <string>

namespace collarmesh {

namespace {

using delaunay::VertexId;
using delaunay::VertexInfo;
using delaunay::VertexKind;
using K = CGAL::Exact_predicates_inexact_constructions_kernel;

double dist(const Point3& a, const Point3& b) {
  return std::sqrt((a.x - b.x) * (a.x - b.x) + (a.y - b.y) * (a.y - b.y) +
                   (a.z - b.z) * (a.z - b.z));
}
K::Point_3 kp(const Point3& p) {
  return {p.x, p.y, p.z};
}

struct Incidence {
  std::uint32_t segment;
  bool at_b; // the input point is the segment's b end
};

class Groomer {
public:
  Groomer(const Parameters& prm, GroomedPlc& g, GroomStats& st) : P_(prm), g_(g), st_(st) {}

  void run() {
    setup();
    for (;;) {
      while (!work_.empty()) {
        const VertexId v = work_.front();
        work_.pop_front();
        queued_[v] = 0;
        if (check(v)) push(v);
      }
      ++st_.full_passes;
      bool any = false;
      for (VertexId v = 0; v < g_.dt.size(); ++v) // size grows while we play
        if (check(v)) any = true;
      if (!any) {
        // Moves 2-5 are not playable anywhere now. The seed argues that the Delaunay edge test
        // then finds every move 1; on the corpus it does not always (bear_bis.off, part.off:
        // the Delaunay neighbour that is too close hides behind a point of p's own segments).
        // The search of the whole ball is complete and still local: it decides, and what the
        // edge test missed is counted.
        for (std::uint32_t p = 0; p < g_.plc.points.size(); ++p) {
          if (g_.d[p] <= 0) continue;
          const VertexId v = g_.point_vertex[p];
          if (!ball_has(v, P_.gamma_p * g_.d[p], [&](VertexId q) { return !on_segments_of(q, p); }))
            continue;
          ++st_.move1_edge_test_misses;
          play_move1(p, v);
          any = true;
        }
      }
      if (!any) break;
    }
  }

private:
  const Parameters& P_;
  GroomedPlc& g_;
  GroomStats& st_;
  std::vector<std::vector<Incidence>> incident_; // per input point
  std::vector<double> length_;                   // per input segment
  std::deque<VertexId> work_;
  std::vector<char> queued_;
  std::vector<std::uint32_t> stamp_;
  std::uint32_t stamp_now_ = 0;

  const Point3& pt(VertexId v) const { return g_.dt.point(v); }

  void push(VertexId v) {
    if (queued_.size() <= v) queued_.resize(v + 1, 0);
    if (!queued_[v]) {
      queued_[v] = 1;
      work_.push_back(v);
    }
  }

  void setup() {
    const Plc& plc = g_.plc;
    const std::size_t n = plc.points.size(), m = plc.segments.size();
    incident_.assign(n, {});
    length_.resize(m);
    for (std::uint32_t s = 0; s < m; ++s) {
      const Segment& sg = plc.segments[s];
      if (sg.a >= n || sg.b >= n || sg.a == sg.b)
        throw std::invalid_argument("groom: segment " + std::to_string(s) + " has bad endpoints");
      incident_[sg.a].push_back({s, false});
      incident_[sg.b].push_back({s, true});
      length_[s] = dist(plc.points[sg.a], plc.points[sg.b]);
    }
    // Collinear groups: segments sharing an endpoint and exactly collinear.
    std::vector<std::int32_t> parent(m);
    std::iota(parent.begin(), parent.end(), 0);
    auto find = [&](std::int32_t x) {
      while (parent[x] != x)
        x = parent[x] = parent[parent[x]];
      return x;
    };
    for (std::uint32_t p = 0; p < n; ++p)
      for (std::size_t i = 0; i < incident_[p].size(); ++i)
        for (std::size_t j = i + 1; j < incident_[p].size(); ++j) {
          const auto& s1 = plc.segments[incident_[p][i].segment];
          const auto& s2 = plc.segments[incident_[p][j].segment];
          const PointId o1 = s1.a == p ? s1.b : s1.a, o2 = s2.a == p ? s2.b : s2.a;
          if (CGAL::collinear(kp(plc.points[o1]), kp(plc.points[p]), kp(plc.points[o2])))
            parent[find(incident_[p][i].segment)] = find(incident_[p][j].segment);
        }
    g_.collinear_group.resize(m);
    for (std::uint32_t s = 0; s < m; ++s)
      g_.collinear_group[s] = find(s);

    // Delaunay tetrahedralization of P, lfs0 from Delaunay neighbours.
    std::vector<VertexInfo> infos(n);
    for (std::uint32_t i = 0; i < n; ++i)
      infos[i] = {VertexKind::input_point, std::int32_t(i), 0};
    g_.point_vertex = g_.dt.insert_many(plc.points, infos);
    g_.lfs0.assign(n, 0);
    g_.d.assign(n, 0);
    for (std::uint32_t i = 0; i < n; ++i) {
      double best = HUGE_VAL;
      for (VertexId q : g_.dt.neighbours(g_.point_vertex[i]))
        best = std::min(best, dist(plc.points[i], pt(q)));
      g_.lfs0[i] = std::isfinite(best) ? best : 0;
      if (!incident_[i].empty()) g_.d[i] = g_.lfs0[i] / P_.gamma_p;
    }
    // Initial splits at lfs0(p) / gamma_p from each endpoint p.
    g_.segments.assign(m, {});
    st_.points_added.assign(m, 0);
    for (std::uint32_t s = 0; s < m; ++s) {
      const Segment& sg = plc.segments[s];
      auto& gs = g_.segments[s];
      gs.t = {0, 1};
      gs.points = {plc.points[sg.a], plc.points[sg.b]};
      gs.vertices = {g_.point_vertex[sg.a], g_.point_vertex[sg.b]};
      const double ta = g_.d[sg.a] / length_[s], tb = 1 - g_.d[sg.b] / length_[s];
      if (!(0 < ta && ta < tb && tb < 1))
        throw std::logic_error("groom: initial splits of segment " + std::to_string(s) +
                               " do not fit");
      insert_at(s, 0, ta);
      insert_at(s, 1, tb);
      st_.initial_splits += 2;
    }
  }

  Point3 at(std::uint32_t s, double t) const {
    const Point3& a = g_.plc.points[g_.plc.segments[s].a];
    const Point3& b = g_.plc.points[g_.plc.segments[s].b];
    return {a.x + t * (b.x - a.x), a.y + t * (b.y - a.y), a.z + t * (b.z - a.z)};
  }

  // Inserts the point of parameter t between points j and j + 1 of segment s.
  void insert_at(std::uint32_t s, std::size_t j, double t) {
    auto& gs = g_.segments[s];
    const Point3 m = at(s, t);
    const auto ins = g_.dt.insert(m, {VertexKind::on_segment, std::int32_t(s), t}, gs.vertices[j]);
    if (!ins.inserted)
      throw std::logic_error("groom: split point of segment " + std::to_string(s) +
                             " is already a vertex");
    gs.t.insert(gs.t.begin() + j + 1, t);
    gs.points.insert(gs.points.begin() + j + 1, m);
    gs.vertices.insert(gs.vertices.begin() + j + 1, ins.id);
    ++st_.points_added[s];
    push(ins.id);
    for (std::size_t i = j >= 1 ? j - 1 : 0; i <= std::min(j + 3, gs.vertices.size() - 1); ++i)
      push(gs.vertices[i]);
    for (VertexId q : g_.dt.neighbours(ins.id))
      push(q);
  }

  void split(std::uint32_t s, std::size_t j) {
    const auto& gs = g_.segments[s];
    insert_at(s, j, (gs.t[j] + gs.t[j + 1]) / 2);
  }

  // Whether vertex q cannot play the q of move 1 at input point p: q lies on an input segment
  // with p as endpoint, or q is an input point. An input point q is at least lfs0(p) >=
  // gamma_p d(p) from p by definition; the equality of the initial splits (d(p) = lfs0(p) /
  // gamma_p) must not turn into a move by the rounding of gamma_p d(p).
  bool on_segments_of(VertexId q, std::uint32_t p) const {
    const VertexInfo& in = g_.dt.info(q);
    if (in.kind == VertexKind::input_point) return true;
    for (const Incidence& c : incident_[p])
      if (in.kind == VertexKind::on_segment && std::uint32_t(in.feature) == c.segment) return true;
    return false;
  }

  // Whether vertex q is collinear to input segment s: on s or on a segment of its collinear group
  // (endpoints included).
  bool collinear_to(VertexId q, std::uint32_t s) const {
    const VertexInfo& in = g_.dt.info(q);
    const auto grp = g_.collinear_group[s];
    if (in.kind == VertexKind::on_segment) return g_.collinear_group[in.feature] == grp;
    if (in.kind == VertexKind::input_point)
      for (const Incidence& c : incident_[in.feature])
        if (g_.collinear_group[c.segment] == grp) return true;
    return false;
  }

  // Breadth-first search over Delaunay neighbours inside the open ball of radius r around v:
  // whether a vertex q of it satisfies `want`.
  template <class Want> bool ball_has(VertexId v, double r, Want want) {
    if (!(r > 0)) return false;
    if (stamp_.size() < g_.dt.size()) stamp_.resize(g_.dt.size(), 0);
    if (++stamp_now_ == 0) {
      std::fill(stamp_.begin(), stamp_.end(), 0);
      stamp_now_ = 1;
    }
    const Point3 c = pt(v);
    std::vector<VertexId> frontier{v};
    stamp_[v] = stamp_now_;
    while (!frontier.empty()) {
      const VertexId x = frontier.back();
      frontier.pop_back();
      for (VertexId q : g_.dt.neighbours(x)) {
        if (stamp_[q] == stamp_now_) continue;
        stamp_[q] = stamp_now_;
        if (!(dist(c, pt(q)) < r)) continue;
        if (want(q)) return true;
        frontier.push_back(q);
      }
    }
    return false;
  }

  // Move 1 at input point p (vertex v): split every subsegment at p, halving d(p).
  void play_move1(std::uint32_t p, VertexId v) {
    for (const Incidence& c : incident_[p])
      split(c.segment, c.at_b ? g_.segments[c.segment].t.size() - 2 : 0);
    g_.d[p] /= 2;
    ++st_.moves[1];
    push(v);
  }

  // Plays a move keyed at vertex v if one applies; whether one was played.
  bool check(VertexId v) {
    const VertexInfo in = g_.dt.info(v);
    if (in.kind == VertexKind::input_point) {
      const std::uint32_t p = in.feature;
      if (g_.d[p] <= 0) return false;
      const double r = P_.gamma_p * g_.d[p];
      bool fire = false;
      for (VertexId q : g_.dt.neighbours(v))
        if (dist(pt(v), pt(q)) < r && !on_segments_of(q, p)) {
          fire = true;
          break;
        }
      if (!fire) return false;
      play_move1(p, v);
      return true;
    }
    if (in.kind != VertexKind::on_segment) return false;
    const std::uint32_t s = in.feature;
    const auto& gs = g_.segments[s];
    const std::size_t i = std::lower_bound(gs.t.begin(), gs.t.end(), in.parameter) - gs.t.begin();
    const std::size_t k = gs.t.size() - 1;
    assert(i > 0 && i < k && gs.vertices[i] == v);
    const bool left_end = i == 1, right_end = i == k - 1;
    const double L = dist(gs.points[i - 1], gs.points[i]), R = dist(gs.points[i], gs.points[i + 1]);
    auto play = [&](int move, std::size_t j) {
      split(s, j);
      ++st_.moves[move];
      return true;
    };
    if (!left_end && !right_end) { // move 2
      if (L > P_.beta * R) return play(2, i - 1);
      if (R > P_.beta * L) return play(2, i);
    }
    if (left_end && !right_end && R > L) return play(3, i); // move 3
    if (right_end && !left_end && L > R) return play(3, i - 1);
    auto noncollinear = [&](VertexId q) { return !collinear_to(q, s); };
    if (!left_end && !right_end && ball_has(v, P_.gamma_n * std::min(L, R), noncollinear)) // move 4
      return play(4, L > R ? i - 1 : i);
    if (left_end && !right_end && ball_has(v, P_.gamma_e * R, noncollinear))
      return play(5, i); // move 5
    if (right_end && !left_end && ball_has(v, P_.gamma_e * L, noncollinear)) return play(5, i - 1);
    return false;
  }
};

} // namespace

GroomedPlc groom(const Plc& plc, const Parameters& p, GroomStats* stats) {
  const auto violations = check_parameters(p);
  if (!violations.empty()) {
    std::string msg = "groom: inconsistent parameters:";
    for (const auto& v : violations)
      msg += " " + v.inequality + " [" + v.values + "];";
    throw std::invalid_argument(msg);
  }
  const auto start = std::chrono::steady_clock::now();
  GroomedPlc g;
  g.plc = plc;
  GroomStats local;
  GroomStats& st = stats ? *stats : local;
  st = GroomStats{};
  Groomer(p, g, st).run();
  st.predicate_calls = g.dt.predicate_calls();
  st.visits = g.dt.visits();
  st.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return g;
}

} // namespace collarmesh
