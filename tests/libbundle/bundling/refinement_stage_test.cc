#include "libbundle/bundling/refinement_stage.h"

#include <cstdio>
#include <memory>

#include <gtest/gtest.h>

#include "libbundle/bundling/propagation.h"
#include "tests/testing/bundling.h"

namespace bundle {
namespace {

// What the refinement starts from: chunks, global solve and propagated
// poses of a noisy synthetic sweep, and every frame's dense cache as the
// bundler hands it over (the chunks' caches, moved to the colour time).
struct RefinementInput {
  std::vector<ChunkResult> chunks;
  GlobalResult global;
  std::vector<std::optional<Pose3d>> poses;
  std::vector<DenseFrame> dense;
};

RefinementInput MakeInput(const SequenceReader& reader,
                          const BundlingOptions& options) {
  RefinementInput in;
  in.chunks = testing::SolveChunksAlone(reader, options);
  const std::vector<Frame> keyframes = TakeKeyframes(&in.chunks);
  StatusOr<GlobalResult> global =
      GlobalStage(options, 2).Run(in.chunks, keyframes);
  EXPECT_TRUE(global.ok()) << global.status().message();
  in.global = std::move(*global);
  std::vector<FrameResult> frames(reader.NumFrames());
  in.poses = PropagatePoses(in.chunks, in.global, &frames);
  in.dense.resize(reader.NumFrames());
  for (const ChunkResult& chunk : in.chunks) {
    for (size_t k = 0; k < chunk.dense.size(); ++k) {
      in.dense[chunk.first_frame + chunk.first_owned + k] = chunk.dense[k];
    }
  }
  return in;
}

// ATE RMSE of `poses` against the GT (metres).
double Rmse(const SequenceReader& reader,
            const std::vector<std::optional<Pose3d>>& poses) {
  BundlingResult result;
  for (size_t f = 0; f < poses.size(); ++f) {
    FrameResult frame;
    frame.index = static_cast<int>(f);
    frame.timestamp = reader.Frame(f).timestamp;
    frame.valid = poses[f].has_value();
    if (frame.valid) frame.world_from_cam = *poses[f];
    result.frames.push_back(frame);
  }
  return testing::AteRmse(reader, result);
}

// The noisy 21-frame sweep and what the refinement starts from, made once
// for the tests that share them (rendering and the chunk and global stages
// are most of each test's time; refine.* does not enter them).
class RefinementStageTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    sequence_ = testing::SmallSyntheticSequence(21, /*noise=*/true).release();
    input_ = new RefinementInput(
        MakeInput(*sequence_, testing::SmallBundlingOptions()));
  }
  static void TearDownTestSuite() {
    delete input_;
    delete sequence_;
  }
  static const SyntheticSequence& Sequence() { return *sequence_; }
  static RefinementInput Input() { return *input_; }

 private:
  static inline SyntheticSequence* sequence_ = nullptr;
  static inline RefinementInput* input_ = nullptr;
};

TEST_F(RefinementStageTest, RefinesAllFramesWithDensePairs) {
  const BundlingOptions options = testing::SmallBundlingOptions();
  RefinementInput in = Input();
  for (const auto& pose : in.poses) ASSERT_TRUE(pose.has_value());
  const double before = Rmse(Sequence(), in.poses);
  const LevelSummary summary =
      RefinementStage(options, 2)
          .Run(in.chunks, in.global, &in.dense, &in.poses);
  EXPECT_TRUE(summary.applied) << summary.message;
  EXPECT_EQ(summary.num_poses, 21);
  EXPECT_GT(summary.num_dense_pairs, 20);
  EXPECT_GT(summary.num_sparse, 0);
  ASSERT_EQ(summary.solves.size(), 1u);
  // The size of the change; its sign: NoiseAwareNormalisedTermsKeepThe-
  // Accuracy below.
  const double after = Rmse(Sequence(), in.poses);
  EXPECT_LT(after, 0.002) << before << " -> " << after;
  EXPECT_LT(before, 0.002);
}

