// The front end on the synthetic room (tests/testing/synthetic.h), whose
// ground truth is exact: 640x480 frames with Kinect-like depth noise along a
// slow loop (10 s per turn, 1.2 degrees per frame).
//   - pairs 1, 5, 10 and 30 frames apart: >= 99% of the accepted
//     correspondences within 3 cm under the GT relative pose and the Kabsch
//     estimate within 2 cm / 1 degree (the criteria);
//   - views of opposite walls (rendered from the room centre) and a
//     textureless view: no pair accepted;
//   - the loop's own frames against each other: the room is self-similar
//     (box walls, repeating texture), so views from across the loop match
//     under a rotation by 90 or 180 degrees; no such false loop closure may
//     be accepted;
//   - the same correspondences run to run and on 1 or 2 threads.
#include <cmath>
#include <iostream>
#include <map>

#include <gtest/gtest.h>
#include <opencv2/core.hpp>

#include "libbundle/correspondences/front_end.h"
#include "libbundle/synth/renderer.h"
#include "libbundle/synth/sensor_model.h"
#include "libbundle/synth/trajectory.h"
#include "tests/testing/synthetic.h"
#include "tests/testing/testing.h"

namespace bundle {
namespace {

constexpr int kNumFrames = 300;  // one turn in 10 s at 30 Hz
constexpr int kOffsets[] = {1, 5, 10, 30};

class SyntheticFrontEndTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    SyntheticSequenceOptions options =
        testing::SyntheticTestOptions(kNumFrames, 640, /*kinect_noise=*/true);
    options.trajectory.duration_s = (kNumFrames - 1) / 30.0;
    sensor_ = options.sensor;
    sequence_ = testing::MakeSyntheticSequence(options).release();
    frames_ = new std::vector<Frame>();
    std::vector<int> ids = {0};
    for (const int offset : kOffsets) ids.push_back(offset);
    for (const int id : ids) {
      const RgbdFrame rgbd = testing::ReadFrameOrDie(*sequence_, id);
      StatusOr<Frame> frame = MakeFrame(rgbd, sequence_->info().camera,
                                        options_.frames, options_.features);
      ASSERT_TRUE(frame.ok()) << frame.status().ToString();
      frames_->push_back(std::move(frame).value());
    }
  }
  static void TearDownTestSuite() {
    delete sequence_;
    delete frames_;
  }
  static int Slot(int id) {
    for (size_t k = 0; k < frames_->size(); ++k) {
      if ((*frames_)[k].id == id) return static_cast<int>(k);
    }
    return -1;
  }

  // A view from `eye` looking along yaw (radians, about world z) and slightly
  // down, rendered with the sequence's renderer and sensor model.
  static Frame RenderView(const Vector3d& eye, double yaw, int id) {
    const Vector3d direction(std::cos(yaw), std::sin(yaw), -0.3);
    const Pose3d world_from_cam(LookAtRotation(eye, eye + direction), eye);
    cv::Mat rgb;
    cv::Mat depth;
    cv::Mat cos_incidence;
    const Renderer& renderer = sequence_->renderer();
    renderer.RenderColor(world_from_cam, 0, &rgb);
    renderer.RenderDepth(world_from_cam, 0, &depth, &cos_incidence);
    ApplyDepthModel(sensor_, cos_incidence, id, 0, &depth);
    cv::Mat bgr;
    ApplyColorModel(sensor_, rgb, 0.0, 0, id, 0, &bgr);
    Frame frame = MakeFrame(bgr, depth, sequence_->info().camera,
                            options_.frames, options_.features)
                      .value();
    frame.id = id;
    frame.world_from_cam_gt = world_from_cam;
    return frame;
  }

  static SyntheticSequence* sequence_;
  static SensorOptions sensor_;
  static std::vector<Frame>* frames_;
  static FrontEndOptions options_;
};
SyntheticSequence* SyntheticFrontEndTest::sequence_ = nullptr;
SensorOptions SyntheticFrontEndTest::sensor_;
std::vector<Frame>* SyntheticFrontEndTest::frames_ = nullptr;
FrontEndOptions SyntheticFrontEndTest::options_;

