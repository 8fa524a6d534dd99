# bundlekit default configuration: BundleFusion's values (Dai et al. 2017)
# unless a comment says otherwise. Keys map one-to-one to options fields
# (STYLE.md). Generated from apps/option_fields.h by `bundlekit config
# --dump-defaults`; edit the field lists, not this file.

# --- Front end: frame preprocessing (FrameOptions)
frames:
  undistort: true               # resample distorted images into their pinhole camera
  depth_distorted: true         # depth on the raw colour grid (TUM/OpenNI); false: on the pinhole grid (synthetic)
  pyramid_levels: 3             # levels of the intensity/depth pyramids (1 = none)
  depth:                        # DepthFilterOptions
    min_depth: 0.1              # m; closer readings are invalid (s_sensorDepthMin)
    max_depth: 4.0              # m; farther readings are invalid (s_sensorDepthMax)
    bilateral: true             # edge-preserving depth smoothing (s_depthFilter)
    bilateral_sigma_space: 5.0  # pixels (s_depthSigmaD)
    bilateral_sigma_depth: 0.1  # m (s_depthSigmaR)
    bilateral_radius: 5         # pixels; BundleFusion's GPU window is 2 * sigma = 10
    erosion_radius: 3           # pixels; 0 disables erosion at depth discontinuities
    erosion_depth_threshold: 0.05  # m; a neighbour farther than this is a jump
    erosion_max_fraction: 0.3   # invalidate when more of the window jumps
  dense:                        # DenseCacheOptions: the downsampled dense cache
    width: 80                   # pixels (s_downsampledWidth; 160 selectable)
    height: 60                  # pixels (s_downsampledHeight; 120 selectable)
    intensity_blur_sigma: 2.0   # full-res pixels, blur before downsampling
    max_normal_depth_jump: 0.1  # m per m of depth; larger = discontinuity
  depth_timing:                 # DepthTimingOptions: depth taken apart from colour (TUM fr1: 8-17 ms)
    compensate: true            # move keypoints' depth and the dense cache to the colour time (bundler: chunk poses); fusion: each depth at its own time (final poses)
    max_offset_s: 0.05          # s; larger depth/colour offsets are left alone
    min_offset_s: 0.0005        # s; smaller ones are not worth it
    max_neighbor_dt_s: 0.25     # s; motion only from neighbour poses this close in time
    max_depth_jump: 0.1         # m per m; dense warp blends depth only below this jump
    min_ray_normal_cos: 0.3     # keypoints: tangent-plane relift only above this ray/normal cosine
    offset_correction_s: 0.0    # s; added to every depth_timestamp - timestamp (the stamps' error)
    estimate_offset: false      # estimate the correction from a pilot over a few chunks and apply it where the data supports it (bundler)
    estimate_max_correction_s: 0.02  # s; the pilot's grid reaches this far either side
    estimate_step_s: 0.002      # s; spacing of the pilot's grid
    estimate_pilot_chunks: 6    # evenly spaced chunks the pilot matches (all if fewer)
    estimate_min_correction_s: 0.002  # s; smaller estimates are not applied (the estimator's bias)

# --- Front end: keypoints (FeatureOptions)
features:
  type: sift                    # keypoint detector
  max_num_features: 1024        # keys per frame with valid depth, strongest first
  sift_octave_layers: 3         # OpenCV SIFT defaults (Lowe 2004)
  sift_contrast_threshold: 0.04  # SIFT: weaker DoG extrema are dropped
  sift_edge_threshold: 10.0     # SIFT: edge-like extrema (curvature ratio) are dropped
  sift_sigma: 1.6               # SIFT: blur of the base image
  sift_first_octave: 0          # -1: scale space from the image doubled (Lowe); 0: from the image itself (a quarter of the cost, no keys below ~1.6 px scale)
  sift_oversample: 2.0          # describe only the strongest this many x max_num_features detections; 0 = describe all
  orb_num_levels: 8             # ORB (Rublee et al. 2011), OpenCV defaults
  orb_scale_factor: 1.2         # ORB: scale between pyramid levels
  orb_fast_threshold: 20        # ORB: FAST corner threshold (grey levels)
  orb_oversample: 2.0           # detect this many x max_num_features, then filter
  depth_radius: 0               # pixels; > 0 lifts keys with a window median depth
  mask_margin: 8                # pixels; keys this far inside the undistorted image's valid area

