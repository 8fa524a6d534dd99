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
  if (frame.ok()) ++num_read_;
  return frame;
}

void InterruptibleReader::Reset() {
  first_refused_ = -1;
  num_read_ = 0;
}

Status CheckStageInterrupt(const std::string& stage,
                           const InterruptibleReader& reader,
                           const std::string& outputs) {
  const int refused = reader.FirstRefusedFrame();
  const std::string where =
      refused >= 0 ? "stopped before frame " + std::to_string(refused) +
                         " of " + std::to_string(reader.NumFrames())
                   : "after reading its frames";
  return CheckInterrupt("during " + stage + " (" + where + "); " + outputs);
}

}  // namespace bundle
