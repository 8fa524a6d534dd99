#include "libbundle/util/interrupt.h"

#include <signal.h>

#include <atomic>

namespace bundle {
namespace {

// The process's interrupt flag (see the header for why it is global).
std::atomic<int> interrupt_signal{0};
static_assert(std::atomic<int>::is_always_lock_free,
              "the interrupt flag must be usable from a signal handler");

extern "C" void HandleInterrupt(int signal_number) {
  int expected = 0;
  if (!interrupt_signal.compare_exchange_strong(expected, signal_number)) {
    // Second signal: give up on a clean stop.
    ::signal(signal_number, SIG_DFL);
    ::raise(signal_number);
  }
}

}  // namespace

void InstallInterruptHandlers() {
  struct sigaction action = {};
  action.sa_handler = HandleInterrupt;
  sigemptyset(&action.sa_mask);
  // Restart interrupted reads and writes: the run goes on until it polls.
  action.sa_flags = SA_RESTART;
  ::sigaction(SIGINT, &action, nullptr);
  ::sigaction(SIGTERM, &action, nullptr);
}

int InterruptSignal() {
  return interrupt_signal.load(std::memory_order_relaxed);
}

std::string SignalName(int signal_number) {
  switch (signal_number) {
    case SIGINT:
      return "SIGINT";
    case SIGTERM:
      return "SIGTERM";
    default:
      return "signal " + std::to_string(signal_number);
  }
}

Status CheckInterrupt(const std::string& where) {
  const int signal_number = InterruptSignal();
  if (signal_number == 0) return Status::Ok();
  return Cancelled("interrupted by " + SignalName(signal_number) + " " + where);
}

void SetInterruptSignalForTesting(int signal_number) {
  interrupt_signal.store(signal_number, std::memory_order_relaxed);
}

}  // namespace bundle
