// Fusion (libbundle/bundling/reconstruction.h) with the depth/colour time
// offset: each depth image is integrated at its own time,
// world_from_cam * color_from_depth from the final (colour-time) poses.
// Exact on constant-velocity motion; on the synthetic scene with depth
// rendered 15 ms late and fused at the exact colour poses, the mesh comes
// much closer to the scene than when the depth is fused at the colour pose.
#include "libbundle/bundling/reconstruction.h"

#include <iostream>
#include <memory>
#include <optional>
#include <vector>

#include <gtest/gtest.h>

#include "libbundle/eval/mesh_eval.h"
#include "libbundle/synth/synthetic_sequence.h"
#include "libbundle/tsdf/marching_cubes.h"

namespace bundle {
namespace {

SyntheticSequenceOptions LateDepthSequence(int num_frames) {
  SyntheticSequenceOptions options;
  options.num_frames = num_frames;
  options.camera = options.camera.Scaled(320, 240);
  options.sensor = SensorOptions::None();
  options.trajectory.preset = TrajectoryPreset::kFast;
  options.depth_time_offset_s = 0.015;
  options.timestamp_jitter_s = 0.002;
  return options;
}

TEST(Reconstruction, DepthPoseIsTheColourPoseMovedOverTheOffset) {
  StatusOr<std::unique_ptr<SyntheticSequence>> sequence =
      SyntheticSequence::Create(LateDepthSequence(6));
  ASSERT_TRUE(sequence.ok()) << sequence.status().message();
  const SequenceReader& reader = **sequence;
  // Constant body velocity: the depth-time pose is known exactly.
  Vector6d xi;
  xi << 0.4, -0.2, 0.6, 0.35, 0.1, -0.2;
  const Pose3d start(Eigen::Quaterniond(0.9, 0.1, -0.3, 0.2),
                     Vector3d(0.5, -1.0, 2.0));
  const double t0 = reader.Frame(0).timestamp;
  auto pose_at = [&](double t) { return start * Pose3d::Exp(xi * (t - t0)); };
  std::vector<FrameResult> frames(reader.NumFrames());
  for (int i = 0; i < reader.NumFrames(); ++i) {
    frames[i].index = i;
    frames[i].timestamp = reader.Frame(i).timestamp;
    frames[i].valid = i != 2;
    frames[i].world_from_cam = pose_at(frames[i].timestamp);
  }
  DepthTimingOptions options;
  std::vector<std::optional<Pose3d>> depth_poses =
      WorldFromDepthCam(reader, frames, options);
  ASSERT_EQ(depth_poses.size(), frames.size());
  EXPECT_FALSE(depth_poses[2].has_value());  // invalid
  for (const int i : {0, 1, 3, 4, 5}) {      // 1 and 3: across frame 2
    ASSERT_TRUE(depth_poses[i].has_value()) << i;
    const Pose3d truth = pose_at(reader.Frame(i).depth_timestamp);
    const Pose3d error = truth.Inverse() * *depth_poses[i];
    EXPECT_LT(error.translation().norm(), 1e-9) << i;
    EXPECT_LT(RotationAngle(error), 1e-9) << i;
    // The motion over the offset is not negligible (a few millimetres).
    EXPECT_GT(
        (depth_poses[i]->translation() - frames[i].world_from_cam.translation())
            .norm(),
        2e-3)
        << i;
  }
  // Nothing to compensate: the depth is fused at the colour pose.
  options.max_offset_s = 0.01;  // every offset is 15 +- 2 ms
  for (const auto& pose : WorldFromDepthCam(reader, frames, options)) {
    EXPECT_FALSE(pose.has_value());
  }
  options = DepthTimingOptions();
  options.compensate = false;
  for (const auto& pose : WorldFromDepthCam(reader, frames, options)) {
    EXPECT_FALSE(pose.has_value());
  }
  // A lone valid frame has no neighbour.
  for (FrameResult& f : frames) f.valid = f.index == 4;
  options.compensate = true;
  for (const auto& pose : WorldFromDepthCam(reader, frames, options)) {
    EXPECT_FALSE(pose.has_value());
  }
}

// Mean distance of the fused mesh's vertices to the scene, metres.
double FuseAndMeasure(const SyntheticSequence& sequence,
                      const TriangleMesh& scene,
                      const std::vector<FrameResult>& frames,
                      const FrameOptions& frame_options,
                      const TsdfOptions& tsdf_options, FusionSummary* summary) {
  TsdfVolume volume(tsdf_options);
  const Status status =
      FuseFrames(sequence, frames, frame_options, 0, false, &volume, summary);
  EXPECT_TRUE(status.ok()) << status.message();
  StatusOr<TriangleMesh> mesh = ExtractMesh(volume, MarchingCubesOptions());
  EXPECT_TRUE(mesh.ok()) << mesh.status().message();
  if (!mesh.ok()) return 1e9;
  // Only the accuracy (vertex to scene) is used: a coarse sampling of the
  // scene for the completeness keeps this fast.
  MeshEvalOptions eval_options;
  eval_options.sample_spacing = 0.1;
  StatusOr<MeshEvalResult> accuracy = EvaluateMesh(*mesh, scene, eval_options);
  EXPECT_TRUE(accuracy.ok()) << accuracy.status().message();
  return accuracy.ok() ? accuracy->accuracy.mean : 1e9;
}

TEST(Reconstruction, LateDepthFusedAtItsOwnTimeGivesASharperMesh) {
  StatusOr<std::unique_ptr<SyntheticSequence>> sequence =
      SyntheticSequence::Create(LateDepthSequence(8));
  ASSERT_TRUE(sequence.ok()) << sequence.status().message();
  // The exact colour-time poses, as a perfect bundling would give them.
  std::vector<FrameResult> frames((*sequence)->NumFrames());
  for (int i = 0; i < (*sequence)->NumFrames(); ++i) {
    frames[i].index = i;
    frames[i].timestamp = (*sequence)->Frame(i).timestamp;
    frames[i].valid = true;
    frames[i].world_from_cam = (*sequence)->WorldFromCam(i);
  }
  const TriangleMesh scene = (*sequence)->GtMesh();
  TsdfOptions tsdf;
  tsdf.voxel_size = 0.01;
  tsdf.truncation = 0.04;
  FrameOptions frame_options;
  frame_options.depth_distorted = false;

  frame_options.depth_timing.compensate = false;
  FusionSummary plain_summary;
  const double plain = FuseAndMeasure(**sequence, scene, frames, frame_options,
                                      tsdf, &plain_summary);
  EXPECT_EQ(plain_summary.num_integrated, (*sequence)->NumFrames());
  EXPECT_EQ(plain_summary.num_depth_time_compensated, 0);

  frame_options.depth_timing.compensate = true;
  FusionSummary summary;
  const double compensated =
      FuseAndMeasure(**sequence, scene, frames, frame_options, tsdf, &summary);
  EXPECT_EQ(summary.num_integrated, (*sequence)->NumFrames());
  EXPECT_EQ(summary.num_depth_time_compensated, (*sequence)->NumFrames());

  std::cout << "mesh mean distance to the scene, depth 15 ms late, exact "
               "colour poses: fused at the colour pose "
            << 1000.0 * plain << " mm, at its own time " << 1000.0 * compensated
            << " mm\n";
  EXPECT_LT(compensated, 0.6 * plain);
}

}  // namespace
}  // namespace bundle
