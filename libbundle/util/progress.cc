#include "libbundle/util/progress.h"

#include <unistd.h>

#include <cmath>
#include <sstream>

#include "libbundle/util/interrupt.h"

namespace bundle {

Progress::Progress(std::string stage, int64_t total, bool enabled,
                   std::FILE* out)
    : stage_(std::move(stage)),
      total_(total),
      enabled_(enabled),
      tty_(out != nullptr && isatty(fileno(out))),
      out_(out) {}

Progress::~Progress() { Finish(); }

void Progress::Advance(int64_t n) {
  done_ += n;
  if (!enabled_ || !tty_) return;
  const double now = timer_.ElapsedSeconds();
  // Redraw at most ten times a second.
  if (last_print_s_ >= 0.0 && now - last_print_s_ < 0.1 && done_ < total_) {
    return;
  }
  last_print_s_ = now;
  std::fprintf(out_, "\r\033[K%s",
               FormatLine(stage_, done_, total_, now).c_str());
  std::fflush(out_);
}

void Progress::Finish() {
  if (finished_) return;
  finished_ = true;
  if (!enabled_ || out_ == nullptr) return;
  const double elapsed = timer_.ElapsedSeconds();
  std::ostringstream line;
  line.precision(3);
  line << stage_ << ": " << done_ << "/" << total_ << " in " << elapsed << " s";
  if (elapsed > 0.0) line << " (" << done_ / elapsed << "/s)";
  if (InterruptSignal() != 0) {
    line << "; interrupted by " << SignalName(InterruptSignal());
  }
  std::fprintf(out_, "%s%s\n", tty_ ? "\r\033[K" : "", line.str().c_str());
  std::fflush(out_);
}

std::string Progress::FormatLine(const std::string& stage, int64_t done,
                                 int64_t total, double elapsed_s) {
  std::ostringstream line;
  line.precision(3);
  line << stage << " " << done << "/" << total;
  if (elapsed_s > 0.0 && done > 0) {
    const double rate = done / elapsed_s;
    line << " (" << rate << "/s";
    if (total > done) {
      line << ", ETA " << std::lround((total - done) / rate) << " s";
    }
    line << ")";
  }
  return line.str();
}

}  // namespace bundle