// Estimated term weights (the default): each solve's weights are the
// factors over its terms' measured sigma^2, reported per solve; with two
// passes the second estimate is taken at the poses the first solve left,
// where the dense residuals are no larger.
TEST_F(RefinementStageTest, WeighsEachTermByItsMeasuredNoise) {
  BundlingOptions options = testing::SmallBundlingOptions();
  ASSERT_TRUE(options.refine.estimate_term_weights);
  options.refine.term_weight_passes = 2;
  RefinementInput in = Input();
  const LevelSummary summary =
      RefinementStage(options, 2)
          .Run(in.chunks, in.global, &in.dense, &in.poses);
  EXPECT_TRUE(summary.applied) << summary.message;
  ASSERT_EQ(summary.solves.size(), 2u);
  ASSERT_EQ(summary.term_weights.size(), 2u);
  const BundleTermOptions& factors = options.refine.terms;
  for (const TermWeightEstimate& e : summary.term_weights) {
    const TermSigmas& s = e.sigmas;
    ASSERT_GT(s.sparse, 0.0);
    ASSERT_GT(s.depth, 0.0);
    ASSERT_GT(s.color, 0.0);
    EXPECT_GT(s.depth_rows, 1000);
    EXPECT_GT(s.color_rows, 1000);
    EXPECT_DOUBLE_EQ(e.sparse_weight,
                     factors.sparse_weight / (s.sparse * s.sparse));
    EXPECT_DOUBLE_EQ(e.depth_weight,
                     factors.depth_weight / (s.depth * s.depth));
    EXPECT_DOUBLE_EQ(e.color_weight,
                     factors.color_weight / (s.color * s.color));
    // Sub-millimetre sensor noise: the depth rows' sigma is well below the
    // 2 cm association gate.
    EXPECT_LT(s.depth, 0.005);
  }
  const TermSigmas& first = summary.term_weights[0].sigmas;
  const TermSigmas& second = summary.term_weights[1].sigmas;
  EXPECT_LE(second.depth, 1.05 * first.depth);
  EXPECT_LE(second.color, 1.05 * first.color);
  EXPECT_NE(summary.message.find("term sigmas"), std::string::npos)
      << summary.message;
  EXPECT_LT(Rmse(Sequence(), in.poses), 0.002);
}

// The refinement's default terms (noise-aware keypoints, each term
// normalised by its row count, colour on, a 2 cm association gate) keep the
// accuracy of the propagated poses on the 21-frame noisy sweep and beat the
// earlier per-row metre weights without colour (measured: 0.236 mm
// propagated -> 0.160 mm refined; the old terms 0.227 mm).
TEST_F(RefinementStageTest, NoiseAwareNormalisedTermsKeepTheAccuracy) {
  BundlingOptions options = testing::SmallBundlingOptions();
  RefinementInput in = Input();
  RefinementInput old_terms_input = in;
  const double before = Rmse(Sequence(), in.poses);
  const LevelSummary summary =
      RefinementStage(options, 2)
          .Run(in.chunks, in.global, &in.dense, &in.poses);
  EXPECT_TRUE(summary.applied) << summary.message;
  const double after = Rmse(Sequence(), in.poses);

  BundleTermOptions& old_terms = options.refine.terms;
  old_terms.normalize_terms = false;
  old_terms.sparse_noise_aware = false;
  old_terms.depth_weight = 1.0;
  old_terms.color_weight = 0.0;
  old_terms.dense.max_distance = 0.15;
  RefinementStage(options, 2)
      .Run(old_terms_input.chunks, old_terms_input.global,
           &old_terms_input.dense, &old_terms_input.poses);
  const double after_old = Rmse(Sequence(), old_terms_input.poses);
  std::printf("propagated %.3f mm -> refined %.3f mm (old terms %.3f mm)\n",
              1e3 * before, 1e3 * after, 1e3 * after_old);
  EXPECT_LT(after, before + 0.0002) << before << " -> " << after;
  EXPECT_LT(after, after_old);
}

