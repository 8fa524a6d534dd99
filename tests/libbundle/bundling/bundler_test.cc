#include "libbundle/bundling/bundler.h"

#include <csignal>
#include <memory>
#include <string>

#include <gtest/gtest.h>

#include "libbundle/bundling/level_solve.h"
#include "libbundle/eval/trajectory_eval.h"
#include "libbundle/synth/synthetic_sequence.h"
#include "libbundle/util/interrupt.h"
#include "tests/testing/bundling.h"

namespace bundle {
namespace {

std::unique_ptr<SyntheticSequence> MakeSequence(
    int num_frames, bool noise = false,
    TrajectoryPreset trajectory = TrajectoryPreset::kSweep) {
  return testing::SmallSyntheticSequence(num_frames, noise, trajectory);
}

BundlingOptions TestOptions() { return testing::SmallBundlingOptions(); }

using testing::AteRmse;
using testing::BlankColor;
using testing::BlankDepth;

// Largest position error of the valid frames after the ATE alignment.
double MaxPositionError(const SequenceReader& reader,
                        const BundlingResult& result) {
  return testing::AteErrors(reader, result).max;
}

// Wraps a reader and serves frame `from` of `other` in place of frame `at`
// (a frame from elsewhere in the middle of a chunk; timestamps and ground
// truth stay those of `at`).
class SwapFrameReader : public SequenceReader {
 public:
  SwapFrameReader(const SequenceReader* base, int at,
                  const SequenceReader* other, int from)
      : base_(base), at_(at), other_(other), from_(from) {}
  const SequenceInfo& info() const override { return base_->info(); }
  int NumFrames() const override { return base_->NumFrames(); }
  const FrameInfo& Frame(int index) const override {
    return base_->Frame(index);
  }
  StatusOr<RgbdFrame> ReadFrame(int index) const override {
    if (index != at_) return base_->ReadFrame(index);
    StatusOr<RgbdFrame> frame = other_->ReadFrame(from_);
    if (frame.ok()) frame->info = base_->Frame(index);
    return frame;
  }

