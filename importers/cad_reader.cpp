// Import stage: STEP, IGES and BREP through OpenCASCADE.
//
// OpenCASCADE's readers can crash on bad files (the STEP reader segfaults on some), so all of
// its work runs in a forked child process: the child reads the file, tessellates it with
// BRepMesh and builds the soup, then sends it to the parent as CBOR through a pipe. The parent
// only waits (with a timeout), and turns a crash, a timeout or an error of the child into an
// InputError. A crash in OpenCASCADE thus never takes collarmesh down.
//
// The soup shares points by construction: one point per B-rep vertex, one polyline per edge
// (its BRepMesh discretization), and each face's triangulation maps its boundary nodes onto
// the polylines of its edges, so both faces at an edge use the same points.
//
// What is read: a file with solids gives its solids, and nothing else (faces bounding no solid
// are left out, with a note); a file without any gives its faces. Each solid must be closed (no
// free edge; in STEP, its shell no OPEN_SHELL), else the file is refused. Solids that touch are
// fused so that they share their contact faces; a face's Source::name is its surface type
// ("plane", "cylinder", "bspline", ...) and Source::solids the solids it bounds.
//
// Healing: a face that BRepMesh cannot triangulate whole, because it is narrower than its edges'
// tolerance (as a whole, or where two of its edges run within that tolerance of each other from
// a common vertex), has no width there within the precision of the B-rep. That part is removed
// as a strip face (ShapeFix_FixSmallFace), so that its neighbours meet directly, and the
// healed shape is tessellated anew; a note says which faces. The healed shape is kept only if its
// solids stay closed and keep their volume (1%). Other faces and files are read as they are.
#include "facet_triangulation.hpp"
#include "plane_snap.hpp"
#include "readers.hpp"
#include "ruled_strips.hpp"

#include "collarmesh/errors.hpp"

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include <BRepAdaptor_Curve.hxx>
#include <BRepAdaptor_Surface.hxx>
#include <BRepAlgoAPI_BuilderAlgo.hxx>
#include <BRepBndLib.hxx>
#include <BRepBuilderAPI_MakeVertex.hxx>
#include <BRepCheck_Analyzer.hxx>
#include <BRepClass3d_SolidClassifier.hxx>
#include <BRepExtrema_DistShapeShape.hxx>
#include <BRepGProp.hxx>
#include <BRepMesh_IncrementalMesh.hxx>
#include <BRepTools.hxx>
#include <BRepTools_WireExplorer.hxx>
#include <BRep_Builder.hxx>
#include <BRep_Tool.hxx>
#include <Bnd_Box.hxx>
#include <Extrema_ExtPC.hxx>
#include <GCPnts_AbscissaPoint.hxx>
#include <GProp_GProps.hxx>
#include <Geom2d_Curve.hxx>
#include <Geom_Line.hxx>
#include <IGESControl_Reader.hxx>
#include <IMeshData_Status.hxx>
#include <Interface_Check.hxx>
#include <Interface_CheckIterator.hxx>
#include <Interface_EntityIterator.hxx>
#include <Interface_Graph.hxx>
#include <Interface_InterfaceModel.hxx>
#include <Message.hxx>
#include <Message_Gravity.hxx>
#include <Message_Messenger.hxx>
#include <Message_Printer.hxx>
#include <Message_PrinterOStream.hxx>
#include <Poly_Polygon3D.hxx>
#include <Poly_PolygonOnTriangulation.hxx>
#include <Poly_Triangulation.hxx>
#include <Precision.hxx>
#include <STEPControl_Reader.hxx>
#include <ShapeAnalysis_CheckSmallFace.hxx>
#include <ShapeBuild_ReShape.hxx>
#include <ShapeFix_Edge.hxx>
#include <ShapeFix_FixSmallFace.hxx>
#include <Standard_Failure.hxx>
#include <TCollection_AsciiString.hxx>
#include <TCollection_HAsciiString.hxx>
#include <TopExp.hxx>
#include <TopExp_Explorer.hxx>
#include <TopTools_IndexedDataMapOfShapeListOfShape.hxx>
#include <TopTools_IndexedMapOfShape.hxx>
#include <TopTools_ListOfShape.hxx>
#include <TopTools_MapOfShape.hxx>
#include <TopoDS.hxx>
#include <TopoDS_Compound.hxx>
#include <TopoDS_Edge.hxx>
#include <TopoDS_Face.hxx>
#include <TopoDS_Iterator.hxx>
#include <TopoDS_Shape.hxx>
#include <TopoDS_Vertex.hxx>
#include <TopoDS_Wire.hxx>
#include <TransferBRep.hxx>
#include <Transfer_Binder.hxx>
#include <Transfer_TransientProcess.hxx>
#include <XSControl_Reader.hxx>
#include <XSControl_TransferReader.hxx>
#include <XSControl_WorkSession.hxx>
#include <gp_Pln.hxx>
#include <gp_Pnt2d.hxx>
#include <gp_Vec.hxx>

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/stat.h>
#include <sys/types.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cctype>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <iostream>
#include <map>
#include <set>
#include <sstream>
#include <stdexcept>
#include <string>
#include <tuple>
#include <vector>

namespace collarmesh::importers {

namespace {

using nlohmann::json;

enum class CadFormat { step, iges, brep };

const char* format_name(CadFormat f) {
  switch (f) {
  case CadFormat::step:
    return "step";
  case CadFormat::iges:
    return "iges";
  case CadFormat::brep:
    return "brep";
  }
  return "";
}

bool cad_format_of(const std::string& path, CadFormat& format) {
  auto dot = path.find_last_of('.');
  auto slash = path.find_last_of('/');
  if (dot == std::string::npos || (slash != std::string::npos && dot < slash)) return false;
  std::string ext = path.substr(dot + 1);
  for (char& c : ext)
    c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  if (ext == "step" || ext == "stp")
    format = CadFormat::step;
  else if (ext == "iges" || ext == "igs")
    format = CadFormat::iges;
  else if (ext == "brep" || ext == "brp")
    format = CadFormat::brep;
  else
    return false;
  return true;
}

// ---------------------------------------------------------------------------------------------
// The child: everything that touches OpenCASCADE.
// ---------------------------------------------------------------------------------------------

/// An error found in the child, to be rethrown by the parent as InputError(kind, path, 0, what).
struct ChildError {
  ErrorKind kind;
  std::string message;
  long line = 0;
};

[[noreturn]] void fail(ErrorKind kind, std::string message, long line = 0) {
  throw ChildError{kind, std::move(message), line};
}

/// Keeps the first failure messages OpenCASCADE sends to its messenger (the STEP parser says
/// there which line it could not parse), so that errors can quote them.
class FailureMessages : public Message_Printer {
public:
  const std::vector<std::string>& messages() const { return messages_; }

