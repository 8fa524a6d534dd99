// The front end on real data: TUM fr1/xyz (../shared/data/tum_fr1_xyz_300;
// skipped when absent). Pairs 1, 5, 10 and 30 frames apart from four start
// frames, checked against the motion-capture ground truth.
#include <algorithm>
#include <cmath>
#include <iostream>
#include <map>
#include <set>
#include <utility>

#include <gtest/gtest.h>
#include <opencv2/core.hpp>

#include "libbundle/correspondences/front_end.h"
#include "libbundle/io/sequence.h"
#include "tests/testing/testing.h"

namespace bundle {
namespace {

// Starts of the mirrored-view test and of the determinism test.
constexpr int kStarts[] = {0, 150};
// Starts of the ground-truth test.
constexpr int kGtStarts[] = {0, 100, 150, 250};
constexpr int kOffsets[] = {1, 5, 10, 30};

class TumFrontEndTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    const std::string path = testing::SharedDataPath("tum_fr1_xyz_300");
    if (path.empty()) return;
    StatusOr<std::unique_ptr<SequenceReader>> reader = OpenSequence(path);
    ASSERT_TRUE(reader.ok()) << reader.status().ToString();
    sequence_ = std::move(reader).value().release();
    frames_ = new std::vector<Frame>();
    compensated_ = new std::vector<Frame>();
    std::map<int, Frame> raw;  // the test frames and their next frames
    auto read = [&](int id) {
      if (raw.count(id) > 0) return;
      StatusOr<RgbdFrame> rgbd = sequence_->ReadFrame(id);
      ASSERT_TRUE(rgbd.ok()) << rgbd.status().ToString();
      StatusOr<Frame> frame = MakeFrame(*rgbd, sequence_->info().camera,
                                        options_.frames, options_.features);
      ASSERT_TRUE(frame.ok()) << frame.status().ToString();
      ASSERT_TRUE(frame->world_from_cam_gt.has_value());
      raw[id] = std::move(frame).value();
    };
    for (const int start : kGtStarts) {
      for (const int offset : {0, 1, 5, 10, 30}) {
        read(start + offset);
        read(start + offset + 1);
        frames_->push_back(raw.at(start + offset));
      }
    }
    // Depth moved to the colour time with the motion to the next frame (no
    // ground truth).
    for (const Frame& frame : *frames_) {
      Frame moved = frame;
      StatusOr<bool> done = CompensateDepthTimeFromNeighbor(
          raw.at(frame.id + 1), options_, &moved);
      ASSERT_TRUE(done.ok()) << done.status().ToString();
      EXPECT_TRUE(*done) << "frame " << frame.id;
      compensated_->push_back(std::move(moved));
    }
  }
  static void TearDownTestSuite() {
    delete sequence_;
    delete frames_;
    delete compensated_;
    sequence_ = nullptr;
    frames_ = nullptr;
    compensated_ = nullptr;
  }
  void SetUp() override {
    if (sequence_ == nullptr) GTEST_SKIP() << "tum_fr1_xyz_300 not found";
  }

  // Index into frames_ of frame `id`.
  static int Slot(int id) {
    for (size_t k = 0; k < frames_->size(); ++k) {
      if ((*frames_)[k].id == id) return static_cast<int>(k);
    }
    return -1;
  }
  static std::vector<FramePair> TestPairs() {
    std::vector<FramePair> pairs;
    for (const int start : kGtStarts) {
      for (const int offset : kOffsets) {
        pairs.emplace_back(Slot(start), Slot(start + offset));
      }
    }
    return pairs;
  }

  static SequenceReader* sequence_;
  static std::vector<Frame>* frames_;       // as MakeFrame gives them
  static std::vector<Frame>* compensated_;  // frames_ at colour time
  static FrontEndOptions options_;
};
SequenceReader* TumFrontEndTest::sequence_ = nullptr;
std::vector<Frame>* TumFrontEndTest::frames_ = nullptr;
std::vector<Frame>* TumFrontEndTest::compensated_ = nullptr;
FrontEndOptions TumFrontEndTest::options_;

// What one pair's result says against the ground truth.
struct PairCheck {
  int num_accepted = 0;
  double fraction_within = 0.0;  // of accepted correspondences within 3 cm
  double t_error = 0.0;          // Kabsch vs GT, metres
  double r_error_deg = 0.0;
  bool Strict() const {
    return fraction_within >= 0.99 && t_error < 0.02 && r_error_deg < 1.0;
  }
};

