// Tests of the import stage: TetGen .poly, .smesh and .node reader, on well-formed and
// malformed input. Every malformed case must give ErrorKind::malformed at the right line.
#include "readers.hpp"
#include "test_support.hpp"

using namespace collarmesh;
using collarmesh::test::write_file;

namespace {

const char* kWedge = R"(# a wedge, TetGen .smesh
6 3 0 0
0 0 0 0
1 0 1 0
2 1 0 0
3 1 1 0
4 1 0 0.1
5 1 1 0.1
5 1
4 0 2 3 1 1
4 0 4 5 1 2
3 0 2 4 3
3 1 3 5 4
4 2 3 5 4 5
0
0
)";

InputError read_error(const std::string& path) {
  try {
    importers::read_tetgen(path);
  } catch (const InputError& e) {
    return e;
  }
  ADD_FAILURE() << path << ": no error";
  return InputError(ErrorKind::invalid_plc, "", 0, "");
}

} // namespace

TEST(ImportTetgen, SmeshWedge) {
  const auto soup = importers::read_tetgen(write_file("wedge.smesh", kWedge));
  EXPECT_EQ(soup.format, "smesh");
  EXPECT_TRUE(soup.is_plc);
  ASSERT_EQ(soup.points.size(), 6u);
  EXPECT_DOUBLE_EQ(soup.points[4].z, 0.1);
  ASSERT_EQ(soup.polygons.size(), 5u);
  EXPECT_EQ(soup.polygons[1].marker, 2);
  EXPECT_EQ(soup.polygons[1].loops[0], (std::vector<std::uint32_t>{0, 4, 5, 1}));
  EXPECT_EQ(soup.polygons[1].line, 11);
  ASSERT_EQ(soup.sources.size(), 5u);
  EXPECT_EQ(soup.sources[soup.polygons[4].source].kind, SourceKind::plc_facet);
}

TEST(ImportTetgen, PolyWithHolesRegionsAndOneBasedNodes) {
  const char* poly = R"(8 3 0 1
1 0 0 0 1
2 4 0 0 1
3 4 4 0 1
4 0 4 0 1
5 1 1 0 2
6 3 1 0 2
7 3 3 0 2
8 1 3 0 2
1 1
2 1 7   # a square with a square hole
4 1 2 3 4
4 5 6 7 8 # the hole
1 2 2 0
1
1 9 9 9
2
1 1 1 1 10 0.5
2 2 2 2 20
)";
  const auto soup = importers::read_tetgen(write_file("holes.poly", poly));
  ASSERT_EQ(soup.points.size(), 8u);
  ASSERT_EQ(soup.point_markers.size(), 8u);
  EXPECT_EQ(soup.point_markers[4], 2u);
  ASSERT_EQ(soup.polygons.size(), 1u);
  const auto& f = soup.polygons[0];
  EXPECT_EQ(f.marker, 7);
  ASSERT_EQ(f.loops.size(), 2u);
  EXPECT_EQ(f.loops[0], (std::vector<std::uint32_t>{0, 1, 2, 3}));
  ASSERT_EQ(f.hole_points.size(), 1u);
  EXPECT_DOUBLE_EQ(f.hole_points[0].x, 2);
  ASSERT_EQ(soup.holes.size(), 1u);
  ASSERT_EQ(soup.regions.size(), 2u);
  EXPECT_DOUBLE_EQ(soup.regions[0].attribute, 10);
  EXPECT_DOUBLE_EQ(soup.regions[0].max_volume, 0.5);
  EXPECT_DOUBLE_EQ(soup.regions[1].attribute, 20);
  EXPECT_LT(soup.regions[1].max_volume, 0);
}

TEST(ImportTetgen, SmeshWithCompanionNodeFile) {
  write_file("split.node", "4 3 0 0\n0 0 0 0\n1 1 0 0\n2 0 1 0\n3 0 0 1\n");
  const auto soup = importers::read_tetgen(
      write_file("split.smesh", "0 3 0 0\n4 0\n3 0 1 2\n3 0 1 3\n3 1 2 3\n3 0 2 3\n"));
  EXPECT_EQ(soup.points.size(), 4u);
  EXPECT_EQ(soup.polygons.size(), 4u);
}

TEST(ImportTetgen, NodeFileIsAPointSet) {
  const auto soup = importers::read_tetgen(
      write_file("cloud.node", "3 3 1 0\n0 0 0 0 5\n1 1 0 0 5\n2 0 1 0 5\n"));
  EXPECT_EQ(soup.points.size(), 3u);
  EXPECT_FALSE(soup.expects_volume);
}

