// Unit tests of the surface mesh reader (OFF, OBJ, STL, PLY through OpenMesh): well-formed
// inputs come through whole and exact, non-manifold ones included; broken ones are errors with
// the documented kind and a message naming the file and the element or line, never a crash, a
// hang or a silently wrong mesh. Inputs are written by the tests into COLLARMESH_BINARY_DIR.
#include "readers.hpp"

#include "collarmesh/errors.hpp"
#include "collarmesh/surface_soup.hpp"

#include <gtest/gtest.h>

#include "test_support.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <random>
#include <sstream>
#include <string>
#include <vector>

namespace fs = std::filesystem;
using collarmesh::ErrorKind;
using collarmesh::InputError;
using collarmesh::Point3;
using collarmesh::SourceKind;
using collarmesh::SurfaceSoup;
using collarmesh::importers::read_surface_mesh;

namespace {

using collarmesh::test::write_file;

/// Little-endian bytes of binary formats.
void put_u32(std::string& s, std::uint32_t v) {
  for (int i = 0; i < 4; ++i)
    s += static_cast<char>((v >> (8 * i)) & 0xff);
}
void put_u32_be(std::string& s, std::uint32_t v) {
  for (int i = 3; i >= 0; --i)
    s += static_cast<char>((v >> (8 * i)) & 0xff);
}
std::uint32_t bits(float f) {
  std::uint32_t u;
  std::memcpy(&u, &f, 4);
  return u;
}
void put_f32(std::string& s, float f) {
  put_u32(s, bits(f));
}
void put_f32_be(std::string& s, float f) {
  put_u32_be(s, bits(f));
}

// The unit cube, its faces as quads (outward) and as triangles.
const std::vector<Point3> cube_points = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0},
                                         {0, 0, 1}, {1, 0, 1}, {1, 1, 1}, {0, 1, 1}};
const std::vector<std::vector<std::uint32_t>> cube_quads = {
    {0, 3, 2, 1}, {4, 5, 6, 7}, {0, 1, 5, 4}, {1, 2, 6, 5}, {2, 3, 7, 6}, {3, 0, 4, 7}};

std::vector<std::array<std::uint32_t, 3>> cube_triangles() {
  std::vector<std::array<std::uint32_t, 3>> t;
  for (const auto& q : cube_quads) {
    t.push_back({q[0], q[1], q[2]});
    t.push_back({q[0], q[2], q[3]});
  }
  return t;
}

std::string fmt_point(const Point3& p) {
  std::ostringstream s;
  s << p.x << " " << p.y << " " << p.z;
  return s.str();
}

std::string off_cube(const std::string& header = "OFF", const std::string& vertex_extra = "",
                     const std::string& face_extra = "") {
  std::string s = header + "\n8 6 12\n";
  for (const auto& p : cube_points)
    s += fmt_point(p) + vertex_extra + "\n";
  for (const auto& q : cube_quads) {
    s += "4";
    for (auto v : q)
      s += " " + std::to_string(v);
    s += face_extra + "\n";
  }
  return s;
}

/// The cube's vertices and faces, after the OFF header and counts lines.
std::string off_body() {
  std::string s = off_cube();
  return s.substr(s.find("8 6 12\n") + 7);
}

std::string ascii_stl(const std::string& solid = "cube") {
  std::string s = "solid " + solid + "\n";
  for (const auto& t : cube_triangles()) {
    s += "  facet normal 0 0 0\n    outer loop\n";
    for (auto v : t)
      s += "      vertex " + fmt_point(cube_points[v]) + "\n";
    s += "    endloop\n  endfacet\n";
  }
  return s + "endsolid " + solid + "\n";
}

std::string binary_stl(const std::vector<std::array<Point3, 3>>& triangles, std::uint32_t count,
                       const std::string& header = "collarmesh test binary STL") {
  std::string s = header;
  s.resize(80, ' ');
  put_u32(s, count);
  for (const auto& t : triangles) {
    for (int i = 0; i < 3; ++i)
      put_f32(s, 0);
    for (const auto& p : t) {
      put_f32(s, static_cast<float>(p.x));
      put_f32(s, static_cast<float>(p.y));
      put_f32(s, static_cast<float>(p.z));
    }
    s += std::string(2, '\0');
  }
  return s;
}

std::vector<std::array<Point3, 3>> cube_stl_triangles() {
  std::vector<std::array<Point3, 3>> t;
  for (const auto& tri : cube_triangles())
    t.push_back({cube_points[tri[0]], cube_points[tri[1]], cube_points[tri[2]]});
  return t;
}

std::string ply_header(const std::string& format, std::size_t nv, std::size_t nf,
                       const std::string& before_end = "") {
  return "ply\nformat " + format + " 1.0\ncomment made by collarmesh tests\nelement vertex " +
         std::to_string(nv) + "\nproperty float x\nproperty float y\nproperty float z\n" +
         "element face " + std::to_string(nf) + "\nproperty list uchar int vertex_indices\n" +
         before_end + "end_header\n";
}

std::string ascii_ply(std::size_t declared_faces = 6) {
  std::string s = ply_header("ascii", 8, declared_faces);
  for (const auto& p : cube_points)
    s += fmt_point(p) + "\n";
  for (const auto& q : cube_quads) {
    s += "4";
    for (auto v : q)
      s += " " + std::to_string(v);
    s += "\n";
  }
  return s;
}

