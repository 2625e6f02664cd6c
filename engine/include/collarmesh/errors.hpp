// collarmesh public types: the errors every stage may raise, and the exit codes the CLI maps
// them to. The codes are part of the command line's contract (see `collarmesh --help`).
#pragma once

#include <stdexcept>
#include <string>

namespace collarmesh {

enum class ExitCode : int {
  ok = 0,
  internal = 1,    ///< a bug in collarmesh: please report it
  usage = 2,       ///< bad command line
  unreadable = 3,  ///< file missing, not readable, unknown format, or its reader crashed
  malformed = 4,   ///< the file does not follow its format (`file:line: what`)
  invalid_plc = 5, ///< the file reads, but is not a valid PLC (which elements, where)
  // 6 is the groom command's failed verdict (cli/groom.hpp)
  limit_reached = 7, ///< a run stopped at a limit the user can raise (the vertex guard)
  time_limit = 8,    ///< a run stopped at the time limit the user gave (`--time-limit`)
  // 130 and 143: interrupted by SIGINT (Ctrl-C) or SIGTERM (cli/interrupt.hpp)
};

enum class ErrorKind { unreadable, malformed, invalid_plc };

inline ExitCode exit_code_of(ErrorKind k) {
  switch (k) {
  case ErrorKind::unreadable:
    return ExitCode::unreadable;
  case ErrorKind::malformed:
    return ExitCode::malformed;
  case ErrorKind::invalid_plc:
    return ExitCode::invalid_plc;
  }
  return ExitCode::internal;
}

/// The name of an error kind, as reports and the CAD reader's child process spell it.
inline const char* to_string(ErrorKind k) {
  switch (k) {
  case ErrorKind::unreadable:
    return "unreadable";
  case ErrorKind::malformed:
    return "malformed";
  case ErrorKind::invalid_plc:
    return "invalid_plc";
  }
  return "unreadable";
}

/// The error kind named `name` by to_string; unreadable for any other name.
inline ErrorKind error_kind_named(const std::string& name) {
  if (name == "malformed") return ErrorKind::malformed;
  if (name == "invalid_plc") return ErrorKind::invalid_plc;
  return ErrorKind::unreadable;
}

/// An error in the user's input. `what()` is the full message, already prefixed with the file
/// (and line, where there is one) in the `file:line: what` form compilers use.
class InputError : public std::runtime_error {
public:
  InputError(ErrorKind kind, const std::string& file, long line, const std::string& message)
      : std::runtime_error(format(file, line, message)), kind_(kind), file_(file), line_(line),
        message_(message) {}

  ErrorKind kind() const { return kind_; }
  const std::string& file() const { return file_; }
  long line() const { return line_; } ///< 0 when the error has no line
  const std::string& message() const { return message_; }

private:
  static std::string format(const std::string& file, long line, const std::string& message) {
    std::string s = file;
    if (line > 0) s += ":" + std::to_string(line);
    if (!s.empty()) s += ": ";
    return s + message;
  }
  ErrorKind kind_;
  std::string file_;
  long line_;
  std::string message_;
};

} // namespace collarmesh
