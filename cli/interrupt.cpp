// Command line: Ctrl-C and SIGTERM (see interrupt.hpp).
#include "interrupt.hpp"

#include "output_files.hpp"

#include <atomic>
#include <csignal>
#include <cstring>

#include <unistd.h>

namespace collarmesh::cli {

namespace {

std::atomic<bool> g_polled{false};
std::atomic<int> g_signal{0};

void say(const char* text) {
  // write(2) is async-signal-safe; what it returns does not matter here.
  [[maybe_unused]] const auto n = ::write(STDERR_FILENO, text, std::strlen(text));
}

extern "C" void on_signal(int signal) {
  if (g_polled.load() && g_signal.exchange(signal) == 0) {
    say("\ncollarmesh: interrupted: stopping at the next check (again to quit at once)\n");
    return;
  }
  exporters::discard_partial_outputs();
  say("\ncollarmesh: interrupted\n");
  ::_exit(128 + signal);
}

} // namespace

void install_interrupt_handlers() {
  struct sigaction action {};
  action.sa_handler = on_signal;
  sigemptyset(&action.sa_mask);
  action.sa_flags = SA_RESTART;
  sigaction(SIGINT, &action, nullptr);
  sigaction(SIGTERM, &action, nullptr);
}

void set_interrupt_polled(bool polled) {
  g_polled.store(polled);
}

int interrupt_signal() {
  return g_signal.load();
}

} // namespace collarmesh::cli
