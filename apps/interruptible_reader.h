// A SequenceReader that stops handing out frames once SIGINT or SIGTERM has
// arrived (libbundle/util/interrupt.h), so the stages that stream frames from
// the reader (bundling, fusion) run out within a frame and the app can stop
// at the next stage boundary. Library code needs no cancellation hook.
#ifndef APPS_INTERRUPTIBLE_READER_H_
#define APPS_INTERRUPTIBLE_READER_H_

#include <atomic>
#include <mutex>
#include <string>

#include "libbundle/io/sequence.h"

namespace bundle {

class InterruptibleReader : public SequenceReader {
 public:
  // `base` must outlive this reader.
  explicit InterruptibleReader(const SequenceReader* base) : base_(base) {}

  const SequenceInfo& info() const override { return base_->info(); }
  int NumFrames() const override { return base_->NumFrames(); }
  const FrameInfo& Frame(int index) const override {
    return base_->Frame(index);
  }
  // The base reader's frame, or Cancelled("interrupted by SIGINT before
  // reading frame N") once a signal was received. Thread-safe.
  StatusOr<RgbdFrame> ReadFrame(int index) const override;

  // The lowest frame index refused since the last Reset(); -1 if none.
  int FirstRefusedFrame() const { return first_refused_.load(); }
  // Frames the base reader returned since the last Reset().
  int NumFramesRead() const { return num_read_.load(); }
  // The error of the lowest-numbered frame the base reader failed to read
  // since the last Reset() (a bad frame: missing, corrupt, wrong size); Ok if
  // none. For --strict.
  Status FirstFailure() const;
  // Starts counting anew (before each stage).
  void Reset();

 private:
  const SequenceReader* base_;
  mutable std::atomic<int> first_refused_{-1};
  mutable std::atomic<int> num_read_{0};
  mutable std::mutex failure_mutex_;
  mutable int first_failed_ = -1;  // guarded by failure_mutex_
  mutable Status first_failure_;   // guarded by failure_mutex_
};

// Ok when no signal arrived; else Cancelled("interrupted by SIGINT during
// <stage> (stopped before frame K of N); <outputs>"), where K is the first
// frame `reader` refused ("stopped after reading R of N frames" when none
// was but the stage stopped early, "after reading its frames" when all were
// read) and
// `outputs` says what was and was not written.
Status CheckStageInterrupt(const std::string& stage,
                           const InterruptibleReader& reader,
                           const std::string& outputs);

}  // namespace bundle

#endif  // APPS_INTERRUPTIBLE_READER_H_
