// Tests of the domain stage: the tetrahedra of a conforming Delaunay tetrahedralization split
// into outside, holes and regions across the faces on facets.
#include "collarmesh/domain.hpp"
#include "collarmesh/geometry.hpp"
#include "collarmesh/mesh_check.hpp"

#include "plc_support.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

using namespace collarmesh;

namespace {

struct Meshed {
  test::Analyzed a;
  delaunay::Delaunay dt;
  std::vector<std::vector<std::array<PointId, 3>>> tri;
};

// The Delaunay tetrahedralization of the PLC's own points: conforming for the shapes below,
// whose facets' points need no Steiner point to appear as Delaunay faces.
void mesh_points(Meshed& m, const SurfaceSoup& soup) {
  m.a = test::analyze(soup);
  ASSERT_TRUE(m.a.issues().empty()) << m.a.issues()[0].message;
  std::vector<delaunay::VertexInfo> infos;
  for (std::uint32_t i = 0; i < m.a.plc().points.size(); ++i)
    infos.push_back({delaunay::VertexKind::input_point, std::int32_t(i), 0});
  m.dt.insert_many(m.a.plc().points, infos);
  for (const auto& f : m.a.tri)
    m.tri.push_back(f.triangles);
}

double volume(const TetMesh& m) {
  double v = 0;
  for (const auto& t : m.tets) {
    const Point3 &a = m.points[t[0]], &b = m.points[t[1]], &c = m.points[t[2]], &d = m.points[t[3]];
    const double u[3] = {b.x - a.x, b.y - a.y, b.z - a.z}, w[3] = {c.x - a.x, c.y - a.y, c.z - a.z},
                 z[3] = {d.x - a.x, d.y - a.y, d.z - a.z};
    v += std::fabs(u[0] * (w[1] * z[2] - w[2] * z[1]) - u[1] * (w[0] * z[2] - w[2] * z[0]) +
                   u[2] * (w[0] * z[1] - w[1] * z[0])) /
         6;
  }
  return v;
}

} // namespace

TEST(Domain, CubeIsOneRegionBoundedByItsFacets) {
  Meshed m;
  mesh_points(m, test::cube_triangles());
  DomainReport rep;
  const TetMesh out = classify_domain(m.dt, m.a.plc(), m.tri, &rep);
  EXPECT_EQ(rep.outside, 0u);
  EXPECT_EQ(rep.kept, m.dt.number_of_cells());
  EXPECT_EQ(rep.regions, 1u);
  EXPECT_EQ(out.triangles.size(), 12u);
  EXPECT_NEAR(volume(out), 1, 1e-14);
  for (auto r : out.tet_region)
    EXPECT_EQ(r, 0);
}

TEST(Domain, LPrismLosesItsNotch) {
  Meshed m;
  mesh_points(m, test::l_prism());
  DomainReport rep;
  const TetMesh out = classify_domain(m.dt, m.a.plc(), m.tri, &rep);
  EXPECT_GT(rep.outside, 0u); // the tetrahedra filling the notch of the convex hull
  EXPECT_NEAR(volume(out), 3, 1e-14);
  EXPECT_EQ(rep.regions, 1u);
  // The kept tetrahedra are bounded by facet faces of the L's whole surface: 2 x 3 + 8 x 1.
  double area = 0;
  for (const auto& t : out.triangles) {
    const Point3 &a = out.points[t[0]], &b = out.points[t[1]], &c = out.points[t[2]];
    const double u[3] = {b.x - a.x, b.y - a.y, b.z - a.z}, w[3] = {c.x - a.x, c.y - a.y, c.z - a.z};
    area += std::hypot(u[1] * w[2] - u[2] * w[1], u[2] * w[0] - u[0] * w[2],
                       u[0] * w[1] - u[1] * w[0]) /
            2;
  }
  EXPECT_NEAR(area, 14, 1e-13);
  // The judge agrees: Delaunay, and every facet and segment covered.
  const MeshVerdict v = check_mesh(m.a.plc(), m.tri, out);
  EXPECT_TRUE(v.holds()) << v.summary();
}

