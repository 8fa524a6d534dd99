#include "tests/testing/bundling.h"

#include <gtest/gtest.h>
#include <opencv2/core.hpp>

#include "libbundle/bundling/chunk_shard.h"

namespace bundle {
namespace testing {

std::unique_ptr<SyntheticSequence> SmallSyntheticSequence(
    int num_frames, bool noise, TrajectoryPreset trajectory) {
  SyntheticSequenceOptions options;
  options.num_frames = num_frames;
  options.camera = options.camera.Scaled(320, 240);
  options.sensor = noise ? SensorOptions::Kinect() : SensorOptions::None();
  options.trajectory.preset = trajectory;
  StatusOr<std::unique_ptr<SyntheticSequence>> s =
      SyntheticSequence::Create(options);
  EXPECT_TRUE(s.ok()) << s.status().message();
  return s.ok() ? std::move(*s) : nullptr;
}

BundlingOptions SmallBundlingOptions() {
  BundlingOptions options;
  options.front_end.features.max_num_features = 512;
  options.front_end.frames.dense.width = 80;
  options.front_end.frames.dense.height = 60;
  // The depth filter at the scale of a 320x240 image: half the default
  // 5-pixel (640x480) window, about a third of its cost.
  options.front_end.frames.depth.bilateral_radius = 3;
  options.front_end.frames.depth.bilateral_sigma_space = 2.5;
  return options;
}

std::vector<ChunkResult> SolveChunksAlone(const SequenceReader& reader,
                                          const BundlingOptions& options) {
  std::vector<ChunkResult> chunks;
  const FrameStage frame_stage(reader, options);
  const ChunkStage chunk_stage(options, 2);
  for (const ChunkRange& range : PlanChunks(reader.NumFrames(), options)) {
    std::vector<StageFrame> frames =
        frame_stage.RunRange(range.first_frame, range.num_frames, 2);
    StatusOr<ChunkResult> chunk = chunk_stage.Run(
        static_cast<int>(chunks.size()), range.first_frame, &frames);
    EXPECT_TRUE(chunk.ok()) << chunk.status().message();
    if (!chunk.ok()) break;
    chunks.push_back(std::move(*chunk));
  }
  return chunks;
}

StatusOr<BundlingResult> BundleFromShards(
    const SequenceReader& reader, const BundlingOptions& options,
    const std::vector<std::pair<int, int>>& ranges) {
  const int num_frames = reader.NumFrames();
  std::vector<ChunkResult> chunks;
  for (const auto& [a, b] : ranges) {
    StatusOr<std::vector<ChunkResult>> part =
        RunChunkStages(reader, options, num_frames, a, b, {0, false});
    if (!part.ok()) return part.status();
    ChunkShard shard;
    shard.total_chunks = ranges.back().second;
    shard.first_chunk = a;
    shard.chunks = std::move(*part);
    StatusOr<ChunkShard> read =
        DeserializeChunkShard(SerializeChunkShard(shard), "shard");
    if (!read.ok()) return read.status();
    for (ChunkResult& c : read->chunks) chunks.push_back(std::move(c));
  }
  return BundleChunks(reader, options, num_frames, std::move(chunks));
}

void ExpectSameBundling(const BundlingResult& a, const BundlingResult& b) {
  ASSERT_EQ(a.frames.size(), b.frames.size());
  for (size_t f = 0; f < a.frames.size(); ++f) {
    ASSERT_EQ(a.frames[f].valid, b.frames[f].valid) << f;
    EXPECT_EQ(a.frames[f].reason, b.frames[f].reason) << f;
    EXPECT_EQ(a.frames[f].num_keypoints, b.frames[f].num_keypoints) << f;
    EXPECT_EQ(a.frames[f].world_from_cam.translation(),
              b.frames[f].world_from_cam.translation())
        << f;
    EXPECT_EQ(a.frames[f].world_from_cam.rotation().coeffs(),
              b.frames[f].world_from_cam.rotation().coeffs())
        << f;
  }
  EXPECT_EQ(a.refine.num_dense_pairs, b.refine.num_dense_pairs);
  EXPECT_EQ(a.global.num_sparse, b.global.num_sparse);
}

StatusOr<RgbdFrame> EditedReader::ReadFrame(int index) const {
  StatusOr<RgbdFrame> frame = base_->ReadFrame(index);
  if (!frame.ok()) return frame;
  BUNDLE_RETURN_IF_ERROR(edit_(index, &*frame));
  return frame;
}

EditedReader FailingFrame(const SequenceReader* base, int bad) {
  return EditedReader(base, [bad](int index, RgbdFrame*) {
    return index == bad
               ? DataError("frame " + std::to_string(index) + ": unreadable")
               : Status::Ok();
  });
}

EditedReader BlankDepth(const SequenceReader* base, int first, int last) {
  return EditedReader(base, [first, last](int index, RgbdFrame* frame) {
    if (index >= first && index <= last) frame->depth.setTo(0.0f);
    return Status::Ok();
  });
}

EditedReader BlankColor(const SequenceReader* base, int first, int last) {
  return EditedReader(base, [first, last](int index, RgbdFrame* frame) {
    if (index >= first && index <= last) {
      frame->color.setTo(cv::Scalar(128, 128, 128));
    }
    return Status::Ok();
  });
}

ErrorStats AteErrors(const SequenceReader& reader,
                     const BundlingResult& result) {
  Trajectory gt, est;
  for (const FrameResult& f : result.frames) {
    gt.push_back({f.timestamp, *reader.Frame(f.index).world_from_cam_gt, true});
    est.push_back({f.timestamp, f.world_from_cam, f.valid});
  }
  StatusOr<AteResult> ate = ComputeAte(gt, est);
  EXPECT_TRUE(ate.ok()) << ate.status().message();
  if (ate.ok()) return ate->translation;
  ErrorStats failed;
  failed.rmse = failed.max = 1e9;
  return failed;
}

}  // namespace testing
}  // namespace bundle
