// Refine stage: the refinement loop (see refine.hpp and engine/refine/README.md). It inserts
// vertices into the collared tetrahedralization, keeps the groomed segments' point lists and the
// collar's arcs up to date with its splits, and tags cells with their region (engine/domain).
#include "collarmesh/refine.hpp"

#include "../collar/arcs.hpp"
#include "collarmesh/circumsphere.hpp"
#include "collarmesh/encroach.hpp"

#include <CGAL/Delaunay_triangulation_2.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Triangulation_face_base_2.h>
#include <CGAL/Triangulation_vertex_base_with_info_2.h>
#include <boost/container_hash/hash.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <deque>
#include <limits>
#include <map>
#include <memory_resource>
#include <optional>
#include <queue>
#include <set>
#include <tuple>
#include <unordered_map>
#include <unordered_set>

namespace collarmesh {

namespace {

using K = CGAL::Exact_predicates_inexact_constructions_kernel;
using delaunay::CellVertices;
using delaunay::VertexId;
using delaunay::VertexInfo;
using delaunay::VertexKind;
using namespace collar_detail;

using Vb2 = CGAL::Triangulation_vertex_base_with_info_2<VertexId, K>;
using Tds2 = CGAL::Triangulation_data_structure_2<Vb2, CGAL::Triangulation_face_base_2<K>>;
using Dt2 = CGAL::Delaunay_triangulation_2<K, Tds2>;

// The arcs' protection is their pi/2-arc-lens: Claim 4.11 puts the equatorial ball of every
// collar triangle inside the arc's sphere and this lens.
constexpr double kArcLens = M_PI / 2;
// Arcs are split down to this sweep and no further: a candidate lying on (or within rounding of)
// an arc's circle is in the lens of every piece of it around itself, and halving would go on
// for ever. Below it an arc protects nothing; its triangles are checked like any subfacet.
constexpr double kMinArcSweep = M_PI / 64;
// Collar fan triangles (split_collar_fan) are halved down to this angle at their input point.
constexpr double kMinFanAngle = 1e-3;

using Face = std::array<VertexId, 3>; // sorted

Face sorted(VertexId a, VertexId b, VertexId c) {
  Face f{a, b, c};
  std::sort(f.begin(), f.end());
  return f;
}

struct FaceHash {
  std::size_t operator()(const Face& f) const { return boost::hash_range(f.begin(), f.end()); }
};

// One facet's vertices in its plane: the 2D Delaunay triangulation whose triangles inside the
// facet are its subfacets.
struct FacetPlane {
  Point3 origin, e1, e2;
  Dt2 dt;
  std::unordered_map<VertexId, Dt2::Vertex_handle> handle;

  K::Point_2 flat(const Point3& x) const {
    const Point3 v = sub(x, origin);
    return {dot(v, e1), dot(v, e2)};
  }
  /// A face at vertex v, where a walk to a point near v starts (a null handle, CGAL's default
  /// start, when v is not in this plane): from the default start a walk crosses the plane.
  Dt2::Face_handle face_at(VertexId v) const {
    if (v == delaunay::none) return {};
    const auto it = handle.find(v);
    return it == handle.end() ? Dt2::Face_handle() : it->second->face();
  }
};

class Refiner {
public:
  Refiner(CollaredPlc& c, const std::vector<std::vector<std::array<PointId, 3>>>& tri,
          const Parameters& p, const RefineOptions& o, RefineStats& st)
      : c_(c), g_(c.groomed), plc_(c.groomed.plc), dt_(c.groomed.dt), tri_(tri), p_(p), o_(o),
        st_(st), member_(plc_, tri), alpha_(p.alpha_deg * M_PI / 180),
        start_(std::chrono::steady_clock::now()) {}

  TetMesh run() {
    st_.sharp = small_angles(plc_, tri_);
    setup_points();
    setup_arcs();
    setup_facets();
    rebuild_region();

    // Phase 1: conformity.
    phase_ = "conform";
    for (std::uint32_t s = 0; s < g_.segments.size(); ++s)
      for (std::size_t i = 0; i + 1 < g_.segments[s].vertices.size(); ++i)
        queue_segment(g_.segments[s].vertices[i], g_.segments[s].vertices[i + 1]);
    for_each_plane_face([&](std::uint32_t f, const Face& face) { queue_face(f, face); });
    conform();
    rescan_and_conform();
    st_.conform_seconds = seconds();

    // Phase 2: quality, on the domain's cells.
    phase_ = "quality";
    quality_ = true;
    refine_domain();
    // Phase 3: slivers, which a radius-edge bound does not see (four nearly cocircular corners:
    // a collar is mirror-symmetric about each segment, and mirror pairs of points make isosceles
    // trapezoids, flat but for rounding).
    if (o_.min_dihedral_deg > 0) remove_slivers();
    // Flat tetrahedra on a facet with the domain on both sides (an internal facet) would leave a
    // crack between two triangulations of the facet when dropped: split them in the plane. The
    // sides are the flood fill's, on a conforming mesh: the tags kept up cell by cell can drift
    // across a facet (on tests/data/hand-1143-cone.off, after the sliver phase, 100 flat cells
    // of a boundary facet had domain tags on both sides, and splitting them cascaded).
    // (The phase is named for the guard's report and the progress bar: before these rounds had
    // their own names, a run stopped here was reported in the quality or sliver phase.)
    phase_ = "flat cell";
    rescan_and_conform();
    tag();
    for (int round = 0; round < 16 && split_flat_on_internal_facets() > 0; ++round) {
      conform();
      drain();
    }
    // Splits since the adaptive rule left a tetrahedron may have shrunk the collar region away
    // from its circumcentre (part.off: one so, radius-edge 2.09, after the sliver phase).
    retry_left();
    // The domain's flood fill decides what is output, and the tags kept up cavity by cavity may
    // have drifted from it: the domain is tagged anew and its poor tetrahedra refined, until
    // that inserts nothing (trj10_ap209-eb.stp kept 33591 above mu that no rule had left).
    // Each round starts conforming: phase 2's queue can miss a subfacet whose split point was
    // rejected (as in phase 1), and a fill through the gap it leaves tags the domain away
    // (tests/data/hand-1143-cone.off: 4 such subfacets, and an empty domain without this scan).
    phase_ = "retag";
    for (int round = 0; round < kRetagRounds; ++round) {
      const std::size_t before = dt_.size();
      if (edits_ != tagged_at_) rescan_and_conform(); // else the flat split's scan stands
      refine_domain();
      if (dt_.size() == before) break;
      st_.retag_points += dt_.size() - before;
    }
    // Those left and still standing (the sliver phase's insertions may have removed some of
    // them, and left others), each once.
    std::set<CellVertices> still_left;
    for (const auto& cv : left_) {
      const auto tag = dt_.cell_tag(cv);
      if (!tag || *tag == 0 || !poor(cv, *tag)) continue;
      CellVertices key = cv;
      std::sort(key.begin(), key.end());
      still_left.insert(key);
    }
    st_.left_in_collar = still_left.size();
    for (const auto& cv : stuck_) {
      const auto tag = dt_.cell_tag(cv);
      if (tag && *tag > 0 && poor(cv, *tag)) ++st_.left_stuck;
    }
    st_.quality_seconds = seconds() - st_.conform_seconds;

    // The last fill's domain stands when nothing changed since (its report is in st_.domain).
    TetMesh mesh = edits_ == tagged_at_ && !fill_mesh_.points.empty()
                       ? std::move(fill_mesh_)
                       : classify_domain(dt_, plc_, tri_, &st_.domain);
    fill_mesh_ = TetMesh{};
    st_.vertices = mesh.points.size();
    st_.tets = mesh.tets.size();
    return mesh;
  }

private:
  CollaredPlc& c_;
  GroomedPlc& g_;
  const Plc& plc_;
  delaunay::Delaunay& dt_;
  const std::vector<std::vector<std::array<PointId, 3>>>& tri_;
  const Parameters& p_;
  const RefineOptions& o_;
  RefineStats& st_;
  FacetMembership member_;
  double alpha_;
  std::chrono::steady_clock::time_point start_;
  double last_progress_ = 0;
  const char* phase_ = "";
  bool quality_ = false;
  // Insertions and vertices turned facet vertices so far, and their count at the last flood
  // fill (tag()): equal, the mesh is as that fill and the scan before it left it.
  std::size_t edits_ = 0, tagged_at_ = std::size_t(-1);
  std::uint32_t fills_ = 0; // flood fills so far
  // The domain the last fill found, kept until the next edit: the output when it is the last.
  TetMesh fill_mesh_;

  std::vector<std::vector<std::uint32_t>> point_segments_; // input point -> its segments
  std::vector<FacetPlane> planes_;
  std::vector<char> arc_alive_;
  std::vector<std::vector<std::uint32_t>> arcs_at_; // vertex -> arcs ending there
  std::vector<std::array<VertexId, 2>> arc_owner_;  // cap: (x_i, x_i+1); join, gate: x_i
  std::vector<std::vector<std::uint32_t>> owned_;   // vertex -> arcs it owns
  // The collar points an arc ran between before the refinement split it into pieces (its own
  // ends for an unsplit arc): the pieces of one arc share it.
  std::vector<std::array<std::uint32_t, 2>> arc_span_;
  CollarRegion region_;
  std::vector<std::int32_t> regions_;
  std::vector<double> region_max_volume_;

  std::deque<std::pair<VertexId, VertexId>> seg_q_;
  std::deque<std::pair<std::uint32_t, Face>> face_q_;
  std::set<std::pair<VertexId, VertexId>> seg_pending_;
  std::set<std::pair<std::uint32_t, Face>> face_pending_;
  // Poor tetrahedra, worst first (ties by vertices), with the reference that finds them again.
  struct Queued {
    double priority;
    CellVertices cell;
    delaunay::Delaunay::CellRef ref;
    std::uint32_t tag;  // the cell's tag when it was found poor,
    std::uint32_t fill; // and the flood fill (tag()) that tag's region numbers are from
    bool operator<(const Queued& o) const {
      return priority != o.priority ? priority < o.priority : cell < o.cell;
    }
  };
  std::priority_queue<Queued> tet_q_;
  std::vector<CellVertices> left_;
  std::vector<CellVertices> stuck_;
  std::map<CellVertices, int> rejections_;
  std::vector<VertexId> near_, star_; // split_subfacet's scratch
  std::vector<VertexId> untagged_;    // inserted in the quality phase, stars not yet tagged
  // Scratch of improve()'s search in the collar region: vertices met (by epoch), faces on facets.
  std::vector<std::uint32_t> seen_;
  std::uint32_t epoch_ = 0;
  // A set: zones in the collar region reach tens of thousands of cells (anchor.off), where a
  // list's search took half of the time by perf. Its nodes come from a pool that clear() gives
  // them back to: allocated one by one, malloc and free were 17% of mpi.off's quality phase.
  std::pmr::unsynchronized_pool_resource face_pool_;
  std::pmr::unordered_set<Face, FaceHash> facet_faces_{&face_pool_};