# --- Front end: descriptor matching (MatchingOptions)
matching:
  ratio: 0.8                    # Lowe's ratio test
  mutual: false                 # also require the reverse best match
  max_num_matches: 128          # raw matches kept per pair (MAX_MATCHES_PER_IMAGE_PAIR_RAW)
  hamming_index: lsh            # ORB index: lsh (approximate, not reproducible) | linear (exact)
  lsh_table_number: 12          # FLANN LSH parameters
  lsh_key_size: 20              # bits per LSH hash key
  lsh_multi_probe_level: 2      # neighbouring buckets probed

# --- Front end: correspondence filters (FilterOptions)
filters:
  kabsch_max_residual: 0.02     # m; max residual of an accepted set (s_maxKabschResidual2 = 0.02^2)
  ransac_confidence: 0.999      # adaptive RANSAC stop
  ransac_max_iterations: 1000   # RANSAC-Kabsch iterations at most
  ransac_seed: 0                # mixed with the frame ids per pair
  min_num_matches: 5            # s_minNumMatchesLocal / s_minNumMatchesGlobal
  max_condition_ratio: 100.0    # largest / middle covariance eigenvalue
  min_surface_area: 0.032       # m^2, in at least one frame (s_surfAreaPcaThresh)
  dense_verification: true      # check each accepted pair densely (s_projCorr*)
  dense_max_distance: 0.15      # m (s_projCorrDistThres)
  dense_min_normal_dot: 0.97    # (s_projCorrNormalThres)
  dense_max_color_diff: 0.1     # intensity in [0, 1] (s_projCorrColorThresh)
  dense_max_error: 0.075        # m RMS of consistent pixels (s_verifySiftErrThresh)
  dense_min_valid_fraction: 0.02  # of valid pixels (s_verifySiftCorrThresh)
  dense_max_free_space_fraction: 0.1  # of projected pixels landing > dense_max_distance in front of the other view's surface; 1 = off (beyond BF)

# --- Hierarchical bundling (libbundle/bundling/bundling_options.h)
bundling:
  chunk_size: 11                # frames per chunk (BundleFusion 11)
  chunk_overlap: 1              # frames shared by consecutive chunks
  keyframe_max_features: 1024   # merged keypoints a keyframe carries
  global_max_candidates: 12     # earlier keyframes matched per keyframe, nearest by predicted pose; 0 = all
  global_candidate_angle_deg: 30.0  # degrees of view angle that rank a candidate like 1 m of distance
  global_chain_link_points: 64  # virtual correspondences keeping an unmatched keyframe pair's chain link
  min_frame_keypoints: 5        # fewer: the frame has no usable features
  min_frame_valid_depth_fraction: 0.05  # of dense-cache pixels
  verify_max_error: 0.075       # chunk verification RMS limit, m
  verify_min_valid_fraction: 0.05  # of valid source pixels
  num_threads: 0                # 0 = all (--threads wins)
  icp_fallback: true            # ICP places chunk frames without keypoint matches
  icp_correspondences: 64       # virtual correspondences per ICP-placed frame
  icp_verify: true              # chunk verification also runs ICP
  icp_verify_max_translation: 0.03  # m; ICP moving a frame farther fails it
  icp_verify_max_rotation_deg: 3.0  # degrees
  icp:                          # IcpOptions of both (keys as tracking.icp); on the 80x60 dense cache
    num_levels: 2               # pyramid levels, coarse-to-fine
    iterations_per_level: [10, 10]  # finest level first
    sampling: all               # stable: Gelfand 2003
    num_samples: 4000           # per level, for every sampling but all
    normal_space_bins: 4        # bins per quarter circle (normal_space)
    random_seed: 0              # random and normal_space
    association: projective     # nearest_neighbor: FLANN kd-tree
    metric: point_to_plane      # symmetric: Rusinkiewicz 2019
    point_to_point_on_surface: true  # point_to_point pairs with the tangent-plane foot (Besl & McKay)
    max_distance: 0.1           # m; farther pairs are rejected
    max_normal_angle_deg: 30.0  # degrees; 180 disables (KinectFusion: 20)
    max_color_difference: 1.0   # intensity in [0, 1]; >= 1 disables
    border_pixels: 2            # projections this close to the border are rejected (level 0)
    median_rejection_factor: 0.0  # reject pairs beyond this x the median distance; 0 disables
    color_weight: 0.0           # m per unit intensity of the photometric term; 0 = geometry only
    lm_steps_per_iteration: 5   # point_to_plane_lm
    lm_initial_lambda: 0.0001   # point_to_plane_lm, relative to diag(H)
    min_rotation_step: 1e-06    # rad; a smaller increment (and translation) ends a level
    min_translation_step: 1e-06  # m
    degenerate_eigenvalue_ratio: 1e-09  # directions weaker than this x the strongest are not updated
    min_inliers: 100            # fewer pairs fail the alignment (the frame is lost)

