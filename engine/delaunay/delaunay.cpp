// Delaunay layer: CGAL's Delaunay_triangulation_3 behind collarmesh::delaunay::Delaunay.
//
// The geometric traits are CGAL's exact-predicate, inexact-construction kernel with the
// predicates the triangulation calls wrapped so that they count their calls (the work counter
// of issue 3). A kernel type other than Epick itself also turns off CGAL's structural filtering
// of locate (an inexact walk first, then an exact one): every walk step is then a counted, exact
// orientation test, and the counts say how far the walks go.
#include "collarmesh/delaunay.hpp"

#include <CGAL/Delaunay_triangulation_3.h>
#include <CGAL/Delaunay_triangulation_cell_base_3.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Spatial_sort_traits_adapter_3.h>
#include <CGAL/Triangulation_cell_base_with_info_3.h>
#include <CGAL/Triangulation_data_structure_3.h>
#include <CGAL/Triangulation_vertex_base_with_info_3.h>
#include <CGAL/property_map.h>
#include <CGAL/spatial_sort.h>

#include <algorithm>
#include <initializer_list>
#include <iterator>
#include <stdexcept>
#include <string>

namespace collarmesh::delaunay {

namespace {

using K = CGAL::Exact_predicates_inexact_constructions_kernel;

// A predicate of K that counts its calls in `*count` (no counting when count is null, as in
// a default-constructed functor).
template <class F> class Counted : public F {
public:
  Counted() = default;
  Counted(const F& f, std::uint64_t* count) : F(f), count_(count) {}
  template <class... A> decltype(auto) operator()(const A&... a) const {
    if (count_ != nullptr) ++*count_;
    return F::operator()(a...);
  }

private:
  std::uint64_t* count_ = nullptr;
};

// K, with the predicates Delaunay_triangulation_3 uses counted.
struct Traits : K {
  std::uint64_t* count = nullptr;

  using Orientation_3 = Counted<K::Orientation_3>;
  using Coplanar_orientation_3 = Counted<K::Coplanar_orientation_3>;
  using Side_of_oriented_sphere_3 = Counted<K::Side_of_oriented_sphere_3>;
  using Coplanar_side_of_bounded_circle_3 = Counted<K::Coplanar_side_of_bounded_circle_3>;
  using Compare_distance_3 = Counted<K::Compare_distance_3>;
  using Compare_xyz_3 = Counted<K::Compare_xyz_3>;
  using Equal_3 = Counted<K::Equal_3>;

  Orientation_3 orientation_3_object() const { return {K::orientation_3_object(), count}; }
  Coplanar_orientation_3 coplanar_orientation_3_object() const {
    return {K::coplanar_orientation_3_object(), count};
  }
  Side_of_oriented_sphere_3 side_of_oriented_sphere_3_object() const {
    return {K::side_of_oriented_sphere_3_object(), count};
  }
  Coplanar_side_of_bounded_circle_3 coplanar_side_of_bounded_circle_3_object() const {
    return {K::coplanar_side_of_bounded_circle_3_object(), count};
  }
  Compare_distance_3 compare_distance_3_object() const {
    return {K::compare_distance_3_object(), count};
  }
  Compare_xyz_3 compare_xyz_3_object() const { return {K::compare_xyz_3_object(), count}; }
  Equal_3 equal_3_object() const { return {K::equal_3_object(), count}; }
};

// Stored in CGAL's vertices and cells. A vertex's id is `none` until the layer numbers it.
struct VertexData {
  VertexId id = none;
};
struct CellData {
  std::uint32_t tag = 0;
};

using Vb = CGAL::Triangulation_vertex_base_with_info_3<VertexData, Traits>;
using Cb =
    CGAL::Triangulation_cell_base_with_info_3<CellData, Traits,
                                              CGAL::Delaunay_triangulation_cell_base_3<Traits>>;
using Tds = CGAL::Triangulation_data_structure_3<Vb, Cb>;
// Fast_location: CGAL's location hierarchy, used when a query has no hint.
using Dt = CGAL::Delaunay_triangulation_3<Traits, Tds, CGAL::Fast_location>;
using VertexHandle = Dt::Vertex_handle;
using CellHandle = Dt::Cell_handle;

K::Point_3 to_cgal(const Point3& p) {
  return {p.x, p.y, p.z};
}

void check_point(const Point3& p) {
  if (!is_finite(p))
    throw std::invalid_argument("collarmesh::delaunay: a point with a non-finite coordinate");
}

} // namespace

struct Delaunay::Impl {
  std::uint64_t predicates = 0; // before dt: its traits point here
  std::uint64_t visits = 0;
  Dt dt;
  std::vector<VertexHandle> handles; // id -> CGAL vertex (level 0 of the hierarchy)
  std::vector<Point3> points;
  std::vector<VertexInfo> infos;
  std::vector<VertexHandle> adjacent;           // the buffer of neighbours()
  std::vector<std::vector<CellHandle>> scratch; // for_each_conflict_cell's, one per search open
  // neighbours() of each vertex, kept between insertions: an insertion changes the edges of
  // the new vertex and of the vertices of its cavity only, which are all its neighbours, so it
  // refreshes these entries and nothing else. Local searches ask for the same stars many times.
  std::vector<std::vector<VertexId>> star_ids;
  std::vector<char> star_known;

