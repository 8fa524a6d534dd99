#include "libbundle/bundling/bundling_options.h"

#include <string>

#include <gtest/gtest.h>

namespace bundle {
namespace {

// The in-class defaults are BundleFusion's published parameters (Dai et
// al., ACM TOG 2017, Sec. 4-5, and the GlobalAppState defaults of its code,
// zParametersBundlingDefault.txt), as DESIGN.md "The bundling problem" lists
// them; each line names BundleFusion's parameter. (That configs/default.yaml
// holds the in-class defaults is tests/apps/option_fields_test's.)
TEST(BundlingOptions, DefaultsAreBundleFusionsPublishedParameters) {
  const BundlingOptions o;
  std::string error;
  EXPECT_TRUE(o.Validate(&error)) << error;
  // s_submapSize = 10 new frames per chunk + the one shared with the last.
  EXPECT_EQ(o.chunk_size, 11);
  EXPECT_EQ(o.chunk_overlap, 1);
  // s_maxNumKeysPerImage, Lowe's ratio of the SIFT matcher.
  EXPECT_EQ(o.front_end.features.max_num_features, 1024);
  EXPECT_EQ(o.front_end.matching.ratio, 0.8);
  // s_minNumMatchesLocal / s_minNumMatchesGlobal, s_maxKabschResidual2 =
  // 0.02^2, s_surfAreaPcaThresh.
  EXPECT_EQ(o.front_end.filters.min_num_matches, 5);
  EXPECT_EQ(o.front_end.filters.kabsch_max_residual, 0.02);
  EXPECT_EQ(o.front_end.filters.min_surface_area, 0.032);
  // s_numLocalNonLinIterations x s_numLocalLinIterations: Gauss-Newton
  // steps x PCG iterations of the intra-chunk solve ...
  EXPECT_EQ(o.local.solver.type, SolverType::kGaussNewton);
  EXPECT_EQ(o.local.solver.linear, LinearSolverType::kPcg);
  EXPECT_EQ(o.local.solver.max_iterations, 2);
  EXPECT_EQ(o.local.solver.pcg_max_iterations, 100);
  // ... and s_numGlobalNonLinIterations x s_numGlobalLinIterations of the
  // keyframe solve.
  EXPECT_EQ(o.global.solver.type, SolverType::kGaussNewton);
  EXPECT_EQ(o.global.solver.linear, LinearSolverType::kPcg);
  EXPECT_EQ(o.global.solver.max_iterations, 3);
  EXPECT_EQ(o.global.solver.pcg_max_iterations, 150);
  // The dense terms run on the 80x60 cache (s_downsampledWidth/Height).
  EXPECT_EQ(o.front_end.frames.dense.width, 80);
  EXPECT_EQ(o.front_end.frames.dense.height, 60);
}

// The levels solve on the bundler's threads: a level's own count is refused
// (it would be overwritten), naming the key.
TEST(BundlingOptions, LevelSolverThreadsAreRefused) {
  std::string error;
  BundlingOptions options;
  options.local.solver.num_threads = 4;
  EXPECT_FALSE(options.Validate(&error));
  EXPECT_EQ(error.rfind("local.solver.num_threads = 4; must be 0", 0), 0u)
      << error;
  EXPECT_NE(error.find("bundling.num_threads"), std::string::npos) << error;
  options = BundlingOptions();
  options.refine.solver.num_threads = 2;
  EXPECT_FALSE(options.Validate(&error));
  EXPECT_EQ(error.rfind("refine.solver.num_threads = 2", 0), 0u) << error;
  options = BundlingOptions();
  options.num_threads = 3;
  EXPECT_TRUE(options.Validate(&error)) << error;
}

// A level's loss scale is named by its config key.
TEST(BundlingOptions, LossScaleMessagesNameTheConfigKey) {
  std::string error;
  BundlingOptions options;
  options.global.terms.depth_loss.scale = 0.0;
  EXPECT_FALSE(options.Validate(&error));
  EXPECT_EQ(error.rfind("global.depth_loss_scale = 0", 0), 0u) << error;
  options = BundlingOptions();
  options.local.solver.override_loss = true;
  options.local.solver.loss.scale = -1.0;
  EXPECT_FALSE(options.Validate(&error));
  EXPECT_EQ(error.rfind("local.solver.loss_scale = -1", 0), 0u) << error;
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

  options = BundlingOptions();
  options.icp.max_distance = -1;
  EXPECT_FALSE(options.Validate(&error));
  EXPECT_EQ(error, "bundling.icp.max_distance = -1; must be > 0");
  options = BundlingOptions();
  options.front_end.frames.depth.bilateral_radius = 40;
  EXPECT_FALSE(options.Validate(&error));
  EXPECT_EQ(error, "frames.depth.bilateral_radius = 40; must be in [1, 32]");
}

}  // namespace
}  // namespace bundle
