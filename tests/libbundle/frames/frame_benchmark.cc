// Per-stage cost of frame preprocessing on a 640x480 TUM fr1/xyz frame
// (../shared/data/tum_fr1_xyz_300): undistortion, depth gate + bilateral
// filter, erosion, the optional pyramids, the dense cache, and the whole
// PreprocessFrame; SIFT (first octave, descriptor budget) and the whole
// per-frame front end with and without reading. One thread (the bundler runs
// one frame per thread).
//   build/benchmarks/frame_benchmark
#include <benchmark/benchmark.h>
#include <glog/logging.h>
#include <opencv2/core/utility.hpp>
#include <opencv2/imgproc.hpp>

#include "libbundle/features/feature_extractor.h"
#include "libbundle/features/feature_matcher.h"
#include "libbundle/frames/frame.h"
#include "libbundle/io/sequence.h"
#include "tests/testing/testing.h"

namespace bundle {
namespace {

struct Input {
  RgbdFrame rgbd;
  CameraIntrinsics camera;
  FrameImages images;  // preprocessed with the defaults
};

const Input* TumInput() {
  static const Input* input = []() -> const Input* {
    const std::string path = testing::SharedDataPath("tum_fr1_xyz_300");
    if (path.empty()) return nullptr;
    StatusOr<std::unique_ptr<SequenceReader>> opened = OpenSequence(path);
    CHECK(opened.ok()) << opened.status().ToString();
    auto* in = new Input;
    in->rgbd = (*opened)->ReadFrame(0).value();
    in->camera = (*opened)->info().camera;
    FrameOptions options;
    options.num_threads = 1;
    in->images =
        PreprocessFrame(in->rgbd.color, in->rgbd.depth, in->camera, options)
            .value();
    return in;
  }();
  return input;
}

#define BUNDLE_REQUIRE_TUM()                                 \
  const Input* in = TumInput();                              \
  if (in == nullptr) {                                       \
    return state.SkipWithError("tum_fr1_xyz_300 not found"); \
  }                                                          \
  cv::setNumThreads(1)

void BM_Undistort(benchmark::State& state) {
  BUNDLE_REQUIRE_TUM();
  cv::Mat map_x, map_y;
  in->camera.UndistortionMaps(&map_x, &map_y);
  cv::Mat color, depth;
  for (auto _ : state) {
    cv::remap(in->rgbd.color, color, map_x, map_y, cv::INTER_LINEAR,
              cv::BORDER_REPLICATE);
    cv::remap(in->rgbd.depth, depth, map_x, map_y, cv::INTER_NEAREST,
              cv::BORDER_CONSTANT, cv::Scalar::all(0));
    benchmark::DoNotOptimize(depth.data);
  }
}

void BM_UndistortionMaps(benchmark::State& state) {
  BUNDLE_REQUIRE_TUM();
  cv::Mat map_x, map_y;
  for (auto _ : state) {
    in->camera.UndistortionMaps(&map_x, &map_y);
    benchmark::DoNotOptimize(map_x.data);
  }
}

void BM_BilateralFilterDepth(benchmark::State& state) {
  BUNDLE_REQUIRE_TUM();
  const DepthFilterOptions o;
  const cv::Mat gated = GateDepth(in->rgbd.depth, o.min_depth, o.max_depth);
  for (auto _ : state) {
    cv::Mat out =
        BilateralFilterDepth(gated, o.bilateral_sigma_space,
                             o.bilateral_sigma_depth, o.bilateral_radius, 1);
    benchmark::DoNotOptimize(out.data);
  }
}

void BM_ErodeDepthDiscontinuities(benchmark::State& state) {
  BUNDLE_REQUIRE_TUM();
  const DepthFilterOptions o;
  for (auto _ : state) {
    cv::Mat out = ErodeDepthDiscontinuities(in->images.depth, o.erosion_radius,
                                            o.erosion_depth_threshold,
                                            o.erosion_max_fraction, 1);
    benchmark::DoNotOptimize(out.data);
  }
}

void BM_Pyramids(benchmark::State& state) {
  BUNDLE_REQUIRE_TUM();
  for (auto _ : state) {
    std::vector<cv::Mat> a = BuildPyramid(in->images.gray, 3, false);
    std::vector<cv::Mat> b = BuildPyramid(in->images.depth, 3, true);
    benchmark::DoNotOptimize(b.back().data);
  }
}

void BM_BuildDenseFrame(benchmark::State& state) {
  BUNDLE_REQUIRE_TUM();
  const DenseCacheOptions options;
  for (auto _ : state) {
    DenseFrame dense = BuildDenseFrame(in->images, options);
    benchmark::DoNotOptimize(dense.depth.data());
  }
}

// Argument: FrameOptions::pyramid_levels.
void BM_PreprocessFrame(benchmark::State& state) {
  BUNDLE_REQUIRE_TUM();
  FrameOptions options;
  options.num_threads = 1;
  options.pyramid_levels = static_cast<int>(state.range(0));
  for (auto _ : state) {
    StatusOr<FrameImages> images =
        PreprocessFrame(in->rgbd.color, in->rgbd.depth, in->camera, options);
    benchmark::DoNotOptimize(images->depth.data);
  }
}

// SIFT of ExtractFeatures on the preprocessed frame. Arguments:
// features.sift_first_octave, features.sift_oversample x 10 (0 = describe
// every detection), features.sift_contrast_threshold x 1000. Counters: keys
// kept, and the keys' quality as matches
// to frame 10 (ratio test, no cap) whose points agree within 2 cm under the
// ground-truth relative pose.
void BM_ExtractSift(benchmark::State& state) {
  BUNDLE_REQUIRE_TUM();
  FeatureOptions options;
  options.sift_first_octave = static_cast<int>(state.range(0));
  options.sift_oversample = state.range(1) / 10.0;
  options.sift_contrast_threshold = state.range(2) / 1000.0;
  std::vector<Keypoint> keypoints;
  cv::Mat descriptors;
  for (auto _ : state) {
    CHECK(ExtractFeatures(in->images, options, &keypoints, &descriptors).ok());
    benchmark::DoNotOptimize(descriptors.data);
  }
  state.counters["keys"] = static_cast<double>(keypoints.size());
  // Frame 10 the same way.
  StatusOr<std::unique_ptr<SequenceReader>> opened =
      OpenSequence(testing::SharedDataPath("tum_fr1_xyz_300"));
  CHECK(opened.ok());
  const RgbdFrame other = (*opened)->ReadFrame(10).value();
  FrameOptions frame_options;
  frame_options.num_threads = 1;
  const Frame a =
      MakeFrame(in->rgbd, in->camera, frame_options, options).value();
  const Frame b = MakeFrame(other, in->camera, frame_options, options).value();
  MatchingOptions matching;
  matching.max_num_matches = 100000;
  std::vector<FeatureMatch> matches;
  CHECK(MatchFrames(a, b, matching, &matches).ok());
  const Pose3d a_from_b = in->rgbd.info.world_from_cam_gt->Inverse() *
                          *other.info.world_from_cam_gt;
  int good = 0;
  for (const FeatureMatch& m : matches) {
    const Vector3d p_a = a.keypoints[m.index_i].point_in_cam;
    const Vector3d p_b = b.keypoints[m.index_j].point_in_cam;
    if ((a_from_b * p_b - p_a).norm() < 0.02) ++good;
  }
  state.counters["matches"] = static_cast<double>(matches.size());
  state.counters["gt_inliers"] = good;
}

// The frame stage's work on one frame: MakeFrame (preprocessing, features,
// dense cache), and the same with reading (PNG decoding) first. Argument:
// features.sift_first_octave.
void BM_MakeFrame(benchmark::State& state) {
  BUNDLE_REQUIRE_TUM();
  FrameOptions frame_options;
  frame_options.num_threads = 1;
  FeatureOptions options;
  options.sift_first_octave = static_cast<int>(state.range(0));
  for (auto _ : state) {
    StatusOr<Frame> frame =
        MakeFrame(in->rgbd, in->camera, frame_options, options);
    benchmark::DoNotOptimize(frame->descriptors.data);
  }
}

void BM_ReadAndMakeFrame(benchmark::State& state) {
  BUNDLE_REQUIRE_TUM();
  StatusOr<std::unique_ptr<SequenceReader>> opened =
      OpenSequence(testing::SharedDataPath("tum_fr1_xyz_300"));
  CHECK(opened.ok());
  FrameOptions frame_options;
  frame_options.num_threads = 1;
  FeatureOptions options;
  options.sift_first_octave = static_cast<int>(state.range(0));
  int i = 0;
  for (auto _ : state) {
    const RgbdFrame rgbd = (*opened)->ReadFrame(i++ % 30).value();
    StatusOr<Frame> frame = MakeFrame(rgbd, in->camera, frame_options, options);
    benchmark::DoNotOptimize(frame->descriptors.data);
  }
}

BENCHMARK(BM_ExtractSift)
    ->ArgsProduct({{-1, 0}, {0, 20}, {40}})
    ->Args({0, 20, 20})
    ->Args({0, 20, 10})
    ->Unit(benchmark::kMillisecond);
BENCHMARK(BM_MakeFrame)->Arg(-1)->Arg(0)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_ReadAndMakeFrame)->Arg(-1)->Arg(0)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_UndistortionMaps)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Undistort)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_BilateralFilterDepth)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_ErodeDepthDiscontinuities)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Pyramids)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_BuildDenseFrame)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_PreprocessFrame)->Arg(1)->Arg(3)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace bundle
