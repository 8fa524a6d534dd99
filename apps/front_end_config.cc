#include "apps/front_end_config.h"

#include <cstdint>
#include <string>

namespace bundle {
namespace {

template <typename Enum, typename Parse>
Status GetNamed(const ConfigSection& section, const std::string& key,
                const std::string& allowed, Parse parse, Enum* value) {
  if (!section.Has(key)) return Status::Ok();
  std::string text;
  BUNDLE_RETURN_IF_ERROR(section.Get(key, &text));
  if (!parse(text, value)) {
    return InvalidArgument(section.Key(key) + " = '" + text +
                           "'; must be one of " + allowed + " (" +
                           section.config()->Origin(section.Key(key)) + ")");
  }
  return Status::Ok();
}

Status ReadFrames(const ConfigSection& s, FrameOptions* f) {
  BUNDLE_RETURN_IF_ERROR(s.Get("undistort", &f->undistort));
  BUNDLE_RETURN_IF_ERROR(s.Get("depth_distorted", &f->depth_distorted));
  BUNDLE_RETURN_IF_ERROR(s.Get("pyramid_levels", &f->pyramid_levels));
  const ConfigSection d = s.Section("depth");
  BUNDLE_RETURN_IF_ERROR(d.Get("min_depth", &f->depth.min_depth));
  BUNDLE_RETURN_IF_ERROR(d.Get("max_depth", &f->depth.max_depth));
  BUNDLE_RETURN_IF_ERROR(d.Get("bilateral", &f->depth.bilateral));
  BUNDLE_RETURN_IF_ERROR(
      d.Get("bilateral_sigma_space", &f->depth.bilateral_sigma_space));
  BUNDLE_RETURN_IF_ERROR(
      d.Get("bilateral_sigma_depth", &f->depth.bilateral_sigma_depth));
  BUNDLE_RETURN_IF_ERROR(d.Get("bilateral_radius", &f->depth.bilateral_radius));
  BUNDLE_RETURN_IF_ERROR(d.Get("erosion_radius", &f->depth.erosion_radius));
  BUNDLE_RETURN_IF_ERROR(
      d.Get("erosion_depth_threshold", &f->depth.erosion_depth_threshold));
  BUNDLE_RETURN_IF_ERROR(
      d.Get("erosion_max_fraction", &f->depth.erosion_max_fraction));
  const ConfigSection c = s.Section("dense");
  BUNDLE_RETURN_IF_ERROR(c.Get("width", &f->dense.width));
  BUNDLE_RETURN_IF_ERROR(c.Get("height", &f->dense.height));
  BUNDLE_RETURN_IF_ERROR(
      c.Get("intensity_blur_sigma", &f->dense.intensity_blur_sigma));
  BUNDLE_RETURN_IF_ERROR(
      c.Get("max_normal_depth_jump", &f->dense.max_normal_depth_jump));
  const ConfigSection t = s.Section("depth_timing");
  BUNDLE_RETURN_IF_ERROR(t.Get("compensate", &f->depth_timing.compensate));
  BUNDLE_RETURN_IF_ERROR(t.Get("max_offset_s", &f->depth_timing.max_offset_s));
  BUNDLE_RETURN_IF_ERROR(t.Get("min_offset_s", &f->depth_timing.min_offset_s));
  BUNDLE_RETURN_IF_ERROR(
      t.Get("max_neighbor_dt_s", &f->depth_timing.max_neighbor_dt_s));
  BUNDLE_RETURN_IF_ERROR(
      t.Get("max_depth_jump", &f->depth_timing.max_depth_jump));
  return t.Get("min_ray_normal_cos", &f->depth_timing.min_ray_normal_cos);
}

Status ReadFeatures(const ConfigSection& s, FeatureOptions* f) {
  BUNDLE_RETURN_IF_ERROR(GetNamed(
      s, "type", "sift, orb",
      [](const std::string& t, FeatureType* v) {
        return ParseFeatureType(t, v);
      },
      &f->type));
  BUNDLE_RETURN_IF_ERROR(s.Get("max_num_features", &f->max_num_features));
  BUNDLE_RETURN_IF_ERROR(s.Get("sift_octave_layers", &f->sift_octave_layers));
  BUNDLE_RETURN_IF_ERROR(
      s.Get("sift_contrast_threshold", &f->sift_contrast_threshold));
  BUNDLE_RETURN_IF_ERROR(s.Get("sift_edge_threshold", &f->sift_edge_threshold));
  BUNDLE_RETURN_IF_ERROR(s.Get("sift_sigma", &f->sift_sigma));
  BUNDLE_RETURN_IF_ERROR(s.Get("sift_first_octave", &f->sift_first_octave));
  BUNDLE_RETURN_IF_ERROR(s.Get("sift_oversample", &f->sift_oversample));
  BUNDLE_RETURN_IF_ERROR(s.Get("orb_num_levels", &f->orb_num_levels));
  BUNDLE_RETURN_IF_ERROR(s.Get("orb_scale_factor", &f->orb_scale_factor));
  BUNDLE_RETURN_IF_ERROR(s.Get("orb_fast_threshold", &f->orb_fast_threshold));
  BUNDLE_RETURN_IF_ERROR(s.Get("orb_oversample", &f->orb_oversample));
  BUNDLE_RETURN_IF_ERROR(s.Get("depth_radius", &f->depth_radius));
  return s.Get("mask_margin", &f->mask_margin);
}

Status ReadMatching(const ConfigSection& s, MatchingOptions* m) {
  BUNDLE_RETURN_IF_ERROR(s.Get("ratio", &m->ratio));
  BUNDLE_RETURN_IF_ERROR(s.Get("mutual", &m->mutual));
  BUNDLE_RETURN_IF_ERROR(s.Get("max_num_matches", &m->max_num_matches));
  BUNDLE_RETURN_IF_ERROR(GetNamed(
      s, "hamming_index", "lsh, linear",
      [](const std::string& t, HammingIndex* v) {
        return ParseHammingIndex(t, v);
      },
      &m->hamming_index));
  BUNDLE_RETURN_IF_ERROR(s.Get("lsh_table_number", &m->lsh_table_number));
  BUNDLE_RETURN_IF_ERROR(s.Get("lsh_key_size", &m->lsh_key_size));
  return s.Get("lsh_multi_probe_level", &m->lsh_multi_probe_level);
}

Status ReadFilters(const ConfigSection& s, FilterOptions* f) {
  BUNDLE_RETURN_IF_ERROR(s.Get("kabsch_max_residual", &f->kabsch_max_residual));
  BUNDLE_RETURN_IF_ERROR(s.Get("ransac_confidence", &f->ransac_confidence));
  BUNDLE_RETURN_IF_ERROR(
      s.Get("ransac_max_iterations", &f->ransac_max_iterations));
  if (s.Has("ransac_seed")) {
    int64_t seed = 0;
    BUNDLE_RETURN_IF_ERROR(s.Get("ransac_seed", &seed));
    if (seed < 0) {
      return InvalidArgument(s.Key("ransac_seed") + " = " +
                             std::to_string(seed) + "; must be >= 0 (" +
                             s.config()->Origin(s.Key("ransac_seed")) + ")");
    }
    f->ransac_seed = static_cast<uint64_t>(seed);
  }
  BUNDLE_RETURN_IF_ERROR(s.Get("min_num_matches", &f->min_num_matches));
  BUNDLE_RETURN_IF_ERROR(s.Get("max_condition_ratio", &f->max_condition_ratio));
  BUNDLE_RETURN_IF_ERROR(s.Get("min_surface_area", &f->min_surface_area));
  BUNDLE_RETURN_IF_ERROR(s.Get("dense_verification", &f->dense_verification));
  BUNDLE_RETURN_IF_ERROR(s.Get("dense_max_distance", &f->dense_max_distance));
  BUNDLE_RETURN_IF_ERROR(
      s.Get("dense_min_normal_dot", &f->dense_min_normal_dot));
  BUNDLE_RETURN_IF_ERROR(
      s.Get("dense_max_color_diff", &f->dense_max_color_diff));
  BUNDLE_RETURN_IF_ERROR(s.Get("dense_max_error", &f->dense_max_error));
  BUNDLE_RETURN_IF_ERROR(
      s.Get("dense_min_valid_fraction", &f->dense_min_valid_fraction));
  return s.Get("dense_max_free_space_fraction",
               &f->dense_max_free_space_fraction);
}

}  // namespace

Status ReadFrontEndConfig(Config* config, FrontEndOptions* options) {
  BUNDLE_RETURN_IF_ERROR(
      ReadFrames(config->Section("frames"), &options->frames));
  BUNDLE_RETURN_IF_ERROR(
      ReadFeatures(config->Section("features"), &options->features));
  BUNDLE_RETURN_IF_ERROR(
      ReadMatching(config->Section("matching"), &options->matching));
  return ReadFilters(config->Section("filters"), &options->filters);
}

}  // namespace bundle
