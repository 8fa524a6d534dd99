#include "apps/interruptible_reader.h"

#include "libbundle/util/interrupt.h"

namespace bundle {

StatusOr<RgbdFrame> InterruptibleReader::ReadFrame(int index) const {
  const Status interrupted =
      CheckInterrupt("before reading frame " + std::to_string(index));
  if (!interrupted.ok()) {
    int refused = first_refused_.load();
    while ((refused < 0 || index < refused) &&
           !first_refused_.compare_exchange_weak(refused, index)) {
    }
    return interrupted;
  }
  StatusOr<RgbdFrame> frame = base_->ReadFrame(index);
  if (frame.ok()) {
    ++num_read_;
  } else {
    std::lock_guard<std::mutex> lock(failure_mutex_);
    if (first_failed_ < 0 || index < first_failed_) {
      first_failed_ = index;
      first_failure_ = frame.status();
    }
  }
  return frame;
}

Status InterruptibleReader::FirstFailure() const {
  std::lock_guard<std::mutex> lock(failure_mutex_);
  return first_failure_;
}

void InterruptibleReader::Reset() {
  first_refused_ = -1;
  num_read_ = 0;
  std::lock_guard<std::mutex> lock(failure_mutex_);
  first_failed_ = -1;
  first_failure_ = Status::Ok();
}

Status CheckStageInterrupt(const std::string& stage,
                           const InterruptibleReader& reader,
                           const std::string& outputs) {
  const int refused = reader.FirstRefusedFrame();
  const int read = reader.NumFramesRead();
  const std::string where =
      refused >= 0 ? "stopped before frame " + std::to_string(refused) +
                         " of " + std::to_string(reader.NumFrames())
      : read < reader.NumFrames()
          ? "stopped after reading " + std::to_string(read) + " of " +
                std::to_string(reader.NumFrames()) + " frames"
          : "after reading its frames";
  return CheckInterrupt("during " + stage + " (" + where + "); " + outputs);
}

}  // namespace bundle
