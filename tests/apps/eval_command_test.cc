// bundlekit eval end to end: the binary (passed as the test's argument) on
// trajectory and mesh files the test writes.
#include <sys/wait.h>

#include <cmath>
#include <cstdio>
#include <random>
#include <sstream>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "libbundle/io/ply.h"
#include "libbundle/io/trajectory_io.h"
#include "libbundle/util/file_util.h"
#include "tests/testing/testing.h"

namespace bundle {
namespace {

using testing::RunBundlekit;

using RunResult = bundle::testing::CommandResult;

// GT along a helix with turning orientations; the estimate is the GT moved
// by a random rigid transform plus noise projected so that it has zero mean
// and a symmetric cross-covariance with the centred GT positions. Then the
// optimal alignment is exactly the inverse transform and ATE RMSE is exactly
// the noise's RMSE.
class EvalCommandTest : public ::testing::Test {
 protected:
  void SetUp() override {
    ASSERT_FALSE(testing::BundlekitBinary().empty())
        << "pass the bundlekit binary as argument";
    std::mt19937 rng(31);
    const int n = 90;
    std::vector<Vector3d> positions;
    Vector3d mean = Vector3d::Zero();
    for (int k = 0; k < n; ++k) {
      positions.emplace_back(std::cos(0.1 * k), std::sin(0.1 * k), 0.02 * k);
      mean += positions.back() / n;
    }
    std::normal_distribution<double> gauss(0, 0.01);
    Eigen::VectorXd noise(3 * n);
    for (int i = 0; i < 3 * n; ++i) noise[i] = gauss(rng);
    // Constraints A noise = 0: sum n = 0 and skew(sum p n^T) = 0.
    Eigen::MatrixXd A = Eigen::MatrixXd::Zero(6, 3 * n);
    for (int k = 0; k < n; ++k) {
      const Vector3d p = positions[k] - mean;
      for (int r = 0; r < 3; ++r) A(r, 3 * k + r) = 1;
      // (p n^T - n p^T) entries (0,1), (0,2), (1,2).
      A(3, 3 * k + 1) += p.x();
      A(3, 3 * k + 0) -= p.y();
      A(4, 3 * k + 2) += p.x();
      A(4, 3 * k + 0) -= p.z();
      A(5, 3 * k + 2) += p.y();
      A(5, 3 * k + 1) -= p.z();
    }
    noise -= A.transpose() * (A * A.transpose()).ldlt().solve(A * noise);
    noise_rmse_ = std::sqrt(noise.squaredNorm() / n);

    moved_ = testing::RandomPose(&rng, 2.0, 2.0);
    const Pose3d& moved = moved_;
    Trajectory gt, est;
    for (int k = 0; k < n; ++k) {
      StampedPose pose;
      pose.timestamp = 1305031102.0 + k / 30.0;
      pose.world_from_cam = Pose3d(
          Eigen::Quaterniond(Eigen::AngleAxisd(0.05 * k, Vector3d::UnitZ())),
          positions[k]);
      gt.push_back(pose);
      StampedPose noisy = pose;
      noisy.timestamp += 0.003;
      noisy.world_from_cam =
          moved * Pose3d(pose.world_from_cam.rotation(),
                         positions[k] + noise.segment<3>(3 * k));
      est.push_back(noisy);
    }
    gt_ = dir_.File("groundtruth.txt");
    est_ = dir_.File("estimate.txt");
    ASSERT_TRUE(WriteTumTrajectory(gt_, gt).ok());
    ASSERT_TRUE(WriteTumTrajectory(est_, est).ok());
  }