TEST(ImportTetgenMalformed, MissingFileIsUnreadable) {
  const auto e = read_error(std::string(COLLARMESH_BINARY_DIR) + "/no/such/file.smesh");
  EXPECT_EQ(e.kind(), ErrorKind::unreadable);
}

TEST(ImportTetgenMalformed, EmptyFile) {
  const auto e = read_error(write_file("empty.smesh", "# nothing\n\n"));
  EXPECT_EQ(e.kind(), ErrorKind::malformed);
  EXPECT_NE(std::string(e.what()).find("empty file"), std::string::npos);
}

TEST(ImportTetgenMalformed, Truncated) {
  std::string s(kWedge);
  s = s.substr(0, s.find("3 1 3 5 4"));
  const auto e = read_error(write_file("truncated.smesh", s));
  EXPECT_EQ(e.kind(), ErrorKind::malformed);
  EXPECT_NE(std::string(e.what()).find("unexpected end of file"), std::string::npos);
  EXPECT_NE(std::string(e.what()).find("truncated.smesh:"), std::string::npos);
}

TEST(ImportTetgenMalformed, WrongNodeCount) {
  std::string s(kWedge);
  s.replace(s.find("6 3 0 0"), 7, "7 3 0 0");
  const auto e = read_error(write_file("count.smesh", s));
  EXPECT_EQ(e.kind(), ErrorKind::malformed);
  EXPECT_EQ(e.line(), 9); // the facet header read as node 6
}

TEST(ImportTetgenMalformed, NaNCoordinate) {
  std::string s(kWedge);
  s.replace(s.find("4 1 0 0.1"), 9, "4 1 0 nan");
  const auto e = read_error(write_file("nan.smesh", s));
  EXPECT_EQ(e.kind(), ErrorKind::malformed);
  EXPECT_EQ(e.line(), 7);
  EXPECT_NE(std::string(e.what()).find("not a finite number"), std::string::npos);
}

TEST(ImportTetgenMalformed, IndexOutOfRange) {
  std::string s(kWedge);
  s.replace(s.find("3 1 3 5 4"), 9, "3 1 3 6 4");
  const auto e = read_error(write_file("range.smesh", s));
  EXPECT_EQ(e.kind(), ErrorKind::malformed);
  EXPECT_EQ(e.line(), 13);
  EXPECT_NE(std::string(e.what()).find("vertex index 6 out of range"), std::string::npos);
}

TEST(ImportTetgenMalformed, HugeDeclaredCount) {
  const auto e = read_error(write_file("huge.smesh", "99999999999 3 0 0\n0 0 0 0\n"));
  EXPECT_EQ(e.kind(), ErrorKind::malformed);
  EXPECT_NE(std::string(e.what()).find("bytes left"), std::string::npos);
}

TEST(ImportTetgenMalformed, BinaryGarbage) {
  std::string garbage;
  for (int i = 0; i < 512; ++i)
    garbage += static_cast<char>((i * 37 + 11) % 256);
  const auto e = read_error(write_file("garbage.poly", garbage));
  EXPECT_EQ(e.kind(), ErrorKind::malformed);
}

TEST(ImportTetgenMalformed, NodesOutOfSequence) {
  const auto e = read_error(write_file("seq.node", "3 3 0 0\n0 0 0 0\n2 1 0 0\n1 0 1 0\n"));
  EXPECT_EQ(e.kind(), ErrorKind::malformed);
  EXPECT_EQ(e.line(), 3);
}

TEST(ImportTetgenMalformed, MissingCompanionNodeFile) {
  const auto e = read_error(write_file("lonely.smesh", "0 3 0 0\n1 0\n3 0 1 2\n"));
  EXPECT_EQ(e.kind(), ErrorKind::malformed);
  EXPECT_NE(std::string(e.what()).find("lonely.node"), std::string::npos);
}

TEST(ImportTetgenCorpus, EveryTestingDraftReads) {
  COLLARMESH_CORPUS_OR_SKIP(wedge, "testingdrafts/wedge-1.smesh");
  for (const char* f : {"wedge-1", "wedge-10", "spike-1-10", "slit-1", "stanfordbunny"}) {
    const auto soup = importers::read_tetgen(
        collarmesh::test::corpus(std::string("testingdrafts/") + f + ".smesh"));
    EXPECT_GT(soup.polygons.size(), 0u) << f;
  }
}