std::string binary_ply(std::size_t declared_faces = 6, const std::string& before_end = "",
                       bool big_endian = false) {
  std::string s = ply_header(big_endian ? "binary_big_endian" : "binary_little_endian", 8,
                             declared_faces, before_end);
  for (const auto& p : cube_points)
    for (double c : {p.x, p.y, p.z}) {
      if (big_endian)
        put_f32_be(s, static_cast<float>(c));
      else
        put_f32(s, static_cast<float>(c));
    }
  for (const auto& q : cube_quads) {
    s += static_cast<char>(q.size());
    for (auto v : q) {
      if (big_endian)
        put_u32_be(s, v);
      else
        put_u32(s, v);
    }
  }
  return s;
}

std::string obj_cube_two_groups() {
  std::string s = "# cube in two groups\n";
  for (const auto& p : cube_points)
    s += "v " + fmt_point(p) + "\n";
  s += "vt 0 0\nvn 0 0 1\n";
  s += "g bottom_top\n";
  s += "f 1 4 3 2\n";         // line 13
  s += "f 5/1 6/1 7/1 8/1\n"; // line 14
  s += "o sides\n";
  s += "f 1//1 2//1 6//1 5//1\n"; // line 16
  s += "f 2/1/1 3/1/1 7/1/1 6/1/1\n";
  s += "f -6 -5 -1 -2\n"; // line 18: 3 4 8 7
  s += "f 4 1 5 8\n";     // line 19
  return s;
}

std::string random_bytes(std::size_t n, unsigned seed) {
  std::mt19937 rng(seed);
  std::string s(n, '\0');
  for (auto& c : s)
    c = static_cast<char>(rng() & 0xff);
  return s;
}

/// Runs the reader, expecting an InputError of `kind` whose message has `fragment`; `line` > 0
/// asks for that line, 0 for none, -1 for any.
void expect_error(const std::string& path, ErrorKind kind, const std::string& fragment,
                  long line = -1) {
  collarmesh::test::expect_read_error(read_surface_mesh, path, kind, fragment, line);
}

void expect_cube_quads(const SurfaceSoup& soup, const std::string& format) {
  EXPECT_EQ(soup.format, format);
  EXPECT_FALSE(soup.is_plc);
  EXPECT_TRUE(soup.expects_volume);
  EXPECT_FALSE(soup.keeps_isolated_points);
  ASSERT_EQ(soup.points.size(), cube_points.size());
  for (std::size_t i = 0; i < cube_points.size(); ++i)
    EXPECT_EQ(soup.points[i], cube_points[i]) << i;
  ASSERT_EQ(soup.polygons.size(), cube_quads.size());
  for (std::size_t f = 0; f < cube_quads.size(); ++f) {
    ASSERT_EQ(soup.polygons[f].loops.size(), 1u);
    EXPECT_EQ(soup.polygons[f].loops[0], cube_quads[f]) << "face " << f;
    EXPECT_EQ(soup.polygons[f].marker, 0);
  }
}

/// Every polygon of an STL cube is one of the cube's triangles, over welded points.
void expect_stl_cube(const SurfaceSoup& soup) {
  EXPECT_EQ(soup.format, "stl");
  ASSERT_EQ(soup.points.size(), 8u);
  for (const auto& p : soup.points)
    EXPECT_NE(std::find(cube_points.begin(), cube_points.end(), p), cube_points.end());
  auto tris = cube_stl_triangles();
  ASSERT_EQ(soup.polygons.size(), tris.size());
  for (std::size_t f = 0; f < tris.size(); ++f) {
    ASSERT_EQ(soup.polygons[f].loops.size(), 1u);
    const auto& loop = soup.polygons[f].loops[0];
    ASSERT_EQ(loop.size(), 3u);
    for (int k = 0; k < 3; ++k)
      EXPECT_EQ(soup.points[loop[k]], tris[f][k]) << "triangle " << f;
    EXPECT_EQ(soup.polygons[f].source, -1);
  }
  EXPECT_TRUE(soup.sources.empty());
}

/// Edges used by three faces or more.
std::size_t complex_edges(const SurfaceSoup& soup) {
  std::map<std::pair<std::uint32_t, std::uint32_t>, int> uses;
  for (const auto& poly : soup.polygons) {
    const auto& l = poly.loops[0];
    for (std::size_t i = 0; i < l.size(); ++i) {
      auto a = l[i], b = l[(i + 1) % l.size()];
      ++uses[{std::min(a, b), std::max(a, b)}];
    }
  }
  return static_cast<std::size_t>(
      std::count_if(uses.begin(), uses.end(), [](const auto& u) { return u.second >= 3; }));
}

} // namespace

// --- well-formed inputs ----------------------------------------------------------------------

TEST(SurfaceMeshOff, CubeOfQuadsComesThroughExactly) {
  auto path = write_file("cube.off", off_cube());
  SurfaceSoup soup = read_surface_mesh(path);
  expect_cube_quads(soup, "off");
  EXPECT_EQ(soup.file, path);
  EXPECT_TRUE(soup.sources.empty());
  for (std::size_t f = 0; f < soup.polygons.size(); ++f) {
    EXPECT_EQ(soup.polygons[f].source, -1);
    EXPECT_EQ(soup.polygons[f].line, static_cast<long>(11 + f)); // faces start at line 11
  }
}

TEST(SurfaceMeshOff, ColouredCoff) {
  auto path = write_file("cube_coff.off", off_cube("COFF", " 255 0 0 255", " 0 0 255 255"));
  expect_cube_quads(read_surface_mesh(path), "off");
}

TEST(SurfaceMeshOff, CoffWithFloatColoursAndNoFinalNewline) {
  std::string s = off_cube("COFF", " 0.5 0.5 0.5 1.0", " 0.1 0.2 0.3");
  s.pop_back();
  expect_cube_quads(read_surface_mesh(write_file("cube_coff_noeol.off", s)), "off");
}

