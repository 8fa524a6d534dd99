// ReconstructionController on a small synthetic sequence (21 frames at
// 320x240, two chunks): the stages in order with the observer between them,
// the result's poses, mesh and evaluation, report.json's keys (ToJson), a
// run from precomputed chunk results equal to the plain one, and the
// observer stopping the run.
#include "libbundle/controllers/reconstruction_controller.h"

#include <memory>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "tests/testing/bundling.h"

namespace bundle {
namespace {

constexpr int kFrames = 21;

// Records the calls; returns `stop` from OnBundled.
class RecordingObserver : public ReconstructionObserver {
 public:
  void BeforeStage(ReconstructionStage stage) override {
    calls.push_back("before " + Name(stage));
  }
  Status AfterStage(ReconstructionStage stage, const Status& status) override {
    calls.push_back("after " + Name(stage));
    return status;
  }
  Status OnBundled(const ReconstructionResult& result) override {
    calls.push_back("bundled");
    return stop;
  }
  Status OnMeshed(const ReconstructionResult& result,
                  const TsdfVolume& volume) override {
    calls.push_back("meshed");
    num_blocks = volume.num_blocks();
    return Status::Ok();
  }

  std::vector<std::string> calls;
  int64_t num_blocks = 0;
  Status stop;

 private:
  static std::string Name(ReconstructionStage stage) {
    switch (stage) {
      case ReconstructionStage::kBundling:
        return "bundling";
      case ReconstructionStage::kFusion:
        return "fusion";
      case ReconstructionStage::kMeshing:
        return "meshing";
    }
    return "?";
  }
};

ReconstructionOptions SmallOptions() {
  ReconstructionOptions options;
  options.bundling = testing::SmallBundlingOptions();
  options.show_progress = false;
  return options;
}

class ReconstructionControllerTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    sequence_ = testing::SmallSyntheticSequence(kFrames).release();
    gt_mesh_ = new TriangleMesh(sequence_->GtMesh());
    ReconstructionInput input;
    input.sequence_name = "small";
    input.config_yaml = "tsdf:\n  voxel_size: 0.01\n";
    input.gt_mesh = gt_mesh_;
    observer_ = new RecordingObserver;
    StatusOr<ReconstructionResult> result =
        ReconstructionController(SmallOptions())
            .Run(*sequence_, std::move(input), observer_);
    ASSERT_TRUE(result.ok()) << result.status().message();
    result_ = new ReconstructionResult(std::move(*result));
  }
  static void TearDownTestSuite() {
    delete result_;
    delete observer_;
    delete gt_mesh_;
    delete sequence_;
  }

  static SyntheticSequence* sequence_;
  static TriangleMesh* gt_mesh_;
  static RecordingObserver* observer_;
  static ReconstructionResult* result_;
};

SyntheticSequence* ReconstructionControllerTest::sequence_ = nullptr;
TriangleMesh* ReconstructionControllerTest::gt_mesh_ = nullptr;
RecordingObserver* ReconstructionControllerTest::observer_ = nullptr;
ReconstructionResult* ReconstructionControllerTest::result_ = nullptr;

TEST_F(ReconstructionControllerTest, RunsTheStagesInOrder) {
  const std::vector<std::string> expected = {
      "before bundling", "after bundling", "bundled", "before fusion",
      "after fusion",    "after meshing",  "meshed"};
  EXPECT_EQ(observer_->calls, expected);
  EXPECT_GT(observer_->num_blocks, 0);
}

TEST_F(ReconstructionControllerTest, ResultHasPosesMeshAndEvaluation) {
  const ReconstructionResult& r = *result_;
  EXPECT_EQ(r.sequence_name, "small");
  EXPECT_EQ(r.format, sequence_->info().format);
  ASSERT_EQ(static_cast<int>(r.bundling.frames.size()), kFrames);
  EXPECT_EQ(r.bundling.num_invalid_frames, 0);
  EXPECT_EQ(static_cast<int>(r.estimate.size()), kFrames);
  EXPECT_EQ(static_cast<int>(r.ground_truth.size()), kFrames);
  EXPECT_TRUE(r.fused);
  EXPECT_EQ(r.fusion.num_integrated, kFrames);
  EXPECT_GT(r.mesh.vertices.size(), 1000u);
  ASSERT_TRUE(r.evaluation.ate.has_value());
  EXPECT_LT(r.evaluation.ate->translation.rmse, 0.01);  // exact images
  EXPECT_TRUE(r.evaluation.rpe.has_value());
  ASSERT_TRUE(r.evaluation.mesh.has_value());
  EXPECT_LT(r.evaluation.mesh->accuracy.mean, 0.02);
  EXPECT_GE(r.total_s, r.bundling.times.total_s);
}