  double seconds() const {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  }

  // --- set-up ----------------------------------------------------------------------------------

  void setup_points() {
    point_segments_.assign(plc_.points.size(), {});
    for (std::uint32_t s = 0; s < plc_.segments.size(); ++s) {
      point_segments_[plc_.segments[s].a].push_back(s);
      point_segments_[plc_.segments[s].b].push_back(s);
    }
  }

  void grow_vertex_maps() {
    if (arcs_at_.size() < dt_.size()) arcs_at_.resize(dt_.size());
    if (owned_.size() < dt_.size()) owned_.resize(dt_.size());
  }

  void own(std::uint32_t a) {
    for (VertexId o : arc_owner_[a])
      if (o != delaunay::none) owned_[o].push_back(a);
  }

  void setup_arcs() {
    grow_vertex_maps();
    arc_alive_.assign(c_.arcs.size(), 1);
    arc_owner_.assign(c_.arcs.size(), {delaunay::none, delaunay::none});
    arc_span_.clear();
    for (const CollarArc& arc : c_.arcs)
      arc_span_.push_back({arc.from, arc.to});
    for (std::uint32_t a = 0; a < c_.arcs.size(); ++a) {
      const CollarArc& arc = c_.arcs[a];
      arcs_at_[c_.point_vertex[arc.from]].push_back(a);
      arcs_at_[c_.point_vertex[arc.to]].push_back(a);
      if (arc.segment < 0) continue;
      const auto& v = g_.segments[arc.segment].vertices;
      if (arc.kind == ArcKind::cap)
        arc_owner_[a] = {v[arc.index], v[arc.index + 1]};
      else
        arc_owner_[a] = {v[arc.index], delaunay::none};
      own(a);
    }
  }

  void setup_facets() {
    planes_.resize(plc_.facets.size());
    for (std::uint32_t f = 0; f < plc_.facets.size(); ++f) {
      FacetPlane& fp = planes_[f];
      const Point3 n = unit(plc_.facets[f].normal);
      fp.origin = plc_.points[plc_.facets[f].polygons.at(0).at(0)];
      fp.e1 = unit(cross(n, Point3{1, 0, 0}));
      if (norm(fp.e1) < 0.5) fp.e1 = unit(cross(n, Point3{0, 1, 0}));
      fp.e2 = unit(cross(n, fp.e1));
    }
    // Each plane's walk starts at the vertex inserted there before (vertex ids run along the
    // segments and collar points; anchor.off spent 41% of its time in walks from CGAL's default
    // start). The triangulation does not depend on where a walk starts.
    std::vector<VertexId> last(plc_.facets.size(), delaunay::none);
    for (VertexId v = 0; v < dt_.size(); ++v)
      for (std::uint32_t f : member_.facets_of(dt_.info(v))) {
        add_to_plane(f, v, last[f]);
        last[f] = v;
      }
  }

  // Inserts vertex v in the plane triangulation of facet f, the walk starting at `near`.
  void add_to_plane(std::uint32_t f, VertexId v, VertexId near) {
    FacetPlane& fp = planes_[f];
    const auto h = fp.dt.insert(fp.flat(dt_.point(v)), fp.face_at(near));
    h->info() = v;
    fp.handle[v] = h;
  }

  // Inserts vertex v in the plane triangulations of its facets; the walk starts at `near` (a
  // vertex near v, when it is in that plane too).
  void add_to_planes(VertexId v, VertexId near = delaunay::none) {
    for (std::uint32_t f : member_.facets_of(dt_.info(v)))
      add_to_plane(f, v, near);
  }

  void rebuild_region() {
    std::vector<std::vector<Point3>> pts(g_.segments.size());
    for (std::uint32_t s = 0; s < g_.segments.size(); ++s)
      pts[s] = g_.segments[s].points;
    region_ = CollarRegion::of(plc_, st_.sharp, pts);
  }

  // --- where vertices are ----------------------------------------------------------------------

  // The index of vertex v in segment s's point list, or -1.
  long index_on(std::uint32_t s, VertexId v) const {
    const VertexInfo& in = dt_.info(v);
    const auto& gs = g_.segments[s];
    if (in.kind == VertexKind::input_point) {
      if (PointId(in.feature) == plc_.segments[s].a) return 0;
      if (PointId(in.feature) == plc_.segments[s].b) return long(gs.t.size()) - 1;
      return -1;
    }
    if (in.kind != VertexKind::on_segment || std::uint32_t(in.feature) != s) return -1;
    const auto it = std::lower_bound(gs.t.begin(), gs.t.end(), in.parameter);
    if (it == gs.t.end() || *it != in.parameter) return -1;
    return long(it - gs.t.begin());
  }

  // The subsegments at vertex v: (segment, index i of the subsegment (x_i, x_{i+1})).
  void subsegments_at(VertexId v, std::vector<std::pair<std::uint32_t, std::size_t>>& out) const {
    out.clear();
    const VertexInfo& in = dt_.info(v);
    auto add = [&](std::uint32_t s) {
      const long i = index_on(s, v);
      if (i < 0) return;
      if (i > 0) out.push_back({s, std::size_t(i - 1)});
      if (std::size_t(i) + 1 < g_.segments[s].t.size()) out.push_back({s, std::size_t(i)});
    };
    if (in.kind == VertexKind::input_point) {
      for (std::uint32_t s : point_segments_[in.feature])
        add(s);
    } else if (in.kind == VertexKind::on_segment) {
      add(std::uint32_t(in.feature));
    }
  }

  // The subsegment (u, w) as (segment, index), if u and w are consecutive on a segment.
  bool subsegment_of(VertexId u, VertexId w, std::uint32_t& s, std::size_t& i) const {
    std::vector<std::pair<std::uint32_t, std::size_t>> at;
    subsegments_at(u, at);
    for (const auto& [ss, ii] : at) {
      const auto& v = g_.segments[ss].vertices;
      if ((v[ii] == u && v[ii + 1] == w) || (v[ii] == w && v[ii + 1] == u)) {
        s = ss;
        i = ii;
        return true;
      }
    }
    return false;
  }

  // The segments vertex v lies on (its own, or those of an input point).
  void segments_of(VertexId v, std::vector<std::uint32_t>& out) const {
    out.clear();
    const VertexInfo& in = dt_.info(v);
    if (in.kind == VertexKind::on_segment) out.push_back(std::uint32_t(in.feature));
    if (in.kind == VertexKind::input_point) out = point_segments_[in.feature];
  }

  // Whether f is no subfacet but a sliver along segments: its corners all lie on one input
  // segment (collinear but for the rounding of their construction: its circumcentre is far
  // away), or on segments and on one line to rounding (below).
  bool on_segments_without_area(const Face& f) const {
    std::vector<std::uint32_t> a, b, c;
    segments_of(f[0], a);
    if (a.empty()) return false;
    segments_of(f[1], b);
    segments_of(f[2], c);
    for (std::uint32_t s : a)
      if (std::find(b.begin(), b.end(), s) != b.end() &&
          std::find(c.begin(), c.end(), s) != c.end())
        return true;
    if (b.empty() || c.empty()) return false;
    // Corners on collinear segments (a straight edge of a part cut into several segments by the
    // tessellation's points) with no area but rounding's: a facet's plane triangulation has such
    // slivers along its boundary when the coordinates are not exact (a rotated part), never
    // when they are. Taken for a subfacet, its centroid went in on the segment's line, a vertex
    // no split resolves: a rotated copy of an exact polycube ran past 60000 vertices in
    // conformity, against 11840 in all for the copy itself.
    const Point3 &p = dt_.point(f[0]), &q = dt_.point(f[1]), &r = dt_.point(f[2]);
    const double longest = std::max({dist(p, q), dist(q, r), dist(r, p)});
    return norm(cross(sub(q, p), sub(r, p))) <= 1e-10 * longest * longest;
  }

  Point3 centroid(const Face& f) const {
    const Point3 &a = dt_.point(f[0]), &b = dt_.point(f[1]), &c = dt_.point(f[2]);
    return {(a.x + b.x + c.x) / 3, (a.y + b.y + c.y) / 3, (a.z + b.z + c.z) / 3};
  }

  Point3 circumcentre(const CellVertices& cv) const {
    return robust_circumcentre(dt_.point(cv[0]), dt_.point(cv[1]), dt_.point(cv[2]),
                               dt_.point(cv[3]));
  }

  // --- insertion -------------------------------------------------------------------------------

  void progress() {
    if (!o_.progress) return;
    const double s = seconds();
    if (s - last_progress_ < 0.25) return;
    last_progress_ = s;
    o_.progress({phase_, dt_.size(), seg_q_.size() + face_q_.size() + tet_q_.size(), s});
  }