# --- Intra-chunk solve: 2 GN x 100 PCG
local:
  solver:                       # SolverOptions
    type: gauss_newton          # the minimiser
    linear: pcg                 # linear solver of gauss_newton / levenberg_marquardt
    max_iterations: 2           # outer iterations (GN/LM steps incl. rejected ones)
    function_tolerance: 1e-10   # stop when |dcost| <= this x cost
    gradient_tolerance: 1e-12   # stop when max |gradient| <= this
    parameter_tolerance: 1e-10  # stop when |step| <= this x (|x| + this)
    pcg_max_iterations: 100     # PCG iterations per linear solve
    pcg_relative_tolerance: 1e-06  # PCG relative residual tolerance
    pcg_matrix_free: false      # PCG on J^T (J p) instead of the assembled J^T J
    lm_initial_lambda: 0.0001   # initial damping of (H + lambda D)
    lm_min_diagonal: 1e-06      # D = diag(H) clamped below
    lm_max_diagonal: 1e+32      # and above
    lm_min_relative_decrease: 0.001  # steps with a smaller gain ratio are rejected
    lm_scaling: jacobi          # D of (H + lambda D); the dogleg's trust-region norm
    lm_damping_update: nielsen  # how lambda changes after a step
    lm_geodesic_acceleration: false  # geodesic acceleration (Transtrum & Sethna 2012)
    lm_geodesic_max_ratio: 0.75  # reject steps with 2|a|/|v| above this
    lm_geodesic_step: 0.1       # relative finite-difference length of r_vv
    lm_reject_evaporating_steps: false  # reject steps after which a parameter no longer moves r
    trust_region: levenberg_marquardt  # levenberg_marquardt: damped steps or Powell's dogleg
    trust_region_initial_radius: 10000.0  # dogleg: initial radius (D-scaled norm)
    line_search: wolfe          # gradient_descent, newton, bfgs: Armijo or strong Wolfe
    line_search_sufficient_decrease: 0.0001  # c1
    line_search_curvature: 0.9  # c2 (Wolfe)
    line_search_max_steps: 40   # trial points per search
    lbfgs_memory: 10            # L-BFGS correction pairs kept
    lbfgs_armijo: 0.0001        # L-BFGS Armijo sufficient-decrease constant
    lbfgs_max_line_search_steps: 40  # L-BFGS step halvings per line search
    robust: irls                # robust losses in gauss_newton / levenberg_marquardt
    loss: problem               # loss of every residual block; problem: each block's own
    loss_scale: 1.0             # scale of solver.loss
    num_threads: 0              # must be 0: levels solve on bundling.num_threads
    ceres_minimizer: lm         # Ceres backend: minimiser
    ceres_linear_solver: sparse_normal_cholesky  # Ceres backend: linear solver
  sparse_weight: 1.0            # weight of the keypoint term
  depth_weight: 1.0             # weight of the dense point-to-plane term
  color_weight: 0.0             # weight of the dense colour term
  sparse_loss: l2               # robust loss of the keypoint term
  sparse_loss_scale: 1.0        # m
  depth_loss: l2                # robust loss of the depth term
  depth_loss_scale: 1.0         # m
  color_loss: l2                # robust loss of the colour term
  color_loss_scale: 1.0         # in units of dense_color_signal
  dense_max_distance: 0.15      # m; association gate of the dense terms
  dense_min_normal_dot: 0.9     # normal agreement of a dense association
  dense_max_depth_difference: 0.15  # m; depth agreement of a dense association
  dense_color_signal: gradient_magnitude  # colour term's image: intensity (the same in every view) | gradient_magnitude (BundleFusion eq. 4; scales with the viewing distance)
  sparse_noise_aware: false     # keypoints whitened by the Kinect depth noise (residuals/noise_aware_keypoint_residual.h)
  sparse_noise:                 # KeypointNoiseModel
    axial_sigma_at_1m: 0.0028   # m, grows with z^2 (Khoshelham & Elberink 2012 + disparity rounding)
    lateral_sigma_at_1m: 0.002  # m, grows with z (about 1 px at 525 px focal length)
    min_sigma: 0.0005           # m
  normalize_terms: false        # each weight over its term's row count: 1 / sigma^2 of one row
  dense_pixel_stride: 2         # every k-th pixel of frame j (1 = all)
  depth_weight_schedule: []     # depth weight of GN step k (the last repeats); [] = depth_weight
  color_weight_schedule: []     # colour weight of GN step k (the last repeats); [] = color_weight
  dense: true                   # dense terms between the matched pairs
  max_residual: 0.05            # m; worst pair above loses its matches
  max_outlier_rounds: 20        # limit of those remove-and-resolve rounds
  color_gain: true              # per dense pair, frame j's colour scaled by its exposure ratio to frame i

