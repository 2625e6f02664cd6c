// Import stage: the line-aware tokenizer of the plain text formats.
#include "text_scanner.hpp"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>

namespace collarmesh::importers {

namespace {
bool is_blank(char c) {
  return c == ' ' || c == '\t' || c == '\r' || c == '\f' || c == '\v';
}
} // namespace

TextScanner::TextScanner(const std::string& path, char comment) : path_(path), comment_(comment) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(ErrorKind::unreadable, path, 0, "cannot open file for reading");
  std::ostringstream buf;
  buf << in.rdbuf();
  if (in.bad()) throw InputError(ErrorKind::unreadable, path, 0, "read error");
  text_ = std::move(buf).str();
  // A text format holds no NUL bytes: binary garbage is named as such rather than as a
  // confusing number error further down.
  auto nul = text_.find('\0');
  if (nul != std::string::npos) {
    long line = 1;
    for (std::size_t i = 0; i < nul; ++i)
      line += text_[i] == '\n';
    fail_at(line, "binary data (NUL byte) in a text file");
  }
}

void TextScanner::skip_blanks_and_comments(bool cross_lines) {
  while (pos_ < text_.size()) {
    char c = text_[pos_];
    if (is_blank(c)) {
      ++pos_;
    } else if (c == comment_) {
      while (pos_ < text_.size() && text_[pos_] != '\n')
        ++pos_;
    } else if (c == '\n' && cross_lines) {
      ++pos_;
      ++line_;
    } else {
      return;
    }
  }
}

bool TextScanner::at_end() {
  skip_blanks_and_comments(true);
  return pos_ >= text_.size();
}

bool TextScanner::end_of_line() {
  skip_blanks_and_comments(false);
  return pos_ >= text_.size() || text_[pos_] == '\n';
}

void TextScanner::skip_rest_of_line() {
  while (pos_ < text_.size() && text_[pos_] != '\n')
    ++pos_;
}

std::string_view TextScanner::next(const char* what_expected) {
  skip_blanks_and_comments(true);
  if (pos_ >= text_.size()) fail(std::string("unexpected end of file, expected ") + what_expected);
  std::size_t start = pos_;
  while (pos_ < text_.size() && !is_blank(text_[pos_]) && text_[pos_] != '\n' &&
         text_[pos_] != comment_)
    ++pos_;
  return std::string_view(text_).substr(start, pos_ - start);
}

double TextScanner::real(const char* what) {
  std::string tok(next(what));
  errno = 0;
  char* end = nullptr;
  double v = std::strtod(tok.c_str(), &end);
  if (end == tok.c_str() || *end != '\0')
    fail(std::string("expected ") + what + " (a number), found '" + tok + "'");
  if (!std::isfinite(v) || errno == ERANGE)
    fail(std::string(what) + " is not a finite number: '" + tok + "'");
  return v;
}

long long TextScanner::integer(const char* what, long long lo, long long hi) {
  std::string tok(next(what));
  errno = 0;
  char* end = nullptr;
  long long v = std::strtoll(tok.c_str(), &end, 10);
  if (end == tok.c_str() || *end != '\0')
    fail(std::string("expected ") + what + " (an integer), found '" + tok + "'");
  if (errno == ERANGE || v < lo || v > hi)
    fail(std::string(what) + " " + tok + " is out of range [" + std::to_string(lo) + ", " +
         std::to_string(hi) + "]");
  return v;
}

std::size_t TextScanner::count(const char* what, std::size_t min_bytes_each) {
  long long n = integer(what, 0, (1LL << 40));
  std::size_t left = text_.size() - pos_;
  if (min_bytes_each > 0 && static_cast<unsigned long long>(n) > left / min_bytes_each + 1)
    fail(std::string(what) + " " + std::to_string(n) + " is more than the " + std::to_string(left) +
         " bytes left in the file can hold");
  return static_cast<std::size_t>(n);
}

void TextScanner::fail(const std::string& message) const {
  fail_at(line_, message);
}

void TextScanner::fail_at(long line, const std::string& message) const {
  throw InputError(ErrorKind::malformed, path_, line, message);
}

std::string strip_extension(const std::string& path) {
  auto slash = path.find_last_of('/');
  auto dot = path.find_last_of('.');
  if (dot == std::string::npos || (slash != std::string::npos && dot < slash)) return path;
  return path.substr(0, dot);
}

} // namespace collarmesh::importers
