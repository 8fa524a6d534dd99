// Time per frame of the whole frame-to-model tracking step (filter, ray
// cast, ICP, integrate) at 640x480 and 320x240, 1 and 2 threads. The ICP
// alone is tests/libbundle/registration/icp_benchmark.cc.
#include <benchmark/benchmark.h>

#include "libbundle/tracking/tracker.h"
#include "tests/testing/heightfield_scene.h"

namespace bundle {
namespace {

void BM_TrackFrameToModel(benchmark::State& state) {
  const int width = static_cast<int>(state.range(0));
  const CameraIntrinsics camera = testing::TestCamera(width, width * 3 / 4);
  const testing::BenchmarkPair im = testing::RenderBenchmarkPair(camera);
  TrackerOptions options;
  options.mode = TrackingMode::kFrameToModel;
  const int threads = static_cast<int>(state.range(1));
  options.icp.num_threads = threads;
  options.tsdf.num_threads = threads;
  options.raycast.num_threads = threads;
  Tracker tracker(options, camera);
  tracker.Track(im.depth[0], im.color[0]).value();
  int k = 1;
  for (auto _ : state) {
    benchmark::DoNotOptimize(tracker.Track(im.depth[k], im.color[k]));
    k = 1 - k;
  }
}
BENCHMARK(BM_TrackFrameToModel)
    ->ArgsProduct({{320, 640}, {1, 2}})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

}  // namespace
}  // namespace bundle
