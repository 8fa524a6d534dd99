// apps/tracking_config: configs/default.yaml (the copy embedded at build
// time) must name every key ReadTrackingConfig reads, with the options'
// in-class default (as front_end_config_test does for the front end): the
// options are first poisoned with values no key has by default; after
// reading default.yaml every field must be back at its default.
#include "apps/tracking_config.h"

#include <string>

#include <gtest/gtest.h>

#include "libbundle/io/config.h"

namespace bundle {
namespace {

TrackerOptions Poisoned() {
  TrackerOptions o;
  o.mode = TrackingMode::kFrameToFrame;
  o.downsample_levels = 7;
  o.constant_velocity = true;
  o.max_translation = 7;
  o.max_rotation_deg = 7;
  o.max_consecutive_lost = 7;
  DepthFilterOptions& d = o.depth;
  d.min_depth = 7;
  d.max_depth = 7;
  d.bilateral = false;
  d.bilateral_sigma_space = 7;
  d.bilateral_sigma_depth = 7;
  d.bilateral_radius = 7;
  d.erosion_radius = 7;
  d.erosion_depth_threshold = 7;
  d.erosion_max_fraction = 7;
  RaycastOptions& r = o.raycast;
  r.min_depth = 7;
  r.max_depth = 7;
  r.min_weight = 7;
  r.step_factor = 7;
  IcpOptions& i = o.icp;
  i.num_levels = 7;
  i.iterations_per_level = {7};
  i.sampling = IcpSampling::kStable;
  i.num_samples = 7;
  i.normal_space_bins = 7;
  i.random_seed = 7;
  i.association = IcpAssociation::kNearestNeighbor;
  i.metric = IcpMetric::kSymmetric;
  i.point_to_point_on_surface = false;
  i.max_distance = 7;
  i.max_normal_angle_deg = 7;
  i.max_color_difference = 7;
  i.border_pixels = 7;
  i.median_rejection_factor = 7;
  i.color_weight = 7;
  i.lm_steps_per_iteration = 7;
  i.lm_initial_lambda = 7;
  i.min_rotation_step = 7;
  i.min_translation_step = 7;
  i.degenerate_eigenvalue_ratio = 7;
  i.min_inliers = 7;
  return o;
}

// Every field against the in-class defaults (or against the poison).
void ExpectFields(const TrackerOptions& a, const TrackerOptions& b,
                  bool equal) {
#define EXPECT_FIELD(field) \
  EXPECT_EQ(a.field == b.field, equal) << "tracking." #field
  EXPECT_FIELD(mode);
  EXPECT_FIELD(downsample_levels);
  EXPECT_FIELD(constant_velocity);
  EXPECT_FIELD(max_translation);
  EXPECT_FIELD(max_rotation_deg);
  EXPECT_FIELD(max_consecutive_lost);
  EXPECT_FIELD(depth.min_depth);
  EXPECT_FIELD(depth.max_depth);
  EXPECT_FIELD(depth.bilateral);
  EXPECT_FIELD(depth.bilateral_sigma_space);
  EXPECT_FIELD(depth.bilateral_sigma_depth);
  EXPECT_FIELD(depth.bilateral_radius);
  EXPECT_FIELD(depth.erosion_radius);
  EXPECT_FIELD(depth.erosion_depth_threshold);
  EXPECT_FIELD(depth.erosion_max_fraction);
  EXPECT_FIELD(raycast.min_depth);
  EXPECT_FIELD(raycast.max_depth);
  EXPECT_FIELD(raycast.min_weight);
  EXPECT_FIELD(raycast.step_factor);
  EXPECT_FIELD(icp.num_levels);
  EXPECT_FIELD(icp.iterations_per_level);
  EXPECT_FIELD(icp.sampling);
  EXPECT_FIELD(icp.num_samples);
  EXPECT_FIELD(icp.normal_space_bins);
  EXPECT_FIELD(icp.random_seed);
  EXPECT_FIELD(icp.association);
  EXPECT_FIELD(icp.metric);
  EXPECT_FIELD(icp.point_to_point_on_surface);
  EXPECT_FIELD(icp.max_distance);
  EXPECT_FIELD(icp.max_normal_angle_deg);
  EXPECT_FIELD(icp.max_color_difference);
  EXPECT_FIELD(icp.border_pixels);
  EXPECT_FIELD(icp.median_rejection_factor);
  EXPECT_FIELD(icp.color_weight);
  EXPECT_FIELD(icp.lm_steps_per_iteration);
  EXPECT_FIELD(icp.lm_initial_lambda);
  EXPECT_FIELD(icp.min_rotation_step);
  EXPECT_FIELD(icp.min_translation_step);
  EXPECT_FIELD(icp.degenerate_eigenvalue_ratio);
  EXPECT_FIELD(icp.min_inliers);
#undef EXPECT_FIELD
}

TEST(TrackingConfig, DefaultYamlHasEveryKeyWithItsDefault) {
  Config config;
  ASSERT_TRUE(config.AddEmbedded("default.yaml").ok());
  TrackerOptions options = Poisoned();
  const Status status = ReadTrackingConfig(&config, &options);
  ASSERT_TRUE(status.ok()) << status.ToString();
  ExpectFields(options, TrackerOptions(), true);
  std::string error;
  EXPECT_TRUE(options.Validate(&error)) << error;
}

TEST(TrackingConfig, PoisonedOptionsDifferInEveryField) {
  // The check above can only fail if every poisoned field differs.
  ExpectFields(Poisoned(), TrackerOptions(), false);
}

TEST(TrackingConfig, ReadIcpConfigTakesAnySection) {
  StatusOr<Config> config = Config::FromString(
      "bundling:\n  icp:\n    metric: symmetric\n    sampling: normal_space\n"
      "    iterations_per_level: [4, 3, 2]\n    random_seed: 4294967295\n",
      "test.yaml");
  ASSERT_TRUE(config.ok());
  IcpOptions icp;
  ASSERT_TRUE(ReadIcpConfig(config->Section("bundling.icp"), &icp).ok());
  EXPECT_EQ(icp.metric, IcpMetric::kSymmetric);
  EXPECT_EQ(icp.sampling, IcpSampling::kNormalSpace);
  EXPECT_EQ(icp.iterations_per_level, (std::vector<int>{4, 3, 2}));
  EXPECT_EQ(icp.random_seed, 4294967295u);
  EXPECT_TRUE(config->CheckAllConsumed().ok());
}

TEST(TrackingConfig, BadValuesNameTheKeyAndOrigin) {
  StatusOr<Config> config =
      Config::FromString("tracking:\n  mode: model\n", "test.yaml");
  ASSERT_TRUE(config.ok());
  TrackerOptions options;
  Status status = ReadTrackingConfig(&*config, &options);
  EXPECT_EQ(status.code(), StatusCode::kInvalidArgument);
  EXPECT_NE(status.message().find("tracking.mode = 'model'; must be one of "
                                  "frame_to_frame, frame_to_model "
                                  "(test.yaml:2)"),
            std::string::npos)
      << status.message();
  config = Config::FromString(
      "tracking:\n  icp:\n    random_seed: 5000000000\n", "test.yaml");
  ASSERT_TRUE(config.ok());
  status = ReadTrackingConfig(&*config, &options);
  EXPECT_EQ(status.message(),
            "tracking.icp.random_seed = 5000000000; must be in [0, "
            "4294967295] (test.yaml:3)");
  config = Config::FromString("tracking:\n  icp:\n    num_samples: many\n",
                              "test.yaml");
  ASSERT_TRUE(config.ok());
  status = ReadTrackingConfig(&*config, &options);
  EXPECT_NE(status.message().find("tracking.icp.num_samples"),
            std::string::npos)
      << status.message();
}

}  // namespace
}  // namespace bundle