// tag_domain hands back the mesh classify_domain gives on the same triangulation (the refiner
// takes it as its output when nothing changed after the last fill), with the same report.
TEST(Domain, TagDomainGivesTheMeshClassifyDomainGives) {
  Meshed m;
  mesh_points(m, test::l_prism());
  DomainReport classified, tagged;
  const TetMesh out = classify_domain(m.dt, m.a.plc(), m.tri, &classified);
  std::vector<std::int32_t> regions;
  TetMesh kept;
  tagged = tag_domain(m.dt, m.a.plc(), m.tri, regions, &kept);
  EXPECT_EQ(kept.points, out.points);
  EXPECT_EQ(kept.tets, out.tets);
  EXPECT_EQ(kept.tet_region, out.tet_region);
  EXPECT_EQ(kept.triangles, out.triangles);
  EXPECT_EQ(kept.triangle_marker, out.triangle_marker);
  EXPECT_EQ(tagged.kept, classified.kept);
  EXPECT_EQ(tagged.outside, classified.outside);
  EXPECT_EQ(tagged.regions, classified.regions);
  EXPECT_EQ(regions, std::vector<std::int32_t>{0});
}

TEST(Domain, HolesAndSeeds) {
  auto soup = test::cube_triangles();
  soup.regions.push_back({{0.5, 0.5, 0.5}, 5, -1, -1});
  Meshed m;
  mesh_points(m, soup);
  DomainReport rep;
  TetMesh out = classify_domain(m.dt, m.a.plc(), m.tri, &rep);
  ASSERT_FALSE(out.tet_region.empty());
  for (auto r : out.tet_region)
    EXPECT_EQ(r, 5);

  auto holed = test::cube_triangles();
  holed.holes.push_back({0.5, 0.5, 0.5});
  Meshed h;
  mesh_points(h, holed);
  out = classify_domain(h.dt, h.a.plc(), h.tri, &rep);
  EXPECT_EQ(rep.kept, 0u);
  EXPECT_EQ(rep.in_holes, h.dt.number_of_cells());
}

// A cube [0,3]^3 with a cubic cavity [1,2]^3 (its faces turned inwards), seeded in the material:
// the cavity is a region of its own, unless the input seeds every region (CAD solids), when it
// is a void; with a seed that lands nowhere no component is taken for a void.
TEST(Domain, UnseededCavityIsAVoidWhenEveryRegionIsSeeded) {
  SurfaceSoup soup = test::cube_triangles(0, 3);
  const SurfaceSoup inner = test::cube_triangles(0, 1);
  for (const auto& p : inner.points)
    soup.points.push_back({p.x + 1, p.y + 1, p.z + 1});
  for (auto poly : inner.polygons) {
    auto& loop = poly.loops[0];
    std::reverse(loop.begin(), loop.end());
    for (auto& v : loop)
      v += 8;
    soup.polygons.push_back(poly);
  }
  soup.regions.push_back({{0.5, 0.5, 0.5}, 3, -1, -1});
  Meshed m;
  mesh_points(m, soup);
  DomainReport rep;
  TetMesh out = classify_domain(m.dt, m.a.plc(), m.tri, &rep);
  EXPECT_EQ(rep.components, 2u);
  EXPECT_EQ(rep.regions, 2u);
  EXPECT_NEAR(volume(out), 27, 1e-12);

  soup.seeds_every_region = true;
  Meshed v;
  mesh_points(v, soup);
  out = classify_domain(v.dt, v.a.plc(), v.tri, &rep);
  EXPECT_EQ(rep.voids, 1u);
  EXPECT_EQ(rep.regions, 1u);
  EXPECT_GT(rep.in_holes, 0u);
  EXPECT_NEAR(volume(out), 26, 1e-12);
  for (auto r : out.tet_region)
    EXPECT_EQ(r, 3);

  soup.regions.push_back({{10, 10, 10}, 4, -1, -1}); // outside the part
  Meshed w;
  mesh_points(w, soup);
  out = classify_domain(w.dt, w.a.plc(), w.tri, &rep);
  EXPECT_EQ(rep.seeds_outside, 1u);
  EXPECT_EQ(rep.voids, 0u);
  EXPECT_NEAR(volume(out), 27, 1e-12);
}

