// Tests of the verify stage's mesh check (mesh_check.hpp) and of the tetrahedral mesh readers it
// judges other meshers' output with: Delaunay against a brute force of the exact predicate,
// conformity that sees a missing tetrahedron, quality and grading on a cube.
#include "collarmesh/delaunay.hpp"
#include "collarmesh/mesh_check.hpp"

#include "plc_support.hpp"
#include "readers.hpp"
#include "test_support.hpp"

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <gtest/gtest.h>

#include <random>

using namespace collarmesh;
using namespace collarmesh::test;

namespace {

using K = CGAL::Exact_predicates_inexact_constructions_kernel;

std::vector<std::vector<std::array<PointId, 3>>> triangles_of(const Analyzed& a) {
  std::vector<std::vector<std::array<PointId, 3>>> t;
  for (const auto& f : a.tri)
    t.push_back(f.triangles);
  return t;
}

// The Delaunay tetrahedralization of `points` through the project's Delaunay layer.
TetMesh delaunay_mesh(const std::vector<Point3>& points) {
  delaunay::Delaunay dt;
  std::vector<delaunay::VertexInfo> infos(points.size());
  const auto ids = dt.insert_many(points, infos);
  TetMesh m;
  m.points.resize(dt.size());
  for (std::size_t i = 0; i < points.size(); ++i)
    m.points[ids[i]] = points[i];
  for (const auto& c : dt.cells())
    m.tets.push_back({c[0], c[1], c[2], c[3]});
  return m;
}

// How many tetrahedra have a mesh vertex strictly inside their circumsphere: every vertex
// against every tetrahedron, with the exact predicate.
std::size_t brute_force_not_delaunay(const TetMesh& m) {
  std::size_t bad = 0;
  for (const auto& t : m.tets) {
    auto kp = [&](std::uint32_t i) {
      return K::Point_3(m.points[i].x, m.points[i].y, m.points[i].z);
    };
    for (std::uint32_t v = 0; v < m.points.size(); ++v) {
      if (v == t[0] || v == t[1] || v == t[2] || v == t[3]) continue;
      if (CGAL::side_of_bounded_sphere(kp(t[0]), kp(t[1]), kp(t[2]), kp(t[3]), kp(v)) ==
          CGAL::ON_BOUNDED_SIDE) {
        ++bad;
        break;
      }
    }
  }
  return bad;
}

// read_tet_mesh(path) must throw an InputError of `kind` naming `file` (the file at fault,
// which may be a companion of `path`) with `fragment` in its message, at `line` if > 0.
void expect_mesh_error(const std::string& path, ErrorKind kind, const std::string& file,
                       const std::string& fragment, long line = -1) {
  try {
    const TetMesh m = importers::read_tet_mesh(path);
    ADD_FAILURE() << path << ": read without error (" << m.tets.size() << " tetrahedra)";
  } catch (const InputError& e) {
    EXPECT_EQ(static_cast<int>(e.kind()), static_cast<int>(kind)) << e.what();
    EXPECT_EQ(e.file(), file) << e.what();
    EXPECT_NE(e.message().find(fragment), std::string::npos) << e.what();
    if (line > 0) {
      EXPECT_EQ(e.line(), line) << e.what();
    }
  }
}

} // namespace

TEST(VerifyMesh, CubeIsDelaunayAndConforming) {
  const auto a = analyze(cube_triangles());
  ASSERT_TRUE(a.issues().empty());
  const TetMesh m = delaunay_mesh(a.plc().points); // 8 cospherical points: any split is Delaunay
  const auto v = check_mesh(a.plc(), triangles_of(a), m);
  EXPECT_TRUE(v.holds()) << v.summary();
  EXPECT_EQ(v.delaunay.not_delaunay, 0u);
  EXPECT_EQ(v.conformity.facets, 6u);
  EXPECT_EQ(v.conformity.segments, 12u);
  EXPECT_LE(v.conformity.worst_facet_error, 1e-15);
  EXPECT_EQ(v.quality.above_mu, 0u);
  EXPECT_NEAR(v.quality.max_ratio, std::sqrt(3.0) / 2, 1e-12); // R = sqrt(3)/2, shortest edge 1
  ASSERT_TRUE(v.grading.computed) << v.grading.why_not;
  EXPECT_NEAR(v.grading.min_ratio, 1, 1e-12); // corners: nearest vertex 1 away, lfs 1
}

