// Graceful interruption of long runs by SIGINT (Ctrl-C) or SIGTERM.
//
// InstallInterruptHandlers() replaces the default action of both signals by a
// handler that only records the signal number in the process's interrupt
// flag. That flag is the one piece of global state in bundlekit, and it is
// unavoidable: a signal handler can reach nothing else. Long runs poll
// InterruptSignal() between frames and between stages and stop cleanly with
// a Cancelled status saying where; since every output is written atomically
// (file_util.h), an interrupted run leaves each output either complete or
// untouched, and no temp file behind.
//
// A second signal while the first is still pending restores the default
// action and re-raises it: the process dies at once (the user insisted). A
// temp file of a write in progress at that moment can remain.
//
// Library code never installs the handlers; apps do, once, in main().
#ifndef LIBBUNDLE_UTIL_INTERRUPT_H_
#define LIBBUNDLE_UTIL_INTERRUPT_H_

#include <string>

#include "libbundle/util/status.h"

namespace bundle {

// Installs the SIGINT and SIGTERM handlers. Idempotent.
void InstallInterruptHandlers();

// The signal received since the handlers were installed (SIGINT or SIGTERM),
// or 0 when none. Async-signal-safe and cheap (one relaxed atomic load).
int InterruptSignal();

// "SIGINT", "SIGTERM", else "signal N".
std::string SignalName(int signal_number);

// Cancelled("interrupted by SIGINT " + where) when a signal was received,
// else Ok. `where` says what was stopped, e.g. "during fusion".
Status CheckInterrupt(const std::string& where);

// Records `signal_number` as if it had been received (0 clears the flag).
// For tests of the code that polls the flag.
void SetInterruptSignalForTesting(int signal_number);

}  // namespace bundle

#endif  // LIBBUNDLE_UTIL_INTERRUPT_H_
