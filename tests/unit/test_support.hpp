// Tests: small helpers shared by the unit tests (files written by the tests, corpus paths).
#pragma once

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

#define COLLARMESH_CORPUS_OR_SKIP(var, rel)                                                        \
  const std::string var = ::collarmesh::test::corpus(rel);                                         \
  if (var.empty()) GTEST_SKIP() << "corpus file " << rel << " not present (../shared/corpus)"

} // namespace collarmesh::test