TEST(SurfaceMeshOff, NoffWithNormals) {
  auto path = write_file("cube_noff.off", off_cube("NOFF", " 0 0 1"));
  expect_cube_quads(read_surface_mesh(path), "off");
}

TEST(SurfaceMeshOff, CnoffWithNormalsAndColours) {
  auto path = write_file("cube_cnoff.off", off_cube("CNOFF", " 0 0 1 10 20 30"));
  expect_cube_quads(read_surface_mesh(path), "off");
}

TEST(SurfaceMeshOff, BinaryOff) {
  std::string s = "OFF BINARY\n";
  put_u32(s, 8);
  put_u32(s, 6);
  put_u32(s, 0);
  for (const auto& p : cube_points)
    for (double c : {p.x, p.y, p.z})
      put_f32(s, static_cast<float>(c));
  std::string geomview = s;
  for (const auto& q : cube_quads) {
    put_u32(s, 4);
    for (auto v : q)
      put_u32(s, v);
    put_u32(geomview, 4);
    for (auto v : q)
      put_u32(geomview, v);
    put_u32(geomview, 0); // Geomview's colour count, which OpenMesh does not read
  }
  expect_cube_quads(read_surface_mesh(write_file("cube_binary.off", s)), "off");
  expect_error(write_file("cube_binary_geomview.off", geomview), ErrorKind::malformed,
               "face 1: 0 vertices: OpenMesh's binary OFF reader expects no colour count", 0);
  expect_error(write_file("cube_binary_truncated.off", s.substr(0, s.size() - 6)),
               ErrorKind::malformed, "face 5: unexpected end of file", 0);
  expect_error(write_file("cube_binary_trailing.off", s + "xyz"), ErrorKind::malformed,
               "3 bytes after the 6 faces", 0);
}

TEST(SurfaceMeshOff, QuadsAndPentagonsAreKeptWhole) {
  // A pyramid on a pentagon.
  std::string s = "OFF\n6 6 0\n"
                  "1 0 0\n0.25 1 0\n-1 0.5 0\n-1 -0.5 0\n0.25 -1 0\n0 0 2\n"
                  "5 4 3 2 1 0\n3 0 1 5\n3 1 2 5\n3 2 3 5\n3 3 4 5\n3 4 0 5\n";
  SurfaceSoup soup = read_surface_mesh(write_file("pentagon_pyramid.off", s));
  ASSERT_EQ(soup.polygons.size(), 6u);
  EXPECT_EQ(soup.polygons[0].loops[0], (std::vector<std::uint32_t>{4, 3, 2, 1, 0}));
  EXPECT_EQ(soup.points[1], (Point3{0.25, 1, 0}));
}

TEST(SurfaceMeshOff, TwoCubesSharingAFaceComeThroughWhole) {
  // Two unit cubes side by side, the face between them given once: its four edges each have
  // three faces. A halfedge mesh would refuse some faces; the soup must keep all 11.
  std::string s = "OFF\n12 11 0\n";
  for (int x = 0; x <= 2; ++x)
    for (int y = 0; y <= 1; ++y)
      for (int z = 0; z <= 1; ++z)
        s += std::to_string(x) + " " + std::to_string(y) + " " + std::to_string(z) + "\n";
  auto v = [](int x, int y, int z) { return std::to_string(x * 4 + y * 2 + z); };
  auto quad = [&](std::array<std::string, 4> q) {
    return "4 " + q[0] + " " + q[1] + " " + q[2] + " " + q[3] + "\n";
  };
  s += quad({v(0, 0, 0), v(0, 0, 1), v(0, 1, 1), v(0, 1, 0)}); // x = 0
  s += quad({v(1, 0, 0), v(1, 1, 0), v(1, 1, 1), v(1, 0, 1)}); // x = 1, shared
  s += quad({v(2, 0, 0), v(2, 1, 0), v(2, 1, 1), v(2, 0, 1)}); // x = 2
  for (int x = 0; x < 2; ++x) {
    s += quad({v(x, 0, 0), v(x + 1, 0, 0), v(x + 1, 0, 1), v(x, 0, 1)}); // y = 0
    s += quad({v(x, 1, 0), v(x, 1, 1), v(x + 1, 1, 1), v(x + 1, 1, 0)}); // y = 1
    s += quad({v(x, 0, 0), v(x, 1, 0), v(x + 1, 1, 0), v(x + 1, 0, 0)}); // z = 0
    s += quad({v(x, 0, 1), v(x + 1, 0, 1), v(x + 1, 1, 1), v(x, 1, 1)}); // z = 1
  }
  SurfaceSoup soup = read_surface_mesh(write_file("two_cubes.off", s));
  EXPECT_EQ(soup.points.size(), 12u);
  EXPECT_EQ(soup.polygons.size(), 11u);
  EXPECT_EQ(complex_edges(soup), 4u);
}

TEST(SurfaceMeshOff, RepeatedVertexInAFaceIsKeptAndNoted) {
  std::string s = off_cube();
  s.replace(s.find("4 2 3 7 6"), 9, "5 2 3 7 3 6");
  SurfaceSoup soup = read_surface_mesh(write_file("repeated_vertex.off", s));
  ASSERT_EQ(soup.polygons.size(), 6u);
  EXPECT_EQ(soup.polygons[4].loops[0], (std::vector<std::uint32_t>{2, 3, 7, 3, 6}));
  bool noted = false;
  for (const auto& n : soup.notes)
    noted |= n.find("list a vertex twice") != std::string::npos;
  EXPECT_TRUE(noted);
}