  // Inserts x; queues what its insertion may have broken (subsegments and subfacets at the
  // vertices of its cavity) and, in the quality phase, the new cells. The new vertex, or none.
  VertexId put(const Point3& x, const VertexInfo& info, VertexId hint) {
    if (dt_.size() >= o_.max_points) {
      throw RefineLimitReached(
          "refine: the vertex guard stopped the refinement at " + std::to_string(dt_.size()) +
              " vertices (--max-points), about to insert (" + std::to_string(x.x) + ", " +
              std::to_string(x.y) + ", " + std::to_string(x.z) + ") in the " + phase_ +
              " phase; so far " + std::to_string(st_.subsegment_splits) + " subsegment, " +
              std::to_string(st_.arc_splits) + " arc and " + std::to_string(st_.subfacet_splits) +
              " subfacet splits (" + std::to_string(st_.subfacet_fallbacks) + " at a centroid), " +
              std::to_string(st_.circumcentres) + " circumcentres",
          dt_.size(), x, phase_);
    }
    const auto ins = dt_.insert(x, info, hint);
    if (!ins.inserted) {
      // A free vertex that turns out to lie where a facet or segment vertex is wanted becomes
      // one, so that the facet's plane triangulation has it.
      if (dt_.info(ins.id).kind == VertexKind::free && info.kind != VertexKind::free &&
          info.kind != VertexKind::on_segment) {
        dt_.set_info(ins.id, info);
        edited();
        add_to_planes(ins.id, hint);
        queue_around(ins.id, nullptr);
        return ins.id;
      }
      return delaunay::none;
    }
    const VertexId v = ins.id;
    edited();
    // The cavity's vertices: all on its boundary (it is star-shaped from v), so v's neighbours.
    const auto zone = dt_.neighbours(v);
    grow_vertex_maps();
    add_to_planes(v, hint);
    // A subfacet or subsegment the insertion removed had all its corners on the cavity's
    // boundary; new subfacets and subsegments have v as a corner (all of them: v's neighbours
    // in a facet's plane triangulation need not be in the cavity when the facet is not yet
    // conforming there).
    std::vector<VertexId> around = zone;
    around.push_back(v);
    std::sort(around.begin(), around.end());
    // A free vertex changes no facet's plane triangulation, and improve() inserts one only when
    // no face on a facet lies between two of its conflict cells (those are split instead): it
    // removes no subfacet, and only subsegments are queued around it.
    const bool facets = info.kind != VertexKind::free;
    queue_around(v, nullptr, facets);
    for (VertexId u : zone)
      queue_around(u, &around, facets);
    if (quality_) untagged_.push_back(v); // tagged when conform() has restored the facets
    progress();
    return v;
  }

  // Counts an edit of the cells or of a vertex's info; the last fill's mesh no longer stands.
  void edited() {
    ++edits_;
    if (!fill_mesh_.points.empty()) fill_mesh_ = TetMesh{};
  }

  // Queues the subsegments and subfacets at u whose corners are all in `among` (sorted), or all
  // of them when `among` is null; the subsegments only when `facets` is false.
  void queue_around(VertexId u, const std::vector<VertexId>* among, bool facets = true) {
    auto in = [&](VertexId w) {
      return !among || std::binary_search(among->begin(), among->end(), w);
    };
    std::vector<std::pair<std::uint32_t, std::size_t>> at;
    subsegments_at(u, at);
    for (const auto& [s, i] : at)
      if (in(g_.segments[s].vertices[i]) && in(g_.segments[s].vertices[i + 1]))
        queue_segment(g_.segments[s].vertices[i], g_.segments[s].vertices[i + 1]);
    if (!facets) return;
    for (std::uint32_t f : member_.facets_of(dt_.info(u))) {
      const FacetPlane& fp = planes_[f];
      const auto h = fp.handle.find(u);
      if (h == fp.handle.end()) continue;
      auto fc = fp.dt.incident_faces(h->second), done = fc;
      if (fc == nullptr) continue;
      do {
        if (!fp.dt.is_infinite(fc) && in(fc->vertex(0)->info()) && in(fc->vertex(1)->info()) &&
            in(fc->vertex(2)->info()))
          queue_face(f,
                     sorted(fc->vertex(0)->info(), fc->vertex(1)->info(), fc->vertex(2)->info()));
      } while (++fc != done);
    }
  }

  void queue_segment(VertexId u, VertexId w) {
    const auto key = std::minmax(u, w);
    if (seg_pending_.insert(key).second) seg_q_.push_back(key);
  }
  void queue_face(std::uint32_t f, const Face& face) {
    if (face_pending_.insert({f, face}).second) face_q_.push_back({f, face});
  }

  // Region tags of the cells made since the last tagging, once conformity is restored: across
  // each face between such a cell and an older one (whose tag stands) from the older one, then
  // between the new cells across faces on no facet. They are the cells around the vertices
  // inserted since (every cell an insertion makes has the new vertex as a corner, and vertices
  // are never removed). Tagging each new vertex's star at once instead passed tags on through
  // facets not yet restored: on bm2_ec_lever-A.stp a debug build (not committed) found two
  // tags, outside and inside, meeting across a face on no facet in 1.8% of the stars (5001 of
  // 284524), during the splits of conform() after a circumcentre (faces of a subfacet split on
  // facet 62 to vertices of facet 38, 15 subfacets queued).
  void tag_new_cells() {
    std::sort(untagged_.begin(), untagged_.end());
    untagged_.erase(std::unique(untagged_.begin(), untagged_.end()), untagged_.end());
    struct Made {
      CellVertices cell;
      delaunay::Delaunay::CellRef ref;
    };
    std::vector<Made> made;
    std::unordered_map<const void*, std::uint32_t> index; // by the cells' references
    for (VertexId v : untagged_)
      for (const auto& sc : dt_.star(v))
        if (index.emplace(sc.ref.cell, std::uint32_t(made.size())).second)
          made.push_back({sc.cell, sc.ref});
    untagged_.clear();
    constexpr std::uint32_t kOld = std::numeric_limits<std::uint32_t>::max();
    std::vector<std::int64_t> tag(made.size(), -1);
    std::vector<std::array<std::uint32_t, 4>> next(made.size(), {kOld, kOld, kOld, kOld});
    auto on_facet = [&](const CellVertices& c, int k) {
      const Face f = sorted(c[(k + 1) % 4], c[(k + 2) % 4], c[(k + 3) % 4]);
      return member_.facet_of_face(dt_, f[0], f[1], f[2]) >= 0;
    };
    for (std::uint32_t i = 0; i < made.size(); ++i) {
      const CellVertices& c = made[i].cell;
      const auto across = dt_.across(c, made[i].ref);
      if (!across) continue;
      for (int k = 0; k < 4; ++k) {
        const auto& a = (*across)[std::size_t(k)];
        if (a.ref.cell != nullptr) {
          const auto it = index.find(a.ref.cell);
          if (it != index.end()) {
            next[i][std::size_t(k)] = it->second;
            continue;
          }
        }
        // An older cell (or the outside of the hull) across a face on no facet: its tag. Two
        // older cells of different tags so are the tags of two regions meeting, counted.
        const std::int64_t t = a.opposite == delaunay::none ? 0 : a.tag;
        if (tag[i] == t || on_facet(c, k)) continue;
        if (tag[i] < 0)
          tag[i] = t;
        else
          ++st_.tag_clashes;
      }
    }
    // Breadth first from those across faces on no facet, each face looked at from its tagged
    // side once.
    std::vector<std::uint32_t> todo;
    todo.reserve(made.size());
    for (std::uint32_t i = 0; i < made.size(); ++i)
      if (tag[i] >= 0) todo.push_back(i);
    for (std::size_t q = 0; q < todo.size(); ++q) {
      const std::uint32_t i = todo[q];
      for (int k = 0; k < 4; ++k) {
        const std::uint32_t j = next[i][std::size_t(k)];
        if (j == kOld || tag[j] == tag[i] || on_facet(made[i].cell, k)) continue;
        if (tag[j] >= 0) {
          if (i < j) ++st_.tag_clashes; // seen from both sides
          continue;
        }
        tag[j] = tag[i];
        todo.push_back(j);
      }
    }
    for (std::uint32_t i = 0; i < made.size(); ++i) {
      const std::uint32_t t = tag[i] < 0 ? 0 : std::uint32_t(tag[i]);
      dt_.set_cell_tag(made[i].cell, made[i].ref, t);
      if (t > 0) consider(made[i].cell, t, made[i].ref);
    }
  }

  // --- quality ---------------------------------------------------------------------------------

  // Tags the domain by the flood fill (regions and their volume bounds with it), and refines its
  // poor tetrahedra by the rules of phase 2.
  void refine_domain() {
    if (edits_ != tagged_at_) tag();
    dt_.for_each_cell(
        [&](const CellVertices& cv, std::uint32_t& tag, delaunay::Delaunay::CellRef ref) {
          if (tag > 0) consider(cv, tag, ref);
        });
    drain();
    retry_left();
  }

  // Tags the domain by the flood fill, and its regions' volume bounds with it.
  void tag() {
    tagged_at_ = edits_;
    ++fills_;
    untagged_.clear(); // the fill tags every cell
    st_.domain = tag_domain(dt_, plc_, tri_, regions_, &fill_mesh_);
    region_max_volume_.assign(regions_.size() + 1, o_.max_volume);
    for (std::size_t k = 0; k < regions_.size(); ++k)
      for (const auto& seed : plc_.regions)
        if (std::llround(seed.attribute) == regions_[k] && seed.max_volume > 0)
          region_max_volume_[k + 1] = seed.max_volume;
  }

  // The tetrahedra the adaptive rule left, tried again while that inserts anything: those still
  // there, still poor and still with their circumcentre in the collar region are left again.
  void retry_left() {
    for (bool again = true; again;) {
      const std::size_t before = dt_.size();
      std::vector<CellVertices> left;
      left.swap(left_);
      for (const auto& cv : left) {
        const auto tag = dt_.cell_tag(cv);
        if (!tag || *tag == 0 || !poor(cv, *tag)) continue;
        consider(cv, *tag); // improve() leaves it again if it is still in the region
      }
      drain();
      again = dt_.size() != before;
    }
  }

  // Whether cv is to be refined; its radius-edge ratio in *ratio when that was computed.
  bool poor(const CellVertices& cv, std::uint32_t tag, double* ratio = nullptr) const {
    if (member_.flat_on_facet(dt_, cv) != FlatCell::none) return false; // dropped from the mesh
    const Point3 &a = dt_.point(cv[0]), &b = dt_.point(cv[1]), &c = dt_.point(cv[2]),
                 &d = dt_.point(cv[3]);
    const double r = robust_radius_edge_ratio(a, b, c, d);
    if (ratio != nullptr) *ratio = r;
    if (r > p_.mu) return true;
    if (o_.max_edge > 0) {
      const Point3* q[4] = {&a, &b, &c, &d};
      for (int i = 0; i < 4; ++i)
        for (int j = i + 1; j < 4; ++j)
          if (dist(*q[i], *q[j]) > o_.max_edge) return true;
    }
    const double vmax = tag < region_max_volume_.size() ? region_max_volume_[tag] : o_.max_volume;
    if (vmax > 0 && std::abs(dot(sub(b, a), cross(sub(c, a), sub(d, a)))) / 6 > vmax) return true;
    return false;
  }

