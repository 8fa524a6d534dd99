// Progress of long stages: a live line on a TTY (done/total, rate, ETA), and
// nothing but a final summary line when stderr is not a terminal (logs, CI).
#ifndef LIBBUNDLE_UTIL_PROGRESS_H_
#define LIBBUNDLE_UTIL_PROGRESS_H_

#include <cstdint>
#include <cstdio>
#include <string>

#include "libbundle/util/timer.h"

namespace bundle {

class Progress {
 public:
  // `stage` names the work ("render", "integrate"); `total` is the unit count.
  // With `enabled` false nothing is ever printed.
  Progress(std::string stage, int64_t total, bool enabled = true,
           std::FILE* out = stderr);
  ~Progress();  // Calls Finish() if not done yet.

  // Marks `n` more units done. Thread-compatible, not thread-safe: call it from
  // one thread.
  void Advance(int64_t n = 1);
  // Prints the final line "stage: N/N in T s (R/s)" once, with
  // "; interrupted by SIGINT" appended after a signal (interrupt.h).
  void Finish();

  // Formats the status line, e.g. "render 12/300 (4.1/s, ETA 70 s)".
  static std::string FormatLine(const std::string& stage, int64_t done,
                                int64_t total, double elapsed_s);

 private:
  std::string stage_;
  int64_t total_;
  int64_t done_ = 0;
  bool enabled_;
  bool tty_;
  bool finished_ = false;
  std::FILE* out_;
  Timer timer_;
  double last_print_s_ = -1.0;
};

}  // namespace bundle

#endif  // LIBBUNDLE_UTIL_PROGRESS_H_