TEST(SurfaceMeshObj, CubeInTwoGroups) {
  auto path = write_file("cube_groups.obj", obj_cube_two_groups());
  SurfaceSoup soup = read_surface_mesh(path);
  expect_cube_quads(soup, "obj");
  ASSERT_EQ(soup.sources.size(), 2u);
  EXPECT_EQ(soup.sources[0].kind, SourceKind::obj_group);
  EXPECT_EQ(soup.sources[0].name, "bottom_top");
  EXPECT_EQ(soup.sources[1].kind, SourceKind::obj_group);
  EXPECT_EQ(soup.sources[1].name, "sides");
  std::vector<int> group = {0, 0, 1, 1, 1, 1};
  std::vector<long> line = {13, 14, 16, 17, 18, 19};
  for (std::size_t f = 0; f < 6; ++f) {
    EXPECT_EQ(soup.polygons[f].source, group[f]) << f;
    EXPECT_EQ(soup.polygons[f].line, line[f]) << f;
  }
}

TEST(SurfaceMeshObj, FacesBeforeAnyGroupAreInTheDefaultGroup) {
  std::string s =
      "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 3 2\ng side\nf 1 2 4\nf 2 3 4\ng\nf 3 1 4\n";
  SurfaceSoup soup = read_surface_mesh(write_file("tetra_groups.obj", s));
  ASSERT_EQ(soup.sources.size(), 2u);
  EXPECT_EQ(soup.sources[0].name, "default");
  EXPECT_EQ(soup.sources[1].name, "side");
  ASSERT_EQ(soup.polygons.size(), 4u);
  EXPECT_EQ(soup.polygons[0].source, 0);
  EXPECT_EQ(soup.polygons[1].source, 1);
  EXPECT_EQ(soup.polygons[2].source, 1);
  EXPECT_EQ(soup.polygons[3].source, 0);
}

TEST(SurfaceMeshObj, CoordinatesAreOpenMeshFloats) {
  // OpenMesh's readers keep coordinates as floats: documented here, and noted in the soup.
  std::string s = "v 0.1 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n";
  SurfaceSoup soup = read_surface_mesh(write_file("float.obj", s));
  ASSERT_EQ(soup.points.size(), 3u);
  EXPECT_EQ(soup.points[0].x, static_cast<double>(0.1f));
  bool noted = false;
  for (const auto& n : soup.notes)
    noted |= n.find("32-bit floats") != std::string::npos;
  EXPECT_TRUE(noted);
}

TEST(SurfaceMeshStl, AsciiCube) {
  expect_stl_cube(read_surface_mesh(write_file("cube_ascii.stl", ascii_stl())));
}

TEST(SurfaceMeshStl, BinaryCube) {
  auto t = cube_stl_triangles();
  expect_stl_cube(read_surface_mesh(write_file("cube_binary.stl", binary_stl(t, 12))));
}

TEST(SurfaceMeshStl, BinaryWhoseHeaderStartsWithSolidIsReadAsBinary) {
  auto t = cube_stl_triangles();
  expect_stl_cube(
      read_surface_mesh(write_file("cube_binary_solid.stl", binary_stl(t, 12, "solid cube"))));
}

TEST(SurfaceMeshStl, DegenerateTriangleIsNotedAndTheOthersKeepTheirNumber) {
  auto t = cube_stl_triangles();
  t.insert(t.begin() + 3, {Point3{0, 0, 0}, Point3{0, 0, 0}, Point3{1, 1, 1}});
  SurfaceSoup soup = read_surface_mesh(write_file("degenerate.stl", binary_stl(t, 13)));
  ASSERT_EQ(soup.polygons.size(), 12u);
  ASSERT_EQ(soup.sources.size(), 12u);
  for (std::size_t f = 0; f < 12; ++f) {
    ASSERT_EQ(soup.polygons[f].source, static_cast<int>(f));
    EXPECT_EQ(soup.sources[f].kind, SourceKind::mesh_face);
    EXPECT_EQ(soup.sources[f].id, static_cast<std::int64_t>(f < 3 ? f : f + 1));
  }
  bool noted = false;
  for (const auto& n : soup.notes)
    noted |= n.find("triangle 3") != std::string::npos;
  EXPECT_TRUE(noted);
}

TEST(SurfaceMeshPly, AsciiCube) {
  SurfaceSoup soup = read_surface_mesh(write_file("cube_ascii.ply", ascii_ply()));
  expect_cube_quads(soup, "ply");
  for (std::size_t f = 0; f < soup.polygons.size(); ++f)
    EXPECT_EQ(soup.polygons[f].line, static_cast<long>(19 + f)); // 10 header lines, 8 vertices
}

TEST(SurfaceMeshPly, BinaryLittleEndianCube) {
  expect_cube_quads(read_surface_mesh(write_file("cube_binary.ply", binary_ply())), "ply");
}

TEST(SurfaceMeshPly, BinaryBigEndianCube) {
  expect_cube_quads(read_surface_mesh(write_file("cube_binary_be.ply", binary_ply(6, "", true))),
                    "ply");
}

TEST(SurfaceMeshPly, BinaryWithACommentRightBeforeEndHeader) {
  // OpenMesh's reader finds the data 12 bytes past the token before end_header: a comment
  // there put it one byte off. The reader hands it a plain header.
  auto path =
      write_file("cube_binary_comment.ply", binary_ply(6, "comment last words\nobj_info x\n"));
  expect_cube_quads(read_surface_mesh(path), "ply");
}