  void consider(const CellVertices& cv, std::uint32_t tag, delaunay::Delaunay::CellRef ref = {}) {
    double r = 0;
    if (!poor(cv, tag, &r)) return;
    tet_q_.push({std::isfinite(r) ? r : 1e300, cv, ref, tag, fills_});
  }

  // --- slivers ---------------------------------------------------------------------------------

  // Slivers found: (least dihedral angle, corners, reference).
  using Slivers = std::vector<std::tuple<double, CellVertices, delaunay::Delaunay::CellRef>>;
  static constexpr int kSliverAttempts = 12;
  // More rounds do not leave fewer slivers: at 24 rounds slit-1.smesh gets 393 sliver points
  // and keeps 480 slivers, at 8 rounds 118 and 361 (the collar region's insertions make new
  // ones there).
  static constexpr int kSliverRounds = 8;
  // Rounds of the final retagging (each refines what the fill's tags found poor).
  static constexpr int kRetagRounds = 8;
  bool sliver(const CellVertices& cv, std::uint32_t tag, double* angle = nullptr) const {
    if (tag == 0 || member_.flat_on_facet(dt_, cv) != FlatCell::none) return false;
    const double a =
        min_dihedral_deg(dt_.point(cv[0]), dt_.point(cv[1]), dt_.point(cv[2]), dt_.point(cv[3]));
    if (angle != nullptr) *angle = a;
    return a < o_.min_dihedral_deg;
  }

  // Rounds over the domain's slivers, smallest angle first, each tried at most
  // kSliverAttempts times over all rounds, by the rules of phase 2 (improve_by); conformity and
  // quality are restored after each, as in phase 2. The rounds stop when one inserts nothing, and
  // after kSliverRounds: a radius-edge bound has a termination argument, a dihedral bound does not
  // (Shewchuk 1998; CGAL's Mesh_3 and TetGen bound slivers by optimisation, which would give up
  // exact Delaunay), so this phase is bounded by counts, and verify reports what is left.
  void remove_slivers() {
    phase_ = "slivers";
    Slivers found;
    dt_.for_each_cell(
        [&](const CellVertices& cv, std::uint32_t& tag, delaunay::Delaunay::CellRef ref) {
          double a = 0;
          if (sliver(cv, tag, &a)) found.emplace_back(a, cv, ref);
        });
    st_.slivers_found = found.size();
    std::map<CellVertices, int> tried;
    for (int round = 0; round < kSliverRounds; ++round) {
      // Ties (mirror images have equal angles) by the corners, never by the cell's address.
      std::sort(found.begin(), found.end(), [](const auto& x, const auto& y) {
        return std::get<0>(x) != std::get<0>(y) ? std::get<0>(x) < std::get<0>(y)
                                                : std::get<1>(x) < std::get<1>(y);
      });
      const auto since = VertexId(dt_.size());
      std::size_t inserted = 0;
      for (const auto& [a, cv, ref] : found) {
        CellVertices key = cv;
        std::sort(key.begin(), key.end());
        if (++tried[key] > kSliverAttempts) continue;
        const auto tag = dt_.cell_tag(cv, ref);
        if (!tag || !sliver(cv, *tag)) continue; // gone with an earlier insertion
        if (!improve_sliver(cv, ref)) continue;
        ++inserted;
        conform();
        drain();
      }
      found = slivers_since(found, since);
      if (inserted == 0) break;
    }
    st_.slivers_left = found.size();
  }

  // The domain's slivers now, from `before` (the slivers when vertex `since` was next) and the
  // cells made since: a cell made since has a corner inserted since (each is taken at its
  // newest corner), and in this phase an older cell keeps its corners and tag and can only
  // gain facets at a corner (put() makes a free vertex a facet vertex), which makes no sliver.
  // So these are the slivers a scan of every cell finds, in the same corner order.
  Slivers slivers_since(const Slivers& before, VertexId since) const {
    Slivers now;
    double a = 0;
    for (const auto& [old_angle, cv, ref] : before) {
      const auto tag = dt_.cell_tag(cv, ref);
      if (tag && sliver(cv, *tag, &a)) now.emplace_back(a, cv, ref);
    }
    for (VertexId v = since; v < dt_.size(); ++v)
      for (const auto& sc : dt_.star(v))
        if (*std::max_element(sc.cell.begin(), sc.cell.end()) == v && sliver(sc.cell, sc.tag, &a))
          now.emplace_back(a, sc.cell, sc.ref);
    return now;
  }

  // The face of cv of largest area (sorted corners).
  Face largest_face(const CellVertices& cv) const {
    Face best{};
    double area = -1;
    for (int k = 0; k < 4; ++k) {
      const Face f = sorted(cv[(k + 1) % 4], cv[(k + 2) % 4], cv[(k + 3) % 4]);
      const double a2 =
          norm(cross(sub(dt_.point(f[1]), dt_.point(f[0])), sub(dt_.point(f[2]), dt_.point(f[0]))));
      if (a2 > area) area = a2, best = f;
    }
    return best;
  }

  // The centre of the circumcircle of cv's largest face: strictly inside cv's circumsphere (it
  // is the sphere centre's foot on that face's plane), so inserting it removes cv; and stable
  // where cv's own circumcentre is not (four corners near one circle leave the sphere's centre
  // anywhere along the circle's axis).
  bool improve_sliver(const CellVertices& cv, delaunay::CellRef ref) {
    const Face best = largest_face(cv);
    const Point3 x =
        collarmesh::circumcentre(dt_.point(best[0]), dt_.point(best[1]), dt_.point(best[2]));
    if (!is_finite(x)) return false;
    const std::size_t before = dt_.size();
    improve_by(cv, x, true, ref);
    return dt_.size() != before;
  }

  // Splits the flat tetrahedra on a facet that have domain cells on both sides of it, at the
  // circumcentre of their largest face (rules of split_subfacet). Answers how many it split.
  std::size_t split_flat_on_internal_facets() {
    struct Flat {
      CellVertices cv;
      delaunay::Delaunay::CellRef ref;
      std::uint32_t facet;
    };
    std::vector<Flat> flat;
    dt_.for_each_cell([&](const CellVertices& cv, std::uint32_t&, delaunay::Delaunay::CellRef ref) {
      std::uint32_t facet = 0;
      if (member_.flat_on_facet(dt_, cv, &facet) == FlatCell::wall)
        flat.push_back({cv, ref, facet});
    });
    std::size_t split = 0;
    for (const auto& [cv, ref, facet] : flat) {
      const auto across = dt_.across(cv, ref);
      if (!across) continue; // gone with an earlier split
      const Point3 n = unit(plc_.facets[facet].normal);
      const Point3& o = dt_.point(cv[0]);
      bool above = false, below = false;
      for (const auto& a : *across) {
        if (a.opposite == delaunay::none || a.tag == 0) continue;
        const double side = dot(n, sub(dt_.point(a.opposite), o));
        (side > 0 ? above : below) = true;
      }
      if (!(above && below)) continue;
      const Face best = largest_face(cv);
      const std::size_t before = dt_.size();
      split_subfacet(facet, best);
      if (dt_.size() != before) ++split;
    }
    st_.flat_split += split;
    return split;
  }

  // Works through the poor tetrahedra, restoring conformity after each.
  void drain() {
    while (!tet_q_.empty()) {
      const Queued q = tet_q_.top();
      tet_q_.pop();
      const CellVertices& cv = q.cell;
      const auto tag = dt_.cell_tag(cv, q.ref);
      if (!tag || *tag == 0) continue;
      // A cell still standing has the corners it was found poor with: under the same tag of the
      // same fill (so the same volume bound) only its flatness can have changed (a corner that
      // became a facet vertex), so only that is asked again, not its radius-edge ratio.
      const bool same = *tag == q.tag && q.fill == fills_;
      if (same ? member_.flat_on_facet(dt_, cv) != FlatCell::none : !poor(cv, *tag)) continue;
      improve(cv, q.ref);
      conform();
    }
  }

  // Tries to remove the poor tetrahedron cv by its circumcentre.
  void improve(const CellVertices& cv, delaunay::CellRef ref) {
    const Point3 x = circumcentre(cv);
    if (!is_finite(x)) {
      ++st_.left_unsplittable;
      return;
    }
    improve_by(cv, x, false, ref);
  }

