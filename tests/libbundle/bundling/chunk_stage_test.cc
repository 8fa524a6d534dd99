#include "libbundle/bundling/chunk_stage.h"

#include <cmath>
#include <memory>

#include <gtest/gtest.h>

#include "tests/testing/bundling.h"

namespace bundle {
namespace {

TEST(PlanChunks, OverlapsByChunkOverlapAndEndsAtTheLastFrame) {
  BundlingOptions options;  // 11 frames, 1 shared
  EXPECT_TRUE(PlanChunks(0, options).empty());
  const std::vector<ChunkRange> one = PlanChunks(5, options);
  ASSERT_EQ(one.size(), 1u);
  EXPECT_EQ(one[0].num_frames, 5);
  const std::vector<ChunkRange> two = PlanChunks(21, options);
  ASSERT_EQ(two.size(), 2u);
  EXPECT_EQ(two[1].first_frame, 10);
  EXPECT_EQ(two[1].num_frames, 11);
  const std::vector<ChunkRange> three = PlanChunks(22, options);
  ASSERT_EQ(three.size(), 3u);
  EXPECT_EQ(three[2].first_frame, 20);
  EXPECT_EQ(three[2].num_frames, 2);
}

// Local pose error of chunk frame k against the ground truth, metres.
double LocalError(const SequenceReader& reader, const ChunkResult& chunk,
                  int k) {
  const int anchor = chunk.first_frame + chunk.anchor;
  const Pose3d gt_anchor_from_k =
      reader.Frame(anchor).world_from_cam_gt->Inverse() *
      *reader.Frame(chunk.first_frame + k).world_from_cam_gt;
  return (gt_anchor_from_k.translation() -
          chunk.anchor_from_cam[k]->translation())
      .norm();
}

TEST(ChunkStage, SolvesOneChunkOfASyntheticSweepAlone) {
  const std::unique_ptr<SyntheticSequence> sequence =
      testing::SmallSyntheticSequence(21);
  const BundlingOptions options = testing::SmallBundlingOptions();
  std::vector<StageFrame> frames =
      FrameStage(*sequence, options).RunRange(10, 11, 2);
  const StatusOr<ChunkResult> chunk =
      ChunkStage(options, 2).Run(1, 10, &frames);
  ASSERT_TRUE(chunk.ok()) << chunk.status().message();
  EXPECT_EQ(chunk->summary.index, 1);
  EXPECT_EQ(chunk->summary.first_frame, 10);
  EXPECT_EQ(chunk->summary.last_frame, 20);
  EXPECT_EQ(chunk->summary.solution, "optimised") << chunk->summary.message;
  EXPECT_EQ(chunk->summary.num_valid_frames, 11);
  EXPECT_EQ(chunk->summary.correspondences.num_pairs, 55);
  ASSERT_EQ(chunk->anchor, 0);
  EXPECT_EQ(chunk->keyframe.id, 10);
  EXPECT_EQ(chunk->summary.keyframe, 10);
  EXPECT_GT(chunk->keyframe.keypoints.size(), frames[0].frame.keypoints.size());
  EXPECT_LE(static_cast<int>(chunk->keyframe.keypoints.size()),
            options.keyframe_max_features);
  EXPECT_EQ(chunk->keyframe.descriptors.rows,
            static_cast<int>(chunk->keyframe.keypoints.size()));
  for (int k = 0; k < 11; ++k) {
    ASSERT_TRUE(chunk->anchor_from_cam[k].has_value()) << k;
    EXPECT_LT(LocalError(*sequence, *chunk, k), 0.003) << k;
    EXPECT_TRUE(chunk->reasons[k].empty()) << chunk->reasons[k];
  }
  ASSERT_FALSE(chunk->sparse.empty());
  for (const SparseCorrespondence& s : chunk->sparse) {
    ASSERT_GE(s.frame_i, 10);
    ASSERT_LT(s.frame_j, 21);
  }
}

TEST(ChunkStage, PlacesATexturelessFrameByIcpAndLeavesOutAFrameWithoutDepth) {
  const std::unique_ptr<SyntheticSequence> sequence =
      testing::SmallSyntheticSequence(11);
  const BundlingOptions options = testing::SmallBundlingOptions();
  const testing::EditedReader grey = testing::BlankColor(&*sequence, 4, 4);
  const testing::EditedReader reader = testing::BlankDepth(&grey, 7, 7);
  std::vector<StageFrame> frames =
      FrameStage(reader, options).RunRange(0, 11, 2);
  const StatusOr<ChunkResult> chunk = ChunkStage(options, 2).Run(0, 0, &frames);
  ASSERT_TRUE(chunk.ok()) << chunk.status().message();
  EXPECT_EQ(chunk->summary.num_icp_fallback, 1);
  ASSERT_TRUE(chunk->anchor_from_cam[4].has_value());
  EXPECT_LT(LocalError(*sequence, *chunk, 4), 0.01);
  EXPECT_FALSE(chunk->anchor_from_cam[7].has_value());
  EXPECT_TRUE(chunk->reasons[7].empty());  // the frame stage says why
  EXPECT_EQ(chunk->summary.num_valid_frames, 10);
}

}  // namespace
}  // namespace bundle
