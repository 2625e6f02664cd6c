// Tests: small helpers shared by the unit tests (files written by the tests, corpus paths).
#pragma once

#include "collarmesh/errors.hpp"
#include "collarmesh/surface_soup.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <sys/stat.h>

namespace collarmesh::test {

/// A scratch directory of the running test alone (CTest runs test cases in parallel).
inline std::string scratch_dir() {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  std::string name = info ? std::string(info->test_suite_name()) + "." + info->name() : "global";
  for (char& c : name)
    if (c == '/') c = '_';
  const std::filesystem::path dir = std::filesystem::path(COLLARMESH_BINARY_DIR) / "scratch" / name;
  std::filesystem::create_directories(dir);
  return dir.string();
}

/// Writes `bytes` to a file named `name` in the test's scratch directory; returns its path.
inline std::string write_file(const std::string& name, const std::string& bytes) {
  const std::string path = scratch_dir() + "/" + name;
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  EXPECT_TRUE(out.good()) << path;
  return path;
}

/// Path of a corpus file, or empty (and the test should GTEST_SKIP) when the corpus is absent.
inline std::string corpus(const std::string& rel) {
  const std::string path = std::string(COLLARMESH_CORPUS) + "/" + rel;
  struct stat st;
  return ::stat(path.c_str(), &st) == 0 ? path : std::string();
}

/// Runs `read(path)` expecting an InputError of `kind` that names the file and whose message has
/// `fragment`; `line` > 0 asks for that line, 0 for none, -1 for any.
template <class Read>
void expect_read_error(Read read, const std::string& path, ErrorKind kind,
                       const std::string& fragment, long line = -1) {
  try {
    SurfaceSoup soup = read(path);
    ADD_FAILURE() << path << ": read without error (" << soup.points.size() << " points, "
                  << soup.polygons.size() << " polygons), expected: " << fragment;
  } catch (const InputError& e) {
    EXPECT_EQ(static_cast<int>(e.kind()), static_cast<int>(kind)) << e.what();
    EXPECT_EQ(e.file(), path) << e.what();
    EXPECT_EQ(std::string(e.what()).rfind(path, 0), 0u) << e.what();
    EXPECT_NE(e.message().find(fragment), std::string::npos)
        << "message: " << e.what() << "\nexpected to contain: " << fragment;
    if (line >= 0) {
      EXPECT_EQ(e.line(), line) << e.what();
    }
  }
}

#define COLLARMESH_CORPUS_OR_SKIP(var, rel)                                                        \
  const std::string var = ::collarmesh::test::corpus(rel);                                         \
  if (var.empty()) GTEST_SKIP() << "corpus file " << rel << " not present (../shared/corpus)"

} // namespace collarmesh::test
