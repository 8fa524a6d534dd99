// One benchmark per bundling stage on the small synthetic fixture (31-frame
// noisy sweep at 320x240, three chunks): the frame stage per frame, the
// chunk stage per chunk, the global stage, propagation and the refinement,
// each from the previous stages' outputs computed once; and the fusion stage
// on TUM fr1/xyz frames. 1 thread unless the benchmark's argument says
// otherwise.
#include <memory>

#include <benchmark/benchmark.h>

#include "libbundle/bundling/bundler.h"
#include "libbundle/bundling/frame_stage.h"
#include "libbundle/bundling/global_stage.h"
#include "libbundle/bundling/propagation.h"
#include "libbundle/bundling/reconstruction.h"
#include "libbundle/bundling/refinement_stage.h"
#include "libbundle/io/sequence.h"
#include "tests/testing/bundling.h"
#include "tests/testing/testing.h"

namespace bundle {
namespace {

struct Fixture {
  std::unique_ptr<SyntheticSequence> sequence =
      testing::SmallSyntheticSequence(31, /*noise=*/true);
  BundlingOptions options = [] {
    BundlingOptions o = testing::SmallBundlingOptions();
    o.num_threads = 1;
    return o;
  }();
  std::vector<ChunkResult> chunks;
  std::vector<Frame> keyframes;
  GlobalResult global;

  Fixture() {
    chunks = *RunChunkStages(*sequence, options, 31, 0, 3, {0, false});
    std::vector<ChunkResult> moved = chunks;
    keyframes = TakeKeyframes(&moved);
    global = *GlobalStage(options, 1).Run(moved, keyframes);
  }
};

const Fixture& Shared() {
  static const Fixture* fixture = new Fixture();
  return *fixture;
}

void BM_FrameStage(benchmark::State& state) {
  const Fixture& f = Shared();
  const FrameStage stage(*f.sequence, f.options);
  int index = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(stage.Run(index));
    index = (index + 1) % 31;
  }
  state.SetLabel("per 320x240 frame");
}
BENCHMARK(BM_FrameStage)->Unit(benchmark::kMillisecond);

void BM_ChunkStage(benchmark::State& state) {
  const Fixture& f = Shared();
  const std::vector<StageFrame> frames =
      FrameStage(*f.sequence, f.options).RunRange(10, 11, 2);
  const ChunkStage stage(f.options, static_cast<int>(state.range(0)));
  for (auto _ : state) {
    state.PauseTiming();
    std::vector<StageFrame> copy = frames;
    state.ResumeTiming();
    benchmark::DoNotOptimize(stage.Run(1, 10, &copy));
  }
  state.SetLabel("per 11-frame chunk");
}
BENCHMARK(BM_ChunkStage)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond);

void BM_GlobalStage(benchmark::State& state) {
  const Fixture& f = Shared();
  for (auto _ : state) {
    benchmark::DoNotOptimize(
        GlobalStage(f.options, 1).Run(f.chunks, f.keyframes));
  }
  state.SetLabel("3 keyframes");
}
BENCHMARK(BM_GlobalStage)->Unit(benchmark::kMillisecond);

void BM_Propagation(benchmark::State& state) {
  const Fixture& f = Shared();
  for (auto _ : state) {
    std::vector<FrameResult> frames(31);
    benchmark::DoNotOptimize(PropagatePoses(f.chunks, f.global, &frames));
  }
}
BENCHMARK(BM_Propagation)->Unit(benchmark::kMicrosecond);

void BM_Refinement(benchmark::State& state) {
  const Fixture& f = Shared();
  std::vector<FrameResult> frames(31);
  const std::vector<std::optional<Pose3d>> propagated =
      PropagatePoses(f.chunks, f.global, &frames);
  std::vector<DenseFrame> dense(31);
  for (const ChunkResult& c : f.chunks) {
    for (size_t q = 0; q < c.dense.size(); ++q) {
      dense[c.first_frame + c.first_owned + q] = c.dense[q];
    }
  }
  for (auto _ : state) {
    state.PauseTiming();
    std::vector<DenseFrame> caches = dense;
    std::vector<std::optional<Pose3d>> poses = propagated;
    state.ResumeTiming();
    benchmark::DoNotOptimize(
        RefinementStage(f.options, 1).Run(f.chunks, f.global, &caches, &poses));
  }
  state.SetLabel("31 frames");
}
BENCHMARK(BM_Refinement)->Unit(benchmark::kMillisecond);

// The fusion stage (FuseFrames, as `reconstruct` runs it) on the first 64
// frames of ../shared/data/tum_fr1_xyz_300 at their ground-truth poses: read
// (PNG decoding), preprocess, prepare and integrate at 1 cm voxels.
// Argument: threads. per_frame is the wall time per frame.
void BM_FuseFramesTum(benchmark::State& state) {
  const std::string path = testing::SharedDataPath("tum_fr1_xyz_300");
  if (path.empty()) return state.SkipWithError("tum_fr1_xyz_300 not found");
  const std::unique_ptr<SequenceReader> reader =
      std::move(OpenSequence(path).value());
  constexpr int kFrames = 64;
  std::vector<FrameResult> frames(kFrames);
  for (int i = 0; i < kFrames; ++i) {
    frames[i].index = i;
    frames[i].valid = true;
    frames[i].world_from_cam =
        reader->Frame(i).world_from_cam_gt.value_or(Pose3d());
  }
  const int threads = static_cast<int>(state.range(0));
  TsdfOptions tsdf;
  tsdf.num_threads = threads;
  for (auto _ : state) {
    TsdfVolume volume{tsdf};
    FusionSummary summary;
    CHECK(FuseFrames(*reader, frames, FrameOptions(), threads,
                     /*show_progress=*/false, &volume, &summary)
              .ok());
    CHECK_EQ(summary.num_integrated, kFrames);
  }
  state.counters["per_frame"] = benchmark::Counter(
      kFrames, benchmark::Counter::kIsIterationInvariantRate |
                   benchmark::Counter::kInvert);
}
BENCHMARK(BM_FuseFramesTum)
    ->Arg(1)
    ->Arg(2)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

}  // namespace
}  // namespace bundle
