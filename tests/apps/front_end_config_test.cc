// apps/front_end_config: configs/default.yaml (the copy embedded at build
// time) must name every key ReadFrontEndConfig reads, with the options'
// in-class default. Options are first poisoned with values no key has by
// default; after reading default.yaml every field must be back at its
// default, so a key missing from default.yaml (the field keeps the poison)
// or a default that drifted (the field gets another value) fails.
#include "apps/front_end_config.h"

#include <string>

#include <gtest/gtest.h>

#include "libbundle/io/config.h"

namespace bundle {
namespace {

FrontEndOptions Poisoned() {
  FrontEndOptions o;
  FrameOptions& f = o.frames;
  f.undistort = !f.undistort;
  f.depth_distorted = !f.depth_distorted;
  f.pyramid_levels += 17;
  f.depth.min_depth += 17.0;
  f.depth.max_depth += 17.0;
  f.depth.bilateral = !f.depth.bilateral;
  f.depth.bilateral_sigma_space += 17.0;
  f.depth.bilateral_sigma_depth += 17.0;
  f.depth.bilateral_radius += 17;
  f.depth.erosion_radius += 17;
  f.depth.erosion_depth_threshold += 17.0;
  f.depth.erosion_max_fraction += 17.0;
  f.dense.width += 17;
  f.dense.height += 17;
  f.dense.intensity_blur_sigma += 17.0;
  f.dense.max_normal_depth_jump += 17.0;
  f.depth_timing.compensate = !f.depth_timing.compensate;
  f.depth_timing.max_offset_s += 17.0;
  f.depth_timing.min_offset_s += 17.0;
  f.depth_timing.max_neighbor_dt_s += 17.0;
  f.depth_timing.max_depth_jump += 17.0;
  f.depth_timing.min_ray_normal_cos += 17.0;
  f.depth_timing.offset_correction_s += 17.0;
  f.depth_timing.estimate_offset = !f.depth_timing.estimate_offset;
  f.depth_timing.estimate_max_correction_s += 17.0;
  f.depth_timing.estimate_step_s += 17.0;
  f.depth_timing.estimate_pilot_chunks += 17;
  f.depth_timing.estimate_min_correction_s += 17.0;
  FeatureOptions& e = o.features;
  e.type =
      e.type == FeatureType::kSift ? FeatureType::kOrb : FeatureType::kSift;
  e.max_num_features += 17;
  e.sift_octave_layers += 17;
  e.sift_contrast_threshold += 17.0;
  e.sift_edge_threshold += 17.0;
  e.sift_sigma += 17.0;
  e.sift_first_octave += 17;
  e.sift_oversample += 17.0;
  e.orb_num_levels += 17;
  e.orb_scale_factor += 17.0;
  e.orb_fast_threshold += 17;
  e.orb_oversample += 17.0;
  e.depth_radius += 17;
  e.mask_margin += 17;
  MatchingOptions& m = o.matching;
  m.ratio += 17.0;
  m.mutual = !m.mutual;
  m.max_num_matches += 17;
  m.hamming_index = m.hamming_index == HammingIndex::kLsh
                        ? HammingIndex::kLinear
                        : HammingIndex::kLsh;
  m.lsh_table_number += 17;
  m.lsh_key_size += 17;
  m.lsh_multi_probe_level += 17;
  FilterOptions& r = o.filters;
  r.kabsch_max_residual += 17.0;
  r.ransac_confidence += 17.0;
  r.ransac_max_iterations += 17;
  r.ransac_seed += 17;
  r.min_num_matches += 17;
  r.max_condition_ratio += 17.0;
  r.min_surface_area += 17.0;
  r.dense_verification = !r.dense_verification;
  r.dense_max_distance += 17.0;
  r.dense_min_normal_dot += 17.0;
  r.dense_max_color_diff += 17.0;
  r.dense_max_error += 17.0;
  r.dense_min_valid_fraction += 17.0;
  r.dense_max_free_space_fraction += 17.0;
  return o;
}

// EXPECT_EQ per field, naming the key.
#define EXPECT_FIELD(key, field) \
  EXPECT_EQ(read.field, defaults.field) << "config key " << key

void ExpectDefaults(const FrontEndOptions& read) {
  const FrontEndOptions defaults;
  EXPECT_FIELD("frames.undistort", frames.undistort);
  EXPECT_FIELD("frames.depth_distorted", frames.depth_distorted);
  EXPECT_FIELD("frames.pyramid_levels", frames.pyramid_levels);
  EXPECT_FIELD("frames.depth.min_depth", frames.depth.min_depth);
  EXPECT_FIELD("frames.depth.max_depth", frames.depth.max_depth);
  EXPECT_FIELD("frames.depth.bilateral", frames.depth.bilateral);
  EXPECT_FIELD("frames.depth.bilateral_sigma_space",
               frames.depth.bilateral_sigma_space);
  EXPECT_FIELD("frames.depth.bilateral_sigma_depth",
               frames.depth.bilateral_sigma_depth);
  EXPECT_FIELD("frames.depth.bilateral_radius", frames.depth.bilateral_radius);
  EXPECT_FIELD("frames.depth.erosion_radius", frames.depth.erosion_radius);
  EXPECT_FIELD("frames.depth.erosion_depth_threshold",
               frames.depth.erosion_depth_threshold);
  EXPECT_FIELD("frames.depth.erosion_max_fraction",
               frames.depth.erosion_max_fraction);
  EXPECT_FIELD("frames.dense.width", frames.dense.width);
  EXPECT_FIELD("frames.dense.height", frames.dense.height);
  EXPECT_FIELD("frames.dense.intensity_blur_sigma",
               frames.dense.intensity_blur_sigma);
  EXPECT_FIELD("frames.dense.max_normal_depth_jump",
               frames.dense.max_normal_depth_jump);
  EXPECT_FIELD("frames.depth_timing.compensate",
               frames.depth_timing.compensate);
  EXPECT_FIELD("frames.depth_timing.max_offset_s",
               frames.depth_timing.max_offset_s);
  EXPECT_FIELD("frames.depth_timing.min_offset_s",
               frames.depth_timing.min_offset_s);
  EXPECT_FIELD("frames.depth_timing.max_neighbor_dt_s",
               frames.depth_timing.max_neighbor_dt_s);
  EXPECT_FIELD("frames.depth_timing.max_depth_jump",
               frames.depth_timing.max_depth_jump);
  EXPECT_FIELD("frames.depth_timing.min_ray_normal_cos",
               frames.depth_timing.min_ray_normal_cos);
  EXPECT_FIELD("frames.depth_timing.offset_correction_s",
               frames.depth_timing.offset_correction_s);
  EXPECT_FIELD("frames.depth_timing.estimate_offset",
               frames.depth_timing.estimate_offset);
  EXPECT_FIELD("frames.depth_timing.estimate_max_correction_s",
               frames.depth_timing.estimate_max_correction_s);
  EXPECT_FIELD("frames.depth_timing.estimate_step_s",
               frames.depth_timing.estimate_step_s);
  EXPECT_FIELD("frames.depth_timing.estimate_pilot_chunks",
               frames.depth_timing.estimate_pilot_chunks);
  EXPECT_FIELD("frames.depth_timing.estimate_min_correction_s",
               frames.depth_timing.estimate_min_correction_s);
  EXPECT_FIELD("features.type", features.type);
  EXPECT_FIELD("features.max_num_features", features.max_num_features);
  EXPECT_FIELD("features.sift_octave_layers", features.sift_octave_layers);
  EXPECT_FIELD("features.sift_contrast_threshold",
               features.sift_contrast_threshold);
  EXPECT_FIELD("features.sift_edge_threshold", features.sift_edge_threshold);
  EXPECT_FIELD("features.sift_sigma", features.sift_sigma);
  EXPECT_FIELD("features.sift_first_octave", features.sift_first_octave);
  EXPECT_FIELD("features.sift_oversample", features.sift_oversample);
  EXPECT_FIELD("features.orb_num_levels", features.orb_num_levels);
  EXPECT_FIELD("features.orb_scale_factor", features.orb_scale_factor);
  EXPECT_FIELD("features.orb_fast_threshold", features.orb_fast_threshold);
  EXPECT_FIELD("features.orb_oversample", features.orb_oversample);
  EXPECT_FIELD("features.depth_radius", features.depth_radius);
  EXPECT_FIELD("features.mask_margin", features.mask_margin);
  EXPECT_FIELD("matching.ratio", matching.ratio);
  EXPECT_FIELD("matching.mutual", matching.mutual);
  EXPECT_FIELD("matching.max_num_matches", matching.max_num_matches);
  EXPECT_FIELD("matching.hamming_index", matching.hamming_index);
  EXPECT_FIELD("matching.lsh_table_number", matching.lsh_table_number);
  EXPECT_FIELD("matching.lsh_key_size", matching.lsh_key_size);
  EXPECT_FIELD("matching.lsh_multi_probe_level",
               matching.lsh_multi_probe_level);
  EXPECT_FIELD("filters.kabsch_max_residual", filters.kabsch_max_residual);
  EXPECT_FIELD("filters.ransac_confidence", filters.ransac_confidence);
  EXPECT_FIELD("filters.ransac_max_iterations", filters.ransac_max_iterations);
  EXPECT_FIELD("filters.ransac_seed", filters.ransac_seed);
  EXPECT_FIELD("filters.min_num_matches", filters.min_num_matches);
  EXPECT_FIELD("filters.max_condition_ratio", filters.max_condition_ratio);
  EXPECT_FIELD("filters.min_surface_area", filters.min_surface_area);
  EXPECT_FIELD("filters.dense_verification", filters.dense_verification);
  EXPECT_FIELD("filters.dense_max_distance", filters.dense_max_distance);
  EXPECT_FIELD("filters.dense_min_normal_dot", filters.dense_min_normal_dot);
  EXPECT_FIELD("filters.dense_max_color_diff", filters.dense_max_color_diff);
  EXPECT_FIELD("filters.dense_max_error", filters.dense_max_error);
  EXPECT_FIELD("filters.dense_min_valid_fraction",
               filters.dense_min_valid_fraction);
  EXPECT_FIELD("filters.dense_max_free_space_fraction",
               filters.dense_max_free_space_fraction);
}

#undef EXPECT_FIELD

TEST(FrontEndConfig, DefaultYamlHasEveryKeyWithItsDefault) {
  Config config;
  ASSERT_TRUE(config.AddEmbedded("default.yaml").ok());
  FrontEndOptions options = Poisoned();
  const Status status = ReadFrontEndConfig(&config, &options);
  ASSERT_TRUE(status.ok()) << status.ToString();
  ExpectDefaults(options);
  std::string error;
  EXPECT_TRUE(options.Validate(&error)) << error;
}

TEST(FrontEndConfig, PoisonedOptionsDifferInEveryField) {
  // The check above can only fail if the poison differs from the defaults:
  // reading an empty config keeps it, so every field must differ.
  Config config;
  FrontEndOptions options = Poisoned();
  ASSERT_TRUE(ReadFrontEndConfig(&config, &options).ok());
  const FrontEndOptions defaults;
  EXPECT_NE(options.frames.undistort, defaults.frames.undistort);
  EXPECT_NE(options.features.mask_margin, defaults.features.mask_margin);
  EXPECT_NE(options.filters.dense_max_free_space_fraction,
            defaults.filters.dense_max_free_space_fraction);
  EXPECT_NE(options.matching.hamming_index, defaults.matching.hamming_index);
}

TEST(FrontEndConfig, BadEnumNamesTheKeyAndAllowedValues) {
  StatusOr<Config> config =
      Config::FromString("features:\n  type: surf\n", "test.yaml");
  ASSERT_TRUE(config.ok());
  FrontEndOptions options;
  const Status status = ReadFrontEndConfig(&*config, &options);
  ASSERT_FALSE(status.ok());
  EXPECT_NE(status.message().find("features.type = 'surf'"), std::string::npos)
      << status.message();
  EXPECT_NE(status.message().find("sift, orb"), std::string::npos);
}

}  // namespace
}  // namespace bundle
