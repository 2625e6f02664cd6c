// collarmesh engine, Delaunay layer (`engine/delaunay`): the live Delaunay tetrahedralization
// the groomer (seed, Theorem 4.2 and section 4.1), the collar and the refinement work on.
//
// This is the only place in collarmesh that touches CGAL's triangulation types: it wraps
// CGAL::Delaunay_triangulation_3 (exact predicates, inexact constructions, Fast_location) behind
// a pimpl, so that this header has no CGAL type in it. Later stages use this interface only.
//
// What it adds to CGAL's triangulation:
// - vertices know what they are (`VertexInfo`: input point, vertex on an input segment, collar
//   point, vertex on a facet, free vertex) and have dense ids (`VertexId`) in insertion order;
// - finite cells carry a 32-bit tag;
// - every query accepts a hint (a vertex near the query point) to start its walk from, and counts
//   the cells and vertices it touches (`visits()`), so that a test can show that a stage's work
//   grows linearly with its output.
//
// The triangulation is CGAL's: unique for a point set whatever the insertion order (degenerate,
// cospherical configurations are resolved by CGAL's symbolic perturbation), so hints change
// the work done, never the result. Points are only ever inserted, never removed.
//
// Not thread-safe, not even the const queries: they update the work counters, and CGAL's
// conflict search marks cells while it runs.
#pragma once

#include "collarmesh/geometry.hpp"

#include <array>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <limits>
#include <memory>
#include <optional>
#include <vector>

namespace collarmesh::delaunay {

/// What a vertex of the tetrahedralization is, in terms of the input PLC.
enum class VertexKind : std::uint8_t {
  input_point,  ///< a point of the input PLC (P); `feature` is its PointId
  on_segment,   ///< a vertex inside an input segment (P' \ P of Theorem 4.2); `feature`: segment
  collar_point, ///< a cap or arc point of facet `feature`'s collar (seed, 4.2-4.4)
  on_facet,     ///< any other vertex inside facet `feature`
  free,         ///< a vertex inside the domain, on no input feature
};

/// What the layer stores for each vertex; set by the caller at insertion.
struct VertexInfo {
  VertexKind kind = VertexKind::free;
  std::int32_t feature = -1; ///< input point id, segment id, or facet id; -1 for free vertices
  double parameter = 0;      ///< on_segment: position along the input segment, 0 at a, 1 at b
};

/// A vertex of the tetrahedralization. Ids are dense: 0, 1, 2, ... in the order the vertices
/// were inserted, and never change (points are never removed).
using VertexId = std::uint32_t;

/// "No vertex": the hint meaning "no hint", and the answer of a query on an empty layer.
inline constexpr VertexId none = std::numeric_limits<VertexId>::max();

/// The four vertices of a finite cell, in CGAL's order: positively oriented, that is
/// orientation(point(v[0]), point(v[1]), point(v[2]), point(v[3])) is positive.
using CellVertices = std::array<VertexId, 4>;

/// The result of an insertion: the vertex at the point, and whether it is new.
struct Insertion {
  VertexId id = none;
  bool inserted = false; ///< false: the point was already a vertex, `id` is that vertex
};

/// The conflict zone of a point not (yet) in the triangulation: the cells whose circumsphere
/// contains it, that is the cells its insertion would destroy.
///
/// A point outside the convex hull of the vertices also conflicts with infinite cells: those
/// whose hull facet it sees (it is strictly on the outer side of the facet's plane, or in the
/// plane and inside the facet's circumcircle). They are counted apart, and their finite
/// vertices are in `vertices`. So in dimension 3, `vertices` is exactly the set of vertices the
/// new point would be joined to by Delaunay edges if it were inserted; `finite_cells` is 0 for a
/// point far enough from the vertices, while `infinite_cells` is then positive.
struct ConflictZone {
  std::vector<VertexId> vertices; ///< finite vertices of the conflict cells, sorted, no repeats
  std::size_t finite_cells = 0;   ///< finite cells in conflict
  std::size_t infinite_cells = 0; ///< infinite cells in conflict (point outside the hull)
};

/// The live Delaunay tetrahedralization of a point set whose vertices carry a `VertexInfo`.
///
/// Needs: finite coordinates (anything else throws std::invalid_argument); vertex ids given to
/// it are ids it returned (anything else throws std::out_of_range), or `none` where a hint is
/// accepted.
/// Guarantees: after every insertion the cells are those of CGAL's Delaunay tetrahedralization
/// of the points inserted so far; ids are dense in insertion order.
///
/// Dimension: below 4 affinely independent points (dimension() < 3) there are no cells; the
/// adjacency queries then answer for CGAL's lower-dimensional triangulation, and the conflict
/// queries answer as documented at `conflict_zone`.
///
/// Movable, not copyable; a moved-from Delaunay may only be destroyed or assigned to.
/// A cell as it was when handed out (by Delaunay::star() or for_each_cell()): a lookup with it
/// takes constant time while the cell exists and tells when it is gone. Opaque.
struct CellRef {
  const void* cell = nullptr;
};

/// Where a walk (a point location) starts: a cell the caller holds (its corners and a reference,
/// checked as cell_tag checks them), else `vertex`'s cell, else CGAL's default. A walk from a
/// vertex's cell may first go around the vertex, at the cost of its degree (a collar point's
/// reaches thousands), where a cell holding or near the point starts next to it.
struct Near {
  VertexId vertex = none;
  const CellVertices* cell = nullptr;
  CellRef ref{};
};

class Delaunay {
public:
  Delaunay();
  ~Delaunay();
  Delaunay(Delaunay&&) noexcept;
  Delaunay& operator=(Delaunay&&) noexcept;
  Delaunay(const Delaunay&) = delete;
  Delaunay& operator=(const Delaunay&) = delete;

