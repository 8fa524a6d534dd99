#include "libbundle/bundling/chunk_shard.h"

#include <cstdlib>
#include <fstream>
#include <memory>
#include <string>

#include <gtest/gtest.h>

#include "libbundle/bundling/bundler.h"
#include "tests/testing/bundling.h"

namespace bundle {
namespace {

bool Contains(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

// The shard of every chunk of a small synthetic sweep (2 chunks).
ChunkShard MakeShard() {
  const std::unique_ptr<SyntheticSequence> sequence =
      testing::SmallSyntheticSequence(21);
  StatusOr<std::vector<ChunkResult>> chunks = RunChunkStages(
      *sequence, testing::SmallBundlingOptions(), 21, 0, 2, {0, false});
  EXPECT_TRUE(chunks.ok()) << chunks.status().message();
  ChunkShard shard;
  shard.fingerprint = "test sequence; config crc32 01234567";
  shard.total_chunks = 2;
  shard.chunks = std::move(*chunks);
  return shard;
}

class ChunkShardTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    shard_ = new ChunkShard(MakeShard());
    bytes_ = new std::string(SerializeChunkShard(*shard_));
  }
  static void TearDownTestSuite() {
    delete shard_;
    delete bytes_;
  }
  static ChunkShard* shard_;
  static std::string* bytes_;
};
ChunkShard* ChunkShardTest::shard_ = nullptr;
std::string* ChunkShardTest::bytes_ = nullptr;

TEST_F(ChunkShardTest, RoundTripsBitForBit) {
  StatusOr<ChunkShard> read = DeserializeChunkShard(*bytes_, "mem");
  ASSERT_TRUE(read.ok()) << read.status().message();
  EXPECT_EQ(SerializeChunkShard(*read), *bytes_);
  EXPECT_EQ(read->fingerprint, shard_->fingerprint);
  ASSERT_EQ(read->chunks.size(), 2u);
  const ChunkResult& a = shard_->chunks[1];
  const ChunkResult& b = read->chunks[1];
  EXPECT_EQ(b.summary.solution, a.summary.solution);
  EXPECT_EQ(b.summary.solves.size(), a.summary.solves.size());
  EXPECT_EQ(b.first_owned, 1);
  EXPECT_EQ(b.dense.size(), 10u);
  EXPECT_EQ(b.dense[3].depth, a.dense[3].depth);
  EXPECT_EQ(b.keyframe.keypoints.size(), a.keyframe.keypoints.size());
  EXPECT_EQ(
      cv::norm(b.keyframe.descriptors, a.keyframe.descriptors, cv::NORM_INF),
      0.0);
  for (int k = 0; k < a.num_frames; ++k) {
    ASSERT_EQ(b.anchor_from_cam[k].has_value(),
              a.anchor_from_cam[k].has_value());
    if (!a.anchor_from_cam[k]) continue;
    EXPECT_EQ(b.anchor_from_cam[k]->translation(),
              a.anchor_from_cam[k]->translation());
    EXPECT_EQ(b.anchor_from_cam[k]->rotation().coeffs(),
              a.anchor_from_cam[k]->rotation().coeffs());
  }
}

TEST_F(ChunkShardTest, TruncatedFilesAreErrorsNamingTheOffset) {
  const size_t size = bytes_->size();
  for (size_t cut = 0; cut < size; cut += 1 + size / 300) {
    const StatusOr<ChunkShard> read =
        DeserializeChunkShard(bytes_->substr(0, cut), "cut.bin");
    ASSERT_FALSE(read.ok()) << cut;
    ASSERT_TRUE(Contains(read.status().message(), "cut.bin"))
        << read.status().message();
  }
  EXPECT_TRUE(Contains(DeserializeChunkShard(bytes_->substr(0, size - 2), "x")
                           .status()
                           .message(),
                       "truncated"));
}

TEST_F(ChunkShardTest, CorruptForeignAndNewerFilesAreErrors) {
  std::string corrupt = *bytes_;
  corrupt[corrupt.size() / 2] ^= 0x40;
  EXPECT_TRUE(Contains(DeserializeChunkShard(corrupt, "c").status().message(),
                       "checksum mismatch"));
  std::string foreign = *bytes_;
  foreign[0] = 'X';
  EXPECT_TRUE(Contains(DeserializeChunkShard(foreign, "f").status().message(),
                       "not a bundlekit shard file"));
  std::string newer = *bytes_;
  newer[8] = static_cast<char>(kChunkShardVersion + 1);
  EXPECT_TRUE(Contains(DeserializeChunkShard(newer, "n").status().message(),
                       "is newer than the version this build reads"));
}

TEST_F(ChunkShardTest, InconsistentContentWithAValidChecksumIsAnError) {
  ChunkShard bad = *shard_;
  bad.chunks[0].sparse[0].frame_j = 99;  // a frame outside the chunk
  const StatusOr<ChunkShard> read =
      DeserializeChunkShard(SerializeChunkShard(bad), "bad.bin");
  ASSERT_FALSE(read.ok());
  EXPECT_TRUE(Contains(read.status().message(), "outside the placed frames"))
      << read.status().message();
  ChunkShard renumbered = *shard_;
  renumbered.first_chunk = 1;  // chunk 0 of the file would be chunk 1
  EXPECT_FALSE(
      DeserializeChunkShard(SerializeChunkShard(renumbered), "r").ok());
}

// The smallest shard with every field in use: two 2x1-pixel frames, one
// keypoint, one correspondence, one solve (tests/fuzz/corpus/chunk_shard
// holds its payload).
ChunkShard MinimalShard() {
  ChunkResult c;
  c.summary.index = 0;
  c.summary.solution = "optimised";
  c.summary.correspondences.rejected_at["kabsch"] = 1;
  c.summary.solves.emplace_back();
  c.summary.solves[0].per_iteration.emplace_back();
  c.first_frame = 0;
  c.num_frames = 2;
  c.anchor = 0;
  c.anchor_from_cam = {Pose3d::Identity(), Pose3d::Identity()};
  SparseCorrespondence s;
  s.frame_i = 0;
  s.frame_j = 1;
  c.sparse.push_back(s);
  DenseFrame dense;
  dense.width = 2;
  dense.height = 1;
  dense.depth = {1.0f, 0.0f};
  dense.intensity = {0.5f, 0.25f};
  c.keyframe.id = 0;
  c.keyframe.keypoints.emplace_back();
  c.keyframe.descriptors = cv::Mat(1, 4, CV_8U, cv::Scalar(7));
  c.keyframe.dense = dense;
  c.reasons = {"", "why"};
  c.frame_reasons = {"", ""};
  c.num_keypoints = {1, 0};
  c.dense = {dense, dense};
  ChunkShard shard;
  shard.fingerprint = "f";
  shard.total_chunks = 1;
  shard.chunks.push_back(c);
  return shard;
}

TEST(ChunkShard, MinimalShardRoundTrips) {
  const std::string bytes = SerializeChunkShard(MinimalShard());
  StatusOr<ChunkShard> read = DeserializeChunkShard(bytes, "minimal");
  ASSERT_TRUE(read.ok()) << read.status().message();
  EXPECT_EQ(SerializeChunkShard(*read), bytes);
  EXPECT_EQ(read->chunks[0].reasons[1], "why");
  EXPECT_EQ(read->chunks[0].keyframe.descriptors.at<uint8_t>(0, 3), 7);
  // The fuzzer's seed: the payload between the 24-byte header and "END.".
  if (const char* seed = std::getenv("BUNDLE_WRITE_SHARD_SEED")) {
    std::ofstream(seed, std::ios::binary)
        << bytes.substr(24, bytes.size() - 28);
  }
}

}  // namespace
}  // namespace bundle
