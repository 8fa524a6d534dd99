// Per-stage cost of frame preprocessing on a 640x480 TUM fr1/xyz frame
// (../shared/data/tum_fr1_xyz_300): undistortion, depth gate + bilateral
// filter, erosion, the optional pyramids, the dense cache, and the whole
// PreprocessFrame. One thread (the bundler runs one frame per thread).
//   build/benchmarks/frame_benchmark
#include <benchmark/benchmark.h>
#include <glog/logging.h>
#include <opencv2/core/utility.hpp>
#include <opencv2/imgproc.hpp>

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

BENCHMARK(BM_UndistortionMaps)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Undistort)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_BilateralFilterDepth)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_ErodeDepthDiscontinuities)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Pyramids)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_BuildDenseFrame)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_PreprocessFrame)->Arg(1)->Arg(3)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace bundle