  // Inserts x to remove cv, by the rules of phase 2: unless x lies beyond a subfacet or would
  // encroach a subsegment, an arc or a subfacet, which is then split instead (and a poor cv is
  // queued again). The adaptive rule: when x lies in the collar region, cv is left instead of
  // splitting anything; an x there that nothing rejects is inserted like any other. For a
  // sliver, the rounds of remove_slivers try it again instead of the queue.
  // `ref` refers to cv (as the queue or the cell list had it): the walks start there.
  void improve_by(const CellVertices& cv, const Point3& x, bool for_sliver,
                  delaunay::CellRef ref = {}) {
    const bool in_region = region_.contains(x);
    auto leave = [&]() {
      if (!for_sliver) left_.push_back(cv);
    };
    auto count_rejected = [&]() { ++(for_sliver ? st_.slivers_rejected : st_.rejected); };
    auto count_unsplittable = [&]() {
      if (!for_sliver) ++st_.left_unsplittable;
    };
    auto again = [&]() {
      if (!for_sliver) requeue(cv);
    };
    auto insert = [&]() {
      if (put(x, {VertexKind::free, -1, 0}, cv[0]) != delaunay::none)
        ++(for_sliver ? st_.sliver_points : st_.circumcentres);
    };
    const Beyond past = beyond(cv, x, ref, in_region ? kRegionWalkCells : kWalkCells);
    if (past.cut && in_region) {
      if (!for_sliver) ++st_.left_far;
      return leave();
    }
    if (past.facet >= 0) {
      // x beyond a facet is dealt with where the walk meets it, so the adaptive rule asks the
      // region there too. A flat tetrahedron across a fold (two facets a small angle apart) has
      // its corners and that point by the segment, its circumcentre far out: splitting the
      // collar's subfacets there split the segment, shrank the region, and let the next one in
      // (bm2_ec_lever-A.stp, 0.78 degrees).
      if (in_region || region_.contains(past.at)) return leave();
      count_rejected();
      // A sliver's point beyond a facet splits nothing: a sliver's circumsphere is no measure of
      // the subfacets near it, and splits towards a corner of small angle cascaded there
      // (pinion_small.off: 561530 subfacet splits in the sliver phase, converging on one input
      // point). The phase has no termination argument to keep (see remove_slivers).
      if (for_sliver) return;
      const auto f = std::uint32_t(past.facet);
      const Face at = subfacet_at(f, past.at, past.face);
      if (!encroached_from(cv, x, f, at)) {
        ++st_.left_beyond;
        return;
      }
      ++st_.beyond_splits;
      split_subfacet(f, at);
      again();
      return;
    }
    if (past.hull) {
      count_unsplittable();
      return;
    }
    if (in_region) {
      // The adaptive rule needs only whether x would be rejected (see first_rejection).
      switch (first_rejection(x, past.near(cv[0]))) {
      case Rejection::rejected:
        return leave();
      case Rejection::zone_too_large:
        if (!for_sliver) ++st_.left_large_zone;
        return leave();
      case Rejection::unsplittable:
        count_unsplittable();
        return;
      case Rejection::none:
        break;
      }
      insert();
      return;
    }
    std::size_t infinite = 0;
    const auto cells = dt_.conflict_cell_list(x, past.near(cv[0]), &infinite);
    if (cells.empty()) {
      count_unsplittable();
      return;
    }
    std::vector<VertexId> zone;
    for (const auto& c : cells)
      zone.insert(zone.end(), c.begin(), c.end());
    std::sort(zone.begin(), zone.end());
    zone.erase(std::unique(zone.begin(), zone.end()), zone.end());

    if (split_encroached_subsegment(x, zone) || split_encroached_arc(x, zone)) {
      count_rejected();
      again();
      return;
    }
    // Subfacets the insertion would remove (a face of two conflict cells) or encroach. Only a
    // face whose corners all lie on facets can be one: the others are left out before the sort
    // (in the volume, most conflict cells have no such face).
    std::vector<std::pair<Face, std::uint32_t>> faces; // (face, its conflict cell)
    for (std::uint32_t ci = 0; ci < cells.size(); ++ci) {
      const auto& c = cells[ci];
      int off = 0, off_corner = 0; // corners on no facet, and one of them
      for (int k = 0; k < 4 && off < 2; ++k)
        if (member_.facets_of(dt_.info(c[k])).empty()) ++off, off_corner = k;
      for (int k = 0; k < 4; ++k)
        if (off == 0 || (off == 1 && k == off_corner))
          faces.push_back({sorted(c[(k + 1) % 4], c[(k + 2) % 4], c[(k + 3) % 4]), ci});
    }
    std::sort(faces.begin(), faces.end());
    // A face between a conflict cell flat on its facet (four corners on it, a wall) and another
    // conflict cell goes, but the flat cell's faces towards the other side stay on the cavity's
    // boundary and cover the same piece of facet: the facet is cut only when conflict cells lie
    // against the flat cell on both sides. Counting such a face as removed split subfacets of
    // the collar (whose cocircular points make flat cells) for circumcentres that left the
    // facet whole, and those splits cascaded on tests/data/hand-1143.off.
    std::map<std::uint32_t, int> flat_sides; // flat conflict cell -> sides met (1 above, 2 below)
    auto flat_on = [&](std::uint32_t ci, std::int32_t facet) {
      std::uint32_t on = 0;
      return member_.flat_on_facet(dt_, cells[ci], &on) == FlatCell::wall &&
             on == std::uint32_t(facet);
    };
    for (std::size_t i = 0; i < faces.size();) {
      std::size_t j = i + 1;
      while (j < faces.size() && faces[j].first == faces[i].first)
        ++j;
      const Face f = faces[i].first;
      const std::size_t n = j - i;
      const std::uint32_t c1 = faces[i].second, c2 = faces[j - 1].second;
      i = j;
      const std::int32_t facet = member_.facet_of_face(dt_, f[0], f[1], f[2]);
      if (facet < 0 || on_segments_without_area(f)) continue;
      bool removed = n == 2;
      if (removed) {
        const bool flat1 = flat_on(c1, facet), flat2 = flat_on(c2, facet);
        if (flat1 != flat2) {
          const std::uint32_t flat = flat1 ? c1 : c2, other = flat1 ? c2 : c1;
          VertexId apex = cells[other][0];
          for (VertexId v : cells[other])
            if (v != f[0] && v != f[1] && v != f[2]) apex = v;
          const double side =
              dot(plc_.facets[std::size_t(facet)].normal, sub(dt_.point(apex), dt_.point(f[0])));
          removed = (flat_sides[flat] |= side > 0 ? 1 : 2) == 3;
        }
      }
      if (removed || encroaches_subfacet(x, dt_.point(f[0]), dt_.point(f[1]), dt_.point(f[2]))) {
        count_rejected();
        split_subfacet(std::uint32_t(facet), subfacet_at(std::uint32_t(facet), centroid(f), f));
        again();
        return;
      }
    }
    if (infinite > 0) {
      count_unsplittable();
      return;
    }
    insert();
  }

  // Whether x, or a vertex of cv off facet `facet`, encroaches its subfacet f. When x lies beyond
  // f, the part of cv's empty circumsphere on cv's side of f's plane is the smaller cap and
  // holds cv's vertices; where the cap's circle lies within the facet, a vertex of cv (or x)
  // encroaches a subfacet there (Shewchuk's lemma), and splitting it makes progress: when x
  // encroaches it, its circumradius exceeds half of cv's. A vertex on the facet encroaches none
  // of its subfacets but by rounding (they are Delaunay in its plane). A subfacet nobody
  // encroaches is left: splitting it does not remove cv, and the next walk crosses the smaller
  // subfacet at the same point (measured on pinion_small.off: cascades of hundreds of thousands
  // of subfacet splits, each about 0.7 of the last, around one point).
  bool encroached_from(const CellVertices& cv, const Point3& x, std::uint32_t facet,
                       const Face& f) const {
    const Point3 &p = dt_.point(f[0]), &q = dt_.point(f[1]), &r = dt_.point(f[2]);
    if (encroaches_subfacet(x, p, q, r)) return true;
    for (VertexId v : cv) {
      const auto& on = member_.facets_of(dt_.info(v));
      if (!std::binary_search(on.begin(), on.end(), facet) &&
          encroaches_subfacet(dt_.point(v), p, q, r))
        return true;
    }
    return false;
  }

  // Where the walk from cv's centroid to x (CGAL's segment traverser) meets the boundary: the
  // first face on a facet it crosses (Shewchuk's and TetGen's rule: x lies beyond that subfacet,
  // which is split instead); when x is beyond the convex hull, the face on a facet of the walk's
  // last cell that x lies beyond (the domain's boundary there), or `hull` alone when there is none.
  // `at` is where the walk meets the facet's plane (the face's centroid if it runs parallel to
  // it): the subfacet x lies beyond is the one there. The face crossed may be another face on
  // the facet, over flat tetrahedra (four corners on it, flat but for rounding) that hold facet
  // vertices inside it (pinion_small.off: splits at the centroid of such a face never removed it
  // and went on at that point). The walk's last cell is where a search around x starts
  // (near()): from a corner of cv it would walk there again, around that corner first.
  //
  // How far the walk goes: far enough for any circumcentre outside the collar region, whose
  // rules need to know whether it lies beyond a facet. For one inside the region the walk only
  // serves the search of first_rejection, and the region may keep any poor tetrahedron: a walk
  // of more cells than kRegionWalkCells leaves the tetrahedron (`left_far`). On mpi.off the
  // walks of the quality phase's first 80000 circumcentres, all but 0.1% in the region, crossed
  // 2451 to 7591 cells on average, 0.24 to 1.4 ms each (debug counters, not committed): fans
  // of flat tetrahedra around segments 0.0046 degrees apart; 23 of the 80000 were inserted.
  static constexpr std::size_t kWalkCells = 100000;
  static constexpr std::size_t kRegionWalkCells = 64;
  struct Beyond {
    std::int32_t facet = -1;
    Face face{};
    Point3 at{};
    bool hull = false;
    bool cut = false; ///< the walk was stopped at its bound before it met a facet or x
    CellVertices last{};
    delaunay::CellRef last_ref{};
    delaunay::Near near(VertexId otherwise) const {
      return {otherwise, last_ref.cell != nullptr ? &last : nullptr, last_ref};
    }
  };
  Beyond beyond(const CellVertices& cv, const Point3& x, delaunay::CellRef ref,
                std::size_t max_cells = kWalkCells) const {
    Beyond out;
    const Point3 g = mul(0.25, add(add(dt_.point(cv[0]), dt_.point(cv[1])),
                                   add(dt_.point(cv[2]), dt_.point(cv[3]))));
    auto found = [&](std::int32_t facet, const Face& face) {
      out.facet = facet;
      out.face = face;
      const Point3& n = plc_.facets[std::size_t(facet)].normal;
      const double t = dot(sub(dt_.point(face[0]), g), n) / dot(sub(x, g), n);
      out.at = std::isfinite(t) && t >= 0 && t <= 1 ? add(g, mul(t, sub(x, g))) : centroid(face);
      return out;
    };
    // The walk stops at the first face on a facet between two of its cells.
    bool left_hull = false, have_prev = false, hit = false;
    CellVertices prev{};
    std::size_t walked = 0;
    dt_.for_each_cell_along(
        g, x, delaunay::Near{cv[0], &cv, ref}, max_cells + 1,
        [&](const CellVertices& c) {
          out.last = c;
          if (++walked > max_cells) return !(out.cut = true);
          if (have_prev) {
            Face shared{};
            int n = 0;
            for (VertexId v : prev)
              if (std::find(c.begin(), c.end(), v) != c.end() && n < 3) shared[n++] = v;
            if (n == 3) {
              std::sort(shared.begin(), shared.end());
              const std::int32_t facet =
                  member_.facet_of_face(dt_, shared[0], shared[1], shared[2]);
              if (facet >= 0 && !on_segments_without_area(shared)) {
                found(facet, shared);
                return !(hit = true);
              }
            }
          }
          prev = c;
          have_prev = true;
          return true;
        },
        &left_hull, &out.last_ref);
    if (hit || out.cut) return out;
    out.hull = left_hull;
    if (!left_hull || !have_prev) return out;
    const CellVertices& last = prev;
    const K::Point_3 kx(x.x, x.y, x.z);
    auto kp = [&](VertexId v) {
      const Point3& q = dt_.point(v);
      return K::Point_3(q.x, q.y, q.z);
    };
    for (int k = 0; k < 4; ++k) {
      const Face f = sorted(last[(k + 1) % 4], last[(k + 2) % 4], last[(k + 3) % 4]);
      const std::int32_t facet = member_.facet_of_face(dt_, f[0], f[1], f[2]);
      if (facet < 0 || on_segments_without_area(f)) continue;
      const auto side_x = CGAL::orientation(kp(f[0]), kp(f[1]), kp(f[2]), kx);
      const auto side_in = CGAL::orientation(kp(f[0]), kp(f[1]), kp(f[2]), kp(last[k]));
      if (side_x == CGAL::COPLANAR || side_x == side_in) continue;
      return found(facet, f);
    }
    return out;
  }

