// Tests of the tetrahedral mesh writers: Medit .mesh and TetGen .node/.ele/.face read back by
// collarmesh's own readers give the same mesh, bit for bit; the .vtu holds every tetrahedron
// with its region and radius-edge ratio; .msh and .inp name regions and facet markers; the
// 10-node tetrahedra share their midside nodes. (meshio, gmsh and ccx read them in
// tests/e2e/test_exporters_cli.sh.)
#include "readers.hpp"
#include "second_order.hpp"
#include "test_support.hpp"
#include "tet_mesh_writer.hpp"

#include <gtest/gtest.h>

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>

using namespace collarmesh;

namespace {

TetMesh bipyramid() {
  TetMesh m;
  // Coordinates that need all 17 digits.
  m.points = {{0.1, 0.2, 1.0 / 3}, {0, 0, -1}, {3, 0, 0}, {-1.5, 2.6, 0}, {-1.5, -2.6, 1e-17}};
  m.tets = {{0, 2, 3, 4}, {1, 2, 4, 3}};
  m.tet_region = {7, -2};
  m.triangles = {{0, 2, 3}, {1, 3, 4}};
  m.triangle_marker = {11, 12};
  return m;
}

void expect_same(const TetMesh& a, const TetMesh& b) {
  EXPECT_EQ(a.points, b.points);
  EXPECT_EQ(a.tets, b.tets);
  EXPECT_EQ(a.tet_region, b.tet_region);
  EXPECT_EQ(a.triangles, b.triangles);
  EXPECT_EQ(a.triangle_marker, b.triangle_marker);
}

std::string slurp(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

} // namespace

TEST(ExportMesh, MeditRoundTrip) {
  const TetMesh m = bipyramid();
  const std::string path = test::scratch_dir() + "/m.mesh";
  exporters::write_tet_mesh(m, path);
  expect_same(importers::read_tet_mesh(path), m);
}

TEST(ExportMesh, TetgenRoundTrip) {
  const TetMesh m = bipyramid();
  const std::string path = test::scratch_dir() + "/m.node";
  exporters::write_tet_mesh(m, path);
  expect_same(importers::read_tet_mesh(test::scratch_dir() + "/m.ele"), m);
}

TEST(ExportMesh, VtuHoldsTetrahedraRegionsAndRatios) {
  const TetMesh m = bipyramid();
  const std::string path = test::scratch_dir() + "/m.vtu";
  exporters::write_tet_mesh(m, path);
  const std::string s = slurp(path);
  // Two tetrahedra, then the two listed triangles.
  EXPECT_NE(s.find("NumberOfPoints=\"5\" NumberOfCells=\"4\""), std::string::npos);
  EXPECT_NE(s.find("Name=\"region\""), std::string::npos);
  EXPECT_NE(s.find("Name=\"facet_marker\""), std::string::npos);
  EXPECT_NE(s.find("Name=\"radius_edge\""), std::string::npos);
  EXPECT_NE(s.find("\n-2\n"), std::string::npos); // the second region
}

TEST(ExportMesh, UnknownTypeAndUnwritablePathAreErrors) {
  EXPECT_THROW(exporters::write_tet_mesh(bipyramid(), test::scratch_dir() + "/m.xyz"),
               std::invalid_argument);
  EXPECT_THROW(exporters::write_tet_mesh(bipyramid(), "/nonexistent-dir/m.mesh"),
               std::runtime_error);
}

TEST(ExportMesh, SecondOrderSharesMidsideNodes) {
  const TetMesh m = bipyramid();
  const exporters::QuadraticMesh q = exporters::second_order(m);
  // 6 + 6 edges, 3 of them on the shared face (2, 3, 4): 9 midside nodes.
  ASSERT_EQ(q.points.size(), 5u + 9u);
  ASSERT_EQ(q.tets.size(), 2u);
  for (const auto& t : q.tets)
    for (std::size_t k = 0; k < exporters::kTetEdges.size(); ++k) {
      const Point3 &a = q.points[t[std::size_t(exporters::kTetEdges[k][0])]],
                   &b = q.points[t[std::size_t(exporters::kTetEdges[k][1])]],
                   &c = q.points[t[4 + k]];
      EXPECT_EQ(c.x, (a.x + b.x) / 2);
      EXPECT_EQ(c.y, (a.y + b.y) / 2);
      EXPECT_EQ(c.z, (a.z + b.z) / 2);
    }
  // Edge (2, 3) is (1, 2) of the first tetrahedron and (1, 3) of the second: one node.
  EXPECT_EQ(q.tets[0][5], q.tets[1][8]);
  // The triangle (0, 2, 3) takes the first tetrahedron's nodes of its edges.
  EXPECT_EQ(q.triangles[0][3], q.tets[0][4]); // (0, 2): the tet's (0, 1)
  EXPECT_EQ(q.triangles[0][4], q.tets[0][5]); // (2, 3): the tet's (1, 2)
  EXPECT_EQ(q.triangles[0][5], q.tets[0][6]); // (3, 0): the tet's (2, 0)
}

// Boundary midside nodes go where BoundaryMidside says, with the markers on both sides of
// their edge; a move that folds an element is taken back.
TEST(ExportMesh, SecondOrderPlacesBoundaryNodesWhereTheSurfaceIs) {
  const TetMesh m = bipyramid();
  std::vector<std::array<std::int32_t, 2>> asked;
  // Lift every boundary node by a five-hundredth of its edge along z: small beside the
  // tetrahedra's heights (1/3 and 1 over bases of edge 5.2).
  auto lift = [&](double k) {
    return [&asked, k](std::int32_t f, std::int32_t g, const Point3& a, const Point3& b) {
      asked.push_back({f, g});
      Point3 mid = geom::mul(0.5, geom::add(a, b));
      mid.z += k * std::sqrt(geom::dot(geom::sub(b, a), geom::sub(b, a)));
      return mid;
    };
  };
  const exporters::QuadraticMesh q = exporters::second_order(m, lift(0.002));
  // Two triangles (0, 2, 3) and (1, 3, 4) of markers 11 and 12 share no edge: 6 boundary edges.
  ASSERT_EQ(asked.size(), 6u);
  for (const auto& fg : asked)
    EXPECT_EQ(fg[0], fg[1]);
  EXPECT_EQ(q.moved.size(), 6u);
  EXPECT_EQ(q.moved_back, 0u);
  const auto& t = q.triangles[0];
  const Point3 &a = q.points[t[0]], &b = q.points[t[1]], &n = q.points[t[3]];
  EXPECT_GT(n.z, (a.z + b.z) / 2);
  EXPECT_EQ(q.points.size(), 5u + 9u); // still one node per edge

  // Lifted by twice its edge, a node folds the element: back on the midpoint, every one.
  asked.clear();
  const exporters::QuadraticMesh folded = exporters::second_order(m, lift(2));
  EXPECT_TRUE(folded.moved.empty());
  EXPECT_EQ(folded.moved_back, 6u);
  for (const auto& e : folded.tets)
    for (std::size_t k = 0; k < exporters::kTetEdges.size(); ++k) {
      const Point3 mid =
          geom::mul(0.5, geom::add(folded.points[e[std::size_t(exporters::kTetEdges[k][0])]],
                                   folded.points[e[std::size_t(exporters::kTetEdges[k][1])]]));
      EXPECT_EQ(folded.points[e[4 + k]], mid);
    }
}

TEST(ExportMesh, GmshNamesRegionsAndMarkers) {
  TetMesh m = bipyramid();
  m.marker_names[11] = "Face3";
  for (int order : {1, 2}) {
    const std::string path = test::scratch_dir() + "/m.msh";
    exporters::write_tet_mesh(m, path, order);
    const std::string s = slurp(path);
    EXPECT_EQ(s.rfind("$MeshFormat\n4.1 0 8\n$EndMeshFormat\n", 0), 0u);
    // Regions sorted (-2, 7), then markers (11, 12), each a physical group of its entity.
    EXPECT_NE(s.find("$PhysicalNames\n4\n3 1 \"Region-2\"\n3 2 \"Region7\"\n2 1 \"Face3\"\n"
                     "2 2 \"Marker12\"\n"),
              std::string::npos);
    EXPECT_NE(s.find("$Entities\n0 0 2 2\n"), std::string::npos);
    const std::size_t nodes = order == 1 ? 5 : 14;
    EXPECT_NE(s.find(fmt::format("$Nodes\n1 {} 1 {}\n3 1 0 {}\n", nodes, nodes, nodes)),
              std::string::npos);
    EXPECT_NE(s.find("$Elements\n4 4 1 4\n"), std::string::npos);
    if (order == 1) {
      EXPECT_NE(s.find("3 1 4 1\n2 2 3 5 4\n"), std::string::npos); // region -2: tet 2
      EXPECT_NE(s.find("2 1 2 1\n3 1 3 4\n"), std::string::npos);   // marker 11: triangle 3
    } else {
      EXPECT_NE(s.find("3 1 11 1\n"), std::string::npos);
      EXPECT_NE(s.find("2 1 9 1\n"), std::string::npos);
    }
  }
}

TEST(ExportMesh, AbaqusHasElementSetsNodeSetsAndSurfaces) {
  TetMesh m = bipyramid();
  m.marker_names[11] = "Face3";
  const std::string path = test::scratch_dir() + "/m.inp";
  exporters::write_tet_mesh(m, path);
  std::string s = slurp(path);
  EXPECT_NE(s.find("*NODE, NSET=NALL\n1, 0.10000000000000001, 0.20000000000000001, "
                   "0.33333333333333331\n"),
            std::string::npos);
  EXPECT_NE(s.find("*ELEMENT, TYPE=C3D4, ELSET=Region-2\n2, 2, 3, 5, 4\n"), std::string::npos);
  EXPECT_NE(s.find("*ELEMENT, TYPE=C3D4, ELSET=Region7\n1, 1, 3, 4, 5\n"), std::string::npos);
  EXPECT_NE(s.find("*ELSET, ELSET=EALL, GENERATE\n1, 2, 1\n"), std::string::npos);
  // Triangle (0, 2, 3) is face S1 (corners 1-2-3) of element 1; (1, 3, 4) is S4 (3-4-1) of 2.
  EXPECT_NE(s.find("*NSET, NSET=Face3\n1, 3, 4,\n*SURFACE, NAME=Face3_S, TYPE=ELEMENT\n1, S1\n"),
            std::string::npos);
  EXPECT_NE(s.find("*NSET, NSET=Marker12\n2, 4, 5,\n*SURFACE, NAME=Marker12_S, "
                   "TYPE=ELEMENT\n2, S4\n"),
            std::string::npos);
  exporters::write_tet_mesh(m, path, 2);
  s = slurp(path);
  EXPECT_NE(s.find("*ELEMENT, TYPE=C3D10, ELSET=Region7\n1, 1, 3, 4, 5, "), std::string::npos);
  // The triangle's node set has its midside nodes too.
  const auto nset = s.find("*NSET, NSET=Face3\n");
  ASSERT_NE(nset, std::string::npos);
  EXPECT_EQ(std::count(s.begin() + long(nset) + 18, s.begin() + long(s.find('*', nset + 1)), ','),
            6);
}

TEST(ExportMesh, SecondOrderOnlyWhereTheFormatHasIt) {
  for (const char* name : {"/m.mesh", "/m.node"})
    EXPECT_THROW(exporters::write_tet_mesh(bipyramid(), test::scratch_dir() + name, 2),
                 std::invalid_argument);
  EXPECT_THROW(exporters::check_mesh_type("m.vtu", 3), std::invalid_argument);
  EXPECT_NO_THROW(exporters::check_mesh_type("m.INP", 2));
}