  /// The line a message names ("... Line 12: ..."), 0 if none.
  long first_line() const {
    for (const auto& m : messages_) {
      auto at = m.find("Line ");
      if (at != std::string::npos && at + 5 < m.size() &&
          std::isdigit(static_cast<unsigned char>(m[at + 5])))
        return std::strtol(m.c_str() + at + 5, nullptr, 10);
    }
    return 0;
  }

protected:
  void send(const TCollection_AsciiString& text, const Message_Gravity gravity) const override {
    if (gravity < Message_Fail || messages_.size() >= 3) return;
    std::string m = text.ToCString();
    // "**** ERR StepFile : Undefined Parsing: Line 2: ...    ****" -> "Undefined Parsing: ..."
    auto first = m.find_first_not_of("* \t\n");
    auto last = m.find_last_not_of("* \t\n");
    if (first == std::string::npos) return;
    m = m.substr(first, last - first + 1);
    if (m.compare(0, 4, "ERR ") == 0) {
      auto colon = m.find(" : ");
      if (colon != std::string::npos) m = m.substr(colon + 3);
    }
    if (std::find(messages_.begin(), messages_.end(), m) == messages_.end()) messages_.push_back(m);
  }

private:
  mutable std::vector<std::string> messages_;
};

Handle(FailureMessages) failure_messages;

/// ": first; second" from what OpenCASCADE said, or "".
std::string occt_words(const std::vector<std::string>& extra = {}) {
  std::vector<std::string> all;
  if (!failure_messages.IsNull()) all = failure_messages->messages();
  for (const auto& m : extra)
    if (std::find(all.begin(), all.end(), m) == all.end()) all.push_back(m);
  std::string out;
  for (std::size_t i = 0; i < all.size() && i < 3; ++i)
    out += (i ? "; " : ": ") + all[i];
  return out;
}

const char* status_words(IFSelect_ReturnStatus st) {
  switch (st) {
  case IFSelect_RetVoid:
    return "it found nothing to read";
  case IFSelect_RetDone:
    return "done";
  case IFSelect_RetError:
    return "the data is in error";
  case IFSelect_RetFail:
    return "reading failed";
  case IFSelect_RetStop:
    return "reading was stopped";
  }
  return "unknown status";
}

/// The first few failure messages OpenCASCADE's interface checker recorded while loading.
std::vector<std::string> check_messages(XSControl_Reader& reader) {
  std::vector<std::string> out;
  try {
    Handle(XSControl_WorkSession) ws = reader.WS();
    if (ws.IsNull()) return out;
    Interface_CheckIterator checks = ws->ModelCheckList();
    for (checks.Start(); checks.More() && out.size() < 3; checks.Next()) {
      const Handle(Interface_Check)& check = checks.Value();
      for (int i = 1; i <= check->NbFails() && out.size() < 3; ++i) {
        std::string m = check->CFail(i);
        if (m == "DATA NOT AVAILABLE FOR CHECK") continue; // says only that nothing was read
        out.push_back(checks.Number() > 0 ? fmt::format("entity #{}: {}", checks.Number(), m) : m);
      }
    }
  } catch (const Standard_Failure&) {
    // The messages are a courtesy; the status already says the file was refused.
  }
  return out;
}

TopoDS_Shape read_with(XSControl_Reader& reader, const std::string& path, const char* what) {
  IFSelect_ReturnStatus st = reader.ReadFile(path.c_str());
  if (st != IFSelect_RetDone)
    fail(ErrorKind::malformed,
         fmt::format("OpenCASCADE's {} reader refuses the file ({}){}", what, status_words(st),
                     occt_words(check_messages(reader))),
         failure_messages.IsNull() ? 0 : failure_messages->first_line());
  reader.TransferRoots();
  if (reader.NbShapes() == 0) return TopoDS_Shape();
  return reader.OneShape();
}

/// A solid of a STEP file (MANIFOLD_SOLID_BREP, BREP_WITH_VOIDS, FACETED_BREP) that is
/// suspect: its outer shell is written as an OPEN_SHELL (a solid's must be a CLOSED_SHELL), or
/// OpenCASCADE made no solid of it (it does so when the shell does not close).
struct StepSolidClaim {
  int entity = 0;       ///< the solid's entity number (#n)
  int shell_entity = 0; ///< its outer shell's, 0 if not found
  bool declared_open = false;
  TopoDS_Shape result; ///< what OpenCASCADE made of the solid (may be null)
};

struct ReadShape {
  TopoDS_Shape shape;
  std::vector<StepSolidClaim> claims; ///< STEP only
};

bool has_solid(const TopoDS_Shape& s) {
  return !s.IsNull() && TopExp_Explorer(s, TopAbs_SOLID).More();
}

/// The number an entity has in the file (#n), which need not be its rank in the model.
int entity_label(const Handle(Interface_InterfaceModel) & model,
                 const Handle(Standard_Transient) & entity) {
  Handle(TCollection_HAsciiString) label = model->StringLabel(entity);
  if (!label.IsNull()) {
    const char* text = label->ToCString();
    while (*text == '#' || *text == ' ')
      ++text;
    if (std::isdigit(static_cast<unsigned char>(*text))) return std::atoi(text);
  }
  return model->Number(entity);
}

/// The suspect solids of a STEP file (see StepSolidClaim). The entities are recognized by their
/// type names, so that no STEP data class needs linking.
std::vector<StepSolidClaim> step_solid_claims(XSControl_Reader& reader) {
  std::vector<StepSolidClaim> out;
  try {
    Handle(XSControl_WorkSession) ws = reader.WS();
    if (ws.IsNull() || ws->TransferReader().IsNull() || ws->Model().IsNull()) return out;
    Handle(Transfer_TransientProcess) tp = ws->TransferReader()->TransientProcess();
    const Handle(Interface_InterfaceModel)& model = ws->Model();
    for (int i = 1; i <= model->NbEntities(); ++i) {
      const Handle(Standard_Transient)& entity = model->Value(i);
      if (!entity->IsKind("StepShape_ManifoldSolidBrep")) continue;
      StepSolidClaim c;
      c.entity = entity_label(model, entity);
      for (Interface_EntityIterator it = ws->Graph().Shareds(entity); it.More(); it.Next())
        if (it.Value()->IsKind("StepShape_ConnectedFaceSet")) {
          c.shell_entity = entity_label(model, it.Value());
          c.declared_open = it.Value()->IsKind("StepShape_OpenShell");
          break;
        }
      if (!tp.IsNull()) {
        Handle(Transfer_Binder) binder = tp->Find(entity);
        if (!binder.IsNull()) c.result = TransferBRep::ShapeResult(binder);
      }
      if (c.declared_open || (!c.result.IsNull() && !has_solid(c.result))) out.push_back(c);
    }
  } catch (const Standard_Failure&) {
    // The check is a courtesy on top of the topological one; a failure in it proves nothing.
  }
  return out;
}

ReadShape read_shape(const std::string& path, CadFormat format) {
  switch (format) {
  case CadFormat::step: {
    STEPControl_Reader reader;
    ReadShape r;
    r.shape = read_with(reader, path, "STEP");
    if (!r.shape.IsNull()) r.claims = step_solid_claims(reader);
    return r;
  }
  case CadFormat::iges: {
    IGESControl_Reader reader;
    return {read_with(reader, path, "IGES"), {}};
  }
  case CadFormat::brep: {
    TopoDS_Shape shape;
    BRep_Builder builder;
    if (!BRepTools::Read(shape, path.c_str(), builder))
      fail(ErrorKind::malformed, "OpenCASCADE cannot read this as a BREP file");
    return {shape, {}};
  }
  }
  return {};
}

/// The line of a STEP file where entity #n is defined ("#n = ..." or "#n=..."), 0 if not found.
long step_entity_line(const std::string& path, int n) {
  std::FILE* f = std::fopen(path.c_str(), "r");
  if (!f) return 0;
  const std::string key = "#" + std::to_string(n);
  std::string line;
  long number = 0, found = 0;
  int c;
  while (!found) {
    line.clear();
    while ((c = std::fgetc(f)) != EOF && c != '\n')
      line.push_back(static_cast<char>(c));
    if (c == EOF && line.empty()) break;
    ++number;
    std::size_t at = line.find_first_not_of(" \t\r");
    if (at == std::string::npos || line.compare(at, key.size(), key) != 0) continue;
    at = line.find_first_not_of(" \t", at + key.size());
    if (at != std::string::npos && line[at] == '=') found = number;
  }
  std::fclose(f);
  return found;
}

/// "1, 2, 3" (at most 10, then "...").
std::string id_list(const std::vector<int>& ids) {
  std::string list;
  for (std::size_t i = 0; i < ids.size() && i < 10; ++i)
    list += (i ? ", " : "") + std::to_string(ids[i]);
  if (ids.size() > 10) list += ", ...";
  return list;
}

std::string count_of(int n, const char* one, const char* many) {
  return fmt::format("{} {}", n, n == 1 ? one : many);
}

std::string point_words(const gp_Pnt& p) {
  return fmt::format("({:.6g}, {:.6g}, {:.6g})", p.X(), p.Y(), p.Z());
}

/// The free edges of the shells of a shape: edges (but degenerated ones) that the faces of one
/// shell use once. A seam counts twice in its face.
struct FreeEdges {
  int shells = 0, open_shells = 0;
  std::vector<int> edges, faces; ///< ids in the maps given
  gp_Pnt where;                  ///< on the first free edge
};

FreeEdges free_edges_of(const std::vector<TopoDS_Shape>& shells,
                        const TopTools_IndexedMapOfShape& faces,
                        const TopTools_IndexedMapOfShape& edges) {
  FreeEdges out;
  for (const auto& shell : shells) {
    ++out.shells;
    std::map<int, int> uses;       // edge -> how many times faces of the shell use it
    std::map<int, int> first_face; // edge -> a face using it
    for (TopExp_Explorer fx(shell, TopAbs_FACE); fx.More(); fx.Next())
      for (TopExp_Explorer ex(fx.Current(), TopAbs_EDGE); ex.More(); ex.Next()) {
        const TopoDS_Edge& edge = TopoDS::Edge(ex.Current());
        if (BRep_Tool::Degenerated(edge) || edge.Orientation() == TopAbs_INTERNAL ||
            edge.Orientation() == TopAbs_EXTERNAL)
          continue;
        const int e = edges.FindIndex(edge);
        if (e == 0) continue;
        if (uses[e]++ == 0) first_face[e] = faces.FindIndex(fx.Current());
      }
    bool open = false;
    for (const auto& [e, n] : uses) {
      if (n != 1) continue;
      if (out.edges.empty()) {
        const TopoDS_Edge& edge = TopoDS::Edge(edges(e));
        try {
          BRepAdaptor_Curve curve(edge);
          out.where = curve.Value(0.5 * (curve.FirstParameter() + curve.LastParameter()));
        } catch (const Standard_Failure&) {
          out.where = BRep_Tool::Pnt(TopExp::FirstVertex(edge));
        }
      }
      out.edges.push_back(e);
      if (std::find(out.faces.begin(), out.faces.end(), first_face[e]) == out.faces.end())
        out.faces.push_back(first_face[e]);
      open = true;
    }
    out.open_shells += open;
  }
  std::sort(out.faces.begin(), out.faces.end());
  return out;
}

/// "its shell is open: 4 free edges (B-rep edges ..., each used by a single face: faces ...;
/// the first at (x, y, z))"
std::string free_edge_words(const FreeEdges& fe, const std::string& shell) {
  return fmt::format(
      "{} open: {} (B-rep edges {}, each used by a single face: {} {}; the first at {})",
      fe.shells > 1 ? fmt::format("{} of its {} shells are", fe.open_shells, fe.shells)
                    : "its shell" + shell + " is",
      count_of(static_cast<int>(fe.edges.size()), "free edge", "free edges"), id_list(fe.edges),
      fe.faces.size() == 1 ? "face" : "faces", id_list(fe.faces), point_words(fe.where));
}

/// A solid must be closed: in each of its shells every edge (but a degenerated one) is used by
/// two faces, or twice by one face (a seam). An edge used once is a free edge: the shell has a
/// hole there, whatever the file calls the shape. For STEP, a solid OpenCASCADE did not make a
/// solid of (it makes a shell of a solid whose shell does not close) is checked so too; and a
/// solid whose shell the file writes as an OPEN_SHELL is refused even if it closes: the file
/// contradicts itself (it says the boundary of that solid is open). Numbers are those of the
/// shape as read (TopExp::MapShapes order), entities (#n) those of the STEP file.
void check_solids_closed(const std::string& path, const ReadShape& read) {
  const TopoDS_Shape& shape = read.shape;
  TopTools_IndexedMapOfShape solids, shells, faces, edges;
  TopExp::MapShapes(shape, TopAbs_SOLID, solids);
  TopExp::MapShapes(shape, TopAbs_SHELL, shells);
  TopExp::MapShapes(shape, TopAbs_FACE, faces);
  TopExp::MapShapes(shape, TopAbs_EDGE, edges);
  std::vector<std::string> open;
  int open_solids = 0;
  auto add = [&](const std::string& words) {
    ++open_solids;
    if (open.size() < 3) open.push_back(words);
  };
  // The shells of the shape that are `s` or share its TShape (an instance placed elsewhere).
  auto placed = [&](const TopoDS_Shape& s) {
    std::vector<TopoDS_Shape> out;
    for (TopExp_Explorer sh(s, TopAbs_SHELL); sh.More(); sh.Next()) {
      if (shells.Contains(sh.Current())) {
        out.push_back(sh.Current());
        continue;
      }
      for (int i = 1; i <= shells.Extent(); ++i)
        if (shells(i).IsPartner(sh.Current())) {
          out.push_back(shells(i));
          break;
        }
    }
    return out;
  };
  auto solid_index = [&](const TopoDS_Shape& result) {
    for (int i = 1; i <= solids.Extent(); ++i)
      if (solids(i).IsPartner(result)) return i;
    return 0;
  };
  auto claim_of = [&](int s) -> const StepSolidClaim* {
    for (const auto& c : read.claims)
      if (!c.result.IsNull() && solid_index(c.result) == s) return &c;
    return nullptr;
  };
  auto shell_words = [](const StepSolidClaim* c) {
    if (c == nullptr || c->shell_entity == 0) return std::string();
    return fmt::format(" #{}{}", c->shell_entity, c->declared_open ? " (an OPEN_SHELL)" : "");
  };
  for (int s = 1; s <= solids.Extent(); ++s) {
    std::vector<TopoDS_Shape> own;
    for (TopoDS_Iterator it(solids(s)); it.More(); it.Next())
      if (it.Value().ShapeType() == TopAbs_SHELL) own.push_back(it.Value());
    const FreeEdges fe = free_edges_of(own, faces, edges);
    if (fe.edges.empty()) continue;
    const StepSolidClaim* c = claim_of(s);
    add(fmt::format("solid {}{}: {}", s, c ? fmt::format(" (#{})", c->entity) : "",
                    free_edge_words(fe, shell_words(c))));
  }
  for (const auto& c : read.claims) {
    if (c.result.IsNull() || has_solid(c.result)) continue;
    const FreeEdges fe = free_edges_of(placed(c.result), faces, edges);
    add(fmt::format("solid #{} (OpenCASCADE reads it as a shell only){}", c.entity,
                    fe.edges.empty() ? std::string()
                                     : ": " + free_edge_words(fe, shell_words(&c))));
  }
  if (open_solids > 0) {
    std::string message;
    for (const auto& o : open)
      message += (message.empty() ? "" : "; ") + o;
    if (open_solids > static_cast<int>(open.size()))
      message += fmt::format("; and {} more", count_of(open_solids - static_cast<int>(open.size()),
                                                       "open solid", "open solids"));
    fail(ErrorKind::invalid_plc,
         message + " — the file claims " +
             (open_solids == 1 ? "a solid that is" : "solids that are") +
             " not closed, and no volume can be meshed inside an open boundary");
  }
  for (const auto& c : read.claims) {
    if (!c.declared_open) continue;
    const int s = c.result.IsNull() ? 0 : solid_index(c.result);
    std::size_t more = 0;
    for (const auto& o : read.claims)
      more += o.declared_open && &o != &c;
    fail(ErrorKind::malformed,
         fmt::format("#{}{} is bounded by #{}, an OPEN_SHELL{}: a solid's shell must be a "
                     "CLOSED_SHELL in STEP, so the file claims a solid whose boundary it says "
                     "is open (topologically its faces do close: no free edge); if the part is "
                     "a solid, its shell should be written as a CLOSED_SHELL",
                     c.entity, s > 0 ? fmt::format(" (solid {})", s) : std::string(),
                     c.shell_entity,
                     more > 0 ? fmt::format(" ({} more solids like it)", more) : std::string()),
         step_entity_line(path, c.shell_entity));
  }
}

/// Where two or more solids touch or overlap, their faces must become shared faces for the PLC
/// to be valid: OpenCASCADE's general fuse splits them so. Disjoint solids are left as they are.
TopoDS_Shape fuse_touching_solids(const TopoDS_Shape& shape, SurfaceSoup& soup) {
  TopTools_IndexedMapOfShape solids;
  TopExp::MapShapes(shape, TopAbs_SOLID, solids);
  const int n = solids.Extent();
  if (n < 2) return shape;

  std::vector<Bnd_Box> boxes(n + 1);
  for (int i = 1; i <= n; ++i) {
    BRepBndLib::Add(solids(i), boxes[i]);
    boxes[i].Enlarge(Precision::Confusion());
  }
  bool any_close = false;
  for (int i = 1; i <= n && !any_close; ++i)
    for (int j = i + 1; j <= n && !any_close; ++j)
      any_close = !boxes[i].IsOut(boxes[j]);
  if (!any_close) {
    soup.notes.push_back(fmt::format("the {} solids are disjoint (their bounding boxes do not "
                                     "meet): no general fuse needed",
                                     n));
    return shape;
  }

  TopTools_ListOfShape arguments;
  double volume_before = 0;
  for (int i = 1; i <= n; ++i) {
    arguments.Append(solids(i));
    GProp_GProps props;
    BRepGProp::VolumeProperties(solids(i), props);
    volume_before += std::fabs(props.Mass());
  }
  int faces_before = 0;
  {
    TopTools_IndexedMapOfShape all_faces;
    TopExp::MapShapes(shape, TopAbs_FACE, all_faces);
    faces_before = all_faces.Extent();
  }
  BRepAlgoAPI_BuilderAlgo fuse;
  fuse.SetArguments(arguments);
  fuse.SetRunParallel(Standard_False);
  fuse.SetNonDestructive(Standard_True);
  fuse.Build();
  if (!fuse.IsDone() || fuse.HasErrors() || fuse.Shape().IsNull()) {
    soup.notes.push_back(fmt::format(
        "OpenCASCADE's general fuse failed on the {} solids: they are kept as read, and where "
        "they touch their faces are not shared",
        n));
    return shape;
  }
  TopoDS_Shape fused = fuse.Shape();

  TopTools_IndexedMapOfShape fused_solids, fused_faces;
  TopExp::MapShapes(fused, TopAbs_SOLID, fused_solids);
  TopExp::MapShapes(fused, TopAbs_FACE, fused_faces);
  TopTools_IndexedDataMapOfShapeListOfShape face_solids;
  TopExp::MapShapesAndUniqueAncestors(fused, TopAbs_FACE, TopAbs_SOLID, face_solids);
  int shared = 0;
  for (int i = 1; i <= face_solids.Extent(); ++i)
    shared += face_solids(i).Extent() >= 2;
  double volume_after = 0;
  for (int i = 1; i <= fused_solids.Extent(); ++i) {
    GProp_GProps props;
    BRepGProp::VolumeProperties(fused_solids(i), props);
    volume_after += std::fabs(props.Mass());
  }
  const std::string counts = fmt::format(
      "{} became {}, {} shared by two solids; {}, one region each; face, edge and solid ids "
      "are those of the fused shape",
      count_of(faces_before, "face", "faces"), fused_faces.Extent(),
      count_of(shared, "face", "faces"), count_of(fused_solids.Extent(), "solid", "solids"));
  std::string note =
      shared > 0
          ? fmt::format("the {} solids touch: OpenCASCADE's general fuse made their contacts "
                        "conformal ({})",
                        n, counts)
          : fmt::format("the bounding boxes of the {} solids meet, but OpenCASCADE's general "
                        "fuse found no face shared by two solids ({})",
                        n, counts);
  if (fused_solids.Extent() != n || volume_before - volume_after > 1e-6 * volume_before)
    note += fmt::format("; the solids overlap: their volumes add up to {:g}, their union is {:g}",
                        volume_before, volume_after);
  if (fuse.HasWarnings()) note += "; the general fuse reported warnings";
  soup.notes.push_back(note);
  return fused;
}

// --- healing of faces narrower than their edges' tolerance ----------------------------------
//
// A B-rep edge is exact only to its tolerance. Where two edges of a face run within that
// tolerance of each other, the face has, within the precision of the B-rep, no width: BRepMesh
// cannot triangulate it there (it leaves boundary nodes of such faces out of their triangles),
// and the edges' discretizations, taken from the neighbouring faces, may cross in the face's
// parameter plane, so that any triangles between them cross the neighbours. Such a part of a
// face is removed: cut off the face along a short edge across it, it is a strip face
// (ShapeAnalysis_CheckSmallFace: two long edges within the tolerance of each other, the others
// shorter than it), which ShapeFix_FixSmallFace's strip-face tools replace by one edge shared by
// the neighbours of its two long edges. The neighbours then meet directly where the face had no
// width. Only faces that BRepMesh could not triangulate whole are healed, and the result is kept
// only if the solids stay closed and keep their volume.

/// Distance from `p` to the curve of an edge within its range, and the parameter there.
double distance_to_curve(const BRepAdaptor_Curve& curve, const gp_Pnt& p, double& param) {
  param = curve.FirstParameter();
  double best = p.Distance(curve.Value(param));
  const double at_last = p.Distance(curve.Value(curve.LastParameter()));
  if (at_last < best) {
    best = at_last;
    param = curve.LastParameter();
  }
  Extrema_ExtPC extrema(p, curve, curve.FirstParameter(), curve.LastParameter());
  if (extrema.IsDone())
    for (int k = 1; k <= extrema.NbExt(); ++k) {
      const double d = std::sqrt(extrema.SquareDistance(k));
      if (d < best) {
        best = d;
        param = extrema.Point(k).Parameter();
      }
    }
  return best;
}

/// The part of a face along which two of its edges, leaving a common vertex, run within
/// `tolerance` (the larger of their tolerances) of each other.
struct NarrowStretch {
  TopoDS_Face face;
  TopoDS_Edge e1, e2;
  TopoDS_Vertex vertex;  ///< the common vertex the stretch starts at
  double t1 = 0, t2 = 0; ///< where it ends: on e1, and the nearest point of e2
  double length = 0;     ///< along e1
  double tolerance = 0;
};

/// From their common vertex `v`, how far `e1` runs within `tolerance` of `e2`. False if not at
/// all, or all along one of them (then the face is a strip face as a whole).
bool stretch_from(const TopoDS_Edge& e1, const TopoDS_Edge& e2, const TopoDS_Vertex& v,
                  double tolerance, NarrowStretch& out) {
  constexpr int samples = 200;
  BRepAdaptor_Curve c1(e1), c2(e2);
  TopoDS_Vertex first1, last1, first2, last2;
  TopExp::Vertices(e1, first1, last1);
  TopExp::Vertices(e2, first2, last2);
  const double t_v = v.IsSame(first1) ? c1.FirstParameter() : c1.LastParameter();
  const double t_far = v.IsSame(first1) ? c1.LastParameter() : c1.FirstParameter();
  const double far2 = v.IsSame(first2) ? c2.LastParameter() : c2.FirstParameter();
  double t1 = t_v, t2 = 0;
  int k = 1;
  for (; k <= samples; ++k) {
    const double t = t_v + (t_far - t_v) * k / samples;
    double param;
    if (distance_to_curve(c2, c1.Value(t), param) > tolerance) break;
    t1 = t;
    t2 = param;
  }
  if (k == 1 || k > samples) return false;
  if (std::fabs(t2 - far2) <= 1e-9 * (1 + std::fabs(far2))) return false;
  out.e1 = e1;
  out.e2 = e2;
  out.vertex = v;
  out.t1 = t1;
  out.t2 = t2;
  out.tolerance = tolerance;
  out.length = GCPnts_AbscissaPoint::Length(c1, std::min(t_v, t1), std::max(t_v, t1));
  return true;
}

/// The longest narrow stretch of a face that is at least `min_ratio` times its tolerance long
/// (shorter ones are mere corners: two edges meeting at an angle of a few degrees run within
/// their tolerance of each other for a few tolerances).
bool longest_narrow_stretch(const TopoDS_Face& face, double min_ratio, NarrowStretch& best) {
  const TopoDS_Face forward = TopoDS::Face(face.Oriented(TopAbs_FORWARD));
  std::vector<TopoDS_Edge> candidates;
  for (TopExp_Explorer ex(forward, TopAbs_EDGE); ex.More(); ex.Next()) {
    const TopoDS_Edge& e = TopoDS::Edge(ex.Current());
    if (BRep_Tool::Degenerated(e) || BRep_Tool::IsClosed(e, forward)) continue;
    TopoDS_Vertex a, b;
    TopExp::Vertices(e, a, b);
    if (a.IsNull() || b.IsNull() || a.IsSame(b)) continue;
    if (std::none_of(candidates.begin(), candidates.end(),
                     [&](const TopoDS_Edge& o) { return o.IsSame(e); }))
      candidates.push_back(TopoDS::Edge(e.Oriented(TopAbs_FORWARD)));
  }
  bool found = false;
  for (std::size_t i = 0; i < candidates.size(); ++i)
    for (std::size_t j = 0; j < candidates.size(); ++j) {
      TopoDS_Vertex v;
      if (i == j || !TopExp::CommonVertex(candidates[i], candidates[j], v)) continue;
      const double tolerance =
          std::max(BRep_Tool::Tolerance(candidates[i]), BRep_Tool::Tolerance(candidates[j]));
      NarrowStretch s;
      if (!stretch_from(candidates[i], candidates[j], v, tolerance, s)) continue;
      if (s.length < min_ratio * tolerance || (found && s.length <= best.length)) continue;
      best = s;
      found = true;
    }
  best.face = face;
  return found;
}

/// A (FORWARD) edge split at parameter `t` by the vertex `at`: its piece at its first vertex and
/// its piece at its last, sharing its curves (3D and on faces).
void split_edge(const TopoDS_Edge& edge, double t, const TopoDS_Vertex& at, TopoDS_Edge& first,
                TopoDS_Edge& second) {
  BRep_Builder builder;
  TopoDS_Vertex a, b;
  TopExp::Vertices(edge, a, b);
  double f, l;
  BRep_Tool::Range(edge, f, l);
  first = TopoDS::Edge(edge.EmptyCopied());
  builder.Add(first, a.Oriented(TopAbs_FORWARD));
  builder.Add(first, at.Oriented(TopAbs_REVERSED));
  builder.Range(first, f, t);
  second = TopoDS::Edge(edge.EmptyCopied());
  builder.Add(second, at.Oriented(TopAbs_FORWARD));
  builder.Add(second, b.Oriented(TopAbs_REVERSED));
  builder.Range(second, t, l);
}

/// Cuts a narrow stretch off its face, along a straight edge from the end of the stretch on e1 to
/// the nearest point of e2: in `context`, the face becomes two, the rest and the sliver (the
/// stretch), and e1 and e2 (in the neighbouring faces) their two pieces. False, and nothing
/// recorded, if the cut cannot be made.
bool cut_off_stretch(const NarrowStretch& s, const Handle(ShapeBuild_ReShape) & context,
                     TopoDS_Face& sliver) {
  BRep_Builder builder;
  const TopoDS_Face forward = TopoDS::Face(s.face.Oriented(TopAbs_FORWARD));
  const gp_Pnt p = BRepAdaptor_Curve(s.e1).Value(s.t1), q = BRepAdaptor_Curve(s.e2).Value(s.t2);
  const double length = p.Distance(q);
  if (!(length > Precision::Confusion())) return false;
  const double tolerance = s.tolerance;

  // The occurrences of e1 and e2 in the face (in one wire).
  TopoDS_Wire wire;
  TopoDS_Edge o1, o2;
  for (TopoDS_Iterator w(forward); w.More(); w.Next()) {
    if (w.Value().ShapeType() != TopAbs_WIRE) continue;
    TopoDS_Edge x1, x2;
    for (TopoDS_Iterator e(w.Value()); e.More(); e.Next()) {
      if (e.Value().IsSame(s.e1)) x1 = TopoDS::Edge(e.Value());
      if (e.Value().IsSame(s.e2)) x2 = TopoDS::Edge(e.Value());
    }
    if (!x1.IsNull() && !x2.IsNull()) {
      wire = TopoDS::Wire(w.Value());
      o1 = x1;
      o2 = x2;
    }
  }
  if (wire.IsNull()) return false;

  TopoDS_Vertex vp, vq;
  builder.MakeVertex(vp, p, BRep_Tool::Tolerance(s.e1));
  builder.MakeVertex(vq, q, BRep_Tool::Tolerance(s.e2));
  // The cut: a segment p -> q (shorter than the tolerance), with its curve on the face.
  TopoDS_Edge cut;
  builder.MakeEdge(cut, new Geom_Line(p, gp_Dir(gp_Vec(p, q))), tolerance);
  builder.Add(cut, vp.Oriented(TopAbs_FORWARD));
  builder.Add(cut, vq.Oriented(TopAbs_REVERSED));
  builder.Range(cut, 0, length);
  {
    ShapeFix_Edge fix;
    fix.FixAddPCurve(cut, forward, Standard_False, tolerance);
    double a, b;
    if (BRep_Tool::CurveOnSurface(cut, forward, a, b).IsNull()) return false;
    fix.FixSameParameter(cut, tolerance);
  }

  TopoDS_Edge e1_first, e1_second, e2_first, e2_second;
  split_edge(s.e1, s.t1, vp, e1_first, e1_second);
  split_edge(s.e2, s.t2, vq, e2_first, e2_second);
  const bool v_first1 = s.vertex.IsSame(TopExp::FirstVertex(s.e1));
  const bool v_first2 = s.vertex.IsSame(TopExp::FirstVertex(s.e2));
  const TopoDS_Edge& e1_near = v_first1 ? e1_first : e1_second;
  const TopoDS_Edge& e1_far = v_first1 ? e1_second : e1_first;
  const TopoDS_Edge& e2_near = v_first2 ? e2_first : e2_second;
  const TopoDS_Edge& e2_far = v_first2 ? e2_second : e2_first;

  // The wire runs ... e2 -> v -> e1 ... or ... e1 -> v -> e2 ...; the rest goes across the cut
  // one way, the sliver the other way.
  const bool e2_enters_v = TopExp::LastVertex(o2, Standard_True).IsSame(s.vertex);
  const TopoDS_Shape cut_rest = e2_enters_v ? cut.Reversed() : cut;
  const TopoDS_Shape cut_sliver = e2_enters_v ? cut : cut.Reversed();
  TopoDS_Wire rest_wire, sliver_wire;
  builder.MakeWire(rest_wire);
  builder.MakeWire(sliver_wire);
  for (TopoDS_Iterator e(wire); e.More(); e.Next())
    if (!e.Value().IsSame(s.e1) && !e.Value().IsSame(s.e2)) builder.Add(rest_wire, e.Value());
  builder.Add(rest_wire, e1_far.Oriented(o1.Orientation()));
  builder.Add(rest_wire, e2_far.Oriented(o2.Orientation()));
  builder.Add(rest_wire, cut_rest);
  builder.Add(sliver_wire, e1_near.Oriented(o1.Orientation()));
  builder.Add(sliver_wire, e2_near.Oriented(o2.Orientation()));
  builder.Add(sliver_wire, cut_sliver);
  // (The edges come with their orientations in the face, the wire's composed: the new wires
  // are FORWARD.)
  rest_wire.Closed(Standard_True);
  sliver_wire.Closed(Standard_True);
  TopoDS_Face rest = TopoDS::Face(forward.EmptyCopied());
  for (TopoDS_Iterator w(forward); w.More(); w.Next())
    builder.Add(rest, w.Value().IsSame(wire) ? TopoDS_Shape(rest_wire) : w.Value());
  sliver = TopoDS::Face(forward.EmptyCopied());
  builder.Add(sliver, sliver_wire);

  TopoDS_Compound both;
  builder.MakeCompound(both);
  builder.Add(both, rest);
  builder.Add(both, sliver);
  context->Replace(forward, both);
  for (const auto& [edge, first, second] :
       {std::tuple{s.e1, e1_first, e1_second}, std::tuple{s.e2, e2_first, e2_second}}) {
    TopoDS_Wire pieces;
    builder.MakeWire(pieces);
    builder.Add(pieces, first);
    builder.Add(pieces, second);
    context->Replace(edge, pieces);
  }
  return true;
}

/// Removes a strip face of `shape` (long edges e1 and e2, as they occur in it): its two long
/// edges become one edge (ShapeFix_FixSmallFace::ComputeSharedEdgeForStripFace, which also merges
/// their end vertices), shared by their other faces; its short edges and itself are removed.
/// ShapeFix_FixSmallFace::ReplaceInCaseOfStrip does the same but orients the shared edge by
/// comparing the orientations of the strip and its neighbour, which is wrong when they differ:
/// here the two long edges, which a strip's wire runs in opposite directions, get it in opposite
/// orientations. Recorded in the fixer's context; false if nothing was done.
bool remove_strip(ShapeFix_FixSmallFace& fixer, const TopoDS_Shape& shape, const TopoDS_Face& strip,
                  TopoDS_Edge e1, TopoDS_Edge e2, double tolerance) {
  TopoDS_Face neighbour;
  for (int pass = 0; pass < 2 && neighbour.IsNull(); ++pass) {
    for (TopExp_Explorer fx(shape, TopAbs_FACE); fx.More() && neighbour.IsNull(); fx.Next()) {
      if (fx.Current().IsSame(strip)) continue;
      for (TopExp_Explorer ex(fx.Current(), TopAbs_EDGE); ex.More(); ex.Next())
        if (ex.Current().IsSame(e1)) {
          neighbour = TopoDS::Face(fx.Current());
          break;
        }
    }
    if (neighbour.IsNull()) std::swap(e1, e2);
  }
  if (neighbour.IsNull()) return false;
  const TopoDS_Edge shared =
      fixer.ComputeSharedEdgeForStripFace(strip, e1, e2, neighbour, tolerance);
  if (shared.IsNull()) return false;
  const Handle(ShapeBuild_ReShape)& context = fixer.Context();
  context->Replace(e1, shared.Oriented(e1.Orientation()));
  context->Replace(e2, shared.Oriented(TopAbs::Reverse(e1.Orientation())));
  for (TopExp_Explorer ex(strip, TopAbs_EDGE); ex.More(); ex.Next())
    if (!ex.Current().IsSame(e1) && !ex.Current().IsSame(e2)) context->Remove(ex.Current());
  fixer.RemoveFacesInCaseOfStrip(strip);
  return true;
}

double solids_volume(const TopoDS_Shape& shape) {
  double volume = 0;
  for (TopExp_Explorer sx(shape, TopAbs_SOLID); sx.More(); sx.Next()) {
    GProp_GProps props;
    BRepGProp::VolumeProperties(sx.Current(), props);
    volume += std::fabs(props.Mass());
  }
  return volume;
}

/// Faces (1-based ids in `faces`) that BRepMesh did not triangulate whole: some segment of the
/// polygon of one of their edges is no side of their triangles (BRepMesh left boundary nodes out,
/// or bypassed them), or they have no triangulation.
std::vector<int> faces_not_triangulated_whole(const TopTools_IndexedMapOfShape& faces) {
  std::vector<int> out;
  for (int f = 1; f <= faces.Extent(); ++f) {
    const TopoDS_Face& face = TopoDS::Face(faces(f));
    TopLoc_Location loc;
    const Handle(Poly_Triangulation)& tri = BRep_Tool::Triangulation(face, loc);
    if (tri.IsNull() || tri->NbTriangles() == 0) {
      out.push_back(f);
      continue;
    }
    std::set<std::pair<int, int>> sides;
    for (int t = 1; t <= tri->NbTriangles(); ++t) {
      int n[3];
      tri->Triangle(t).Get(n[0], n[1], n[2]);
      for (int k = 0; k < 3; ++k)
        sides.insert({std::min(n[k], n[(k + 1) % 3]), std::max(n[k], n[(k + 1) % 3])});
    }
    bool whole = true;
    for (TopExp_Explorer ex(face.Oriented(TopAbs_FORWARD), TopAbs_EDGE); ex.More() && whole;
         ex.Next()) {
      const TopoDS_Edge& edge = TopoDS::Edge(ex.Current());
      if (BRep_Tool::Degenerated(edge)) continue;
      const Handle(Poly_PolygonOnTriangulation)& poly =
          BRep_Tool::PolygonOnTriangulation(edge, tri, loc);
      if (poly.IsNull()) continue;
      for (int k = 1; k < poly->NbNodes() && whole; ++k) {
        const int a = poly->Node(k), b = poly->Node(k + 1);
        whole = a == b || sides.count({std::min(a, b), std::max(a, b)}) > 0;
      }
    }
    if (!whole) out.push_back(f);
  }
  return out;
}

/// Heals the faces `candidates` (ids in `faces`, the faces of `shape`) that are narrower than
/// their edges' tolerance, as a whole (strip faces) or along a stretch of their boundary (see
/// above). Returns the healed shape, or a null shape if there was nothing to heal or the result
/// was refused; says in `soup.notes` what it did.
TopoDS_Shape heal_narrow_faces(const TopoDS_Shape& shape, const std::vector<int>& candidates,
                               const TopTools_IndexedMapOfShape& faces, SurfaceSoup& soup) {
  constexpr double min_ratio = 10; // a stretch at least 10 tolerances long, see above
  constexpr double margin = 1.01;  // the strip check's tolerance, over the cut's
  TopTools_IndexedMapOfShape edges;
  TopExp::MapShapes(shape, TopAbs_EDGE, edges);
  TopTools_IndexedDataMapOfShapeListOfShape edge_faces;
  TopExp::MapShapesAndAncestors(shape, TopAbs_EDGE, TopAbs_FACE, edge_faces);
  auto other_face = [&](const TopoDS_Edge& e, const TopoDS_Face& face) {
    const int k = edge_faces.FindIndex(e);
    if (k > 0)
      for (const auto& g : edge_faces(k))
        if (!g.IsSame(face)) return faces.FindIndex(g);
    return 0;
  };

  struct Strip {
    int face;                 ///< id of the face healed
    TopoDS_Face strip;        ///< the strip face (the face itself, or the sliver cut off it)
    double tolerance, length; ///< length: of the part cut off (0: the whole face)
    std::array<int, 2> edges, neighbours;
  };
  std::vector<Strip> strips;
  Handle(ShapeBuild_ReShape) cuts = new ShapeBuild_ReShape;
  // Faces healed together share no edge or vertex: each edge and vertex is replaced once.
  TopTools_MapOfShape taken;
  for (int f : candidates) {
    const TopoDS_Face& face = TopoDS::Face(faces(f));
    bool free = true;
    for (TopExp_Explorer ex(face, TopAbs_EDGE); ex.More() && free; ex.Next())
      free = !taken.Contains(ex.Current());
    for (TopExp_Explorer ex(face, TopAbs_VERTEX); ex.More() && free; ex.Next())
      free = !taken.Contains(ex.Current());
    if (!free) continue;
    auto take = [&] {
      for (TopExp_Explorer ex(face, TopAbs_EDGE); ex.More(); ex.Next())
        taken.Add(ex.Current());
      for (TopExp_Explorer ex(face, TopAbs_VERTEX); ex.More(); ex.Next())
        taken.Add(ex.Current());
    };
    double tolerance = 0;
    for (TopExp_Explorer ex(face, TopAbs_EDGE); ex.More(); ex.Next())
      tolerance = std::max(tolerance, BRep_Tool::Tolerance(TopoDS::Edge(ex.Current())));
    TopoDS_Edge e1, e2;
    ShapeAnalysis_CheckSmallFace check;
    if (check.CheckStripFace(face, e1, e2, tolerance)) {
      strips.push_back({f,
                        face,
                        tolerance,
                        0,
                        {edges.FindIndex(e1), edges.FindIndex(e2)},
                        {other_face(e1, face), other_face(e2, face)}});
      take();
      continue;
    }
    NarrowStretch stretch;
    TopoDS_Face sliver;
    if (!longest_narrow_stretch(face, min_ratio, stretch) ||
        !cut_off_stretch(stretch, cuts, sliver))
      continue;
    strips.push_back({f,
                      sliver,
                      stretch.tolerance,
                      stretch.length,
                      {edges.FindIndex(stretch.e1), edges.FindIndex(stretch.e2)},
                      {other_face(stretch.e1, face), other_face(stretch.e2, face)}});
    take();
  }
  if (strips.empty()) return TopoDS_Shape();

  const TopoDS_Shape cut = cuts->Apply(shape);
  ShapeFix_FixSmallFace fixer;
  fixer.Init(cut);
  double max_tolerance = 0;
  for (const auto& s : strips)
    max_tolerance = std::max(max_tolerance, s.tolerance);
  fixer.SetPrecision(margin * max_tolerance);
  fixer.SetMaxTolerance(2 * margin * max_tolerance);
  std::vector<const Strip*> removed;
  for (const auto& s : strips) {
    TopoDS_Face strip;
    for (TopExp_Explorer fx(cut, TopAbs_FACE); fx.More() && strip.IsNull(); fx.Next())
      if (fx.Current().IsSame(s.strip)) strip = TopoDS::Face(fx.Current());
    TopoDS_Edge e1, e2;
    ShapeAnalysis_CheckSmallFace check;
    if (strip.IsNull() || !check.CheckStripFace(strip, e1, e2, margin * s.tolerance)) continue;
    if (remove_strip(fixer, cut, strip, e1, e2, margin * s.tolerance)) removed.push_back(&s);
  }
  std::vector<int> tried;
  for (const auto& s : strips)
    tried.push_back(s.face);
  const std::string tried_words =
      count_of(static_cast<int>(tried.size()), "B-rep face", "B-rep faces") + " (" +
      id_list(tried) + ")";
  if (removed.empty()) {
    soup.notes.push_back(fmt::format(
        "healing: {} narrower than their edges' tolerance, but no strip face could be removed "
        "there: kept as read",
        tried_words));
    return TopoDS_Shape();
  }
  TopoDS_Shape healed = fixer.Context()->Apply(cut);

  // The merged edges have a curve on one of their faces at most: the others are projected.
  // (Only new edges: the others are as read.)
  {
    TopTools_IndexedDataMapOfShapeListOfShape healed_edge_faces;
    TopExp::MapShapesAndAncestors(healed, TopAbs_EDGE, TopAbs_FACE, healed_edge_faces);
    for (int i = 1; i <= healed_edge_faces.Extent(); ++i) {
      const TopoDS_Edge& edge = TopoDS::Edge(healed_edge_faces.FindKey(i));
      if (BRep_Tool::Degenerated(edge) || edges.Contains(edge)) continue;
      bool added = false;
      for (const auto& g : healed_edge_faces(i)) {
        double a, b;
        if (!BRep_Tool::CurveOnSurface(edge, TopoDS::Face(g), a, b).IsNull()) continue;
        ShapeFix_Edge fix;
        fix.FixAddPCurve(edge, TopoDS::Face(g), Standard_False, BRep_Tool::Tolerance(edge));
        added = true;
      }
      if (added) ShapeFix_Edge().FixSameParameter(edge);
    }
  }

  // Keep it only if the solids are as many, as closed and as large as before.
  std::string refused;
  TopTools_IndexedMapOfShape healed_solids, healed_faces, healed_edges, solids;
  TopExp::MapShapes(healed, TopAbs_SOLID, healed_solids);
  TopExp::MapShapes(healed, TopAbs_FACE, healed_faces);
  TopExp::MapShapes(healed, TopAbs_EDGE, healed_edges);
  TopExp::MapShapes(shape, TopAbs_SOLID, solids);
  const double volume_before = solids_volume(shape), volume_after = solids_volume(healed);
  const double change = volume_before > 0 ? (volume_after - volume_before) / volume_before : 0;
  if (healed_solids.Extent() != solids.Extent()) {
    refused = fmt::format("it has {} solids, the shape as read {}", healed_solids.Extent(),
                          solids.Extent());
  } else if (std::fabs(change) > 0.01) {
    refused = fmt::format("it changes the volume by {:.3g}%", 100 * change);
  } else {
    for (int s = 1; s <= healed_solids.Extent() && refused.empty(); ++s) {
      std::vector<TopoDS_Shape> own;
      for (TopoDS_Iterator it(healed_solids(s)); it.More(); it.Next())
        if (it.Value().ShapeType() == TopAbs_SHELL) own.push_back(it.Value());
      const FreeEdges fe = free_edges_of(own, healed_faces, healed_edges);
      if (!fe.edges.empty())
        refused =
            fmt::format("solid {} is open then: {} {}", s,
                        count_of(static_cast<int>(fe.edges.size()), "free edge", "free edges"),
                        id_list(fe.edges));
    }
  }
  if (refused.empty() && !BRepCheck_Analyzer(healed).IsValid() &&
      BRepCheck_Analyzer(shape).IsValid())
    refused = "OpenCASCADE's checker finds it invalid (the shape as read is valid)";
  if (!refused.empty()) {
    soup.notes.push_back(fmt::format(
        "healing: {} narrower than their edges' tolerance; removing {} there was tried, but "
        "its result is refused ({}): kept as read",
        tried_words, count_of(static_cast<int>(removed.size()), "strip face", "strip faces"),
        refused));
    return TopoDS_Shape();
  }

  // Are the faces still numbered as read? (The strips removed, the others stay in place.)
  bool same_ids = healed_faces.Extent() == faces.Extent();
  for (int i = 1; same_ids && i <= faces.Extent(); ++i) {
    TopLoc_Location l1, l2;
    same_ids = BRep_Tool::Surface(TopoDS::Face(faces(i)), l1) ==
               BRep_Tool::Surface(TopoDS::Face(healed_faces(i)), l2);
  }
  std::vector<int> ids;
  std::string details;
  bool any_part = false;
  for (const Strip* s : removed) {
    ids.push_back(s->face);
    any_part = any_part || s->length > 0;
    if (ids.size() > 6) continue;
    details += fmt::format(
        "; face {}: {}edges {} and {} (tolerance {:.3g}){}, between faces {} and {}", s->face,
        s->length > 0 ? "" : "all of it, ", s->edges[0], s->edges[1], s->tolerance,
        s->length > 0 ? fmt::format(" for {:.3g} from their common vertex", s->length)
                      : std::string(),
        s->neighbours[0], s->neighbours[1]);
  }
  if (ids.size() > 6) details += "; ...";
  const int n = static_cast<int>(removed.size());
  soup.notes.push_back(fmt::format(
      "healed: {} removed (B-rep {} {}), narrower than their edges' tolerance: BRepMesh could "
      "not triangulate {} whole, and two edges of each run within the larger of their "
      "tolerances of each other{}; there the face has no width, so {} was removed as a strip "
      "face with OpenCASCADE's ShapeFix_FixSmallFace{}, its two edges merged into one shared by "
      "the faces on their other sides, which now meet directly; the solids stay closed, their "
      "volume changes by {:.2g}%{}",
      count_of(n, "strip face", "strip faces"), n == 1 ? "face" : "faces", id_list(ids),
      n == 1 ? "it" : "them", details, any_part ? "that part" : "it",
      any_part ? " (cut off the face along a short edge across it)" : "", 100 * change,
      same_ids ? "" : "; the other ids are those of the healed shape"));
  return healed;
}

Point3 to_point(const gp_Pnt& p) {
  return {p.X(), p.Y(), p.Z()};
}

Point3 sub(const Point3& a, const Point3& b) {
  return {a.x - b.x, a.y - b.y, a.z - b.z};
}
Point3 cross(const Point3& a, const Point3& b) {
  return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
double dot(const Point3& a, const Point3& b) {
  return a.x * b.x + a.y * b.y + a.z * b.z;
}
double norm(const Point3& a) {
  return std::sqrt(dot(a, a));
}

/// The triangles of each face (1-based) in soup points, oriented as the face is in the map of
/// faces, whether the soup gives the face as its triangles or as one polygon.
using FaceTriangles = std::vector<std::vector<std::array<std::uint32_t, 3>>>;

/// One region seed per solid: a point inside the B-rep solid (OpenCASCADE's classifier) and
/// farther from its boundary than twice the tessellation's deflection, so that it is inside
/// the tessellation (what the mesher sees) too; just behind the largest triangle of one of its
/// faces, planar faces first (there the tessellation is exact).
void add_region_seeds(const TopoDS_Shape& shape, const TopTools_IndexedMapOfShape& faces,
                      const FaceTriangles& face_tris, std::int32_t first_solid_source,
                      double deflection, SurfaceSoup& soup) {
  TopTools_IndexedMapOfShape solids;
  TopExp::MapShapes(shape, TopAbs_SOLID, solids);
  std::vector<int> missing;
  for (int s = 1; s <= solids.Extent(); ++s) {
    const TopoDS_Shape& solid = solids(s);
    TopTools_IndexedMapOfShape solid_faces;
    TopExp::MapShapes(solid, TopAbs_FACE, solid_faces);

    struct Candidate {
      bool planar;
      Point3 centroid, inward;
      double size;
    };
    std::vector<Candidate> candidates;
    for (int i = 1; i <= solid_faces.Extent(); ++i) {
      const TopoDS_Face& face = TopoDS::Face(solid_faces(i));
      int f = faces.FindIndex(face);
      if (f == 0) continue;
      // The soup's triangles are oriented as the face is in `faces`; in this solid the face
      // may be the other way round (a face shared by two solids).
      const bool flip =
          (faces(f).Orientation() == TopAbs_REVERSED) != (face.Orientation() == TopAbs_REVERSED);
      double best_area = 0;
      Candidate best{};
      for (const auto& loop : face_tris[f]) {
        const Point3 &a = soup.points[loop[0]], &b = soup.points[loop[1]],
                     &c = soup.points[loop[2]];
        Point3 n = cross(sub(b, a), sub(c, a));
        double area2 = norm(n);
        if (area2 > best_area) {
          best_area = area2;
          double sign = flip ? 1.0 : -1.0;
          best.centroid = {(a.x + b.x + c.x) / 3, (a.y + b.y + c.y) / 3, (a.z + b.z + c.z) / 3};
          best.inward = {sign * n.x / area2, sign * n.y / area2, sign * n.z / area2};
          best.size = std::max({norm(sub(b, a)), norm(sub(c, b)), norm(sub(a, c))});
        }
      }
      if (best_area > 0) {
        best.planar = BRepAdaptor_Surface(face, Standard_False).GetType() == GeomAbs_Plane;
        candidates.push_back(best);
      }
    }
    std::stable_sort(candidates.begin(), candidates.end(),
                     [](const Candidate& a, const Candidate& b) { return a.planar > b.planar; });
    if (candidates.size() > 64) candidates.resize(64);

    BRepClass3d_SolidClassifier classifier(solid);
    // The solid's boundary, as shells: the distance to a solid itself is 0 inside it.
    TopoDS_Compound boundary;
    BRep_Builder builder;
    builder.MakeCompound(boundary);
    for (TopExp_Explorer ex(solid, TopAbs_SHELL); ex.More(); ex.Next())
      builder.Add(boundary, ex.Current());
    // The first candidate farther than the margin wins; failing that (a part thinner than the
    // margin), the one farthest from the boundary, with a note.
    const double margin = 2 * deflection;
    bool have = false;
    double best_distance = 0;
    Point3 best_point;
    for (const auto& c : candidates) {
      for (double fraction : {0.25, 0.1, 1e-2, 1e-3}) {
        const double step = fraction * c.size;
        Point3 p{c.centroid.x + step * c.inward.x, c.centroid.y + step * c.inward.y,
                 c.centroid.z + step * c.inward.z};
        classifier.Perform(gp_Pnt(p.x, p.y, p.z), Precision::Confusion());
        if (classifier.State() != TopAbs_IN) continue;
        BRepExtrema_DistShapeShape distance(
            BRepBuilderAPI_MakeVertex(gp_Pnt(p.x, p.y, p.z)).Vertex(), boundary);
        if (!distance.IsDone() || distance.Value() <= best_distance) continue;
        have = true;
        best_distance = distance.Value();
        best_point = p;
        if (best_distance > margin) break;
      }
      if (best_distance > margin) break;
    }
    if (!have) {
      missing.push_back(s);
      continue;
    }
    if (best_distance <= margin)
      soup.notes.push_back(
          fmt::format("the region seed of solid {} is {:.3g} from its boundary, less "
                      "than twice the deflection: the solid is that thin",
                      s, best_distance));
    RegionSeed seed;
    seed.at = best_point;
    seed.attribute = s;
    seed.source = first_solid_source + s - 1;
    soup.regions.push_back(seed);
  }
  // With a seed in every solid, what no seed lies in is a void (an inner shell's cavity).
  soup.seeds_every_region = missing.empty() && solids.Extent() > 0;
  if (!missing.empty())
    soup.notes.push_back(fmt::format("no point inside {} was found for a region seed ({})",
                                     count_of(static_cast<int>(missing.size()), "solid", "solids"),
                                     id_list(missing)));
}

using NodeTriangle = std::array<int, 3>;

/// BRepMesh may put a node of a curved face's interior a sliver's width from the face's
/// boundary. On bug32596_abc_0_13.step a face of revolution, tangent to a plane along an edge
/// 0.6 long, has a node 6.9e-4 from that edge and 1.7e-7 off the plane: its two triangles on the
/// edge met the plane's facet at a point only, 0.063 degrees apart (theta*), where a conforming
/// mesh needs vertices at that gap's spacing. Such a node, whose distance from a boundary side
/// of one of its triangles is below a hundredth of that side, is removed (it is within that of
/// the boundary, far inside the deflection), and the hole is triangulated anew in the face's
/// (u, v). `boundary[node]`: the node is on an edge of the face. Returns the nodes removed.
int remove_nodes_pinned_to_boundary(const Handle(Poly_Triangulation) & tri,
                                    const std::vector<char>& boundary,
                                    std::vector<NodeTriangle>& tris) {
  if (!tri->HasUVNodes()) return 0;
  std::set<std::pair<int, int>> sides;
  for (const auto& t : tris)
    for (int i = 0; i < 3; ++i)
      sides.insert({t[i], t[(i + 1) % 3]});
  std::set<int> pinned;
  for (const auto& t : tris)
    for (int i = 0; i < 3; ++i) {
      const int a = t[i], b = t[(i + 1) % 3], c = t[(i + 2) % 3];
      if (boundary[c] || sides.count({b, a})) continue; // (a, b) is no boundary side
      const gp_Pnt pa = tri->Node(a), pb = tri->Node(b), pc = tri->Node(c);
      const gp_Vec ab(pa, pb), ac(pa, pc);
      const double side = ab.Magnitude();
      if (side > 0 && ab.Crossed(ac).Magnitude() / side < 1e-2 * side) pinned.insert(c);
    }
  int removed = 0;
  for (int c : pinned) {
    // The link of c: the sides opposite it, one cycle around it.
    std::map<int, int> next;
    std::vector<std::size_t> star;
    bool ok = true;
    for (std::size_t k = 0; k < tris.size() && ok; ++k) {
      const auto& t = tris[k];
      for (int i = 0; i < 3; ++i)
        if (t[i] == c) {
          star.push_back(k);
          ok = next.emplace(t[(i + 1) % 3], t[(i + 2) % 3]).second;
        }
    }
    if (!ok || star.size() < 3) continue;
    std::vector<int> cycle{next.begin()->first};
    while (cycle.size() <= next.size()) {
      auto it = next.find(cycle.back());
      if (it == next.end() || it->second == cycle.front()) break;
      cycle.push_back(it->second);
    }
    if (cycle.size() != next.size() || next.count(cycle.back()) == 0 ||
        next.at(cycle.back()) != cycle.front())
      continue;
    std::vector<Point3> uv;
    for (int node : cycle)
      uv.push_back({tri->UVNode(node).X(), tri->UVNode(node).Y(), 0});
    std::vector<std::array<std::size_t, 3>> fill;
    if (!triangulate_plane_loop(uv, fill) || fill.size() != cycle.size() - 2) continue;
    std::vector<NodeTriangle> kept;
    std::size_t s = 0;
    for (std::size_t k = 0; k < tris.size(); ++k) {
      if (s < star.size() && star[s] == k) {
        ++s;
        continue;
      }
      kept.push_back(tris[k]);
    }
    for (const auto& t : fill)
      kept.push_back({cycle[t[0]], cycle[t[1]], cycle[t[2]]});
    tris.swap(kept);
    ++removed;
  }
  return removed;
}

/// The face's edges as its triangulation knows them: explored from the FORWARD face, so that a
/// seam edge comes with the orientation BRepMesh stored its two polygons under.
TopExp_Explorer face_edges(const TopoDS_Face& face) {
  return TopExp_Explorer(face.Oriented(TopAbs_FORWARD), TopAbs_EDGE);
}

const char* surface_type_name(GeomAbs_SurfaceType type) {
  switch (type) {
  case GeomAbs_Plane:
    return "plane";
  case GeomAbs_Cylinder:
    return "cylinder";
  case GeomAbs_Cone:
    return "cone";
  case GeomAbs_Sphere:
    return "sphere";
  case GeomAbs_Torus:
    return "torus";
  case GeomAbs_BezierSurface:
    return "bezier";
  case GeomAbs_BSplineSurface:
    return "bspline";
  case GeomAbs_SurfaceOfRevolution:
    return "revolution";
  case GeomAbs_SurfaceOfExtrusion:
    return "extrusion";
  case GeomAbs_OffsetSurface:
    return "offset";
  default:
    return "other";
  }
}

Point3 plane_normal(const gp_Pln& plane) {
  const gp_Dir n = plane.Position().XDirection().Crossed(plane.Position().YDirection());
  return {n.X(), n.Y(), n.Z()};
}

/// Puts the points of planar faces onto their planes. A B-rep edge or vertex lies within its
/// tolerance of its faces, not on them: an edge's discretization taken from a curved
/// neighbour, or a vertex, may be off a planar face by that much, and the face's triangles are
/// then not coplanar. Each point on planar faces is moved to the nearest point of all their
/// planes (the planes' intersection), if that is within its tolerance.
SnapResult snap_to_face_planes(SurfaceSoup& soup, const std::vector<double>& tolerance,
                               const std::vector<std::vector<gp_Pln>>& planes_of) {
  std::vector<std::vector<PlaneEquation>> equations(planes_of.size());
  for (std::size_t p = 0; p < planes_of.size(); ++p)
    for (const auto& plane : planes_of[p]) {
      const Point3 n = plane_normal(plane);
      const gp_Pnt o = plane.Location();
      equations[p].push_back({n, n.x * o.X() + n.y * o.Y() + n.z * o.Z()});
    }
  return snap_to_planes(soup.points, equations, tolerance);
}

/// Thrown when a face could not be triangulated anew with the points added for the faces cut in
/// strips (a planar face beside them, or a notched ruled face): the soup is then built again
/// without strips.
struct StripsFailed {
  std::string faces;
};

SurfaceSoup build_soup(const std::string& path, CadFormat format, const ReadOptions& options,
                       std::string& stage, bool strips) {
  SurfaceSoup soup;
  soup.file = path;
  soup.format = format_name(format);
  soup.is_plc = false;
  soup.expects_volume = true;
  soup.keeps_isolated_points = false;

  stage = "reading the file";
  ReadShape read = read_shape(path, format);
  TopoDS_Shape shape = read.shape;
  TopTools_IndexedMapOfShape read_faces;
  if (!shape.IsNull()) TopExp::MapShapes(shape, TopAbs_FACE, read_faces);
  if (read_faces.Extent() == 0)
    fail(ErrorKind::invalid_plc, "the file holds no solid, shell or face" + occt_words());

  stage = "checking that the solids are closed";
  check_solids_closed(path, read);

  // A volume mesh is made of solids: where the file has some, faces bounding none of them
  // (surface models, construction faces) are no part of it. Only a file without any solid is
  // read as its faces.
  {
    TopTools_IndexedMapOfShape read_solids;
    TopExp::MapShapes(shape, TopAbs_SOLID, read_solids);
    if (read_solids.Extent() == 0) {
      soup.notes.push_back("no solid in the file: its faces are read");
    } else {
      TopTools_IndexedMapOfShape solid_faces, solid_shells, all_shells;
      for (int s = 1; s <= read_solids.Extent(); ++s) {
        TopExp::MapShapes(read_solids(s), TopAbs_FACE, solid_faces);
        TopExp::MapShapes(read_solids(s), TopAbs_SHELL, solid_shells);
      }
      if (solid_faces.Extent() < read_faces.Extent()) {
        TopExp::MapShapes(shape, TopAbs_SHELL, all_shells);
        int loose_shells = 0;
        TopTools_IndexedMapOfShape in_loose_shells;
        for (int i = 1; i <= all_shells.Extent(); ++i) {
          if (solid_shells.Contains(all_shells(i))) continue;
          ++loose_shells;
          for (TopExp_Explorer fx(all_shells(i), TopAbs_FACE); fx.More(); fx.Next())
            if (!solid_faces.Contains(fx.Current())) in_loose_shells.Add(fx.Current());
        }
        const int faces_in_loose_shells = in_loose_shells.Extent();
        const int left_out = read_faces.Extent() - solid_faces.Extent();
        const int free_faces = left_out - faces_in_loose_shells;
        std::string where;
        if (faces_in_loose_shells > 0)
          where = fmt::format("{} in {}", count_of(faces_in_loose_shells, "face", "faces"),
                              count_of(loose_shells, "shell", "shells"));
        if (free_faces > 0)
          where += (where.empty() ? "" : " and ") +
                   count_of(free_faces, "face in no shell", "faces in no shell");
        soup.notes.push_back(fmt::format(
            "{} {} no solid: a volume mesh is made of the {} only; they are left out", where,
            left_out == 1 ? "bounds" : "bound", count_of(read_solids.Extent(), "solid", "solids")));
        BRep_Builder builder;
        TopoDS_Compound solids_only;
        builder.MakeCompound(solids_only);
        for (int s = 1; s <= read_solids.Extent(); ++s)
          builder.Add(solids_only, read_solids(s));
        shape = solids_only;
      }
    }
  }

  stage = "fusing touching solids";
  shape = fuse_touching_solids(shape, soup);

  // --- tessellation
  stage = "tessellating";
  BRepTools::Clean(shape); // a BREP file may carry a triangulation without edge polygons
  Bnd_Box box;
  BRepBndLib::AddOptimal(shape, box, Standard_False, Standard_False);
  const double diagonal = box.IsVoid() ? 0 : std::sqrt(box.SquareExtent());
  const double deflection =
      options.deflection > 0 ? options.deflection : options.relative_deflection * diagonal;
  if (!(deflection > 0) || !std::isfinite(deflection))
    fail(ErrorKind::invalid_plc,
         fmt::format("the part has no extent (bounding box diagonal {:g})", diagonal));
  auto tessellate = [&](const TopoDS_Shape& s) {
    BRepMesh_IncrementalMesh mesher(s, deflection, Standard_False, options.angular_deflection,
                                    Standard_False);
    return mesher.GetStatusFlags();
  };
  int status = tessellate(shape);
  soup.notes.push_back(fmt::format(
      "tessellation deflection {:.6g} ({:.3g}% of the diagonal {:.6g}), angular {:.3g} rad",
      deflection, 100 * deflection / diagonal, diagonal, options.angular_deflection));

  // --- healing: faces BRepMesh could not triangulate whole are healed if they are narrower than
  // their edges' tolerance (see heal_narrow_faces), and the healed shape is tessellated anew
  {
    TopTools_IndexedMapOfShape meshed_faces;
    TopExp::MapShapes(shape, TopAbs_FACE, meshed_faces);
    const std::vector<int> candidates = faces_not_triangulated_whole(meshed_faces);
    if (!candidates.empty()) {
      stage = "healing faces narrower than their edges' tolerance";
      BRepTools::Clean(shape);
      const TopoDS_Shape healed = heal_narrow_faces(shape, candidates, meshed_faces, soup);
      if (!healed.IsNull()) shape = healed;
      stage = "tessellating";
      BRepTools::Clean(shape);
      status = tessellate(shape);
    }
  }

  TopTools_IndexedMapOfShape solids, faces, edges, vertices;
  TopExp::MapShapes(shape, TopAbs_SOLID, solids);
  TopExp::MapShapes(shape, TopAbs_FACE, faces);
  TopExp::MapShapes(shape, TopAbs_EDGE, edges);
  TopExp::MapShapes(shape, TopAbs_VERTEX, vertices);
  const int nf = faces.Extent(), ne = edges.Extent(), ns = solids.Extent();
  if (status & (IMeshData_OpenWire | IMeshData_SelfIntersectingWire | IMeshData_Failure |
                IMeshData_UnorientedWire | IMeshData_TooFewPoints)) {
    std::string what;
    auto add = [&](int flag, const char* words) {
      if (status & flag) what += (what.empty() ? "" : ", ") + std::string(words);
    };
    add(IMeshData_OpenWire, "open wire");
    add(IMeshData_SelfIntersectingWire, "self-intersecting wire");
    add(IMeshData_Failure, "failure on some faces");
    add(IMeshData_UnorientedWire, "badly oriented wire");
    add(IMeshData_TooFewPoints, "too few boundary points");
    soup.notes.push_back("OpenCASCADE's BRepMesh reports: " + what);
  }

  // --- sources: faces, then edges, then solids, each in TopExp::MapShapes order. A face's name
  // is its surface type, and says which solids share it.
  stage = "building the soup";
  TopTools_IndexedDataMapOfShapeListOfShape face_solids;
  TopExp::MapShapesAndUniqueAncestors(shape, TopAbs_FACE, TopAbs_SOLID, face_solids);
  std::vector<char> planar(nf + 1, 0);
  for (int f = 1; f <= nf; ++f) {
    const TopoDS_Face& face = TopoDS::Face(faces(f));
    const GeomAbs_SurfaceType type = BRepAdaptor_Surface(face, Standard_False).GetType();
    planar[f] = type == GeomAbs_Plane;
    Source source{SourceKind::brep_face, f, surface_type_name(type), {}};
    const int k = face_solids.FindIndex(face);
    if (k > 0)
      for (const auto& s : face_solids(k))
        source.solids.push_back(solids.FindIndex(s));
    std::sort(source.solids.begin(), source.solids.end());
    soup.sources.push_back(std::move(source));
  }
  for (int e = 1; e <= ne; ++e)
    soup.sources.push_back({SourceKind::brep_edge, e, {}, {}});
  for (int s = 1; s <= ns; ++s)
    soup.sources.push_back({SourceKind::brep_solid, s, {}, {}});
  const std::int32_t edge_source0 = nf, solid_source0 = nf + ne;

  // --- one point per vertex; each point's tolerance (of its vertex, edge or face) is kept
  std::vector<double> tolerance;
  for (int v = 1; v <= vertices.Extent(); ++v) {
    const TopoDS_Vertex& vertex = TopoDS::Vertex(vertices(v));
    soup.points.push_back(to_point(BRep_Tool::Pnt(vertex)));
    tolerance.push_back(BRep_Tool::Tolerance(vertex));
  }
  auto add_point = [&](const gp_Pnt& p, double tol) {
    soup.points.push_back(to_point(p));
    tolerance.push_back(tol);
    return static_cast<std::uint32_t>(soup.points.size() - 1);
  };
  auto vertex_point = [&](const TopoDS_Vertex& v, const gp_Pnt& fallback) -> std::uint32_t {
    int i = v.IsNull() ? 0 : vertices.FindIndex(v);
    if (i > 0) return static_cast<std::uint32_t>(i - 1);
    return add_point(fallback, v.IsNull() ? Precision::Confusion() : BRep_Tool::Tolerance(v));
  };

  // --- one polyline per edge, from the first face whose triangulation holds it
  std::vector<std::vector<std::uint32_t>> lines(ne + 1);
  std::vector<char> degenerated(ne + 1, 0);
  auto make_line = [&](const TopoDS_Edge& edge, const std::vector<gp_Pnt>& nodes) {
    TopoDS_Vertex v1, v2;
    TopExp::Vertices(edge, v1, v2); // v1 at the first parameter, as the polygons run
    const double tol = BRep_Tool::Tolerance(edge);
    std::vector<std::uint32_t> line;
    line.push_back(vertex_point(v1, nodes.front()));
    for (std::size_t k = 1; k + 1 < nodes.size(); ++k)
      line.push_back(add_point(nodes[k], tol));
    line.push_back(vertex_point(v2, nodes.back()));
    return line;
  };
  for (int e = 1; e <= ne; ++e)
    degenerated[e] = BRep_Tool::Degenerated(TopoDS::Edge(edges(e)));
  for (int f = 1; f <= nf; ++f) {
    const TopoDS_Face& face = TopoDS::Face(faces(f));
    TopLoc_Location loc;
    const Handle(Poly_Triangulation)& tri = BRep_Tool::Triangulation(face, loc);
    if (tri.IsNull()) continue;
    const gp_Trsf trsf = loc.Transformation();
    for (TopExp_Explorer ex = face_edges(face); ex.More(); ex.Next()) {
      const TopoDS_Edge& edge = TopoDS::Edge(ex.Current());
      int e = edges.FindIndex(edge);
      if (e == 0 || degenerated[e] || !lines[e].empty()) continue;
      const Handle(Poly_PolygonOnTriangulation)& poly =
          BRep_Tool::PolygonOnTriangulation(edge, tri, loc);
      if (poly.IsNull() || poly->NbNodes() < 2) continue;
      std::vector<gp_Pnt> nodes;
      for (int k = 1; k <= poly->NbNodes(); ++k)
        nodes.push_back(tri->Node(poly->Node(k)).Transformed(trsf));
      lines[e] = make_line(edge, nodes);
    }
  }
  int edges_without_polygon = 0;
  for (int e = 1; e <= ne; ++e) {
    if (degenerated[e] || !lines[e].empty()) continue;
    const TopoDS_Edge& edge = TopoDS::Edge(edges(e));
    TopLoc_Location loc;
    const Handle(Poly_Polygon3D)& poly = BRep_Tool::Polygon3D(edge, loc);
    if (poly.IsNull() || poly->NbNodes() < 2) {
      ++edges_without_polygon;
      continue;
    }
    std::vector<gp_Pnt> nodes;
    const gp_Trsf trsf = loc.Transformation();
    for (int k = poly->Nodes().Lower(); k <= poly->Nodes().Upper(); ++k)
      nodes.push_back(poly->Nodes()(k).Transformed(trsf));
    lines[e] = make_line(edge, nodes);
  }
  if (edges_without_polygon > 0)
    soup.notes.push_back(fmt::format("{} no discretization from BRepMesh: left out",
                                     count_of(edges_without_polygon, "edge has", "edges have")));

  // --- cylinders and cones in strips between their rulings (ruled_strips.hpp)
  const RuledStrips ruled(strips ? faces : TopTools_IndexedMapOfShape(), edges, degenerated, lines,
                          add_point);
  for (const auto& [point, where] : ruled.slid_points())
    soup.points[point] = to_point(where);
  if (ruled.faces_cut() > 0)
    soup.notes.push_back(fmt::format(
        "{} ruled by straight lines tessellated in strips between rulings ({} added on their "
        "edges, {} along them onto a ruling{})",
        count_of(ruled.faces_cut(), "B-rep face", "B-rep faces"),
        count_of(static_cast<int>(ruled.points_added()), "point", "points"),
        ruled.slid_points().size(),
        ruled.faces_notched() == 0
            ? std::string()
            : fmt::format("; {} notched, cut in slabs between the rulings where the boundary "
                          "turns back",
                          ruled.faces_notched())));

  // --- the faces' triangles, their boundary nodes mapped onto the edge polylines
  FaceTriangles face_tris(nf + 1);
  std::vector<std::vector<gp_Pln>> planes_of;
  std::vector<int> untriangulated;
  std::vector<int> retriangulation_failed;
  std::vector<int> unpaired_faces;
  std::vector<int> pinned_faces;
  int pinned_nodes = 0;
  long dropped = 0, conflicts = 0, unmapped_edges = 0, ruled_moved = 0, ruled_refused = 0;
  double ruled_largest = 0;
  for (int f = 1; f <= nf; ++f) {
    const TopoDS_Face& face = TopoDS::Face(faces(f));
    TopLoc_Location loc;
    const Handle(Poly_Triangulation)& tri = BRep_Tool::Triangulation(face, loc);
    if (tri.IsNull() || tri->NbTriangles() == 0) {
      untriangulated.push_back(f);
      continue;
    }
    const gp_Trsf trsf = loc.Transformation();
    std::vector<std::int64_t> node_point(tri->NbNodes() + 1, -1);
    auto claim = [&](int node, std::uint32_t point) {
      if (node_point[node] >= 0 && node_point[node] != point)
        ++conflicts;
      else
        node_point[node] = point;
    };
    for (TopExp_Explorer ex = face_edges(face); ex.More(); ex.Next()) {
      const TopoDS_Edge& edge = TopoDS::Edge(ex.Current());
      int e = edges.FindIndex(edge);
      if (e == 0) continue;
      const Handle(Poly_PolygonOnTriangulation)& poly =
          BRep_Tool::PolygonOnTriangulation(edge, tri, loc);
      if (poly.IsNull()) {
        ++unmapped_edges;
        continue;
      }
      if (degenerated[e]) {
        TopoDS_Vertex v = TopExp::FirstVertex(edge);
        std::uint32_t point = vertex_point(v, tri->Node(poly->Node(1)).Transformed(trsf));
        for (int k = 1; k <= poly->NbNodes(); ++k)
          claim(poly->Node(k), point);
        continue;
      }
      const auto& line = lines[e];
      if (line.size() != static_cast<std::size_t>(poly->NbNodes()))
        fail(ErrorKind::invalid_plc,
             fmt::format("the tessellation of B-rep face {} and of its edge {} disagree: {} "
                         "nodes on the face's side of the edge, {} on the edge",
                         f, e, poly->NbNodes(), line.size()));
      for (int k = 1; k <= poly->NbNodes(); ++k)
        claim(poly->Node(k), line[k - 1]);
    }
    std::vector<NodeTriangle> node_tris;
    for (int t = 1; t <= tri->NbTriangles(); ++t) {
      NodeTriangle nt;
      tri->Triangle(t).Get(nt[0], nt[1], nt[2]);
      node_tris.push_back(nt);
    }
    if (BRepAdaptor_Surface(face, Standard_False).GetType() != GeomAbs_Plane) {
      std::vector<char> on_boundary(node_point.size(), 0);
      for (std::size_t k = 0; k < node_point.size(); ++k)
        on_boundary[k] = node_point[k] >= 0;
      if (const int n = remove_nodes_pinned_to_boundary(tri, on_boundary, node_tris); n > 0) {
        pinned_nodes += n;
        pinned_faces.push_back(f);
      }
    }
    const double face_tolerance = BRep_Tool::Tolerance(face);
    auto point_of = [&](int node) -> std::uint32_t {
      if (node_point[node] < 0)
        node_point[node] = add_point(tri->Node(node).Transformed(trsf), face_tolerance);
      return static_cast<std::uint32_t>(node_point[node]);
    };
    // Triangulations follow the surface's normal; a reversed face (or a mirroring location)
    // points the other way.
    const bool flip = (face.Orientation() == TopAbs_REVERSED) != trsf.IsNegative();
    bool unpaired = false;
    std::vector<PointTriangle> strips = ruled.strips(f, &unpaired);
    if (unpaired) unpaired_faces.push_back(f);
    // A cut face's edges carry added points that its BRepMesh triangles lack: a cut face left
    // without triangles is read again with no face cut, as a planar face that fails is.
    if (strips.empty() && ruled.cut(f)) retriangulation_failed.push_back(f);
    if (!strips.empty()) {
      for (auto t : strips) {
        if (flip) std::swap(t[1], t[2]);
        face_tris[f].push_back(t);
      }
      for (std::uint32_t id : ruled.chain_points(f)) {
        const Point3& p = soup.points[id];
        const gp_Pnt from(p.x, p.y, p.z), to = ruled.onto_surface(f, from);
        const double d = from.Distance(to);
        if (d == 0) continue;
        // Twice the tolerance: OpenCASCADE measures an edge's tolerance at samples of its
        // curve, and nodes between them may be off by a little more.
        if (d <= 2 * tolerance[id]) {
          soup.points[id] = to_point(to);
          ++ruled_moved;
          ruled_largest = std::max(ruled_largest, d);
        } else {
          ++ruled_refused;
        }
      }
    } else {
      for (const auto& nt : node_tris) {
        std::uint32_t a = point_of(nt[0]), b = point_of(nt[1]), c = point_of(nt[2]);
        if (flip) std::swap(b, c);
        if (a == b || b == c || c == a) {
          ++dropped;
          continue;
        }
        face_tris[f].push_back({a, b, c});
      }
      // A planar face beside a face cut in strips: anew from its loops, with the added points.
      std::vector<std::vector<std::uint32_t>> loops;
      const int touched = ruled.boundary_with_insertions(face_tris[f], loops);
      if (touched != 0) {
        std::vector<Point3> pts;
        std::vector<std::vector<std::size_t>> index_loops;
        Point3 normal{0, 0, 0};
        for (const auto& t : face_tris[f]) {
          const Point3 &p = soup.points[t[0]], &q = soup.points[t[1]], &r = soup.points[t[2]];
          const Point3 u{q.x - p.x, q.y - p.y, q.z - p.z}, v{r.x - p.x, r.y - p.y, r.z - p.z};
          normal.x += u.y * v.z - u.z * v.y;
          normal.y += u.z * v.x - u.x * v.z;
          normal.z += u.x * v.y - u.y * v.x;
        }
        std::vector<std::uint32_t> ids;
        for (const auto& loop : loops) {
          index_loops.emplace_back();
          for (std::uint32_t id : loop) {
            index_loops.back().push_back(pts.size());
            pts.push_back(soup.points[id]);
            ids.push_back(id);
          }
        }
        std::vector<std::array<std::size_t, 3>> tris;
        if (touched > 0 && triangulate_region(pts, index_loops, normal, tris)) {
          face_tris[f].clear();
          for (const auto& t : tris)
            face_tris[f].push_back({ids[t[0]], ids[t[1]], ids[t[2]]});
        } else {
          retriangulation_failed.push_back(f);
        }
      }
    }
    if (planar[f]) {
      const gp_Pln plane = BRepAdaptor_Surface(face).Plane();
      planes_of.resize(soup.points.size());
      std::set<std::uint32_t> used;
      for (const auto& t : face_tris[f])
        used.insert(t.begin(), t.end());
      for (std::uint32_t p : used) {
        auto& list = planes_of[p];
        // A plane met again (faces of one plane, split by the fuse) counts once.
        bool known = false;
        for (const auto& q : list)
          known = known || (q.Axis().IsParallel(plane.Axis(), 1e-12) &&
                            q.Distance(plane.Location()) <= 1e-12 * std::max(1.0, diagonal));
        if (!known) list.push_back(plane);
      }
    }
  }
  planes_of.resize(soup.points.size());
  ruled.insert_into_lines(lines);
  if (!untriangulated.empty())
    soup.notes.push_back(
        fmt::format("BRepMesh could not triangulate {} ({}): left out",
                    count_of(static_cast<int>(untriangulated.size()), "B-rep face", "B-rep faces"),
                    id_list(untriangulated)));
  {
    std::vector<int> with_gaps;
    for (int f : faces_not_triangulated_whole(faces))
      if (std::find(untriangulated.begin(), untriangulated.end(), f) == untriangulated.end())
        with_gaps.push_back(f);
    if (!with_gaps.empty())
      soup.notes.push_back(fmt::format(
          "BRepMesh did not triangulate {} ({}) whole: segments of their edges' polygons are no "
          "sides of their triangles, the surface has gaps there",
          count_of(static_cast<int>(with_gaps.size()), "B-rep face", "B-rep faces"),
          id_list(with_gaps)));
  }
  if (pinned_nodes > 0)
    soup.notes.push_back(fmt::format(
        "{} of curved B-rep faces removed ({}): BRepMesh put them within a hundredth of a "
        "boundary side's length from that side; the holes were triangulated anew in (u, v)",
        count_of(pinned_nodes, "interior node", "interior nodes"), id_list(pinned_faces)));
  if (!unpaired_faces.empty())
    soup.notes.push_back(fmt::format(
        "{} ({}) notched: their boundary chains did not pair off in slabs, so each was "
        "triangulated in (u, v) from its loop (no quads)",
        count_of(static_cast<int>(unpaired_faces.size()), "ruled B-rep face", "ruled B-rep faces"),
        id_list(unpaired_faces)));
  if (!retriangulation_failed.empty()) throw StripsFailed{id_list(retriangulation_failed)};
  if (ruled_moved > 0)
    soup.notes.push_back(fmt::format(
        "{} of faces cut in strips moved onto their cylinders or cones, by at most {:.3g} "
        "(within twice the tolerances of their B-rep vertices and edges)",
        count_of(static_cast<int>(ruled_moved), "point", "points"), ruled_largest));
  if (ruled_refused > 0)
    soup.notes.push_back(fmt::format(
        "{} off their cylinders or cones by more than twice their B-rep tolerance: left there",
        count_of(static_cast<int>(ruled_refused), "point is", "points are")));
  if (dropped > 0)
    soup.notes.push_back(fmt::format(
        "{} degenerate triangles dropped (two corners on one point, at degenerated edges)",
        dropped));
  if (conflicts > 0)
    soup.notes.push_back(fmt::format("{} triangulation nodes lie on two different B-rep "
                                     "vertices or edges: the first was kept",
                                     conflicts));
  if (unmapped_edges > 0)
    soup.notes.push_back(fmt::format("{} edge sides of faces have no polygon on the face's "
                                     "triangulation: their nodes are not shared",
                                     unmapped_edges));

  // --- planar faces made flat
  {
    const SnapResult snap = snap_to_face_planes(soup, tolerance, planes_of);
    if (snap.moved > 0)
      soup.notes.push_back(
          fmt::format("{} of planar faces moved onto their planes, by at most {:.3g} (within the "
                      "tolerances of their B-rep vertices and edges)",
                      count_of(static_cast<int>(snap.moved), "point", "points"), snap.largest));
    if (snap.refused > 0)
      soup.notes.push_back(
          fmt::format("{} off their planar faces by more than their B-rep tolerance: left there",
                      count_of(static_cast<int>(snap.refused), "point is", "points are")));
  }

  // --- the faces into the soup: one polygon per triangle (plc_builder merges a planar face's
  // triangles into its facet, holes and all)
  for (int f = 1; f <= nf; ++f) {
    for (const auto& t : face_tris[f]) {
      SoupPolygon polygon;
      polygon.loops.push_back({t[0], t[1], t[2]});
      polygon.marker = f;
      polygon.source = f - 1;
      soup.polygons.push_back(std::move(polygon));
    }
  }

  // --- the edges as feature curves
  for (int e = 1; e <= ne; ++e) {
    if (degenerated[e] || lines[e].size() < 2) continue;
    SoupCurve curve;
    for (std::uint32_t p : lines[e])
      if (curve.points.empty() || curve.points.back() != p) curve.points.push_back(p);
    if (curve.points.size() < 2) continue;
    curve.source = edge_source0 + e - 1;
    soup.curves.push_back(std::move(curve));
  }

  // --- volume and regions
  stage = "measuring the solids";
  if (ns > 0) {
    double volume = 0;
    for (int s = 1; s <= ns; ++s) {
      GProp_GProps props;
      BRepGProp::VolumeProperties(solids(s), props);
      volume += std::fabs(props.Mass());
    }
    soup.reference_volume = volume;
    stage = "placing region seeds";
    add_region_seeds(shape, faces, face_tris, solid_source0, deflection, soup);
  }
  // The shape whose face and edge numbering the sources use, for whoever needs the true surface
  // later (second-order nodes on curved faces: brep_surfaces.hpp).
  stage = "writing the B-rep";
  std::ostringstream brep;
  BRepTools::Write(shape, brep, Standard_False, Standard_False, TopTools_FormatVersion_CURRENT);
  soup.brep = brep.str();
  return soup;
}

// --- the soup through the pipe ---------------------------------------------------------------

void put_xyz(std::vector<double>& out, const Point3& p) {
  out.push_back(p.x);
  out.push_back(p.y);
  out.push_back(p.z);
}

json soup_to_json(const SurfaceSoup& soup) {
  json j;
  std::vector<double> xyz;
  for (const auto& p : soup.points)
    put_xyz(xyz, p);
  j["points"] = std::move(xyz);
  j["point_markers"] = soup.point_markers;

  std::vector<std::uint32_t> loop_points, loop_sizes, poly_loops, poly_holes;
  std::vector<std::int32_t> markers, sources;
  std::vector<long> lines;
  std::vector<double> hole_xyz;
  for (const auto& poly : soup.polygons) {
    poly_loops.push_back(static_cast<std::uint32_t>(poly.loops.size()));
    for (const auto& loop : poly.loops) {
      loop_sizes.push_back(static_cast<std::uint32_t>(loop.size()));
      loop_points.insert(loop_points.end(), loop.begin(), loop.end());
    }
    poly_holes.push_back(static_cast<std::uint32_t>(poly.hole_points.size()));
    for (const auto& h : poly.hole_points)
      put_xyz(hole_xyz, h);
    markers.push_back(poly.marker);
    sources.push_back(poly.source);
    lines.push_back(poly.line);
  }
  j["poly_loops"] = std::move(poly_loops);
  j["loop_sizes"] = std::move(loop_sizes);
  j["loop_points"] = std::move(loop_points);
  j["poly_holes"] = std::move(poly_holes);
  j["hole_points"] = std::move(hole_xyz);
  j["poly_marker"] = std::move(markers);
  j["poly_source"] = std::move(sources);
  j["poly_line"] = std::move(lines);

  std::vector<std::uint32_t> curve_sizes, curve_points;
  std::vector<std::int32_t> curve_sources;
  for (const auto& c : soup.curves) {
    curve_sizes.push_back(static_cast<std::uint32_t>(c.points.size()));
    curve_points.insert(curve_points.end(), c.points.begin(), c.points.end());
    curve_sources.push_back(c.source);
  }
  j["curve_sizes"] = std::move(curve_sizes);
  j["curve_points"] = std::move(curve_points);
  j["curve_source"] = std::move(curve_sources);

  json sources_json = json::array();
  for (const auto& s : soup.sources)
    sources_json.push_back({static_cast<int>(s.kind), s.id, s.name, s.solids});
  j["sources"] = std::move(sources_json);

  std::vector<double> holes;
  for (const auto& h : soup.holes)
    put_xyz(holes, h);
  j["holes"] = std::move(holes);
  json regions = json::array();
  for (const auto& r : soup.regions)
    regions.push_back({r.at.x, r.at.y, r.at.z, r.attribute, r.max_volume, r.source});
  j["regions"] = std::move(regions);

  j["is_plc"] = soup.is_plc;
  j["expects_volume"] = soup.expects_volume;
  j["seeds_every_region"] = soup.seeds_every_region;
  j["keeps_isolated_points"] = soup.keeps_isolated_points;
  j["reference_volume"] = soup.reference_volume;
  j["brep"] = soup.brep;
  j["notes"] = soup.notes;
  j["format"] = soup.format;
  return j;
}

std::vector<Point3> xyz_points(const json& j) {
  auto xyz = j.get<std::vector<double>>();
  if (xyz.size() % 3 != 0) throw std::runtime_error("point array not a multiple of 3");
  std::vector<Point3> out(xyz.size() / 3);
  for (std::size_t i = 0; i < out.size(); ++i)
    out[i] = {xyz[3 * i], xyz[3 * i + 1], xyz[3 * i + 2]};
  return out;
}

SurfaceSoup soup_from_json(const json& j, const std::string& path) {
  SurfaceSoup soup;
  soup.file = path;
  soup.format = j.at("format").get<std::string>();
  soup.points = xyz_points(j.at("points"));
  soup.point_markers = j.at("point_markers").get<std::vector<std::uint32_t>>();

  auto poly_loops = j.at("poly_loops").get<std::vector<std::uint32_t>>();
  auto loop_sizes = j.at("loop_sizes").get<std::vector<std::uint32_t>>();
  auto loop_points = j.at("loop_points").get<std::vector<std::uint32_t>>();
  auto poly_holes = j.at("poly_holes").get<std::vector<std::uint32_t>>();
  auto hole_points = xyz_points(j.at("hole_points"));
  auto markers = j.at("poly_marker").get<std::vector<std::int32_t>>();
  auto sources = j.at("poly_source").get<std::vector<std::int32_t>>();
  auto lines = j.at("poly_line").get<std::vector<long>>();
  const std::size_t np = poly_loops.size();
  if (markers.size() != np || sources.size() != np || lines.size() != np || poly_holes.size() != np)
    throw std::runtime_error("polygon arrays of different lengths");
  std::size_t li = 0, pi = 0, hi = 0;
  soup.polygons.resize(np);
  for (std::size_t i = 0; i < np; ++i) {
    SoupPolygon& poly = soup.polygons[i];
    for (std::uint32_t l = 0; l < poly_loops[i]; ++l, ++li) {
      if (li >= loop_sizes.size() || pi + loop_sizes[li] > loop_points.size())
        throw std::runtime_error("loop arrays too short");
      poly.loops.emplace_back(loop_points.begin() + pi, loop_points.begin() + pi + loop_sizes[li]);
      pi += loop_sizes[li];
    }
    if (hi + poly_holes[i] > hole_points.size()) throw std::runtime_error("hole array too short");
    poly.hole_points.assign(hole_points.begin() + hi, hole_points.begin() + hi + poly_holes[i]);
    hi += poly_holes[i];
    poly.marker = markers[i];
    poly.source = sources[i];
    poly.line = lines[i];
  }

  auto curve_sizes = j.at("curve_sizes").get<std::vector<std::uint32_t>>();
  auto curve_points = j.at("curve_points").get<std::vector<std::uint32_t>>();
  auto curve_sources = j.at("curve_source").get<std::vector<std::int32_t>>();
  if (curve_sources.size() != curve_sizes.size())
    throw std::runtime_error("curve arrays of different lengths");
  std::size_t ci = 0;
  for (std::size_t i = 0; i < curve_sizes.size(); ++i) {
    if (ci + curve_sizes[i] > curve_points.size()) throw std::runtime_error("curve array short");
    SoupCurve c;
    c.points.assign(curve_points.begin() + ci, curve_points.begin() + ci + curve_sizes[i]);
    ci += curve_sizes[i];
    c.source = curve_sources[i];
    soup.curves.push_back(std::move(c));
  }

  for (const auto& s : j.at("sources")) {
    Source src;
    src.kind = static_cast<SourceKind>(s.at(0).get<int>());
    src.id = s.at(1).get<std::int64_t>();
    src.name = s.at(2).get<std::string>();
    src.solids = s.at(3).get<std::vector<std::int64_t>>();
    soup.sources.push_back(std::move(src));
  }
  soup.holes = xyz_points(j.at("holes"));
  for (const auto& r : j.at("regions")) {
    RegionSeed seed;
    seed.at = {r.at(0).get<double>(), r.at(1).get<double>(), r.at(2).get<double>()};
    seed.attribute = r.at(3).get<double>();
    seed.max_volume = r.at(4).get<double>();
    seed.source = r.at(5).get<std::int32_t>();
    soup.regions.push_back(seed);
  }
  soup.is_plc = j.at("is_plc").get<bool>();
  soup.expects_volume = j.at("expects_volume").get<bool>();
  soup.seeds_every_region = j.at("seeds_every_region").get<bool>();
  soup.keeps_isolated_points = j.at("keeps_isolated_points").get<bool>();
  soup.reference_volume = j.at("reference_volume").get<double>();
  soup.brep = j.at("brep").get<std::string>();
  soup.notes = j.at("notes").get<std::vector<std::string>>();
  return soup;
}

bool write_all(int fd, const std::uint8_t* data, std::size_t size) {
  while (size > 0) {
    ssize_t n = ::write(fd, data, size);
    if (n < 0) {
      if (errno == EINTR) continue;
      return false;
    }
    data += n;
    size -= static_cast<std::size_t>(n);
  }
  return true;
}

/// The child's whole life: read, tessellate, build, send, exit. Never returns.
[[noreturn]] void child_main(int fd, const std::string& path, CadFormat format,
                             const ReadOptions& options, pid_t parent) {
  ::signal(SIGPIPE, SIG_IGN); // a parent gone away is seen as a write error
  // Ctrl-C and SIGTERM are the parent's to answer (the command line stops at its next check or
  // ends at once); the child ends with its parent, however the parent ends.
  ::signal(SIGINT, SIG_IGN);
  ::signal(SIGTERM, SIG_IGN);
  ::prctl(PR_SET_PDEATHSIG, SIGKILL);
  // A crash here is the parent's to report ("OpenCASCADE's reader crashed"): no handler the
  // parent had (a sanitizer's, libFuzzer's, FreeCAD's) runs in the child.
  for (int crash : {SIGSEGV, SIGBUS, SIGFPE, SIGILL, SIGABRT})
    ::signal(crash, SIG_DFL);
  if (::getppid() != parent) ::_exit(1); // the parent ended before prctl
  // Some OpenCASCADE readers print to stdout; collarmesh's stdout belongs to its user.
  int devnull = ::open("/dev/null", O_WRONLY);
  if (devnull >= 0) {
    ::dup2(devnull, STDOUT_FILENO);
    ::close(devnull);
  }
  json result;
  std::string stage = "starting";
  try {
    // OpenCASCADE's messages go nowhere (stdout is closed above) but into `failure_messages`.
    Message::DefaultMessenger()->RemovePrinters(STANDARD_TYPE(Message_PrinterOStream));
    failure_messages = new FailureMessages();
    Message::DefaultMessenger()->AddPrinter(failure_messages);
    SurfaceSoup soup;
    try {
      soup = build_soup(path, format, options, stage, true);
    } catch (const StripsFailed& failed) {
      soup = build_soup(path, format, options, stage, true);
      soup.notes.push_back(fmt::format("B-rep faces {} could not be triangulated anew with the "
                                       "points of strips (planar faces beside them, or notched "
                                       "ruled faces): no face is cut in strips",
                                       failed.faces));
    }
    result = {{"ok", true}, {"soup", soup_to_json(soup)}};
  } catch (const ChildError& e) {
    result = {{"ok", false}, {"kind", to_string(e.kind)}, {"message", e.message}, {"line", e.line}};
  } catch (const Standard_Failure& e) {
    const char* what = e.GetMessageString();
    result = {{"ok", false},
              {"kind", "unreadable"},
              {"message",
               fmt::format("OpenCASCADE failed while {}: {}{}{}", stage, e.DynamicType()->Name(),
                           what && *what ? std::string(": ") + what : "", occt_words())}};
  } catch (const std::bad_alloc&) {
    result = {{"ok", false},
              {"kind", "unreadable"},
              {"message", fmt::format("out of memory while {}", stage)}};
  } catch (const std::exception& e) {
    result = {{"ok", false},
              {"kind", "unreadable"},
              {"message", fmt::format("error while {}: {}", stage, e.what())}};
  } catch (...) {
    result = {{"ok", false},
              {"kind", "unreadable"},
              {"message", fmt::format("unknown exception while {}", stage)}};
  }
  int code = 0;
  try {
    std::vector<std::uint8_t> bytes = json::to_cbor(result);
    if (!write_all(fd, bytes.data(), bytes.size())) code = 2;
  } catch (...) {
    code = 3;
  }
  ::close(fd);
  ::_exit(code);
}

// ---------------------------------------------------------------------------------------------
// The parent: fork, wait, translate.
// ---------------------------------------------------------------------------------------------

/// Owns the child until it is reaped: a parent leaving early (exception, timeout) kills it.
class Child {
public:
  explicit Child(pid_t pid) : pid_(pid) {}
  Child(const Child&) = delete;
  Child& operator=(const Child&) = delete;
  ~Child() {
    if (pid_ > 0) {
      ::kill(pid_, SIGKILL);
      int status;
      while (::waitpid(pid_, &status, 0) < 0 && errno == EINTR) {
      }
    }
  }
  /// Waits for the child; false if it cannot be waited for (SIGCHLD ignored: no status).
  bool wait(int& status) {
    pid_t r;
    while ((r = ::waitpid(pid_, &status, 0)) < 0 && errno == EINTR) {
    }
    pid_ = 0;
    return r > 0;
  }

private:
  pid_t pid_;
};

class Fd {
public:
  explicit Fd(int fd = -1) : fd_(fd) {}
  Fd(const Fd&) = delete;
  Fd& operator=(const Fd&) = delete;
  ~Fd() { reset(); }
  int get() const { return fd_; }
  void reset() {
    if (fd_ >= 0) ::close(fd_);
    fd_ = -1;
  }

private:
  int fd_;
};

void check_input_file(const std::string& path) {
  Fd fd(::open(path.c_str(), O_RDONLY | O_CLOEXEC));
  if (fd.get() < 0)
    throw InputError(ErrorKind::unreadable, path, 0,
                     fmt::format("cannot open file for reading ({})", std::strerror(errno)));
  struct stat st {};
  if (::fstat(fd.get(), &st) != 0)
    throw InputError(ErrorKind::unreadable, path, 0,
                     fmt::format("cannot stat the file ({})", std::strerror(errno)));
  if (S_ISDIR(st.st_mode))
    throw InputError(ErrorKind::unreadable, path, 0, "is a directory, not a file");
  if (S_ISREG(st.st_mode) && st.st_size == 0)
    throw InputError(ErrorKind::malformed, path, 0, "the file is empty");
}

} // namespace

SurfaceSoup read_cad(const std::string& path, const ReadOptions& options) {
  CadFormat format;
  if (!cad_format_of(path, format))
    throw InputError(ErrorKind::unreadable, path, 0,
                     "not a CAD file extension (.step, .stp, .iges, .igs, .brep, .brp)");
  if (!(options.deflection > 0) && !(options.relative_deflection > 0))
    throw std::invalid_argument("read_cad: deflection or relative_deflection must be positive");
  if (!(options.angular_deflection > 0))
    throw std::invalid_argument("read_cad: angular_deflection must be positive");
  check_input_file(path);

  int fds[2];
  if (::pipe2(fds, O_CLOEXEC) != 0)
    throw std::runtime_error(fmt::format("read_cad: pipe: {}", std::strerror(errno)));
  Fd read_end(fds[0]), write_end(fds[1]);
  std::fflush(nullptr); // the child must not inherit unflushed output and write it twice
  std::cout.flush();
  const pid_t parent = ::getpid();
  pid_t pid = ::fork();
  if (pid < 0) throw std::runtime_error(fmt::format("read_cad: fork: {}", std::strerror(errno)));
  if (pid == 0) {
    ::close(fds[0]);
    child_main(fds[1], path, format, options, parent);
  }
  Child child(pid);
  write_end.reset();

  // Read everything the child sends before waiting for it: a large soup fills the pipe.
  std::vector<std::uint8_t> bytes;
  const bool timed = options.cad_timeout_seconds > 0;
  const auto deadline = std::chrono::steady_clock::now() +
                        std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                            std::chrono::duration<double>(timed ? options.cad_timeout_seconds : 0));
  std::vector<std::uint8_t> chunk(1 << 16);
  for (;;) {
    int wait_ms = -1;
    if (timed) {
      auto left = std::chrono::duration_cast<std::chrono::milliseconds>(
                      deadline - std::chrono::steady_clock::now())
                      .count();
      if (left <= 0)
        throw InputError(ErrorKind::unreadable, path, 0,
                         fmt::format("OpenCASCADE's reader did not finish in {:g} s",
                                     options.cad_timeout_seconds));
      wait_ms = static_cast<int>(std::min<long long>(left, 1000));
    }
    pollfd pfd{read_end.get(), POLLIN, 0};
    int r = ::poll(&pfd, 1, wait_ms);
    if (r < 0) {
      if (errno == EINTR) continue;
      throw std::runtime_error(fmt::format("read_cad: poll: {}", std::strerror(errno)));
    }
    if (r == 0) continue;
    ssize_t n = ::read(read_end.get(), chunk.data(), chunk.size());
    if (n < 0) {
      if (errno == EINTR || errno == EAGAIN) continue;
      throw std::runtime_error(fmt::format("read_cad: read: {}", std::strerror(errno)));
    }
    if (n == 0) break; // the child closed its end: it has exited or is exiting
    bytes.insert(bytes.end(), chunk.begin(), chunk.begin() + n);
  }
  read_end.reset();

  int status = 0;
  const bool have_status = child.wait(status);
  if (have_status && WIFSIGNALED(status)) {
    int sig = WTERMSIG(status);
    const char* name = ::strsignal(sig);
    throw InputError(ErrorKind::unreadable, path, 0,
                     fmt::format("OpenCASCADE's reader crashed (signal {}: {}) while reading "
                                 "this file",
                                 sig, name ? name : "unknown"));
  }
  json result;
  try {
    result = json::from_cbor(bytes);
  } catch (const json::exception&) {
    throw InputError(ErrorKind::unreadable, path, 0,
                     fmt::format("OpenCASCADE's reader ended without a result (exit status {})",
                                 have_status && WIFEXITED(status) ? WEXITSTATUS(status) : -1));
  }
  try {
    if (!result.at("ok").get<bool>())
      throw InputError(error_kind_named(result.at("kind").get<std::string>()), path,
                       result.value("line", 0L), result.at("message").get<std::string>());
    return soup_from_json(result.at("soup"), path);
  } catch (const json::exception& e) {
    throw std::runtime_error(
        fmt::format("read_cad: bad result from the reader process: {}", e.what()));
  }
}

} // namespace collarmesh::importers
