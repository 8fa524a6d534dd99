// Time per frame of dense ICP alignment at 640x480 and 320x240, 1 and 2
// threads (3 levels, 10/5/4 iterations, point-to-plane, projective: the
// fused path). The whole tracking step is tests/libbundle/tracking/
// tracker_benchmark.cc.
#include <benchmark/benchmark.h>

#include "libbundle/registration/icp.h"
#include "tests/testing/heightfield_scene.h"

namespace bundle {
namespace {

void BM_AlignFrames(benchmark::State& state) {
  const int width = static_cast<int>(state.range(0));
  const CameraIntrinsics camera = testing::TestCamera(width, width * 3 / 4);
  const testing::BenchmarkPair im = testing::RenderBenchmarkPair(camera);
  const IcpFrame target =
      BuildIcpFrame(im.depth[0], cv::Mat(), camera, 3).value();
  const IcpFrame source =
      BuildIcpFrame(im.depth[1], cv::Mat(), camera, 3).value();
  IcpOptions options;
  options.num_threads = static_cast<int>(state.range(1));
  options.min_rotation_step = 0;  // always run all 19 iterations
  options.min_translation_step = 0;
  for (auto _ : state) {
    Pose3d pose;
    benchmark::DoNotOptimize(AlignFrames(source, target, options, &pose));
  }
  state.SetLabel("ms per frame = time");
}
BENCHMARK(BM_AlignFrames)
    ->ArgsProduct({{320, 640}, {1, 2}})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

}  // namespace
}  // namespace bundle
