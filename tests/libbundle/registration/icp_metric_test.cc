#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "libbundle/registration/icp.h"
#include "tests/libbundle/registration/icp_test_util.h"

namespace bundle {
namespace {

using testing::FramePair;
using testing::Motion;
using testing::Render;
using testing::RotationErrorDeg;
using testing::TestOptions;
using testing::TranslationError;

struct MetricCase {
  IcpMetric metric;
  double angle_deg;
  double translation_m;
};

class IcpMetricTest : public ::testing::TestWithParam<MetricCase> {};

// Projective association over the 3-level pyramid, every metric, a small and
// a ~15 deg / 10 cm motion.
TEST_P(IcpMetricTest, RecoversKnownMotion) {
  const MetricCase c = GetParam();
  const Pose3d truth = Motion(c.angle_deg, c.translation_m);
  const IcpOptions options = TestOptions(c.metric);
  const FramePair frames =
      Render(testing::BumpyScene(), truth, options.num_levels);
  Pose3d estimate = Pose3d::Identity();
  const StatusOr<IcpSummary> summary =
      AlignFrames(frames.source, frames.target, options, &estimate);
  ASSERT_TRUE(summary.ok()) << summary.status().ToString();
  EXPECT_TRUE(summary->usable()) << summary->message;
  EXPECT_LT(TranslationError(estimate, truth), 1e-3) << summary->message;
  EXPECT_LT(RotationErrorDeg(estimate, truth), 0.05) << summary->message;
  ASSERT_EQ(summary->levels.size(), 3u);
  EXPECT_EQ(summary->levels[0].level, 2);
  EXPECT_EQ(summary->levels[2].width, 320);
  EXPECT_LT(summary->final_rms, 1e-3);
  EXPECT_GT(summary->num_inliers, 40000);
}

std::vector<MetricCase> AllCases() {
  std::vector<MetricCase> cases;
  for (IcpMetric m : {IcpMetric::kPointToPoint, IcpMetric::kPointToPlane,
                      IcpMetric::kPointToPlaneLm, IcpMetric::kSymmetric}) {
    cases.push_back({m, 2.0, 0.02});
    cases.push_back({m, 15.0, 0.10});
  }
  return cases;
}

std::string CaseName(const ::testing::TestParamInfo<MetricCase>& info) {
  return std::string(IcpMetricName(info.param.metric)) + "_" +
         std::to_string(static_cast<int>(info.param.angle_deg)) + "deg";
}

INSTANTIATE_TEST_SUITE_P(Metrics, IcpMetricTest,
                         ::testing::ValuesIn(AllCases()), CaseName);

}  // namespace
}  // namespace bundle
