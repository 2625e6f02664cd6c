// Import stage: a line-aware tokenizer for the plain text formats (TetGen, Medit).
//
// It knows lines, comments and numbers, nothing about any format; every failure it reports is
// an InputError(malformed) at `file:line`. Declared counts are checked against what the file can
// hold before anything is reserved, so a forged count cannot exhaust memory.
#pragma once

#include "collarmesh/errors.hpp"

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace collarmesh::importers {

class TextScanner {
public:
  /// Reads the whole file; throws unreadable if it cannot. `comment` starts a comment to the end
  /// of the line.
  TextScanner(const std::string& path, char comment);

  const std::string& path() const { return path_; }
  /// Line of the token next() would return (or of the last token at the end of the file).
  long line() const { return line_; }
  std::size_t size_bytes() const { return text_.size(); }
  /// Line of the next token (skips blanks and comments to find it).
  long token_line() {
    skip_blanks_and_comments(true);
    return line_;
  }

  /// True at the end of the file (only whitespace and comments remain).
  bool at_end();
  /// The next token; throws malformed with `what_expected` at the end of the file.
  std::string_view next(const char* what_expected);
  /// Moves to the start of the next line, dropping what is left of the current one.
  void skip_rest_of_line();
  /// True if the current line has no more tokens.
  bool end_of_line();

  /// The next token as a finite double; NaN, Inf and garbage are malformed.
  double real(const char* what);
  /// The next token as an integer in [lo, hi].
  long long integer(const char* what, long long lo, long long hi);
  /// A declared count, checked to fit in what is left of the file at `min_bytes_each` bytes per
  /// item, so that a huge declared count is reported instead of allocated.
  std::size_t count(const char* what, std::size_t min_bytes_each);

  [[noreturn]] void fail(const std::string& message) const;
  [[noreturn]] void fail_at(long line, const std::string& message) const;

private:
  void skip_blanks_and_comments(bool cross_lines);
  std::string path_;
  std::string text_;
  std::size_t pos_ = 0;
  long line_ = 1;
  char comment_;
};

/// The directory part and stem of a path: "a/b/c.smesh" -> "a/b/c".
std::string strip_extension(const std::string& path);

} // namespace collarmesh::importers
