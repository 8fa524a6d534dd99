// The textureless segment of issue 7's done-when: on the half_plain scene
// (libbundle/synth/scene.h) SIFT finds (almost) no keypoints while the camera
// looks into the plain half, and `bundlekit track --method icp-model` carries
// on through it (geometry pins all six degrees of freedom there).
//
// 60 frames at 320x240 with the Kinect noise model, half a loop (the loop
// spans 4 s, the sequence 2 s): the view turns from the north wall through
// the plain west half to the south wall, 3 degrees per frame.
#include <algorithm>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "libbundle/eval/trajectory_eval.h"
#include "libbundle/features/feature_extractor.h"
#include "libbundle/io/trajectory_io.h"
#include "libbundle/synth/synth_writer.h"
#include "tests/testing/synthetic.h"
#include "tests/testing/testing.h"

namespace bundle {
namespace {

using testing::RunBundlekit;

// Just above what was measured: ATE 2.4 mm, at most 4.6 mm in the plain
// segment (frames 18..43: 0 keypoints on 19..40), 0 frames lost.
constexpr double kAteBound = 0.004;         // metres
constexpr double kSegmentMaxError = 0.007;  // metres
constexpr int kPlainMaxKeypoints = 5;       // per frame in the segment
// First and last frames: 88 and 132 at 320x240 with SIFT's default first
// octave 0 (the doubled octave found over 100).
constexpr int kTexturedMinKeypoints = 60;
constexpr int kMinSegmentFrames = 15;

SyntheticSequenceOptions HalfPlainOptions() {
  SyntheticSequenceOptions options =
      testing::SyntheticTestOptions(60, 320, true);
  options.scene = ScenePreset::kHalfPlain;
  options.trajectory.duration_s = 4.0;
  return options;
}

// SIFT keypoints with valid depth per frame (the front end's defaults).
std::vector<int> KeypointCounts(const SyntheticSequence& sequence) {
  std::vector<int> counts;
  for (int i = 0; i < sequence.NumFrames(); ++i) {
    const RgbdFrame rgbd = testing::ReadFrameOrDie(sequence, i);
    StatusOr<Frame> frame = MakeFrame(rgbd, sequence.info().camera,
                                      FrameOptions(), FeatureOptions());
    EXPECT_TRUE(frame.ok()) << frame.status().ToString();
    counts.push_back(frame.ok() ? static_cast<int>(frame->keypoints.size())
                                : -1);
  }
  return counts;
}

// The longest run of frames with at most kPlainMaxKeypoints: [begin, end).
std::pair<int, int> PlainSegment(const std::vector<int>& counts) {
  std::pair<int, int> best(0, 0);
  int begin = -1;
  for (int i = 0; i <= static_cast<int>(counts.size()); ++i) {
    const bool plain = i < static_cast<int>(counts.size()) && counts[i] >= 0 &&
                       counts[i] <= kPlainMaxKeypoints;
    if (plain && begin < 0) begin = i;
    if (!plain && begin >= 0) {
      if (i - begin > best.second - best.first) best = {begin, i};
      begin = -1;
    }
  }
  return best;
}

TEST(Textureless, KeypointsFailOnThePlainSegmentAndIcpCarriesOn) {
  const std::unique_ptr<SyntheticSequence> sequence =
      testing::MakeSyntheticSequence(HalfPlainOptions());
  const std::vector<int> counts = KeypointCounts(*sequence);
  std::cout << "SIFT keypoints per frame:";
  for (int c : counts) std::cout << " " << c;
  std::cout << "\n";
  const auto [begin, end] = PlainSegment(counts);
  std::cout << "plain segment: frames " << begin << ".." << end - 1 << "\n";
  EXPECT_GE(end - begin, kMinSegmentFrames);
  EXPECT_GE(counts.front(), kTexturedMinKeypoints);
  EXPECT_GE(counts.back(), kTexturedMinKeypoints);

  testing::ScopedTempDir dir;
  const std::string data = dir.File("half_plain");
  SynthWriteOptions write;
  write.show_progress = false;
  write.write_mesh = false;
  ASSERT_TRUE(WriteSyntheticSequence(*sequence, data, write).ok());
  const std::string out = dir.File("out");
  ASSERT_EQ(RunBundlekit("track " + data + " --camera " + data +
                         "/camera.yaml --out " + out +
                         " --method icp-model --voxel-size 0.02 --quiet")
                .exit_code,
            0);

  std::ifstream in(out + "/report.json");
  const nlohmann::json report = nlohmann::json::parse(in);
  EXPECT_EQ(report["lost_frames"].get<int>(), 0);
  const StatusOr<Trajectory> estimate =
      ReadTumTrajectory(out + "/trajectory.txt");
  ASSERT_TRUE(estimate.ok()) << estimate.status().ToString();
  ASSERT_EQ(estimate->size(), 60u);
  const StatusOr<AteResult> ate =
      ComputeAte(sequence->GroundTruth(), *estimate);
  ASSERT_TRUE(ate.ok()) << ate.status().ToString();
  double segment_max = 0;
  for (size_t k = 0; k < ate->matches.size(); ++k) {
    const int frame = static_cast<int>(ate->matches[k].second);
    if (frame >= begin && frame < end) {
      segment_max = std::max(segment_max, ate->errors[k]);
    }
  }
  std::cout << "icp-model: ATE " << ate->translation.rmse * 100 << " cm, max "
            << ate->translation.max * 100 << " cm, max in the plain segment "
            << segment_max * 100 << " cm, " << report["ms_per_frame"]
            << " ms/frame\n";
  EXPECT_LT(ate->translation.rmse, kAteBound);
  EXPECT_LT(segment_max, kSegmentMaxError);
}

}  // namespace
}  // namespace bundle
