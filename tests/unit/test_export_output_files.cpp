// Exporters: output files appear whole or not at all (exporters/output_files.hpp).
#include "output_files.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <stdexcept>
#include <string>

namespace fs = std::filesystem;
using collarmesh::exporters::discard_partial_outputs;
using collarmesh::exporters::kPartialSuffix;
using collarmesh::exporters::OutputBatch;
using collarmesh::exporters::TextFile;

namespace {

// A fresh folder per test, under the build's test folder.
fs::path folder(const std::string& name) {
  const fs::path d = fs::path(COLLARMESH_BINARY_DIR) / "output_files" / name;
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

bool present(const fs::path& p) {
  return fs::exists(p);
}

fs::path partial(const fs::path& p) {
  return fs::path(p.string() + kPartialSuffix);
}

} // namespace

TEST(OutputFiles, WrittenUnderTheTemporaryAndRenamedWhenClosed) {
  const fs::path out = folder("alone") / "a.mesh";
  TextFile f(out.string());
  std::fputs("MeshVersionFormatted 2\n", f.get());
  EXPECT_TRUE(present(partial(out)));
  EXPECT_FALSE(present(out));
  f.close();
  EXPECT_TRUE(present(out));
  EXPECT_FALSE(present(partial(out)));
  EXPECT_EQ(fs::file_size(out), 23u);
}

TEST(OutputFiles, AFileNeverClosedLeavesNothing) {
  const fs::path out = folder("unclosed") / "a.mesh";
  {
    TextFile f(out.string());
    std::fputs("half", f.get());
  }
  EXPECT_FALSE(present(out));
  EXPECT_FALSE(present(partial(out)));
}

TEST(OutputFiles, ABatchRenamesAllItsFilesAtCommitOnly) {
  const fs::path d = folder("batch");
  OutputBatch batch;
  for (const char* name : {"m.node", "m.ele"}) {
    TextFile f((d / name).string());
    std::fputs("1\n", f.get());
    f.close();
  }
  EXPECT_FALSE(present(d / "m.node"));
  EXPECT_TRUE(present(partial(d / "m.node")));
  batch.commit();
  for (const char* name : {"m.node", "m.ele"}) {
    EXPECT_TRUE(present(d / name)) << name;
    EXPECT_FALSE(present(partial(d / name))) << name;
  }
}

TEST(OutputFiles, ABatchLeftWithoutCommitRemovesItsFiles) {
  const fs::path d = folder("failed");
  try {
    OutputBatch batch;
    TextFile node((d / "m.node").string());
    node.close();
    TextFile ele((d / "m.ele").string());
    throw std::runtime_error("the writer failed half way");
  } catch (const std::runtime_error&) {
  }
  for (const char* name : {"m.node", "m.ele"}) {
    EXPECT_FALSE(present(d / name)) << name;
    EXPECT_FALSE(present(partial(d / name))) << name;
  }
}

TEST(OutputFiles, AnInnerBatchJoinsTheOuterOne) {
  const fs::path d = folder("nested");
  OutputBatch outer;
  {
    OutputBatch inner;
    TextFile f((d / "a.vtu").string());
    f.close();
    inner.commit(); // the outer batch's commit is the one that renames
  }
  EXPECT_FALSE(present(d / "a.vtu"));
  outer.commit();
  EXPECT_TRUE(present(d / "a.vtu"));
}

TEST(OutputFiles, DiscardRemovesEveryTemporaryOpenOrClosed) {
  // What the command line's signal handler calls before it ends the process.
  const fs::path d = folder("discard");
  OutputBatch batch;
  TextFile closed((d / "m.node").string());
  closed.close();
  TextFile open((d / "m.ele").string());
  std::fputs("half", open.get());
  std::fflush(open.get());
  discard_partial_outputs();
  EXPECT_FALSE(present(partial(d / "m.node")));
  EXPECT_FALSE(present(partial(d / "m.ele")));
  EXPECT_FALSE(present(d / "m.node"));
}

TEST(OutputFiles, AFolderThatCannotBeWrittenIsNamed) {
  const fs::path out = folder("missing") / "no" / "such" / "folder" / "a.mesh";
  try {
    TextFile f(out.string());
    FAIL() << "opened " << out;
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(out.string()), std::string::npos) << e.what();
  }
}
