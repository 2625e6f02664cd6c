// Tests of the import stage on CAD parts, at the PLC level: one facet per planar B-rep face,
// every B-rep edge kept as segments, and the enclosed volume equal to OpenCASCADE's. Which faces
// are planar is asked of OpenCASCADE here, independently of the reader.
#include "plc_support.hpp"
#include "readers.hpp"
#include "test_support.hpp"

#include <BRepAdaptor_Surface.hxx>
#include <BRep_Tool.hxx>
#include <STEPControl_Reader.hxx>
#include <TopExp.hxx>
#include <TopTools_IndexedMapOfShape.hxx>
#include <TopoDS.hxx>

#include <algorithm>
#include <map>
#include <set>

using namespace collarmesh;
using namespace collarmesh::test;

namespace {

struct BrepFacts {
  std::set<std::int64_t> planar_faces;
  std::set<std::int64_t> edges; ///< not degenerated
};

bool has_note(const SurfaceSoup& soup, const std::string& words) {
  return std::any_of(soup.notes.begin(), soup.notes.end(),
                     [&](const std::string& n) { return n.find(words) != std::string::npos; });
}

BrepFacts brep_facts(const std::string& path) {
  BrepFacts facts;
  STEPControl_Reader reader;
  EXPECT_EQ(reader.ReadFile(path.c_str()), IFSelect_RetDone);
  reader.TransferRoots();
  const TopoDS_Shape shape = reader.OneShape();
  TopTools_IndexedMapOfShape faces, edges;
  TopExp::MapShapes(shape, TopAbs_FACE, faces);
  TopExp::MapShapes(shape, TopAbs_EDGE, edges);
  for (int i = 1; i <= faces.Extent(); ++i)
    if (BRepAdaptor_Surface(TopoDS::Face(faces(i))).GetType() == GeomAbs_Plane)
      facts.planar_faces.insert(i);
  for (int i = 1; i <= edges.Extent(); ++i)
    if (!BRep_Tool::Degenerated(TopoDS::Edge(edges(i)))) facts.edges.insert(i);
  return facts;
}

} // namespace

class CadPart : public ::testing::TestWithParam<const char*> {};

TEST_P(CadPart, PlanarFacesEdgesAndVolume) {
  const std::string rel = std::string("step/") + GetParam();
  COLLARMESH_CORPUS_OR_SKIP(path, rel);
  const auto soup = importers::read_cad(path, {});
  const auto a = analyze(soup);
  ASSERT_TRUE(a.issues().empty()) << a.issues()[0].message;
  const BrepFacts facts = brep_facts(path);

  // One facet per planar B-rep face.
  std::map<std::int64_t, int> facets_of_face;
  for (const auto& f : a.plc().facets) {
    ASSERT_GE(f.source, 0);
    const Source& s = a.plc().sources[f.source];
    ASSERT_EQ(s.kind, SourceKind::brep_face);
    ++facets_of_face[s.id];
  }
  ASSERT_FALSE(facts.planar_faces.empty());
  for (std::int64_t face : facts.planar_faces)
    EXPECT_EQ(facets_of_face[face], 1) << "planar face " << face;

  // Every B-rep edge maps to segments.
  std::set<std::int64_t> edges_in_plc;
  for (const auto& s : a.plc().segments)
    if (s.curve >= 0) {
      ASSERT_EQ(a.plc().sources[s.curve].kind, SourceKind::brep_edge);
      edges_in_plc.insert(a.plc().sources[s.curve].id);
    }
  EXPECT_EQ(edges_in_plc, facts.edges);

  // The PLC's enclosed volume against OpenCASCADE's GProp volume of the solid.
  ASSERT_GT(soup.reference_volume, 0);
  const double v = importers::enclosed_volume(a.plc(), a.tri);
  EXPECT_NEAR(v / soup.reference_volume, 1.0, 0.01);
}

