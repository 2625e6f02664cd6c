// Unit tests of the Medit .mesh reader: the surface (triangles, quadrilaterals, edges) comes
// through with its references; other sections are skipped by their shape; broken files are
// malformed at their line (missing ones unreadable). Inputs are written into
// COLLARMESH_BINARY_DIR.
#include "readers.hpp"

#include "collarmesh/errors.hpp"
#include "collarmesh/surface_soup.hpp"

#include <gtest/gtest.h>

#include "test_support.hpp"

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>
#include <vector>

namespace fs = std::filesystem;
using collarmesh::ErrorKind;
using collarmesh::InputError;
using collarmesh::Point3;
using collarmesh::SourceKind;
using collarmesh::SurfaceSoup;
using collarmesh::importers::read_medit;

namespace {

using collarmesh::test::write_file;

// A unit cube: its bottom and top as triangles (refs 1, 2), its sides as quadrilaterals (refs 3,
// 4), two edges (ref 7), and the sections a mesher writes besides. Line numbers in comments.
std::string cube_mesh(int version = 2) {
  return "MeshVersionFormatted " + std::to_string(version) +
         "\n"              // 1
         "# a unit cube\n" // 2
         "Dimension 3\n"   // 3
         "Vertices\n"      // 4
         "8\n"             // 5
         "0 0 0 1\n"       // 6
         "1 0 0 1\n"
         "1 1 0 1\n"
         "0 1 0 1\n"
         "0 0 1 1\n" // 10
         "1 0 1 1\n"
         "1 1 1 1\n"
         "0 1 1 1   # the last vertex\n"
         "triangles\n"        // 14
         "4\n"                // 15
         "1 4 3 1\n"          // 16
         "1 3 2 1\n"          // 17
         "5 6 7 2\n"          // 18
         "5 7 8 2\n"          // 19
         "QUADRILATERALS 4\n" // 20
         "1 2 6 5 3\n"        // 21
         "2 3 7 6 3\n"        // 22
         "3 4 8 7 4\n"        // 23
         "4 1 5 8 4\n"        // 24
         "Edges\n"            // 25
         "2\n"
         "1 2 7\n" // 27
         "2 3 7\n" // 28
         "Corners 2 1 2\n"
         "RequiredVertices 1 3\n" // 30
         "Ridges 1 1\n"
         "RequiredEdges 1 2\n"
         "Normals 1\n0 0 1\n"
         "NormalAtVertices 1\n1 1\n"
         "Tangents 1 1 0 0\n"
         "Tetrahedra\n"
         "2\n"
         "1 2 4 5 0\n"
         "2 3 4 7 0\n"
         "End\n";
}

std::string replaced(std::string s, const std::string& from, const std::string& to) {
  auto at = s.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  if (at != std::string::npos) s.replace(at, from.size(), to);
  return s;
}

void expect_error(const std::string& path, ErrorKind kind, const std::string& fragment,
                  long line = -1) {
  collarmesh::test::expect_read_error(read_medit, path, kind, fragment, line);
}

void expect_cube(const SurfaceSoup& soup) {
  EXPECT_EQ(soup.format, "mesh");
  EXPECT_FALSE(soup.is_plc);
  EXPECT_TRUE(soup.expects_volume);
  EXPECT_FALSE(soup.keeps_isolated_points);
  const std::vector<Point3> points = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0},
                                      {0, 0, 1}, {1, 0, 1}, {1, 1, 1}, {0, 1, 1}};
  ASSERT_EQ(soup.points, points);
  const std::vector<std::vector<std::uint32_t>> loops = {{0, 3, 2},    {0, 2, 1},    {4, 5, 6},
                                                         {4, 6, 7},    {0, 1, 5, 4}, {1, 2, 6, 5},
                                                         {2, 3, 7, 6}, {3, 0, 4, 7}};
  const std::vector<int> refs = {1, 1, 2, 2, 3, 3, 4, 4};
  const std::vector<long> lines = {16, 17, 18, 19, 21, 22, 23, 24};
  ASSERT_EQ(soup.polygons.size(), loops.size());
  // One source per distinct reference: 1, 2, 3, 4 (faces), 7 (edges).
  ASSERT_EQ(soup.sources.size(), 5u);
  for (std::size_t f = 0; f < loops.size(); ++f) {
    const auto& p = soup.polygons[f];
    ASSERT_EQ(p.loops.size(), 1u);
    EXPECT_EQ(p.loops[0], loops[f]) << f;
    EXPECT_EQ(p.marker, refs[f]) << f;
    EXPECT_EQ(p.line, lines[f]) << f;
    ASSERT_GE(p.source, 0);
    ASSERT_LT(p.source, 5);
    EXPECT_EQ(soup.sources[p.source].kind, SourceKind::medit_ref);
    EXPECT_EQ(soup.sources[p.source].id, refs[f]);
  }
  EXPECT_EQ(soup.polygons[0].source, soup.polygons[1].source);
  EXPECT_NE(soup.polygons[1].source, soup.polygons[2].source);
  ASSERT_EQ(soup.curves.size(), 2u);
  EXPECT_EQ(soup.curves[0].points, (std::vector<std::uint32_t>{0, 1}));
  EXPECT_EQ(soup.curves[1].points, (std::vector<std::uint32_t>{1, 2}));
  for (const auto& c : soup.curves) {
    ASSERT_GE(c.source, 0);
    EXPECT_EQ(soup.sources[c.source].kind, SourceKind::medit_ref);
    EXPECT_EQ(soup.sources[c.source].id, 7);
  }
  bool noted = false;
  for (const auto& n : soup.notes)
    noted |= n == "ignored 2 tetrahedra: the boundary triangles are read";
  EXPECT_TRUE(noted);
}

} // namespace