// A face whose corners and centroid lie on a facet that is not convex may still cross a notch of
// it (found on pinion_small.off: a face across a tooth gap, its corners on the gear face, taken
// for a facet face; each split of "it" went to the subfacet at its centroid, ever smaller).
TEST(Domain, FaceAcrossANotchIsOnNoFacet) {
  Meshed m;
  mesh_points(m, test::l_prism());
  const FacetMembership member(m.a.plc(), m.tri);
  // Top corners: (0,0,1) is 6, (2,0,1) 7, (2,1,1) 8, (1,1,1) 9, (1,2,1) 10, (0,2,1) 11.
  const std::int32_t top = member.facet_of_face(m.dt, 6, 7, 8);
  ASSERT_GE(top, 0);
  EXPECT_NEAR(std::abs(m.a.plc().facets[top].normal.z), 1, 1e-15);
  // Touching the reflex corner (1, 1) from inside: on the facet.
  EXPECT_EQ(member.facet_of_face(m.dt, 6, 9, 11), top);
  EXPECT_EQ(member.facet_of_face(m.dt, 6, 7, 9), top);
  // (0,0), (2,0), (1,2): centroid (1, 2/3) inside the L, but the edge from (2,1) to (1,1) of the
  // L's boundary enters it, and its edge from (2,0) to (1,2) runs across the notch.
  EXPECT_EQ(member.facet_of_face(m.dt, 6, 7, 10), -1);
  // The bottom facet, the same across its notch.
  EXPECT_EQ(member.facet_of_face(m.dt, 0, 1, 4), -1);
  EXPECT_GE(member.facet_of_face(m.dt, 0, 1, 2), 0);
  // Four corners on the top: flat on it when the centroid is inside ((1.25, 0.5)), not when it
  // lies in the notch ((1.25, 1.25)): such a cell over a hole is no wall.
  EXPECT_EQ(member.flat_on_facet(m.dt, {6, 7, 8, 9}), FlatCell::wall);
  EXPECT_EQ(member.flat_on_facet(m.dt, {7, 8, 10, 11}), FlatCell::across);
  EXPECT_EQ(member.flat_on_facet(m.dt, {0, 1, 2, 6}), FlatCell::none);
}

// A box with a blind pocket (a tetrahedron) below its top facet, open through a hole of the
// facet, and on the facet four points of one circle: the opening's near corners X1, X2, its far
// corner Y2, and Y1 on the facet's outer edge. Y2 lies a rounding above the plane, so the
// Delaunay tetrahedralization has a cell on the four, flat but for rounding, that straddles the
// rim X1 X2: its centroid is on the facet, its face X1 X2 Y2 is the pocket's opening, and its
// faces X1 Y1 Y2 and X2 Y1 Y2, from the hull, reach over the opening. As a wall it sealed the
// pocket's air in (as flat cells on their rims sealed five bores of bug32596_abc_0_13.step), and
// so did those two faces, taken for faces on the facet: the rim starts at their corners X1, X2.
TEST(Domain, FlatCellStraddlingAHoleRimIsNoWall) {
  const double above = std::nextafter(1.0, 2.0);
  const std::vector<Point3> p = {
      {-3, -2, 0},   {3, -2, 0},   {3, 2, 0},         {-3, 2, 0}, // 0-3 bottom corners
      {-3, -2, 1},   {3, -2, 1},   {3, 2, 1},         {-3, 2, 1}, // 4-7 top corners
      {0, -2, 1},                                                 // 8: Y1, on the top's edge
      {-0.5, -1, 1}, {0.5, -1, 1}, {0, -0.75, above},             // 9-11: X1, X2, Y2
      {0, -0.9, 0.5}};                                            // 12: the pocket's bottom
  // Y1, X1, X2 and Y2 lie on the circle of centre (0, -1.375) and radius 0.625 (0.5^2 = 0.25 x 1).
  SurfaceSoup soup = test::soup_of(p,
                                   {{0, 1, 5, 8, 4},
                                    {1, 2, 6, 5},
                                    {2, 3, 7, 6},
                                    {3, 0, 4, 7},
                                    {0, 3, 2, 1},
                                    {12, 9, 10},
                                    {12, 10, 11},
                                    {12, 11, 9}},
                                   true);
  SoupPolygon top;
  top.loops = {{4, 8, 5, 6, 7}, {9, 11, 10}};
  top.hole_points = {{0, -0.9, 1}};
  soup.polygons.push_back(top);
  Meshed m;
  mesh_points(m, soup);
  const FacetMembership member(m.a.plc(), m.tri);
  ASSERT_EQ(member.flat_on_facet(m.dt, {8, 9, 10, 11}), FlatCell::wall);
  ASSERT_TRUE(m.dt.cell_tag({8, 9, 10, 11})) << "the fixture lost its flat cell";
  for (const auto& f : m.tri) // the tetrahedralization conforms
    for (const auto& t : f)
      ASSERT_TRUE(m.dt.is_face(t[0], t[1], t[2]));
  EXPECT_EQ(member.facet_of_face(m.dt, 8, 9, 10), 8);   // on the top, beside the pocket
  EXPECT_EQ(member.facet_of_face(m.dt, 9, 10, 11), -1); // the pocket's opening
  EXPECT_EQ(member.facet_of_face(m.dt, 8, 9, 11), -1);  // half over the opening
  EXPECT_EQ(member.facet_of_face(m.dt, 8, 10, 11), -1);
  DomainReport rep;
  const TetMesh out = classify_domain(m.dt, m.a.plc(), m.tri, &rep);
  EXPECT_NEAR(volume(out), 6 * 4 - 0.125 * 0.5 / 3, 1e-13);
  EXPECT_EQ(rep.regions, 1u);
  const MeshVerdict v = check_mesh(m.a.plc(), m.tri, out);
  EXPECT_TRUE(v.holds()) << v.summary();
}

