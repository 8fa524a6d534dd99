#include "libbundle/registration/icp_options.h"

#include <cmath>

#include "libbundle/util/validation.h"

namespace bundle {
namespace {

// The checks of Validate by group, in the order the fields are declared (the
// first violated one is reported); keys are relative to IcpOptions.
bool ValidateLevels(const IcpOptions& o, std::string* error) {
  if (o.num_levels < 1) {
    return ValidationError(error, "num_levels", o.num_levels, "must be >= 1");
  }
  if (static_cast<int>(o.iterations_per_level.size()) != o.num_levels) {
    return ValidationError(
        error, "iterations_per_level.size()", o.iterations_per_level.size(),
        "must equal num_levels = " + std::to_string(o.num_levels));
  }
  for (size_t i = 0; i < o.iterations_per_level.size(); ++i) {
    if (o.iterations_per_level[i] < 0) {
      return ValidationError(error,
                             "iterations_per_level[" + std::to_string(i) + "]",
                             o.iterations_per_level[i], "must be >= 0");
    }
  }
  return true;
}

bool ValidateSampling(const IcpOptions& o, std::string* error) {
  if (o.num_samples <= 0) {
    return ValidationError(error, "num_samples", o.num_samples, "must be > 0");
  }
  if (o.normal_space_bins <= 0) {
    return ValidationError(error, "normal_space_bins", o.normal_space_bins,
                           "must be > 0");
  }
  return true;
}

bool ValidateRejection(const IcpOptions& o, std::string* error) {
  if (!(o.max_distance > 0)) {
    return ValidationError(error, "max_distance", o.max_distance,
                           "must be > 0");
  }
  if (!(o.max_normal_angle_deg > 0 && o.max_normal_angle_deg <= 180)) {
    return ValidationError(error, "max_normal_angle_deg",
                           o.max_normal_angle_deg, "must be in (0, 180]");
  }
  if (!(o.max_color_difference > 0)) {
    return ValidationError(error, "max_color_difference",
                           o.max_color_difference,
                           "must be > 0 (>= 1 disables)");
  }
  if (o.border_pixels < 0) {
    return ValidationError(error, "border_pixels", o.border_pixels,
                           "must be >= 0");
  }
  if (!(o.median_rejection_factor == 0 || o.median_rejection_factor >= 1)) {
    return ValidationError(error, "median_rejection_factor",
                           o.median_rejection_factor,
                           "must be 0 (off) or >= 1");
  }
  return true;
}

bool ValidateColor(const IcpOptions& o, std::string* error) {
  if (!(o.color_weight >= 0) || !std::isfinite(o.color_weight)) {
    return ValidationError(error, "color_weight", o.color_weight,
                           "must be >= 0");
  }
  if (o.color_weight > 0 && o.metric != IcpMetric::kPointToPlane &&
      o.metric != IcpMetric::kSymmetric) {
    return ValidationError(
        error, "color_weight", o.color_weight,
        std::string("needs metric point_to_plane or symmetric, not ") +
            IcpMetricName(o.metric));
  }
  if (o.color_weight > 0 && o.association != IcpAssociation::kProjective) {
    return ValidationError(error, "color_weight", o.color_weight,
                           std::string("needs association projective, not ") +
                               IcpAssociationName(o.association));
  }
  return true;
}

bool ValidateSteps(const IcpOptions& o, std::string* error) {
  if (o.lm_steps_per_iteration < 1) {
    return ValidationError(error, "lm_steps_per_iteration",
                           o.lm_steps_per_iteration, "must be >= 1");
  }
  if (!(o.lm_initial_lambda > 0)) {
    return ValidationError(error, "lm_initial_lambda", o.lm_initial_lambda,
                           "must be > 0");
  }
  if (!(o.min_rotation_step >= 0)) {
    return ValidationError(error, "min_rotation_step", o.min_rotation_step,
                           "must be >= 0");
  }
  if (!(o.min_translation_step >= 0)) {
    return ValidationError(error, "min_translation_step",
                           o.min_translation_step, "must be >= 0");
  }
  if (!(o.degenerate_eigenvalue_ratio >= 0 &&
        o.degenerate_eigenvalue_ratio < 1)) {
    return ValidationError(error, "degenerate_eigenvalue_ratio",
                           o.degenerate_eigenvalue_ratio, "must be in [0, 1)");
  }
  if (o.min_inliers < 3) {
    return ValidationError(error, "min_inliers", o.min_inliers, "must be >= 3");
  }
  return true;
}

}  // namespace

const char* IcpSamplingName(IcpSampling sampling) {
  return EnumToName(kIcpSamplingNames, sampling);
}

const char* IcpAssociationName(IcpAssociation association) {
  return EnumToName(kIcpAssociationNames, association);
}

const char* IcpMetricName(IcpMetric metric) {
  return EnumToName(kIcpMetricNames, metric);
}

bool IcpSamplingFromString(const std::string& name, IcpSampling* sampling) {
  return EnumFromName(kIcpSamplingNames, name, sampling);
}

bool IcpAssociationFromString(const std::string& name,
                              IcpAssociation* association) {
  return EnumFromName(kIcpAssociationNames, name, association);
}

bool IcpMetricFromString(const std::string& name, IcpMetric* metric) {
  return EnumFromName(kIcpMetricNames, name, metric);
}

bool IcpOptions::Validate(std::string* error) const {
  return ValidateLevels(*this, error) && ValidateSampling(*this, error) &&
         ValidateRejection(*this, error) && ValidateColor(*this, error) &&
         ValidateSteps(*this, error);
}

}  // namespace bundle
