// Exporters: output files appear whole or not at all.
//
// Every writer writes under a temporary name beside the final one (NAME.collarmesh-partial, in
// the same folder, so that the rename is atomic) and renames when its files are complete. The
// files of one write (TetGen's .node, .ele and .face) are renamed together, at the end of the
// outermost OutputBatch, with SIGINT and SIGTERM blocked. An interrupted run (the command line's
// signal handler calls discard_partial_outputs) leaves neither a file under a name the user asked
// for nor a temporary. May touch: files it was asked to write, and their temporaries.
#pragma once

#include <cstddef>
#include <cstdio>
#include <string>
#include <vector>

namespace collarmesh::exporters {

/// The suffix of the temporary an output is written under.
inline constexpr const char* kPartialSuffix = ".collarmesh-partial";

/// The files written while it is alive, on this thread, are renamed to their final names by
/// commit(), all at once; without commit() (an exception, a failed write) they are removed.
/// Batches nest: an inner one joins the outer, whose commit() is the one that renames.
class OutputBatch {
public:
  OutputBatch();
  ~OutputBatch();
  OutputBatch(const OutputBatch&) = delete;
  OutputBatch& operator=(const OutputBatch&) = delete;
  /// Renames every file of the batch, all of them closed (throws std::runtime_error if one is
  /// still open or a rename fails; the rest are then removed).
  void commit();

private:
  friend class TextFile;
  bool joined_ = false;
  bool committed_ = false;
  std::vector<std::size_t> slots_;
};

/// A file opened for writing under its temporary name; close() checks that nothing was lost.
/// Outside a batch, close() also renames it; in one, the batch's commit() does. Destroyed before
/// close(), it removes its temporary.
class TextFile {
public:
  explicit TextFile(const std::string& path);
  ~TextFile();
  TextFile(const TextFile&) = delete;
  TextFile& operator=(const TextFile&) = delete;
  std::FILE* get() const { return f_; }
  /// Throws std::runtime_error naming the file if anything written was lost.
  void close();

private:
  void forget_in_batch(); // its temporary is removed: the batch must not rename it
  std::string path_;
  std::size_t slot_;
  std::FILE* f_;
  OutputBatch* batch_;
};

/// Removes the temporary of every output not yet renamed, open or closed, on any thread.
/// Async-signal-safe (unlink(2) over a fixed table): for a signal handler before _exit.
void discard_partial_outputs() noexcept;

} // namespace collarmesh::exporters