  // Whether inserting x (not beyond a facet) would be rejected: it encroaches a subsegment or an
  // arc at a vertex of its conflict zone, or a subfacet on the zone, or the zone holds a face on
  // a facet between two of its cells; `unsplittable` when the zone is empty or unbounded. The
  // zone is searched only until the first reason: where this is asked (the collar region, and
  // slivers) zones run to hundreds of cells, arcs and cap points lying on common spheres
  // (measured on spike-10-10.smesh: 380 on average against 32 outside the region).
  // It is searched no further than kZoneSearchCells cells: a zone with more and no reason among
  // them is `zone_too_large`, and the adaptive rule leaves the tetrahedron as if rejected (the
  // region may keep any poor tetrahedron; the search only buys quality where an insertion is
  // harmless). On mpi.off every one of the first 20000 such searches of its quality phase found
  // a reason, after 102 cells on average, and they took 1.4 ms each (debug counters).
  static constexpr std::size_t kZoneSearchCells = 64;
  enum class Rejection { none, rejected, unsplittable, zone_too_large };
  Rejection first_rejection(const Point3& x, const delaunay::Near& start) {
    bool rejected = false, infinite = false, any = false, too_large = false;
    std::size_t searched = 0;
    ++epoch_;
    facet_faces_.clear();
    std::vector<std::pair<std::uint32_t, std::size_t>> at;
    dt_.for_each_conflict_cell(x, start, [&](const CellVertices& c, bool inf) {
      if (inf) {
        infinite = true;
        return true;
      }
      any = true;
      if (++searched > kZoneSearchCells) return !(too_large = true);
      for (VertexId u : c) {
        if (u >= seen_.size()) seen_.resize(u + 1024, 0);
        if (seen_[u] == epoch_) continue;
        seen_[u] = epoch_;
        if (encroached_subsegment_at(x, u, at) || encroached_arc_at(x, u))
          return !(rejected = true);
      }
      for (int k = 0; k < 4; ++k) {
        const Face f = sorted(c[(k + 1) % 4], c[(k + 2) % 4], c[(k + 3) % 4]);
        if (member_.facet_of_face(dt_, f[0], f[1], f[2]) < 0 || on_segments_without_area(f))
          continue;
        if (facet_faces_.count(f) ||
            encroaches_subfacet(x, dt_.point(f[0]), dt_.point(f[1]), dt_.point(f[2])))
          return !(rejected = true);
        facet_faces_.insert(f);
      }
      return true;
    });
    if (rejected) return Rejection::rejected;
    if (too_large) return Rejection::zone_too_large;
    if (!any || infinite) return Rejection::unsplittable;
    return Rejection::none;
  }

  // The subfacet of facet f (a triangle of its plane triangulation) holding x, a point of f; the
  // tetrahedralization's face on f may be another triangulation of cocircular corners.
  Face subfacet_at(std::uint32_t f, const Point3& x, const Face& otherwise) const {
    const FacetPlane& fp = planes_[f];
    // The walk starts at a corner of `otherwise`, near x (anchor.off spent half of its quality
    // phase in walks from CGAL's default start).
    const auto fh = fp.dt.locate(fp.flat(x), fp.face_at(otherwise[0]));
    if (fh == nullptr || fp.dt.is_infinite(fh)) return otherwise;
    return sorted(fh->vertex(0)->info(), fh->vertex(1)->info(), fh->vertex(2)->info());
  }

  // A rejected tetrahedron is tried again, at most kMaxRejections times: a split that leaves it
  // standing that often is not making progress on it (rounding, or a face on a facet that no
  // split in the facet's plane reaches), and it is left, counted apart from the adaptive rule.
  static constexpr int kMaxRejections = 8;
  void requeue(const CellVertices& cv) {
    const auto tag = dt_.cell_tag(cv);
    if (!tag || *tag == 0) return;
    CellVertices key = cv;
    std::sort(key.begin(), key.end());
    if (++rejections_[key] > kMaxRejections) {
      stuck_.push_back(cv);
      return;
    }
    consider(cv, *tag);
  }

  // --- conformity ------------------------------------------------------------------------------

  void conform() {
    while (!seg_q_.empty() || !face_q_.empty()) {
      if (!seg_q_.empty()) {
        const auto [u, w] = seg_q_.front();
        seg_q_.pop_front();
        seg_pending_.erase({u, w});
        std::uint32_t s = 0;
        std::size_t i = 0;
        if (!subsegment_of(u, w, s, i)) continue;
        if (subsegment_missing(s, u, w)) {
          if (split_subsegment(s, i)) ++st_.subsegment_splits;
        }
        continue;
      }
      const auto [f, face] = face_q_.front();
      face_q_.pop_front();
      face_pending_.erase({f, face});
      if (subfacet_missing(f, face)) split_subfacet(f, face);
    }
    if (!untagged_.empty()) tag_new_cells();
  }

  // The queue misses a subfacet whose split point encroached a subsegment or an arc (split
  // instead) when no later split's cavity reaches it: queueing it again right after that split
  // was measured to cascade (slit-1.smesh: past 23k vertices in 16 s, against 6.3k in 0.9 s).
  // Instead, once the queue is dry, every facet's plane triangulation is scanned for missing
  // subfacets and those are queued, for at most kRescans rounds.
  static constexpr int kRescans = 16;
  // Calls visit(f, face) on every triangle of every facet's plane triangulation.
  template <class Visit> void for_each_plane_face(Visit visit) const {
    for (std::uint32_t f = 0; f < planes_.size(); ++f)
      for (auto it = planes_[f].dt.finite_faces_begin(); it != planes_[f].dt.finite_faces_end();
           ++it)
        visit(f, sorted(it->vertex(0)->info(), it->vertex(1)->info(), it->vertex(2)->info()));
  }
  void rescan_and_conform() {
    for (int round = 0; round < kRescans; ++round) {
      std::size_t found = 0;
      for_each_plane_face([&](std::uint32_t f, const Face& face) {
        if (subfacet_missing(f, face)) {
          queue_face(f, face);
          ++found;
        }
      });
      if (found == 0) return;
      st_.subfacets_rescanned += found;
      ++st_.rescans;
      conform();
    }
  }

  bool subsegment_missing(std::uint32_t s, VertexId u, VertexId w) const {
    if (!dt_.is_edge(u, w)) return true;
    for (std::uint32_t f : member_.segment_facets(s)) {
      const FacetPlane& fp = planes_[f];
      const auto hu = fp.handle.find(u), hw = fp.handle.find(w);
      if (hu == fp.handle.end() || hw == fp.handle.end()) continue;
      if (!fp.dt.is_edge(hu->second, hw->second)) return true;
    }
    return false;
  }

  // Whether `face`, a triangle of facet f's plane triangulation, is a subfacet (inside f) that
  // the tetrahedralization lacks: neither a face of it, nor covered (at its centroid) by a face on
  // f around its corners (cocircular corners: the two triangulations may choose differently).
  bool subfacet_missing(std::uint32_t f, const Face& face) const {
    const FacetPlane& fp = planes_[f];
    Dt2::Vertex_handle h[3];
    for (int k = 0; k < 3; ++k) {
      const auto it = fp.handle.find(face[k]);
      if (it == fp.handle.end()) return false;
      h[k] = it->second;
    }
    Dt2::Face_handle fh;
    if (!fp.dt.is_face(h[0], h[1], h[2], fh) || on_segments_without_area(face)) return false;
    const Point3 g = centroid(face);
    if (!member_.inside_facet(f, g)) return false;
    if (dt_.is_face(face[0], face[1], face[2])) return false;
    // Four cocircular corners: t and its neighbour across an edge (b, c) form a quadrilateral
    // the tetrahedralization may split by the other diagonal (a, d); then both its faces are
    // there and cover t.
    for (int k = 0; k < 3; ++k) {
      const int i = fh->index(h[k]);
      const auto nb = fh->neighbor(i);
      if (fp.dt.is_infinite(nb)) continue;
      const VertexId a = face[k], d = nb->vertex(nb->index(fh))->info();
      const VertexId b = face[(k + 1) % 3], c = face[(k + 2) % 3];
      if (dt_.is_face(a, b, d) && dt_.is_face(a, c, d)) return false;
    }
    return true;
  }

  // A subsegment at u that x encroaches, as (segment, index); `at` is scratch.
  std::optional<std::pair<std::uint32_t, std::size_t>>
  encroached_subsegment_at(const Point3& x, VertexId u,
                           std::vector<std::pair<std::uint32_t, std::size_t>>& at) const {
    subsegments_at(u, at);
    for (const auto& [s, i] : at)
      if (encroaches_subsegment(x, g_.segments[s].points[i], g_.segments[s].points[i + 1]))
        return std::pair{s, i};
    return std::nullopt;
  }
  // An arc ending at u whose pi/2-arc-lens holds x; arcs below 2 kMinArcSweep are not split
  // further and protect nothing.
  bool splits_arc(const Point3& x, std::uint32_t a) const {
    return arc_alive_[a] && c_.arcs[a].sweep >= 2 * kMinArcSweep &&
           encroaches_arc(x, c_.arcs[a], kArcLens);
  }
  std::optional<std::uint32_t> encroached_arc_at(const Point3& x, VertexId u) const {
    if (u >= arcs_at_.size()) return std::nullopt;
    for (std::uint32_t a : arcs_at_[u])
      if (splits_arc(x, a)) return a;
    return std::nullopt;
  }
  // The same among the vertices of `zone`.
  std::optional<std::pair<std::uint32_t, std::size_t>>
  encroached_subsegment(const Point3& x, const std::vector<VertexId>& zone) const {
    std::vector<std::pair<std::uint32_t, std::size_t>> at;
    for (VertexId u : zone)
      if (const auto e = encroached_subsegment_at(x, u, at)) return e;
    return std::nullopt;
  }
  std::optional<std::uint32_t> encroached_arc(const Point3& x,
                                              const std::vector<VertexId>& zone) const {
    for (VertexId u : zone)
      if (const auto a = encroached_arc_at(x, u)) return a;
    return std::nullopt;
  }