PairCheck CheckPair(const Frame& fi, const Frame& fj,
                    const PairCorrespondences& pair) {
  PairCheck check;
  const Pose3d gt = fi.world_from_cam_gt->Inverse() * *fj.world_from_cam_gt;
  const Pose3d error = gt.Inverse() * pair.cam_i_from_cam_j;
  int within = 0;
  for (const Correspondence& c : pair.correspondences) {
    if ((gt * c.point_in_cam_j - c.point_in_cam_i).norm() < 0.03) ++within;
  }
  check.num_accepted = static_cast<int>(pair.correspondences.size());
  check.fraction_within =
      static_cast<double>(within) / std::max<size_t>(1, check.num_accepted);
  check.t_error = error.translation().norm();
  check.r_error_deg = RotationAngle(error) * 180.0 / M_PI;
  return check;
}

// The criteria (>= 99% of the accepted correspondences within 3 cm
// under the GT relative pose, Kabsch within 2 cm / 1 degree), on the frames
// as MakeFrame gives them and on the same frames with their depth moved to
// the colour time (CompensateDepthTimeFromNeighbor: motion from the next
// frame, no ground truth). What limits them on this sequence (measured with
// scratch diagnostics over these 16 pairs):
//   - depth and colour are not simultaneous: each depth image is 8-17 ms
//     from its colour image, before or after, and the camera moves ~0.35 m/s
//     along its axis, so a keypoint's depth is ~5 mm off in z; pairs whose
//     two offsets have opposite signs (0-10: -15 / +15 ms) see ~1 cm. That
//     is what the compensation removes;
//   - the reference itself: on the six pairs that miss the criteria the
//     motion-capture pose explains the images worse than the Kabsch pose
//     does. The median Sampson (epipolar) distance of the accepted keypoints'
//     pixels, which uses no depth, is 0.13-0.63 px under the Kabsch pose on
//     every pair but 0.6-3.1 px under the GT (0-10: 0.20 vs 3.09 px; 150-160:
//     0.27 vs 2.10; 150-180: 0.63 vs 2.49). Dense geometric ICP started at
//     the GT converges 0.7-0.9 cm from the Kabsch pose and 2.0-2.8 cm from
//     the GT on 100-130, 150-160 and 150-180;
//   - neither a GT time shift (-60..+60 ms: each pair prefers another), a
//     depth scale (0.97, 1.035: fewer pairs pass), the ROS default intrinsics
//     nor depth taken as on the undistorted grid explains the rest.
// The compensated frames must meet the criteria on every pair of `strict`;
// the others carry measured bounds with a margin, and on them the Kabsch
// pose must fit the pixels better than the GT. The exact criteria are also
// checked on the synthetic sequence (synthetic_front_end_test), whose
// reference is exact.
TEST_F(TumFrontEndTest, AcceptedPairsAgreeWithGroundTruth) {
  StatusOr<std::vector<PairCorrespondences>> raw_results =
      MatchFramePairs(*frames_, TestPairs(), options_, 2);
  ASSERT_TRUE(raw_results.ok()) << raw_results.status().ToString();
  StatusOr<std::vector<PairCorrespondences>> results =
      MatchFramePairs(*compensated_, TestPairs(), options_, 2);
  ASSERT_TRUE(results.ok()) << results.status().ToString();
  FilterOptions tight = options_.filters;
  tight.dense_max_distance = 0.03;
  // Pairs meeting the criteria after compensation (see above).
  const std::set<std::pair<int, int>> strict = {
      {0, 1},     {0, 5},     {0, 30},    {100, 101}, {100, 105},
      {100, 110}, {150, 151}, {250, 251}, {250, 255}, {250, 260}};
  int num_strict = 0;
  int num_strict_raw = 0;
  double sum_within = 0.0, sum_within_raw = 0.0;
  double sum_t_error = 0.0, sum_t_error_raw = 0.0;
  for (size_t q = 0; q < results->size(); ++q) {
    const PairCorrespondences& pair = (*results)[q];
    const PairCorrespondences& raw_pair = (*raw_results)[q];
    const Frame& fi = (*compensated_)[Slot(pair.frame_i)];
    const Frame& fj = (*compensated_)[Slot(pair.frame_j)];
    SCOPED_TRACE("pair " + std::to_string(pair.frame_i) + "-" +
                 std::to_string(pair.frame_j));
    // SIFT, first octave 0: 485 keys on frame 0, 337 on frame 250.
    EXPECT_GT(fi.keypoints.size(), 300u);
    ASSERT_TRUE(raw_pair.accepted)
        << FilterStageName(raw_pair.stage) << ": " << raw_pair.reason;
    ASSERT_TRUE(pair.accepted)
        << FilterStageName(pair.stage) << ": " << pair.reason;
    EXPECT_GE(pair.correspondences.size(), 20u);
    for (const Correspondence& c : pair.correspondences) {
      EXPECT_LT(
          (pair.cam_i_from_cam_j * c.point_in_cam_j - c.point_in_cam_i).norm(),
          options_.filters.kabsch_max_residual);
    }
    const PairCheck before =
        CheckPair((*frames_)[Slot(pair.frame_i)],
                  (*frames_)[Slot(pair.frame_j)], raw_pair);
    const PairCheck check = CheckPair(fi, fj, pair);
    const Pose3d gt = fi.world_from_cam_gt->Inverse() * *fj.world_from_cam_gt;
    // Depth-free referee: how well each pose explains the keypoints' pixels.
    const double epipolar_gt =
        MedianSampsonDistance(fi, fj, pair.correspondences, gt);
    const DenseVerification dense_gt =
        VerifyDense(fj.dense, fi.dense, gt, tight);
    const DenseVerification dense_est =
        VerifyDense(fj.dense, fi.dense, pair.cam_i_from_cam_j, tight);
    std::cout << "pair " << pair.frame_i << "-" << pair.frame_j
              << ": raw / compensated: accepted " << before.num_accepted
              << " / " << check.num_accepted << ", within 3 cm of GT "
              << 100.0 * before.fraction_within << " / "
              << 100.0 * check.fraction_within << " %, Kabsch vs GT "
              << 100.0 * before.t_error << " / " << 100.0 * check.t_error
              << " cm, " << before.r_error_deg << " / " << check.r_error_deg
              << " deg; dense consistent " << dense_est.valid_fraction
              << " (Kabsch) vs " << dense_gt.valid_fraction
              << " (GT); epipolar median " << pair.epipolar_error
              << " px (Kabsch) vs " << epipolar_gt << " px (GT)\n";
    EXPECT_LT(pair.epipolar_error, 0.8);
    EXPECT_GE(dense_est.valid_fraction, 0.98 * dense_gt.valid_fraction);
    if (strict.count({pair.frame_i, pair.frame_j}) > 0) {
      EXPECT_GE(check.fraction_within, 0.99);
      EXPECT_LT(check.t_error, 0.02);
      EXPECT_LT(check.r_error_deg, 1.0);
    } else {
      // Compensated worst: 150-180 70.2% within 3 cm, 250-280 3.24 cm and
      // 2.14 degrees.
      EXPECT_GE(check.fraction_within, 0.65);
      EXPECT_LT(check.t_error, 0.035);
      EXPECT_LT(check.r_error_deg, 2.6);
      EXPECT_LT(pair.epipolar_error, epipolar_gt);
    }
    num_strict += check.Strict();
    num_strict_raw += before.Strict();
    sum_within += check.fraction_within;
    sum_within_raw += before.fraction_within;
    sum_t_error += check.t_error;
    sum_t_error_raw += before.t_error;
    // Counts never grow stage to stage.
    EXPECT_LE(pair.counts.raw, options_.matching.max_num_matches);
    EXPECT_LE(pair.counts.kabsch, pair.counts.raw);
    EXPECT_EQ(pair.counts.dense_verify,
              static_cast<int>(pair.correspondences.size()));
  }
  std::cout << num_strict_raw << " (raw) / " << num_strict
            << " (compensated) of " << results->size()
            << " pairs meet the issue's criteria\n";
  EXPECT_GE(num_strict, static_cast<int>(strict.size()));
  // Compensation helps on the whole: mean fraction within 3 cm 93.7 ->
  // 97.1 %, mean Kabsch error 1.54 -> 1.25 cm (measured).
  std::cout << "mean within 3 cm " << 100.0 * sum_within_raw / results->size()
            << " -> " << 100.0 * sum_within / results->size()
            << " %, mean Kabsch error "
            << 100.0 * sum_t_error_raw / results->size() << " -> "
            << 100.0 * sum_t_error / results->size() << " cm\n";
  EXPECT_GT(sum_within, sum_within_raw + 0.02 * results->size());
  EXPECT_LT(sum_t_error, 0.9 * sum_t_error_raw);
}