  // --- insertion -----------------------------------------------------------------------------

  /// Inserts `p` with `info`; the walk that locates `p` starts at `hint` (a vertex near p: the
  /// endpoint of the segment being split, say), or goes down CGAL's location hierarchy when
  /// hint is `none`. If `p` is already a vertex, nothing changes: the answer is that vertex with
  /// `inserted == false`, and its info is left as it was (`info` is dropped).
  Insertion insert(const Point3& p, const VertexInfo& info, VertexId hint = none);

  /// Inserts many points at once (the input points, at the start), in CGAL's spatial sort
  /// order, each located from the vertex inserted before it. Needs infos.size() ==
  /// points.size(). Answers the vertex of each point, in the order of `points`. New vertices
  /// get their ids in the order of their first occurrence in `points` (not the sorted order):
  /// on an empty layer without repeated points, points[i] becomes vertex i. A point given twice,
  /// or already a vertex, keeps the vertex and info it had first.
  std::vector<VertexId> insert_many(const std::vector<Point3>& points,
                                    const std::vector<VertexInfo>& infos);

  // --- vertices ------------------------------------------------------------------------------

  /// Number of vertices (finite: CGAL's infinite vertex is not one of ours).
  std::size_t size() const;
  /// CGAL's dimension of the triangulation: -1 empty, 0 one point, ... 3 once there are cells.
  int dimension() const;
  /// The point of vertex `v`, exactly as it was given to `insert`.
  const Point3& point(VertexId v) const;
  /// What vertex `v` is.
  const VertexInfo& info(VertexId v) const;
  /// Changes what vertex `v` is (the triangulation does not depend on infos).
  void set_info(VertexId v, const VertexInfo& info);
  /// The vertex at exactly `p`, if there is one (a located walk from `hint`).
  std::optional<VertexId> find(const Point3& p, VertexId hint = none) const;

  // --- adjacency -----------------------------------------------------------------------------