# --- Keyframe solve: 3 GN x 150 PCG
global:
  solver:                       # SolverOptions
    type: gauss_newton          # the minimiser
    linear: pcg                 # linear solver of gauss_newton / levenberg_marquardt
    max_iterations: 3           # outer iterations (GN/LM steps incl. rejected ones)
    function_tolerance: 1e-10   # stop when |dcost| <= this x cost
    gradient_tolerance: 1e-12   # stop when max |gradient| <= this
    parameter_tolerance: 1e-10  # stop when |step| <= this x (|x| + this)
    pcg_max_iterations: 150     # PCG iterations per linear solve
    pcg_relative_tolerance: 1e-06  # PCG relative residual tolerance
    pcg_matrix_free: false      # PCG on J^T (J p) instead of the assembled J^T J
    lm_initial_lambda: 0.0001   # initial damping of (H + lambda D)
    lm_min_diagonal: 1e-06      # D = diag(H) clamped below
    lm_max_diagonal: 1e+32      # and above
    lm_min_relative_decrease: 0.001  # steps with a smaller gain ratio are rejected
    lm_scaling: jacobi          # D of (H + lambda D); the dogleg's trust-region norm
    lm_damping_update: nielsen  # how lambda changes after a step
    lm_geodesic_acceleration: false  # geodesic acceleration (Transtrum & Sethna 2012)
    lm_geodesic_max_ratio: 0.75  # reject steps with 2|a|/|v| above this
    lm_geodesic_step: 0.1       # relative finite-difference length of r_vv
    lm_reject_evaporating_steps: false  # reject steps after which a parameter no longer moves r
    trust_region: levenberg_marquardt  # levenberg_marquardt: damped steps or Powell's dogleg
    trust_region_initial_radius: 10000.0  # dogleg: initial radius (D-scaled norm)
    line_search: wolfe          # gradient_descent, newton, bfgs: Armijo or strong Wolfe
    line_search_sufficient_decrease: 0.0001  # c1
    line_search_curvature: 0.9  # c2 (Wolfe)
    line_search_max_steps: 40   # trial points per search
    lbfgs_memory: 10            # L-BFGS correction pairs kept
    lbfgs_armijo: 0.0001        # L-BFGS Armijo sufficient-decrease constant
    lbfgs_max_line_search_steps: 40  # L-BFGS step halvings per line search
    robust: irls                # robust losses in gauss_newton / levenberg_marquardt
    loss: problem               # loss of every residual block; problem: each block's own
    loss_scale: 1.0             # scale of solver.loss
    num_threads: 0              # must be 0: levels solve on bundling.num_threads
    ceres_minimizer: lm         # Ceres backend: minimiser
    ceres_linear_solver: sparse_normal_cholesky  # Ceres backend: linear solver
  sparse_weight: 1.0            # weight of the keypoint term
  depth_weight: 1.0             # weight of the dense point-to-plane term
  color_weight: 0.0             # weight of the dense colour term
  sparse_loss: l2               # robust loss of the keypoint term
  sparse_loss_scale: 1.0        # m
  depth_loss: l2                # robust loss of the depth term
  depth_loss_scale: 1.0         # m
  color_loss: l2                # robust loss of the colour term
  color_loss_scale: 1.0         # in units of dense_color_signal
  dense_max_distance: 0.15      # m; association gate of the dense terms
  dense_min_normal_dot: 0.9     # normal agreement of a dense association
  dense_max_depth_difference: 0.15  # m; depth agreement of a dense association
  dense_color_signal: gradient_magnitude  # colour term's image: intensity (the same in every view) | gradient_magnitude (BundleFusion eq. 4; scales with the viewing distance)
  sparse_noise_aware: false     # keypoints whitened by the Kinect depth noise (residuals/noise_aware_keypoint_residual.h)
  sparse_noise:                 # KeypointNoiseModel
    axial_sigma_at_1m: 0.0028   # m, grows with z^2 (Khoshelham & Elberink 2012 + disparity rounding)
    lateral_sigma_at_1m: 0.002  # m, grows with z (about 1 px at 525 px focal length)
    min_sigma: 0.0005           # m
  normalize_terms: false        # each weight over its term's row count: 1 / sigma^2 of one row
  dense_pixel_stride: 2         # every k-th pixel of frame j (1 = all)
  depth_weight_schedule: []     # depth weight of GN step k (the last repeats); [] = depth_weight
  color_weight_schedule: []     # colour weight of GN step k (the last repeats); [] = color_weight
  dense: true                   # dense terms between the matched pairs
  max_residual: 0.05            # m; worst pair above loses its matches
  max_outlier_rounds: 20        # limit of those remove-and-resolve rounds
  color_gain: true              # per dense pair, frame j's colour scaled by its exposure ratio to frame i

