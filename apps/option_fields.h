// The field list of every options struct a bundlekit config sets: each key
// once, with its field, its allowed values and a one-line doc
// (libbundle/io/config_fields.h walks these lists to read a config, to
// write configs/default.yaml and `bundlekit config --dump`, and to answer
// `bundlekit config --explain KEY`). Adding an option is one line here plus
// its use. Keys map one-to-one to fields, e.g. tsdf.voxel_size <->
// TsdfOptions::voxel_size; the exceptions are said where they are.
//
// The docs are configs/default.yaml's comments: BundleFusion's values (Dai
// et al. 2017, the s_* names of its GlobalAppState) unless a doc says
// otherwise.
#ifndef APPS_OPTION_FIELDS_H_
#define APPS_OPTION_FIELDS_H_

#include <string>

#include "apps/pipeline_config.h"
#include "libbundle/correspondences/front_end.h"
#include "libbundle/io/config_fields.h"
#include "libbundle/registration/icp_options.h"
#include "libbundle/synth/sensor_model.h"
#include "libbundle/tracking/tracker.h"
#include "libbundle/util/parallel_for.h"
#include "solvers/solver_options.h"

namespace bundle {

// The range of a thread-count key (parallel_for.h).
inline bool CheckThreads(const std::string& key, const int& value,
                         std::string* error) {
  return ValidateNumThreads(key, value, error);
}

// threads_doc: the doc of solver.num_threads (a bundling level's differs).
template <typename V>
void VisitFields(SolverOptions& o, V& v,
                 const char* threads_doc = "0 = all (--threads wins)") {
  v.Enum("type", &o.type, kSolverTypeNames, "the minimiser");
  v.Enum("linear", &o.linear, kLinearSolverTypeNames,
         "linear solver of gauss_newton / levenberg_marquardt");
  v.Field("max_iterations", &o.max_iterations,
          "outer iterations (GN/LM steps incl. rejected ones)");
  v.Field("function_tolerance", &o.function_tolerance,
          "stop when |dcost| <= this x cost");
  v.Field("gradient_tolerance", &o.gradient_tolerance,
          "stop when max |gradient| <= this");
  v.Field("parameter_tolerance", &o.parameter_tolerance,
          "stop when |step| <= this x (|x| + this)");
  v.Field("pcg_max_iterations", &o.pcg_max_iterations,
          "PCG iterations per linear solve");
  v.Field("pcg_relative_tolerance", &o.pcg_relative_tolerance,
          "PCG relative residual tolerance");
  v.Field("pcg_matrix_free", &o.pcg_matrix_free,
          "PCG on J^T (J p) instead of the assembled J^T J");
  v.Field("lm_initial_lambda", &o.lm_initial_lambda,
          "initial damping of (H + lambda D)");
  v.Field("lm_min_diagonal", &o.lm_min_diagonal, "D = diag(H) clamped below");
  v.Field("lm_max_diagonal", &o.lm_max_diagonal, "and above");
  v.Field("lm_min_relative_decrease", &o.lm_min_relative_decrease,
          "steps with a smaller gain ratio are rejected");
  v.Enum("lm_scaling", &o.lm_scaling, kLmScalingNames,
         "D of (H + lambda D); the dogleg's trust-region norm");
  v.Enum("lm_damping_update", &o.lm_damping_update, kLmDampingUpdateNames,
         "how lambda changes after a step");
  v.Field("lm_geodesic_acceleration", &o.lm_geodesic_acceleration,
          "geodesic acceleration (Transtrum & Sethna 2012)");
  v.Field("lm_geodesic_max_ratio", &o.lm_geodesic_max_ratio,
          "reject steps with 2|a|/|v| above this");
  v.Field("lm_geodesic_step", &o.lm_geodesic_step,
          "relative finite-difference length of r_vv");
  v.Field("lm_reject_evaporating_steps", &o.lm_reject_evaporating_steps,
          "reject steps after which a parameter no longer moves r");
  v.Enum("trust_region", &o.trust_region, kTrustRegionNames,
         "levenberg_marquardt: damped steps or Powell's dogleg");
  v.Field("trust_region_initial_radius", &o.trust_region_initial_radius,
          "dogleg: initial radius (D-scaled norm)");
  v.Enum("line_search", &o.line_search, kLineSearchTypeNames,
         "gradient_descent, newton, bfgs: Armijo or strong Wolfe");
  v.Field("line_search_sufficient_decrease", &o.line_search_sufficient_decrease,
          "c1");
  v.Field("line_search_curvature", &o.line_search_curvature, "c2 (Wolfe)");
  v.Field("line_search_max_steps", &o.line_search_max_steps,
          "trial points per search");
  v.Field("lbfgs_memory", &o.lbfgs_memory, "L-BFGS correction pairs kept");
  v.Field("lbfgs_armijo", &o.lbfgs_armijo,
          "L-BFGS Armijo sufficient-decrease constant");
  v.Field("lbfgs_max_line_search_steps", &o.lbfgs_max_line_search_steps,
          "L-BFGS step halvings per line search");
  v.Enum("robust", &o.robust, kRobustStrategyNames,
         "robust losses in gauss_newton / levenberg_marquardt");
  v.Custom("loss",
           CustomField{{"problem", "l2", "huber", "cauchy", "tukey"},
                       [&o] {
                         return std::string(o.override_loss
                                                ? LossTypeName(o.loss.type)
                                                : "problem");
                       },
                       [&o](const std::string& name) {
                         o.override_loss = name != "problem";
                         if (o.override_loss) ParseLossType(name, &o.loss.type);
                       }},
           "loss of every residual block; problem: each block's own");
  v.Field("loss_scale", &o.loss.scale, "scale of solver.loss");
  v.Field("num_threads", &o.num_threads, threads_doc,
          FieldCheck<int>(CheckThreads));
  v.Enum("ceres_minimizer", &o.ceres_minimizer, kCeresMinimizerNames,
         "Ceres backend: minimiser");
  v.Enum("ceres_linear_solver", &o.ceres_linear_solver, kCeresLinearSolverNames,
         "Ceres backend: linear solver");
}

template <typename V>
void VisitFields(DepthFilterOptions& o, V& v) {
  v.Field("min_depth", &o.min_depth,
          "m; closer readings are invalid (s_sensorDepthMin)");
  v.Field("max_depth", &o.max_depth,
          "m; farther readings are invalid (s_sensorDepthMax)");
  v.Field("bilateral", &o.bilateral,
          "edge-preserving depth smoothing (s_depthFilter)");
  v.Field("bilateral_sigma_space", &o.bilateral_sigma_space,
          "pixels (s_depthSigmaD)");
  v.Field("bilateral_sigma_depth", &o.bilateral_sigma_depth,
          "m (s_depthSigmaR)");
  v.Field("bilateral_radius", &o.bilateral_radius,
          "pixels; BundleFusion's GPU window is 2 * sigma = 10");
  v.Field("erosion_radius", &o.erosion_radius,
          "pixels; 0 disables erosion at depth discontinuities");
  v.Field("erosion_depth_threshold", &o.erosion_depth_threshold,
          "m; a neighbour farther than this is a jump");
  v.Field("erosion_max_fraction", &o.erosion_max_fraction,
          "invalidate when more of the window jumps");
}

template <typename V>
void VisitFields(FrameOptions& o, V& v) {
  v.Field("undistort", &o.undistort,
          "resample distorted images into their pinhole camera");
  v.Field("depth_distorted", &o.depth_distorted,
          "depth on the raw colour grid (TUM/OpenNI); false: on the pinhole "
          "grid (synthetic)");
  v.Field("pyramid_levels", &o.pyramid_levels,
          "levels of the intensity/depth pyramids (1 = none)");
  v.Section("depth", "DepthFilterOptions",
            [&](V& s) { VisitFields(o.depth, s); });
  v.Section("dense", "DenseCacheOptions: the downsampled dense cache",
            [&](V& s) {
              s.Field("width", &o.dense.width,
                      "pixels (s_downsampledWidth; 160 selectable)");
              s.Field("height", &o.dense.height,
                      "pixels (s_downsampledHeight; 120 selectable)");
              s.Field("intensity_blur_sigma", &o.dense.intensity_blur_sigma,
                      "full-res pixels, blur before downsampling");
              s.Field("max_normal_depth_jump", &o.dense.max_normal_depth_jump,
                      "m per m of depth; larger = discontinuity");
            });
  v.Section(
      "depth_timing",
      "DepthTimingOptions: depth taken apart from colour (TUM fr1: 8-17 ms)",
      [&](V& s) {
        DepthTimingOptions& t = o.depth_timing;
        s.Field("compensate", &t.compensate,
                "move keypoints' depth and the dense cache to the colour "
                "time (bundler: chunk poses); fusion: each depth at its own "
                "time (final poses)");
        s.Field("max_offset_s", &t.max_offset_s,
                "s; larger depth/colour offsets are left alone");
        s.Field("min_offset_s", &t.min_offset_s,
                "s; smaller ones are not worth it");
        s.Field("max_neighbor_dt_s", &t.max_neighbor_dt_s,
                "s; motion only from neighbour poses this close in time");
        s.Field("max_depth_jump", &t.max_depth_jump,
                "m per m; dense warp blends depth only below this jump");
        s.Field("min_ray_normal_cos", &t.min_ray_normal_cos,
                "keypoints: tangent-plane relift only above this ray/normal "
                "cosine");
        s.Field("offset_correction_s", &t.offset_correction_s,
                "s; added to every depth_timestamp - timestamp (the stamps' "
                "error)");
        s.Field("estimate_offset", &t.estimate_offset,
                "estimate the correction from a pilot over a few chunks and "
                "apply it where the data supports it (bundler)");
        s.Field("estimate_max_correction_s", &t.estimate_max_correction_s,
                "s; the pilot's grid reaches this far either side");
        s.Field("estimate_step_s", &t.estimate_step_s,
                "s; spacing of the pilot's grid");
        s.Field("estimate_pilot_chunks", &t.estimate_pilot_chunks,
                "evenly spaced chunks the pilot matches (all if fewer)");
        s.Field("estimate_min_correction_s", &t.estimate_min_correction_s,
                "s; smaller estimates are not applied (the estimator's bias)");
      });
}

template <typename V>
void VisitFields(FeatureOptions& o, V& v) {
  v.Enum("type", &o.type, kFeatureTypeNames, "keypoint detector");
  v.Field("max_num_features", &o.max_num_features,
          "keys per frame with valid depth, strongest first");
  v.Field("sift_octave_layers", &o.sift_octave_layers,
          "OpenCV SIFT defaults (Lowe 2004)");
  v.Field("sift_contrast_threshold", &o.sift_contrast_threshold,
          "SIFT: weaker DoG extrema are dropped");
  v.Field("sift_edge_threshold", &o.sift_edge_threshold,
          "SIFT: edge-like extrema (curvature ratio) are dropped");
  v.Field("sift_sigma", &o.sift_sigma, "SIFT: blur of the base image");
  v.Field("sift_first_octave", &o.sift_first_octave,
          "-1: scale space from the image doubled (Lowe); 0: from the image "
          "itself (a quarter of the cost, no keys below ~1.6 px scale)");
  v.Field("sift_oversample", &o.sift_oversample,
          "describe only the strongest this many x max_num_features "
          "detections; 0 = describe all");
  v.Field("orb_num_levels", &o.orb_num_levels,
          "ORB (Rublee et al. 2011), OpenCV defaults");
  v.Field("orb_scale_factor", &o.orb_scale_factor,
          "ORB: scale between pyramid levels");
  v.Field("orb_fast_threshold", &o.orb_fast_threshold,
          "ORB: FAST corner threshold (grey levels)");
  v.Field("orb_oversample", &o.orb_oversample,
          "detect this many x max_num_features, then filter");
  v.Field("depth_radius", &o.depth_radius,
          "pixels; > 0 lifts keys with a window median depth");
  v.Field("mask_margin", &o.mask_margin,
          "pixels; keys this far inside the undistorted image's valid area");
}

template <typename V>
void VisitFields(MatchingOptions& o, V& v) {
  v.Field("ratio", &o.ratio, "Lowe's ratio test");
  v.Field("mutual", &o.mutual, "also require the reverse best match");
  v.Field("max_num_matches", &o.max_num_matches,
          "raw matches kept per pair (MAX_MATCHES_PER_IMAGE_PAIR_RAW)");
  v.Enum("hamming_index", &o.hamming_index, kHammingIndexNames,
         "ORB index: lsh (approximate, not reproducible) | linear (exact)");
  v.Field("lsh_table_number", &o.lsh_table_number, "FLANN LSH parameters");
  v.Field("lsh_key_size", &o.lsh_key_size, "bits per LSH hash key");
  v.Field("lsh_multi_probe_level", &o.lsh_multi_probe_level,
          "neighbouring buckets probed");
}

template <typename V>
void VisitFields(FilterOptions& o, V& v) {
  v.Field("kabsch_max_residual", &o.kabsch_max_residual,
          "m; max residual of an accepted set (s_maxKabschResidual2 = "
          "0.02^2)");
  v.Field("ransac_confidence", &o.ransac_confidence, "adaptive RANSAC stop");
  v.Field("ransac_max_iterations", &o.ransac_max_iterations,
          "RANSAC-Kabsch iterations at most");
  v.Field("ransac_seed", &o.ransac_seed, "mixed with the frame ids per pair");
  v.Field("min_num_matches", &o.min_num_matches,
          "s_minNumMatchesLocal / s_minNumMatchesGlobal");
  v.Field("max_condition_ratio", &o.max_condition_ratio,
          "largest / middle covariance eigenvalue");
  v.Field("min_surface_area", &o.min_surface_area,
          "m^2, in at least one frame (s_surfAreaPcaThresh)");
  v.Field("dense_verification", &o.dense_verification,
          "check each accepted pair densely (s_projCorr*)");
  v.Field("dense_max_distance", &o.dense_max_distance,
          "m (s_projCorrDistThres)");
  v.Field("dense_min_normal_dot", &o.dense_min_normal_dot,
          "(s_projCorrNormalThres)");
  v.Field("dense_max_color_diff", &o.dense_max_color_diff,
          "intensity in [0, 1] (s_projCorrColorThresh)");
  v.Field("dense_max_error", &o.dense_max_error,
          "m RMS of consistent pixels (s_verifySiftErrThresh)");
  v.Field("dense_min_valid_fraction", &o.dense_min_valid_fraction,
          "of valid pixels (s_verifySiftCorrThresh)");
  v.Field("dense_max_free_space_fraction", &o.dense_max_free_space_fraction,
          "of projected pixels landing > dense_max_distance in front of the "
          "other view's surface; 1 = off (beyond BF)");
}

template <typename V>
void VisitFields(IcpOptions& o, V& v) {
  v.Field("num_levels", &o.num_levels, "pyramid levels, coarse-to-fine");
  v.Field("iterations_per_level", &o.iterations_per_level,
          "finest level first");
  v.Enum("sampling", &o.sampling, kIcpSamplingNames, "stable: Gelfand 2003");
  v.Field("num_samples", &o.num_samples,
          "per level, for every sampling but all");
  v.Field("normal_space_bins", &o.normal_space_bins,
          "bins per quarter circle (normal_space)");
  v.Field("random_seed", &o.random_seed, "random and normal_space");
  v.Enum("association", &o.association, kIcpAssociationNames,
         "nearest_neighbor: FLANN kd-tree");
  v.Enum("metric", &o.metric, kIcpMetricNames, "symmetric: Rusinkiewicz 2019");
  v.Field("point_to_point_on_surface", &o.point_to_point_on_surface,
          "point_to_point pairs with the tangent-plane foot (Besl & McKay)");
  v.Field("max_distance", &o.max_distance, "m; farther pairs are rejected");
  v.Field("max_normal_angle_deg", &o.max_normal_angle_deg,
          "degrees; 180 disables (KinectFusion: 20)");
  v.Field("max_color_difference", &o.max_color_difference,
          "intensity in [0, 1]; >= 1 disables");
  v.Field("border_pixels", &o.border_pixels,
          "projections this close to the border are rejected (level 0)");
  v.Field("median_rejection_factor", &o.median_rejection_factor,
          "reject pairs beyond this x the median distance; 0 disables");
  v.Field("color_weight", &o.color_weight,
          "m per unit intensity of the photometric term; 0 = geometry only");
  v.Field("lm_steps_per_iteration", &o.lm_steps_per_iteration,
          "point_to_plane_lm");
  v.Field("lm_initial_lambda", &o.lm_initial_lambda,
          "point_to_plane_lm, relative to diag(H)");
  v.Field("min_rotation_step", &o.min_rotation_step,
          "rad; a smaller increment (and translation) ends a level");
  v.Field("min_translation_step", &o.min_translation_step, "m");
  v.Field("degenerate_eigenvalue_ratio", &o.degenerate_eigenvalue_ratio,
          "directions weaker than this x the strongest are not updated");
  v.Field("min_inliers", &o.min_inliers,
          "fewer pairs fail the alignment (the frame is lost)");
}

// The term keys of a level, flat in its section (local.sparse_weight, ...).
template <typename V>
void VisitTermFields(BundleTermOptions& o, V& v) {
  v.Field("sparse_weight", &o.sparse_weight, "weight of the keypoint term");
  v.Field("depth_weight", &o.depth_weight,
          "weight of the dense point-to-plane term");
  v.Field("color_weight", &o.color_weight, "weight of the dense colour term");
  v.Enum("sparse_loss", &o.sparse_loss.type, kLossTypeNames,
         "robust loss of the keypoint term");
  v.Field("sparse_loss_scale", &o.sparse_loss.scale, "m");
  v.Enum("depth_loss", &o.depth_loss.type, kLossTypeNames,
         "robust loss of the depth term");
  v.Field("depth_loss_scale", &o.depth_loss.scale, "m");
  v.Enum("color_loss", &o.color_loss.type, kLossTypeNames,
         "robust loss of the colour term");
  v.Field("color_loss_scale", &o.color_loss.scale,
          "in units of dense_color_signal");
  v.Field("dense_max_distance", &o.dense.max_distance,
          "m; association gate of the dense terms");
  v.Field("dense_min_normal_dot", &o.dense.min_normal_dot,
          "normal agreement of a dense association");
  v.Field("dense_max_depth_difference", &o.dense.max_depth_difference,
          "m; depth agreement of a dense association");
  v.Enum("dense_color_signal", &o.dense.photometric_signal,
         kPhotometricSignalNames,
         "colour term's image: intensity (the same in every view) | "
         "gradient_magnitude (BundleFusion eq. 4; scales with the viewing "
         "distance)");
  v.Field("sparse_noise_aware", &o.sparse_noise_aware,
          "keypoints whitened by the Kinect depth noise "
          "(residuals/noise_aware_keypoint_residual.h)");
  v.Section("sparse_noise", "KeypointNoiseModel", [&](V& s) {
    s.Field("axial_sigma_at_1m", &o.sparse_noise.axial_sigma_at_1m,
            "m, grows with z^2 (Khoshelham & Elberink 2012 + disparity "
            "rounding)");
    s.Field("lateral_sigma_at_1m", &o.sparse_noise.lateral_sigma_at_1m,
            "m, grows with z (about 1 px at 525 px focal length)");
    s.Field("min_sigma", &o.sparse_noise.min_sigma, "m");
  });
  v.Field("normalize_terms", &o.normalize_terms,
          "each weight over its term's row count: 1 / sigma^2 of one row");
  v.Field("dense_pixel_stride", &o.dense_pixel_stride,
          "every k-th pixel of frame j (1 = all)");
}

// A bundling level's solver.num_threads: refused unless 0
// (BundlingOptions::Validate).
constexpr char kLevelThreadsDoc[] =
    "must be 0: levels solve on bundling.num_threads";

template <typename V>
void VisitFields(LevelOptions& o, V& v) {
  v.Section("solver", "SolverOptions",
            [&](V& s) { VisitFields(o.solver, s, kLevelThreadsDoc); });
  VisitTermFields(o.terms, v);
  v.Field("depth_weight_schedule", &o.depth_weight_schedule,
          "depth weight of GN step k (the last repeats); [] = depth_weight");
  v.Field("color_weight_schedule", &o.color_weight_schedule,
          "colour weight of GN step k (the last repeats); [] = color_weight");
  v.Field("dense", &o.dense, "dense terms between the matched pairs");
  v.Field("max_residual", &o.max_residual,
          "m; worst pair above loses its matches");
  v.Field("max_outlier_rounds", &o.max_outlier_rounds,
          "limit of those remove-and-resolve rounds");
  v.Field("color_gain", &o.color_gain,
          "per dense pair, frame j's colour scaled by its exposure ratio to "
          "frame i");
}

template <typename V>
void VisitFields(RefineOptions& o, V& v) {
  v.Field("enabled", &o.enabled, "run the all-frame refinement");
  v.Section("solver", "SolverOptions",
            [&](V& s) { VisitFields(o.solver, s, kLevelThreadsDoc); });
  VisitTermFields(o.terms, v);
  v.Field("max_neighbor_offset", &o.max_neighbor_offset,
          "dense pairs j-1, j-2, j-4, j-8 + loops");
  v.Field("dense_chunk_pairs", &o.dense_chunk_pairs,
          "also every other matched chunk pair (false: less memory)");
  v.Field("max_view_angle_deg", &o.max_view_angle_deg,
          "degrees; dense pairs only below this view angle");
  v.Field("min_valid_fraction", &o.min_valid_fraction,
          "of frame j's valid dense pixels consistent");
  v.Field("max_pose_change", &o.max_pose_change,
          "m; larger: refinement rejected");
  v.Field("dense_level_widths", &o.dense_level_widths,
          "coarse-to-fine dense caches, e.g. [80, 160, 320] (the first = "
          "frames.dense.width); [] = frames.dense alone; finer ones re-read "
          "the frames");
  v.Field("dense_level_strides", &o.dense_level_strides,
          "pixel stride per level (the last repeats)");
  v.Field("color_gain", &o.color_gain,
          "per dense pair, frame j's colour scaled by its exposure ratio to "
          "frame i");
  v.Field("estimate_term_weights", &o.estimate_term_weights,
          "each weight = *_weight / sigma^2, sigma its rows' robust std at "
          "the current poses (*_weight: dimensionless factors)");
  v.Field("term_weight_passes", &o.term_weight_passes,
          "estimate-and-solve passes per dense level (>= 1)");
}

template <typename V>
void VisitBundlingFields(BundlingOptions& o, V& v) {
  v.Field("chunk_size", &o.chunk_size, "frames per chunk (BundleFusion 11)");
  v.Field("chunk_overlap", &o.chunk_overlap,
          "frames shared by consecutive chunks");
  v.Field("keyframe_max_features", &o.keyframe_max_features,
          "merged keypoints a keyframe carries");
  v.Field("global_max_candidates", &o.global_max_candidates,
          "earlier keyframes matched per keyframe, nearest by predicted "
          "pose; 0 = all");
  v.Field("global_candidate_angle_deg", &o.global_candidate_angle_deg,
          "degrees of view angle that rank a candidate like 1 m of distance");
  v.Field("global_chain_link_points", &o.global_chain_link_points,
          "virtual correspondences keeping an unmatched keyframe pair's "
          "chain link");
  v.Field("min_frame_keypoints", &o.min_frame_keypoints,
          "fewer: the frame has no usable features");
  v.Field("min_frame_valid_depth_fraction", &o.min_frame_valid_depth_fraction,
          "of dense-cache pixels");
  v.Field("verify_max_error", &o.verify_max_error,
          "chunk verification RMS limit, m");
  v.Field("verify_min_valid_fraction", &o.verify_min_valid_fraction,
          "of valid source pixels");
  v.Field("num_threads", &o.num_threads, "0 = all (--threads wins)",
          FieldCheck<int>(CheckThreads));
  v.Field("icp_fallback", &o.icp_fallback,
          "ICP places chunk frames without keypoint matches");
  v.Field("icp_correspondences", &o.icp_correspondences,
          "virtual correspondences per ICP-placed frame");
  v.Field("icp_verify", &o.icp_verify, "chunk verification also runs ICP");
  v.Field("icp_verify_max_translation", &o.icp_verify_max_translation,
          "m; ICP moving a frame farther fails it");
  v.Field("icp_verify_max_rotation_deg", &o.icp_verify_max_rotation_deg,
          "degrees");
  v.Section("icp",
            "IcpOptions of both (keys as tracking.icp); on the 80x60 dense "
            "cache",
            [&](V& s) { VisitFields(o.icp, s); });
}

template <typename V>
void VisitFields(TrackerOptions& o, V& v) {
  v.Enum("mode", &o.mode, kTrackingModeNames,
         "frame_to_model (KinectFusion) | frame_to_frame");
  v.Field("downsample_levels", &o.downsample_levels,
          "track on the input halved this many times (1: 640x480 -> "
          "320x240)");
  v.Field("constant_velocity", &o.constant_velocity,
          "predict with the last relative motion instead of the last pose");
  v.Field("max_translation", &o.max_translation,
          "m per frame; more is implausible, the frame is lost");
  v.Field("max_rotation_deg", &o.max_rotation_deg,
          "degrees per frame; likewise");
  v.Field("max_consecutive_lost", &o.max_consecutive_lost,
          "lost frames in a row before the run stops; 0 = never");
  v.Section("depth",
            "DepthFilterOptions of the tracked depth (the TSDF gets it raw)",
            [&](V& s) { VisitFields(o.depth, s); });
  v.Section("raycast", "RaycastOptions of the model (frame_to_model)",
            [&](V& s) {
              s.Field("min_depth", &o.raycast.min_depth, "m");
              s.Field("max_depth", &o.raycast.max_depth, "m");
              s.Field("min_weight", &o.raycast.min_weight,
                      "one observation at up to 3 m counts (1/z^2 weights)");
              s.Field("step_factor", &o.raycast.step_factor,
                      "fraction of the sampled sdf per ray step");
            });
  v.Section("icp", "IcpOptions (libbundle/registration/icp_options.h)",
            [&](V& s) { VisitFields(o.icp, s); });
}

// "kinect" or "none" when `sensor` is one of those presets, else "custom".
inline std::string SensorPresetName(const SensorOptions& sensor) {
  for (const char* name : {"kinect", "none"}) {
    StatusOr<SensorOptions> preset = SensorOptionsFromName(name);
    if (preset.ok() && preset->DepthSigma(1.0) == sensor.DepthSigma(1.0) &&
        preset->speckle_holes == sensor.speckle_holes &&
        preset->gain_changes == sensor.gain_changes &&
        preset->color_noise == sensor.color_noise) {
      return name;
    }
  }
  return "custom";
}

// Every section of a bundlekit config, in default.yaml's order: the
// pipeline's (frames ... mesh), tracking: (`bundlekit track`) and synth:.
template <typename V>
void VisitFields(PipelineOptions& p, TrackerOptions& t, V& v) {
  FrontEndOptions& f = p.bundling.front_end;
  v.Section("frames", "Front end: frame preprocessing (FrameOptions)",
            [&](V& s) { VisitFields(f.frames, s); });
  v.Section("features", "Front end: keypoints (FeatureOptions)",
            [&](V& s) { VisitFields(f.features, s); });
  v.Section("matching", "Front end: descriptor matching (MatchingOptions)",
            [&](V& s) { VisitFields(f.matching, s); });
  v.Section("filters", "Front end: correspondence filters (FilterOptions)",
            [&](V& s) { VisitFields(f.filters, s); });
  v.Section("bundling",
            "Hierarchical bundling (libbundle/bundling/bundling_options.h)",
            [&](V& s) { VisitBundlingFields(p.bundling, s); });
  v.Section("local", "Intra-chunk solve: 2 GN x 100 PCG",
            [&](V& s) { VisitFields(p.bundling.local, s); });
  v.Section("global", "Keyframe solve: 3 GN x 150 PCG",
            [&](V& s) { VisitFields(p.bundling.global, s); });
  v.Section("refine", "All frames, sparse + dense (beyond BF)",
            [&](V& s) { VisitFields(p.bundling.refine, s); });
  v.Section("tsdf", "TSDF fusion (libbundle/tsdf)", [&](V& s) {
    TsdfOptions& o = p.tsdf;
    s.Field("voxel_size", &o.voxel_size, "m (0.004 for detail)");
    s.Field("truncation", &o.truncation, "m");
    s.Field("truncation_per_metre", &o.truncation_per_metre,
            "m per m of depth");
    s.Field("min_depth", &o.min_depth, "m; integrated depth range");
    s.Field("max_depth", &o.max_depth, "m");
    s.Enum("weighting", &o.weighting, kTsdfWeightingNames,
           "per-observation weight as a function of depth");
    s.Field("max_weight", &o.max_weight,
            "voxel weights are clamped to this (observations at 1 m)");
    s.Field("max_memory_mb", &o.max_memory_mb,
            "MiB for the volume; 0 = half the available RAM");
  });
  v.Section("mesh", "Marching cubes", [&](V& s) {
    s.Field("min_weight", &p.mesh.min_weight,
            "voxels with less weight are not meshed");
    s.Field("max_sdf_jump", &p.mesh.max_sdf_jump,
            "voxels; cubes whose zero crossing jumps more are not meshed "
            "(silhouette skirts; 0 = off)");
  });
  v.Field("write_mesh", &p.write_mesh,
          "write mesh.ply (the TSDF runs only then; was mesh.write)");
  v.Section("tracking",
            "Dense ICP tracking, `bundlekit track` (TrackerOptions): "
            "KinectFusion (Newcombe et al. 2011) unless a comment says "
            "otherwise; its TSDF is the tsdf: section",
            [&](V& s) { VisitFields(t, s); });
  v.Section("synth", "Built-in synthetic scene (reconstruct without SEQUENCE)",
            [&](V& s) {
              SyntheticSequenceOptions& o = p.synth;
              s.Field("num_frames", &o.num_frames,
                      "frames of the built-in scene");
              s.Enum("scene", &o.scene, kScenePresetNames, "scene preset");
              s.Enum("trajectory", &o.trajectory.preset, kTrajectoryPresetNames,
                     "camera path preset");
              s.Custom("sensor",
                       CustomField{{"kinect", "none"},
                                   [&o] { return SensorPresetName(o.sensor); },
                                   [&o](const std::string& name) {
                                     o.sensor = *SensorOptionsFromName(name);
                                   }},
                       "simulated depth/colour noise");
              s.Field("seed", &o.seed, "noise seed");
              s.Field("fps", &o.fps, "frames per second");
              s.Field("depth_time_offset_s", &o.depth_time_offset_s,
                      "s; depth taken after colour (the truth)");
              s.Field("depth_stamp_offset_s", &o.depth_stamp_offset_s,
                      "s; added to the depth stamps (a clock off by this)");
            });
}

// Reads the keys of `options`' field list present under `root` ("tsdf",
// "tracking.icp", "" for the top level) into *options.
template <typename Options>
Status ReadFields(Config* config, const std::string& root, Options* options) {
  ConfigFieldReader reader(config, root);
  VisitFields(*options, reader);
  return reader.status();
}

}  // namespace bundle

#endif  // APPS_OPTION_FIELDS_H_
