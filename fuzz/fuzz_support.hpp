// Fuzzing: what the targets share: the input file the bytes become, and the rule that only the
// errors collarmesh documents for bad input may come out (anything else aborts, a finding).
#pragma once

#include "collarmesh/errors.hpp"

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <fstream>
#include <string>
#include <typeinfo>

#include <unistd.h>

namespace collarmesh::fuzz {

/// Writes the bytes to input.EXTENSION in a folder of this process under TMPDIR (or /tmp), and
/// returns its path; the same file each run.
inline std::string write_input(const std::uint8_t* data, std::size_t size, const char* extension) {
  static const std::string folder = [] {
    const char* tmp = std::getenv("TMPDIR");
    const std::string d =
        std::string(tmp && *tmp ? tmp : "/tmp") + "/collarmesh-fuzz-" + std::to_string(::getpid());
    std::filesystem::create_directories(d);
    return d;
  }();
  const std::string path = folder + "/input." + extension;
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  out.close();
  if (!out) std::abort();
  return path;
}

/// Runs f; InputError (and the types in Allowed) are answers, any other exception a finding.
template <class... Allowed, class F> void expect_only_input_errors(F&& f) {
  try {
    try {
      f();
    } catch (const InputError&) {
    } catch (const std::bad_alloc&) {
      // Memory must be bounded by the file, never by a declared count: a finding too.
      std::fprintf(stderr, "fuzz: std::bad_alloc\n");
      std::abort();
    }
  } catch (const std::exception& e) {
    bool allowed = ((dynamic_cast<const Allowed*>(&e) != nullptr) || ...);
    if (!allowed) {
      std::fprintf(stderr, "fuzz: unexpected %s: %s\n", typeid(e).name(), e.what());
      std::abort();
    }
  }
}

} // namespace collarmesh::fuzz
