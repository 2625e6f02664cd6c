// Makes the bundled example part: an L-bracket (base plate 60 x 40 x 8 mm, upright 8 x 40 x 50
// mm), a 10 mm through hole in the base and a 6 mm fillet on the inner corner between base and
// upright, written as STEP (AP214).
//
//   make_example_bracket OUT.step
#include <BRepAlgoAPI_Cut.hxx>
#include <BRepAlgoAPI_Fuse.hxx>
#include <BRepFilletAPI_MakeFillet.hxx>
#include <BRepPrimAPI_MakeBox.hxx>
#include <BRepPrimAPI_MakeCylinder.hxx>
#include <BRep_Tool.hxx>
#include <Interface_Static.hxx>
#include <Message.hxx>
#include <Message_Messenger.hxx>
#include <Message_PrinterOStream.hxx>
#include <STEPControl_Writer.hxx>
#include <Standard_Failure.hxx>
#include <TopExp.hxx>
#include <TopExp_Explorer.hxx>
#include <TopoDS.hxx>
#include <TopoDS_Edge.hxx>
#include <TopoDS_Shape.hxx>
#include <TopoDS_Vertex.hxx>
#include <gp_Ax2.hxx>
#include <gp_Pnt.hxx>

#include <cmath>
#include <cstdio>
#include <stdexcept>

namespace {

constexpr double base_x = 60, base_y = 40, base_z = 8;  // base plate, on z = 0
constexpr double wall_x = 8, wall_z = 50;               // upright, at x = 0 .. 8
constexpr double hole_d = 10, hole_x = 38, hole_y = 20; // through hole in the base
constexpr double fillet_r = 6;

/// The edge along y where the upright's inner face (x = wall_x) meets the base's top (z = base_z).
TopoDS_Edge inner_corner_edge(const TopoDS_Shape& shape) {
  for (TopExp_Explorer ex(shape, TopAbs_EDGE); ex.More(); ex.Next()) {
    const TopoDS_Edge& e = TopoDS::Edge(ex.Current());
    TopoDS_Vertex v1, v2;
    TopExp::Vertices(e, v1, v2);
    if (v1.IsNull() || v2.IsNull()) continue;
    gp_Pnt a = BRep_Tool::Pnt(v1), b = BRep_Tool::Pnt(v2);
    auto on_corner = [](const gp_Pnt& p) {
      return std::fabs(p.X() - wall_x) < 1e-6 && std::fabs(p.Z() - base_z) < 1e-6;
    };
    if (on_corner(a) && on_corner(b) && std::fabs(a.Y() - b.Y()) > 1e-6) return e;
  }
  throw std::runtime_error("the inner corner edge of the bracket was not found");
}

TopoDS_Shape make_bracket() {
  TopoDS_Shape base = BRepPrimAPI_MakeBox(gp_Pnt(0, 0, 0), base_x, base_y, base_z).Shape();
  TopoDS_Shape wall = BRepPrimAPI_MakeBox(gp_Pnt(0, 0, 0), wall_x, base_y, wall_z).Shape();
  BRepAlgoAPI_Fuse fuse(base, wall);
  if (!fuse.IsDone()) throw std::runtime_error("fusing base and upright failed");
  fuse.SimplifyResult(); // one face per side of the L, not one per box
  TopoDS_Shape l_shape = fuse.Shape();

  BRepFilletAPI_MakeFillet fillet(l_shape);
  fillet.Add(fillet_r, inner_corner_edge(l_shape));
  fillet.Build();
  if (!fillet.IsDone()) throw std::runtime_error("the fillet on the inner corner failed");

  gp_Ax2 axis(gp_Pnt(hole_x, hole_y, -1), gp_Dir(0, 0, 1));
  TopoDS_Shape drill = BRepPrimAPI_MakeCylinder(axis, hole_d / 2, base_z + 2).Shape();
  BRepAlgoAPI_Cut cut(fillet.Shape(), drill);
  if (!cut.IsDone()) throw std::runtime_error("cutting the hole failed");
  return cut.Shape();
}

} // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: %s OUT.step\n", argv[0]);
    return 2;
  }
  // OpenCASCADE's writer prints statistics to stdout: keep this program quiet.
  Message::DefaultMessenger()->RemovePrinters(STANDARD_TYPE(Message_PrinterOStream));
  try {
    TopoDS_Shape bracket = make_bracket();
    STEPControl_Writer writer;
    Interface_Static::SetCVal("write.step.schema", "AP214IS");
    Interface_Static::SetCVal("write.step.unit", "MM");
    if (writer.Transfer(bracket, STEPControl_AsIs) != IFSelect_RetDone)
      throw std::runtime_error("STEP transfer of the bracket failed");
    if (writer.Write(argv[1]) != IFSelect_RetDone)
      throw std::runtime_error(std::string("cannot write ") + argv[1]);
  } catch (const Standard_Failure& e) {
    std::fprintf(stderr, "make_example_bracket: OpenCASCADE: %s\n", e.GetMessageString());
    return 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "make_example_bracket: %s\n", e.what());
    return 1;
  }
  return 0;
}