# --- All frames, sparse + dense (beyond BF)
refine:
  enabled: true                 # run the all-frame refinement
  solver:                       # SolverOptions
    type: gauss_newton          # the minimiser
    linear: pcg                 # linear solver of gauss_newton / levenberg_marquardt
    max_iterations: 10          # outer iterations (GN/LM steps incl. rejected ones)
    function_tolerance: 0.0001  # stop when |dcost| <= this x cost
    gradient_tolerance: 1e-12   # stop when max |gradient| <= this
    parameter_tolerance: 1e-10  # stop when |step| <= this x (|x| + this)
    pcg_max_iterations: 150     # PCG iterations per linear solve
    pcg_relative_tolerance: 1e-06  # PCG relative residual tolerance
    pcg_matrix_free: false      # PCG on J^T (J p) instead of the assembled J^T J
    lm_initial_lambda: 0.0001   # initial damping of (H + lambda D)
    lm_min_diagonal: 1e-06      # D = diag(H) clamped below
    lm_max_diagonal: 1e+32      # and above
    lm_min_relative_decrease: 0.001  # steps with a smaller gain ratio are rejected
    lm_scaling: jacobi          # D of (H + lambda D); the dogleg's trust-region norm
    lm_damping_update: nielsen  # how lambda changes after a step
    lm_geodesic_acceleration: false  # geodesic acceleration (Transtrum & Sethna 2012)
    lm_geodesic_max_ratio: 0.75  # reject steps with 2|a|/|v| above this
    lm_geodesic_step: 0.1       # relative finite-difference length of r_vv
    lm_reject_evaporating_steps: false  # reject steps after which a parameter no longer moves r
    trust_region: levenberg_marquardt  # levenberg_marquardt: damped steps or Powell's dogleg
    trust_region_initial_radius: 10000.0  # dogleg: initial radius (D-scaled norm)
    line_search: wolfe          # gradient_descent, newton, bfgs: Armijo or strong Wolfe
    line_search_sufficient_decrease: 0.0001  # c1
    line_search_curvature: 0.9  # c2 (Wolfe)
    line_search_max_steps: 40   # trial points per search
    lbfgs_memory: 10            # L-BFGS correction pairs kept
    lbfgs_armijo: 0.0001        # L-BFGS Armijo sufficient-decrease constant
    lbfgs_max_line_search_steps: 40  # L-BFGS step halvings per line search
    robust: irls                # robust losses in gauss_newton / levenberg_marquardt
    loss: problem               # loss of every residual block; problem: each block's own
    loss_scale: 1.0             # scale of solver.loss
    num_threads: 0              # must be 0: levels solve on bundling.num_threads
    ceres_minimizer: lm         # Ceres backend: minimiser
    ceres_linear_solver: sparse_normal_cholesky  # Ceres backend: linear solver
  sparse_weight: 0.5            # weight of the keypoint term
  depth_weight: 1.0             # weight of the dense point-to-plane term
  color_weight: 3.0             # weight of the dense colour term
  sparse_loss: l2               # robust loss of the keypoint term
  sparse_loss_scale: 1.0        # m
  depth_loss: l2                # robust loss of the depth term
  depth_loss_scale: 1.0         # m
  color_loss: l2                # robust loss of the colour term
  color_loss_scale: 1.0         # in units of dense_color_signal
  dense_max_distance: 0.02      # m; association gate of the dense terms
  dense_min_normal_dot: 0.9     # normal agreement of a dense association
  dense_max_depth_difference: 0.15  # m; depth agreement of a dense association
  dense_color_signal: intensity  # colour term's image: intensity (the same in every view) | gradient_magnitude (BundleFusion eq. 4; scales with the viewing distance)
  sparse_noise_aware: true      # keypoints whitened by the Kinect depth noise (residuals/noise_aware_keypoint_residual.h)
  sparse_noise:                 # KeypointNoiseModel
    axial_sigma_at_1m: 0.0028   # m, grows with z^2 (Khoshelham & Elberink 2012 + disparity rounding)
    lateral_sigma_at_1m: 0.002  # m, grows with z (about 1 px at 525 px focal length)
    min_sigma: 0.0005           # m
  normalize_terms: true         # each weight over its term's row count: 1 / sigma^2 of one row
  dense_pixel_stride: 2         # every k-th pixel of frame j (1 = all)
  max_neighbor_offset: 8        # dense pairs j-1, j-2, j-4, j-8 + loops
  dense_chunk_pairs: true       # also every other matched chunk pair (false: less memory)
  max_view_angle_deg: 60.0      # degrees; dense pairs only below this view angle
  min_valid_fraction: 0.2       # of frame j's valid dense pixels consistent
  max_pose_change: 0.1          # m; larger: refinement rejected
  dense_level_widths: []        # coarse-to-fine dense caches, e.g. [80, 160, 320] (the first = frames.dense.width); [] = frames.dense alone; finer ones re-read the frames
  dense_level_strides: [2]      # pixel stride per level (the last repeats)
  color_gain: true              # per dense pair, frame j's colour scaled by its exposure ratio to frame i
  estimate_term_weights: true   # each weight = *_weight / sigma^2, sigma its rows' robust std at the current poses (*_weight: dimensionless factors)
  term_weight_passes: 1         # estimate-and-solve passes per dense level (>= 1)

