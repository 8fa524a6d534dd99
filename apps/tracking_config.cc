#include "apps/tracking_config.h"

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

namespace bundle {
namespace {

// The (name, value) choices of an enum whose names come from `name_of`.
template <typename Enum, typename NameOf>
std::vector<std::pair<std::string, Enum>> Choices(
    std::initializer_list<Enum> values, NameOf name_of) {
  std::vector<std::pair<std::string, Enum>> choices;
  for (Enum value : values) choices.emplace_back(name_of(value), value);
  return choices;
}

Status ReadDepthFilter(const ConfigSection& d, DepthFilterOptions* depth) {
  BUNDLE_RETURN_IF_ERROR(d.Get("min_depth", &depth->min_depth));
  BUNDLE_RETURN_IF_ERROR(d.Get("max_depth", &depth->max_depth));
  BUNDLE_RETURN_IF_ERROR(d.Get("bilateral", &depth->bilateral));
  BUNDLE_RETURN_IF_ERROR(
      d.Get("bilateral_sigma_space", &depth->bilateral_sigma_space));
  BUNDLE_RETURN_IF_ERROR(
      d.Get("bilateral_sigma_depth", &depth->bilateral_sigma_depth));
  BUNDLE_RETURN_IF_ERROR(d.Get("bilateral_radius", &depth->bilateral_radius));
  BUNDLE_RETURN_IF_ERROR(d.Get("erosion_radius", &depth->erosion_radius));
  BUNDLE_RETURN_IF_ERROR(
      d.Get("erosion_depth_threshold", &depth->erosion_depth_threshold));
  return d.Get("erosion_max_fraction", &depth->erosion_max_fraction);
}

Status ReadRaycast(const ConfigSection& r, RaycastOptions* raycast) {
  BUNDLE_RETURN_IF_ERROR(r.Get("min_depth", &raycast->min_depth));
  BUNDLE_RETURN_IF_ERROR(r.Get("max_depth", &raycast->max_depth));
  BUNDLE_RETURN_IF_ERROR(r.Get("min_weight", &raycast->min_weight));
  return r.Get("step_factor", &raycast->step_factor);
}

}  // namespace

Status ReadIcpConfig(const ConfigSection& s, IcpOptions* icp) {
  BUNDLE_RETURN_IF_ERROR(s.Get("num_levels", &icp->num_levels));
  BUNDLE_RETURN_IF_ERROR(
      s.Get("iterations_per_level", &icp->iterations_per_level));
  BUNDLE_RETURN_IF_ERROR(s.GetEnum(
      "sampling", &icp->sampling,
      Choices({IcpSampling::kAll, IcpSampling::kUniform, IcpSampling::kRandom,
               IcpSampling::kNormalSpace, IcpSampling::kStable},
              IcpSamplingName)));
  BUNDLE_RETURN_IF_ERROR(s.Get("num_samples", &icp->num_samples));
  BUNDLE_RETURN_IF_ERROR(s.Get("normal_space_bins", &icp->normal_space_bins));
  if (s.Has("random_seed")) {
    int64_t seed = 0;
    BUNDLE_RETURN_IF_ERROR(s.Get("random_seed", &seed));
    if (seed < 0 || seed > static_cast<int64_t>(UINT32_MAX)) {
      return InvalidArgument(s.Key("random_seed") + " = " +
                             std::to_string(seed) + "; must be in [0, " +
                             std::to_string(UINT32_MAX) + "] (" +
                             s.config()->Origin(s.Key("random_seed")) + ")");
    }
    icp->random_seed = static_cast<uint32_t>(seed);
  }
  BUNDLE_RETURN_IF_ERROR(s.GetEnum(
      "association", &icp->association,
      Choices({IcpAssociation::kProjective, IcpAssociation::kNearestNeighbor},
              IcpAssociationName)));
  BUNDLE_RETURN_IF_ERROR(
      s.GetEnum("metric", &icp->metric,
                Choices({IcpMetric::kPointToPoint, IcpMetric::kPointToPlane,
                         IcpMetric::kPointToPlaneLm, IcpMetric::kSymmetric},
                        IcpMetricName)));
  BUNDLE_RETURN_IF_ERROR(
      s.Get("point_to_point_on_surface", &icp->point_to_point_on_surface));
  BUNDLE_RETURN_IF_ERROR(s.Get("max_distance", &icp->max_distance));
  BUNDLE_RETURN_IF_ERROR(
      s.Get("max_normal_angle_deg", &icp->max_normal_angle_deg));
  BUNDLE_RETURN_IF_ERROR(
      s.Get("max_color_difference", &icp->max_color_difference));
  BUNDLE_RETURN_IF_ERROR(s.Get("border_pixels", &icp->border_pixels));
  BUNDLE_RETURN_IF_ERROR(
      s.Get("median_rejection_factor", &icp->median_rejection_factor));
  BUNDLE_RETURN_IF_ERROR(s.Get("color_weight", &icp->color_weight));
  BUNDLE_RETURN_IF_ERROR(
      s.Get("lm_steps_per_iteration", &icp->lm_steps_per_iteration));
  BUNDLE_RETURN_IF_ERROR(s.Get("lm_initial_lambda", &icp->lm_initial_lambda));
  BUNDLE_RETURN_IF_ERROR(s.Get("min_rotation_step", &icp->min_rotation_step));
  BUNDLE_RETURN_IF_ERROR(
      s.Get("min_translation_step", &icp->min_translation_step));
  BUNDLE_RETURN_IF_ERROR(
      s.Get("degenerate_eigenvalue_ratio", &icp->degenerate_eigenvalue_ratio));
  return s.Get("min_inliers", &icp->min_inliers);
}

Status ReadTrackingConfig(Config* config, TrackerOptions* options) {
  const ConfigSection s = config->Section("tracking");
  BUNDLE_RETURN_IF_ERROR(s.GetEnum(
      "mode", &options->mode,
      Choices({TrackingMode::kFrameToFrame, TrackingMode::kFrameToModel},
              TrackingModeName)));
  BUNDLE_RETURN_IF_ERROR(
      s.Get("downsample_levels", &options->downsample_levels));
  BUNDLE_RETURN_IF_ERROR(
      s.Get("constant_velocity", &options->constant_velocity));
  BUNDLE_RETURN_IF_ERROR(s.Get("max_translation", &options->max_translation));
  BUNDLE_RETURN_IF_ERROR(s.Get("max_rotation_deg", &options->max_rotation_deg));
  BUNDLE_RETURN_IF_ERROR(
      s.Get("max_consecutive_lost", &options->max_consecutive_lost));
  BUNDLE_RETURN_IF_ERROR(ReadDepthFilter(s.Section("depth"), &options->depth));
  BUNDLE_RETURN_IF_ERROR(ReadRaycast(s.Section("raycast"), &options->raycast));
  return ReadIcpConfig(s.Section("icp"), &options->icp);
}

}  // namespace bundle
