// The depth/colour offset estimated from the data (depth_offset.h): the
// curve's minimum and the rules on hand-made curves, then both directions
// on small synthetic sequences: depth truly late and stamped so (the
// estimate stays near zero, the compensation is kept), and synchronised
// depth with stamps 4 ms late (the estimate undoes the stamps and the
// trajectory is no worse than without compensation).
#include "libbundle/bundling/depth_offset.h"

#include <cmath>
#include <iostream>
#include <memory>
#include <string>

#include <gtest/gtest.h>

#include "libbundle/bundling/bundler.h"
#include "libbundle/synth/synthetic_sequence.h"
#include "tests/testing/bundling.h"

namespace bundle {
namespace {

using testing::AteRmse;
using testing::SmallBundlingOptions;

TEST(FindCurveMinimum, VertexOfParabola) {
  // cost = 3 + 2 (c - 0.0013)^2 * 1e6 on the grid -0.01:0.002:0.01.
  std::vector<double> cost;
  for (int i = 0; i <= 10; ++i) {
    const double c = -0.01 + 0.002 * i;
    cost.push_back(3.0 + 2e6 * (c - 0.0013) * (c - 0.0013));
  }
  const CurveMinimum minimum = FindCurveMinimum(cost, -0.01, 0.002);
  EXPECT_TRUE(minimum.inside);
  EXPECT_NEAR(minimum.correction_s, 0.0013, 1e-9);
  EXPECT_NEAR(minimum.curvature, 4e6, 1e-3);
  EXPECT_NEAR(minimum.cost, 3.0, 1e-9);
}

TEST(FindCurveMinimum, AtTheEndIsNotInside) {
  const CurveMinimum minimum = FindCurveMinimum({1.0, 2.0, 3.0}, -0.002, 0.002);
  EXPECT_FALSE(minimum.inside);
  EXPECT_EQ(minimum.correction_s, -0.002);
}

DepthTimingOptions GridOptions() {
  DepthTimingOptions options;
  options.estimate_max_correction_s = 0.01;
  options.estimate_step_s = 0.002;
  return options;
}

// A parabola around `vertex` on GridOptions' grid.
std::vector<double> Parabola(double vertex) {
  std::vector<double> cost;
  for (double c : OffsetCandidates(GridOptions())) {
    cost.push_back(1.0 + 1e5 * (c - vertex) * (c - vertex));
  }
  return cost;
}

TEST(DecideDepthOffset, AppliesAClearMinimum) {
  DepthOffsetEstimate estimate;
  DecideDepthOffset(Parabola(-0.004), {-0.0041, -0.0039, -0.0042},
                    GridOptions(), &estimate);
  EXPECT_TRUE(estimate.applied) << estimate.reason;
  EXPECT_NEAR(estimate.estimated_correction_s, -0.004, 1e-9);
  EXPECT_EQ(estimate.applied_correction_s, estimate.estimated_correction_s);
  EXPECT_GT(estimate.cost_drop, 0.0);
}

TEST(DecideDepthOffset, RejectsWhatTheDataDoesNotSupport) {
  DepthOffsetEstimate spread;
  DecideDepthOffset(Parabola(-0.002), {-0.008, 0.006, -0.004}, GridOptions(),
                    &spread);
  EXPECT_FALSE(spread.applied);
  EXPECT_EQ(spread.applied_correction_s, 0.0);
  EXPECT_NE(spread.reason.find("2 standard errors"), std::string::npos)
      << spread.reason;

  DepthOffsetEstimate edge;
  DecideDepthOffset(Parabola(0.03), {0.01, 0.01}, GridOptions(), &edge);
  EXPECT_FALSE(edge.applied);
  EXPECT_NE(edge.reason.find("end of the grid"), std::string::npos)
      << edge.reason;

  DepthOffsetEstimate small;
  DecideDepthOffset(Parabola(-0.0015), {-0.0015, -0.0015, -0.0016},
                    GridOptions(), &small);
  EXPECT_FALSE(small.applied);
  EXPECT_NE(small.reason.find("estimate_min_correction_s"), std::string::npos)
      << small.reason;

  DepthOffsetEstimate alone;
  DecideDepthOffset(Parabola(-0.004), {-0.004}, GridOptions(), &alone);
  EXPECT_FALSE(alone.applied);
  EXPECT_NE(alone.reason.find("fewer than 2"), std::string::npos)
      << alone.reason;
}

TEST(DepthTimingOptions, EstimateKeysAreValidated) {
  DepthTimingOptions options;
  std::string error;
  EXPECT_TRUE(options.Validate(&error)) << error;
  options.estimate_step_s = 0.0;
  EXPECT_FALSE(options.Validate(&error));
  EXPECT_EQ(error.rfind("estimate_step_s = 0", 0), 0u) << error;
  options = DepthTimingOptions();
  options.offset_correction_s = 0.06;
  EXPECT_FALSE(options.Validate(&error));
  EXPECT_EQ(error.rfind("offset_correction_s", 0), 0u) << error;
  options = DepthTimingOptions();
  options.estimate_min_correction_s = 0.03;
  EXPECT_FALSE(options.Validate(&error));
  EXPECT_EQ(error.rfind("estimate_min_correction_s", 0), 0u) << error;
  options = DepthTimingOptions();
  options.estimate_pilot_chunks = 0;
  EXPECT_FALSE(options.Validate(&error));
  EXPECT_EQ(error.rfind("estimate_pilot_chunks = 0", 0), 0u) << error;
}

// Hand-held motion at 320x240 with Kinect noise, depth truly `true_offset`
// after colour and stamped `stamp_error` later than that.
std::unique_ptr<SyntheticSequence> OffsetSequence(double true_offset,
                                                  double stamp_error) {
  SyntheticSequenceOptions options;
  options.num_frames = 34;
  options.camera = options.camera.Scaled(320, 240);
  options.trajectory.preset = TrajectoryPreset::kLoop;
  options.max_speed_m_s = 0.5;
  options.max_rate_deg_s = 60.0;
  options.depth_time_offset_s = true_offset;
  options.depth_stamp_offset_s = stamp_error;
  StatusOr<std::unique_ptr<SyntheticSequence>> sequence =
      SyntheticSequence::Create(options);
  EXPECT_TRUE(sequence.ok()) << sequence.status().message();
  return sequence.ok() ? std::move(*sequence) : nullptr;
}

// ATE (metres) of the bundler on `sequence` with the estimate (*estimate
// gets what it found) and with compensation off.
void BundleBothWays(const SyntheticSequence& sequence,
                    DepthOffsetEstimate* estimate, double* ate_estimated,
                    double* ate_off) {
  BundlingOptions options = SmallBundlingOptions();
  options.front_end.frames.depth_timing.estimate_offset = true;
  // The pilot's figures below were measured with SIFT's doubled first
  // octave: at 320x240 the default octave 0 keeps a quarter of the keys and
  // the pilot's estimate on truly-late depth moves from ~1 to 3.5 ms.
  options.front_end.features.sift_first_octave = -1;
  options.refine.enabled = false;
  const StatusOr<BundlingResult> estimated = RunBundling(sequence, options);
  ASSERT_TRUE(estimated.ok()) << estimated.status().message();
  options.front_end.frames.depth_timing.compensate = false;
  const StatusOr<BundlingResult> off = RunBundling(sequence, options);
  ASSERT_TRUE(off.ok()) << off.status().message();
  EXPECT_EQ(estimated->num_invalid_frames, 0);
  EXPECT_EQ(off->num_invalid_frames, 0);
  EXPECT_FALSE(off->depth_timing.estimated);
  *estimate = estimated->depth_timing;
  *ate_estimated = AteRmse(sequence, *estimated);
  *ate_off = AteRmse(sequence, *off);
  std::cout << "stamped " << 1e3 * estimate->stamped_offset_s
            << " ms, correction " << 1e3 * estimate->applied_correction_s
            << " ms (" << estimate->reason << "; pilot " << estimate->seconds
            << " s); ATE " << 1e3 * *ate_estimated << " mm, without "
            << "compensation " << 1e3 * *ate_off << " mm\n";
}

TEST(DepthOffsetBundling, DepthTrulyLateKeepsTheCompensation) {
  const std::unique_ptr<SyntheticSequence> sequence =
      OffsetSequence(0.006, 0.0);
  ASSERT_NE(sequence, nullptr);
  DepthOffsetEstimate estimate;
  double ate_estimated = 0.0, ate_off = 0.0;
  BundleBothWays(*sequence, &estimate, &ate_estimated, &ate_off);
  EXPECT_NEAR(estimate.stamped_offset_s, 0.006, 0.0011);
  EXPECT_TRUE(estimate.estimated);
  EXPECT_GE(estimate.num_pilot_chunks, 2);
  EXPECT_EQ(estimate.corrections_s.size(), estimate.cost.size());
  EXPECT_LT(std::abs(estimate.applied_correction_s), 0.0015);
  EXPECT_LT(ate_estimated, ate_off);
}

TEST(DepthOffsetBundling, SynchronisedWithOffsetStampsDoesNotHurt) {
  const std::unique_ptr<SyntheticSequence> sequence =
      OffsetSequence(0.0, 0.004);
  ASSERT_NE(sequence, nullptr);
  DepthOffsetEstimate estimate;
  double ate_estimated = 0.0, ate_off = 0.0;
  BundleBothWays(*sequence, &estimate, &ate_estimated, &ate_off);
  EXPECT_NEAR(estimate.stamped_offset_s, 0.004, 0.0011);
  ASSERT_TRUE(estimate.applied) << estimate.reason;
  EXPECT_NEAR(estimate.applied_correction_s, -0.004, 0.0015);
  EXPECT_LE(ate_estimated, 1.05 * ate_off);

  // Every shard and the merge recompute the same pilot: the same correction,
  // the same bundling as one process.
  BundlingOptions options = SmallBundlingOptions();
  options.front_end.frames.depth_timing.estimate_offset = true;
  // The pilot's figures below were measured with SIFT's doubled first
  // octave: at 320x240 the default octave 0 keeps a quarter of the keys and
  // the pilot's estimate on truly-late depth moves from ~1 to 3.5 ms.
  options.front_end.features.sift_first_octave = -1;
  options.refine.enabled = false;
  const StatusOr<BundlingResult> sharded =
      testing::BundleFromShards(*sequence, options, {{0, 2}, {2, 4}});
  ASSERT_TRUE(sharded.ok()) << sharded.status().message();
  EXPECT_EQ(sharded->depth_timing.applied_correction_s,
            estimate.applied_correction_s);
  EXPECT_EQ(AteRmse(*sequence, *sharded), ate_estimated);
}

}  // namespace
}  // namespace bundle
