// The frame stage of the bundler: one sequence frame read, preprocessed
// (undistortion, depth filters), its keypoints with depth and descriptors
// extracted and its dense cache built (frames/frame.h, features/), then
// judged usable or not. The full-resolution images live only inside Run.
#ifndef LIBBUNDLE_BUNDLING_FRAME_STAGE_H_
#define LIBBUNDLE_BUNDLING_FRAME_STAGE_H_

#include <string>
#include <vector>

#include "libbundle/bundling/bundling_options.h"
#include "libbundle/frames/frame.h"
#include "libbundle/io/sequence.h"

namespace bundle {

// A frame as the front end gives it, or why it is unusable.
struct StageFrame {
  Frame frame;
  // Enough keypoints with depth (bundling.min_frame_keypoints) and valid
  // dense pixels (bundling.min_frame_valid_depth_fraction).
  bool usable = false;
  // Enough depth: ICP can place it without keypoints.
  bool has_depth = false;
  // Why it is not usable; empty when usable.
  std::string reason;
};

class FrameStage {
 public:
  // `reader` and `options` must outlive the stage.
  FrameStage(const SequenceReader& reader, const BundlingOptions& options)
      : reader_(reader), options_(options) {}

  // Frame `index` of the reader. A read or preprocessing error is a frame
  // with usable = has_depth = false and the error as its reason (the run
  // goes on without it). Single-threaded: callers run frames in parallel.
  StageFrame Run(int index) const;

  // Frames [first, first + count), on up to num_threads threads, in order.
  std::vector<StageFrame> RunRange(int first, int count, int num_threads) const;

 private:
  const SequenceReader& reader_;
  const BundlingOptions& options_;
};

}  // namespace bundle

#endif  // LIBBUNDLE_BUNDLING_FRAME_STAGE_H_