# --- TSDF fusion (libbundle/tsdf)
tsdf:
  voxel_size: 0.01              # m (0.004 for detail)
  truncation: 0.06              # m
  truncation_per_metre: 0.02    # m per m of depth
  min_depth: 0.1                # m; integrated depth range
  max_depth: 3.0                # m
  weighting: inverse_square_depth  # per-observation weight as a function of depth
  max_weight: 1000000.0         # voxel weights are clamped to this (observations at 1 m)
  max_memory_mb: 0.0            # MiB for the volume; 0 = half the available RAM

# --- Marching cubes
mesh:
  min_weight: 0.5               # voxels with less weight are not meshed
  max_sdf_jump: 3.0             # voxels; cubes whose zero crossing jumps more are not meshed (silhouette skirts; 0 = off)
write_mesh: true                # write mesh.ply (the TSDF runs only then; was mesh.write)

# --- Dense ICP tracking, `bundlekit track` (TrackerOptions): KinectFusion (Newcombe et al. 2011) unless a comment says otherwise; its TSDF is the tsdf: section
tracking:
  mode: frame_to_model          # frame_to_model (KinectFusion) | frame_to_frame
  downsample_levels: 0          # track on the input halved this many times (1: 640x480 -> 320x240)
  constant_velocity: false      # predict with the last relative motion instead of the last pose
  max_translation: 0.3          # m per frame; more is implausible, the frame is lost
  max_rotation_deg: 30.0        # degrees per frame; likewise
  max_consecutive_lost: 30      # lost frames in a row before the run stops; 0 = never
  depth:                        # DepthFilterOptions of the tracked depth (the TSDF gets it raw)
    min_depth: 0.1              # m; closer readings are invalid (s_sensorDepthMin)
    max_depth: 4.0              # m; farther readings are invalid (s_sensorDepthMax)
    bilateral: true             # edge-preserving depth smoothing (s_depthFilter)
    bilateral_sigma_space: 5.0  # pixels (s_depthSigmaD)
    bilateral_sigma_depth: 0.1  # m (s_depthSigmaR)
    bilateral_radius: 5         # pixels; BundleFusion's GPU window is 2 * sigma = 10
    erosion_radius: 3           # pixels; 0 disables erosion at depth discontinuities
    erosion_depth_threshold: 0.05  # m; a neighbour farther than this is a jump
    erosion_max_fraction: 0.3   # invalidate when more of the window jumps
  raycast:                      # RaycastOptions of the model (frame_to_model)
    min_depth: 0.1              # m
    max_depth: 5.0              # m
    min_weight: 0.1             # one observation at up to 3 m counts (1/z^2 weights)
    step_factor: 0.8            # fraction of the sampled sdf per ray step
  icp:                          # IcpOptions (libbundle/registration/icp_options.h)
    num_levels: 3               # pyramid levels, coarse-to-fine
    iterations_per_level: [10, 5, 4]  # finest level first
    sampling: all               # stable: Gelfand 2003
    num_samples: 4000           # per level, for every sampling but all
    normal_space_bins: 4        # bins per quarter circle (normal_space)
    random_seed: 0              # random and normal_space
    association: projective     # nearest_neighbor: FLANN kd-tree
    metric: point_to_plane      # symmetric: Rusinkiewicz 2019
    point_to_point_on_surface: true  # point_to_point pairs with the tangent-plane foot (Besl & McKay)
    max_distance: 0.1           # m; farther pairs are rejected
    max_normal_angle_deg: 30.0  # degrees; 180 disables (KinectFusion: 20)
    max_color_difference: 1.0   # intensity in [0, 1]; >= 1 disables
    border_pixels: 2            # projections this close to the border are rejected (level 0)
    median_rejection_factor: 0.0  # reject pairs beyond this x the median distance; 0 disables
    color_weight: 0.0           # m per unit intensity of the photometric term; 0 = geometry only
    lm_steps_per_iteration: 5   # point_to_plane_lm
    lm_initial_lambda: 0.0001   # point_to_plane_lm, relative to diag(H)
    min_rotation_step: 1e-06    # rad; a smaller increment (and translation) ends a level
    min_translation_step: 1e-06  # m
    degenerate_eigenvalue_ratio: 1e-09  # directions weaker than this x the strongest are not updated
    min_inliers: 100            # fewer pairs fail the alignment (the frame is lost)

# --- Built-in synthetic scene (reconstruct without SEQUENCE)
synth:
  num_frames: 60                # frames of the built-in scene
  scene: room                   # scene preset
  trajectory: loop              # camera path preset
  sensor: kinect                # simulated depth/colour noise
  seed: 0                       # noise seed
  fps: 30.0                     # frames per second
  depth_time_offset_s: 0.006    # s; depth taken after colour (the truth)
  depth_stamp_offset_s: 0.0     # s; added to the depth stamps (a clock off by this)