  void forget_stars() { std::fill(star_known.begin(), star_known.end(), 0); }

  // The sorted finite neighbours of h, from CGAL.
  void compute_star(VertexHandle h, std::vector<VertexId>& out) {
    out.clear();
    if (dt.dimension() < 1) return;
    // finite_adjacent_vertices marks the vertices it has seen: no duplicates to sort out.
    adjacent.clear();
    dt.finite_adjacent_vertices(h, std::back_inserter(adjacent));
    for (const VertexHandle& w : adjacent)
      out.push_back(w->info().id);
    std::sort(out.begin(), out.end());
  }

  // The number of finite neighbours of v (computes and caches them).
  std::size_t degree(VertexId v) { return neighbour_ids(v).size(); }

  const std::vector<VertexId>& neighbour_ids(VertexId v) {
    if (!star_known[v]) {
      compute_star(handles[v], star_ids[v]);
      star_known[v] = 1;
    }
    return star_ids[v];
  }

  // After vertex v was inserted: its star is computed, its neighbours' stars are forgotten.
  void stars_after_insertion(VertexId v, int dimension_before) {
    if (dt.dimension() != dimension_before) forget_stars();
    for (VertexId w : neighbour_ids(v))
      star_known[w] = 0;
  }

  Impl() : dt(make_traits(&predicates)) {}

  static Traits make_traits(std::uint64_t* count) {
    Traits t;
    t.count = count;
    return t;
  }

  VertexHandle handle(VertexId v) const {
    if (v >= handles.size())
      throw std::out_of_range("collarmesh::delaunay: no vertex " + std::to_string(v));
    return handles[v];
  }

  // Where a walk starts: the hint's cell, or no cell (CGAL's hierarchy) without a hint.
  CellHandle start(VertexId hint) const {
    if (hint == none) return CellHandle();
    return handle(hint)->cell();
  }

  // Gives the new CGAL vertex `h` the next id.
  VertexId number(VertexHandle h, const Point3& p, const VertexInfo& info) {
    const auto id = static_cast<VertexId>(handles.size());
    if (id == none) throw std::length_error("collarmesh::delaunay: too many vertices");
    h->info().id = id;
    handles.push_back(h);
    points.push_back(p);
    infos.push_back(info);
    star_ids.emplace_back();
    star_known.push_back(0);
    return id;
  }

  // Inserts p (walking from `start`); the vertex and whether it is new. New vertices have id
  // `none` until numbered.
  std::pair<VertexHandle, bool> insert(const K::Point_3& p, CellHandle start) {
    Dt::Locate_type lt;
    int li = 0, lj = 0;
    const CellHandle c = dt.locate(p, lt, li, lj, start);
    if (lt == Dt::VERTEX) return {c->vertex(li), false};
    return {dt.insert(p, lt, c, li, lj), true};
  }

