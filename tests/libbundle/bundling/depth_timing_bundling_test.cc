// The bundler's depth/colour time offset compensation
// (frames.depth_timing): on a synthetic sequence whose depth is rendered
// 15 +- 4 ms after its colour, the camera motion from the chunk's chained
// poses moves every frame's depth to its colour time, and the trajectory
// comes closer to the ground truth than without.
#include <iostream>
#include <memory>

#include <gtest/gtest.h>

#include "libbundle/bundling/bundler.h"
#include "libbundle/eval/trajectory_eval.h"
#include "libbundle/synth/synthetic_sequence.h"
#include "tests/testing/bundling.h"

namespace bundle {
namespace {

using testing::AteRmse;

TEST(DepthTimingBundling, CompensationLowersSyntheticAte) {
  SyntheticSequenceOptions sequence_options;
  sequence_options.num_frames = 21;
  sequence_options.camera = sequence_options.camera.Scaled(320, 240);
  sequence_options.sensor = SensorOptions::None();
  sequence_options.trajectory.preset = TrajectoryPreset::kFast;
  sequence_options.depth_time_offset_s = 0.015;
  sequence_options.timestamp_jitter_s = 0.002;
  StatusOr<std::unique_ptr<SyntheticSequence>> sequence =
      SyntheticSequence::Create(sequence_options);
  ASSERT_TRUE(sequence.ok()) << sequence.status().message();

  BundlingOptions options;
  options.front_end.features.max_num_features = 512;
  options.front_end.frames.depth_distorted = false;
  options.refine.enabled = false;
  options.front_end.frames.depth_timing.compensate = false;
  const StatusOr<BundlingResult> plain = RunBundling(**sequence, options);
  ASSERT_TRUE(plain.ok()) << plain.status().message();
  options.front_end.frames.depth_timing.compensate = true;
  const StatusOr<BundlingResult> compensated = RunBundling(**sequence, options);
  ASSERT_TRUE(compensated.ok()) << compensated.status().message();
  EXPECT_EQ(plain->num_invalid_frames, 0);
  EXPECT_EQ(compensated->num_invalid_frames, 0);
  EXPECT_EQ(plain->times.depth_timing_s, 0.0);
  EXPECT_GT(compensated->times.depth_timing_s, 0.0);

  const double ate_plain = AteRmse(**sequence, *plain);
  const double ate_compensated = AteRmse(**sequence, *compensated);
  std::cout << "ATE without compensation " << 1000.0 * ate_plain << " mm, with "
            << 1000.0 * ate_compensated << " mm; "
            << "compensation " << 1000.0 * compensated->times.depth_timing_s
            << " ms of local_chain_solve_verify_s "
            << 1000.0 * compensated->times.local_chain_solve_verify_s
            << " ms\n";
  EXPECT_LT(ate_compensated, 0.7 * ate_plain);
}

}  // namespace
}  // namespace bundle
