#include "libbundle/bundling/bundling_options.h"

#include <string>

#include <gtest/gtest.h>

namespace bundle {
namespace {

TEST(BundlingOptions, DefaultsAreBundleFusions) {
  const BundlingOptions options;
  std::string error;
  EXPECT_TRUE(options.Validate(&error)) << error;
  EXPECT_EQ(options.chunk_size, 11);
  EXPECT_EQ(options.chunk_overlap, 1);
  EXPECT_EQ(options.local.solver.max_iterations, 2);
  EXPECT_EQ(options.local.solver.pcg_max_iterations, 100);
  EXPECT_EQ(options.global.solver.max_iterations, 3);
  EXPECT_EQ(options.global.solver.pcg_max_iterations, 150);
  EXPECT_TRUE(options.refine.enabled);
}

TEST(BundlingOptions, MessagesNameTheKey) {
  std::string error;
  BundlingOptions options;
  options.chunk_size = 1;
  EXPECT_FALSE(options.Validate(&error));
  EXPECT_NE(error.find("bundling.chunk_size = 1"), std::string::npos) << error;

  options = BundlingOptions();
  options.chunk_overlap = 11;
  EXPECT_FALSE(options.Validate(&error));
  EXPECT_NE(error.find("bundling.chunk_overlap = 11"), std::string::npos)
      << error;

  options = BundlingOptions();
  options.local.max_residual = 0.0;
  EXPECT_FALSE(options.Validate(&error));
  EXPECT_NE(error.find("local.max_residual = 0"), std::string::npos) << error;

  options = BundlingOptions();
  options.global.solver.max_iterations = 0;
  EXPECT_FALSE(options.Validate(&error));
  EXPECT_EQ(error.rfind("global.solver.max_iterations", 0), 0u) << error;

  options = BundlingOptions();
  options.refine.terms.depth_weight = -1.0;
  EXPECT_FALSE(options.Validate(&error));
  EXPECT_EQ(error.rfind("refine.depth_weight", 0), 0u) << error;

  options = BundlingOptions();
  options.local.depth_weight_schedule = {1.0, -2.0};
  EXPECT_FALSE(options.Validate(&error));
  EXPECT_NE(error.find("local.depth_weight_schedule"), std::string::npos)
      << error;

  options = BundlingOptions();
  options.refine.max_view_angle_deg = 0.0;
  EXPECT_FALSE(options.Validate(&error));
  EXPECT_NE(error.find("refine.max_view_angle_deg"), std::string::npos)
      << error;

  options = BundlingOptions();
  options.refine.dense_level_widths = {80, 160, 160};
  EXPECT_FALSE(options.Validate(&error));
  EXPECT_EQ(error.rfind("refine.dense_level_widths[2] = 160; must be larger "
                        "than the level before (160)",
                        0),
            0u)
      << error;
  options.refine.dense_level_widths = {160, 320};
  EXPECT_FALSE(options.Validate(&error));
  EXPECT_EQ(error.rfind("refine.dense_level_widths[0] = 160; must be "
                        "frames.dense.width (80)",
                        0),
            0u)
      << error;
  options.refine.dense_level_widths = {80, 160};
  options.refine.dense_level_strides = {2, 0};
  EXPECT_FALSE(options.Validate(&error));
  EXPECT_EQ(error.rfind("refine.dense_level_strides[1] = 0", 0), 0u) << error;
  options.refine.terms.sparse_noise.lateral_sigma_at_1m = 0.0;
  options.refine.dense_level_strides = {2, 4};
  EXPECT_FALSE(options.Validate(&error));
  EXPECT_EQ(error.rfind("refine.sparse_noise.lateral_sigma_at_1m = 0", 0), 0u)
      << error;

  options = BundlingOptions();
  options.front_end.filters.min_num_matches = 0;
  EXPECT_FALSE(options.Validate(&error));
  EXPECT_NE(error.find("filters."), std::string::npos) << error;
}

}  // namespace
}  // namespace bundle
