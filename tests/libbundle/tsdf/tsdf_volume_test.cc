#include "libbundle/tsdf/tsdf_volume.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <iostream>
#include <limits>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "tests/libbundle/tsdf/analytic_scene.h"

namespace bundle {
namespace {

using testing::AnalyticScene;
using testing::FuseScene;
using testing::TestCamera;
using testing::TestPoses;

std::string ValidateMessage(const TsdfOptions& options) {
  std::string error;
  EXPECT_FALSE(options.Validate(&error));
  return error;
}

TEST(TsdfOptions, DefaultsAreValid) {
  TsdfOptions options;
  std::string error;
  EXPECT_TRUE(options.Validate(&error)) << error;
  options.voxel_size = 0.004;
  EXPECT_TRUE(options.Validate(&error)) << error;
}

TEST(TsdfOptions, ValidateNamesKeyAndRule) {
  TsdfOptions options;
  options.voxel_size = -1;
  EXPECT_EQ(ValidateMessage(options), "tsdf.voxel_size = -1; must be > 0");

  options = TsdfOptions();
  options.truncation = 0.005;
  EXPECT_EQ(ValidateMessage(options),
            "tsdf.truncation = 0.005; must be >= tsdf.voxel_size (0.01)");

  options = TsdfOptions();
  options.truncation_per_metre = -0.1;
  EXPECT_EQ(ValidateMessage(options),
            "tsdf.truncation_per_metre = -0.1; must be >= 0");

  options = TsdfOptions();
  options.max_depth = 0.05;
  EXPECT_EQ(ValidateMessage(options),
            "tsdf.max_depth = 0.05; must be > tsdf.min_depth (0.1)");

  options = TsdfOptions();
  options.min_depth = 0.0;
  EXPECT_EQ(ValidateMessage(options),
            "tsdf.min_depth = 0; must be > 0 with tsdf.weighting = "
            "inverse_square_depth");
  options.weighting = TsdfWeighting::kConstant;
  std::string error;
  EXPECT_TRUE(options.Validate(&error)) << error;

  options = TsdfOptions();
  options.max_weight = 0.0;
  EXPECT_EQ(ValidateMessage(options), "tsdf.max_weight = 0; must be > 0");
}

TEST(TsdfOptions, WeightingNamesAndValues) {
  for (TsdfWeighting w :
       {TsdfWeighting::kConstant, TsdfWeighting::kInverseSquareDepth,
        TsdfWeighting::kBundleFusion}) {
    TsdfWeighting parsed = TsdfWeighting::kConstant;
    ASSERT_TRUE(TsdfWeightingFromString(TsdfWeightingToString(w), &parsed));
    EXPECT_EQ(parsed, w);
  }
  TsdfWeighting parsed;
  EXPECT_FALSE(TsdfWeightingFromString("quadratic", &parsed));

  TsdfOptions options;
  options.weighting = TsdfWeighting::kInverseSquareDepth;
  EXPECT_DOUBLE_EQ(options.WeightAt(2.0), 0.25);
  EXPECT_DOUBLE_EQ(options.WeightAt(1.0), 1.0);
  options.weighting = TsdfWeighting::kConstant;
  EXPECT_DOUBLE_EQ(options.WeightAt(2.5), 1.0);
  options.weighting = TsdfWeighting::kBundleFusion;
  EXPECT_DOUBLE_EQ(options.WeightAt(options.min_depth), 1.5);
  EXPECT_DOUBLE_EQ(options.WeightAt(options.max_depth), 1.0);
  EXPECT_DOUBLE_EQ(options.TruncationAt(2.0), 0.06 + 0.04);
}

TEST(TsdfVolume, RejectsBadImages) {
  TsdfVolume volume{TsdfOptions()};
  const CameraIntrinsics camera = TestCamera();
  const cv::Mat depth(camera.height, camera.width, CV_32FC1, 1.0f);
  const cv::Mat color(camera.height, camera.width, CV_8UC3, cv::Scalar::all(0));

  Status status = volume.Integrate(
      cv::Mat(camera.height, camera.width, CV_16UC1, cv::Scalar(1000)), color,
      camera, Pose3d());
  EXPECT_EQ(status.code(), StatusCode::kInvalidArgument);
  EXPECT_NE(status.message().find("CV_32FC1"), std::string::npos);

  status = volume.Integrate(cv::Mat(100, 100, CV_32FC1, 1.0f), cv::Mat(),
                            camera, Pose3d());
  EXPECT_EQ(status.code(), StatusCode::kInvalidArgument);
  EXPECT_NE(status.message().find("depth is 100x100 but the camera is 320x240"),
            std::string::npos)
      << status.message();

  status = volume.Integrate(depth, cv::Mat(10, 10, CV_8UC3), camera, Pose3d());
  EXPECT_EQ(status.code(), StatusCode::kInvalidArgument);
  EXPECT_NE(status.message().find("colour must be CV_8UC3"), std::string::npos);

  EXPECT_EQ(volume.num_blocks(), 0);
  EXPECT_TRUE(volume.Integrate(depth, color, camera, Pose3d()).ok());
  EXPECT_GT(volume.num_blocks(), 0);
}

TEST(TsdfVolume, IgnoresInvalidAndOutOfRangeDepth) {
  TsdfVolume volume{TsdfOptions()};
  const CameraIntrinsics camera = TestCamera();
  cv::Mat depth(camera.height, camera.width, CV_32FC1, 0.0f);
  for (int v = 0; v < camera.height; ++v) {
    for (int u = 0; u < camera.width; ++u) {
      const int k = (u + v) % 4;
      depth.at<float>(v, u) = k == 0   ? std::numeric_limits<float>::quiet_NaN()
                              : k == 1 ? -1.0f
                              : k == 2 ? 0.05f  // below min_depth
                                       : 3.5f;  // beyond max_depth
    }
  }
  TsdfIntegrationSummary summary;
  ASSERT_TRUE(
      volume.Integrate(depth, cv::Mat(), camera, Pose3d(), &summary).ok());
  EXPECT_EQ(summary.num_band_blocks, 0);
  EXPECT_EQ(volume.num_blocks(), 0);
}

TEST(TsdfVolume, VoxelsNearSurfaceHoldSignedDistance) {
  const AnalyticScene scene;
  const CameraIntrinsics camera = TestCamera();
  TsdfVolume volume{TsdfOptions()};
  FuseScene(scene, TestPoses(scene), camera, &volume);
  // Along the optical axis of the central view, the sphere's front is at
  // z = 1.2: the sdf there is (1.2 - z) within the truncation band.
  for (double z = 1.15; z <= 1.25; z += 0.01) {
    double sdf = 0.0;
    ASSERT_TRUE(volume.InterpolateSdf(Vector3d(0.0, 0.0, z), 0.5, &sdf)) << z;
    EXPECT_NEAR(sdf, 1.2 - z, 0.003) << z;
  }
  // Far in front of the sphere nothing is allocated.
  EXPECT_EQ(volume.FindVoxel(Vector3i(0, 0, 50)), nullptr);
  const TsdfStats stats = volume.Stats();
  EXPECT_EQ(stats.num_integrated_frames, 9);
  EXPECT_EQ(stats.num_voxels, stats.num_blocks * 512);
  EXPECT_GT(stats.num_observed_voxels, stats.num_voxels / 10);
  EXPECT_GE(stats.bytes,
            stats.num_blocks * static_cast<int64_t>(sizeof(TsdfBlock)));
  EXPECT_LT(stats.bytes, stats.num_blocks *
                             static_cast<int64_t>(sizeof(TsdfBlock)) * 11 / 10);
}

std::vector<TsdfBlock> Snapshot(const TsdfVolume& volume) {
  std::vector<TsdfBlock> blocks;
  for (int64_t i = 0; i < volume.num_blocks(); ++i) {
    blocks.push_back(volume.block(i));
  }
  return blocks;
}

TEST(TsdfVolume, DeintegrateRestoresPreviousState) {
  const AnalyticScene scene;
  const CameraIntrinsics camera = TestCamera();
  const std::vector<Pose3d> poses = TestPoses(scene);
  TsdfVolume volume{TsdfOptions()};
  FuseScene(scene, {poses[0], poses[1], poses[3]}, camera, &volume);
  const std::vector<TsdfBlock> before = Snapshot(volume);
  // Band blocks in which no voxel was updated (the band is conservative).
  int64_t empty_before = 0;
  for (const TsdfBlock& block : before) {
    empty_before += std::all_of(
        block.voxels.begin(), block.voxels.end(),
        [](const TsdfVoxel& voxel) { return voxel.weight == 0.0f; });
  }

  // A frame from a pose that also sees new parts of the wall.
  const Pose3d pose =
      testing::LookAt(Vector3d(0.5, -0.3, 0.2), Vector3d(0.3, 0.0, 1.6));
  cv::Mat depth, color;
  scene.Render(camera, pose, 3.0, &depth, &color);
  TsdfIntegrationSummary summary;
  ASSERT_TRUE(volume.Integrate(depth, color, camera, pose, &summary).ok());
  EXPECT_GT(summary.num_allocated_blocks, 0);
  EXPECT_GT(summary.num_updated_voxels, 0);
  EXPECT_EQ(volume.num_blocks(),
            static_cast<int64_t>(before.size()) + summary.num_allocated_blocks);
  ASSERT_TRUE(volume.Deintegrate(depth, color, camera, pose).ok());

  int64_t changed = 0;
  double max_sdf_error = 0.0;
  double max_color_error = 0.0;
  for (size_t b = 0; b < before.size(); ++b) {
    const TsdfBlock& now = volume.block(static_cast<int64_t>(b));
    ASSERT_EQ(now.index, before[b].index);
    for (int i = 0; i < kTsdfVoxelsPerBlock; ++i) {
      const TsdfVoxel& a = before[b].voxels[i];
      const TsdfVoxel& c = now.voxels[i];
      if (a.weight != c.weight || a.sdf != c.sdf) ++changed;
      EXPECT_NEAR(c.weight, a.weight, 1e-5f * (1.0f + a.weight));
      max_sdf_error = std::max<double>(max_sdf_error, std::abs(c.sdf - a.sdf));
      max_color_error = std::max<double>(
          max_color_error, (c.color - a.color).cwiseAbs().maxCoeff());
    }
  }
  EXPECT_GT(changed, 0);  // float rounding, not a copy
  EXPECT_LT(max_sdf_error, 1e-6);
  EXPECT_LT(max_color_error, 1e-3);
  // The blocks the frame allocated are empty again and can be freed.
  for (int64_t b = static_cast<int64_t>(before.size()); b < volume.num_blocks();
       ++b) {
    for (const TsdfVoxel& voxel : volume.block(b).voxels) {
      ASSERT_EQ(voxel.weight, 0.0f);
    }
  }
  EXPECT_EQ(volume.FreeEmptyBlocks(),
            summary.num_allocated_blocks + empty_before);
  EXPECT_EQ(volume.num_blocks(),
            static_cast<int64_t>(before.size()) - empty_before);
  EXPECT_EQ(volume.Stats().num_integrated_frames, 3);
}

TEST(TsdfVolume, DeintegratingEveryFrameEmptiesTheVolume) {
  const AnalyticScene scene;
  const CameraIntrinsics camera = TestCamera();
  const std::vector<Pose3d> poses = TestPoses(scene);
  TsdfVolume volume{TsdfOptions()};
  FuseScene(scene, {poses[0], poses[2]}, camera, &volume);
  for (const Pose3d& pose : {poses[0], poses[2]}) {
    cv::Mat depth, color;
    scene.Render(camera, pose, 3.0, &depth, &color);
    ASSERT_TRUE(volume.Deintegrate(depth, color, camera, pose).ok());
  }
  EXPECT_EQ(volume.Stats().num_observed_voxels, 0);
  EXPECT_GT(volume.FreeEmptyBlocks(), 0);
  EXPECT_EQ(volume.num_blocks(), 0);
}

TEST(TsdfVolume, MemoryFollowsTheSurfaceNotTheBoundingBox) {
  const CameraIntrinsics camera = TestCamera();
  TsdfOptions options;
  options.max_depth = 6.0;
  const Pose3d pose;  // looking along +z

  // A frontal wall at 1 m: blocks ~ visible area x band depth.
  AnalyticScene wall;
  wall.sphere_radius = 0.0;
  wall.wall_z = 1.0;
  TsdfVolume volume{options};
  FuseScene(wall, {pose}, camera, &volume);
  const double extent = options.voxel_size * kTsdfBlockSize;
  const double area = (camera.width / camera.fx) * (camera.height / camera.fy);
  const double layers = 2.0 * options.TruncationAt(1.0) / extent + 1.0;
  const double expected = area / (extent * extent) * layers;
  EXPECT_GT(volume.num_blocks(), 0.5 * expected);
  EXPECT_LT(volume.num_blocks(), 1.5 * expected);

  // Pixels without depth (beyond max_depth) allocate nothing.
  AnalyticScene far_wall = wall;
  far_wall.wall_z = 7.0;
  TsdfVolume empty{options};
  FuseScene(far_wall, {pose}, camera, &empty);
  EXPECT_EQ(empty.num_blocks(), 0);

  // A small sphere 4 m behind a wall at 0.8 m stretches the bounding box of
  // the observed space more than 20-fold (depth 0.15 m -> 3.4 m); memory
  // grows only by the sphere's band. Wall and sphere come from two frames.
  AnalyticScene near_wall = wall;
  near_wall.wall_z = 0.8;
  AnalyticScene small_sphere = wall;
  small_sphere.wall_z = 1e9;  // no wall
  small_sphere.extra_center = Vector3d(0.0, 0.0, 4.0);
  small_sphere.extra_radius = 0.05;
  TsdfVolume wall_only{options};
  FuseScene(near_wall, {pose}, camera, &wall_only);
  TsdfVolume sphere_only{options};
  FuseScene(small_sphere, {pose}, camera, &sphere_only);
  EXPECT_GT(sphere_only.num_blocks(), 0);
  EXPECT_LT(sphere_only.num_blocks(), 60);
  TsdfVolume both{options};
  FuseScene(near_wall, {pose}, camera, &both);
  FuseScene(small_sphere, {pose}, camera, &both);
  EXPECT_EQ(both.num_blocks(),
            wall_only.num_blocks() + sphere_only.num_blocks());
  EXPECT_EQ(both.Stats().bytes - wall_only.Stats().bytes <
                sphere_only.num_blocks() * 2 *
                    static_cast<int64_t>(sizeof(TsdfBlock)),
            true);
}

TEST(TsdfVolume, IntegrationIsIdenticalForOneAndTwoThreads) {
  const AnalyticScene scene;
  const CameraIntrinsics camera = TestCamera();
  const std::vector<Pose3d> poses = TestPoses(scene);
  TsdfOptions options;
  options.num_threads = 1;
  TsdfVolume one{options};
  options.num_threads = 2;
  TsdfVolume two{options};
  FuseScene(scene, poses, camera, &one);
  FuseScene(scene, poses, camera, &two);
  ASSERT_EQ(one.num_blocks(), two.num_blocks());
  for (int64_t b = 0; b < one.num_blocks(); ++b) {
    ASSERT_EQ(one.block(b).index, two.block(b).index);
    ASSERT_EQ(
        std::memcmp(one.block(b).voxels.data(), two.block(b).voxels.data(),
                    sizeof(TsdfVoxel) * kTsdfVoxelsPerBlock),
        0);
  }
}

// The update of tsdf_volume.h, voxel by voxel, as plainly as it is
// described (the volume's loop is restructured to vectorise but must give
// the same bits): every voxel of every allocated block is projected into the
// depth camera (and the colour camera, when given) and updated.
void ReferenceUpdate(const cv::Mat& depth, const cv::Mat& color,
                     const CameraIntrinsics& camera,
                     const Pose3d& world_from_cam,
                     const Pose3d* world_from_color_cam, bool deintegrate,
                     TsdfVolume* volume) {
  const TsdfOptions& options = volume->options();
  const Pose3d cam_from_world = world_from_cam.Inverse();
  const Pose3d color_from_world = world_from_color_cam != nullptr
                                      ? world_from_color_cam->Inverse()
                                      : cam_from_world;
  const double s = options.voxel_size;
  auto to_float = [](const Vector3d& v) -> Vector3f { return v.cast<float>(); };
  for (int64_t b = 0; b < volume->num_blocks(); ++b) {
    TsdfBlock* block = volume->AllocateBlock(volume->block(b).index);
    const Vector3d origin = (kTsdfBlockSize * block->index).cast<double>();
    const Matrix3d r = cam_from_world.RotationMatrix();
    const Matrix3d rc = color_from_world.RotationMatrix();
    const Vector3f corner =
        to_float(r * (s * origin) + cam_from_world.translation());
    const Vector3f color_corner =
        to_float(rc * (s * origin) + color_from_world.translation());
    for (int z = 0; z < kTsdfBlockSize; ++z) {
      for (int y = 0; y < kTsdfBlockSize; ++y) {
        for (int x = 0; x < kTsdfBlockSize; ++x) {
          const Vector3f row = corner +
                               static_cast<float>(y) * to_float(s * r.col(1)) +
                               static_cast<float>(z) * to_float(s * r.col(2));
          const Vector3f p =
              row + static_cast<float>(x) * to_float(s * r.col(0));
          if (!(p.z() > 0.0f)) continue;
          const float fx = static_cast<float>(camera.fx);
          const float fy = static_cast<float>(camera.fy);
          const float cx = static_cast<float>(camera.cx);
          const float cy = static_cast<float>(camera.cy);
          const float max_u = static_cast<float>(camera.width) - 0.5f;
          const float max_v = static_cast<float>(camera.height) - 0.5f;
          const float pu = fx * p.x() * (1.0f / p.z()) + cx;
          const float pv = fy * p.y() * (1.0f / p.z()) + cy;
          if (!(pu > -0.5f && pv > -0.5f && pu < max_u && pv < max_v)) continue;
          const int u = static_cast<int>(pu + 0.5f);
          const int v = static_cast<int>(pv + 0.5f);
          const float d = depth.at<float>(v, u);
          if (!(std::isfinite(d) && d > 0.0f && d >= options.min_depth &&
                d <= options.max_depth)) {
            continue;
          }
          const float mu = static_cast<float>(options.truncation) +
                           static_cast<float>(options.truncation_per_metre) * d;
          const float sdf = d - p.z();
          if (sdf < -mu) continue;
          const float tsdf = std::min(sdf, mu);
          const float w = static_cast<float>(options.WeightAt(d));
          TsdfVoxel& voxel = block->voxels[TsdfBlock::LinearIndex(x, y, z)];
          Vector3f rgb = voxel.color;
          if (!color.empty()) {
            int color_v = v;
            int color_u = u;
            if (world_from_color_cam != nullptr) {
              const Vector3f crow =
                  color_corner +
                  static_cast<float>(y) * to_float(s * rc.col(1)) +
                  static_cast<float>(z) * to_float(s * rc.col(2));
              const Vector3f q =
                  crow + static_cast<float>(x) * to_float(s * rc.col(0));
              if (q.z() > 0.0f) {
                const float qu = fx * q.x() * (1.0f / q.z()) + cx;
                const float qv = fy * q.y() * (1.0f / q.z()) + cy;
                if (qu > -0.5f && qv > -0.5f && qu < max_u && qv < max_v) {
                  color_v = static_cast<int>(qv + 0.5f);
                  color_u = static_cast<int>(qu + 0.5f);
                }
              }
            }
            const cv::Vec3b& bgr = color.at<cv::Vec3b>(color_v, color_u);
            rgb = Vector3f(bgr[2], bgr[1], bgr[0]);
          }
          const float old_weight = voxel.weight;
          if (!deintegrate) {
            const float new_weight = old_weight + w;
            voxel.sdf = (old_weight * voxel.sdf + w * tsdf) / new_weight;
            voxel.color = (old_weight * voxel.color + w * rgb) / new_weight;
            voxel.weight =
                std::min(new_weight, static_cast<float>(options.max_weight));
          } else {
            const float new_weight = old_weight - w;
            if (new_weight <= 1e-6f * w) {
              voxel = TsdfVoxel();
            } else {
              voxel.sdf = (old_weight * voxel.sdf - w * tsdf) / new_weight;
              voxel.color = (old_weight * voxel.color - w * rgb) / new_weight;
              voxel.weight = new_weight;
            }
          }
        }
      }
    }
  }
}

void ExpectSameVoxels(const TsdfVolume& a, const TsdfVolume& b,
                      const std::string& what) {
  ASSERT_EQ(a.num_blocks(), b.num_blocks()) << what;
  for (int64_t i = 0; i < a.num_blocks(); ++i) {
    ASSERT_EQ(a.block(i).index, b.block(i).index) << what;
    ASSERT_EQ(std::memcmp(a.block(i).voxels.data(), b.block(i).voxels.data(),
                          sizeof(TsdfVoxel) * kTsdfVoxelsPerBlock),
              0)
        << what << ": block " << i;
  }
}

// The vectorised update gives the bits of the per-voxel description, for
// integration onto observed voxels, two poses and de-integration. A frame
// integrated into an empty volume, and again, has every block in its band.
TEST(TsdfVolume, UpdateMatchesThePerVoxelDescription) {
  const AnalyticScene scene;
  const CameraIntrinsics camera = TestCamera();
  const Pose3d pose = TestPoses(scene)[1];
  const Pose3d color_pose =
      pose * Pose3d(Eigen::Quaterniond(Eigen::AngleAxisd(
                        1.0 * M_PI / 180.0, Vector3d(0.0, 1.0, 0.0))),
                    Vector3d(0.004, 0.0, 0.0));
  cv::Mat depth, unused;
  scene.Render(camera, pose, 3.0, &depth, &unused);
  // A textured colour image, so a wrong pixel shows.
  cv::Mat color(depth.size(), CV_8UC3);
  cv::RNG rng(7);
  rng.fill(color, cv::RNG::UNIFORM, 0, 256);
  for (const bool two_poses : {false, true}) {
    for (const bool with_color : {true, false}) {
      const cv::Mat c = with_color ? color : cv::Mat();
      const Pose3d* cp = two_poses ? &color_pose : nullptr;
      TsdfVolume fast{TsdfOptions()};
      TsdfVolume reference{TsdfOptions()};
      const std::string what =
          std::string(two_poses ? "two poses" : "one pose") +
          (with_color ? ", colour" : ", no colour");
      for (int k = 0; k < 2; ++k) {
        ASSERT_TRUE((two_poses ? fast.Integrate(depth, c, camera, pose, *cp)
                               : fast.Integrate(depth, c, camera, pose))
                        .ok());
        for (int64_t b = reference.num_blocks(); b < fast.num_blocks(); ++b) {
          reference.AllocateBlock(fast.block(b).index);
        }
        ReferenceUpdate(depth, c, camera, pose, cp, /*deintegrate=*/false,
                        &reference);
        ExpectSameVoxels(fast, reference, what + ", integrated");
      }
      ASSERT_TRUE((two_poses ? fast.Deintegrate(depth, c, camera, pose, *cp)
                             : fast.Deintegrate(depth, c, camera, pose))
                      .ok());
      ReferenceUpdate(depth, c, camera, pose, cp, /*deintegrate=*/true,
                      &reference);
      ExpectSameVoxels(fast, reference, what + ", de-integrated");
    }
  }
}

// Fraction of the observed voxels within half a voxel of the surface whose
// colour is not the colour of the nearest surface (sphere or wall).
double WrongColorFraction(const AnalyticScene& scene,
                          const TsdfVolume& volume) {
  int64_t num_near = 0;
  int64_t num_wrong = 0;
  for (int64_t b = 0; b < volume.num_blocks(); ++b) {
    const TsdfBlock& block = volume.block(b);
    for (int z = 0; z < kTsdfBlockSize; ++z) {
      for (int y = 0; y < kTsdfBlockSize; ++y) {
        for (int x = 0; x < kTsdfBlockSize; ++x) {
          const TsdfVoxel& voxel =
              block.voxels[TsdfBlock::LinearIndex(x, y, z)];
          const Vector3d point =
              volume.voxel_size() *
              (kTsdfBlockSize * block.index + Vector3i(x, y, z)).cast<double>();
          if (voxel.weight == 0.0f ||
              scene.DistanceToSurface(point) > 0.5 * volume.voxel_size()) {
            continue;
          }
          const bool on_sphere = std::abs((point - scene.sphere_center).norm() -
                                          scene.sphere_radius) <
                                 std::abs(point.z() - scene.wall_z);
          const Vector3f truth =
              (on_sphere ? scene.sphere_rgb : scene.wall_rgb).cast<float>();
          ++num_near;
          if ((voxel.color - truth).cwiseAbs().maxCoeff() > 1.0f) ++num_wrong;
        }
      }
    }
  }
  return num_near > 0 ? static_cast<double>(num_wrong) / num_near : 1.0;
}

// Frames prepared together and fused in one IntegrateFrames call give the
// bits (and block order) of integrating them one by one, for 1 and 2
// threads, with and without a separate colour pose, and so does
// de-integrating them.
TEST(TsdfVolume, BatchOfFramesMatchesFramesOneByOne) {
  const AnalyticScene scene;
  const CameraIntrinsics camera = TestCamera();
  const std::vector<Pose3d> poses = TestPoses(scene);
  const Pose3d color_offset(
      Eigen::Quaterniond(Eigen::AngleAxisd(0.01, Vector3d::UnitY())),
      Vector3d(0.003, 0.0, 0.0));
  std::vector<cv::Mat> depths(poses.size());
  std::vector<cv::Mat> colors(poses.size());
  TsdfOptions options;
  for (size_t i = 0; i < poses.size(); ++i) {
    scene.Render(camera, poses[i], options.max_depth, &depths[i], &colors[i]);
  }
  for (int threads : {1, 2}) {
    options.num_threads = threads;
    TsdfVolume one_by_one{options};
    TsdfVolume batched{options};
    std::vector<TsdfFrame> frames(poses.size());
    std::vector<const TsdfFrame*> batch;
    std::vector<Pose3d> color_poses(poses.size());
    for (size_t i = 0; i < poses.size(); ++i) {
      // Every other frame has its colour taken at another pose.
      color_poses[i] = i % 2 == 1 ? poses[i] * color_offset : poses[i];
      ASSERT_TRUE(
          one_by_one
              .Integrate(depths[i], colors[i], camera, poses[i], color_poses[i])
              .ok());
      ASSERT_TRUE(batched
                      .Prepare(depths[i], colors[i], camera, poses[i],
                               &color_poses[i], /*deintegrate=*/false,
                               &frames[i])
                      .ok());
      batch.push_back(&frames[i]);
    }
    std::vector<TsdfIntegrationSummary> summaries;
    size_t fused = 0;
    ASSERT_TRUE(batched.IntegrateFrames(batch, &summaries, &fused).ok());
    EXPECT_EQ(fused, poses.size());
    ASSERT_EQ(summaries.size(), poses.size());
    EXPECT_GT(summaries[0].num_allocated_blocks, 0);
    EXPECT_GT(summaries.back().num_updated_voxels, 0);
    ExpectSameVoxels(one_by_one, batched, "threads " + std::to_string(threads));
    EXPECT_EQ(batched.Stats().num_integrated_frames,
              static_cast<int64_t>(poses.size()));

    for (size_t i = 0; i < poses.size(); ++i) {
      ASSERT_TRUE(one_by_one
                      .Deintegrate(depths[i], colors[i], camera, poses[i],
                                   color_poses[i])
                      .ok());
      ASSERT_TRUE(batched
                      .Prepare(depths[i], colors[i], camera, poses[i],
                               &color_poses[i], /*deintegrate=*/true,
                               &frames[i])
                      .ok());
    }
    ASSERT_TRUE(batched.IntegrateFrames(batch).ok());
    ExpectSameVoxels(one_by_one, batched,
                     "de-integrated, threads " + std::to_string(threads));
    EXPECT_EQ(batched.Stats().num_integrated_frames, 0);
  }
}

// A batch that passes the memory budget at frame k fuses the frames before
// it, leaves the rest out and says how many it fused.
TEST(TsdfVolume, BatchStopsAtTheFramePastTheMemoryBudget) {
  const AnalyticScene scene;
  const CameraIntrinsics camera = TestCamera();
  const std::vector<Pose3d> poses = TestPoses(scene);
  ASSERT_GE(poses.size(), 3u);
  TsdfOptions options;
  // Room for the first frame's blocks only.
  TsdfVolume probe{options};
  cv::Mat depth;
  cv::Mat color;
  scene.Render(camera, poses[0], options.max_depth, &depth, &color);
  TsdfIntegrationSummary first;
  ASSERT_TRUE(probe.Integrate(depth, color, camera, poses[0], &first).ok());
  options.max_memory_mb = (first.num_allocated_blocks + 1) *
                          static_cast<double>(TsdfBytesPerBlock()) /
                          (1024.0 * 1024.0);
  TsdfVolume volume{options};
  std::vector<cv::Mat> depths(poses.size());
  std::vector<cv::Mat> colors(poses.size());
  std::vector<TsdfFrame> frames(poses.size());
  std::vector<const TsdfFrame*> batch;
  for (size_t i = 0; i < poses.size(); ++i) {
    scene.Render(camera, poses[i], options.max_depth, &depths[i], &colors[i]);
    ASSERT_TRUE(volume
                    .Prepare(depths[i], colors[i], camera, poses[i], nullptr,
                             /*deintegrate=*/false, &frames[i])
                    .ok());
    batch.push_back(&frames[i]);
  }
  size_t fused = 0;
  const Status status = volume.IntegrateFrames(batch, nullptr, &fused);
  EXPECT_EQ(status.code(), StatusCode::kInternal) << status.ToString();
  EXPECT_NE(status.message().find("tsdf.max_memory_mb"), std::string::npos)
      << status.message();
  ASSERT_GE(fused, 1u);
  ASSERT_LT(fused, poses.size());
  EXPECT_EQ(volume.Stats().num_integrated_frames, static_cast<int64_t>(fused));
  // The fused prefix equals integrating just those frames.
  TsdfVolume prefix{options};
  for (size_t i = 0; i < fused; ++i) {
    ASSERT_TRUE(prefix.Integrate(depths[i], colors[i], camera, poses[i]).ok());
  }
  ExpectSameVoxels(prefix, volume, "prefix");
}

// Depth and colour taken from different poses (depth/colour time offset):
// the two-pose Integrate looks the colour up in the colour camera.
TEST(TsdfVolume, ColourComesFromTheColourCamera) {
  const AnalyticScene scene;
  const CameraIntrinsics camera = TestCamera();
  const std::vector<Pose3d> poses = TestPoses(scene);
  // The colour camera turned 2 degrees about its centre from the depth
  // camera (about 9 pixels at the image centre): both see the same surfaces,
  // so looking each voxel up in the colour camera is exact up to rounding.
  const Pose3d depth_from_color(
      Eigen::Quaterniond(Eigen::AngleAxisd(
          2.0 * M_PI / 180.0, Vector3d(0.3, 1.0, 0.0).normalized())),
      Vector3d::Zero());
  TsdfVolume single{TsdfOptions()};
  TsdfVolume two_poses{TsdfOptions()};
  TsdfVolume same_pose{TsdfOptions()};
  TsdfVolume reference{TsdfOptions()};
  for (const Pose3d& world_from_depth_cam : poses) {
    const Pose3d world_from_color_cam = world_from_depth_cam * depth_from_color;
    cv::Mat depth, color, unused_depth, depth_time_color;
    scene.Render(camera, world_from_depth_cam, 3.0, &depth, &depth_time_color);
    scene.Render(camera, world_from_color_cam, 3.0, &unused_depth, &color);
    ASSERT_TRUE(
        single.Integrate(depth, color, camera, world_from_depth_cam).ok());
    ASSERT_TRUE(two_poses
                    .Integrate(depth, color, camera, world_from_depth_cam,
                               world_from_color_cam)
                    .ok());
    ASSERT_TRUE(same_pose
                    .Integrate(depth, depth_time_color, camera,
                               world_from_depth_cam, world_from_depth_cam)
                    .ok());
    ASSERT_TRUE(
        reference
            .Integrate(depth, depth_time_color, camera, world_from_depth_cam)
            .ok());
  }
  // The geometry is the depth's either way.
  ASSERT_EQ(single.num_blocks(), two_poses.num_blocks());
  for (int64_t b = 0; b < single.num_blocks(); ++b) {
    for (int i = 0; i < kTsdfVoxelsPerBlock; ++i) {
      ASSERT_EQ(single.block(b).voxels[i].sdf,
                two_poses.block(b).voxels[i].sdf);
      ASSERT_EQ(single.block(b).voxels[i].weight,
                two_poses.block(b).voxels[i].weight);
    }
  }
  const double wrong_single = WrongColorFraction(scene, single);
  const double wrong_two_poses = WrongColorFraction(scene, two_poses);
  const double wrong_reference = WrongColorFraction(scene, reference);
  std::cout << "voxels near the surface with a wrong colour: colour image at "
               "the depth pose "
            << 100.0 * wrong_single << " %, at its own pose "
            << 100.0 * wrong_two_poses << " %, both images at one pose "
            << 100.0 * wrong_reference << " %\n";
  EXPECT_GT(wrong_single, 0.01);
  EXPECT_LT(wrong_two_poses, 0.5 * wrong_single);
  EXPECT_LT(wrong_two_poses, wrong_reference + 0.01);
  // Equal poses: bit for bit the one-pose call.
  ASSERT_EQ(same_pose.num_blocks(), reference.num_blocks());
  for (int64_t b = 0; b < reference.num_blocks(); ++b) {
    ASSERT_EQ(std::memcmp(same_pose.block(b).voxels.data(),
                          reference.block(b).voxels.data(),
                          sizeof(TsdfVoxel) * kTsdfVoxelsPerBlock),
              0);
  }
  // De-integration with the same two poses removes the frame again.
  const Pose3d world_from_color_cam = poses[0] * depth_from_color;
  cv::Mat depth, color, unused_depth, unused_color;
  scene.Render(camera, poses[0], 3.0, &depth, &unused_color);
  scene.Render(camera, world_from_color_cam, 3.0, &unused_depth, &color);
  ASSERT_TRUE(
      two_poses
          .Deintegrate(depth, color, camera, poses[0], world_from_color_cam)
          .ok());
  EXPECT_EQ(two_poses.Stats().num_integrated_frames,
            static_cast<int64_t>(poses.size()) - 1);
}

}  // namespace
}  // namespace bundle