TEST_F(TumFrontEndTest, DeterministicAcrossRunsAndThreads) {
  // Frames: a second extraction gives the same keypoints and descriptors.
  const RgbdFrame rgbd = sequence_->ReadFrame(kStarts[1] + 5).value();
  FrontEndOptions one_thread = options_;
  one_thread.frames.num_threads = 1;
  const Frame again = MakeFrame(rgbd, sequence_->info().camera,
                                one_thread.frames, one_thread.features)
                          .value();
  const Frame& first = (*frames_)[Slot(kStarts[1] + 5)];
  ASSERT_EQ(again.keypoints.size(), first.keypoints.size());
  for (size_t k = 0; k < first.keypoints.size(); ++k) {
    ASSERT_EQ(again.keypoints[k].pixel, first.keypoints[k].pixel);
    ASSERT_EQ(again.keypoints[k].point_in_cam, first.keypoints[k].point_in_cam);
  }
  EXPECT_EQ(cv::norm(again.descriptors, first.descriptors, cv::NORM_INF), 0.0);
  EXPECT_EQ(again.dense.depth, first.dense.depth);
  EXPECT_EQ(again.dense.intensity, first.dense.intensity);

  // Pairs: 1 and 2 threads, twice.
  const std::vector<FramePair> pairs = ChunkPairs(0, 4);
  const std::vector<PairCorrespondences> a =
      MatchFramePairs(*frames_, pairs, options_, 1).value();
  const std::vector<PairCorrespondences> b =
      MatchFramePairs(*frames_, pairs, options_, 2).value();
  ASSERT_EQ(a.size(), b.size());
  for (size_t p = 0; p < a.size(); ++p) {
    EXPECT_EQ(a[p].accepted, b[p].accepted);
    EXPECT_EQ(a[p].counts.kabsch, b[p].counts.kabsch);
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

TEST_F(TumFrontEndTest, TexturelessAndMirroredViewsAreRejected) {
  // Counterparts that show no consistent geometry: a textureless grey view
  // of a flat wall (through the same distorted camera, so the undistortion
  // border must not produce keypoints either), and mirrored (left-right)
  // frames, each against the real frames of the *other* start (SIFT is not
  // mirror invariant and no rigid motion maps a scene onto its mirror; a
  // frame against its own mirror image would share the fixed strip on the
  // mirror axis, so that pairing is left out).
  // The real frames of kStarts only.
  std::vector<Frame> frames;
  for (const Frame& frame : *frames_) {
    if (frame.id <= 30 || (frame.id >= 150 && frame.id <= 180)) {
      frames.push_back(frame);
    }
  }
  const int num_real = static_cast<int>(frames.size());
  std::vector<FramePair> pairs;
  {
    const cv::Mat grey(480, 640, CV_8UC3, cv::Scalar::all(128));
    const cv::Mat wall(480, 640, CV_32FC1, cv::Scalar(1.5f));
    Frame textureless = MakeFrame(grey, wall, sequence_->info().camera,
                                  options_.frames, options_.features)
                            .value();
    textureless.id = 1000;
    EXPECT_TRUE(textureless.keypoints.empty())
        << textureless.keypoints.size() << " keypoints";
    frames.push_back(textureless);
    for (int k = 0; k < num_real; ++k) {
      pairs.emplace_back(k, static_cast<int>(frames.size()) - 1);
    }
  }
  for (const int start : kStarts) {
    for (const int offset : {0, 30}) {
      RgbdFrame rgbd = sequence_->ReadFrame(start + offset).value();
      cv::flip(rgbd.color, rgbd.color, 1);
      cv::flip(rgbd.depth, rgbd.depth, 1);
      Frame mirrored = MakeFrame(rgbd, sequence_->info().camera,
                                 options_.frames, options_.features)
                           .value();
      mirrored.id = 2000 + start + offset;
      frames.push_back(mirrored);
      for (int k = 0; k < num_real; ++k) {
        const bool same_start = (frames[k].id >= 150) == (start >= 150);
        if (!same_start) {
          pairs.emplace_back(k, static_cast<int>(frames.size()) - 1);
        }
      }
    }
  }
  const std::vector<PairCorrespondences> results =
      MatchFramePairs(frames, pairs, options_, 2).value();
  ASSERT_EQ(results.size(), 30u);
  std::map<FilterStage, int> stages;
  for (const PairCorrespondences& pair : results) {
    EXPECT_FALSE(pair.accepted) << pair.frame_i << "-" << pair.frame_j << ": "
                                << pair.correspondences.size();
    ++stages[pair.stage];
  }
  for (const auto& [stage, count] : stages) {
    std::cout << "rejected at " << FilterStageName(stage) << ": " << count
              << " pairs\n";
  }
}

}  // namespace
}  // namespace bundle