TEST(SurfaceMeshPly, NormalsColoursCustomPropertiesAndATrailingElement) {
  // Double coordinates, normals, colours, a custom property, face colour and flags, and an
  // edge element after the faces: all read past, coordinates kept (as floats).
  auto header = [](const std::string& format) {
    return "ply\nformat " + format +
           " 1.0\nelement vertex 8\nproperty double x\nproperty double y\n"
           "property double z\nproperty float nx\nproperty float ny\nproperty float nz\n"
           "property uchar red\nproperty uchar green\nproperty uchar blue\nproperty float quality\n"
           "element face 6\nproperty list uchar int vertex_indices\nproperty uchar red\nproperty "
           "int flags\n"
           "element edge 1\nproperty int vertex1\nproperty int vertex2\nend_header\n";
  };
  std::string a = header("ascii");
  for (const auto& p : cube_points)
    a += fmt_point(p) + " 0 0 1 10 20 30 0.5\n";
  for (const auto& q : cube_quads) {
    a += "4";
    for (auto v : q)
      a += " " + std::to_string(v);
    a += " 200 7\n";
  }
  a += "0 1\n";
  expect_cube_quads(read_surface_mesh(write_file("rich_ascii.ply", a)), "ply");

  std::string b = header("binary_little_endian");
  auto put_f64 = [&](double d) {
    std::uint64_t u;
    std::memcpy(&u, &d, 8);
    put_u32(b, static_cast<std::uint32_t>(u));
    put_u32(b, static_cast<std::uint32_t>(u >> 32));
  };
  for (const auto& p : cube_points) {
    put_f64(p.x);
    put_f64(p.y);
    put_f64(p.z);
    for (float n : {0.f, 0.f, 1.f})
      put_f32(b, n);
    b += "\x0a\x14\x1e";
    put_f32(b, 0.5f);
  }
  for (const auto& q : cube_quads) {
    b += '\x04';
    for (auto v : q)
      put_u32(b, v);
    b += '\xc8';
    put_u32(b, 7);
  }
  put_u32(b, 0);
  put_u32(b, 1);
  expect_cube_quads(read_surface_mesh(write_file("rich_binary.ply", b)), "ply");
}

TEST(SurfaceMeshAll, WindowsLineEnds) {
  auto crlf = [](const std::string& s) {
    std::string out;
    for (char c : s)
      out += c == '\n' ? std::string("\r\n") : std::string(1, c);
    return out;
  };
  expect_cube_quads(read_surface_mesh(write_file("crlf.off", crlf(off_cube()))), "off");
  expect_cube_quads(read_surface_mesh(write_file("crlf.obj", crlf(obj_cube_two_groups()))), "obj");
  expect_cube_quads(read_surface_mesh(write_file("crlf.ply", crlf(ascii_ply()))), "ply");
  expect_stl_cube(read_surface_mesh(write_file("crlf.stl", crlf(ascii_stl()))));
}

TEST(SurfaceMeshAll, UpperCaseExtensions) {
  expect_cube_quads(read_surface_mesh(write_file("CUBE.OFF", off_cube())), "off");
  expect_cube_quads(read_surface_mesh(write_file("CUBE.OBJ", obj_cube_two_groups())), "obj");
  expect_cube_quads(read_surface_mesh(write_file("CUBE.PLY", binary_ply())), "ply");
  expect_stl_cube(read_surface_mesh(write_file("CUBE.STL", binary_stl(cube_stl_triangles(), 12))));
}

// --- broken inputs ---------------------------------------------------------------------------

TEST(SurfaceMeshErrors, MissingFileIsUnreadable) {
  expect_error(collarmesh::test::scratch_dir() + "/no_such_file.off", ErrorKind::unreadable,
               "no such file", 0);
  expect_error(collarmesh::test::scratch_dir() + "/no_such_file.stl", ErrorKind::unreadable,
               "no such file", 0);
}

TEST(SurfaceMeshErrors, DirectoryAndUnknownExtensionAreUnreadable) {
  fs::create_directories(collarmesh::test::scratch_dir() + "/a_directory.off");
  expect_error(collarmesh::test::scratch_dir() + "/a_directory.off", ErrorKind::unreadable,
               "directory", 0);
  expect_error(write_file("cube.xyz", off_cube()), ErrorKind::unreadable, "not a surface mesh", 0);
}

TEST(SurfaceMeshErrors, EmptyFiles) {
  for (const char* ext : {"off", "obj", "stl", "ply"}) {
    expect_error(write_file(std::string("empty.") + ext, ""), ErrorKind::malformed, "empty file",
                 0);
    expect_error(write_file(std::string("blank.") + ext, "\n  \n\t\n"), ErrorKind::malformed,
                 "empty file", 0);
  }
}

TEST(SurfaceMeshErrors, RandomBytes) {
  for (const char* ext : {"off", "obj", "stl", "ply"})
    for (unsigned seed = 1; seed <= 20; ++seed) {
      auto path = write_file(std::string("garbage.") + ext, random_bytes(100 + 97 * seed, seed));
      expect_error(path, ErrorKind::malformed, "");
    }
}

TEST(SurfaceMeshErrors, RandomBytesAfterAValidHeader) {
  for (unsigned seed = 1; seed <= 20; ++seed) {
    expect_error(write_file("garbage_body.off", "OFF\n8 6 0\n" + random_bytes(300, seed)),
                 ErrorKind::malformed, "");
    expect_error(write_file("garbage_body.ply", ply_header("binary_little_endian", 8, 6) +
                                                    random_bytes(50 + seed, seed)),
                 ErrorKind::malformed, "");
    expect_error(
        write_file("garbage_body_ascii.ply", ply_header("ascii", 8, 6) + random_bytes(300, seed)),
        ErrorKind::malformed, "");
    expect_error(write_file("garbage_body.stl", "solid x\n" + random_bytes(300, seed)),
                 ErrorKind::malformed, "");
  }
}

