// Import stage (CAD): faces ruled by straight lines, tessellated in strips between rulings.
//
// On a cylinder or a cone the iso-u lines are straight (the rulings), and two rulings lie in
// one plane (parallel, or through the cone's apex). A quad between two rulings is therefore
// planar, and the coplanar merge makes it one facet with angles near 90 degrees. BRepMesh does
// not tessellate so: it puts no node inside a cylinder, and when the two boundary curves of a
// face are discretized at different parameters (one edge a circle, the other a B-spline written
// for it) it zigzags between them, with triangles as long as the face and as wide as a chord.
// Their angles (0.18 degrees on step/bug3883_xr2-ct-214_rod.stp, 200 long, radius 5) are input
// angles to the mesher, and each costs a collar and a groom in proportion.
//
// So each such face whose boundary is one loop made of u-monotone chains, with at most a ruling
// between two, is tessellated anew. Two chains make one strip; more (a notch or slot cut into
// the face) are paired off in slabs between the rulings where the boundary turns back, a chain
// with the next one in v. The lever's quarter cylinder, tangent to a plane and notched from the
// tangent line, was fanned by BRepMesh from a corner on that line: its fan triangles met the
// plane at that corner only, 0.063 degrees apart.
//
// A node inside an edge's polyline that lies within a quarter of its spacing of a node of
// another chain slides along its edge onto that node's ruling; every other u at which a chain
// has a node gets a node on the others too (on the edge's curve, on the ruling), unless it
// would fall within a thousandth of a segment of its end. The strip between two chains is then
// cut along the shared rulings into quads, and zigzags only where the chains still do not meet;
// a slab's sides take in the ends of the chains that turn back there. A notched face whose
// chains do not pair off (a chain without a point at a slab's side) is triangulated in (u, v)
// from its loop with the added points, which the planar faces beside it share. The chains' nodes
// are moved onto the surface (within twice their B-rep tolerance), since a B-spline's nodes may be
// off it by that much and the quads are planar only if their corners are on it. A node is added to
// or slid on an edge only if every face at it is planar (then triangulated anew from its boundary,
// with the point) or cut in strips too. Faces of any other shape keep BRepMesh's triangles.
//
// What it may touch: the edge polylines and triangles of cad_reader's soup construction (point
// ids), through the phases below, in this order.
#pragma once

#include <BRepAdaptor_Surface.hxx>
#include <TopTools_IndexedMapOfShape.hxx>
#include <gp_Pnt.hxx>

#include <array>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <vector>

namespace collarmesh::importers {

using PointTriangle = std::array<std::uint32_t, 3>;

class RuledStrips {
public:
  /// Adds a point (with its B-rep tolerance) to the soup and returns its id.
  using AddPoint = std::function<std::uint32_t(const gp_Pnt&, double)>;

  /// Phase 1: finds the ruled faces (1-based ids in `faces`) that can be cut in strips, and adds
  /// the points their chains need on their edges. `lines[e]` is the polyline of edge e (point
  /// ids, in the order of its BRepMesh polygons); it is read, not changed (see phase 4).
  /// Rulings closer than 1e-9 of a face's u range are one.
  RuledStrips(const TopTools_IndexedMapOfShape& faces, const TopTools_IndexedMapOfShape& edges,
              const std::vector<char>& degenerated,
              const std::vector<std::vector<std::uint32_t>>& lines, const AddPoint& add_point);
  ~RuledStrips();

  /// Phase 2: the triangles of face f cut in strips (point ids), with the orientation of its
  /// BRepMesh triangles. Empty if f is not cut so (it keeps its own triangles).
  /// `unpaired` (if given) says whether a notched face's chains did not pair off in slabs, so
  /// that its loop was triangulated in (u, v) instead.
  std::vector<PointTriangle> strips(int f, bool* unpaired = nullptr) const;

  /// Whether face f is cut in strips: its edges may have added points, so its own BRepMesh
  /// triangles no longer fit them (strips(f) empty for such a face is a failure).
  bool cut(int f) const;