TEST(VerifyMesh, MissingTetrahedronBreaksConformity) {
  const auto a = analyze(cube_triangles());
  TetMesh m = delaunay_mesh(a.plc().points);
  m.tets.pop_back();
  const auto v = check_mesh(a.plc(), triangles_of(a), m);
  EXPECT_FALSE(v.conformity.holds);
  EXPECT_GT(v.conformity.facets_failing, 0u);
  EXPECT_GT(v.conformity.worst_facet_error, 0.1) << v.conformity.worst_facet;
}

TEST(VerifyMesh, FacetsOutsideTheMeshedVolumeDoNotFail) {
  // Two unit cubes side by side, two apart; the mesh fills the first only, as a mesh leaves out
  // a volume hole: the second's facets and segments bound nothing of it.
  SurfaceSoup two = cube_triangles();
  const SurfaceSoup far = cube_triangles(3);
  for (const auto& p : far.points)
    two.points.push_back(p);
  for (auto poly : far.polygons) {
    for (auto& i : poly.loops[0])
      i += 8;
    two.polygons.push_back(poly);
  }
  const auto a = analyze(two);
  ASSERT_TRUE(a.issues().empty());
  TetMesh m = delaunay_mesh(cube_triangles().points);
  auto v = check_mesh(a.plc(), triangles_of(a), m);
  EXPECT_TRUE(v.conformity.holds) << v.summary();
  EXPECT_EQ(v.conformity.facets_outside, 6u);
  EXPECT_EQ(v.conformity.segments_outside, 12u);
  // A facet inside the meshed volume with no face on it still fails: drop a tetrahedron.
  m.tets.pop_back();
  v = check_mesh(a.plc(), triangles_of(a), m);
  EXPECT_FALSE(v.conformity.holds);
  EXPECT_EQ(v.conformity.facets_outside, 6u);
}

// A facet planar only within the importer's tolerance: a quadrilateral whose corner q2 sits
// 1e-7 below the plane of the other three, on a pyramid. Its corners are off its plane by more
// than verify's own tolerance but within the facet's thickness, so the faces on it count; a
// sliver between its two triangulations (both then in the mesh) counts once, at its face
// toward the domain.
TEST(VerifyMesh, FacetPlanarWithinItsThicknessIsCoveredOnce) {
  const double dent = 1e-7;
  const std::vector<Point3> p = {{0, 0, 0}, {1, 0, 0}, {1, 1, -dent}, {0, 1, 0}, {0.5, 0.5, -1}};
  importers::BuildOptions o;
  o.coplanar_tolerance = 1e-6;
  const auto a = analyze(soup_of(p, {{0, 1, 2, 3}, {1, 0, 4}, {2, 1, 4}, {3, 2, 4}, {0, 3, 4}}), o);
  ASSERT_TRUE(a.issues().empty()) << a.issues()[0].message;
  ASSERT_EQ(a.plc().facets.size(), 5u);
  // The import puts the quad's corners on one plane; a PLC may come to verify as it is (a foreign
  // mesh's input): the dent is put back.
  Plc plc = a.plc();
  auto nearest = [&](const Point3& x) {
    std::uint32_t best = 0;
    for (std::uint32_t i = 1; i < plc.points.size(); ++i)
      if (geom::dist(plc.points[i], x) < geom::dist(plc.points[best], x)) best = i;
    return best;
  };
  const std::uint32_t q0 = nearest(p[0]), q1 = nearest(p[1]), q2 = nearest(p[2]),
                      q3 = nearest(p[3]), apex = nearest(p[4]);
  for (std::uint32_t i = 0; i < 5; ++i)
    plc.points[nearest(p[i])] = p[i];
  TetMesh m;
  m.points = plc.points;
  // Below the diagonal q0 q2 (the lower of the two: q2 is dented down).
  m.tets = {{q0, q1, q2, apex}, {q0, q2, q3, apex}};
  auto v = check_mesh(plc, triangles_of(a), m);
  EXPECT_TRUE(v.conformity.holds) << v.summary();
  EXPECT_LE(v.conformity.worst_facet_error, 1e-12) << v.conformity.worst_facet;
  // The sliver between the diagonals: the top is now the triangles on q1 q3.
  m.tets.push_back({q0, q1, q2, q3});
  v = check_mesh(plc, triangles_of(a), m);
  EXPECT_TRUE(v.conformity.holds) << v.summary();
  EXPECT_LE(v.conformity.worst_facet_error, 1e-12) << v.conformity.worst_facet;
}

