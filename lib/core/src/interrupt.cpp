#include "terramap/core/interrupt.hpp"

#include <signal.h>
#include <unistd.h>

#include <atomic>
#include <cstring>

namespace terramap {
namespace {

constexpr int kSlots = 64;
constexpr size_t kPathMax = 4096;
// Slot states: 0 free, 1 being written, 2 holds a path.
std::atomic<int> g_state[kSlots];
char g_path[kSlots][kPathMax];
volatile sig_atomic_t g_signal = 0;

const char* signalName(int sig) {
  switch (sig) {
    case SIGINT: return "SIGINT";
    case SIGTERM: return "SIGTERM";
    case SIGHUP: return "SIGHUP";
  }
  return "a signal";
}

extern "C" void onSignal(int sig) {
  if (g_signal == 0) {
    g_signal = sig;  // the command stops at its next checkpoint
    return;
  }
  // Second signal: remove what can be removed safely in a handler, then exit.
  for (int k = 0; k < kSlots; ++k)
    if (g_state[k].load(std::memory_order_acquire) == 2) ::unlink(g_path[k]);
  static const char msg[] = "terramap: interrupted twice, exiting now\n";
  ssize_t w = ::write(2, msg, sizeof(msg) - 1);
  (void)w;
  ::_exit(128 + sig);
}

}  // namespace

Interrupted::Interrupted(int sig) : Interrupted(sig, "no output was changed") {}

Interrupted::Interrupted(int sig, const std::string& outcome)
    : Error(std::string("interrupted by ") + signalName(sig) + "; " + outcome), sig_(sig) {}

void installInterruptHandlers() {
  static const bool done = [] {
    struct sigaction sa;
    std::memset(&sa, 0, sizeof sa);
    sa.sa_handler = onSignal;
    sigemptyset(&sa.sa_mask);
    sa.sa_flags = SA_RESTART;
    for (int s : {SIGINT, SIGTERM, SIGHUP}) {
      // A signal the parent set to be ignored (nohup, a background job) stays ignored.
      struct sigaction old;
      if (sigaction(s, nullptr, &old) == 0 && old.sa_handler == SIG_IGN) continue;
      sigaction(s, &sa, nullptr);
    }
    return true;
  }();
  (void)done;
}

int interruptSignal() { return int(g_signal); }

void throwIfInterrupted() {
  if (g_signal != 0) throw Interrupted(int(g_signal));
}

int registerTemporary(const std::string& path) {
  if (path.size() >= kPathMax) return -1;
  for (int k = 0; k < kSlots; ++k) {
    int expected = 0;
    if (g_state[k].compare_exchange_strong(expected, 1, std::memory_order_acq_rel)) {
      std::memcpy(g_path[k], path.c_str(), path.size() + 1);
      g_state[k].store(2, std::memory_order_release);
      return k;
    }
  }
  return -1;
}

void unregisterTemporary(int slot) {
  if (slot >= 0 && slot < kSlots) g_state[slot].store(0, std::memory_order_release);
}

}  // namespace terramap
