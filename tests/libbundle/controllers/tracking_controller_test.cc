// TrackingController on a small synthetic sequence: one pose per frame, the
// ATE against the ground truth, report.json's keys (ToJson), bad frames
// skipped (or stopping a strict run) and the observer told of them.
#include "libbundle/controllers/tracking_controller.h"

#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "tests/testing/bundling.h"
#include "tests/testing/synthetic.h"

namespace bundle {
namespace {

constexpr int kFrames = 6;

class RecordingObserver : public TrackingObserver {
 public:
  void OnBadFrame(int index, const std::string& why) override {
    bad.push_back(index);
  }
  void OnLostFrame(const std::string& message) override { ++lost; }
  std::vector<int> bad;
  int lost = 0;
};

TrackingRunOptions QuietOptions() {
  TrackingRunOptions options;
  options.show_progress = false;
  return options;
}

TEST(TrackingController, TracksEveryFrameAgainstGroundTruth) {
  const auto sequence =
      testing::MakeSyntheticSequence(testing::SyntheticTestOptions(kFrames));
  RecordingObserver observer;
  StatusOr<TrackingResult> result =
      TrackingController(QuietOptions()).Run(*sequence, "small", &observer);
  ASSERT_TRUE(result.ok()) << result.status().message();
  EXPECT_EQ(result->num_frames, kFrames);
  EXPECT_EQ(result->num_tracked, kFrames);
  EXPECT_EQ(static_cast<int>(result->estimate.size()), kFrames);
  EXPECT_EQ(static_cast<int>(result->ground_truth.size()), kFrames);
  ASSERT_TRUE(result->ate.has_value());
  EXPECT_LT(result->ate->translation.rmse, 0.02);
  EXPECT_TRUE(observer.bad.empty());
}

TEST(TrackingController, ToJsonIsTheReport) {
  const auto sequence =
      testing::MakeSyntheticSequence(testing::SyntheticTestOptions(3));
  StatusOr<TrackingResult> result =
      TrackingController(QuietOptions()).Run(*sequence, "small", nullptr);
  ASSERT_TRUE(result.ok()) << result.status().message();
  const nlohmann::json report = result->ToJson();
  std::vector<std::string> keys;
  for (const auto& [key, value] : report.items()) keys.push_back(key);
  // nlohmann::json sorts its keys.
  const std::vector<std::string> expected = {
      "association",    "ate",          "camera",   "color_weight",
      "format",         "frames",       "invalid",  "lost_frames",
      "method",         "metric",       "mode",     "ms_per_frame",
      "per_frame",      "sampling",     "sequence", "total_seconds",
      "tracked_frames", "tracking_size"};
  EXPECT_EQ(keys, expected);
  EXPECT_EQ(report["sequence"], "small");
  EXPECT_EQ(report["frames"], 3);
  EXPECT_EQ(report["per_frame"].size(), 3u);
  EXPECT_EQ(report["per_frame"][0]["termination"], "first_frame");
  for (const char* key :
       {"index", "timestamp", "valid", "iterations", "inliers", "rms_m",
        "termination", "seconds", "icp_seconds", "raycast_seconds",
        "integrate_seconds"}) {
    EXPECT_TRUE(report["per_frame"][1].contains(key)) << key;
  }
  EXPECT_EQ(report["ate"].size(), 5u);  // rmse, mean, median, max, count
}

TEST(TrackingController, SkipsBadFramesOrStopsWhenStrict) {
  const auto sequence =
      testing::MakeSyntheticSequence(testing::SyntheticTestOptions(kFrames));
  const testing::EditedReader reader = testing::FailingFrame(sequence.get(), 2);
  RecordingObserver observer;
  StatusOr<TrackingResult> result =
      TrackingController(QuietOptions()).Run(reader, "bad", &observer);
  ASSERT_TRUE(result.ok()) << result.status().message();
  EXPECT_EQ(observer.bad, std::vector<int>({2}));
  ASSERT_EQ(result->invalid.size(), 1u);
  EXPECT_EQ(result->invalid[0]["frame"], 2);
  EXPECT_EQ(result->invalid[0]["reason"], "frame 2: unreadable");
  EXPECT_FALSE(result->estimate[2].valid);
  EXPECT_EQ(static_cast<int>(result->estimate.size()), kFrames);
  EXPECT_EQ(result->num_tracked, kFrames - 1);

  TrackingRunOptions strict = QuietOptions();
  strict.strict = true;
  result = TrackingController(strict).Run(reader, "bad", nullptr);
  ASSERT_FALSE(result.ok());
  EXPECT_NE(result.status().message().find("nothing was written"),
            std::string::npos);
}

TEST(TrackingController, ImageSizeMustHalveIntoTheLevels) {
  const auto sequence =
      testing::MakeSyntheticSequence(testing::SyntheticTestOptions(2));
  TrackingRunOptions options = QuietOptions();
  options.tracker.downsample_levels = 7;  // 160x120 does not halve 9 times
  StatusOr<TrackingResult> result =
      TrackingController(options).Run(*sequence, "small", nullptr);
  ASSERT_FALSE(result.ok());
  EXPECT_EQ(result.status().code(), StatusCode::kInvalidArgument);
  EXPECT_NE(result.status().message().find("tracking.downsample_levels"),
            std::string::npos);
}

}  // namespace
}  // namespace bundle
