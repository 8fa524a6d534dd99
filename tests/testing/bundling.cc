#include "tests/testing/bundling.h"

#include <gtest/gtest.h>
#include <opencv2/core.hpp>

namespace bundle {
namespace testing {

StatusOr<RgbdFrame> EditedReader::ReadFrame(int index) const {
  StatusOr<RgbdFrame> frame = base_->ReadFrame(index);
  if (frame.ok()) edit_(index, &*frame);
  return frame;
}

EditedReader BlankDepth(const SequenceReader* base, int first, int last) {
  return EditedReader(base, [first, last](int index, RgbdFrame* frame) {
    if (index >= first && index <= last) frame->depth.setTo(0.0f);
  });
}

EditedReader BlankColor(const SequenceReader* base, int first, int last) {
  return EditedReader(base, [first, last](int index, RgbdFrame* frame) {
    if (index >= first && index <= last) {
      frame->color.setTo(cv::Scalar(128, 128, 128));
    }
  });
}

ErrorStats AteErrors(const SequenceReader& reader,
                     const BundlingResult& result) {
  Trajectory gt, est;
  for (const FrameResult& f : result.frames) {
    gt.push_back({f.timestamp, *reader.Frame(f.index).world_from_cam_gt, true});
    est.push_back({f.timestamp, f.world_from_cam, f.valid});
  }
  StatusOr<AteResult> ate = ComputeAte(gt, est);
  EXPECT_TRUE(ate.ok()) << ate.status().message();
  if (ate.ok()) return ate->translation;
  ErrorStats failed;
  failed.rmse = failed.max = 1e9;
  return failed;
}

}  // namespace testing
}  // namespace bundle