  /// The vertices joined to `v` by a Delaunay edge (finite ones only), sorted by id.
  std::vector<VertexId> neighbours(VertexId v) const;
  /// The same into `out` (cleared first), so that a caller asking often reuses one buffer.
  void neighbours(VertexId v, std::vector<VertexId>& out) const;
  /// Whether (a, b) is an edge of the triangulation. a == b is not an edge.
  bool is_edge(VertexId a, VertexId b) const;
  /// The finite cells incident to `v` (empty when dimension() < 3).
  std::vector<CellVertices> incident_cells(VertexId v) const;
  /// Whether (a, b, c) is a face (triangle) of the triangulation, in dimension 3.
  bool is_face(VertexId a, VertexId b, VertexId c) const;

  using CellRef = delaunay::CellRef;
  /// A finite cell around a vertex v, with what lies across its face opposite v.
  struct StarCell {
    CellVertices cell;
    CellRef ref;
    std::uint32_t tag = 0;
    bool opposite_infinite = false; ///< the cell across the face opposite v is infinite
    std::uint32_t opposite_tag = 0; ///< else its tag
  };
  /// The finite cells incident to `v`, each with its neighbour across the face opposite v.
  /// Right after v's insertion these are exactly the cells the insertion made, and their
  /// neighbours opposite v are the cells that bounded its cavity (they keep their tags).
  std::vector<StarCell> star(VertexId v) const;

  // --- proximity and conflicts ---------------------------------------------------------------

  /// A vertex nearest to `p` (CGAL's nearest_vertex: locate p, then walk to closer
  /// neighbours); `none` on an empty layer. Ties are broken by CGAL.
  VertexId nearest_vertex(const Point3& p, VertexId hint = none) const;

  /// The conflict zone of candidate point `p` (CGAL's find_conflicts), computed without
  /// inserting it; the search starts at `hint`. See `ConflictZone` for infinite cells.
  /// If `p` is already a vertex, the zone is empty (inserting p changes nothing).
  /// In dimension < 3 there are no cells: both counts are 0 and `vertices` is every vertex
  /// (a superset of the neighbours p would get; exact when p raises the dimension).
  ConflictZone conflict_zone(const Point3& p, VertexId hint = none) const;
  /// conflict_zone(p, hint).vertices.
  std::vector<VertexId> conflict_vertices(const Point3& p, VertexId hint = none) const;
  /// conflict_zone(p, hint).finite_cells: the finite cells whose circumsphere contains p.
  std::size_t conflict_cells(const Point3& p, VertexId hint = none) const;
  /// The cells the segment from `a` to `b` passes through, in order from the cell holding a
  /// (CGAL's segment traverser), at most `max_cells` of them; stops before the first infinite
  /// cell (b beyond the convex hull), and then sets *left_hull.
  std::vector<CellVertices> cells_along(const Point3& a, const Point3& b, VertexId hint,
                                        std::size_t max_cells, bool* left_hull = nullptr) const;
  /// Visits the cells of cells_along(a, b, ...) in order, from `near`, until `visit` answers
  /// false or max_cells were visited: a caller that looks for the first cell of some kind stops
  /// there instead of paying for the whole walk. *last (if given) refers to the last cell
  /// visited.
  void for_each_cell_along(const Point3& a, const Point3& b, const Near& near,
                           std::size_t max_cells,
                           const std::function<bool(const CellVertices&)>& visit,
                           bool* left_hull = nullptr, CellRef* last = nullptr) const;
  /// The finite cells in conflict with `p` (dimension 3; empty if p is a vertex), and in
  /// `infinite` (if given) how many infinite cells are.
  std::vector<CellVertices> conflict_cell_list(const Point3& p, VertexId hint = none,
                                               std::size_t* infinite = nullptr) const;
  std::vector<CellVertices> conflict_cell_list(const Point3& p, const Near& near,
                                               std::size_t* infinite) const;
  /// Visits the cells in conflict with `p` (the cells of conflict_cell_list, infinite ones
  /// with `infinite` set and their infinite vertex as `none`), breadth first from the cell
  /// holding p, until `visit` answers false: a caller that only needs to know whether the zone
  /// holds something stops there instead of paying for the whole zone. Answers whether every
  /// cell was visited (false too when p is a vertex or the dimension is below 3: nothing visited).
  bool for_each_conflict_cell(
      const Point3& p, VertexId hint,
      const std::function<bool(const CellVertices&, bool infinite)>& visit) const;
  bool for_each_conflict_cell(
      const Point3& p, const Near& near,
      const std::function<bool(const CellVertices&, bool infinite)>& visit) const;

