// PairMatchingController on a small synthetic sequence: pairs matched in
// the order given, pair.json's keys, summary.csv and the printed lines, a
// bad frame skipping its pairs (or stopping a strict run), matches.png.
#include "libbundle/controllers/pair_matching_controller.h"

#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "tests/testing/bundling.h"
#include "tests/testing/synthetic.h"

namespace bundle {
namespace {

class RecordingObserver : public PairMatchingObserver {
 public:
  void OnBadFrame(int index, const std::string& why) override {
    bad.push_back(index);
  }
  void OnSkippedPair(const SkippedPair& pair) override {
    skipped.push_back(pair.frame_i * 100 + pair.frame_j);
  }
  std::vector<int> bad;
  std::vector<int> skipped;
};

PairMatchingOptions QuietOptions() {
  PairMatchingOptions options;
  options.num_threads = 1;
  options.front_end.frames.num_threads = 1;
  options.show_progress = false;
  return options;
}

int CountLines(const std::string& text) {
  return static_cast<int>(std::count(text.begin(), text.end(), '\n'));
}

TEST(PairMatchingController, MatchesThePairsInOrder) {
  const auto sequence =
      testing::MakeSyntheticSequence(testing::SyntheticTestOptions(4, 320));
  RecordingObserver observer;
  StatusOr<PairMatchingResult> result =
      PairMatchingController(QuietOptions())
          .Run(*sequence, {{1, 2}, {0, 1}}, &observer);
  ASSERT_TRUE(result.ok()) << result.status().message();
  ASSERT_EQ(result->pairs.size(), 2u);
  EXPECT_EQ(result->pairs[0].frame_i, 1);
  EXPECT_EQ(result->pairs[1].frame_i, 0);
  EXPECT_TRUE(observer.bad.empty());
  EXPECT_EQ(result->NumAccepted(), 2);
  EXPECT_EQ(result->PairLine(0).rfind("pair 1-2: accepted, ", 0), 0u);
  const std::string summary = result->SummaryCsv();
  EXPECT_EQ(CountLines(summary), 3);
  EXPECT_EQ(summary.rfind("frame_i,frame_j,keypoints_i,keypoints_j,raw,", 0),
            0u);
  EXPECT_EQ(CountLines(result->CorrespondencesCsv(0)),
            1 + static_cast<int>(result->pairs[0].correspondences.size()));
  StatusOr<std::string> png =
      MatchImagePng(*result, 0, *sequence, QuietOptions().front_end.frames);
  ASSERT_TRUE(png.ok()) << png.status().message();
  EXPECT_EQ(png->substr(1, 3), "PNG");
}

TEST(PairMatchingController, PairJsonKeys) {
  const auto sequence =
      testing::MakeSyntheticSequence(testing::SyntheticTestOptions(3, 320));
  StatusOr<PairMatchingResult> result =
      PairMatchingController(QuietOptions()).Run(*sequence, {{0, 1}}, nullptr);
  ASSERT_TRUE(result.ok()) << result.status().message();
  const nlohmann::json pair = result->PairJson(0);
  std::vector<std::string> keys;
  for (const auto& [key, value] : pair.items()) keys.push_back(key);
  // nlohmann::json sorts its keys.
  EXPECT_EQ(keys, std::vector<std::string>(
                      {"accepted", "cam_i_from_cam_j", "condition_ratio",
                       "counts", "dense", "depth_moved_to_color_time",
                       "depth_offset_s", "epipolar_median_px", "frame_i",
                       "frame_j", "ground_truth", "kabsch", "keypoints_i",
                       "keypoints_j", "reason", "stage", "surface_area_m2"}));
  EXPECT_EQ(pair["counts"].size(), 5u);
  EXPECT_TRUE(pair["ground_truth"].contains("kabsch_translation_error_m"));
}

TEST(PairMatchingController, BadFramesSkipTheirPairs) {
  const auto sequence =
      testing::MakeSyntheticSequence(testing::SyntheticTestOptions(4, 320));
  const testing::EditedReader reader = testing::FailingFrame(sequence.get(), 2);
  RecordingObserver observer;
  StatusOr<PairMatchingResult> result =
      PairMatchingController(QuietOptions())
          .Run(reader, {{0, 1}, {1, 2}}, &observer);
  ASSERT_TRUE(result.ok()) << result.status().message();
  EXPECT_EQ(observer.bad, std::vector<int>({2}));
  EXPECT_EQ(observer.skipped, std::vector<int>({102}));
  ASSERT_EQ(result->skipped.size(), 1u);
  EXPECT_EQ(result->skipped[0].reason, "frame 2 invalid: unreadable");
  EXPECT_EQ(result->pairs.size(), 1u);
  const std::string summary = result->SummaryCsv();
  EXPECT_NE(summary.find("1,2,0,0,0,0,0,0,0,0,bad_frame,frame 2 invalid: "
                         "unreadable\n"),
            std::string::npos)
      << summary;

  // Every pair with a bad frame: nothing to match.
  result =
      PairMatchingController(QuietOptions()).Run(reader, {{1, 2}}, nullptr);
  EXPECT_EQ(result.status().code(), StatusCode::kDataError);
  PairMatchingOptions strict = QuietOptions();
  strict.strict = true;
  result =
      PairMatchingController(strict).Run(reader, {{0, 1}, {1, 2}}, nullptr);
  ASSERT_FALSE(result.ok());
  EXPECT_NE(result.status().message().find("--strict"), std::string::npos);
}

}  // namespace
}  // namespace bundle
