// bundlekit reconstruct --chunks / --from-shards and bundlekit plan: a run
// from shards writes the same trajectory.txt and mesh.ply bytes as the
// one-process run; missing, duplicated and foreign shards are exit 2 with
// the shard named and nothing written.
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "libbundle/util/file_util.h"
#include "tests/testing/testing.h"

namespace bundle {
namespace {

using testing::RunBundlekit;

std::string Read(const std::string& path) {
  StatusOr<std::string> text = ReadFileToString(path);
  EXPECT_TRUE(text.ok()) << path;
  return text.ok() ? *text : "";
}

bool Exists(const std::string& path) { return ReadFileToString(path).ok(); }

class ReconstructShardsTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new testing::ScopedTempDir();
    testing::WriteTextFile(dir_->File("qvga.yaml"),
                           "width: 320\nheight: 240\nfx: 262.5\nfy: 262.5\n"
                           "cx: 159.75\ncy: 119.75\n");
    // 31 frames at 320x240: chunks 0:10, 10:20, 20:30, 30:31 overlap by 1.
    const testing::CommandResult synth = RunBundlekit(
        "synth --out " + dir_->File("seq") + " --frames 31 --camera " +
        dir_->File("qvga.yaml") + " --no-mesh --quiet");
    ASSERT_EQ(synth.exit_code, 0) << synth.output;
    const testing::CommandResult one =
        RunBundlekit("reconstruct " + Seq() + " --out " + dir_->File("one") +
                     " --quiet --threads 2");
    ASSERT_EQ(one.exit_code, 0) << one.output;
  }
  static void TearDownTestSuite() { delete dir_; }

  // The sequence and its camera (a synthetic folder has no calibration file).
  static std::string Seq() {
    return dir_->File("seq") + " --camera " + dir_->File("qvga.yaml");
  }
  static testing::ScopedTempDir* dir_;
};
testing::ScopedTempDir* ReconstructShardsTest::dir_ = nullptr;

TEST_F(ReconstructShardsTest, PlanPrintsTheShardRanges) {
  const testing::CommandResult plan =
      RunBundlekit("plan " + Seq() + " --shards 3", testing::Stderr::kDropped);
  EXPECT_EQ(plan.exit_code, 0) << plan.output;
  EXPECT_EQ(plan.output, "0:1\n1:2\n2:3\n");
  const testing::CommandResult per = RunBundlekit(
      "plan " + Seq() + " --chunks-per-shard 2", testing::Stderr::kDropped);
  EXPECT_EQ(per.output, "0:2\n2:3\n");
  EXPECT_EQ(RunBundlekit("plan " + Seq()).exit_code, 2);  // neither option
}

TEST_F(ReconstructShardsTest, ThreeShardsGiveTheOneProcessOutputBytes) {
  std::string shards;
  for (const std::string range : {"0:1", "1:2", "2:3"}) {
    const std::string out = dir_->File("shard" + range.substr(0, 1));
    const testing::CommandResult shard =
        RunBundlekit("reconstruct " + Seq() + " --chunks " + range + " --out " +
                     out + " --quiet --threads 1");
    ASSERT_EQ(shard.exit_code, 0) << shard.output;
    EXPECT_TRUE(Exists(out + "/chunks.bin"));
    EXPECT_NE(Read(out + "/shard.json").find("\"total_chunks\": 3"),
              std::string::npos);
    EXPECT_FALSE(Exists(out + "/trajectory.txt"));
    shards += " " + out;
  }
  const testing::CommandResult merged =
      RunBundlekit("reconstruct " + Seq() + " --from-shards" + shards +
                   " --out " + dir_->File("merged") + " --quiet --threads 2");
  ASSERT_EQ(merged.exit_code, 0) << merged.output;
  EXPECT_EQ(Read(dir_->File("merged/trajectory.txt")),
            Read(dir_->File("one/trajectory.txt")));
  EXPECT_EQ(Read(dir_->File("merged/mesh.ply")),
            Read(dir_->File("one/mesh.ply")));
}

TEST_F(ReconstructShardsTest, BadShardSetsAreExit2AndWriteNothing) {
  const std::string all = dir_->File("all");
  ASSERT_EQ(RunBundlekit("reconstruct " + Seq() + " --chunks 0:3 --out " + all +
                         " --quiet --threads 2")
                .exit_code,
            0);
  const std::string part = dir_->File("part");
  ASSERT_EQ(RunBundlekit("reconstruct " + Seq() + " --chunks 1:2 --out " +
                         part + " --quiet --threads 2")
                .exit_code,
            0);
  struct Case {
    std::string arguments;
    std::string message;
  };
  const std::vector<Case> cases = {
      {"--from-shards " + part, "2 of 3 chunks are in no shard: 0 2"},
      {"--from-shards " + all + " " + part, "chunk 1 is in both"},
      {"--from-shards " + all + " --set local.max_residual=0.06",
       "made from another sequence or config"},
      {"--from-shards " + all + " --frames 30",
       "made from another sequence or config"},
      {"--from-shards " + dir_->File("qvga.yaml"),
       "not a bundlekit shard file"},
      {"--chunks 2:9", "the sequence has 3 chunks"},
      {"--chunks 1", "is not A:B"},
      {"--chunks 0:1 --from-shards " + all, "exclude each other"},
  };
  for (const Case& c : cases) {
    const std::string out = dir_->File("bad");
    const testing::CommandResult r = RunBundlekit(
        "reconstruct " + Seq() + " " + c.arguments + " --out " + out);
    EXPECT_EQ(r.exit_code, 2) << c.arguments << "\n" << r.output;
    EXPECT_NE(r.output.find(c.message), std::string::npos)
        << c.arguments << "\n"
        << r.output;
    EXPECT_FALSE(Exists(out + "/trajectory.txt")) << c.arguments;
  }
}

}  // namespace
}  // namespace bundle
