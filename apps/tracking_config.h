// Config -> TrackerOptions / IcpOptions: the tracking: section of
// configs/default.yaml, read by `bundlekit track` and by any command that
// runs ICP (the bundler's fallback can reuse ReadIcpConfig on its own
// section). Keys map one-to-one to the options fields (STYLE.md):
//   tracking.mode                 <-> TrackerOptions::mode
//   tracking.icp.metric           <-> TrackerOptions::icp.metric (IcpOptions)
//   tracking.depth.min_depth      <-> TrackerOptions::depth.min_depth
//   tracking.raycast.min_weight   <-> TrackerOptions::raycast.min_weight
// The tracker's TSDF is the tsdf: section (ReadWholeConfig reads it); the
// thread counts are not config keys (the command's --threads sets them).
// Absent keys keep the in-class defaults. The keys are the field lists of
// apps/option_fields.h.
#ifndef APPS_TRACKING_CONFIG_H_
#define APPS_TRACKING_CONFIG_H_

#include "libbundle/io/config.h"
#include "libbundle/registration/icp_options.h"
#include "libbundle/tracking/tracker.h"
#include "libbundle/util/status.h"

namespace bundle {

// Reads every IcpOptions key present under `section` (e.g. "tracking.icp"):
// num_levels, iterations_per_level, sampling (all | uniform | random |
// normal_space | stable), num_samples, normal_space_bins, random_seed,
// association (projective | nearest_neighbor), metric (point_to_point |
// point_to_plane | point_to_plane_lm | symmetric), point_to_point_on_surface,
// max_distance, max_normal_angle_deg, max_color_difference, border_pixels,
// median_rejection_factor, color_weight, lm_steps_per_iteration,
// lm_initial_lambda, min_rotation_step, min_translation_step,
// degenerate_eigenvalue_ratio, min_inliers. Type errors and unknown enum
// names are InvalidArgument naming the key, its origin and the allowed
// values; values are not validated here (IcpOptions::Validate).
Status ReadIcpConfig(const ConfigSection& section, IcpOptions* options);

// Reads the tracking: section (tracking.mode: frame_to_frame |
// frame_to_model, downsample_levels, constant_velocity, max_translation,
// max_rotation_deg, max_consecutive_lost, depth.*, raycast.*, icp.*) into
// *options; same error rules. Unknown keys are left for
// Config::CheckAllConsumed.
Status ReadTrackingConfig(Config* config, TrackerOptions* options);

}  // namespace bundle

#endif  // APPS_TRACKING_CONFIG_H_