TEST(Medit, CubeVersion2) {
  auto path = write_file("cube2.mesh", cube_mesh(2));
  SurfaceSoup soup = read_medit(path);
  EXPECT_EQ(soup.file, path);
  expect_cube(soup);
}

TEST(Medit, CubeVersion1) {
  expect_cube(read_medit(write_file("cube1.mesh", cube_mesh(1))));
}

TEST(Medit, KeywordsInAnyCaseCommentsAndLayout) {
  std::string s = cube_mesh();
  s = replaced(s, "MeshVersionFormatted 2", "meshversionformatted\n  2 # version");
  s = replaced(s, "Dimension 3", "DIMENSION # the next line\n3");
  s = replaced(s, "Vertices\n8\n", "vErTiCeS 8\n");
  s = replaced(s, "\nEnd\n", "\n# done\nend");
  SurfaceSoup soup = read_medit(write_file("cube_case.mesh", s));
  EXPECT_EQ(soup.points.size(), 8u);
  EXPECT_EQ(soup.polygons.size(), 8u);
  EXPECT_EQ(soup.curves.size(), 2u);
}

TEST(Medit, ExactCoordinatesAndNegativeReferences) {
  std::string s = "MeshVersionFormatted 2\nDimension 3\nVertices 4\n"
                  "0.1 -2.5e-3 1e10 0\n1 0 0 0\n0 1 0 0\n0 0 1 0\n"
                  "Triangles 4\n1 3 2 -5\n1 2 4 -5\n2 3 4 0\n3 1 4 2147483647\nEnd\n";
  SurfaceSoup soup = read_medit(write_file("tetra.mesh", s));
  ASSERT_EQ(soup.points.size(), 4u);
  EXPECT_EQ(soup.points[0], (Point3{0.1, -2.5e-3, 1e10})); // double precision, as written
  ASSERT_EQ(soup.polygons.size(), 4u);
  EXPECT_EQ(soup.polygons[0].marker, -5);
  EXPECT_EQ(soup.polygons[3].marker, 2147483647);
  EXPECT_EQ(soup.sources.size(), 3u);
}