  // --- cells and their tags ------------------------------------------------------------------

  /// Number of finite cells (tetrahedra).
  std::size_t number_of_cells() const;
  /// The finite cells, in CGAL's iteration order (no order a caller should rely on).
  std::vector<CellVertices> cells() const;
  /// For each cell of cells(), in that order: for each k, the index in cells() of the cell
  /// across its face opposite its vertex k, or `none` where that cell is infinite. The
  /// triangulation's own adjacency: the flood fill needs no list of faces to pair (four per
  /// cell, sorted, was the peak of its memory on large meshes).
  std::vector<std::array<std::uint32_t, 4>> cell_neighbours() const;
  /// Calls `f` on each finite cell with its vertices and its tag, which `f` may change.
  void for_each_cell(const std::function<void(const CellVertices&, std::uint32_t& tag)>& f);
  /// for_each_cell, with each cell's reference.
  void
  for_each_cell(const std::function<void(const CellVertices&, std::uint32_t& tag, CellRef)>& f);
  /// The tag of the cell with these four vertices (in any order), if it is a cell.
  std::optional<std::uint32_t> cell_tag(const CellVertices& c) const;
  /// cell_tag(c), where `ref` is c's reference (or empty: then as cell_tag(c)). A cell an
  /// insertion destroyed never comes back (there are no removals, and a cell's circumsphere
  /// holds the point that destroyed it), so a reference whose cell is gone answers no cell.
  std::optional<std::uint32_t> cell_tag(const CellVertices& c, CellRef ref) const;
  /// Sets the tag of the cell with these four vertices (any order); false if it is no cell.
  /// A tag lives as long as its cell: an insertion destroys the cells in conflict with the new
  /// point, and the cells it creates have tag 0. Stages that need more than a tag keep their
  /// own maps, keyed by the sorted vertex quadruple.
  bool set_cell_tag(const CellVertices& c, std::uint32_t tag);
  /// set_cell_tag(c, tag) through c's reference (see cell_tag(c, ref)).
  bool set_cell_tag(const CellVertices& c, CellRef ref, std::uint32_t tag);
  /// What lies across the face of cell c opposite c[k]: the vertex of that cell off the face
  /// (`none` where it is infinite), its tag, and a reference to it (null where it is infinite).
  /// Nothing if c is no cell.
  struct Across {
    VertexId opposite = none;
    std::uint32_t tag = 0;
    CellRef ref{};
  };
  std::optional<std::array<Across, 4>> across(const CellVertices& c, CellRef ref = {}) const;

  // --- work counters and checks --------------------------------------------------------------

  /// Cells and vertices touched by the queries since construction or `reset_counters`. For
  /// neighbours: the vertex's degree. For is_edge and incident_cells: the cells around the
  /// (first) vertex in dimension 3, its degree below. For nearest_vertex, find and the conflict
  /// queries: their predicate evaluations, each of which looks at one cell or one vertex (the
  /// locating walk, then the distance comparisons of the nearest-vertex walk, or the in-sphere test
  /// of each conflict cell and of each cell across the zone's boundary). Insertions are not counted
  /// here (see predicate_calls).
  std::uint64_t visits() const;
  /// Exact predicate evaluations (orientation, in-sphere, in-circle, distance and
  /// lexicographic comparisons) made by CGAL for this triangulation, insertions included.
  std::uint64_t predicate_calls() const;
  /// Sets both counters to 0.
  void reset_counters();

  /// CGAL's is_valid: combinatorial validity of the data structure and the Delaunay property of
  /// every cell, at every level of the location hierarchy. For debug checks and tests: it costs
  /// a pass over the whole triangulation.
  bool is_valid(bool verbose = false) const;

private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

} // namespace collarmesh::delaunay
