#include "libbundle/bundling/frame_stage.h"

#include <utility>

#include "libbundle/bundling/internal/frame_links.h"
#include "libbundle/features/feature_extractor.h"
#include "libbundle/util/parallel_for.h"
#include "libbundle/util/string_util.h"

namespace bundle {

StageFrame FrameStage::Run(int index) const {
  StageFrame slot;
  StatusOr<RgbdFrame> rgbd = reader_.ReadFrame(index);
  if (!rgbd.ok()) {
    slot.reason = rgbd.status().message();
    return slot;
  }
  FrameOptions frame_options = options_.front_end.frames;
  frame_options.num_threads = 1;
  StatusOr<Frame> frame = MakeFrame(*rgbd, reader_.info().camera, frame_options,
                                    options_.front_end.features);
  if (!frame.ok()) {
    slot.reason = frame.status().message();
    return slot;
  }
  slot.frame = std::move(*frame);
  const double depth_fraction = internal::ValidDepthFraction(slot.frame.dense);
  if (depth_fraction < options_.min_frame_valid_depth_fraction) {
    slot.reason =
        "no usable depth (" + FormatDouble(100.0 * depth_fraction, 3) +
        "% valid pixels in the dense cache, need " +
        FormatDouble(100.0 * options_.min_frame_valid_depth_fraction, 3) + "%)";
    return slot;
  }
  slot.has_depth = true;
  if (static_cast<int>(slot.frame.keypoints.size()) <
      options_.min_frame_keypoints) {
    slot.reason = "too few features (" +
                  std::to_string(slot.frame.keypoints.size()) +
                  " keypoints with depth, need " +
                  std::to_string(options_.min_frame_keypoints) + ")";
    return slot;
  }
  slot.usable = true;
  return slot;
}

std::vector<StageFrame> FrameStage::RunRange(int first, int count,
                                             int num_threads) const {
  std::vector<StageFrame> frames(count);
  ParallelFor(0, count, num_threads,
              [&](int64_t k) { frames[k] = Run(first + static_cast<int>(k)); });
  return frames;
}

}  // namespace bundle