  /// The points of face f's chains (its boundary but the added points), if it is cut in strips.
  std::vector<std::uint32_t> chain_points(int f) const;
  /// p moved onto face f's surface, along the ruling's normal (so its ruling stays). The quads
  /// are planar only if their corners are on the surface; a node of an edge written as a
  /// B-spline is off it by up to the edge's tolerance.
  gp_Pnt onto_surface(int f, const gp_Pnt& p) const;

  /// Phase 3, for the planar faces beside them: the boundary loops of a face's triangles with
  /// the points added on its edges (any order of loops; each runs as its triangles do). 0 if
  /// no side of the triangles got points (loops untouched), 1 if it did, -1 if the boundary
  /// cannot be traced (it touches itself at a point). The face is then triangulated anew from
  /// its loops: a fan from the old triangles' corners may fold where an arc's new point lies
  /// beyond a thin triangle's other side.
  int boundary_with_insertions(const std::vector<PointTriangle>& triangles,
                               std::vector<std::vector<std::uint32_t>>& loops) const;

  /// Phase 4, after the faces: the added points into the edge polylines.
  void insert_into_lines(std::vector<std::vector<std::uint32_t>>& lines) const;

  /// Points of the edge polylines moved along their edges onto a ruling of the other chain
  /// (phase 1): to be moved in the soup before the faces are built.
  std::vector<std::pair<std::uint32_t, gp_Pnt>> slid_points() const;

  int faces_cut() const { return faces_cut_; }
  /// Faces of more than two chains (a notch cut into them).
  int faces_notched() const { return faces_notched_; }
  std::size_t points_added() const { return points_added_; }

  /// A point of a chain for the triangles: its ruling's u, its v, and its point.
  struct StripPoint {
    double u, v;
    std::uint32_t point;
  };
  using Emit = std::function<void(std::uint32_t, std::uint32_t, std::uint32_t)>;
  /// The triangles of a face of more than two chains (each in increasing u, `forward` if the
  /// loop runs it so; the loop's order), slab by slab, running with the loop. False if the
  /// chains do not pair off in some slab, or one lacks a point at a slab's side.
  static bool slabs(const std::vector<std::vector<StripPoint>>& chains,
                    const std::vector<bool>& forward, double eps, const Emit& emit);
  /// Where slabs fails: the loop with its added points, triangulated in (u, v).
  static void loop_triangles(const std::vector<std::vector<StripPoint>>& chains,
                             const std::vector<bool>& forward, std::vector<PointTriangle>& out);

private:
  struct Face;
  struct Segment;
  struct Chain;
  struct ChainPoint;
  struct Insertion {
    double t; // the edge's parameter
    std::uint32_t point;
    gp_Pnt where;
  };
  /// The points added on segment k (between lines[e][k] and lines[e][k+1]) of edge e, in the
  /// polyline's order.
  std::map<std::pair<int, int>, std::vector<Insertion>> inserted_;
  /// For each such segment, its end points (unordered, smaller first) -> (e, k) and which end
  /// is lines[e][k].
  struct SegmentEnds {
    int e, k;
    std::uint32_t first;
  };
  std::map<std::pair<std::uint32_t, std::uint32_t>, SegmentEnds> segment_of_ends_;
  struct Slide {
    double t;
    gp_Pnt where;
  };
  std::map<std::uint32_t, Slide> slid_;
  std::vector<std::unique_ptr<Face>> faces_;
  int faces_cut_ = 0;
  int faces_notched_ = 0;
  std::size_t points_added_ = 0;

  const std::vector<Insertion>* insertions(int e, int k) const;
  /// A chain of a face with the points added between its nodes so far; out_seg[i] is the
  /// segment from out[i] to out[i + 1].
  void expand(const Chain& chain, const BRepAdaptor_Surface& surface, std::vector<ChainPoint>& out,
              std::vector<const Segment*>& out_seg) const;
};

} // namespace collarmesh::importers