  // Whether the cell that holds q, walking from a cell of `from`, or the cell across the facet q
  // lies on, has every vertex of `vs`: a proof that they span a face (an edge, a triangle) of
  // the triangulation, where q is a point of that face. No proof of the contrary (q is rounded).
  // The walk is a few cells; the star of a vertex is its degree, and on a surface grazing
  // another (bm2_ec_lever-A.stp) degrees near 1400 made computing stars most of the run.
  bool walk_finds(const K::Point_3& q, VertexHandle from,
                  std::initializer_list<VertexHandle> vs) const {
    Dt::Locate_type lt;
    int li = 0, lj = 0;
    const CellHandle c = dt.locate(q, lt, li, lj, from->cell());
    auto has_all = [&](CellHandle x) {
      return std::all_of(vs.begin(), vs.end(), [&](VertexHandle v) { return x->has_vertex(v); });
    };
    if (has_all(c)) return true;
    return lt == Dt::FACET && has_all(c->neighbor(li));
  }

  // The cell holding q, located from `hint`; a null handle when q is a vertex.
  CellHandle start(const Near& near) const {
    if (near.cell != nullptr && near.ref.cell != nullptr) {
      const CellHandle c = find_cell(*near.cell, near.ref);
      if (c != CellHandle()) return c;
    }
    return start(near.vertex);
  }
  CellHandle locate_off_vertices(const K::Point_3& q, const Near& near) const {
    Dt::Locate_type lt;
    int li = 0, lj = 0;
    const CellHandle c = dt.locate(q, lt, li, lj, start(near));
    return lt == Dt::VERTEX ? CellHandle() : c;
  }

  // The cells incident to h (all of them, infinite included); dimension 3 only.
  std::vector<CellHandle> star(VertexHandle h) const {
    std::vector<CellHandle> cells;
    dt.incident_cells(h, std::back_inserter(cells));
    return cells;
  }

  CellVertices vertices_of(CellHandle c) const {
    return {c->vertex(0)->info().id, c->vertex(1)->info().id, c->vertex(2)->info().id,
            c->vertex(3)->info().id};
  }

