// Unit tests of the CAD reader (importers/cad_reader.cpp): shapes built here with OpenCASCADE,
// written as BREP, STEP and IGES, read back; the bad files of the corpus.
#include "brep_surfaces.hpp"
#include "collarmesh/errors.hpp"
#include "readers.hpp"
#include "ruled_strips.hpp"
#include "test_support.hpp"

#include <gtest/gtest.h>

#include <BRepAlgoAPI_Cut.hxx>
#include <BRepBuilderAPI_MakeFace.hxx>
#include <BRepClass3d.hxx>
#include <BRepGProp.hxx>
#include <BRepPrimAPI_MakeBox.hxx>
#include <BRepPrimAPI_MakeCylinder.hxx>
#include <BRepPrimAPI_MakeSphere.hxx>
#include <BRepTools.hxx>
#include <BRep_Builder.hxx>
#include <GProp_GProps.hxx>
#include <IGESControl_Controller.hxx>
#include <IGESControl_Writer.hxx>
#include <Interface_Static.hxx>
#include <Message.hxx>
#include <Message_Messenger.hxx>
#include <Message_PrinterOStream.hxx>
#include <STEPControl_Reader.hxx>
#include <STEPControl_Writer.hxx>
#include <TopExp.hxx>
#include <TopExp_Explorer.hxx>
#include <TopTools_IndexedMapOfShape.hxx>
#include <TopoDS.hxx>
#include <TopoDS_Compound.hxx>
#include <TopoDS_Shape.hxx>
#include <TopoDS_Shell.hxx>
#include <TopoDS_Solid.hxx>
#include <gp_Ax2.hxx>
#include <gp_Pln.hxx>

#include <algorithm>
#include <array>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <set>
#include <string>
#include <vector>

namespace fs = std::filesystem;
using namespace collarmesh;
using importers::BrepSurfaces;
using importers::read_cad;
using importers::ReadOptions;

