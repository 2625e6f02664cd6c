// Tests of the .poly exporter: a PLC written and read back is the same PLC (counts and angles).
#include "plc_support.hpp"
#include "poly_writer.hpp"
#include "readers.hpp"
#include "test_support.hpp"

using namespace collarmesh;
using namespace collarmesh::test;

namespace {
void expect_same(const Analyzed& a, const Analyzed& b) {
  EXPECT_EQ(a.plc().points.size(), b.plc().points.size());
  EXPECT_EQ(a.plc().segments.size(), b.plc().segments.size());
  EXPECT_EQ(a.plc().facets.size(), b.plc().facets.size());
  EXPECT_EQ(a.plc().holes.size(), b.plc().holes.size());
  EXPECT_EQ(a.plc().regions.size(), b.plc().regions.size());
  EXPECT_EQ(a.issues().size(), b.issues().size());
  for (auto [x, y] : {std::pair{&a.angles.segment_segment, &b.angles.segment_segment},
                      {&a.angles.segment_facet, &b.angles.segment_facet},
                      {&a.angles.facet_facet_segment, &b.angles.facet_facet_segment},
                      {&a.angles.facet_facet_point, &b.angles.facet_facet_point}}) {
    EXPECT_EQ(x->count, y->count);
    if (x->count) {
      EXPECT_EQ(x->min_deg, y->min_deg);
    }
    EXPECT_EQ(x->histogram, y->histogram);
  }
}

Analyzed round_trip(const Analyzed& a, const std::string& name) {
  const std::string path = scratch_dir() + "/" + name + ".poly";
  exporters::write_poly(a.plc(), path, name);
  return analyze(importers::read_tetgen(path));
}
} // namespace

TEST(ExportPoly, CubeRoundTrip) {
  const auto a = analyze(cube_triangles());
  expect_same(a, round_trip(a, "cube"));
}

TEST(ExportPoly, FacetWithHoleRoundTrip) {
  // A box whose top has a square hole closed by a shaft: merged facets with holes.
  std::vector<Point3> p = {{0, 0, 0}, {4, 0, 0}, {4, 4, 0}, {0, 4, 0},
                           {1, 1, 0}, {3, 1, 0}, {3, 3, 0}, {1, 3, 0}};
  auto soup = soup_of(
      p, {{0, 1, 5}, {0, 5, 4}, {1, 2, 6}, {1, 6, 5}, {2, 3, 7}, {2, 7, 6}, {3, 0, 4}, {3, 4, 7}});
  importers::BuildOptions o;
  o.allow_open = true;
  const auto a = analyze(soup, o);
  ASSERT_EQ(a.plc().facets[0].holes.size(), 1u);
  const std::string path = scratch_dir() + "/annulus.poly";
  exporters::write_poly(a.plc(), path);
  const auto b = analyze(importers::read_tetgen(path), o);
  expect_same(a, b);
  EXPECT_NEAR(importers::total_area(b.plc(), b.tri), 12, 1e-12);
}

TEST(ExportPolyCorpus, TetgenExampleAndWedgeRoundTrip) {
  COLLARMESH_CORPUS_OR_SKIP(example, "tetgen/example.poly");
  for (const char* f : {"tetgen/example.poly", "testingdrafts/wedge-1.smesh",
                        "testingdrafts/slit-5.smesh", "testingdrafts/stanfordbunny.smesh"}) {
    const auto a = analyze(importers::read_tetgen(corpus(f)));
    ASSERT_TRUE(a.issues().empty()) << f;
    std::string name = f;
    for (char& c : name)
      if (c == '/' || c == '.') c = '_';
    expect_same(a, round_trip(a, name));
  }
}