TEST_P(CadPart, CylindersAreCutInQuadsBetweenRulings) {
  // These parts' cylinders are bounded by a circle and by a B-spline written for a circle, which
  // BRepMesh discretizes at other angles: its zigzag between them made triangles as long as the
  // cylinder and as wide as a chord (0.18 degrees on the rod, 0.85 on the bolt). Cut along the
  // rulings through both curves' nodes, each cylinder facet is a planar quad, and no two
  // segments or facets of the part meet at less than a right angle.
  const std::string rel = std::string("step/") + GetParam();
  COLLARMESH_CORPUS_OR_SKIP(path, rel);
  const auto soup = importers::read_cad(path, {});
  const auto a = analyze(soup);
  ASSERT_TRUE(a.issues().empty()) << a.issues()[0].message;
  EXPECT_TRUE(has_note(soup, "tessellated in strips between rulings"));
  std::size_t cylinder_facets = 0;
  for (const auto& f : a.plc().facets) {
    if (a.plc().sources[f.source].name != "cylinder") continue;
    ++cylinder_facets;
    ASSERT_EQ(f.polygons.size(), 1u);
    EXPECT_EQ(f.polygons[0].size(), 4u);
  }
  EXPECT_GT(cylinder_facets, 0u);
  EXPECT_GE(a.angles.segment_segment.min_deg, 89.99);
  EXPECT_GE(a.angles.segment_facet.min_deg, 89.99);
  EXPECT_GE(a.angles.facet_facet.min_deg, 89.99);
}

INSTANTIATE_TEST_SUITE_P(Corpus, CadPart,
                         ::testing::Values("bug3883_xr2-ct-214_bolt.stp",
                                           "bug3883_xr2-ct-214_nut.stp",
                                           "bug3883_xr2-ct-214_rod.stp",
                                           "bug3883_xr2-ct-214_l-bracket.stp",
                                           "bug3883_xr2-ct-214_plate.stp"));

TEST(CadPart, NotchedCylinderTangentToAPlaneIsCutInSlabs) {
  // The lever's quarter cylinder is tangent to a plane along a line and has a slot cut into it
  // from that line. BRepMesh fanned the face from a corner on the line: fan triangles met the
  // plane at that corner only, 0.063 degrees apart, and a conforming mesh needs vertices at
  // that gap's spacing over their area. Cut in slabs between the rulings where its boundary
  // turns back, the face meets the plane only along the tangent line, in its first strip
  // (0.78 degrees: half the strip's angle), and nowhere at a point below 3.8 degrees.
  COLLARMESH_CORPUS_OR_SKIP(path, "step/bm2_ec_lever-A.stp");
  const auto soup = importers::read_cad(path, {});
  const auto a = analyze(soup);
  ASSERT_TRUE(a.issues().empty()) << a.issues()[0].message;
  EXPECT_TRUE(has_note(soup, "1 notched, cut in slabs"));
  EXPECT_GE(a.angles.facet_facet_point.min_deg, 3.8);
  EXPECT_GE(a.angles.theta_star_deg(), 0.77);
}

TEST(CadPart, InteriorNodesPinnedToTheBoundaryAreRemoved) {
  // abc_0_13's faces of revolution are tangent to planes along edges, and BRepMesh put a node of
  // four of them 6.9e-4 from such an edge (0.6 long) and 1.7e-7 off the plane: their triangles on
  // the edge met the plane's facet at a point only, 0.063 degrees apart (theta*). Removed, the
  // least angle is 0.34 degrees, between two facets of a cylinder at a point.
  COLLARMESH_CORPUS_OR_SKIP(path, "step/bug32596_abc_0_13.step");
  const auto soup = importers::read_cad(path, {});
  const auto a = analyze(soup);
  ASSERT_TRUE(a.issues().empty()) << a.issues()[0].message;
  EXPECT_TRUE(has_note(soup, "4 interior nodes of curved B-rep faces removed"));
  EXPECT_GE(a.angles.theta_star_deg(), 0.34);
}

TEST(CadAssembly, EighteenSolidsShareTheirContactsAndValidate) {
  // trj2_as1: blocks and bolts that touch; the bolt heads' discs touch the blocks' face edges,
  // so those faces have holes touching their outer boundary.
  COLLARMESH_CORPUS_OR_SKIP(path, "step/trj2_as1-ug-214.stp");
  const auto soup = importers::read_cad(path, {});
  const auto a = analyze(soup);
  ASSERT_TRUE(a.issues().empty()) << a.issues()[0].message;
  EXPECT_EQ(a.plc().regions.size(), 18u);
  std::size_t with_holes = 0;
  for (const auto& f : a.plc().facets)
    with_holes += !f.holes.empty();
  EXPECT_GT(with_holes, 0u);
  // The union's volume: faces between two solids bound it on neither side.
  EXPECT_NEAR(importers::enclosed_volume(a.plc(), a.tri) / soup.reference_volume, 1.0, 0.01);
}