TEST(SurfaceMeshErrors, OffTruncatedInTheFaces) {
  std::string s = off_cube();
  s.resize(s.find("4 2 3 7 6"));
  expect_error(write_file("truncated_faces.off", s), ErrorKind::malformed,
               "face 4: unexpected end of file");
}

TEST(SurfaceMeshErrors, OffTruncatedInTheVertices) {
  std::string s = off_cube();
  s.resize(s.find("1 1 1\n"));
  expect_error(write_file("truncated_vertices.off", s), ErrorKind::malformed,
               "vertex 6: unexpected end of file");
}

TEST(SurfaceMeshErrors, OffDeclaresMoreFacesThanItHas) {
  std::string s = off_cube();
  s.replace(s.find("8 6 12"), 6, "8 9 12");
  expect_error(write_file("more_faces.off", s), ErrorKind::malformed,
               "declares 8 vertices and 9 faces");
}

TEST(SurfaceMeshErrors, OffDeclaresMoreVerticesThanItHas) {
  std::string s = off_cube();
  s.replace(s.find("8 6 12"), 6, "9 6 12");
  expect_error(write_file("more_vertices.off", s), ErrorKind::malformed,
               "declares 9 vertices and 6 faces");
}

TEST(SurfaceMeshErrors, OffDeclaresFewerFacesThanItHas) {
  std::string s = off_cube();
  s.replace(s.find("8 6 12"), 6, "8 5 12");
  expect_error(write_file("fewer_faces.off", s), ErrorKind::malformed, "after the 5 faces", 16);
}

TEST(SurfaceMeshErrors, OffHugeFaceCountIsAnErrorNotAHang) {
  std::string s = off_cube();
  s.replace(s.find("8 6 12"), 6, "8 4000000000 12");
  expect_error(write_file("huge_faces.off", s), ErrorKind::malformed, "4000000000 faces");
  std::string t = off_cube();
  t.replace(t.find("4 2 3 7 6"), 9, "4000000000 2 3 7 6");
  expect_error(write_file("huge_face.off", t), ErrorKind::malformed,
               "face 4: unexpected end of file");
}

TEST(SurfaceMeshErrors, OffNanAndInfCoordinates) {
  std::string s = off_cube();
  s.replace(s.find("1 1 1\n"), 5, "1 nan 1");
  expect_error(write_file("nan.off", s), ErrorKind::malformed,
               "vertex 6: OpenMesh's OFF reader cannot read 'nan'", 9);
  s = off_cube();
  s.replace(s.find("1 1 1\n"), 5, "1 1 -inf");
  expect_error(write_file("inf.off", s), ErrorKind::malformed, "'-inf'", 9);
  s = off_cube();
  s.replace(s.find("1 1 1\n"), 5, "1 1 1e999");
  expect_error(write_file("overflow.off", s), ErrorKind::malformed, "vertex 6", 9);
}

TEST(SurfaceMeshErrors, OffVertexIndexOutOfRange) {
  std::string s = off_cube();
  s.replace(s.find("4 2 3 7 6"), 9, "4 2 3 70 6");
  expect_error(write_file("out_of_range.off", s), ErrorKind::malformed,
               "face 4: vertex index 70 out of range (8 vertices)", 15);
  s = off_cube();
  s.replace(s.find("4 2 3 7 6"), 9, "4 2 3 -1 6");
  expect_error(write_file("negative.off", s), ErrorKind::malformed,
               "face 4: vertex index -1 out of range", 15);
}

TEST(SurfaceMeshErrors, OffGarbageIndexAndShortFaces) {
  std::string s = off_cube();
  s.replace(s.find("4 2 3 7 6"), 9, "4 2 3 x 6");
  expect_error(write_file("garbage_index.off", s), ErrorKind::malformed,
               "face 4: OpenMesh's OFF reader cannot read 'x'", 15);
  s = off_cube();
  s.replace(s.find("4 2 3 7 6"), 9, "2 2 3");
  expect_error(write_file("two_vertex_face.off", s), ErrorKind::malformed, "face 4: 2 vertices",
               15);
  s = off_cube();
  s.replace(s.find("4 2 3 7 6"), 9, "3 2 3 3");
  expect_error(write_file("degenerate_face.off", s), ErrorKind::malformed,
               "face 4: only 2 distinct vertices", 15);
}

TEST(SurfaceMeshErrors, OffWhatOpenMeshCannotRead) {
  expect_error(write_file("comment.off", "OFF\n# made by hand\n8 6 0\n" + off_body()),
               ErrorKind::malformed, "does not allow comments", 2);
  expect_error(write_file("counts_on_header.off", "OFF 8 6 0\n" + off_body()), ErrorKind::malformed,
               "counts must be on the line after", 1);
  expect_error(write_file("four_d.off", "4OFF\n1 1 0\n0 0 0 1\n3 0 0 0\n"), ErrorKind::malformed,
               "only 3D points", 1);
  expect_error(write_file("not_off.off", "PLY\n8 6 0\n"), ErrorKind::malformed, "not an OFF file",
               1);
  expect_error(write_file("two_counts.off", "OFF\n8 6\n" + off_body()), ErrorKind::malformed,
               "expected the vertex, face and edge counts", 2);
  // Face colours in a plain OFF: OpenMesh would read them as the next face.
  expect_error(write_file("face_colours.off", off_cube("OFF", "", " 255 0 0")),
               ErrorKind::malformed, "face 0: '255' after its 4 vertex indices", 11);
}

