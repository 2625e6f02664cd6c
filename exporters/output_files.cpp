// Exporters: output files appear whole or not at all (see output_files.hpp).
#include "output_files.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <cerrno>
#include <csignal>
#include <cstring>
#include <stdexcept>

#include <pthread.h>
#include <unistd.h>

namespace collarmesh::exporters {

namespace {

// The temporaries not yet renamed, in a fixed table a signal handler can walk without locks or
// allocation. A slot is free, being filled (skipped by the handler), or holds an open or a
// closed temporary.
enum SlotState : int { kFree, kFilling, kOpen, kClosed };

struct Slot {
  std::atomic<int> state{kFree};
  char temp[4096] = {};
};

constexpr std::size_t kSlots = 64;
std::array<Slot, kSlots> g_slots;

thread_local OutputBatch* t_batch = nullptr;

std::size_t acquire(const std::string& temp) {
  if (temp.size() >= sizeof(Slot::temp))
    throw std::runtime_error(fmt::format("cannot write {}: the path is too long", temp));
  for (std::size_t i = 0; i < kSlots; ++i) {
    int expected = kFree;
    if (g_slots[i].state.compare_exchange_strong(expected, kFilling)) {
      std::memcpy(g_slots[i].temp, temp.c_str(), temp.size() + 1);
      g_slots[i].state.store(kOpen);
      return i;
    }
  }
  throw std::runtime_error(
      fmt::format("cannot write {}: more than {} output files open at once", temp, kSlots));
}

void release(std::size_t slot) {
  g_slots[slot].state.store(kFilling); // the handler skips it from here on
  g_slots[slot].state.store(kFree);
}

void remove_and_release(std::size_t slot) {
  ::unlink(g_slots[slot].temp);
  release(slot);
}

std::string final_name(std::size_t slot) {
  const std::string temp = g_slots[slot].temp;
  return temp.substr(0, temp.size() - std::strlen(kPartialSuffix));
}

// SIGINT and SIGTERM held back on this thread while the batch's renames run.
class SignalsHeld {
public:
  SignalsHeld() {
    sigset_t held;
    sigemptyset(&held);
    sigaddset(&held, SIGINT);
    sigaddset(&held, SIGTERM);
    pthread_sigmask(SIG_BLOCK, &held, &previous_);
  }
  ~SignalsHeld() { pthread_sigmask(SIG_SETMASK, &previous_, nullptr); }

private:
  sigset_t previous_;
};

} // namespace

OutputBatch::OutputBatch() {
  if (t_batch)
    joined_ = true;
  else
    t_batch = this;
}

OutputBatch::~OutputBatch() {
  if (joined_) return;
  t_batch = nullptr;
  if (!committed_)
    for (auto s : slots_)
      remove_and_release(s);
}

void OutputBatch::commit() {
  if (joined_) return;
  std::string error;
  {
    const SignalsHeld held;
    for (auto s : slots_) {
      if (!error.empty()) {
        remove_and_release(s);
        continue;
      }
      const std::string to = final_name(s);
      if (g_slots[s].state.load() != kClosed)
        error = fmt::format("{} was not closed before its batch was committed", to);
      else if (std::rename(g_slots[s].temp, to.c_str()) != 0)
        error = fmt::format("cannot write {}: {}", to, std::strerror(errno));
      if (!error.empty())
        remove_and_release(s);
      else
        release(s);
    }
  }
  committed_ = true;
  slots_.clear();
  if (!error.empty()) throw std::runtime_error(error);
}

TextFile::TextFile(const std::string& path)
    : path_(path), slot_(acquire(path + kPartialSuffix)), f_(nullptr), batch_(t_batch) {
  f_ = std::fopen(g_slots[slot_].temp, "w");
  if (!f_) {
    const std::string why = std::strerror(errno);
    release(slot_);
    throw std::runtime_error(fmt::format("cannot write {}: {}", path, why));
  }
  if (batch_) batch_->slots_.push_back(slot_);
}

TextFile::~TextFile() {
  if (!f_) return;
  std::fclose(f_);
  forget_in_batch();
  remove_and_release(slot_);
}

void TextFile::forget_in_batch() {
  if (!batch_) return;
  auto& slots = batch_->slots_;
  slots.erase(std::remove(slots.begin(), slots.end(), slot_), slots.end());
}

void TextFile::close() {
  const bool ok = std::ferror(f_) == 0;
  const bool closed = std::fclose(f_) == 0;
  f_ = nullptr;
  if (!ok || !closed) {
    forget_in_batch();
    remove_and_release(slot_);
    throw std::runtime_error(fmt::format("error writing {}", path_));
  }
  g_slots[slot_].state.store(kClosed);
  if (batch_) return; // the batch renames it
  const bool renamed = std::rename(g_slots[slot_].temp, path_.c_str()) == 0;
  const std::string why = renamed ? std::string() : std::strerror(errno);
  if (renamed)
    release(slot_);
  else
    remove_and_release(slot_);
  if (!renamed) throw std::runtime_error(fmt::format("cannot write {}: {}", path_, why));
}

void discard_partial_outputs() noexcept {
  for (auto& s : g_slots) {
    const int state = s.state.load();
    if (state == kOpen || state == kClosed) ::unlink(s.temp);
  }
}

} // namespace collarmesh::exporters
