#include "libbundle/bundling/bundling_options.h"

#include <cmath>

#include "libbundle/util/string_util.h"
#include "libbundle/util/validation.h"

namespace bundle {
namespace {

// Re-roots a child's message ("solver.x = ..." -> "local.solver.x = ...").
bool Child(bool ok, const std::string& child_prefix,
           const std::string& new_prefix, std::string* error) {
  if (ok) return true;
  if (error != nullptr && error->rfind(child_prefix, 0) == 0) {
    *error = new_prefix + error->substr(child_prefix.size());
  } else if (error != nullptr) {
    *error = new_prefix + *error;
  }
  return false;
}

// The range checks every field here needs; each names `key` on failure.
bool Positive(double value, const std::string& key, std::string* error) {
  return value > 0.0 || ValidationError(error, key, value, "must be > 0");
}
bool AtLeast(int value, int minimum, const std::string& key,
             std::string* error) {
  return value >= minimum ||
         ValidationError(error, key, value,
                         "must be >= " + std::to_string(minimum));
}
bool Fraction(double value, const std::string& key, std::string* error) {
  return (value >= 0.0 && value <= 1.0) ||
         ValidationError(error, key, value, "must be in [0, 1]");
}

bool ValidateSchedule(const std::vector<double>& schedule,
                      const std::string& key, std::string* error) {
  for (double w : schedule) {
    if (!(w >= 0.0) || !std::isfinite(w)) {
      return Fail(error, key + " has " + FormatDouble(w, 6) +
                             "; every entry must be >= 0 and finite");
    }
  }
  return true;
}

// A level's solver and terms, keys relative to the level ("solver.x",
// "sparse_weight").
bool ValidateTermsAndSolver(const SolverOptions& solver,
                            const BundleTermOptions& terms,
                            std::string* error) {
  std::string e;
  if (!solver.Validate(&e)) return Fail(error, e);
  // The levels solve on the bundler's threads (bundling.num_threads,
  // --threads); a level's own count would be overwritten, so it is refused.
  if (solver.num_threads != 0) {
    return ValidationError(error, "solver.num_threads", solver.num_threads,
                           "must be 0: the bundling levels solve on "
                           "bundling.num_threads threads (--threads)");
  }
  if (!Child(terms.Validate(&e), "bundle.", "", &e)) return Fail(error, e);
  return true;
}

// Gauss-Newton + PCG with `steps` GN steps of at most `pcg_iterations`
// PCG iterations; dense depth weight 1, no colour, every second pixel.
void SetLevelDefaults(int steps, int pcg_iterations, SolverOptions* solver,
                      BundleTermOptions* terms) {
  solver->type = SolverType::kGaussNewton;
  solver->linear = LinearSolverType::kPcg;
  solver->max_iterations = steps;
  solver->pcg_max_iterations = pcg_iterations;
  terms->depth_weight = 1.0;
  terms->color_weight = 0.0;
  terms->dense_pixel_stride = 2;
}

}  // namespace

bool LevelOptions::Validate(std::string* error) const {
  return ValidateTermsAndSolver(solver, terms, error) &&
         ValidateSchedule(depth_weight_schedule, "depth_weight_schedule",
                          error) &&
         ValidateSchedule(color_weight_schedule, "color_weight_schedule",
                          error) &&
         Positive(max_residual, "max_residual", error) &&
         AtLeast(max_outlier_rounds, 0, "max_outlier_rounds", error);
}

bool RefineOptions::Validate(std::string* error) const {
  if (!ValidateTermsAndSolver(solver, terms, error) ||
      !AtLeast(max_neighbor_offset, 0, "max_neighbor_offset", error)) {
    return false;
  }
  if (!(max_view_angle_deg > 0.0 && max_view_angle_deg <= 180.0)) {
    return ValidationError(error, "max_view_angle_deg", max_view_angle_deg,
                           "must be in (0, 180]");
  }
  for (size_t k = 0; k < dense_level_widths.size(); ++k) {
    const int width = dense_level_widths[k];
    const int previous = k == 0 ? 2 : dense_level_widths[k - 1];
    if (width <= previous) {
      return ValidationError(
          error, "dense_level_widths[" + std::to_string(k) + "]", width,
          k == 0 ? "must be >= 3"
                 : "must be larger than the level before (" +
                       std::to_string(previous) + ")");
    }
  }
  for (size_t k = 0; k < dense_level_strides.size(); ++k) {
    if (dense_level_strides[k] < 1) {
      return ValidationError(error,
                             "dense_level_strides[" + std::to_string(k) + "]",
                             dense_level_strides[k], "must be >= 1");
    }
  }
  return Fraction(min_valid_fraction, "min_valid_fraction", error) &&
         Positive(max_pose_change, "max_pose_change", error) &&
         AtLeast(term_weight_passes, 1, "term_weight_passes", error);
}

BundlingOptions::BundlingOptions() {
  SetLevelDefaults(2, 100, &local.solver, &local.terms);
  SetLevelDefaults(3, 150, &global.solver, &global.terms);
  SetLevelDefaults(10, 150, &refine.solver, &refine.terms);
  // The refinement (issue 15): until the relative cost change is below
  // 1e-4; noise-aware keypoints and each term normalised by its row count,
  // weights 1 / sigma^2 of one row with sigma each term's measured noise
  // (estimate_term_weights) times a factor: keypoints 0.5, point-to-plane 1,
  // intensity 3, chosen on a 0.1-0.3-1-3-10 grid over TUM fr1/xyz 300 and
  // the synthetic hand-held loop, sweep and fast (ATE mm 10.62 / 0.240 /
  // 0.154 / 0.284; the fixed 1 / sigma^2 of 1 keypoint sigma, 3.2 mm and
  // 0.032: 11.87 / 0.235 / 0.150 / 0.273; factors 1, 1, 1: 11.64 / 0.457 /
  // 0.187 / 0.281); a 2 cm association gate (the poses are within
  // millimetres here; 0.15 m is verification's).
  refine.solver.function_tolerance = 1e-4;
  refine.terms.normalize_terms = true;
  refine.terms.sparse_noise_aware = true;
  refine.estimate_term_weights = true;
  refine.terms.sparse_weight = 0.5;
  refine.terms.depth_weight = 1.0;
  refine.terms.color_weight = 3.0;
  refine.terms.dense.photometric_signal = PhotometricSignal::kIntensity;
  refine.terms.dense.max_distance = 0.02;
  icp.num_levels = 2;
  icp.iterations_per_level = {10, 10};
  icp.num_threads = 1;
}

bool BundlingOptions::Validate(std::string* error) const {
  if (!front_end.Validate(error)) return false;
  if (!AtLeast(chunk_size, 2, "bundling.chunk_size", error)) return false;
  if (chunk_overlap < 1 || chunk_overlap >= chunk_size) {
    return ValidationError(error, "bundling.chunk_overlap", chunk_overlap,
                           "must be in [1, chunk_size - 1] (chunk_size = " +
                               std::to_string(chunk_size) + ")");
  }
  if (!AtLeast(keyframe_max_features, 1, "bundling.keyframe_max_features",
               error) ||
      !AtLeast(min_frame_keypoints, 0, "bundling.min_frame_keypoints", error) ||
      !Fraction(min_frame_valid_depth_fraction,
                "bundling.min_frame_valid_depth_fraction", error) ||
      !Positive(verify_max_error, "bundling.verify_max_error", error) ||
      !Fraction(verify_min_valid_fraction, "bundling.verify_min_valid_fraction",
                error) ||
      !AtLeast(global_max_candidates, 0, "bundling.global_max_candidates",
               error) ||
      !Positive(global_candidate_angle_deg,
                "bundling.global_candidate_angle_deg", error) ||
      !AtLeast(global_chain_link_points, 3, "bundling.global_chain_link_points",
               error) ||
      !AtLeast(icp_correspondences, 3, "bundling.icp_correspondences", error) ||
      !Positive(icp_verify_max_translation,
                "bundling.icp_verify_max_translation", error) ||
      !Positive(icp_verify_max_rotation_deg,
                "bundling.icp_verify_max_rotation_deg", error)) {
    return false;
  }
  std::string level_error;
  if (!ValidateChild(icp.Validate(&level_error), "bundling.icp.", level_error,
                     error)) {
    return false;
  }
  if (!ValidateChild(local.Validate(&level_error), "local.", level_error,
                     error) ||
      !ValidateChild(global.Validate(&level_error), "global.", level_error,
                     error) ||
      !ValidateChild(refine.Validate(&level_error), "refine.", level_error,
                     error)) {
    return false;
  }
  const int cache_width = front_end.frames.dense.width;
  if (!refine.dense_level_widths.empty() &&
      refine.dense_level_widths[0] != cache_width) {
    return ValidationError(
        error, "refine.dense_level_widths[0]", refine.dense_level_widths[0],
        "must be frames.dense.width (" + std::to_string(cache_width) + ")");
  }
  return true;
}

}  // namespace bundle