TEST_F(ReconstructionControllerTest, ToJsonIsTheReport) {
  const nlohmann::ordered_json report = result_->ToJson();
  std::vector<std::string> keys;
  for (const auto& [key, value] : report.items()) keys.push_back(key);
  const std::vector<std::string> expected = {
      "sequence",     "format",     "camera", "frames",  "invalid_frames",
      "depth_timing", "evaluation", "times",  "fps",     "local",
      "global",       "refine",     "chunks", "invalid", "fusion",
      "config"};
  EXPECT_EQ(keys, expected);
  EXPECT_EQ(report["sequence"], "small");
  EXPECT_EQ(report["frames"], kFrames);
  EXPECT_EQ(report["config"], result_->config_yaml);
  EXPECT_EQ(report["chunks"].size(), 2u);
  EXPECT_EQ(report["local"]["chunks"], 2);
  EXPECT_TRUE(report["evaluation"].contains("ate"));
  EXPECT_TRUE(report["evaluation"].contains("rpe_per_frame"));
  EXPECT_TRUE(report["evaluation"].contains("mesh_accuracy_m"));
  EXPECT_EQ(report["fusion"]["integrated_frames"], kFrames);
  EXPECT_EQ(report["fusion"]["vertices"], result_->mesh.vertices.size());
  EXPECT_EQ(report["times"]["total_s"], result_->total_s);
  // Each time says what it times (local_chain_solve_verify_s: everything of
  // the chunk stage after matching; it was local_solve_s).
  std::vector<std::string> time_keys;
  for (const auto& [key, value] : report["times"].items()) {
    time_keys.push_back(key);
  }
  EXPECT_EQ(time_keys,
            std::vector<std::string>(
                {"features_s", "local_matching_s", "local_chain_solve_verify_s",
                 "global_matching_s", "global_solve_s", "refine_s",
                 "bundling_s", "tsdf_s", "mesh_s", "total_s"}));
  EXPECT_TRUE(report["refine"].contains("solves"));
}

TEST_F(ReconstructionControllerTest, PrecomputedChunksGiveTheSamePoses) {
  ReconstructionOptions options = SmallOptions();
  options.fuse = false;
  const ReconstructionController controller(options);
  // Two shards of one chunk each.
  StatusOr<std::vector<ChunkResult>> first =
      controller.RunChunks(*sequence_, 0, 1);
  StatusOr<std::vector<ChunkResult>> second =
      controller.RunChunks(*sequence_, 1, 2);
  ASSERT_TRUE(first.ok()) << first.status().message();
  ASSERT_TRUE(second.ok()) << second.status().message();
  ReconstructionInput input;
  input.chunks = std::move(*first);
  input.chunks->push_back(std::move(second->front()));
  StatusOr<ReconstructionResult> result =
      controller.Run(*sequence_, std::move(input), nullptr);
  ASSERT_TRUE(result.ok()) << result.status().message();
  testing::ExpectSameBundling(result_->bundling, result->bundling);
  // Without fusion: no mesh, an empty fusion block, no mesh evaluation.
  EXPECT_FALSE(result->fused);
  EXPECT_TRUE(result->mesh.vertices.empty());
  EXPECT_FALSE(result->evaluation.mesh.has_value());
  EXPECT_TRUE(result->ToJson()["fusion"].empty());
}

TEST(ReconstructionController, TheObserverStopsTheRun) {
  const std::unique_ptr<SyntheticSequence> sequence =
      testing::SmallSyntheticSequence(5);
  RecordingObserver observer;
  observer.stop = DataError("stop here");
  StatusOr<ReconstructionResult> result =
      ReconstructionController(SmallOptions()).Run(*sequence, {}, &observer);
  ASSERT_FALSE(result.ok());
  EXPECT_EQ(result.status().message(), "stop here");
  const std::vector<std::string> expected = {"before bundling",
                                             "after bundling", "bundled"};
  EXPECT_EQ(observer.calls, expected);
}

TEST(ReconstructionController, InvalidOptionsNameTheKey) {
  const std::unique_ptr<SyntheticSequence> sequence =
      testing::SmallSyntheticSequence(3);
  ReconstructionOptions options = SmallOptions();
  options.tsdf.voxel_size = -1.0;
  std::string error;
  EXPECT_FALSE(options.Validate(&error));
  EXPECT_NE(error.find("tsdf.voxel_size"), std::string::npos) << error;
  StatusOr<ReconstructionResult> result =
      ReconstructionController(options).Run(*sequence, {}, nullptr);
  ASSERT_FALSE(result.ok());
  EXPECT_EQ(result.status().code(), StatusCode::kInvalidArgument);
}

}  // namespace
}  // namespace bundle