 private:
  const SequenceReader* base_;
  int at_;
  const SequenceReader* other_;
  int from_;
};

TEST(Bundler, RecoversSyntheticTrajectoryAcrossChunks) {
  const std::unique_ptr<SyntheticSequence> sequence = MakeSequence(21);
  StatusOr<BundlingResult> result =
      RunBundling(*sequence, TestOptions(), {0, false});
  ASSERT_TRUE(result.ok()) << result.status().message();
  ASSERT_EQ(result->frames.size(), 21u);
  EXPECT_EQ(result->num_invalid_frames, 0);
  ASSERT_EQ(result->chunks.size(), 2u);  // [0, 10], [10, 20]
  EXPECT_EQ(result->chunks[1].first_frame, 10);
  EXPECT_EQ(result->chunks[1].keyframe, 10);
  EXPECT_GT(result->chunks[0].num_keyframe_features, 0);
  EXPECT_EQ(result->global_problem.NumPoses(), 2);
  EXPECT_GT(result->global.correspondences.num_accepted, 0);
  for (const ChunkSummary& c : result->chunks) {
    EXPECT_EQ(c.solution, "optimised") << c.message;
    EXPECT_GT(c.correspondences.num_accepted, 0);
  }
  EXPECT_TRUE(result->refine.applied) << result->refine.message;
  const double ate = AteRmse(*sequence, *result);
  std::cout << "ATE RMSE " << ate * 100.0 << " cm\n";
  EXPECT_LT(ate, 0.01);
}

TEST(Bundler, SameBytesForOneAndTwoThreads) {
  const std::unique_ptr<SyntheticSequence> sequence = MakeSequence(12);
  BundlingOptions options = TestOptions();
  options.num_threads = 1;
  StatusOr<BundlingResult> one = RunBundling(*sequence, options, {0, false});
  options.num_threads = 2;
  StatusOr<BundlingResult> two = RunBundling(*sequence, options, {0, false});
  ASSERT_TRUE(one.ok() && two.ok());
  ASSERT_EQ(one->frames.size(), two->frames.size());
  for (size_t i = 0; i < one->frames.size(); ++i) {
    ASSERT_EQ(one->frames[i].valid, two->frames[i].valid);
    double a[7], b[7];
    one->frames[i].world_from_cam.ToParameters(a);
    two->frames[i].world_from_cam.ToParameters(b);
    for (int k = 0; k < 7; ++k) EXPECT_EQ(a[k], b[k]) << "frame " << i;
  }
}

TEST(Bundler, FrameWithoutDepthIsReportedInvalidAndRunGoesOn) {
  const std::unique_ptr<SyntheticSequence> sequence = MakeSequence(12);
  const testing::EditedReader reader = BlankDepth(sequence.get(), 4, 4);
  StatusOr<BundlingResult> result =
      RunBundling(reader, TestOptions(), {0, false});
  ASSERT_TRUE(result.ok()) << result.status().message();
  EXPECT_EQ(result->num_invalid_frames, 1);
  EXPECT_FALSE(result->frames[4].valid);
  EXPECT_NE(result->frames[4].reason.find("depth"), std::string::npos)
      << result->frames[4].reason;
  for (int i = 0; i < 12; ++i) {
    if (i != 4) EXPECT_TRUE(result->frames[i].valid) << i;
  }
  EXPECT_LT(AteRmse(reader, *result), 0.01);
}

TEST(Bundler, IcpPlacesFramesWithoutKeypoints) {
  const std::unique_ptr<SyntheticSequence> sequence = MakeSequence(21);
  const testing::EditedReader reader = BlankColor(sequence.get(), 4, 7);
  BundlingOptions options = TestOptions();
  // A flat grey frame next to textured ones is colour-inconsistent, which a
  // real textureless wall seen from two poses is not: check geometry only.
  options.front_end.filters.dense_max_color_diff = 1.0;

  options.icp_fallback = false;
  StatusOr<BundlingResult> off = RunBundling(reader, options, {0, false});
  ASSERT_TRUE(off.ok()) << off.status().message();
  EXPECT_EQ(off->num_invalid_frames, 4);
  for (int i = 4; i <= 7; ++i) {
    EXPECT_FALSE(off->frames[i].valid) << i;
    EXPECT_NE(off->frames[i].reason.find("too few features"), std::string::npos)
        << off->frames[i].reason;
  }
  EXPECT_EQ(off->chunks[0].num_icp_fallback, 0);

  options.icp_fallback = true;
  StatusOr<BundlingResult> on = RunBundling(reader, options, {0, false});
  ASSERT_TRUE(on.ok()) << on.status().message();
  EXPECT_EQ(on->num_invalid_frames, 0);
  EXPECT_EQ(on->chunks[0].num_icp_fallback, 4);
  EXPECT_EQ(on->chunks[0].solution, "optimised") << on->chunks[0].message;
  const double max_error = MaxPositionError(reader, *on);
  std::cout << "ICP fallback: max position error " << max_error * 100.0
            << " cm, ATE " << AteRmse(reader, *on) * 100.0 << " cm\n";
  EXPECT_LT(max_error, 0.015);
}

TEST(Bundler, TexturelessSequenceIsPlacedByIcpAlone) {
  const std::unique_ptr<SyntheticSequence> sequence = MakeSequence(12);
  const testing::EditedReader reader = BlankColor(sequence.get(), 0, 11);
  StatusOr<BundlingResult> result =
      RunBundling(reader, TestOptions(), {0, false});
  ASSERT_TRUE(result.ok()) << result.status().message();
  EXPECT_EQ(result->num_invalid_frames, 0);
  EXPECT_EQ(result->chunks[0].num_keyframe_features, 0);
  EXPECT_EQ(result->chunks[0].num_icp_fallback, 10);
  const double max_error = MaxPositionError(reader, *result);
  std::cout << "ICP only: max position error " << max_error * 100.0 << " cm\n";
  EXPECT_LT(max_error, 0.02);
}

TEST(Bundler, FrameFromElsewhereFailsAndIsReported) {
  const std::unique_ptr<SyntheticSequence> sequence = MakeSequence(21);
  // Frame 5 shows the far side of the room (the loop's frame 30 of 60): it
  // matches nothing in its chunk, and the ICP fallback's pose fails the
  // dense check.
  const std::unique_ptr<SyntheticSequence> loop =
      MakeSequence(60, false, TrajectoryPreset::kLoop);
  const SwapFrameReader reader(sequence.get(), 5, loop.get(), 30);
  StatusOr<BundlingResult> result =
      RunBundling(reader, TestOptions(), {0, false});
  ASSERT_TRUE(result.ok()) << result.status().message();
  EXPECT_FALSE(result->frames[5].valid);
  EXPECT_NE(result->frames[5].reason.find("ICP fallback"), std::string::npos)
      << result->frames[5].reason;
  EXPECT_EQ(result->num_invalid_frames, 1);
  EXPECT_LT(MaxPositionError(reader, *result), 0.02);
}

TEST(Bundler, ChunkFailingVerificationIsReportedNotPlaced) {
  const std::unique_ptr<SyntheticSequence> sequence = MakeSequence(11);
  BundlingOptions options = TestOptions();
  // No pose can be this consistent: every frame after the anchor fails the
  // dense check in both the optimised and the chained solution.
  options.verify_max_error = 1e-6;
  StatusOr<BundlingResult> result = RunBundling(*sequence, options, {0, false});
  ASSERT_TRUE(result.ok()) << result.status().message();
  const ChunkSummary& chunk = result->chunks[0];
  EXPECT_NE(chunk.message.find("verification"), std::string::npos)
      << chunk.message;
  EXPECT_EQ(chunk.num_valid_frames, 1);
  EXPECT_TRUE(result->frames[0].valid);
  for (int i = 1; i < 11; ++i) {
    EXPECT_FALSE(result->frames[i].valid) << i;
    EXPECT_NE(result->frames[i].reason.find("chunk verification"),
              std::string::npos)
        << result->frames[i].reason;
  }
}

TEST(Bundler, GlobalCandidatesAndRefinePairsAreCapped) {
  const std::unique_ptr<SyntheticSequence> sequence = MakeSequence(21);
  BundlingOptions options = TestOptions();
  options.chunk_size = 6;  // chunks [0, 5], [5, 10], [10, 15], [15, 20]
  options.global_max_candidates = 0;
  options.refine.dense_chunk_pairs = true;
  StatusOr<BundlingResult> all = RunBundling(*sequence, options, {0, false});
  ASSERT_TRUE(all.ok()) << all.status().message();
  ASSERT_EQ(all->chunks.size(), 4u);
  EXPECT_EQ(all->global.correspondences.num_pairs, 6);  // 4 keyframes

  options.global_max_candidates = 2;
  options.refine.dense_chunk_pairs = false;
  StatusOr<BundlingResult> capped = RunBundling(*sequence, options, {0, false});
  ASSERT_TRUE(capped.ok()) << capped.status().message();
  EXPECT_EQ(capped->global.correspondences.num_pairs, 0 + 1 + 2 + 2);
  EXPECT_LT(capped->refine.num_dense_pairs, all->refine.num_dense_pairs);
  EXPECT_EQ(capped->num_invalid_frames, 0);
  EXPECT_LT(AteRmse(*sequence, *capped), 0.01);
}

TEST(Bundler, MaxFramesAndEmptyInput) {
  const std::unique_ptr<SyntheticSequence> sequence = MakeSequence(12);
  StatusOr<BundlingResult> result =
      RunBundling(*sequence, TestOptions(), {5, false});
  ASSERT_TRUE(result.ok()) << result.status().message();
  EXPECT_EQ(result->frames.size(), 5u);
  EXPECT_EQ(result->chunks.size(), 1u);

  BundlingOptions bad = TestOptions();
  bad.chunk_size = 1;
  StatusOr<BundlingResult> invalid = RunBundling(*sequence, bad, {0, false});
  ASSERT_FALSE(invalid.ok());
  EXPECT_EQ(invalid.status().code(), StatusCode::kInvalidArgument);
  EXPECT_NE(invalid.status().message().find("bundling.chunk_size"),
            std::string::npos);
}

TEST(MaxPairResiduals, LargestDistancePerPair) {
  BundleProblem problem({Pose3d::Identity(), Pose3d::Identity()});
  SparseCorrespondence a;
  a.frame_i = 0;
  a.frame_j = 1;
  a.point_in_cam_i = Vector3d(0, 0, 1);
  a.point_in_cam_j = Vector3d(0, 0.03, 1);
  SparseCorrespondence b = a;
  b.point_in_cam_j = Vector3d(0.1, 0, 1);
  problem.sparse() = {a, b};
  const auto residuals = MaxPairResiduals(problem);
  ASSERT_EQ(residuals.size(), 1u);
  EXPECT_NEAR(residuals.at({0, 1}), 0.1, 1e-12);
}

}  // namespace
}  // namespace bundle

namespace bundle {
namespace {

TEST(Bundler, StopsWithCancelledAfterASignal) {
  const std::unique_ptr<SyntheticSequence> sequence = MakeSequence(12);
  SetInterruptSignalForTesting(SIGTERM);
  const StatusOr<BundlingResult> result =
      RunBundling(*sequence, TestOptions(), {0, false});
  SetInterruptSignalForTesting(0);
  ASSERT_FALSE(result.ok());
  EXPECT_EQ(result.status().code(), StatusCode::kCancelled);
  EXPECT_NE(result.status().message().find("before chunk 0 of bundling"),
            std::string::npos)
      << result.status().message();
}

}  // namespace
}  // namespace bundle
