// Tests: small helpers shared by the unit tests (files written by the tests, corpus paths).
#pragma once

#include <gtest/gtest.h>

#include <fstream>
#include <string>
#include <sys/stat.h>

namespace collarmesh::test {

/// Writes `content` to a file named `name` in the tests' scratch directory; returns its path.
inline std::string write_file(const std::string& name, const std::string& content) {
  const std::string dir = std::string(COLLARMESH_BINARY_DIR) + "/scratch";
  ::mkdir(dir.c_str(), 0755);
  const std::string path = dir + "/" + name;
  std::ofstream(path, std::ios::binary) << content;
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
