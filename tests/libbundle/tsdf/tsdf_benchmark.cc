// TSDF integration and meshing times on 640x480 frames of the analytic
// sphere-and-wall scene, and integration of TUM fr1/xyz frames (alone, and
// with reading and preprocessing: fusion's cost per frame). Arguments: voxel
// size in 0.1 mm, threads.
#include <benchmark/benchmark.h>

#include "libbundle/frames/frame.h"
#include "libbundle/io/sequence.h"
#include "libbundle/tsdf/marching_cubes.h"
#include "libbundle/tsdf/raycast.h"
#include "libbundle/tsdf/tsdf_volume.h"
#include "tests/libbundle/tsdf/analytic_scene.h"
#include "tests/testing/testing.h"

namespace bundle {
namespace {

CameraIntrinsics Vga() { return CameraIntrinsics(); }  // 640x480, f = 525

struct Frames {
  std::vector<Pose3d> poses;
  std::vector<cv::Mat> depths;
  std::vector<cv::Mat> colors;
};

const Frames& SceneFrames() {
  static const Frames* frames = [] {
    auto* f = new Frames;
    const testing::AnalyticScene scene;
    f->poses = testing::TestPoses(scene);
    for (const Pose3d& pose : f->poses) {
      cv::Mat depth, color;
      scene.Render(Vga(), pose, 3.0, &depth, &color);
      f->depths.push_back(depth);
      f->colors.push_back(color);
    }
    return f;
  }();
  return *frames;
}

TsdfOptions Options(const benchmark::State& state) {
  TsdfOptions options;
  options.voxel_size = state.range(0) * 1e-4;
  options.num_threads = static_cast<int>(state.range(1));
  return options;
}

// Integration of one frame into a volume that already holds the others.
void BM_Integrate(benchmark::State& state) {
  const Frames& frames = SceneFrames();
  TsdfVolume volume{Options(state)};
  for (size_t i = 1; i < frames.poses.size(); ++i) {
    CHECK(volume
              .Integrate(frames.depths[i], frames.colors[i], Vga(),
                         frames.poses[i])
              .ok());
  }
  bool forward = true;
  TsdfIntegrationSummary summary;
  for (auto _ : state) {
    // Alternate integrate / de-integrate so the volume stays the same.
    const Status status =
        forward ? volume.Integrate(frames.depths[0], frames.colors[0], Vga(),
                                   frames.poses[0], &summary)
                : volume.Deintegrate(frames.depths[0], frames.colors[0], Vga(),
                                     frames.poses[0], &summary);
    CHECK(status.ok());
    forward = !forward;
  }
  state.counters["band_blocks"] = static_cast<double>(summary.num_band_blocks);
  state.counters["updated_voxels"] =
      static_cast<double>(summary.num_updated_voxels);
  state.counters["blocks"] = static_cast<double>(volume.num_blocks());
  state.counters["MB"] = volume.Stats().bytes / 1e6;
}
BENCHMARK(BM_Integrate)
    ->ArgsProduct({{100, 40}, {1, 2}})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

// TUM fr1/xyz frames (../shared/data/tum_fr1_xyz_300) as fusion sees them:
// read, preprocessed with the frame defaults (undistorted, filtered depth)
// and posed by the ground truth.
struct TumFrames {
  std::unique_ptr<SequenceReader> reader;
  CameraIntrinsics camera;  // pinhole camera of the preprocessed images
  FrameOptions options;
  std::vector<Pose3d> poses;        // of every frame of the reader
  std::vector<FrameImages> images;  // the first kNumTumFrames
};
constexpr int kNumTumFrames = 30;

const TumFrames* Tum() {
  static const TumFrames* tum = []() -> const TumFrames* {
    const std::string path = testing::SharedDataPath("tum_fr1_xyz_300");
    if (path.empty()) return nullptr;
    auto* t = new TumFrames;
    t->reader = std::move(OpenSequence(path).value());
    t->options.num_threads = 1;
    t->options.pyramid_levels = 1;
    for (int i = 0; i < t->reader->NumFrames(); ++i) {
      const FrameInfo& info = t->reader->Frame(i);
      t->poses.push_back(info.world_from_cam_gt.value_or(Pose3d()));
    }
    for (int i = 0; i < kNumTumFrames; ++i) {
      const RgbdFrame rgbd = t->reader->ReadFrame(i).value();
      t->images.push_back(PreprocessFrame(rgbd.color, rgbd.depth,
                                          t->reader->info().camera, t->options)
                              .value());
    }
    t->camera = t->images[0].camera;
    return t;
  }();
  return tum;
}

// Integration of one TUM frame into a volume holding 29 others (alternately
// integrated and de-integrated). Arguments: voxel size in 0.1 mm, threads.
void BM_IntegrateTum(benchmark::State& state) {
  const TumFrames* tum = Tum();
  if (tum == nullptr) return state.SkipWithError("tum_fr1_xyz_300 not found");
  TsdfVolume volume{Options(state)};
  for (int i = 1; i < kNumTumFrames; ++i) {
    CHECK(volume
              .Integrate(tum->images[i].depth, tum->images[i].color,
                         tum->camera, tum->poses[i])
              .ok());
  }
  const FrameImages& frame = tum->images[0];
  bool forward = true;
  TsdfIntegrationSummary summary;
  for (auto _ : state) {
    const Status status =
        forward ? volume.Integrate(frame.depth, frame.color, tum->camera,
                                   tum->poses[0], &summary)
                : volume.Deintegrate(frame.depth, frame.color, tum->camera,
                                     tum->poses[0], &summary);
    CHECK(status.ok());
    forward = !forward;
  }
  state.counters["band_blocks"] = static_cast<double>(summary.num_band_blocks);
  state.counters["updated_voxels"] =
      static_cast<double>(summary.num_updated_voxels);
  state.counters["blocks"] = static_cast<double>(volume.num_blocks());
}
BENCHMARK(BM_IntegrateTum)
    ->ArgsProduct({{100, 40}, {1, 2}})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

// The fusion stage's work per frame (FuseFrames): read (PNG decoding),
// preprocess and integrate the next TUM frame. Argument: threads of the
// integration (the frame is read and preprocessed on one).
void BM_FuseTumFrame(benchmark::State& state) {
  const TumFrames* tum = Tum();
  if (tum == nullptr) return state.SkipWithError("tum_fr1_xyz_300 not found");
  TsdfOptions options;
  options.num_threads = static_cast<int>(state.range(0));
  TsdfVolume volume{options};
  int i = 0;
  for (auto _ : state) {
    const RgbdFrame rgbd = tum->reader->ReadFrame(i).value();
    const FrameImages images =
        PreprocessFrame(rgbd.color, rgbd.depth, tum->reader->info().camera,
                        tum->options)
            .value();
    CHECK(
        volume
            .Integrate(images.depth, images.color, images.camera, tum->poses[i])
            .ok());
    i = (i + 1) % tum->reader->NumFrames();
  }
  state.counters["blocks"] = static_cast<double>(volume.num_blocks());
}
BENCHMARK(BM_FuseTumFrame)
    ->Arg(1)
    ->Arg(2)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

// The same with the colour looked up in a second camera (a depth image taken
// 15 ms after its colour at 0.35 m/s and 30 deg/s: 5 mm and 0.45 deg).
void BM_IntegrateTwoPoses(benchmark::State& state) {
  const Frames& frames = SceneFrames();
  TsdfVolume volume{Options(state)};
  for (size_t i = 1; i < frames.poses.size(); ++i) {
    CHECK(volume
              .Integrate(frames.depths[i], frames.colors[i], Vga(),
                         frames.poses[i])
              .ok());
  }
  const Pose3d color_from_depth(
      Eigen::Quaterniond(
          Eigen::AngleAxisd(0.45 * M_PI / 180.0, Vector3d(0.0, 1.0, 0.0))),
      Vector3d(0.005, 0.0, 0.0));
  const Pose3d world_from_color_cam = frames.poses[0];
  const Pose3d world_from_depth_cam = world_from_color_cam * color_from_depth;
  bool forward = true;
  for (auto _ : state) {
    const Status status =
        forward
            ? volume.Integrate(frames.depths[0], frames.colors[0], Vga(),
                               world_from_depth_cam, world_from_color_cam)
            : volume.Deintegrate(frames.depths[0], frames.colors[0], Vga(),
                                 world_from_depth_cam, world_from_color_cam);
    CHECK(status.ok());
    forward = !forward;
  }
}
BENCHMARK(BM_IntegrateTwoPoses)
    ->ArgsProduct({{100, 40}, {1}})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

void BM_MarchingCubes(benchmark::State& state) {
  const Frames& frames = SceneFrames();
  TsdfVolume volume{Options(state)};
  for (size_t i = 0; i < frames.poses.size(); ++i) {
    CHECK(volume
              .Integrate(frames.depths[i], frames.colors[i], Vga(),
                         frames.poses[i])
              .ok());
  }
  MarchingCubesOptions options;
  options.num_threads = static_cast<int>(state.range(1));
  size_t faces = 0;
  for (auto _ : state) {
    const StatusOr<TriangleMesh> mesh = ExtractMesh(volume, options);
    CHECK(mesh.ok());
    faces = mesh->faces.size();
  }
  state.counters["faces"] = static_cast<double>(faces);
  state.counters["blocks"] = static_cast<double>(volume.num_blocks());
}
BENCHMARK(BM_MarchingCubes)
    ->ArgsProduct({{100, 40}, {1, 2}})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

void BM_Raycast(benchmark::State& state) {
  const Frames& frames = SceneFrames();
  TsdfVolume volume{Options(state)};
  for (size_t i = 0; i < frames.poses.size(); ++i) {
    CHECK(volume
              .Integrate(frames.depths[i], frames.colors[i], Vga(),
                         frames.poses[i])
              .ok());
  }
  RaycastOptions options;
  options.num_threads = static_cast<int>(state.range(1));
  for (auto _ : state) {
    const StatusOr<RaycastImages> images =
        Raycast(volume, Vga(), frames.poses[1], options);
    CHECK(images.ok());
  }
}
BENCHMARK(BM_Raycast)
    ->ArgsProduct({{100, 40}, {1, 2}})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

}  // namespace
}  // namespace bundle
