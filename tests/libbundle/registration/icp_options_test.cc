#include "libbundle/registration/icp_options.h"

#include <string>

#include <gtest/gtest.h>

namespace bundle {
namespace {

TEST(IcpOptions, ValidateNamesTheKey) {
  IcpOptions options;
  std::string error;
  EXPECT_TRUE(options.Validate(&error)) << error;
  options.max_distance = -1;
  EXPECT_FALSE(options.Validate(&error));
  EXPECT_EQ(error, "max_distance = -1; must be > 0");
  options = IcpOptions();
  options.iterations_per_level = {10, 5};
  EXPECT_FALSE(options.Validate(&error));
  EXPECT_EQ(error,
            "iterations_per_level.size() = 2; must equal num_levels = 3");
  options = IcpOptions();
  options.metric = IcpMetric::kPointToPoint;
  options.color_weight = 0.01;
  EXPECT_FALSE(options.Validate(&error));
  EXPECT_EQ(error,
            "color_weight = 0.01; needs metric point_to_plane or "
            "symmetric, not point_to_point");
  options = IcpOptions();
  options.median_rejection_factor = 0.5;
  EXPECT_FALSE(options.Validate(&error));
  EXPECT_EQ(error, "median_rejection_factor = 0.5; must be 0 (off) or >= 1");
}

TEST(IcpOptions, NamesRoundTrip) {
  for (IcpMetric m : {IcpMetric::kPointToPoint, IcpMetric::kPointToPlane,
                      IcpMetric::kPointToPlaneLm, IcpMetric::kSymmetric}) {
    IcpMetric parsed;
    ASSERT_TRUE(IcpMetricFromString(IcpMetricName(m), &parsed));
    EXPECT_EQ(parsed, m);
  }
  IcpSampling sampling;
  EXPECT_TRUE(IcpSamplingFromString("normal_space", &sampling));
  EXPECT_EQ(sampling, IcpSampling::kNormalSpace);
  EXPECT_FALSE(IcpSamplingFromString("gelfand", &sampling));
  IcpAssociation association;
  EXPECT_TRUE(IcpAssociationFromString("nearest_neighbor", &association));
  EXPECT_FALSE(IcpAssociationFromString("kdtree", &association));
}

}  // namespace
}  // namespace bundle
