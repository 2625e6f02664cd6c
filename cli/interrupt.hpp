// Command line: Ctrl-C (SIGINT) and SIGTERM. While a run polls for them (`collarmesh mesh`
// between its progress reports), the first asks it to stop at its next check, and it ends with
// nothing written; otherwise, or at the second signal, the process ends at once. Either way no
// output file is left half written (exporters/output_files.hpp) and the exit code is 128 plus
// the signal's number: 130 for Ctrl-C, 143 for SIGTERM.
#pragma once

namespace collarmesh::cli {

/// Installs the handlers; once, at the start of main.
void install_interrupt_handlers();

/// While true, a first signal only sets interrupt_signal() for the run to poll.
void set_interrupt_polled(bool polled);

/// set_interrupt_polled(true) for its lifetime.
class InterruptPolled {
public:
  InterruptPolled() { set_interrupt_polled(true); }
  ~InterruptPolled() { set_interrupt_polled(false); }
  InterruptPolled(const InterruptPolled&) = delete;
  InterruptPolled& operator=(const InterruptPolled&) = delete;
};

/// The signal that asked the run to stop, 0 if none.
int interrupt_signal();

} // namespace collarmesh::cli