// A flat tetrahedron between two regions: a square (cocircular corners) inside an octahedron,
// the pyramid above it split along one diagonal and the one below along the other, the flat
// tetrahedron of the four corners between them (as CGAL makes it of cocircular points on two
// coplanar facets across a segment: step/trj2_as1-ug-214.stp). Each side of the square is
// covered once; the faces with a tetrahedron that is not flat cover it twice.
TEST(VerifyMesh, FlatLayerBetweenTwoRegionsIsCoveredOnceFromEachSide) {
  const std::vector<Point3> p = {{0, 0, 0}, {1, 0, 0},     {1, 1, 0},
                                 {0, 1, 0}, {0.5, 0.5, 1}, {0.5, 0.5, -1}};
  const auto a = analyze(soup_of(p, {{0, 1, 2, 3},
                                     {0, 1, 4},
                                     {1, 2, 4},
                                     {2, 3, 4},
                                     {3, 0, 4},
                                     {1, 0, 5},
                                     {2, 1, 5},
                                     {3, 2, 5},
                                     {0, 3, 5}}));
  ASSERT_TRUE(a.issues().empty()) << a.issues()[0].message;
  TetMesh m;
  m.points = a.plc().points;
  auto id = [&](const Point3& x) {
    return std::uint32_t(std::find(m.points.begin(), m.points.end(), x) - m.points.begin());
  };
  const std::uint32_t q0 = id(p[0]), q1 = id(p[1]), q2 = id(p[2]), q3 = id(p[3]), top = id(p[4]),
                      bottom = id(p[5]);
  m.tets = {{q0, q1, q2, top}, {q0, q2, q3, top}, {q0, q1, q3, bottom}, {q1, q2, q3, bottom}};
  m.tet_region = {1, 1, 2, 2};
  // Without the flat tetrahedron the two regions' faces do not match: not this test's matter.
  m.tets.push_back({q0, q1, q2, q3});
  m.tet_region.push_back(1);
  const auto v = check_mesh(a.plc(), triangles_of(a), m);
  EXPECT_TRUE(v.conformity.holds) << v.summary();
  EXPECT_LE(v.conformity.worst_facet_error, 1e-12) << v.conformity.worst_facet;
  // The flat tetrahedron is above mu and has no circumcentre: it is placed by its centroid, the
  // square's centre, 0.5 from the midpoints of the square's sides (segments at 60 degrees to the
  // octahedron's edges, so in the collar region), not by a circumcentre of NaNs.
  EXPECT_GE(v.quality.above_mu, 1u);
  EXPECT_EQ(v.quality.above_mu_in_collar, v.quality.above_mu) << v.quality.first_outside_collar;
  // A face missing from one side still fails: no tetrahedron above half of the square.
  TetMesh half = m;
  half.tets.erase(half.tets.begin() + 1);
  half.tet_region.erase(half.tet_region.begin() + 1);
  const auto w = check_mesh(a.plc(), triangles_of(a), half);
  EXPECT_FALSE(w.conformity.holds) << w.summary();
}

TEST(VerifyMesh, DelaunayCountMatchesTheBruteForce) {
  // A random cloud: CGAL's Delaunay tetrahedralization is Delaunay, by the check and by the
  // brute force.
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(0, 1);
  std::vector<Point3> pts;
  for (int i = 0; i < 300; ++i)
    pts.push_back({u(rng), u(rng), u(rng)});
  TetMesh m = delaunay_mesh(pts);
  Plc plc; // conformity is not under test: an empty PLC
  plc.points = {{0, 0, 0}, {1, 1, 1}};
  const auto v = check_mesh(plc, {}, m);
  EXPECT_TRUE(v.delaunay.holds) << v.delaunay.worst;
  EXPECT_EQ(brute_force_not_delaunay(m), 0u);

  // A bipyramid split the wrong way: apexes 0 and 1 on either side of triangle 2 3 4, placed
  // so that the edge 0-1 would be Delaunay; the two tetrahedra 0234 and 1234 are not.
  TetMesh flip;
  flip.points = {{0, 0, 1}, {0, 0, -1}, {3, 0, 0}, {-1.5, 2.6, 0}, {-1.5, -2.6, 0}};
  flip.tets = {{0, 2, 3, 4}, {1, 2, 3, 4}};
  const auto w = check_mesh(plc, {}, flip);
  EXPECT_EQ(w.delaunay.not_delaunay, brute_force_not_delaunay(flip));
  EXPECT_EQ(w.delaunay.not_delaunay, 2u) << w.delaunay.worst;
  EXPECT_FALSE(w.delaunay.holds);
}

