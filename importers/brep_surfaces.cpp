// Import stage, for the exporters: the true surface of a CAD part (see brep_surfaces.hpp).
#include "brep_surfaces.hpp"

#include <BRepAdaptor_Curve.hxx>
#include <BRepAdaptor_Surface.hxx>
#include <BRepTools.hxx>
#include <BRep_Builder.hxx>
#include <BRep_Tool.hxx>
#include <Geom_Curve.hxx>
#include <Geom_Surface.hxx>
#include <ShapeAnalysis_Curve.hxx>
#include <ShapeAnalysis_Surface.hxx>
#include <Standard_Failure.hxx>
#include <TopExp.hxx>
#include <TopTools_IndexedDataMapOfShapeListOfShape.hxx>
#include <TopTools_IndexedMapOfShape.hxx>
#include <TopoDS.hxx>
#include <TopoDS_Shape.hxx>

#include <algorithm>
#include <cmath>
#include <map>
#include <sstream>
#include <stdexcept>
#include <vector>

namespace collarmesh::importers {

namespace {

gp_Pnt to_gp(const Point3& p) {
  return {p.x, p.y, p.z};
}
Point3 to_point(const gp_Pnt& p) {
  return {p.X(), p.Y(), p.Z()};
}

} // namespace

struct BrepSurfaces::Impl {
  TopoDS_Shape shape;
  TopTools_IndexedMapOfShape faces;
  TopTools_IndexedMapOfShape edges;
  std::map<std::pair<int, int>, std::vector<int>> shared;     // (f < g): their curved edges
  std::vector<char> planar;                                   // by face id
  mutable std::vector<Handle(ShapeAnalysis_Surface)> surface; // made on first use

  const Handle(ShapeAnalysis_Surface) & surface_of(int f) const {
    auto& s = surface[std::size_t(f)];
    if (s.IsNull()) s = new ShapeAnalysis_Surface(BRep_Tool::Surface(TopoDS::Face(faces(f))));
    return s;
  }
};

BrepSurfaces::BrepSurfaces(const std::string& brep) : impl_(std::make_unique<Impl>()) {
  std::istringstream in(brep);
  BRep_Builder builder;
  try {
    BRepTools::Read(impl_->shape, in, builder);
  } catch (const Standard_Failure& e) {
    throw std::runtime_error(std::string("the part's B-rep does not read back: ") +
                             e.GetMessageString());
  }
  if (impl_->shape.IsNull()) throw std::runtime_error("the part's B-rep does not read back");
  TopExp::MapShapes(impl_->shape, TopAbs_FACE, impl_->faces);
  TopExp::MapShapes(impl_->shape, TopAbs_EDGE, impl_->edges);
  const int n = impl_->faces.Extent();
  impl_->planar.assign(std::size_t(n) + 1, 1);
  impl_->surface.resize(std::size_t(n) + 1);
  for (int f = 1; f <= n; ++f)
    impl_->planar[std::size_t(f)] =
        BRepAdaptor_Surface(TopoDS::Face(impl_->faces(f)), Standard_False).GetType() ==
        GeomAbs_Plane;
  TopTools_IndexedDataMapOfShapeListOfShape edge_faces;
  TopExp::MapShapesAndUniqueAncestors(impl_->shape, TopAbs_EDGE, TopAbs_FACE, edge_faces);
  for (int k = 1; k <= edge_faces.Extent(); ++k) {
    const TopoDS_Edge& edge = TopoDS::Edge(edge_faces.FindKey(k));
    if (BRep_Tool::Degenerated(edge) || BRepAdaptor_Curve(edge).GetType() == GeomAbs_Line) continue;
    std::vector<int> around;
    for (const auto& face : edge_faces(k))
      around.push_back(impl_->faces.FindIndex(face));
    for (std::size_t i = 0; i < around.size(); ++i)
      for (std::size_t j = i + 1; j < around.size(); ++j)
        impl_->shared[std::minmax(around[i], around[j])].push_back(impl_->edges.FindIndex(edge));
  }
}

BrepSurfaces::~BrepSurfaces() = default;

int BrepSurfaces::faces() const {
  return impl_->faces.Extent();
}

bool BrepSurfaces::planar(int face) const {
  return face < 1 || face > faces() || impl_->planar[std::size_t(face)];
}

Point3 BrepSurfaces::midside(int f, int g, const Point3& a, const Point3& b) const {
  const Point3 mid{(a.x + b.x) / 2, (a.y + b.y) / 2, (a.z + b.z) / 2};
  const int n = faces();
  if (f < 1 || f > n || g < 1 || g > n) return mid;
  const double length =
      std::sqrt((b.x - a.x) * (b.x - a.x) + (b.y - a.y) * (b.y - a.y) + (b.z - a.z) * (b.z - a.z));
  const double precision = 1e-9 * length;
  const gp_Pnt m = to_gp(mid);
  double best = 0.5 * length; // no move beyond this: that is another part of the surface
  Point3 placed = mid;
  try {
    if (f != g) {
      // On the B-rep edge the two faces share (a face may share several with another: the
      // nearest).
      const auto it = impl_->shared.find(std::minmax(f, g));
      if (it == impl_->shared.end()) return mid;
      for (const int e : it->second) {
        double first = 0, last = 0;
        const Handle(Geom_Curve) curve =
            BRep_Tool::Curve(TopoDS::Edge(impl_->edges(e)), first, last);
        if (curve.IsNull()) continue;
        gp_Pnt on;
        double param = 0;
        const double d = ShapeAnalysis_Curve().Project(curve, m, precision, on, param, first, last);
        if (d < best) {
          best = d;
          placed = to_point(on);
        }
      }
      return placed;
    }
    if (planar(f)) return mid;
    const auto& s = impl_->surface_of(f);
    const gp_Pnt on = s->Value(s->ValueOfUV(m, precision));
    if (on.Distance(m) < best) placed = to_point(on);
  } catch (const Standard_Failure&) {
    return mid;
  }
  return placed;
}

} // namespace collarmesh::importers