TEST_F(SyntheticFrontEndTest, AcceptedPairsAgreeWithGroundTruth) {
  std::vector<FramePair> pairs;
  for (const int offset : kOffsets) pairs.emplace_back(Slot(0), Slot(offset));
  const std::vector<PairCorrespondences> results =
      MatchFramePairs(*frames_, pairs, options_, 2).value();
  for (const PairCorrespondences& pair : results) {
    SCOPED_TRACE("pair " + std::to_string(pair.frame_i) + "-" +
                 std::to_string(pair.frame_j));
    const Frame& fi = (*frames_)[Slot(pair.frame_i)];
    const Frame& fj = (*frames_)[Slot(pair.frame_j)];
    EXPECT_GT(fi.keypoints.size(), 300u);
    ASSERT_TRUE(pair.accepted)
        << FilterStageName(pair.stage) << ": " << pair.reason;
    EXPECT_GE(pair.correspondences.size(), 8u);
    const Pose3d gt = sequence_->WorldFromCam(pair.frame_i).Inverse() *
                      sequence_->WorldFromCam(pair.frame_j);
    int within = 0;
    for (const Correspondence& c : pair.correspondences) {
      if ((gt * c.point_in_cam_j - c.point_in_cam_i).norm() < 0.03) ++within;
    }
    const Pose3d error = gt.Inverse() * pair.cam_i_from_cam_j;
    const double epipolar_gt =
        MedianSampsonDistance(fi, fj, pair.correspondences, gt);
    std::cout << "pair " << pair.frame_i << "-" << pair.frame_j << ": "
              << pair.correspondences.size() << " of " << pair.counts.raw
              << " accepted, " << within << " within 3 cm; Kabsch vs GT "
              << 100.0 * error.translation().norm() << " cm, "
              << RotationAngle(error) * 180.0 / M_PI << " deg; epipolar median "
              << pair.epipolar_error << " px (Kabsch) vs " << epipolar_gt
              << " px (GT)\n";
    EXPECT_GE(within, 0.99 * pair.correspondences.size());
    // With an exact reference both poses explain the pixels to their
    // detection noise.
    EXPECT_LT(pair.epipolar_error, 0.8);
    EXPECT_LT(epipolar_gt, 0.8);
    EXPECT_LT(error.translation().norm(), 0.02);
    EXPECT_LT(RotationAngle(error), M_PI / 180.0);
  }
}

TEST_F(SyntheticFrontEndTest, OppositeWallsAndTexturelessViewsAreRejected) {
  // Views from two points near the room centre in six directions 60 degrees
  // apart; views whose directions differ by 120 or 180 degrees see
  // different walls (and different parts of the floor). Plus a textureless
  // view (uniform grey, flat depth) against every view.
  std::vector<Frame> frames;
  const Vector3d eyes[] = {Vector3d(0.0, 0.0, 1.4), Vector3d(0.3, -0.2, 1.3)};
  for (int e = 0; e < 2; ++e) {
    for (int d = 0; d < 6; ++d) {
      frames.push_back(RenderView(eyes[e], d * M_PI / 3.0, 100 + 10 * e + d));
    }
  }
  std::vector<FramePair> pairs;
  for (int a = 0; a < 12; ++a) {
    for (int b = a + 1; b < 12; ++b) {
      const int diff = std::abs(a % 6 - b % 6);
      if (std::min(diff, 6 - diff) >= 2) pairs.emplace_back(a, b);
    }
  }
  const cv::Mat grey(480, 640, CV_8UC3, cv::Scalar::all(140));
  const cv::Mat wall(480, 640, CV_32FC1, cv::Scalar(2.0f));
  Frame textureless = MakeFrame(grey, wall, sequence_->info().camera,
                                options_.frames, options_.features)
                          .value();
  textureless.id = 10000;
  EXPECT_TRUE(textureless.keypoints.empty());
  frames.push_back(textureless);
  for (int k = 0; k < 12; ++k) pairs.emplace_back(k, 12);
  const std::vector<PairCorrespondences> results =
      MatchFramePairs(frames, pairs, options_, 2).value();
  ASSERT_EQ(results.size(), 36u + 12u);
  std::map<FilterStage, int> stages;
  for (const PairCorrespondences& pair : results) {
    EXPECT_FALSE(pair.accepted)
        << pair.frame_i << "-" << pair.frame_j << ": "
        << pair.correspondences.size() << " correspondences, area "
        << pair.surface_area_i << " m^2, dense fraction "
        << pair.dense.valid_fraction;
    ++stages[pair.stage];
  }
  for (const auto& [stage, count] : stages) {
    std::cout << "rejected at " << FilterStageName(stage) << ": " << count
              << " pairs\n";
  }
}

