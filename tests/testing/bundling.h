// Helpers for the tests of the bundler and the reconstruction (library
// bundle_testing_bundling): a reader that edits the frames of another, and
// the ATE of a bundling result against the reader's ground truth.
#ifndef TESTS_TESTING_BUNDLING_H_
#define TESTS_TESTING_BUNDLING_H_

#include <functional>
#include <memory>
#include <utility>
#include <vector>

#include "libbundle/bundling/bundler.h"
#include "libbundle/bundling/chunk_stage.h"
#include "libbundle/eval/trajectory_eval.h"
#include "libbundle/io/sequence.h"
#include "libbundle/synth/synthetic_sequence.h"

namespace bundle {
namespace testing {

// A short synthetic sequence at 320x240, exact unless `noise` (Kinect v1
// model): fast enough for a unit test.
std::unique_ptr<SyntheticSequence> SmallSyntheticSequence(
    int num_frames, bool noise = false,
    TrajectoryPreset trajectory = TrajectoryPreset::kSweep);

// Bundling options for it: 512 SIFT keys, the 80x60 dense cache.
BundlingOptions SmallBundlingOptions();

// The frame and chunk stages of every chunk of `reader` run alone, each chunk
// from its own frames (nothing carried between chunks), in order.
std::vector<ChunkResult> SolveChunksAlone(const SequenceReader& reader,
                                          const BundlingOptions& options);

// RunChunkStages over each chunk range of `ranges` (together every chunk of
// the plan), each shard written to bytes and read back (chunk_shard.h), then
// BundleChunks over all of them: a sharded run in one process.
StatusOr<BundlingResult> BundleFromShards(
    const SequenceReader& reader, const BundlingOptions& options,
    const std::vector<std::pair<int, int>>& ranges);

// Test failures unless `a` and `b` have the same frames, bit for bit
// (validity, reasons, keypoint counts, poses) and the same problem sizes.
void ExpectSameBundling(const BundlingResult& a, const BundlingResult& b);

// Serves the frames of `base` (not owned), each passed through `edit` after
// reading: blank a frame's depth, paint its colour grey, fail (an edit's
// error is the read's), and so on. Frame lists, timestamps and ground truth
// stay those of `base`.
class EditedReader : public SequenceReader {
 public:
  using Edit = std::function<Status(int index, RgbdFrame* frame)>;
  EditedReader(const SequenceReader* base, Edit edit)
      : base_(base), edit_(std::move(edit)) {}
  const SequenceInfo& info() const override { return base_->info(); }
  int NumFrames() const override { return base_->NumFrames(); }
  const FrameInfo& Frame(int index) const override {
    return base_->Frame(index);
  }
  StatusOr<RgbdFrame> ReadFrame(int index) const override;

 private:
  const SequenceReader* base_;
  Edit edit_;
};

// `base` with the depth of frames first..last (inclusive) all zero.
EditedReader BlankDepth(const SequenceReader* base, int first, int last);
// `base` with the colour of frames first..last one flat grey (no keypoints;
// the depth is untouched: a textureless wall).
EditedReader BlankColor(const SequenceReader* base, int first, int last);

// `base` with frame `bad` failing to read with DataError "frame <bad>:
// unreadable" (a bad frame).
EditedReader FailingFrame(const SequenceReader* base, int bad);

// ATE position errors (metres) of the valid frames of `result` against the
// ground truth of `reader`; rmse = max = 1e9 (and a test failure) when the
// ATE cannot be computed.
ErrorStats AteErrors(const SequenceReader& reader,
                     const BundlingResult& result);
inline double AteRmse(const SequenceReader& reader,
                      const BundlingResult& result) {
  return AteErrors(reader, result).rmse;
}

}  // namespace testing
}  // namespace bundle

#endif  // TESTS_TESTING_BUNDLING_H_
