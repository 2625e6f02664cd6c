// Groom stage: the well graded groomer of the seed's Theorem 4.2 (see groom.hpp).
#include "collarmesh/groom.hpp"

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <fmt/format.h>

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
  Groomer(const Parameters& prm, const GroomControl& control, GroomedPlc& g, GroomStats& st)
      : P_(prm), control_(control), g_(g), st_(st) {}

  void run() {
    setup();
    for (;;) {
      while (!work_.empty()) {
        const VertexId v = work_.front();
        work_.pop_front();
        queued_[v] = 0;
        if (check(v, false)) push(v);
      }
      ++st_.full_passes;
      bool any = false;
      for (VertexId v = 0; v < g_.dt.size(); ++v) // size grows while we play
        if (check(v, true)) any = true;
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
    assemble();
  }

private:
  const Parameters& P_;
  const GroomControl& control_;
  std::chrono::steady_clock::time_point start_ = std::chrono::steady_clock::now();
  std::chrono::steady_clock::time_point last_report_ = start_;
  GroomedPlc& g_;
  GroomStats& st_;
  std::vector<std::vector<Incidence>> incident_; // per input point
  std::vector<double> length_;                   // per input segment
  // Each segment's points as a doubly linked list while grooming (long segments take hundreds
  // of thousands of splits; inserting into arrays would cost their length each time): the
  // neighbours of each on-segment vertex along its segment, and per segment the vertices next
  // to its ends. GroomedPlc::segments is assembled from them at the end.
  std::vector<VertexId> prev_, next_;  // per vertex; input points have none
  std::vector<VertexId> first_, last_; // per segment: next to its a end, to its b end
  std::deque<VertexId> work_;
  std::vector<char> queued_;
  // Per vertex: whether the ball of its move 4 or 5 may hold a vertex not collinear to its
  // segment that no search has seen. Radii only shrink, so a ball found empty stays empty until
  // such a vertex is inserted near it.
  std::vector<char> ball_stale_;
  std::vector<std::uint32_t> stamp_;
  std::vector<VertexId> around_;   // neighbours of the point just inserted
  std::vector<VertexId> adjacent_; // neighbours, in check and ball_has
  std::vector<VertexId> frontier_; // ball_has' search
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
    st_.points_added.assign(m, 0);
    first_.assign(m, delaunay::none);
    last_.assign(m, delaunay::none);
    for (std::uint32_t s = 0; s < m; ++s) {
      const Segment& sg = plc.segments[s];
      const double ta = g_.d[sg.a] / length_[s], tb = 1 - g_.d[sg.b] / length_[s];
      if (!(0 < ta && ta < tb && tb < 1))
        throw std::logic_error("groom: initial splits of segment " + std::to_string(s) +
                               " do not fit");
      const VertexId a = g_.point_vertex[sg.a], b = g_.point_vertex[sg.b];
      const VertexId x = insert_between(s, a, b, ta);
      insert_between(s, x, b, tb);
      st_.initial_splits += 2;
    }
  }

  Point3 at(std::uint32_t s, double t) const {
    const Point3& a = g_.plc.points[g_.plc.segments[s].a];
    const Point3& b = g_.plc.points[g_.plc.segments[s].b];
    return {a.x + t * (b.x - a.x), a.y + t * (b.y - a.y), a.z + t * (b.z - a.z)};
  }

  // The vertex guard, and the progress report every quarter second.
  void before_insertion() {
    if (g_.dt.size() >= control_.max_points) {
      std::uint32_t worst = 0;
      for (std::uint32_t s = 1; s < g_.plc.segments.size(); ++s)
        if (st_.points_added[s] > st_.points_added[worst]) worst = s;
      const Segment& sg = g_.plc.segments[worst];
      double shortest = HUGE_VAL;
      Point3 mid{};
      // (A segment not split yet, when the guard stops the initial splits, has no first_.)
      const VertexId first =
          first_[worst] != delaunay::none ? first_[worst] : g_.point_vertex[sg.b];
      for (VertexId u = g_.point_vertex[sg.a], w = first;; u = w, w = next_[w]) {
        if (dist(pt(u), pt(w)) < shortest)
          shortest = dist(pt(u), pt(w)), mid = at(worst, (param(u, worst) + param(w, worst)) / 2);
        if (kind(w) == VertexKind::input_point) break;
      }
      throw GroomLimitReached(
          fmt::format("groom stopped at the vertex guard, {} points. Segment {} (input points {} "
                      "and {}, length {:.6g}) holds the most, {}; its shortest subsegment, "
                      "{:.3g} long at ({:.6g}, {:.6g}, {:.6g}), is where input features come "
                      "closest",
                      g_.dt.size(), worst, sg.a, sg.b, length_[worst], st_.points_added[worst],
                      shortest, mid.x, mid.y, mid.z),
          g_.dt.size(), worst, shortest, mid);
    }
    if (control_.progress && (g_.dt.size() & 1023) == 0) {
      const auto now = std::chrono::steady_clock::now();
      if (now - last_report_ > std::chrono::milliseconds(250)) {
        last_report_ = now;
        std::uint64_t moves = 0;
        for (auto m : st_.moves)
          moves += m;
        control_.progress(
            {g_.dt.size(), moves, std::chrono::duration<double>(now - start_).count()});
      }
    }
  }

  VertexKind kind(VertexId v) const { return g_.dt.info(v).kind; }
  bool on_segment(VertexId v) const { return kind(v) == VertexKind::on_segment; }

  // The parameter of vertex v on segment s: its own, or 0 / 1 for s's a / b end.
  double param(VertexId v, std::uint32_t s) const {
    const VertexInfo& in = g_.dt.info(v);
    if (in.kind == VertexKind::on_segment) return in.parameter;
    return PointId(in.feature) == g_.plc.segments[s].a ? 0 : 1;
  }

  // Inserts the point of parameter t of segment s between its consecutive vertices u and w (u
  // on the a side); the new vertex.
  VertexId insert_between(std::uint32_t s, VertexId u, VertexId w, double t) {
    before_insertion();
    const Point3 m = at(s, t);
    const auto ins = g_.dt.insert(m, {VertexKind::on_segment, std::int32_t(s), t}, u);
    if (!ins.inserted)
      throw std::logic_error("groom: split point of segment " + std::to_string(s) +
                             " is already a vertex");
    const VertexId x = ins.id;
    if (prev_.size() <= x) prev_.resize(x + 1, delaunay::none), next_.resize(x + 1, delaunay::none);
    prev_[x] = u;
    next_[x] = w;
    if (on_segment(u))
      next_[u] = x;
    else
      first_[s] = x;
    if (on_segment(w))
      prev_[w] = x;
    else
      last_[s] = x;
    ++st_.points_added[s];
    push(x);
    // Its segment neighbours: their subsegment lengths changed (moves 2, 3 and the radii of 4, 5).
    if (on_segment(u)) {
      push(u);
      if (on_segment(prev_[u])) push(prev_[u]);
    }
    if (on_segment(w)) {
      push(w);
      if (on_segment(next_[w])) push(next_[w]);
    }
    if (ball_stale_.size() <= x) ball_stale_.resize(x + 1, 1);
    // Every edge the insertion made ends at m. For an input point p that is a new neighbour, the
    // edge test of move 1 needs only this edge; a segment vertex is re-checked if m lies in the
    // largest ball its moves 4 and 5 could search.
    g_.dt.neighbours(ins.id, around_);
    for (VertexId q : around_) {
      const VertexInfo& in = g_.dt.info(q);
      if (in.kind == VertexKind::input_point) {
        const std::uint32_t p = in.feature;
        if (g_.d[p] > 0 && dist(pt(q), m) < P_.gamma_p * g_.d[p] && !on_segments_of(x, p)) push(q);
      } else if (in.kind == VertexKind::on_segment) {
        if (dist(pt(q), m) < search_reach(q) && !collinear_to(x, in.feature)) {
          ball_stale_[q] = 1;
          push(q);
        }
      }
    }
    return x;
  }

  // An upper bound of the radius of the balls moves 4 and 5 search around segment vertex v.
  double search_reach(VertexId v) const {
    const double L = dist(pt(prev_[v]), pt(v)), R = dist(pt(v), pt(next_[v]));
    return std::max(P_.gamma_n, P_.gamma_e) * std::max(L, R);
  }

  // Splits the subsegment uw of segment s at its parametric midpoint.
  void split(std::uint32_t s, VertexId u, VertexId w) {
    insert_between(s, u, w, (param(u, s) + param(w, s)) / 2);
  }

  // GroomedPlc::segments from the lists.
  void assemble() {
    const Plc& plc = g_.plc;
    g_.segments.assign(plc.segments.size(), {});
    for (std::uint32_t s = 0; s < plc.segments.size(); ++s) {
      auto& gs = g_.segments[s];
      const std::size_t n = st_.points_added[s] + 2;
      gs.t.reserve(n), gs.points.reserve(n), gs.vertices.reserve(n);
      auto append = [&](VertexId v) {
        gs.t.push_back(param(v, s));
        gs.points.push_back(pt(v));
        gs.vertices.push_back(v);
      };
      append(g_.point_vertex[plc.segments[s].a]);
      VertexId v = first_[s];
      for (; on_segment(v); v = next_[v])
        append(v);
      append(v);
    }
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
    frontier_.assign(1, v);
    stamp_[v] = stamp_now_;
    while (!frontier_.empty()) {
      const VertexId x = frontier_.back();
      frontier_.pop_back();
      g_.dt.neighbours(x, adjacent_);
      for (VertexId q : adjacent_) {
        if (stamp_[q] == stamp_now_) continue;
        stamp_[q] = stamp_now_;
        if (!(dist(c, pt(q)) < r)) continue;
        if (want(q)) return true;
        frontier_.push_back(q);
      }
    }
    return false;
  }

  // Move 1 at input point p (vertex v): split every subsegment at p, halving d(p).
  void play_move1(std::uint32_t p, VertexId v) {
    for (const Incidence& c : incident_[p])
      if (c.at_b)
        split(c.segment, last_[c.segment], v);
      else
        split(c.segment, v, first_[c.segment]);
    g_.d[p] /= 2;
    ++st_.moves[1];
    push(v);
  }

  // Plays a move keyed at vertex v if one applies; whether one was played. `full`: search the
  // balls of moves 4 and 5 even where no vertex was inserted near v since the last search.
  bool check(VertexId v, bool full) {
    const VertexInfo in = g_.dt.info(v);
    if (in.kind == VertexKind::input_point) {
      const std::uint32_t p = in.feature;
      if (g_.d[p] <= 0) return false;
      const double r = P_.gamma_p * g_.d[p];
      bool fire = false;
      g_.dt.neighbours(v, adjacent_);
      for (VertexId q : adjacent_)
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
    const VertexId u = prev_[v], w = next_[v];
    const bool left_end = !on_segment(u), right_end = !on_segment(w);
    const double L = dist(pt(u), pt(v)), R = dist(pt(v), pt(w));
    auto play = [&](int move, VertexId x, VertexId y) {
      split(s, x, y);
      ++st_.moves[move];
      return true;
    };
    if (!left_end && !right_end) { // move 2
      if (L > P_.beta * R) return play(2, u, v);
      if (R > P_.beta * L) return play(2, v, w);
    }
    if (left_end && !right_end && R > L) return play(3, v, w); // move 3
    if (right_end && !left_end && L > R) return play(3, u, v);
    if (left_end && right_end) return false;
    if (ball_stale_.size() <= v) ball_stale_.resize(v + 1, 1);
    if (!full && !ball_stale_[v]) return false;
    auto noncollinear = [&](VertexId q) { return !collinear_to(q, s); };
    if (!left_end && !right_end && ball_has(v, P_.gamma_n * std::min(L, R), noncollinear)) {
      if (L > R) return play(4, u, v); // move 4
      return play(4, v, w);
    }
    if (left_end && ball_has(v, P_.gamma_e * R, noncollinear)) return play(5, v, w); // move 5
    if (right_end && ball_has(v, P_.gamma_e * L, noncollinear)) return play(5, u, v);
    ball_stale_[v] = 0;
    return false;
  }
};

} // namespace

GroomedPlc groom(const Plc& plc, const Parameters& p, GroomStats* stats,
                 const GroomControl& control) {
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
  Groomer(p, control, g, st).run();
  st.predicate_calls = g.dt.predicate_calls();
  st.visits = g.dt.visits();
  st.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return g;
}

} // namespace collarmesh