// On exact data (no sensor noise; depth 6 ms late, compensated) the
// refinement started at the ground truth stays there: the optimum of its
// energy is unbiased. BundleFusion's gradient-magnitude colour signal is
// not: it scales with the viewing distance (pixels per metre of surface),
// so alone it pulls the poses away, where the intensity stays close
// (measured at 320x240, 30 frames: all default terms 0.118 mm; colour alone
// 0.39 mm intensity, 0.66 mm gradient magnitude; before the colour term
// compared intensities, skipped depth edges and compensated gain, the
// default terms moved the truth by 0.8 mm at 640x480).
TEST(RefinementStage, StartedAtTheTruthOnExactDataStaysThere) {
  SyntheticSequenceOptions synth;
  synth.num_frames = 30;
  synth.camera = synth.camera.Scaled(320, 240);
  synth.sensor = SensorOptions::None();
  synth.trajectory.preset = TrajectoryPreset::kSweep;
  synth.max_speed_m_s = 0.5;
  synth.max_rate_deg_s = 60.0;
  StatusOr<std::unique_ptr<SyntheticSequence>> sequence =
      SyntheticSequence::Create(synth);
  ASSERT_TRUE(sequence.ok()) << sequence.status().message();
  const SequenceReader& reader = **sequence;
  const BundlingOptions options;
  const RefinementInput in = MakeInput(reader, options);
  std::vector<std::optional<Pose3d>> truth(reader.NumFrames());
  for (int f = 0; f < reader.NumFrames(); ++f) {
    truth[f] = reader.Frame(f).world_from_cam_gt;
  }
  // ATE RMSE after refining from the truth with `terms`.
  auto refined = [&](const BundleTermOptions& terms) {
    BundlingOptions o = options;
    o.refine.terms = terms;
    RefinementInput run = in;
    run.poses = truth;
    const LevelSummary summary = RefinementStage(o, 2).Run(
        run.chunks, run.global, &run.dense, &run.poses);
    EXPECT_TRUE(summary.applied) << summary.message;
    return Rmse(reader, run.poses);
  };
  const double all_terms = refined(options.refine.terms);
  BundleTermOptions color = options.refine.terms;
  color.sparse_weight = 1e-9;  // keeps every frame in the problem
  color.depth_weight = 0.0;
  const double intensity = refined(color);
  color.dense.photometric_signal = PhotometricSignal::kGradientMagnitude;
  color.color_weight *= 0.1;  // gradient magnitudes are smaller
  const double gradient_magnitude = refined(color);
  std::printf(
      "from the truth: default terms %.3f mm; colour alone: "
      "intensity %.3f mm, gradient magnitude %.3f mm\n",
      1e3 * all_terms, 1e3 * intensity, 1e3 * gradient_magnitude);
  EXPECT_LT(all_terms, 0.0002);
  EXPECT_LT(intensity, 0.8 * gradient_magnitude);
}

// Coarse to fine: one solve per level, the finer caches re-read from the
// sequence at their own size; without a sequence the finer levels are
// skipped and the summary says so.
TEST_F(RefinementStageTest, SolvesEachDenseLevelCoarseToFine) {
  BundlingOptions options = testing::SmallBundlingOptions();
  options.refine.dense_level_widths = {80, 160};
  options.refine.dense_level_strides = {2, 4};
  RefinementInput in = Input();
  RefinementInput without_reader = in;
  const LevelSummary summary =
      RefinementStage(options, 2, &Sequence())
          .Run(in.chunks, in.global, &in.dense, &in.poses);
  EXPECT_TRUE(summary.applied) << summary.message;
  ASSERT_EQ(summary.solves.size(), 2u);
  EXPECT_TRUE(summary.solves[1].IsSolutionUsable());
  EXPECT_EQ(summary.message.find("skipped"), std::string::npos)
      << summary.message;
  EXPECT_LT(Rmse(Sequence(), in.poses), 0.002);

  const LevelSummary coarse =
      RefinementStage(options, 2)
          .Run(without_reader.chunks, without_reader.global,
               &without_reader.dense, &without_reader.poses);
  EXPECT_TRUE(coarse.applied) << coarse.message;
  EXPECT_EQ(coarse.solves.size(), 1u);
  EXPECT_NE(coarse.message.find("dense levels from 160 px wide skipped"),
            std::string::npos)
      << coarse.message;
}

TEST_F(RefinementStageTest, KeepsThePosesWhenDisabledOrRejected) {
  BundlingOptions options = testing::SmallBundlingOptions();
  RefinementInput in = Input();
  const std::vector<std::optional<Pose3d>> propagated = in.poses;

  options.refine.enabled = false;
  LevelSummary off = RefinementStage(options, 2)
                         .Run(in.chunks, in.global, &in.dense, &in.poses);
  EXPECT_FALSE(off.applied);
  EXPECT_EQ(off.message, "disabled (refine.enabled = false)");

  options.refine.enabled = true;
  options.refine.max_pose_change = 1e-9;
  LevelSummary rejected = RefinementStage(options, 2)
                              .Run(in.chunks, in.global, &in.dense, &in.poses);
  EXPECT_FALSE(rejected.applied);
  EXPECT_NE(rejected.message.find("refinement rejected: frame"),
            std::string::npos)
      << rejected.message;
  for (size_t f = 0; f < propagated.size(); ++f) {
    EXPECT_EQ(in.poses[f]->translation(), propagated[f]->translation());
  }
}

}  // namespace
}  // namespace bundle