  // Splits a subsegment that x encroaches, if any, among those at the vertices of `zone`.
  bool split_encroached_subsegment(const Point3& x, const std::vector<VertexId>& zone) {
    const auto e = encroached_subsegment(x, zone);
    if (!e) return false;
    if (!split_subsegment(e->first, e->second)) return false;
    ++st_.subsegment_splits;
    return true;
  }

  // Splits an arc that x encroaches, if any, among those ending at the vertices of `zone`.
  bool split_encroached_arc(const Point3& x, const std::vector<VertexId>& zone) {
    const auto a = encroached_arc(x, zone);
    if (!a) return false;
    split_arc(*a);
    return true;
  }

  // A collar fan triangle (p, a, b): p an input point, a and b on the circle of facet f around
  // p (|pa| = |pb|). Claim 4.11 puts its equatorial ball inside the ball around p and the lens
  // of the arc from a to b. When a vertex on or beyond that sphere lies in the ball, the arc is
  // split at its middle (the SOS strategy), not a subsegment at p: the triangle's circumcentre
  // encroaches the end subsegments at p at every scale, and splitting them only halves the
  // picture (hand.off, input point 1143: facets 1.65 degrees apart sharing only the point).
  // Halving the angle at p takes such a vertex, at elevation phi over f's plane, out of the ball
  // once the angle is below 2 phi. The vertices searched are near_, the corners' neighbours
  // that split_subfacet gathered.
  bool split_collar_fan(std::uint32_t f, const Face& face) {
    for (int k = 0; k < 3; ++k) {
      const VertexId pv = face[k], av = face[(k + 1) % 3], bv = face[(k + 2) % 3];
      if (dt_.info(pv).kind != VertexKind::input_point) continue;
      const Point3 &p = dt_.point(pv), &a = dt_.point(av), &b = dt_.point(bv);
      const double ra = dist(p, a), rb = dist(p, b);
      if (!(std::abs(ra - rb) <= 1e-9 * std::max(ra, rb))) continue;
      const Point3 ua = unit(sub(a, p)), ub = unit(sub(b, p));
      const Point3 bis = add(ua, ub);
      if (std::acos(std::max(-1.0, std::min(1.0, dot(ua, ub)))) < kMinFanAngle || norm(bis) == 0)
        return false;
      bool sos = false;
      for (VertexId w : near_) {
        if (w == pv || w == av || w == bv) continue;
        const Point3& x = dt_.point(w);
        if (dist(p, x) >= ra * (1 - 1e-9) && encroaches_subfacet(x, p, a, b)) {
          sos = true;
          break;
        }
      }
      if (!sos) return false;
      if (av < arcs_at_.size())
        for (std::uint32_t arc : arcs_at_[av])
          if (arc_alive_[arc] && c_.arcs[arc].facet == f &&
              (c_.point_vertex[c_.arcs[arc].from] == bv ||
               c_.point_vertex[c_.arcs[arc].to] == bv)) {
            split_arc(arc);
            ++st_.fan_splits;
            return true;
          }
      add_collar_point(add(p, mul(ra, unit(bis))), f, av);
      ++st_.fan_splits;
      return true;
    }
    return false;
  }

  // A subfacet in f's collar: its centroid in the piece of a live arc of f ending at one of its
  // corners. Claim 4.11 keeps such a triangle Delaunay while the arcs' lenses (and the
  // subsegments' diametral balls) are empty, so when it is missing, or must go, a vertex in its
  // equatorial ball may lie in the pi/2-arc-lens of such an arc: that arc is split at its middle
  // (the SOS strategy), not the triangle by its circumcentre. The circumcentre of a collar
  // triangle lies in the diametral ball of a subsegment at its corners (on a fold of hand.off,
  // two facets 2.14 degrees apart along a segment, the collar points of one lay in the other's
  // join arc lenses and made its collar triangles missing; splitting them split the segment
  // 7063 times on the 8 triangles of tests/data/hand-1143.off). An arc is split only while its
  // sweep is at least 2 kMinArcSweep, so this ends.
  bool split_collar_subfacet(std::uint32_t f, const Face& face) {
    const Point3 g = centroid(face);
    const Point3& n = plc_.facets[f].normal;
    std::vector<std::uint32_t> arcs;
    bool in_collar = false;
    for (VertexId v : face) {
      if (v >= arcs_at_.size()) continue;
      for (std::uint32_t a : arcs_at_[v]) {
        if (!arc_alive_[a] || c_.arcs[a].facet != f) continue;
        arcs.push_back(a);
        in_collar = in_collar || in_collar_piece(c_.arcs[a], n, g);
      }
    }
    if (!in_collar) return false;
    const Point3 &a = dt_.point(face[0]), &b = dt_.point(face[1]), &c = dt_.point(face[2]);
    for (VertexId w : near_) {
      if (w == face[0] || w == face[1] || w == face[2]) continue;
      const Point3& x = dt_.point(w);
      if (!encroaches_subfacet(x, a, b, c)) continue;
      for (std::uint32_t arc : arcs)
        if (splits_arc(x, arc)) {
          split_arc(arc);
          ++st_.collar_arc_splits;
          return true;
        }
    }
    return false;
  }

  void split_subfacet(std::uint32_t f, const Face& face) {
    const Point3 &a = dt_.point(face[0]), &b = dt_.point(face[1]), &c = dt_.point(face[2]);
    Point3 x = collarmesh::circumcentre(a, b, c);
    if (!is_finite(x)) x = centroid(face);
    // A subsegment or arc that x encroaches is split instead. It has an end among the vertices
    // of x's conflict zone or among the neighbours of the face's corners: the zone alone misses
    // many (a diametral ball is no circumsphere: on hand.off, of 51177 circumcentres 872
    // encroached a subsegment at a corner's neighbour, while the zone's vertices found 11), and
    // the corners' stars cost no search, so they go first.
    near_.assign(face.begin(), face.end());
    for (VertexId v : face) {
      dt_.neighbours(v, star_);
      near_.insert(near_.end(), star_.begin(), star_.end());
    }
    std::sort(near_.begin(), near_.end());
    near_.erase(std::unique(near_.begin(), near_.end()), near_.end());
    if (split_collar_fan(f, face) || split_collar_subfacet(f, face)) return;
    if (split_encroached_subsegment(x, near_)) return;
    const auto zone = dt_.conflict_zone(x, face[0]).vertices;
    if (split_encroached_subsegment(x, zone) || split_encroached_arc(x, near_) ||
        split_encroached_arc(x, zone))
      return;
    if (!member_.inside_facet(f, x)) {
      // Theory says an outside circumcentre encroaches the facet's boundary; rounding, or a
      // protection the collar lacks after a dropped arc, can say otherwise. The centroid is
      // inside the facet and splits the subfacet all the same.
      ++st_.subfacet_fallbacks;
      x = centroid(face);
    }
    VertexId nv = put(x, {VertexKind::on_facet, std::int32_t(f), 0}, face[0]);
    if (nv == delaunay::none) {
      // The circumcentre is a vertex already (a face can be Delaunay with a vertex at its
      // circumcentre, its empty sphere bulging to one side): the centroid splits it.
      ++st_.subfacet_fallbacks;
      nv = put(centroid(face), {VertexKind::on_facet, std::int32_t(f), 0}, face[0]);
    }
    if (nv != delaunay::none) ++st_.subfacet_splits;
  }

  // --- arcs ------------------------------------------------------------------------------------

  std::uint32_t add_collar_point(const Point3& x, std::uint32_t f, VertexId hint) {
    const VertexId v = put(x, {VertexKind::collar_point, std::int32_t(f), 0}, hint);
    c_.points.push_back(x);
    c_.point_facet.push_back(f);
    c_.point_vertex.push_back(v == delaunay::none ? *dt_.find(x, hint) : v);
    return std::uint32_t(c_.points.size() - 1);
  }

  std::uint32_t add_arc(const CollarArc& a, std::array<VertexId, 2> owner,
                        std::array<std::uint32_t, 2> span) {
    c_.arcs.push_back(a);
    arc_span_.push_back(span);
    arc_alive_.push_back(1);
    arc_owner_.push_back(owner);
    const auto id = std::uint32_t(c_.arcs.size() - 1);
    grow_vertex_maps();
    arcs_at_[c_.point_vertex[a.from]].push_back(id);
    arcs_at_[c_.point_vertex[a.to]].push_back(id);
    own(id);
    return id;
  }

  void kill_arc(std::uint32_t a) {
    arc_alive_[a] = 0;
    for (std::uint32_t end : {c_.arcs[a].from, c_.arcs[a].to}) {
      auto& l = arcs_at_[c_.point_vertex[end]];
      l.erase(std::remove(l.begin(), l.end(), a), l.end());
    }
  }

  // Splits arc a at its middle into two arcs of the same circle (Claim 4.12: their lenses lie
  // in a's, so the protection only shrinks).
  void split_arc(std::uint32_t a) {
    const CollarArc arc = c_.arcs[a];
    Point3 m = arc.at(arc.sweep / 2);
    if (arc.kind == ArcKind::cap && arc_owner_[a][1] != delaunay::none)
      m = off_diametral_ball(m, dt_.point(arc_owner_[a][0]), dt_.point(arc_owner_[a][1]));
    ++st_.arc_splits;
    kill_arc(a);
    const std::uint32_t mp = add_collar_point(m, arc.facet, c_.point_vertex[arc.from]);
    CollarArc a1 = arc, a2 = arc;
    a1.sweep = a2.sweep = arc.sweep / 2;
    a1.to = a2.from = mp;
    const double h = arc.sweep / 2;
    a2.e1 = add(mul(std::cos(h), arc.e1), mul(std::sin(h), arc.e2));
    a2.e2 = add(mul(-std::sin(h), arc.e1), mul(std::cos(h), arc.e2));
    a1.closing = a2.closing = {arc.anchor};
    add_arc(a1, arc_owner_[a], arc_span_[a]);
    add_arc(a2, arc_owner_[a], arc_span_[a]);
  }

