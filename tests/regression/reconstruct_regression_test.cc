// Regression tests of the whole pipeline (libbundle/bundling + TSDF) against
// ground truth, with bounds in tests/regression/bounds.yaml (just above what
// was measured). Each prints "measured vs bound". The TUM sequence's
// bundling is also checked against a sharded one (bit-identical).
#include <iostream>
#include <memory>
#include <string>

#include <gtest/gtest.h>

#include "libbundle/bundling/bundler.h"
#include "libbundle/bundling/reconstruction.h"
#include "libbundle/eval/mesh_eval.h"
#include "libbundle/eval/trajectory_eval.h"
#include "libbundle/io/sequence.h"
#include "libbundle/synth/synthetic_sequence.h"
#include "libbundle/tsdf/marching_cubes.h"
#include "libbundle/util/timer.h"
#include "tests/regression/bounds.h"
#include "tests/testing/bundling.h"
#include "tests/testing/testing.h"

namespace bundle {
namespace {

using testing::Bound;

void Check(const std::string& what, double measured, const std::string& key) {
  const double bound = Bound(key);
  std::cout << what << ": measured " << measured << " vs bound " << bound
            << " (" << key << ")\n";
  EXPECT_LE(measured, bound) << what;
}

StatusOr<AteResult> Ate(const SequenceReader& reader,
                        const BundlingResult& result) {
  Trajectory gt, est;
  for (const FrameResult& f : result.frames) {
    const FrameInfo& info = reader.Frame(f.index);
    if (info.world_from_cam_gt) {
      gt.push_back({info.timestamp, *info.world_from_cam_gt, true});
    }
    est.push_back({f.timestamp, f.world_from_cam, f.valid});
  }
  return ComputeAte(gt, est);
}

// RPE between consecutive frames (evaluate_rpe.py --delta 1 --delta_unit f).
StatusOr<RpeResult> Rpe(const SequenceReader& reader,
                        const BundlingResult& result) {
  Trajectory gt, est;
  for (const FrameResult& f : result.frames) {
    const FrameInfo& info = reader.Frame(f.index);
    if (info.world_from_cam_gt) {
      gt.push_back({info.timestamp, *info.world_from_cam_gt, true});
    }
    est.push_back({f.timestamp, f.world_from_cam, f.valid});
  }
  RpeOptions options;
  options.unit = RpeUnit::kFrames;
  return ComputeRpe(gt, est, options);
}

// Bundling + TSDF of a synthetic preset with Kinect noise; checks ATE, RPE,
// invalid frames and the mesh's mean distance to the scene against the
// bounds under `key` ("synthetic_loop": synthetic_loop.ate_rmse_m, ...).
void CheckSynthetic(const std::string& key, TrajectoryPreset preset,
                    int num_frames, int width) {
  SyntheticSequenceOptions synth;
  synth.num_frames = num_frames;
  synth.sensor = SensorOptions::Kinect();
  synth.trajectory.preset = preset;
  if (width != synth.camera.width) {
    synth.camera = synth.camera.Scaled(
        width, synth.camera.height * width / synth.camera.width);
  }
  StatusOr<std::unique_ptr<SyntheticSequence>> sequence =
      SyntheticSequence::Create(synth);
  ASSERT_TRUE(sequence.ok()) << sequence.status().message();
  const BundlingOptions options;
  Timer timer;
  StatusOr<BundlingResult> result =
      RunBundling(**sequence, options, {0, false});
  ASSERT_TRUE(result.ok()) << result.status().message();
  std::cout << key << ": bundling " << result->frames.size() << " frames ("
            << synth.camera.width << "x" << synth.camera.height << ") in "
            << timer.ElapsedSeconds() << " s\n";
  StatusOr<AteResult> ate = Ate(**sequence, *result);
  ASSERT_TRUE(ate.ok()) << ate.status().message();
  Check(key + " ATE RMSE (m)", ate->translation.rmse, key + ".ate_rmse_m");
  StatusOr<RpeResult> rpe = Rpe(**sequence, *result);
  ASSERT_TRUE(rpe.ok()) << rpe.status().message();
  Check(key + " RPE translation RMSE per frame (m)", rpe->translation.rmse,
        key + ".rpe_translation_rmse_m");
  Check(key + " RPE rotation RMSE per frame (deg)", rpe->rotation.rmse,
        key + ".rpe_rotation_rmse_deg");
  Check(key + " invalid frames", result->num_invalid_frames,
        key + ".max_invalid_frames");

  TsdfVolume volume{TsdfOptions()};
  FusionSummary fused;
  FrameOptions frame_options = options.front_end.frames;
  frame_options.depth_timing.offset_correction_s =
      result->depth_timing.applied_correction_s;
  ASSERT_TRUE(FuseFrames(**sequence, result->frames, frame_options, 0, false,
                         &volume, &fused)
                  .ok());
  StatusOr<TriangleMesh> mesh = ExtractMesh(volume, MarchingCubesOptions());
  ASSERT_TRUE(mesh.ok()) << mesh.status().message();
  for (Vector3f& v : mesh->vertices) {
    v = ate->gt_from_est_views.Apply(v.cast<double>()).cast<float>();
  }
  StatusOr<MeshEvalResult> accuracy =
      EvaluateMesh(*mesh, (*sequence)->GtMesh(), MeshEvalOptions());
  ASSERT_TRUE(accuracy.ok()) << accuracy.status().message();
  Check(key + " mesh mean distance to GT (m)", accuracy->accuracy.mean,
        key + ".mesh_mean_distance_m");
  std::cout << key << ": total " << timer.ElapsedSeconds() << " s\n";
}

TEST(ReconstructRegression, SyntheticLoopWithKinectNoise) {
  CheckSynthetic("synthetic_loop", TrajectoryPreset::kLoop, 60, 640);
}

TEST(ReconstructRegression, SyntheticSweepWithKinectNoise) {
  CheckSynthetic("synthetic_sweep", TrajectoryPreset::kSweep, 40, 320);
}

TEST(ReconstructRegression, SyntheticFastWithKinectNoise) {
  CheckSynthetic("synthetic_fast", TrajectoryPreset::kFast, 40, 320);
}

TEST(ReconstructRegression, TumFr1Xyz300) {
  const std::string path = testing::SharedDataPath("tum_fr1_xyz_300");
  if (path.empty()) GTEST_SKIP() << "tum_fr1_xyz_300 not in shared data";
  StatusOr<std::unique_ptr<SequenceReader>> reader = OpenSequence(path);
  ASSERT_TRUE(reader.ok()) << reader.status().message();
  Timer timer;
  StatusOr<BundlingResult> result =
      RunBundling(**reader, BundlingOptions(), {0, false});
  ASSERT_TRUE(result.ok()) << result.status().message();
  std::cout << "bundling " << result->frames.size() << " frames in "
            << timer.ElapsedSeconds() << " s\n";
  StatusOr<AteResult> ate = Ate(**reader, *result);
  ASSERT_TRUE(ate.ok()) << ate.status().message();
  Check("tum_fr1_xyz_300 ATE RMSE (m)", ate->translation.rmse,
        "tum_fr1_xyz_300.ate_rmse_m");
  StatusOr<RpeResult> rpe = Rpe(**reader, *result);
  ASSERT_TRUE(rpe.ok()) << rpe.status().message();
  Check("tum_fr1_xyz_300 RPE translation RMSE per frame (m)",
        rpe->translation.rmse, "tum_fr1_xyz_300.rpe_translation_rmse_m");
  Check("tum_fr1_xyz_300 RPE rotation RMSE per frame (deg)", rpe->rotation.rmse,
        "tum_fr1_xyz_300.rpe_rotation_rmse_deg");
  Check("tum_fr1_xyz_300 invalid frames", result->num_invalid_frames,
        "tum_fr1_xyz_300.max_invalid_frames");

  // The same bundling from three shards (through the shard format) is
  // bit-identical: one TUM bundling serves both checks.
  const int num_chunks = static_cast<int>(result->chunks.size());
  ASSERT_GE(num_chunks, 3);
  const StatusOr<BundlingResult> sharded =
      testing::BundleFromShards(**reader, BundlingOptions(),
                                {{0, num_chunks / 3},
                                 {num_chunks / 3, 2 * num_chunks / 3},
                                 {2 * num_chunks / 3, num_chunks}});
  ASSERT_TRUE(sharded.ok()) << sharded.status().message();
  testing::ExpectSameBundling(*result, *sharded);
  std::cout << "tum_fr1_xyz_300: three shards equal the one-process run ("
            << timer.ElapsedSeconds() << " s in all)\n";
}

}  // namespace
}  // namespace bundle