namespace {

const double pi = std::acos(-1.0);

/// OpenCASCADE's writers print statistics to stdout; keep the test output readable.
struct QuietOcct {
  QuietOcct() {
    Message::DefaultMessenger()->RemovePrinters(STANDARD_TYPE(Message_PrinterOStream));
  }
} quiet_occt;

// The running test's own folder: ctest runs this file's tests side by side, and several write
// the same shape under the same name (one read holed_box.step while another was writing it).
fs::path work_dir() {
  return fs::path(collarmesh::test::scratch_dir());
}

std::string write_brep(const TopoDS_Shape& shape, const std::string& name) {
  std::string path = (work_dir() / (name + ".brep")).string();
  if (!BRepTools::Write(shape, path.c_str())) ADD_FAILURE() << "cannot write " << path;
  return path;
}

std::string write_step(const TopoDS_Shape& shape, const std::string& name) {
  std::string path = (work_dir() / (name + ".step")).string();
  STEPControl_Writer writer;
  if (writer.Transfer(shape, STEPControl_AsIs) != IFSelect_RetDone ||
      writer.Write(path.c_str()) != IFSelect_RetDone)
    ADD_FAILURE() << "cannot write " << path;
  return path;
}

std::string write_iges(const TopoDS_Shape& shape, const std::string& name) {
  std::string path = (work_dir() / (name + ".igs")).string();
  IGESControl_Controller::Init();
  IGESControl_Writer writer("MM", 1); // 1: B-rep mode (faces, shells, solids)
  if (!writer.AddShape(shape) || !(writer.ComputeModel(), writer.Write(path.c_str())))
    ADD_FAILURE() << "cannot write " << path;
  return path;
}

std::string write_text(const std::string& name, const std::string& text) {
  std::string path = (work_dir() / name).string();
  std::ofstream(path, std::ios::binary) << text;
  return path;
}

TopoDS_Shape box_shape() {
  return BRepPrimAPI_MakeBox(gp_Pnt(1, 2, 3), 10, 20, 30).Shape();
}

TopoDS_Shape cylinder_shape() {
  return BRepPrimAPI_MakeCylinder(gp_Ax2(gp_Pnt(0, 0, 0), gp_Dir(0, 0, 1)), 5, 12).Shape();
}

TopoDS_Shape holed_box_shape() {
  TopoDS_Shape box = BRepPrimAPI_MakeBox(gp_Pnt(0, 0, 0), 40, 30, 10).Shape();
  TopoDS_Shape drill =
      BRepPrimAPI_MakeCylinder(gp_Ax2(gp_Pnt(15, 15, -1), gp_Dir(0, 0, 1)), 6, 12).Shape();
  BRepAlgoAPI_Cut cut(box, drill);
  EXPECT_TRUE(cut.IsDone());
  return cut.Shape();
}

TopoDS_Shape compound_of(const std::vector<TopoDS_Shape>& shapes) {
  BRep_Builder builder;
  TopoDS_Compound compound;
  builder.MakeCompound(compound);
  for (const auto& s : shapes)
    builder.Add(compound, s);
  return compound;
}

// --- facts about a soup, computed here independently of the reader --------------------------

/// Volume enclosed by the oriented triangles (divergence theorem).
double soup_volume(const SurfaceSoup& soup, bool (*skip)(const Point3& centroid) = nullptr) {
  double v = 0;
  for (const auto& poly : soup.polygons) {
    const auto& l = poly.loops.at(0);
    const Point3 &a = soup.points[l[0]], &b = soup.points[l[1]], &c = soup.points[l[2]];
    if (skip && skip({(a.x + b.x + c.x) / 3, (a.y + b.y + c.y) / 3, (a.z + b.z + c.z) / 3}))
      continue;
    v += (a.x * (b.y * c.z - b.z * c.y) - a.y * (b.x * c.z - b.z * c.x) +
          a.z * (b.x * c.y - b.y * c.x)) /
         6;
  }
  return v;
}

double diagonal(const SurfaceSoup& soup) {
  Box3 box;
  for (const auto& p : soup.points)
    box.add(p);
  return box.diagonal();
}

int count_sources(const SurfaceSoup& soup, SourceKind kind) {
  return static_cast<int>(std::count_if(soup.sources.begin(), soup.sources.end(),
                                        [&](const Source& s) { return s.kind == kind; }));
}

/// Every polygon is a triangle of three distinct points, tagged with its face.
void expect_triangles(const SurfaceSoup& soup) {
  ASSERT_FALSE(soup.polygons.empty());
  for (const auto& poly : soup.polygons) {
    ASSERT_EQ(poly.loops.size(), 1u);
    const auto& l = poly.loops[0];
    ASSERT_EQ(l.size(), 3u);
    for (auto i : l)
      ASSERT_LT(i, soup.points.size());
    EXPECT_TRUE(l[0] != l[1] && l[1] != l[2] && l[2] != l[0]);
    ASSERT_GE(poly.source, 0);
    ASSERT_LT(poly.source, static_cast<int>(soup.sources.size()));
    EXPECT_EQ(soup.sources[poly.source].kind, SourceKind::brep_face);
    EXPECT_EQ(soup.sources[poly.source].id, poly.marker);
  }
}

/// No two points of the soup at the same place: shared by construction, never duplicated.
void expect_no_duplicate_points(const SurfaceSoup& soup) {
  const double tol = 1e-9 * diagonal(soup);
  std::vector<std::size_t> order(soup.points.size());
  for (std::size_t i = 0; i < order.size(); ++i)
    order[i] = i;
  std::sort(order.begin(), order.end(),
            [&](std::size_t a, std::size_t b) { return soup.points[a].x < soup.points[b].x; });
  int duplicates = 0;
  for (std::size_t i = 0; i < order.size(); ++i)
    for (std::size_t j = i + 1;
         j < order.size() && soup.points[order[j]].x - soup.points[order[i]].x <= tol; ++j) {
      const Point3 &p = soup.points[order[i]], &q = soup.points[order[j]];
      duplicates += std::fabs(p.y - q.y) <= tol && std::fabs(p.z - q.z) <= tol;
    }
  EXPECT_EQ(duplicates, 0);
}

using Side = std::pair<std::uint32_t, std::uint32_t>;

/// Directed triangle sides -> the faces (markers) of the triangles holding them.
std::map<Side, std::vector<int>> directed_sides(const SurfaceSoup& soup) {
  std::map<Side, std::vector<int>> sides;
  for (const auto& poly : soup.polygons) {
    const auto& l = poly.loops[0];
    for (int k = 0; k < 3; ++k)
      sides[{l[k], l[(k + 1) % 3]}].push_back(poly.marker);
  }
  return sides;
}

/// A closed, consistently oriented 2-manifold: each directed side once, its reverse once.
void expect_closed_manifold(const SurfaceSoup& soup) {
  auto sides = directed_sides(soup);
  int bad = 0;
  for (const auto& [side, faces] : sides) {
    auto rev = sides.find({side.second, side.first});
    bad += faces.size() != 1 || rev == sides.end() || rev->second.size() != 1;
  }
  EXPECT_EQ(bad, 0) << "sides not matched by exactly one opposite side";
}

/// Curves are consistent with the faces: each curve segment is a side of one triangle in each
/// direction, from the two faces meeting at the edge (the same face at a seam). Counts the
/// seam curves in `seams`.
void check_curves_on_faces(const SurfaceSoup& soup, int& seams) {
  auto sides = directed_sides(soup);
  std::map<std::uint32_t, std::set<int>> point_faces;
  for (const auto& poly : soup.polygons)
    for (auto p : poly.loops[0])
      point_faces[p].insert(poly.marker);
  seams = 0;
  for (const auto& curve : soup.curves) {
    ASSERT_GE(curve.points.size(), 2u);
    ASSERT_GE(curve.source, 0);
    EXPECT_EQ(soup.sources.at(curve.source).kind, SourceKind::brep_edge);
    std::set<int> faces;
    for (std::size_t k = 0; k + 1 < curve.points.size(); ++k) {
      auto fwd = sides.find({curve.points[k], curve.points[k + 1]});
      auto rev = sides.find({curve.points[k + 1], curve.points[k]});
      ASSERT_TRUE(fwd != sides.end() && rev != sides.end())
          << "curve segment is not a side of triangles on both sides";
      EXPECT_EQ(fwd->second.size(), 1u);
      EXPECT_EQ(rev->second.size(), 1u);
      faces.insert(fwd->second[0]);
      faces.insert(rev->second[0]);
    }
    EXPECT_LE(faces.size(), 2u);
    seams += faces.size() == 1;
    // Each point of the curve is used by triangles of both faces meeting there.
    for (auto p : curve.points)
      for (int f : faces)
        EXPECT_TRUE(point_faces[p].count(f)) << "point " << p << " face " << f;
  }
}

int expect_curves_on_faces(const SurfaceSoup& soup) {
  int seams = -1;
  check_curves_on_faces(soup, seams);
  return seams;
}

/// No T-junction: no point of the soup lies inside a side of a triangle.
void expect_conformal(const SurfaceSoup& soup) {
  const double tol = 1e-9 * diagonal(soup);
  std::set<Side> seen;
  int inside = 0;
  for (const auto& poly : soup.polygons)
    for (const auto& loop : poly.loops)
      for (std::size_t k = 0; k < loop.size(); ++k) {
        std::uint32_t i = loop[k], j = loop[(k + 1) % loop.size()];
        if (!seen.insert({std::min(i, j), std::max(i, j)}).second) continue;
        const Point3 &a = soup.points[i], &b = soup.points[j];
        const Point3 d{b.x - a.x, b.y - a.y, b.z - a.z};
        const double len2 = d.x * d.x + d.y * d.y + d.z * d.z;
        for (std::uint32_t r = 0; r < soup.points.size(); ++r) {
          if (r == i || r == j) continue;
          const Point3& p = soup.points[r];
          const Point3 ap{p.x - a.x, p.y - a.y, p.z - a.z};
          const double t = (ap.x * d.x + ap.y * d.y + ap.z * d.z) / len2;
          if (t <= 0 || t >= 1) continue;
          const double ex = ap.x - t * d.x, ey = ap.y - t * d.y, ez = ap.z - t * d.z;
          inside += ex * ex + ey * ey + ez * ez <= tol * tol;
        }
      }
  EXPECT_EQ(inside, 0) << "points inside triangle sides (faces not conformal)";
}

bool has_point(const SurfaceSoup& soup, const Point3& p) {
  return std::find(soup.points.begin(), soup.points.end(), p) != soup.points.end();
}

bool has_note(const SurfaceSoup& soup, const std::string& words) {
  return std::any_of(soup.notes.begin(), soup.notes.end(),
                     [&](const std::string& n) { return n.find(words) != std::string::npos; });
}

void expect_error(const std::string& path, ErrorKind kind, const std::string& words = "") {
  try {
    read_cad(path, {});
    ADD_FAILURE() << path << " read without error";
  } catch (const InputError& e) {
    EXPECT_EQ(e.kind(), kind) << e.what();
    EXPECT_EQ(e.file(), path);
    EXPECT_FALSE(e.message().empty());
    if (!words.empty()) {
      EXPECT_NE(e.message().find(words), std::string::npos) << e.what();
    }
  }
}

// --- shapes made here ------------------------------------------------------------------------

void check_box(const SurfaceSoup& soup, const std::string& format) {
  EXPECT_EQ(soup.format, format);
  EXPECT_FALSE(soup.is_plc);
  EXPECT_TRUE(soup.expects_volume);
  EXPECT_FALSE(soup.keeps_isolated_points);
  for (double x : {1.0, 11.0})
    for (double y : {2.0, 22.0})
      for (double z : {3.0, 33.0})
        EXPECT_TRUE(has_point(soup, {x, y, z})) << x << " " << y << " " << z;
  EXPECT_EQ(soup.points.size(), 8u); // planar faces: nothing but the corners
  EXPECT_EQ(soup.curves.size(), 12u);
  for (const auto& c : soup.curves)
    EXPECT_EQ(c.points.size(), 2u);
  EXPECT_EQ(count_sources(soup, SourceKind::brep_face), 6);
  EXPECT_EQ(count_sources(soup, SourceKind::brep_edge), 12);
  EXPECT_EQ(count_sources(soup, SourceKind::brep_solid), 1);
  for (const auto& src : soup.sources)
    if (src.kind == SourceKind::brep_face) {
      EXPECT_EQ(src.name, "plane"); // the surface type
    }
  expect_triangles(soup);
  EXPECT_EQ(soup.polygons.size(), 12u);
  expect_closed_manifold(soup);
  EXPECT_EQ(expect_curves_on_faces(soup), 0);
  const double volume = 10.0 * 20 * 30;
  EXPECT_NEAR(soup_volume(soup), volume, 1e-9 * volume);
  EXPECT_NEAR(soup.reference_volume, volume, 1e-9 * volume);
  ASSERT_EQ(soup.regions.size(), 1u);
  const auto& r = soup.regions[0];
  EXPECT_TRUE(r.at.x > 1 && r.at.x < 11 && r.at.y > 2 && r.at.y < 22 && r.at.z > 3 && r.at.z < 33);
  EXPECT_EQ(r.attribute, 1);
  EXPECT_EQ(soup.sources.at(r.source).kind, SourceKind::brep_solid);
  EXPECT_TRUE(has_note(soup, "tessellation deflection"));
}

TEST(ImportCad, BoxFromBrep) {
  std::string path = write_brep(box_shape(), "box");
  SurfaceSoup soup = read_cad(path, {});
  EXPECT_EQ(soup.file, path);
  check_box(soup, "brep");
}

TEST(ImportCad, BoxFromStep) {
  check_box(read_cad(write_step(box_shape(), "box"), {}), "step");
}

TEST(ImportCad, BoxFromIges) {
  check_box(read_cad(write_iges(box_shape(), "box"), {}), "iges");
}

TEST(ImportCad, ExtensionIsCaseInsensitive) {
  std::string path = write_step(box_shape(), "box");
  std::string upper = (work_dir() / "BOX.STP").string();
  fs::copy_file(path, upper, fs::copy_options::overwrite_existing);
  EXPECT_EQ(read_cad(upper, {}).format, "step");
}

/// A curved part: closed, curves on the faces, volume near OpenCASCADE's.
void check_curved(const SurfaceSoup& soup, int faces, int seams) {
  expect_triangles(soup);
  expect_no_duplicate_points(soup);
  expect_closed_manifold(soup);
  EXPECT_EQ(expect_curves_on_faces(soup), seams);
  EXPECT_EQ(count_sources(soup, SourceKind::brep_face), faces);
  ASSERT_GT(soup.reference_volume, 0);
  EXPECT_NEAR(soup_volume(soup), soup.reference_volume, 0.01 * soup.reference_volume);
  EXPECT_EQ(soup.regions.size(), 1u);
}

TEST(ImportCad, Cylinder) {
  for (const auto& path :
       {write_brep(cylinder_shape(), "cylinder"), write_step(cylinder_shape(), "cylinder")}) {
    SCOPED_TRACE(path);
    SurfaceSoup soup = read_cad(path, {});
    check_curved(soup, 3, 1);
    EXPECT_NEAR(soup.reference_volume, pi * 25 * 12, 1e-6 * pi * 25 * 12);
    EXPECT_EQ(soup.curves.size(), 3u); // two circles and the seam
    std::multiset<std::string> names;
    for (const auto& src : soup.sources)
      if (src.kind == SourceKind::brep_face) names.insert(src.name);
    EXPECT_EQ(names, (std::multiset<std::string>{"cylinder", "plane", "plane"}));
  }
}

TEST(ImportCad, BoxWithHole) {
  for (const auto& path :
       {write_brep(holed_box_shape(), "holed_box"), write_step(holed_box_shape(), "holed_box")}) {
    SCOPED_TRACE(path);
    SurfaceSoup soup = read_cad(path, {});
    check_curved(soup, 7, 1);
    const double volume = 40.0 * 30 * 10 - pi * 36 * 10;
    EXPECT_NEAR(soup.reference_volume, volume, 1e-6 * volume);
    // The seed is in the material, not in the hole.
    ASSERT_EQ(soup.regions.size(), 1u);
    const Point3& p = soup.regions[0].at;
    EXPECT_GT(std::hypot(p.x - 15, p.y - 15), 6);
  }
}

// The soup keeps the B-rep its sources number; BrepSurfaces reads it back and places midside
// nodes on the bore (radius 6 about (15, 15)) and on the circles where it meets the box.
TEST(ImportCad, BrepOfTheSoupPlacesMidsideNodesOnTheBore) {
  const SurfaceSoup soup = read_cad(write_step(holed_box_shape(), "holed_box"), {});
  ASSERT_FALSE(soup.brep.empty());
  const BrepSurfaces surfaces(soup.brep);
  int cylinder = 0;
  for (const auto& src : soup.sources)
    if (src.kind == SourceKind::brep_face) {
      ASSERT_EQ(surfaces.planar(int(src.id)), src.name == "plane") << src.id;
      if (src.name == "cylinder") cylinder = int(src.id);
    }
  ASSERT_GT(cylinder, 0);
  auto radius = [](const Point3& p) { return std::hypot(p.x - 15, p.y - 15); };
  // A chord of the bore at 30 degrees, half way up: its midpoint moves out to the cylinder.
  const Point3 a{15 + 6.0, 15, 5}, b{15 + 6 * std::cos(pi / 6), 15 + 6 * std::sin(pi / 6), 5};
  const Point3 on = surfaces.midside(cylinder, cylinder, a, b);
  EXPECT_NEAR(radius(on), 6, 1e-9);
  EXPECT_NEAR(on.z, 5, 1e-9);
  // The same chord on the rim z = 10, between the bore and the top: onto the circle. Of the
  // planar faces only the top shares a curved edge with the bore near it (the bottom's circle
  // is 10 away, beyond half the chord).
  const Point3 at{a.x, a.y, 10}, bt{b.x, b.y, 10};
  const Point3 chord_mid = geom::mul(0.5, geom::add(at, bt));
  int top = 0;
  for (int f = 1; f <= surfaces.faces(); ++f) {
    if (f == cylinder) continue;
    const Point3 rim = surfaces.midside(cylinder, f, at, bt);
    if (rim == chord_mid) continue;
    EXPECT_EQ(top, 0) << "faces " << top << " and " << f << " both move the node";
    top = f;
    EXPECT_NEAR(radius(rim), 6, 1e-9);
    EXPECT_NEAR(rim.z, 10, 1e-9);
  }
  ASSERT_GT(top, 0);
  // Planar faces, unknown ids and moves longer than half the edge keep the midpoint.
  EXPECT_EQ(surfaces.midside(top, top, at, bt), geom::mul(0.5, geom::add(at, bt)));
  EXPECT_EQ(surfaces.midside(0, 99, at, bt), geom::mul(0.5, geom::add(at, bt)));
  const Point3 c{15 + 5.0, 15, 5}, d{15 + 5.01, 15, 5}; // 1 from the surface, 0.01 long
  EXPECT_EQ(surfaces.midside(cylinder, cylinder, c, d), geom::mul(0.5, geom::add(c, d)));
}

TEST(ImportCad, SphereWithDegeneratedEdges) {
  TopoDS_Shape sphere = BRepPrimAPI_MakeSphere(gp_Pnt(1, 1, 1), 7).Shape();
  SurfaceSoup soup = read_cad(write_brep(sphere, "sphere"), {});
  check_curved(soup, 1, 1);
  EXPECT_EQ(soup.curves.size(),
            1u); // the seam; the two degenerated edges at the poles are no curves
  EXPECT_TRUE(has_point(soup, {1, 1, 8}));
  EXPECT_TRUE(has_point(soup, {1, 1, -6}));
}

TEST(ImportCad, FinerDeflectionIsCloser) {
  std::string path = write_brep(cylinder_shape(), "cylinder");
  ReadOptions coarse, fine;
  coarse.deflection = 0.2;
  fine.deflection = 0.005;
  SurfaceSoup a = read_cad(path, coarse), b = read_cad(path, fine);
  EXPECT_GT(b.polygons.size(), a.polygons.size());
  double ea = std::fabs(soup_volume(a) - a.reference_volume);
  double eb = std::fabs(soup_volume(b) - b.reference_volume);
  EXPECT_LT(eb, ea);
  EXPECT_TRUE(has_note(b, "tessellation deflection 0.005"));
}

TEST(ImportCad, ShellWithoutSolidGivesItsFaces) {
  TopoDS_Shape shell = BRepClass3d::OuterShell(TopoDS::Solid(box_shape()));
  SurfaceSoup soup = read_cad(write_brep(shell, "shell"), {});
  EXPECT_EQ(soup.reference_volume, -1);
  EXPECT_TRUE(soup.regions.empty());
  EXPECT_TRUE(soup.expects_volume);
  EXPECT_EQ(count_sources(soup, SourceKind::brep_face), 6);
  EXPECT_TRUE(has_note(soup, "no solid in the file: its faces are read"));
  EXPECT_NEAR(std::fabs(soup_volume(soup)), 6000, 1e-9 * 6000);
}

TEST(ImportCad, TouchingSolidsAreFusedConformally) {
  // B touches A on part of A's face x = 10: the fuse must split both faces so that the
  // contact is one shared face.
  TopoDS_Shape a = BRepPrimAPI_MakeBox(gp_Pnt(0, 0, 0), 10, 10, 10).Shape();
  TopoDS_Shape b = BRepPrimAPI_MakeBox(gp_Pnt(10, 5, 0), 10, 10, 10).Shape();
  SurfaceSoup soup = read_cad(write_step(compound_of({a, b}), "touching"), {});
  expect_triangles(soup);
  expect_no_duplicate_points(soup);
  EXPECT_EQ(count_sources(soup, SourceKind::brep_solid), 2);
  ASSERT_EQ(soup.regions.size(), 2u);
  EXPECT_LT(soup.regions[0].at.x, 10);
  EXPECT_GT(soup.regions[1].at.x, 10);
  EXPECT_NEAR(soup.reference_volume, 2000, 1e-9 * 2000);
  EXPECT_TRUE(has_note(soup, "made their contacts conformal"));
  // A's face x = 10 and B's become the contact face and one rest each: 7 + 7 - 1 faces.
  EXPECT_EQ(count_sources(soup, SourceKind::brep_face), 13);
  expect_conformal(soup);
  // The outer surface (all but the contact face) encloses both boxes.
  auto contact = [](const Point3& c) { return std::fabs(c.x - 10) < 1e-9 && c.y > 5 && c.y < 10; };
  EXPECT_NEAR(soup_volume(soup, contact), 2000, 1e-9 * 2000);
  // The contact face says so: it bounds both solids.
  int shared = 0;
  for (const auto& src : soup.sources)
    if (src.kind == SourceKind::brep_face && src.solids.size() == 2) {
      EXPECT_EQ(src.solids, (std::vector<std::int64_t>{1, 2}));
      EXPECT_EQ(src.name, "plane");
      ++shared;
    }
  EXPECT_EQ(shared, 1);
}

/// The polygons of one face (by marker).
std::vector<const SoupPolygon*> polygons_of(const SurfaceSoup& soup, int face) {
  std::vector<const SoupPolygon*> out;
  for (const auto& poly : soup.polygons)
    if (poly.marker == face) out.push_back(&poly);
  return out;
}

TEST(ImportCad, SolidsTouchingOnACoplanarFaceShareIt) {
  // A cylinder stands on a plate, its foot touching the plate's edge x = 40 at (40, 15, 10):
  // the contact disc becomes one face of both solids, and the plate's top face a face whose
  // hole touches its boundary there. Such a face is given as one polygon with its hole (from
  // its triangles, the boundary would run into the hole and lose it).
  TopoDS_Shape plate = BRepPrimAPI_MakeBox(gp_Pnt(0, 0, 0), 40, 30, 10).Shape();
  TopoDS_Shape post =
      BRepPrimAPI_MakeCylinder(gp_Ax2(gp_Pnt(35, 15, 10), gp_Dir(0, 0, 1)), 5, 20).Shape();
  for (const auto& path : {write_brep(compound_of({plate, post}), "post_on_plate"),
                           write_step(compound_of({plate, post}), "post_on_plate")}) {
    SCOPED_TRACE(path);
    SurfaceSoup soup = read_cad(path, {});
    EXPECT_EQ(count_sources(soup, SourceKind::brep_solid), 2);
    ASSERT_EQ(soup.regions.size(), 2u);
    EXPECT_TRUE(has_note(soup, "made their contacts conformal"));
    expect_no_duplicate_points(soup);
    expect_conformal(soup);
    const double volume = 40.0 * 30 * 10 + pi * 25 * 20;
    EXPECT_NEAR(soup.reference_volume, volume, 1e-6 * volume);
    // One face is shared: the disc at z = 10. (That the plate's top keeps the disc as a hole
    // touching its boundary is plc_builder's to show: test_plc_builder.)
    int disc = 0;
    for (const auto& src : soup.sources) {
      if (src.kind != SourceKind::brep_face || src.solids.size() < 2) continue;
      EXPECT_EQ(disc, 0);
      disc = static_cast<int>(src.id);
      EXPECT_EQ(src.solids, (std::vector<std::int64_t>{1, 2}));
      EXPECT_EQ(src.name, "plane");
    }
    ASSERT_GT(disc, 0);
    for (const auto* poly : polygons_of(soup, disc))
      for (auto p : poly->loops[0])
        EXPECT_NEAR(soup.points[p].z, 10, 1e-9);
  }
}

TEST(ImportCad, SolidWithAMissingFaceIsRefused) {
  // A box's shell without its top face, made a solid: topologically open.
  TopTools_IndexedMapOfShape faces;
  TopExp::MapShapes(box_shape(), TopAbs_FACE, faces);
  BRep_Builder builder;
  TopoDS_Shell shell;
  builder.MakeShell(shell);
  for (int f = 1; f <= faces.Extent(); ++f)
    if (f != 6) builder.Add(shell, faces(f));
  TopoDS_Solid solid;
  builder.MakeSolid(solid);
  builder.Add(solid, shell);
  for (const auto& path : {write_brep(solid, "open_box"), write_step(solid, "open_box")}) {
    SCOPED_TRACE(path);
    expect_error(path, ErrorKind::invalid_plc, "is open: 4 free edges (B-rep edges ");
    expect_error(path, ErrorKind::invalid_plc, "each used by a single face: faces ");
    expect_error(path, ErrorKind::invalid_plc, "not closed");
  }
}

TEST(ImportCad, FacesOutsideTheSolidsAreLeftOut) {
  // A box and a sheet through it: the volume mesh is the box's.
  TopoDS_Shape sheet =
      BRepBuilderAPI_MakeFace(gp_Pln(gp_Pnt(0, 0, 10), gp_Dir(0, 0, 1)), -5, 20, -5, 30).Shape();
  for (const auto& path : {write_brep(compound_of({box_shape(), sheet}), "box_and_sheet"),
                           write_step(compound_of({box_shape(), sheet}), "box_and_sheet")}) {
    SCOPED_TRACE(path);
    SurfaceSoup soup = read_cad(path, {});
    EXPECT_TRUE(has_note(soup, "no solid: a volume mesh is made of the 1 solid only; they are "
                               "left out"));
    check_box(soup, path.substr(path.size() - 4) == "brep" ? "brep" : "step");
  }
}

TEST(ImportCad, DisjointSolidsAreNotFused) {
  TopoDS_Shape a = BRepPrimAPI_MakeBox(gp_Pnt(0, 0, 0), 10, 10, 10).Shape();
  TopoDS_Shape b = BRepPrimAPI_MakeBox(gp_Pnt(20, 0, 0), 10, 10, 10).Shape();
  SurfaceSoup soup = read_cad(write_brep(compound_of({a, b}), "disjoint"), {});
  EXPECT_EQ(soup.regions.size(), 2u);
  EXPECT_EQ(count_sources(soup, SourceKind::brep_face), 12);
  EXPECT_TRUE(has_note(soup, "disjoint"));
  EXPECT_FALSE(has_note(soup, "made their contacts conformal"));
  expect_closed_manifold(soup);
  EXPECT_NEAR(soup_volume(soup), 2000, 1e-9 * 2000);
}

// --- errors ----------------------------------------------------------------------------------

TEST(ImportCad, MissingFileIsUnreadable) {
  expect_error((work_dir() / "no_such_file.step").string(), ErrorKind::unreadable);
}

TEST(ImportCad, DirectoryIsUnreadable) {
  fs::create_directories(work_dir() / "dir.step");
  expect_error((work_dir() / "dir.step").string(), ErrorKind::unreadable);
}

TEST(ImportCad, UnknownExtensionIsUnreadable) {
  expect_error(write_text("box.txt", "hello\n"), ErrorKind::unreadable);
}

TEST(ImportCad, EmptyFileIsMalformed) {
  expect_error(write_text("empty.step", ""), ErrorKind::malformed, "empty");
}

TEST(ImportCad, GarbageStepIsAnInputError) {
  std::string path = write_text("x.step", "this is not a STEP file\n$%^&*()\n12 34 ;;;\n");
  try {
    read_cad(path, {});
    ADD_FAILURE() << "garbage read without error";
  } catch (const InputError& e) {
    EXPECT_TRUE(e.kind() == ErrorKind::malformed || e.kind() == ErrorKind::unreadable);
    EXPECT_FALSE(e.message().empty());
    // OpenCASCADE's parser names the line it stopped at; the error carries it.
    if (e.kind() == ErrorKind::malformed) {
      EXPECT_GT(e.line(), 0) << e.what();
    }
  }
}

TEST(ImportCad, GarbageBrepIsMalformed) {
  expect_error(write_text("x.brep", "DBRep_DrawableShape\nnonsense\n"), ErrorKind::malformed);
}

TEST(ImportCad, TimeoutStopsTheReader) {
  std::string path = write_step(holed_box_shape(), "holed_box");
  ReadOptions options;
  options.cad_timeout_seconds = 1e-3;
  try {
    read_cad(path, options);
    ADD_FAILURE() << "read within a millisecond";
  } catch (const InputError& e) {
    EXPECT_EQ(e.kind(), ErrorKind::unreadable);
    EXPECT_NE(e.message().find("did not finish"), std::string::npos) << e.what();
  }
  // And the next read works: the stopped child left nothing behind.
  EXPECT_EQ(read_cad(path, {}).regions.size(), 1u);
}

// --- the corpus ------------------------------------------------------------------------------

fs::path corpus_step() {
  return fs::path(COLLARMESH_CORPUS) / "step";
}

#define SKIP_WITHOUT_CORPUS()                                                                      \
  if (!fs::is_directory(corpus_step()))                                                            \
  GTEST_SKIP() << "corpus not found at " << corpus_step().string()

TEST(ImportCadCorpus, SingleParts) {
  SKIP_WITHOUT_CORPUS();
  for (const char* part : {"bolt", "nut", "rod", "l-bracket", "plate"}) {
    std::string path =
        (corpus_step() / (std::string("bug3883_xr2-ct-214_") + part + ".stp")).string();
    SCOPED_TRACE(path);
    SurfaceSoup soup = read_cad(path, {});
    expect_triangles(soup);
    expect_no_duplicate_points(soup);
    expect_closed_manifold(soup);
    expect_curves_on_faces(soup);
    ASSERT_GT(soup.reference_volume, 0);
    EXPECT_NEAR(soup_volume(soup), soup.reference_volume, 0.01 * soup.reference_volume);
    EXPECT_EQ(soup.regions.size(), 1u);
  }
}

TEST(ImportCadCorpus, Assembly) {
  SKIP_WITHOUT_CORPUS();
  SurfaceSoup soup = read_cad((corpus_step() / "trj2_as1-ug-214.stp").string(), {});
  EXPECT_EQ(count_sources(soup, SourceKind::brep_solid), 18);
  EXPECT_EQ(soup.regions.size(), 18u);
  EXPECT_TRUE(has_note(soup, "made their contacts conformal"));
  expect_no_duplicate_points(soup);
  expect_conformal(soup);
  int shared = 0;
  for (const auto& src : soup.sources)
    shared += src.kind == SourceKind::brep_face && src.solids.size() == 2;
  EXPECT_EQ(shared, 51);
}

TEST(ImportCadCorpus, CrashingFileIsUnreadable) {
  SKIP_WITHOUT_CORPUS();
  // OpenCASCADE 7.6's STEP reader segfaults on this file; the test process must survive it.
  expect_error((corpus_step() / "bug33665.step").string(), ErrorKind::unreadable, "crashed");
}

TEST(ImportCadCorpus, FileWithoutShape) {
  SKIP_WITHOUT_CORPUS();
  std::string path = (corpus_step() / "bug33638.stp").string();
  EXPECT_THROW(read_cad(path, {}), InputError);
}

TEST(ImportCadCorpus, OpenShellClaimingToBeASolid) {
  SKIP_WITHOUT_CORPUS();
  // The box's six faces close, but the file writes its shell as an OPEN_SHELL, which a STEP
  // solid may not have: the file says its solid's boundary is open.
  std::string path = (corpus_step() / "bug25169_box-openshell.stp").string();
  try {
    read_cad(path, {});
    ADD_FAILURE() << "read without error";
  } catch (const InputError& e) {
    EXPECT_EQ(e.kind(), ErrorKind::malformed) << e.what();
    EXPECT_EQ(e.line(), 32) << e.what(); // #16 = OPEN_SHELL(...)
    EXPECT_NE(e.message().find("#15 (solid 1) is bounded by #16, an OPEN_SHELL"), std::string::npos)
        << e.what();
  }
}

TEST(ImportCadCorpus, SolidAmongSurfaceModels) {
  SKIP_WITHOUT_CORPUS();
  // One solid and 37 open shells (surface models) crossing it: only the solid is meshed.
  SurfaceSoup soup = read_cad((corpus_step() / "trj10_ap209-eb.stp").string(), {});
  EXPECT_TRUE(has_note(soup, "37 faces in 37 shells bound no solid"));
  EXPECT_EQ(count_sources(soup, SourceKind::brep_solid), 1);
  EXPECT_EQ(soup.regions.size(), 1u);
  expect_no_duplicate_points(soup);
  expect_closed_manifold(soup);
  EXPECT_NEAR(soup_volume(soup), soup.reference_volume, 0.01 * soup.reference_volume);
}

/// OpenCASCADE's volume of the solids of a STEP file, as read (no healing).
double step_solids_volume(const std::string& path) {
  STEPControl_Reader reader;
  if (reader.ReadFile(path.c_str()) != IFSelect_RetDone) return 0;
  reader.TransferRoots();
  double volume = 0;
  for (TopExp_Explorer sx(reader.OneShape(), TopAbs_SOLID); sx.More(); sx.Next()) {
    GProp_GProps props;
    BRepGProp::VolumeProperties(sx.Current(), props);
    volume += std::fabs(props.Mass());
  }
  return volume;
}

TEST(ImportCadCorpus, StripFacesNarrowerThanTheirEdgesToleranceAreHealed) {
  SKIP_WITHOUT_CORPUS();
  // Four thin B-spline blends whose edges, from a common vertex, run within their tolerance of
  // each other for about 1 (face 14: edges 61 and 17, tolerance 0.012, between the plane 3 and
  // the cylinder 9): BRepMesh cannot triangulate them whole, and any triangles there cross the
  // neighbours. The part narrower than the tolerance is cut off and removed as a strip face, so
  // that the neighbours meet directly; the surface is then closed, conformal and encloses the
  // volume of the solid as read. Also at deflections that failed without the healing.
  const std::string path = (corpus_step() / "bug32596_abc_0_13.step").string();
  const double volume_as_read = step_solids_volume(path);
  ASSERT_GT(volume_as_read, 0);
  for (double relative : {0.002, 0.0003}) {
    SCOPED_TRACE(relative);
    ReadOptions options;
    options.relative_deflection = relative;
    SurfaceSoup soup = read_cad(path, options);
    EXPECT_TRUE(has_note(soup, "healed: 4 strip faces removed (B-rep faces 4, 5, 14, 66), "
                               "narrower than their edges' tolerance"));
    EXPECT_TRUE(has_note(soup, "face 14: edges 61 and 17 (tolerance 0.012) for 1.21 from their "
                               "common vertex, between faces 9 and 3"));
    EXPECT_TRUE(has_note(soup, "ShapeFix_FixSmallFace"));
    EXPECT_TRUE(has_note(soup, "the solids stay closed"));
    EXPECT_FALSE(has_note(soup, "did not triangulate")) << "gaps left in the surface";
    expect_triangles(soup);
    expect_no_duplicate_points(soup);
    expect_closed_manifold(soup);
    expect_curves_on_faces(soup);
    expect_conformal(soup);
    EXPECT_EQ(count_sources(soup, SourceKind::brep_face), 99); // the faces keep their ids
    EXPECT_EQ(soup.regions.size(), 1u);
    // The healed solid keeps OpenCASCADE's volume, and the soup encloses it.
    EXPECT_NEAR(soup.reference_volume, volume_as_read, 1e-4 * volume_as_read);
    EXPECT_NEAR(soup_volume(soup), volume_as_read, 0.01 * volume_as_read);
  }
}

// --- a ruled face with a notch: its boundary has more than two u-monotone chains ----------

/// The (u, v) region of a cylinder's face with a notch cut into it from the side at u = 0: the
/// outer boundary v in [0, 10], u in [0, 10], less u in [0, 4] x v in [1, 9]. Chains in the
/// loop's order (counter-clockwise), each in increasing u: the bottom (forward), the top
/// (against), the notch's top (forward) and its bottom (against). `point` numbers them.
std::vector<std::vector<importers::RuledStrips::StripPoint>> notch_chains() {
  return {{{0, 0, 0}, {2, 0, 1}, {4, 0, 2}, {7, 0, 3}, {10, 0, 4}},
          {{0, 10, 9}, {2, 10, 8}, {4, 10, 7}, {7, 10, 6}, {10, 10, 5}},
          {{0, 9, 10}, {2, 9, 11}, {4, 9, 12}},
          {{0, 1, 15}, {2, 1, 14}, {4, 1, 13}}};
}

/// Twice the signed (u, v) area of each triangle, by the points' numbers.
std::vector<double> uv_areas(const std::vector<std::vector<importers::RuledStrips::StripPoint>>& c,
                             const std::vector<importers::PointTriangle>& tris) {
  std::map<std::uint32_t, std::array<double, 2>> uv;
  for (const auto& chain : c)
    for (const auto& p : chain)
      uv[p.point] = {p.u, p.v};
  std::vector<double> out;
  for (const auto& t : tris) {
    const auto &a = uv.at(t[0]), &b = uv.at(t[1]), &d = uv.at(t[2]);
    out.push_back((b[0] - a[0]) * (d[1] - a[1]) - (b[1] - a[1]) * (d[0] - a[0]));
  }
  return out;
}

TEST(RuledStrips, NotchedChainsPairOffInSlabsBetweenRulings) {
  // Slab u in [0, 4]: bottom with the notch's bottom, notch's top with the top; slab [4, 10]:
  // bottom with top, the notch's two corners on its left side. Every triangle has its corners
  // on two rulings (so a quad of them is planar on a cylinder) and runs with the loop; together
  // they cover the region once: area 100 - 4 * 8.
  const auto chains = notch_chains();
  std::vector<importers::PointTriangle> tris;
  const bool ok =
      importers::RuledStrips::slabs(chains, {true, false, true, false}, 1e-9,
                                    [&](std::uint32_t p, std::uint32_t q, std::uint32_t r) {
                                      tris.push_back({p, q, r});
                                    });
  ASSERT_TRUE(ok);
  EXPECT_EQ(tris.size(), 14u);
  double area = 0;
  for (double a : uv_areas(chains, tris)) {
    EXPECT_GT(a, 0);
    area += a / 2;
  }
  EXPECT_NEAR(area, 68, 1e-12);
  std::set<std::uint32_t> corners;
  for (const auto& t : tris)
    corners.insert(t.begin(), t.end());
  EXPECT_EQ(corners.size(), 16u); // every point of the loop is a corner
}

TEST(RuledStrips, ChainsWithoutAPointAtASlabSideFallBackToTheLoop) {
  // The bottom lacks its point at u = 4, where the notch ends: the slab [4, 10] has no side
  // there on it, so slabs refuses, and the loop is triangulated in (u, v) instead, still with
  // every point a corner and the same area.
  auto chains = notch_chains();
  chains[0].erase(chains[0].begin() + 2);
  const std::vector<bool> forward{true, false, true, false};
  EXPECT_FALSE(importers::RuledStrips::slabs(chains, forward, 1e-9,
                                             [](std::uint32_t, std::uint32_t, std::uint32_t) {}));
  std::vector<importers::PointTriangle> tris;
  importers::RuledStrips::loop_triangles(chains, forward, tris);
  EXPECT_EQ(tris.size(), 13u); // 15 points on one loop
  double area = 0;
  for (double a : uv_areas(chains, tris)) {
    EXPECT_GT(a, 0);
    area += a / 2;
  }
  EXPECT_NEAR(area, 68, 1e-12);
}

TEST(ImportCad, CylinderWithANotchIsCutInSlabs) {
  // A slot cut into a cylinder's side between z = 10 and 70 leaves its lateral face a boundary
  // of six u-monotone chains (the seam runs through the slot): it is cut in slabs, and the
  // surface stays closed, with OpenCASCADE's volume. (BRepMesh's own triangles of this face
  // happen to be aligned already; the lever's, in test_import_cad_plc, are not.)
  TopoDS_Shape cylinder =
      BRepPrimAPI_MakeCylinder(gp_Ax2(gp_Pnt(0, 0, 0), gp_Dir(0, 0, 1)), 10, 80).Shape();
  TopoDS_Shape slot = BRepPrimAPI_MakeBox(gp_Pnt(5, -20, 10), 20, 40, 60).Shape();
  BRepAlgoAPI_Cut cut(cylinder, slot);
  ASSERT_TRUE(cut.IsDone());
  const auto soup = read_cad(write_step(cut.Shape(), "notched_cylinder"), {});
  EXPECT_TRUE(has_note(soup, "1 notched, cut in slabs")) << soup.notes.size();
  EXPECT_FALSE(has_note(soup, "did not pair off"));
  expect_closed_manifold(soup);
  ASSERT_GT(soup.reference_volume, 0);
  EXPECT_NEAR(soup_volume(soup), soup.reference_volume, 0.01 * soup.reference_volume);
}

} // namespace