  // The cell with these four vertices, or a null handle: a search of the cells around one of
  // them that stops where it finds it (CGAL's is_cell collects the whole star first; tags are
  // looked up once per queued tetrahedron, so this is on the refinement's hot path).
  CellHandle find_cell(const CellVertices& v) const {
    if (dt.dimension() < 3) return CellHandle();
    const VertexHandle a = handle(v[0]), b = handle(v[1]), c = handle(v[2]), d = handle(v[3]);
    if (a == b || a == c || a == d || b == c || b == d || c == d) return CellHandle();
    std::vector<CellHandle>& seen = scratch_cells;
    seen.clear();
    seen.push_back(a->cell());
    a->cell()->tds_data().mark_processed();
    CellHandle found;
    for (std::size_t head = 0; head < seen.size() && found == CellHandle(); ++head) {
      const CellHandle x = seen[head];
      if (x->has_vertex(b) && x->has_vertex(c) && x->has_vertex(d)) {
        found = x;
        break;
      }
      const int ia = x->index(a);
      for (int k = 0; k < 4; ++k) {
        if (k == ia) continue;
        const CellHandle n = x->neighbor(k);
        if (!n->tds_data().is_clear()) continue;
        n->tds_data().mark_processed();
        seen.push_back(n);
      }
    }
    for (const CellHandle& x : seen)
      x->tds_data().clear();
    return found;
  }
  mutable std::vector<CellHandle> scratch_cells;
  // The cell `ref` refers to if it is still c (constant time), else, without a reference, the
  // search above.
  CellHandle find_cell(const CellVertices& c, Delaunay::CellRef ref) const {
    if (ref.cell == nullptr) return find_cell(c);
    const auto& cells = dt.tds().cells();
    const auto it = cells.iterator_to(*static_cast<const Dt::Cell*>(ref.cell));
    if (!cells.is_used(it)) return CellHandle();
    for (VertexId v : c)
      if (!it->has_vertex(handle(v))) return CellHandle(); // its slot holds another cell now
    return dt.tds().cells().iterator_to(const_cast<Dt::Cell&>(*it));
  }
};

Delaunay::Delaunay() : impl_(std::make_unique<Impl>()) {}
Delaunay::~Delaunay() = default;
Delaunay::Delaunay(Delaunay&&) noexcept = default;
Delaunay& Delaunay::operator=(Delaunay&&) noexcept = default;

// --- insertion -------------------------------------------------------------------------------

Insertion Delaunay::insert(const Point3& p, const VertexInfo& info, VertexId hint) {
  check_point(p);
  Impl& I = *impl_;
  const int dimension_before = I.dt.dimension();
  const auto [h, inserted] = I.insert(to_cgal(p), I.start(hint));
  if (!inserted) return {h->info().id, false};
  const VertexId id = I.number(h, p, info);
  I.stars_after_insertion(id, dimension_before);
  return {id, true};
}

std::vector<VertexId> Delaunay::insert_many(const std::vector<Point3>& points,
                                            const std::vector<VertexInfo>& infos) {
  if (infos.size() != points.size())
    throw std::invalid_argument("collarmesh::delaunay: insert_many needs one info per point");
  for (const auto& p : points)
    check_point(p);
  Impl& I = *impl_;

  std::vector<K::Point_3> cgal_points;
  cgal_points.reserve(points.size());
  for (const auto& p : points)
    cgal_points.push_back(to_cgal(p));
  std::vector<std::size_t> order(points.size());
  for (std::size_t i = 0; i < order.size(); ++i)
    order[i] = i;
  using SortTraits =
      CGAL::Spatial_sort_traits_adapter_3<K, CGAL::Pointer_property_map<K::Point_3>::const_type>;
  CGAL::spatial_sort(order.begin(), order.end(),
                     SortTraits(CGAL::make_property_map(std::as_const(cgal_points))));

  // Insert in the sorted order, each point located from the previous one; number afterwards,
  // in the order of `points`.
  std::vector<VertexHandle> at(points.size());
  CellHandle previous;
  for (std::size_t i : order) {
    at[i] = I.insert(cgal_points[i], previous).first;
    previous = at[i]->cell();
  }
  std::vector<VertexId> ids(points.size());
  for (std::size_t i = 0; i < points.size(); ++i) {
    ids[i] = at[i]->info().id;
    if (ids[i] == none) ids[i] = I.number(at[i], points[i], infos[i]);
  }
  I.forget_stars();
  return ids;
}

// --- vertices --------------------------------------------------------------------------------

std::size_t Delaunay::size() const {
  return impl_->handles.size();
}

int Delaunay::dimension() const {
  return impl_->dt.dimension();
}

const Point3& Delaunay::point(VertexId v) const {
  impl_->handle(v);
  return impl_->points[v];
}

const VertexInfo& Delaunay::info(VertexId v) const {
  impl_->handle(v);
  return impl_->infos[v];
}

void Delaunay::set_info(VertexId v, const VertexInfo& info) {
  impl_->handle(v);
  impl_->infos[v] = info;
}

std::optional<VertexId> Delaunay::find(const Point3& p, VertexId hint) const {
  check_point(p);
  Impl& I = *impl_;
  if (I.handles.empty()) return std::nullopt;
  const std::uint64_t before = I.predicates;
  Dt::Locate_type lt;
  int li = 0, lj = 0;
  const CellHandle c = I.dt.locate(to_cgal(p), lt, li, lj, I.start(hint));
  I.visits += I.predicates - before;
  if (lt != Dt::VERTEX) return std::nullopt;
  return c->vertex(li)->info().id;
}

// --- adjacency -------------------------------------------------------------------------------

std::vector<VertexId> Delaunay::neighbours(VertexId v) const {
  std::vector<VertexId> out;
  neighbours(v, out);
  return out;
}

void Delaunay::neighbours(VertexId v, std::vector<VertexId>& out) const {
  Impl& I = *impl_;
  I.handle(v);
  const auto& ids = I.neighbour_ids(v);
  I.visits += ids.size();
  out.assign(ids.begin(), ids.end());
}

bool Delaunay::is_edge(VertexId a, VertexId b) const {
  Impl& I = *impl_;
  I.handle(a), I.handle(b); // range checks
  if (a == b || I.dt.dimension() < 1) return false;
  // The cached sorted neighbours (finite_adjacent_vertices is right in every dimension): a
  // binary search, where CGAL's is_edge walks the whole star of a.
  // Each insertion forgets its neighbours' stars: search a star still known if there is one
  // (the smaller if both are), rather than recompute one only to compare sizes.
  const bool known_a = I.star_known[a], known_b = I.star_known[b];
  // Neither star known: a walk to the midpoint first, which finds an edge that is there.
  if (!known_a && !known_b && I.dt.dimension() == 3) {
    const VertexHandle ha = I.handles[a], hb = I.handles[b];
    I.visits += 1;
    if (I.walk_finds(CGAL::midpoint(ha->point(), hb->point()), ha, {ha, hb})) return true;
  }
  if (known_b && (!known_a || I.degree(b) < I.degree(a))) std::swap(a, b);
  const auto& n = I.neighbour_ids(a);
  I.visits += 1;
  return std::binary_search(n.begin(), n.end(), b);
}

std::vector<CellVertices> Delaunay::incident_cells(VertexId v) const {
  std::vector<CellVertices> out;
  for (const StarCell& s : star(v))
    out.push_back(s.cell);
  return out;
}

bool Delaunay::is_face(VertexId a, VertexId b, VertexId c) const {
  Impl& I = *impl_;
  if (I.dt.dimension() < 3 || a == b || a == c || b == c) return false;
  // A walk to its centroid finds a face that is there. Else its three edges, from the cached
  // neighbours; then CGAL's test, which walks the star of its first corner: the one of fewest
  // neighbours.
  {
    const VertexHandle ha = I.handle(a), hb = I.handle(b), hc = I.handle(c);
    ++I.visits;
    if (I.walk_finds(CGAL::centroid(ha->point(), hb->point(), hc->point()), ha, {ha, hb, hc}))
      return true;
  }
  if (!is_edge(a, b) || !is_edge(a, c) || !is_edge(b, c)) return false;
  std::array<VertexId, 3> v{a, b, c};
  // (the edge tests above have left at least one star known: an unknown one counts as large)
  auto degree = [&](VertexId x) {
    return I.star_known[x] ? I.star_ids[x].size() : std::numeric_limits<std::size_t>::max();
  };
  std::sort(v.begin(), v.end(), [&](VertexId x, VertexId y) { return degree(x) < degree(y); });
  CellHandle cell;
  int i = 0, j = 0, k = 0;
  ++I.visits;
  return I.dt.is_facet(I.handle(v[0]), I.handle(v[1]), I.handle(v[2]), cell, i, j, k);
}

std::vector<Delaunay::StarCell> Delaunay::star(VertexId v) const {
  Impl& I = *impl_;
  const VertexHandle h = I.handle(v);
  std::vector<StarCell> out;
  if (I.dt.dimension() < 3) return out;
  const auto cells = I.star(h);
  I.visits += cells.size();
  for (const CellHandle& c : cells) {
    if (I.dt.is_infinite(c)) continue;
    StarCell s;
    s.cell = I.vertices_of(c);
    s.ref = {&*c};
    s.tag = c->info().tag;
    const CellHandle n = c->neighbor(c->index(h));
    s.opposite_infinite = I.dt.is_infinite(n);
    if (!s.opposite_infinite) s.opposite_tag = n->info().tag;
    out.push_back(s);
  }
  return out;
}

// --- proximity and conflicts -----------------------------------------------------------------

VertexId Delaunay::nearest_vertex(const Point3& p, VertexId hint) const {
  check_point(p);
  Impl& I = *impl_;
  if (I.handles.empty()) return none;
  const std::uint64_t before = I.predicates;
  const VertexHandle h = I.dt.nearest_vertex(to_cgal(p), I.start(hint));
  I.visits += I.predicates - before;
  return h->info().id;
}

ConflictZone Delaunay::conflict_zone(const Point3& p, VertexId hint) const {
  check_point(p);
  Impl& I = *impl_;
  ConflictZone zone;
  if (I.handles.empty()) return zone;
  const std::uint64_t before = I.predicates;
  const K::Point_3 q = to_cgal(p);
  const CellHandle c = I.locate_off_vertices(q, Near{hint});
  if (c == CellHandle()) {
    I.visits += I.predicates - before;
    return zone;
  }
  if (I.dt.dimension() < 3) {
    I.visits += I.predicates - before + I.handles.size();
    zone.vertices.resize(I.handles.size());
    for (VertexId v = 0; v < zone.vertices.size(); ++v)
      zone.vertices[v] = v;
    return zone;
  }
  // In dimension 3, `c` contains q (or, outside the hull, is an infinite cell whose facet q
  // sees): it is in conflict, as find_conflicts needs.
  std::vector<Dt::Facet> boundary;
  std::vector<CellHandle> cells;
  I.dt.find_conflicts(q, c, std::back_inserter(boundary), std::back_inserter(cells));
  I.visits += I.predicates - before;
  for (const CellHandle& cell : cells) {
    if (I.dt.is_infinite(cell))
      ++zone.infinite_cells;
    else
      ++zone.finite_cells;
  }
  for (const Dt::Facet& f : boundary)
    for (int k = 1; k < 4; ++k) {
      const VertexHandle w = f.first->vertex((f.second + k) & 3);
      if (!I.dt.is_infinite(w)) zone.vertices.push_back(w->info().id);
    }
  std::sort(zone.vertices.begin(), zone.vertices.end());
  zone.vertices.erase(std::unique(zone.vertices.begin(), zone.vertices.end()), zone.vertices.end());
  return zone;
}

std::vector<VertexId> Delaunay::conflict_vertices(const Point3& p, VertexId hint) const {
  return conflict_zone(p, hint).vertices;
}

std::size_t Delaunay::conflict_cells(const Point3& p, VertexId hint) const {
  return conflict_zone(p, hint).finite_cells;
}

std::vector<CellVertices> Delaunay::conflict_cell_list(const Point3& p, VertexId hint,
                                                       std::size_t* infinite) const {
  return conflict_cell_list(p, Near{hint}, infinite);
}

std::vector<CellVertices> Delaunay::conflict_cell_list(const Point3& p, const Near& near,
                                                       std::size_t* infinite) const {
  std::vector<CellVertices> out;
  std::size_t n_infinite = 0;
  for_each_conflict_cell(p, near, [&](const CellVertices& c, bool is_infinite) {
    if (is_infinite)
      ++n_infinite;
    else
      out.push_back(c);
    return true;
  });
  if (infinite != nullptr) *infinite = n_infinite;
  return out;
}

bool Delaunay::for_each_conflict_cell(
    const Point3& p, VertexId hint,
    const std::function<bool(const CellVertices&, bool infinite)>& visit) const {
  return for_each_conflict_cell(p, Near{hint}, visit);
}

bool Delaunay::for_each_conflict_cell(
    const Point3& p, const Near& near,
    const std::function<bool(const CellVertices&, bool infinite)>& visit) const {
  check_point(p);
  Impl& I = *impl_;
  if (I.dt.dimension() < 3) return false;
  const std::uint64_t before = I.predicates;
  const K::Point_3 q = to_cgal(p);
  const CellHandle start = I.locate_off_vertices(q, near);
  if (start == CellHandle()) {
    I.visits += I.predicates - before;
    return false;
  }
  // CGAL's find_conflicts, breadth first and stoppable: the located cell is in conflict, a
  // neighbour is when p is strictly inside its circumsphere under CGAL's symbolic perturbation
  // (Conflict_tester_3), so the zone is the one insert() would empty. The cells' TDS marks
  // say which were tested, and are cleared before returning.
  // The list of cells tested is scratch kept between searches (a visitor may search again, so
  // each search takes its own from the stack): grown anew each time, it was one of the
  // allocations that took 17% of mpi.off's quality phase.
  if (I.scratch.empty()) I.scratch.emplace_back();
  std::vector<CellHandle> tested = std::move(I.scratch.back());
  I.scratch.pop_back();
  tested.assign(1, start);
  struct ClearMarks { // also when `visit` throws: marked cells would corrupt later searches
    std::vector<CellHandle>& cells;
    std::vector<std::vector<CellHandle>>& scratch;
    ~ClearMarks() {
      for (const CellHandle& c : cells)
        c->tds_data().clear();
      scratch.push_back(std::move(cells));
    }
  } clear_marks{tested, I.scratch};
  start->tds_data().mark_in_conflict();
  bool all = true;
  for (std::size_t head = 0; head < tested.size(); ++head) {
    const CellHandle c = tested[head];
    if (!c->tds_data().is_in_conflict()) continue;
    CellVertices cv{};
    for (int k = 0; k < 4; ++k)
      cv[k] = I.dt.is_infinite(c->vertex(k)) ? none : c->vertex(k)->info().id;
    if (!visit(cv, I.dt.is_infinite(c))) {
      all = false;
      break;
    }
    for (int k = 0; k < 4; ++k) {
      const CellHandle n = c->neighbor(k);
      if (!n->tds_data().is_clear()) continue;
      tested.push_back(n);
      if (I.dt.side_of_sphere(n, q, true) == CGAL::ON_BOUNDED_SIDE)
        n->tds_data().mark_in_conflict();
      else
        n->tds_data().mark_on_boundary();
    }
  }
  I.visits += I.predicates - before;
  return all;
}

std::vector<CellVertices> Delaunay::cells_along(const Point3& a, const Point3& b, VertexId hint,
                                                std::size_t max_cells, bool* left_hull) const {
  std::vector<CellVertices> out;
  for_each_cell_along(
      a, b, Near{hint}, max_cells,
      [&](const CellVertices& c) {
        out.push_back(c);
        return true;
      },
      left_hull);
  return out;
}

void Delaunay::for_each_cell_along(const Point3& a, const Point3& b, const Near& near,
                                   std::size_t max_cells,
                                   const std::function<bool(const CellVertices&)>& visit,
                                   bool* left_hull, CellRef* last) const {
  if (last != nullptr) *last = CellRef{};
  check_point(a);
  check_point(b);
  Impl& I = *impl_;
  if (left_hull != nullptr) *left_hull = false;
  if (I.dt.dimension() < 3 || a == b) return;
  const std::uint64_t before = I.predicates;
  auto it = I.dt.segment_traverser_cells_begin(to_cgal(a), to_cgal(b), I.start(near));
  const auto end = I.dt.segment_traverser_cells_end();
  for (std::size_t n = 0; it != end && n < max_cells; ++it, ++n) {
    const CellHandle c = it;
    if (I.dt.is_infinite(c)) {
      if (left_hull != nullptr) *left_hull = true;
      break;
    }
    if (last != nullptr) *last = CellRef{&*c};
    if (!visit(I.vertices_of(c))) break;
  }
  I.visits += I.predicates - before;
}

// --- cells and their tags --------------------------------------------------------------------

std::size_t Delaunay::number_of_cells() const {
  return impl_->dt.dimension() == 3 ? impl_->dt.number_of_finite_cells() : 0;
}

std::vector<CellVertices> Delaunay::cells() const {
  const Impl& I = *impl_;
  std::vector<CellVertices> out;
  if (I.dt.dimension() < 3) return out;
  out.reserve(I.dt.number_of_finite_cells());
  for (const CellHandle c : I.dt.finite_cell_handles())
    out.push_back(I.vertices_of(c));
  return out;
}

std::vector<std::array<std::uint32_t, 4>> Delaunay::cell_neighbours() const {
  Impl& I = *impl_;
  std::vector<std::array<std::uint32_t, 4>> out;
  if (I.dt.dimension() < 3) return out;
  // Each cell's tag holds its index while the neighbours are read (CGAL's cells have no index
  // of their own; a field for it would cost every cell 8 bytes), and gets its own back after,
  // also when this throws.
  std::vector<std::uint32_t> tags;
  tags.reserve(I.dt.number_of_finite_cells());
  struct Restore {
    Dt& dt;
    std::vector<std::uint32_t>& tags;
    ~Restore() {
      std::size_t i = 0;
      for (const CellHandle c : dt.finite_cell_handles()) {
        if (i == tags.size()) break;
        c->info().tag = tags[i++];
      }
    }
  } restore{I.dt, tags};
  std::uint32_t index = 0;
  for (const CellHandle c : I.dt.finite_cell_handles()) {
    tags.push_back(c->info().tag);
    c->info().tag = index++;
  }
  out.resize(index);
  index = 0;
  for (const CellHandle c : I.dt.finite_cell_handles()) {
    auto& n = out[index++];
    for (int k = 0; k < 4; ++k) {
      const CellHandle d = c->neighbor(k);
      n[k] = I.dt.is_infinite(d) ? none : d->info().tag;
    }
  }
  return out;
}

void Delaunay::for_each_cell(
    const std::function<void(const CellVertices&, std::uint32_t& tag)>& f) {
  Impl& I = *impl_;
  if (I.dt.dimension() < 3) return;
  for (const CellHandle c : I.dt.finite_cell_handles())
    f(I.vertices_of(c), c->info().tag);
}

void Delaunay::for_each_cell(
    const std::function<void(const CellVertices&, std::uint32_t& tag, CellRef)>& f) {
  Impl& I = *impl_;
  if (I.dt.dimension() < 3) return;
  for (const CellHandle c : I.dt.finite_cell_handles())
    f(I.vertices_of(c), c->info().tag, CellRef{&*c});
}

std::optional<std::uint32_t> Delaunay::cell_tag(const CellVertices& c, CellRef ref) const {
  const CellHandle cell = impl_->find_cell(c, ref);
  if (cell == CellHandle()) return std::nullopt;
  return cell->info().tag;
}

bool Delaunay::set_cell_tag(const CellVertices& c, CellRef ref, std::uint32_t tag) {
  const CellHandle cell = impl_->find_cell(c, ref);
  if (cell == CellHandle()) return false;
  cell->info().tag = tag;
  return true;
}

std::optional<std::array<Delaunay::Across, 4>> Delaunay::across(const CellVertices& c,
                                                                CellRef ref) const {
  Impl& I = *impl_;
  const CellHandle cell = I.find_cell(c, ref);
  if (cell == CellHandle()) return std::nullopt;
  std::array<Across, 4> out{};
  for (int k = 0; k < 4; ++k) {
    const CellHandle n = cell->neighbor(cell->index(I.handle(c[k])));
    out[k].tag = n->info().tag;
    if (I.dt.is_infinite(n)) continue;
    out[k].opposite = n->vertex(n->index(cell))->info().id;
    out[k].ref = {&*n};
  }
  return out;
}

std::optional<std::uint32_t> Delaunay::cell_tag(const CellVertices& c) const {
  const CellHandle cell = impl_->find_cell(c);
  if (cell == CellHandle()) return std::nullopt;
  return cell->info().tag;
}

bool Delaunay::set_cell_tag(const CellVertices& c, std::uint32_t tag) {
  const CellHandle cell = impl_->find_cell(c);
  if (cell == CellHandle()) return false;
  cell->info().tag = tag;
  return true;
}

// --- work counters and checks ----------------------------------------------------------------

std::uint64_t Delaunay::visits() const {
  return impl_->visits;
}

std::uint64_t Delaunay::predicate_calls() const {
  return impl_->predicates;
}

void Delaunay::reset_counters() {
  impl_->visits = 0;
  impl_->predicates = 0;
}

bool Delaunay::is_valid(bool verbose) const {
  const Impl& I = *impl_;
  if (!I.dt.is_valid(verbose)) return false;
  if (I.dt.number_of_vertices() != I.handles.size()) return false;
  for (VertexId v = 0; v < I.handles.size(); ++v)
    if (I.handles[v]->info().id != v) return false;
  return true;
}

} // namespace collarmesh::delaunay