TEST_F(SyntheticFrontEndTest, SelfSimilarLoopViewsGiveNoFalseLoopClosure) {
  // Every 20th frame of the loop (15 views, 24 degrees of the orbit apart),
  // all 105 pairs. Under the room's symmetries SIFT finds up to 43
  // correspondences consistent with one rigid motion, spanning metres, and
  // 3-14% of the dense pixels agree with it: they pass the Kabsch, condition,
  // area and valid-fraction stages. What gives them away is visibility: the
  // wrong motion puts 15-64% of the projected pixels in front of the surface
  // the other camera saw, true pairs at most 5% (TUM fr1/xyz: 3%).
  std::vector<Frame> frames;
  for (int id = 0; id < kNumFrames; id += 20) {
    const RgbdFrame rgbd = testing::ReadFrameOrDie(*sequence_, id);
    frames.push_back(MakeFrame(rgbd, sequence_->info().camera, options_.frames,
                               options_.features)
                         .value());
  }
  std::vector<FramePair> pairs;
  for (size_t a = 0; a < frames.size(); ++a) {
    for (size_t b = a + 1; b < frames.size(); ++b) pairs.emplace_back(a, b);
  }
  // A false loop closure: a pose no solve can repair (the room's symmetry
  // gives errors of 0.5-1.9 m and 39-180 degrees).
  auto error_of = [&](const PairCorrespondences& pair) {
    const Pose3d gt = sequence_->WorldFromCam(pair.frame_i).Inverse() *
                      sequence_->WorldFromCam(pair.frame_j);
    return gt.Inverse() * pair.cam_i_from_cam_j;
  };
  auto is_false = [&](const PairCorrespondences& pair) {
    const Pose3d error = error_of(pair);
    return error.translation().norm() > 0.3 ||
           RotationAngle(error) > 10.0 * M_PI / 180.0;
  };
  // Within the 2 cm / 1 degree.
  auto is_accurate = [&](const PairCorrespondences& pair) {
    const Pose3d error = error_of(pair);
    return error.translation().norm() < 0.02 &&
           RotationAngle(error) < M_PI / 180.0;
  };
  FrontEndOptions without_visibility = options_;
  without_visibility.filters.dense_max_free_space_fraction = 1.0;
  int neighbours_without = -1;
  for (const bool visibility : {false, true}) {
    const std::vector<PairCorrespondences> results =
        MatchFramePairs(frames, pairs,
                        visibility ? options_ : without_visibility, 2)
            .value();
    int num_false = 0;
    int num_accepted = 0;
    // Accepted pairs at most 40 frames apart with an accurate pose.
    int num_neighbours = 0;
    for (const PairCorrespondences& pair : results) {
      if (!pair.accepted) continue;
      ++num_accepted;
      if (pair.frame_j - pair.frame_i <= 40 && is_accurate(pair)) {
        ++num_neighbours;
      }
      if (is_false(pair)) {
        ++num_false;
        if (visibility) {
          ADD_FAILURE() << "false loop closure " << pair.frame_i << "-"
                        << pair.frame_j << ": " << pair.correspondences.size()
                        << " correspondences, dense fraction "
                        << pair.dense.valid_fraction << ", free space "
                        << pair.dense.free_space_fraction;
        }
      }
    }
    std::cout << (visibility ? "with" : "without")
              << " the visibility check: " << num_accepted << " of "
              << results.size() << " pairs accepted, " << num_false
              << " false\n";
    // Of the 27 pairs 20 or 40 frames apart (24 or 48 degrees of the orbit)
    // 23 are accepted with an accurate pose; the check must not cost one
    // (it does reject 240-280, accepted without it 11.5 cm / 2.4 degrees
    // off).
    EXPECT_GE(num_neighbours, 23);
    if (visibility) {
      EXPECT_EQ(num_false, 0);
      EXPECT_EQ(num_neighbours, neighbours_without);
    } else {
      neighbours_without = num_neighbours;
      // The scene really has the traps the check is for (3 measured with
      // SIFT's first octave 0, the default; 8 with the doubled octave).
      EXPECT_GE(num_false, 3);
    }
  }
}

TEST_F(SyntheticFrontEndTest, DeterministicAcrossRunsAndThreads) {
  const RgbdFrame rgbd = testing::ReadFrameOrDie(*sequence_, 5);
  FrontEndOptions one_thread = options_;
  one_thread.frames.num_threads = 1;
  const Frame again = MakeFrame(rgbd, sequence_->info().camera,
                                one_thread.frames, one_thread.features)
                          .value();
  const Frame& first = (*frames_)[Slot(5)];
  ASSERT_EQ(again.keypoints.size(), first.keypoints.size());
  for (size_t k = 0; k < first.keypoints.size(); ++k) {
    ASSERT_EQ(again.keypoints[k].point_in_cam, first.keypoints[k].point_in_cam);
  }
  EXPECT_EQ(cv::norm(again.descriptors, first.descriptors, cv::NORM_INF), 0.0);
  EXPECT_EQ(again.dense.depth, first.dense.depth);

  const std::vector<FramePair> pairs = ChunkPairs(0, 4);
  const std::vector<PairCorrespondences> a =
      MatchFramePairs(*frames_, pairs, options_, 1).value();
  const std::vector<PairCorrespondences> b =
      MatchFramePairs(*frames_, pairs, options_, 2).value();
  for (size_t p = 0; p < a.size(); ++p) {
    EXPECT_EQ(a[p].accepted, b[p].accepted);
    ASSERT_EQ(a[p].correspondences.size(), b[p].correspondences.size());
    for (size_t k = 0; k < a[p].correspondences.size(); ++k) {
      EXPECT_EQ(a[p].correspondences[k].keypoint_i,
                b[p].correspondences[k].keypoint_i);
      EXPECT_EQ(a[p].correspondences[k].keypoint_j,
                b[p].correspondences[k].keypoint_j);
    }
    EXPECT_EQ(a[p].cam_i_from_cam_j.ToMatrix(),
              b[p].cam_i_from_cam_j.ToMatrix());
  }
}

}  // namespace
}  // namespace bundle