TEST(Medit, SectionsAfterTheElementsAndOtherVolumes) {
  std::string s = "MeshVersionFormatted 1\nDimension 3\n"
                  "Triangles 1\n1 2 3 1\n"
                  "Hexahedra 1\n1 2 3 1 2 3 1 2 0\nPrisms 1\n1 2 3 1 2 3 0\n"
                  "NormalAtTriangleVertices 1\n1 1 1\nTangentAtEdges 1\n1 1 1\n"
                  "VertexOnGeometricEdge 1\n1 1 0.5\nAngleOfCornerBound 45\n"
                  "Vertices 3\n0 0 0 0\n1 0 0 0\n0 1 0 0\nEnd\n";
  SurfaceSoup soup = read_medit(write_file("late_vertices.mesh", s));
  EXPECT_EQ(soup.points.size(), 3u);
  ASSERT_EQ(soup.polygons.size(), 1u);
  EXPECT_EQ(soup.polygons[0].loops[0], (std::vector<std::uint32_t>{0, 1, 2}));
  EXPECT_EQ(soup.notes.size(), 2u); // the hexahedra, the prisms
}

TEST(Medit, QuadrilateralsOnly) {
  std::string s = cube_mesh();
  s = replaced(s, "triangles\n4\n1 4 3 1\n1 3 2 1\n5 6 7 2\n5 7 8 2\n", "");
  SurfaceSoup soup = read_medit(write_file("quads_only.mesh", s));
  EXPECT_EQ(soup.polygons.size(), 4u);
}

// --- broken files ----------------------------------------------------------------------------

TEST(MeditErrors, MissingFileIsUnreadable) {
  expect_error(collarmesh::test::scratch_dir() + "/no_such_file.mesh", ErrorKind::unreadable,
               "cannot open", 0);
  fs::create_directories(collarmesh::test::scratch_dir() + "/a_directory.mesh");
  expect_error(collarmesh::test::scratch_dir() + "/a_directory.mesh", ErrorKind::unreadable,
               "directory", 0);
}

TEST(MeditErrors, EmptyFile) {
  expect_error(write_file("empty.mesh", ""), ErrorKind::malformed, "empty file", 0);
  expect_error(write_file("blank.mesh", "\n  # nothing\n\n"), ErrorKind::malformed, "empty file",
               0);
}

TEST(MeditErrors, Garbage) {
  std::mt19937 rng(7);
  for (int i = 0; i < 20; ++i) {
    std::string s(200 + 50 * i, '\0');
    for (auto& c : s)
      c = static_cast<char>(rng() & 0xff);
    expect_error(write_file("garbage.mesh", s), ErrorKind::malformed, "");
    // Text garbage, no NUL bytes.
    for (auto& c : s)
      c = static_cast<char>(' ' + rng() % 95);
    expect_error(write_file("text_garbage.mesh", s), ErrorKind::malformed, "");
    // Garbage after a valid start.
    expect_error(
        write_file("garbage_body.mesh", "MeshVersionFormatted 2\nDimension 3\nVertices 8\n" + s),
        ErrorKind::malformed, "");
  }
}

TEST(MeditErrors, Truncated) {
  std::string s = cube_mesh();
  for (std::size_t n :
       {std::size_t(30), std::size_t(60), s.find("5 7 8 2"), s.find("Corners"), s.size() - 5}) {
    SCOPED_TRACE(n);
    expect_error(write_file("truncated.mesh", s.substr(0, n)), ErrorKind::malformed, "");
  }
  expect_error(write_file("truncated_in_triangles.mesh", s.substr(0, s.find("5 7 8 2") + 4)),
               ErrorKind::malformed, "triangle 4: unexpected end of file, expected vertex index",
               19);
  expect_error(write_file("no_end.mesh", s.substr(0, s.find("End"))), ErrorKind::malformed,
               "missing End");
}

TEST(MeditErrors, WrongCount) {
  expect_error(
      write_file("more_triangles.mesh", replaced(cube_mesh(), "triangles\n4\n", "triangles\n5\n")),
      ErrorKind::malformed,
      "triangle 5: expected vertex index (an integer), found 'QUADRILATERALS'", 20);
  expect_error(
      write_file("fewer_vertices.mesh", replaced(cube_mesh(), "Vertices\n8\n", "Vertices\n7\n")),
      ErrorKind::malformed, "unknown keyword '0'", 13);
  expect_error(write_file("huge_count.mesh",
                          replaced(cube_mesh(), "triangles\n4\n", "triangles\n4000000000\n")),
               ErrorKind::malformed, "Triangles count 4000000000 is more than", 15);
  expect_error(
      write_file("negative_count.mesh", replaced(cube_mesh(), "triangles\n4\n", "triangles\n-4\n")),
      ErrorKind::malformed, "Triangles count -4 is out of range", 15);
}