  testing::ScopedTempDir dir_;
  std::string gt_, est_;
  double noise_rmse_ = 0;
  Pose3d moved_;  // est = moved_ * gt (+ noise): gt_from_est = moved_^-1
};

TEST_F(EvalCommandTest, JsonAteEqualsTheNoiseRmse) {
  const RunResult run =
      RunBundlekit("eval --gt " + gt_ + " --est " + est_ + " --json",
                   testing::Stderr::kDropped);
  ASSERT_EQ(run.exit_code, 0) << run.output;
  const nlohmann::json json = nlohmann::json::parse(run.output);
  EXPECT_EQ(json["ate"]["matched"], 90);
  EXPECT_GT(noise_rmse_, 0.005);
  EXPECT_NEAR(json["ate"]["rmse"].get<double>(), noise_rmse_, 1e-9);
  EXPECT_EQ(json["ate"]["scale"], 1.0);
  ASSERT_EQ(json["rpe"].size(), 2u);
  EXPECT_EQ(json["rpe"][0]["unit"], "s");
  EXPECT_EQ(json["rpe"][1]["unit"], "f");
  EXPECT_GT(json["rpe"][1]["translation"]["rmse"].get<double>(), 0.0);
  EXPECT_EQ(json["rpe"][1]["pairs"], 88);  // j = last frame is dropped
}

TEST_F(EvalCommandTest, TableWithPlotAndExplicitDelta) {
  const std::string plot = dir_.File("plot.svg");
  const RunResult run =
      RunBundlekit("eval --gt " + gt_ + " --est " + est_ +
                       " --delta 5 --delta-unit f --plot " + plot,
                   testing::Stderr::kDropped);
  ASSERT_EQ(run.exit_code, 0) << run.output;
  const size_t row = run.output.find("  translation [m] ");
  ASSERT_NE(row, std::string::npos) << run.output;
  // The first column is the RMSE, printed with 6 decimals as TUM does.
  double first_column = 0;
  std::istringstream(run.output.substr(row + 18)) >> first_column;
  EXPECT_NEAR(first_column, noise_rmse_, 5.1e-7) << run.output;
  EXPECT_NE(run.output.find("5 f trans [m]"), std::string::npos) << run.output;
  EXPECT_EQ(run.output.find("1 s trans"), std::string::npos);
  StatusOr<std::string> svg = ReadFileToString(plot);
  ASSERT_TRUE(svg.ok());
  EXPECT_NE(svg->find("</svg>"), std::string::npos);
}

TEST_F(EvalCommandTest, ScaleFlagRecoversAScaledEstimate) {
  StatusOr<Trajectory> est = ReadTumTrajectory(est_);
  ASSERT_TRUE(est.ok());
  for (StampedPose& pose : *est) pose.world_from_cam.translation() *= 3.0;
  const std::string scaled = dir_.File("scaled.txt");
  ASSERT_TRUE(WriteTumTrajectory(scaled, *est).ok());
  const RunResult run =
      RunBundlekit("eval --gt " + gt_ + " --est " + scaled + " --scale --json",
                   testing::Stderr::kDropped);
  ASSERT_EQ(run.exit_code, 0) << run.output;
  const nlohmann::json json = nlohmann::json::parse(run.output);
  EXPECT_NEAR(json["ate"]["scale"].get<double>(), 1.0 / 3.0, 1e-3);
  EXPECT_LT(json["ate"]["rmse"].get<double>(), noise_rmse_ + 1e-9);
}

TEST_F(EvalCommandTest, ExitCodes) {
  // Bad usage: 2.
  EXPECT_EQ(
      RunBundlekit("eval --gt " + gt_, testing::Stderr::kDropped).exit_code, 2);
  EXPECT_EQ(RunBundlekit("eval", testing::Stderr::kDropped).exit_code, 2);
  EXPECT_EQ(
      RunBundlekit("eval --gt " + gt_ + " --est " + est_ + " --delta-unit km",
                   testing::Stderr::kDropped)
          .exit_code,
      2);
  EXPECT_EQ(
      RunBundlekit("eval --gt " + gt_ + " --est " + est_ + " --format xyz",
                   testing::Stderr::kDropped)
          .exit_code,
      2);
  EXPECT_EQ(RunBundlekit("eval --gt " + gt_ + " --est " + est_ + " --bogus",
                         testing::Stderr::kDropped)
                .exit_code,
            2);
  // An option naming no file is bad usage (2, issue 19); bad files: 1.
  EXPECT_EQ(
      RunBundlekit("eval --gt " + gt_ + " --est " + dir_.File("missing.txt"),
                   testing::Stderr::kDropped)
          .exit_code,
      2);
  const std::string broken = dir_.File("broken.txt");
  testing::WriteTextFile(broken, "1.0 0 0 0 0 0 0 1\n2.0 0 0 x 0 0 0 1\n");
  EXPECT_EQ(RunBundlekit("eval --gt " + gt_ + " --est " + broken,
                         testing::Stderr::kDropped)
                .exit_code,
            1);
  const std::string elsewhere = dir_.File("elsewhere.txt");
  testing::WriteTextFile(elsewhere, "1.0 0 0 0 0 0 0 1\n2.0 0 0 1 0 0 0 1\n");
  EXPECT_EQ(RunBundlekit("eval --gt " + gt_ + " --est " + elsewhere,
                         testing::Stderr::kDropped)
                .exit_code,
            1);
}

TEST_F(EvalCommandTest, MeshAccuracyAndCompleteness) {
  TriangleMesh square;
  square.vertices = {Vector3f(0, 0, 0), Vector3f(1, 0, 0), Vector3f(1, 1, 0),
                     Vector3f(0, 1, 0)};
  square.faces = {Vector3i(0, 1, 2), Vector3i(0, 2, 3)};
  TriangleMesh lifted = square;
  for (Vector3f& v : lifted.vertices) v.z() = 0.01f;
  const std::string gt_mesh = dir_.File("gt.ply");
  const std::string est_mesh = dir_.File("est.ply");
  ASSERT_TRUE(WritePly(gt_mesh, square).ok());
  ASSERT_TRUE(WritePly(est_mesh, lifted, PlyFormat::kAscii).ok());
  RunResult run = RunBundlekit(
      "eval --mesh " + est_mesh + " --gt-mesh " + gt_mesh + " --json",
      testing::Stderr::kDropped);
  ASSERT_EQ(run.exit_code, 0) << run.output;
  const nlohmann::json json = nlohmann::json::parse(run.output);
  EXPECT_NEAR(json["mesh"]["accuracy"]["mean"].get<double>(), 0.01, 1e-6);
  EXPECT_EQ(json["mesh"]["completeness"], 1.0);
  EXPECT_FALSE(json.contains("ate"));
  EXPECT_EQ(RunBundlekit("eval --mesh " + est_mesh, testing::Stderr::kDropped)
                .exit_code,
            2);
  testing::WriteTextFile(dir_.File("bad.ply"), "ply\nformat ascii 1.0\n");
  EXPECT_EQ(RunBundlekit(
                "eval --mesh " + dir_.File("bad.ply") + " --gt-mesh " + gt_mesh,
                testing::Stderr::kDropped)
                .exit_code,
            1);
}

// An estimated mesh in the estimate's frame (moved like its trajectory): with
// --gt/--est it is mapped by the alignment of the trajectory's views before
// it is measured (the centres' 5 mm noise moves that alignment by ~5e-5 m
// at the square; the orientations are exact), and --mesh-as-is measures it
// where it is.
TEST_F(EvalCommandTest, MeshIsMappedByTheTrajectoryAlignment) {
  TriangleMesh square;
  square.vertices = {Vector3f(0, 0, 0), Vector3f(1, 0, 0), Vector3f(1, 1, 0),
                     Vector3f(0, 1, 0)};
  square.faces = {Vector3i(0, 1, 2), Vector3i(0, 2, 3)};
  TriangleMesh estimate = square;
  for (Vector3f& v : estimate.vertices) {
    v = (moved_ * Vector3d(v.x(), v.y(), 0.01)).cast<float>();
  }
  const std::string gt_mesh = dir_.File("gt.ply");
  const std::string est_mesh = dir_.File("est.ply");
  ASSERT_TRUE(WritePly(gt_mesh, square).ok());
  ASSERT_TRUE(WritePly(est_mesh, estimate).ok());
  const std::string both = "eval --gt " + gt_ + " --est " + est_ + " --mesh " +
                           est_mesh + " --gt-mesh " + gt_mesh + " --json";
  RunResult run = RunBundlekit(both, testing::Stderr::kDropped);
  ASSERT_EQ(run.exit_code, 0) << run.output;
  nlohmann::json json = nlohmann::json::parse(run.output);
  EXPECT_TRUE(json["mesh"]["aligned_by_views"].get<bool>());
  EXPECT_NEAR(json["mesh"]["accuracy"]["mean"].get<double>(), 0.01, 2e-4);
  EXPECT_EQ(json["mesh"]["completeness"], 1.0);

  run = RunBundlekit(both + " --mesh-as-is", testing::Stderr::kDropped);
  ASSERT_EQ(run.exit_code, 0) << run.output;
  json = nlohmann::json::parse(run.output);
  EXPECT_FALSE(json["mesh"]["aligned_by_views"].get<bool>());
  EXPECT_GT(json["mesh"]["accuracy"]["mean"].get<double>(), 0.1);
}

}  // namespace
}  // namespace bundle