  // The live cap arcs of subsegment (u, w), and the live join or gate arcs over vertex u.
  std::vector<std::uint32_t> arcs_owned(VertexId u, VertexId w, ArcKind kind) const {
    std::vector<std::uint32_t> out;
    if (u >= owned_.size()) return out;
    for (std::uint32_t a : owned_[u]) {
      if (!arc_alive_[a] || c_.arcs[a].kind != kind) continue;
      const auto& o = arc_owner_[a];
      if (kind == ArcKind::cap ? ((o[0] == u && o[1] == w) || (o[0] == w && o[1] == u)) : o[0] == u)
        out.push_back(a);
    }
    return out;
  }

  // --- subsegments -----------------------------------------------------------------------------

  // Splits subsegment i of segment s at its parametric midpoint, replaces its arcs, and re-grooms
  // locally: a neighbouring non-end subsegment more than beta times longer than a half is split
  // too (Theorem 4.2 iii).
  // Answers whether subsegment (s, i) was split (false: it is too short to split in floating
  // point, and is counted).
  bool split_subsegment(std::uint32_t s, std::size_t i) {
    std::vector<std::pair<std::uint32_t, VertexId>>
        work; // (segment, vertex at start of subsegment)
    work.push_back({s, g_.segments[s].vertices[i]});
    bool first = true;
    while (!work.empty()) {
      const auto [ss, u] = work.back();
      work.pop_back();
      const long ii = index_on(ss, u);
      auto& gs = g_.segments[ss];
      if (ii < 0 || std::size_t(ii) + 1 >= gs.t.size()) continue;
      const std::size_t j = std::size_t(ii);
      if (!split_one(ss, j)) {
        ++st_.subsegments_too_short;
        if (first) return false;
        continue;
      }
      region_.split_subsegment(ss, j, gs.points);
      if (!first) ++st_.regroom_splits;
      first = false;

      // After the split, the halves are j and j + 1; the neighbours j - 1 and j + 2.
      const std::size_t k = gs.t.size() - 1; // subsegments
      const double half = dist(gs.points[j], gs.points[j + 1]);
      auto unbalanced = [&](std::size_t n) {
        return n >= 1 && n + 1 < k && dist(gs.points[n], gs.points[n + 1]) > p_.beta * half;
      };
      if (j >= 1 && unbalanced(j - 1)) work.push_back({ss, gs.vertices[j - 1]});
      if (unbalanced(j + 2)) work.push_back({ss, gs.vertices[j + 2]});
    }
    return !first;
  }

  // Splits subsegment i of segment s at its parametric midpoint; false, changing nothing, when
  // the midpoint rounds onto an end (or is a vertex already).
  bool split_one(std::uint32_t s, std::size_t i) {
    auto& gs = g_.segments[s];
    const std::size_t k = gs.t.size() - 1;
    const VertexId u = gs.vertices[i], w = gs.vertices[i + 1];
    const double t = (gs.t[i] + gs.t[i + 1]) / 2;
    const Point3& a = plc_.points[plc_.segments[s].a];
    const Point3& b = plc_.points[plc_.segments[s].b];
    const Point3 m{a.x + t * (b.x - a.x), a.y + t * (b.y - a.y), a.z + t * (b.z - a.z)};
    if (!(t > gs.t[i] && t < gs.t[i + 1]) || dt_.find(m, u)) return false;
    // The arcs that change: the caps of (u, w); the joins over u and w; gates next to an end.
    const auto caps = arcs_owned(u, w, ArcKind::cap);
    std::vector<std::uint32_t> joins_u = arcs_owned(u, delaunay::none, ArcKind::join),
                               joins_w = arcs_owned(w, delaunay::none, ArcKind::join);
    std::vector<std::uint32_t> gates = arcs_owned(u, delaunay::none, ArcKind::gate);
    const auto gw = arcs_owned(w, delaunay::none, ArcKind::gate);
    gates.insert(gates.end(), gw.begin(), gw.end());
    const bool end = i == 0 || i + 1 == k;

    gs.t.insert(gs.t.begin() + long(i) + 1, t);
    gs.points.insert(gs.points.begin() + long(i) + 1, m);
    // The vertex gets the next dense id; the segment lists know it before the insertion queues
    // the subsegments around it.
    gs.vertices.insert(gs.vertices.begin() + long(i) + 1, VertexId(dt_.size()));
    const VertexId mv = put(m, {VertexKind::on_segment, std::int32_t(s), t}, u);
    gs.vertices[i + 1] = mv;
    const VertexId x = gs.vertices[i + 1];
    queue_segment(u, x);
    queue_segment(x, w);

    for (std::uint32_t g : gates) {
      kill_arc(g);
      ++st_.arcs_dropped;
    }
    if (end || !(o_.rebuild_arcs || st_.sharp.segment[s])) {
      for (std::uint32_t j : joins_u) {
        kill_arc(j);
        ++st_.arcs_dropped;
      }
      for (std::uint32_t j : joins_w) {
        kill_arc(j);
        ++st_.arcs_dropped;
      }
      for (std::uint32_t a : caps) {
        kill_arc(a);
        ++st_.arcs_dropped;
      }
      return true;
    }
    // Rebuild, per side (facet, direction u into it) of each cap arc of (u, w): caps on the two
    // halves, the join over m, and the joins over u and w to the neighbours' caps.
    // One rebuild per arc the collar had there (its pieces share a span).
    std::set<std::array<std::uint32_t, 2>> done;
    for (std::uint32_t ca : caps) {
      const CollarArc old = c_.arcs[ca];
      const auto span = arc_span_[ca];
      kill_arc(ca);
      if (!done.insert(span).second) continue;
      const Point3 side = unit(sub(mid(c_.points[span[0]], c_.points[span[1]]), old.center));
      const std::uint32_t f = old.facet;
      auto cap = [&](VertexId p, VertexId q) {
        auto cp = cap_points(dt_.point(p), dt_.point(q), side, alpha_);
        for (auto& x : cp)
          x = off_diametral_ball(x, dt_.point(p), dt_.point(q));
        const std::uint32_t n = add_collar_point(cp[0], f, p);
        const std::uint32_t fr = add_collar_point(cp[1], f, q);
        CollarArc arc;
        arc.kind = ArcKind::cap;
        arc.facet = f;
        arc.segment = std::int32_t(s);
        arc.center = mid(dt_.point(p), dt_.point(q));
        arc.radius = dist(dt_.point(p), dt_.point(q)) / 2;
        arc_between(arc, n, fr, add(arc.center, mul(arc.radius, side)));
        arc.closing = {dt_.point(q), dt_.point(p)};
        arc.anchor = arc.center;
        add_arc(arc, {p, q}, {n, fr});
        ++st_.arcs_replaced;
        return std::pair{n, fr};
      };
      const auto [n1, f1] = cap(u, x);
      const auto [n2, f2] = cap(x, w);
      join(f, s, gs.points[i], m, gs.points[i + 2], f1, n2, x, side);
      // The joins over u and w on this side: their pieces go, one join to the new cap replaces
      // them, from the cap point of the neighbouring cap (the join's original end).
      auto on_side = [&](std::uint32_t j) {
        const CollarArc& a = c_.arcs[j];
        return a.facet == f && dot(sub(a.at(a.sweep / 2), a.anchor), side) > 0;
      };
      std::set<std::array<std::uint32_t, 2>> rebuilt;
      for (std::uint32_t j : joins_u)
        if (arc_alive_[j] && on_side(j)) {
          const auto js = arc_span_[j];
          kill_arc(j);
          if (i >= 1 && rebuilt.insert(js).second)
            join(f, s, gs.points[i - 1], gs.points[i], m, js[0], n1, u, side);
        }
      for (std::uint32_t j : joins_w)
        if (arc_alive_[j] && on_side(j)) {
          const auto js = arc_span_[j];
          kill_arc(j);
          if (i + 3 < gs.points.size() && rebuilt.insert(js).second)
            join(f, s, m, gs.points[i + 2], gs.points[i + 3], f2, js[1], w, side);
        }
    }
    return true;
  }

  // Sets e1, e2 and sweep of `arc` (centre, radius set) to run from collar point `from` to `to`
  // the way that passes `via`.
  void arc_between(CollarArc& arc, std::uint32_t from, std::uint32_t to, const Point3& via) {
    const Point3 n = unit(plc_.facets[arc.facet].normal);
    arc.from = from;
    arc.to = to;
    arc.e1 = unit(sub(c_.points[from], arc.center));
    arc.e2 = unit(cross(n, arc.e1));
    auto angle = [&](const Point3& x) {
      const Point3 v = sub(x, arc.center);
      double t = std::atan2(dot(v, arc.e2), dot(v, arc.e1));
      return t < 0 ? t + 2 * M_PI : t;
    };
    double end = angle(c_.points[to]);
    if (angle(via) > end) {
      arc.e2 = mul(-1, arc.e2);
      end = angle(c_.points[to]);
    }
    arc.sweep = end;
  }

  // The join arc over x1 (vertex xv) between collinear (x0, x1), (x1, x2), from collar point
  // `from` (cap point of the first near x1) to `to` (of the second), on the side `side`.
  void join(std::uint32_t f, std::uint32_t s, const Point3& x0, const Point3& x1, const Point3& x2,
            std::uint32_t from, std::uint32_t to, VertexId xv, const Point3& side) {
    const Circle jc = join_circle(x0, x1, x2, alpha_);
    CollarArc arc;
    arc.kind = ArcKind::join;
    arc.facet = f;
    arc.segment = std::int32_t(s);
    arc.center = jc.center;
    arc.radius = jc.radius;
    const Point3 chord = mid(c_.points[from], c_.points[to]);
    Point3 dir = sub(chord, jc.center);
    if (norm(dir) == 0) dir = side;
    arc_between(arc, from, to, add(jc.center, mul(jc.radius, unit(dir))));
    arc.closing = {x1};
    arc.anchor = x1;
    add_arc(arc, {xv, delaunay::none}, {from, to});
    ++st_.arcs_replaced;
  }
};

} // namespace

TetMesh refine(CollaredPlc& c, const std::vector<std::vector<std::array<PointId, 3>>>& tri,
               const Parameters& p, const RefineOptions& options, RefineStats* stats) {
  RefineStats local;
  RefineStats& st = stats ? *stats : local;
  st = RefineStats{};
  if (c.groomed.dt.dimension() < 3)
    throw std::invalid_argument("refine: the input spans no volume (its points are coplanar)");
  return Refiner(c, tri, p, options, st).run();
}

} // namespace collarmesh
