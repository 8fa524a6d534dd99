# Regression bounds: the value each test measures with the default options,
# plus a margin (about 25-50 %; runs are deterministic, so the margin is for
# deliberate changes that should be looked at, not for noise). The tests
# print "measured vs bound". Metres unless the key says otherwise; RPE is per
# frame (evaluate_rpe.py --delta 1 --delta_unit f). Meshes are mapped into
# the ground truth's frame by the alignment of the trajectory's views
# (AteResult::gt_from_est_views). Lower a bound when a change improves its
# measurement; the commit that raises one says why.
synthetic_loop:  # 60 frames, 640x480, Kinect noise
  ate_rmse_m: 0.0009               # measured 0.645 mm
  rpe_translation_rmse_m: 0.0004   # 0.265 mm
  rpe_rotation_rmse_deg: 0.014     # 0.0104 deg
  mesh_mean_distance_m: 0.0013     # 0.88 mm
  max_invalid_frames: 0
synthetic_sweep:  # 40 frames, 320x240
  ate_rmse_m: 0.0004               # 0.306 mm
  rpe_translation_rmse_m: 0.00025  # 0.190 mm
  rpe_rotation_rmse_deg: 0.02      # 0.0148 deg
  mesh_mean_distance_m: 0.0015     # 1.20 mm
  max_invalid_frames: 0
synthetic_fast:  # 40 frames, 320x240
  ate_rmse_m: 0.0006               # 0.390 mm
  rpe_translation_rmse_m: 0.00035  # 0.266 mm
  rpe_rotation_rmse_deg: 0.018     # 0.0148 deg
  mesh_mean_distance_m: 0.0015     # 1.22 mm
  max_invalid_frames: 0
compare_synthetic_44:
  keyframe_ate_rmse_m: 0.0008      # gn_pcg 0.581 mm, gn_cholmod 0.581 mm
tum_fr1_xyz_300:  # ../shared/data; issue 15 asks for ATE <= 11 mm
  ate_rmse_m: 0.011                # 10.20 mm
  rpe_translation_rmse_m: 0.0047   # 4.48 mm
  rpe_rotation_rmse_deg: 0.32      # 0.305 deg
  max_invalid_frames: 0
# compare on tum_fr1_xyz_300 (compare_tum_regression_test): the global
# problem's dense energy resolves its optimum to ~1e-4 (rows switch
# association at the frozen optimum), so configs whose tolerance is finer
# are flagged by compare with that reason; the bound is the number flagged
# (8 of the 12 configs the test runs).
compare_tum_fr1_xyz_300:
  max_flagged: 8