TEST(SurfaceMeshErrors, ObjBroken) {
  std::string good = obj_cube_two_groups();
  auto with = [&](const std::string& from, const std::string& to) {
    std::string s = good;
    s.replace(s.find(from), from.size(), to);
    return s;
  };
  expect_error(write_file("nan.obj", with("v 1 1 1", "v 1 nan 1")), ErrorKind::malformed,
               "vertex 6: coordinate 'nan'", 8);
  expect_error(write_file("short_v.obj", with("v 1 1 1", "v 1 1")), ErrorKind::malformed,
               "vertex 6: needs three coordinates", 8);
  expect_error(write_file("out_of_range.obj", with("f 4 1 5 8", "f 4 1 5 80")),
               ErrorKind::malformed, "face 5: vertex index 80 out of range (8 vertices", 19);
  expect_error(write_file("zero.obj", with("f 4 1 5 8", "f 4 1 5 0")), ErrorKind::malformed,
               "face 5: vertex index 0 out of range", 19);
  expect_error(write_file("relative_out.obj", with("f -6 -5 -1 -2", "f -6 -5 -1 -20")),
               ErrorKind::malformed, "face 4: vertex index -20 out of range", 18);
  expect_error(write_file("two.obj", with("f 4 1 5 8", "f 4 1")), ErrorKind::malformed,
               "face 5: 2 vertices", 19);
  expect_error(write_file("degenerate.obj", with("f 4 1 5 8", "f 4 1 4")), ErrorKind::malformed,
               "face 5: only 2 distinct", 19);
  expect_error(write_file("garbage_index.obj", with("f 4 1 5 8", "f 4 1 x 8")),
               ErrorKind::malformed, "'x' is not a vertex index", 19);
  expect_error(write_file("no_index.obj", with("f 4 1 5 8", "f 4 1 5 /1/1")), ErrorKind::malformed,
               "'/1/1' is not a vertex index", 19);
  expect_error(write_file("no_faces.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\n"), ErrorKind::malformed,
               "no faces");
  expect_error(write_file("mangled_f.obj", with("f 4 1 5 8", "f#4 1 5 8")), ErrorKind::malformed,
               "unknown OBJ statement 'f#4'", 19);
  expect_error(write_file("split_f.obj", with("f 4 1 5 8", "f 4 1 5\n8")), ErrorKind::malformed,
               "unknown OBJ statement '8'", 20);
  std::string truncated = good.substr(0, good.find("f 4 1 5 8") + 5);
  expect_error(write_file("truncated.obj", truncated), ErrorKind::malformed, "face 5: 2 vertices",
               19);
}

TEST(SurfaceMeshErrors, StlBroken) {
  std::string ascii = ascii_stl();
  expect_error(write_file("truncated_ascii.stl", ascii.substr(0, ascii.size() - 150)),
               ErrorKind::malformed, "ends without 'endsolid'");
  expect_error(write_file("cut_in_triangle.stl", ascii.substr(0, ascii.find("endloop", 300))),
               ErrorKind::malformed, "");
  std::string nan = ascii;
  nan.replace(nan.find("vertex 1 1 1"), 12, "vertex 1 nan 1");
  expect_error(write_file("nan_ascii.stl", nan), ErrorKind::malformed,
               "coordinate 'nan' is not a finite number");
  expect_error(write_file("outer_solid.stl", ascii_stl("outer_shell")), ErrorKind::malformed,
               "containing 'outer'", 1);
  std::string missing = ascii;
  auto at = missing.find("      vertex", 100);
  missing.erase(at, missing.find('\n', at) + 1 - at);
  expect_error(write_file("missing_vertex.stl", missing), ErrorKind::malformed,
               "expected 'vertex x y z'");

  auto t = cube_stl_triangles();
  std::string bin = binary_stl(t, 12);
  expect_error(write_file("truncated_binary.stl", bin.substr(0, bin.size() - 20)),
               ErrorKind::malformed, "declares 12 triangles");
  expect_error(write_file("forged_count.stl", binary_stl(t, 4000000000u)), ErrorKind::malformed,
               "declares 4000000000 triangles", 0);
  expect_error(write_file("forged_count_solid.stl", binary_stl(t, 4000000000u, "solid forged")),
               ErrorKind::malformed, "declares 4000000000 triangles", 0);
  expect_error(write_file("short.stl", std::string(40, '\x01')), ErrorKind::malformed, "too short");
  auto nan_t = t;
  nan_t[5][1].y = std::nan("");
  expect_error(write_file("nan_binary.stl", binary_stl(nan_t, 12)), ErrorKind::malformed,
               "triangle 5: corner 2 is not finite", 0);
  expect_error(write_file("no_triangles.stl", binary_stl({}, 0)), ErrorKind::malformed, "no faces");
}