// A facet of many triangles is searched through a grid of its triangles' boxes: the answers are
// those of testing every triangle, on the facet, on its edges and corners, off its plane and
// beyond its boundary.
TEST(FacetMembership, InsideAFacetOfManyTrianglesAnswersAsTestingEveryTriangle) {
  Plc plc;
  const int n = 7; // 7 x 7 points, 72 triangles, on a tilted plane
  const Point3 o{0.3, -1.2, 2.0}, u{1.0, 0.2, 0.1}, w{-0.1, 0.7, 0.4};
  auto at = [&](double s, double t) {
    return Point3{o.x + s * u.x + t * w.x, o.y + s * u.y + t * w.y, o.z + s * u.z + t * w.z};
  };
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i)
      plc.points.push_back(at(i, j));
  auto id = [&](int i, int j) { return PointId(j * n + i); };
  Facet f;
  std::vector<PointId> loop;
  for (int i = 0; i < n - 1; ++i)
    loop.push_back(id(i, 0));
  for (int j = 0; j < n - 1; ++j)
    loop.push_back(id(n - 1, j));
  for (int i = n - 1; i > 0; --i)
    loop.push_back(id(i, n - 1));
  for (int j = n - 1; j > 0; --j)
    loop.push_back(id(0, j));
  f.polygons.push_back(loop);
  const Point3 nrm{u.y * w.z - u.z * w.y, u.z * w.x - u.x * w.z, u.x * w.y - u.y * w.x};
  const double len = std::sqrt(nrm.x * nrm.x + nrm.y * nrm.y + nrm.z * nrm.z);
  f.normal = {nrm.x / len, nrm.y / len, nrm.z / len};
  plc.facets.push_back(f);
  std::vector<std::vector<std::array<PointId, 3>>> tri(1);
  for (int j = 0; j + 1 < n; ++j)
    for (int i = 0; i + 1 < n; ++i) {
      // An L-shaped facet: the upper right quarter is a notch.
      if (i >= n / 2 && j >= n / 2) continue;
      tri[0].push_back({id(i, j), id(i + 1, j), id(i + 1, j + 1)});
      tri[0].push_back({id(i, j), id(i + 1, j + 1), id(i, j + 1)});
    }
  ASSERT_GT(tri[0].size(), 16u) << "enough triangles for the grid";
  const FacetMembership member(plc, tri);
  auto every = [&](const Point3& x) {
    for (const auto& t : tri[0])
      if (inside_triangle(x, plc.points[t[0]], plc.points[t[1]], plc.points[t[2]])) return true;
    return false;
  };
  std::size_t inside = 0, checked = 0;
  auto check = [&](const Point3& x) {
    const bool want = every(x);
    EXPECT_EQ(member.inside_facet(0, x), want) << x.x << " " << x.y << " " << x.z;
    inside += want;
    ++checked;
  };
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      check(at(i, j));              // corners
      check(at(i + 0.5, j));        // edge midpoints
      check(at(i + 0.25, j + 0.5)); // inside triangles
    }
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> s(-1.5, n + 0.5);
  for (double off : {0.0, 1e-12, -1e-9, 0.3, -2.0})
    for (int k = 0; k < 2000; ++k) {
      const Point3 p = at(s(rng), s(rng));
      check({p.x + off * f.normal.x, p.y + off * f.normal.y, p.z + off * f.normal.z});
    }
  EXPECT_GT(inside, checked / 4) << "points inside and outside, both";
  EXPECT_LT(inside, checked);
}