TEST(VerifyMesh, FlatTetrahedronFails) {
  TetMesh m;
  m.points = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {1, 1, 0}};
  m.tets = {{0, 1, 2, 3}};
  Plc plc;
  plc.points = m.points;
  const auto v = check_mesh(plc, {}, m);
  EXPECT_EQ(v.delaunay.flat, 1u);
  EXPECT_FALSE(v.delaunay.holds);
  EXPECT_EQ(v.quality.above_mu, 1u); // no circumsphere: an infinite ratio
  EXPECT_FALSE(std::isfinite(v.quality.max_ratio));
}

TEST(ReadTetMesh, TetgenNodeEleFace) {
  write_file("m.node", "5 3 0 0\n1 0 0 1\n2 0 0 -1\n3 3 0 0\n4 -1.5 2.6 0\n5 -1.5 -2.6 0\n");
  const std::string ele =
      write_file("m.ele", "# two tetrahedra\n2 4 1\n1 1 3 4 5 7\n2 2 3 4 5 8\n");
  write_file("m.face", "1 1\n1 3 4 5 -2\n");
  const TetMesh m = importers::read_tet_mesh(ele);
  ASSERT_EQ(m.points.size(), 5u);
  ASSERT_EQ(m.tets.size(), 2u);
  EXPECT_EQ(m.tets[1], (std::array<std::uint32_t, 4>{1, 2, 3, 4}));
  EXPECT_EQ(m.tet_region, (std::vector<std::int32_t>{7, 8}));
  ASSERT_EQ(m.triangles.size(), 1u);
  EXPECT_EQ(m.triangle_marker, (std::vector<std::int32_t>{-2}));

  write_file("bad.node", "4 3 0 0\n0 0 0 0\n1 1 0 0\n2 0 1 0\n3 0 0 1\n");
  const std::string bad = write_file("bad.ele", "1 4 0\n0 0 1 2 4\n");
  expect_mesh_error(bad, ErrorKind::malformed, bad, "tetrahedron 0: node 4 out of range", 2);
  write_file("bad.ele", "1 4 0\n0 0 1 2 2\n");
  expect_mesh_error(bad, ErrorKind::malformed, bad, "node 2 listed twice", 2);
  write_file("bad.ele", "3 4 0\n0 0 1 2 3\n");
  expect_mesh_error(bad, ErrorKind::malformed, bad, "", -1);
  const std::string lone = write_file("lone.ele", "1 4 0\n0 0 1 2 3\n");
  expect_mesh_error(lone, ErrorKind::unreadable, scratch_dir() + "/lone.node", "");
}

TEST(ReadTetMesh, MeditTetrahedra) {
  const std::string ok = write_file(
      "m.mesh", "MeshVersionFormatted 2\nDimension 3\nVertices\n4\n0 0 0 0\n1 0 0 0\n0 1 0 0\n"
                "0 0 1 0\nTetrahedra\n1\n1 2 3 4 5\nTriangles\n1\n1 2 3 9\nEnd\n");
  const TetMesh m = importers::read_tet_mesh(ok);
  ASSERT_EQ(m.tets.size(), 1u);
  EXPECT_EQ(m.tets[0], (std::array<std::uint32_t, 4>{0, 1, 2, 3}));
  EXPECT_EQ(m.tet_region, (std::vector<std::int32_t>{5}));
  EXPECT_EQ(m.triangle_marker, (std::vector<std::int32_t>{9}));
  const std::string range = write_file(
      "n.mesh", "MeshVersionFormatted 2\nDimension 3\nVertices\n4\n0 0 0 0\n1 0 0 0\n0 1 0 0\n"
                "0 0 1 0\nTetrahedra\n1\n1 2 3 5 5\nEnd\n");
  expect_mesh_error(range, ErrorKind::malformed, range,
                    "tetrahedron 1: vertex index 5 out of range", 11);
  const std::string surface = write_file(
      "s.mesh", "MeshVersionFormatted 2\nDimension 3\nVertices\n3\n0 0 0 0\n1 0 0 0\n0 1 0 0\n"
                "Triangles\n1\n1 2 3 1\nEnd\n");
  expect_mesh_error(surface, ErrorKind::malformed, surface, "no Tetrahedra");
}