TEST(SurfaceMeshErrors, PlyBroken) {
  std::string a = ascii_ply();
  expect_error(write_file("truncated_ascii.ply", a.substr(0, a.size() - 12)), ErrorKind::malformed,
               "face 4: unexpected end of file", 23);
  expect_error(write_file("more_faces_ascii.ply", ascii_ply(9)), ErrorKind::malformed,
               "declares 8 vertices and 9 faces");
  expect_error(write_file("fewer_faces_ascii.ply", ascii_ply(5)), ErrorKind::malformed,
               "after the 5 faces");
  std::string nan = a;
  nan.replace(nan.find("1 1 1\n"), 5, "1 nan 1");
  expect_error(write_file("nan_ascii.ply", nan), ErrorKind::malformed,
               "vertex 6: OpenMesh's PLY reader cannot read 'nan'", 17);
  std::string oor = a;
  oor.replace(oor.find("4 2 3 7 6"), 9, "4 2 3 70 6");
  expect_error(write_file("out_of_range.ply", oor), ErrorKind::malformed,
               "face 4: vertex index 70 out of range", 23);

  std::string b = binary_ply();
  expect_error(write_file("truncated_binary.ply", b.substr(0, b.size() - 10)), ErrorKind::malformed,
               "face 5: unexpected end of file", 0);
  expect_error(write_file("more_faces_binary.ply", binary_ply(9)), ErrorKind::malformed,
               "face 6: unexpected end of file");
  expect_error(write_file("huge_faces_binary.ply", binary_ply(4000000000u)), ErrorKind::malformed,
               "4000000000 faces");
  expect_error(write_file("fewer_faces_binary.ply", binary_ply(5)), ErrorKind::malformed,
               "bytes after the 5 faces");
  std::string bnan = b;
  float qnan = std::nanf("");
  std::memcpy(&bnan[b.find("end_header\n") + 11 + 3 * 12], &qnan, 4); // vertex 3's x
  expect_error(write_file("nan_binary.ply", bnan), ErrorKind::malformed,
               "vertex 3: coordinate is not finite", 0);
}

TEST(SurfaceMeshErrors, PlyHeadersOpenMeshWouldHangOrCrashOn) {
  // Without end_header OpenMesh's header loop never ends; a property before any element
  // crashes it.
  expect_error(write_file("header_truncated.ply",
                          "ply\nformat ascii 1.0\nelement vertex 8\nproperty float x\n"),
               ErrorKind::malformed, "no end_header", 4);
  expect_error(
      write_file("property_first.ply",
                 "ply\nformat ascii 1.0\nproperty float x\nelement vertex 8\nend_header\n"),
      ErrorKind::malformed, "a property before any element", 3);
  expect_error(
      write_file(
          "no_z.ply",
          "ply\nformat binary_little_endian 1.0\nelement vertex 1\nproperty float x\n"
          "property float y\nelement face 0\nproperty list uchar int vertex_indices\nend_header\n"),
      ErrorKind::malformed, "needs properties x, y and z", 3);
  expect_error(write_file("empty_element.ply",
                          "ply\nformat ascii 1.0\nelement junk 4000000000\nelement vertex 0\n"
                          "property float x\nproperty float y\nproperty float z\nend_header\n"),
               ErrorKind::malformed, "no properties", 3);
  expect_error(write_file("not_ply.ply", "PLX\nformat ascii 1.0\n"), ErrorKind::malformed,
               "not a PLY file", 1);
  expect_error(write_file("bad_format.ply", "ply\nformat binary 1.0\nend_header\n"),
               ErrorKind::malformed, "unknown PLY format", 2);
  std::string h = ply_header("ascii", 8, 6);
  h.replace(h.find("uchar int"), 9, "uint32 int");
  expect_error(
      write_file("list_uint32.ply", h + ascii_ply().substr(ply_header("ascii", 8, 6).size())),
      ErrorKind::malformed,
      "OpenMesh's PLY reader failed: Unsupported Index type for property list: uint32");
}

// --- the corpus ------------------------------------------------------------------------------

namespace {
fs::path corpus_cgal() {
  return fs::path(COLLARMESH_CORPUS) / "cgal";
}

/// The vertex and face counts an OFF file's header declares.
std::pair<std::size_t, std::size_t> off_counts(const fs::path& p) {
  std::ifstream in(p);
  std::string header;
  std::getline(in, header);
  std::size_t nv = 0, nf = 0;
  in >> nv >> nf;
  return {nv, nf};
}
} // namespace

TEST(SurfaceMeshCorpus, EveryCgalOffReadsWithItsHeaderCounts) {
  if (!fs::is_directory(corpus_cgal())) GTEST_SKIP() << "corpus not found: " << corpus_cgal();
  std::size_t files = 0;
  for (const auto& entry : fs::directory_iterator(corpus_cgal())) {
    if (entry.path().extension() != ".off") continue;
    ++files;
    SCOPED_TRACE(entry.path().string());
    SurfaceSoup soup = read_surface_mesh(entry.path().string());
    auto [nv, nf] = off_counts(entry.path());
    EXPECT_EQ(soup.points.size(), nv);
    EXPECT_EQ(soup.polygons.size(), nf);
  }
  EXPECT_GT(files, 0u);
}

TEST(SurfaceMeshCorpus, CubesOffIsNonManifoldAndWhole) {
  auto path = corpus_cgal() / "cubes.off";
  if (!fs::exists(path)) GTEST_SKIP() << "corpus file not found: " << path;
  SurfaceSoup soup = read_surface_mesh(path.string());
  EXPECT_EQ(soup.points.size(), 14u);
  EXPECT_EQ(soup.polygons.size(), 24u);
  EXPECT_GT(complex_edges(soup), 0u);
}

TEST(SurfaceMeshCorpus, SpherePlyAndStl) {
  for (const char* name : {"sphere.ply", "sphere.stl"}) {
    auto path = corpus_cgal() / name;
    if (!fs::exists(path)) GTEST_SKIP() << "corpus file not found: " << path;
    SCOPED_TRACE(name);
    SurfaceSoup soup = read_surface_mesh(path.string());
    EXPECT_EQ(soup.polygons.size(), 320u);
    EXPECT_EQ(soup.points.size(), 162u);
  }
}