TEST(MeditErrors, NonFiniteCoordinate) {
  expect_error(write_file("nan.mesh", replaced(cube_mesh(), "1 1 1 1\n", "1 nan 1 1\n")),
               ErrorKind::malformed, "vertex 7: y coordinate is not a finite number: 'nan'", 12);
  expect_error(write_file("inf.mesh", replaced(cube_mesh(), "1 1 1 1\n", "1 1 inf 1\n")),
               ErrorKind::malformed, "vertex 7: z coordinate is not a finite number", 12);
  expect_error(write_file("word.mesh", replaced(cube_mesh(), "1 1 1 1\n", "1 1 one 1\n")),
               ErrorKind::malformed, "vertex 7: expected z coordinate (a number), found 'one'", 12);
}

TEST(MeditErrors, IndexOutOfRange) {
  expect_error(write_file("index0.mesh", replaced(cube_mesh(), "5 7 8 2\n", "5 7 0 2\n")),
               ErrorKind::malformed, "triangle 4: vertex index 0 out of range [1, 8]", 19);
  expect_error(write_file("index9.mesh", replaced(cube_mesh(), "5 7 8 2\n", "5 7 9 2\n")),
               ErrorKind::malformed, "triangle 4: vertex index 9 out of range [1, 8]", 19);
  expect_error(write_file("quad_index9.mesh", replaced(cube_mesh(), "3 4 8 7 4\n", "3 4 9 7 4\n")),
               ErrorKind::malformed, "quadrilateral 3: vertex index 9 out of range", 23);
  expect_error(write_file("edge_index0.mesh", replaced(cube_mesh(), "2 3 7\n", "2 0 7\n")),
               ErrorKind::malformed, "edge 2: vertex index 0 out of range", 28);
  expect_error(write_file("repeated.mesh", replaced(cube_mesh(), "5 7 8 2\n", "5 7 7 2\n")),
               ErrorKind::malformed, "triangle 4: a vertex listed twice", 19);
}

TEST(MeditErrors, UnknownKeywordAndWrongHeader) {
  expect_error(write_file("unknown.mesh", replaced(cube_mesh(), "Corners", "Cornerz")),
               ErrorKind::malformed, "unknown keyword 'Cornerz'", 29);
  expect_error(write_file("dimension2.mesh", replaced(cube_mesh(), "Dimension 3", "Dimension 2")),
               ErrorKind::malformed, "Dimension 2: only 3D meshes are read", 3);
  expect_error(write_file("version3.mesh", cube_mesh(3)), ErrorKind::malformed,
               "MeshVersionFormatted 3", 1);
  expect_error(write_file("no_version.mesh", cube_mesh().substr(cube_mesh().find("Dimension"))),
               ErrorKind::malformed, "expected MeshVersionFormatted", 1);
  expect_error(write_file("no_dimension.mesh", replaced(cube_mesh(), "Dimension 3\n", "")),
               ErrorKind::malformed, "Vertices before Dimension", 3);
}

TEST(MeditErrors, NoVerticesOrNoFaces) {
  expect_error(write_file("no_vertices.mesh",
                          "MeshVersionFormatted 2\nDimension 3\nTriangles 1\n1 2 3 0\nEnd\n"),
               ErrorKind::malformed, "no Vertices");
  expect_error(
      write_file("no_faces.mesh",
                 "MeshVersionFormatted 2\nDimension 3\nVertices 1\n0 0 0 0\nEdges 0\nEnd\n"),
      ErrorKind::malformed, "no Triangles or Quadrilaterals");
  expect_error(
      write_file("zero_triangles.mesh",
                 "MeshVersionFormatted 2\nDimension 3\nVertices 1\n0 0 0 0\nTriangles 0\nEnd\n"),
      ErrorKind::malformed, "no Triangles or Quadrilaterals");
}
