# Regression bounds, just above the measured values (the tests print
# "measured vs bound"). Metres unless the key says otherwise.
# Measured 2026-12-13 (build-bundling, default options):
#   synthetic loop 60 frames, Kinect noise: ATE 2.44 mm, mesh mean 8.33 mm
#   tum_fr1_xyz_300: ATE 16.59 mm (issue target 15 mm, goal 10 mm: not met)
# Added by the compare helper (build-compare, default options; RPE per frame,
# evaluate_rpe.py --delta 1 --delta_unit f):
#   synthetic loop 60 frames: RPE 1.94 mm / 0.0826 deg
#   synthetic sweep 40 frames 320x240: ATE 1.02 mm, RPE 0.486 mm / 0.0158 deg,
#     mesh mean 22.7 mm
#   synthetic fast 40 frames 320x240: ATE 1.03 mm, RPE 0.396 mm / 0.0229 deg,
#     mesh mean 29.3 mm
#   tum_fr1_xyz_300: RPE 5.45 mm / 0.520 deg
#   compare synthetic --frames 44 (gn_pcg, gn_cholmod): keyframe ATE 2.56 mm
# Mesh bounds lowered by the fusion helper (build-fusion): each depth image
# fused at its own time (frames.depth_timing in the fusion), mesh mean on the
# same poses loop 7.66 -> 2.13 mm, sweep 5.50 -> 5.44 mm, fast 19.68 ->
# 19.12 mm (the sweep and fast bounds above predate better poses; their
# mesh error is mostly the ATE alignment of a short trajectory: fast fused
# at the GT poses gives 1.09 mm).
# Tightened by the accuracy work (issue 15, noise-aware normalised
# refinement with colour, default options): tum_fr1_xyz_300 ATE 10.13 mm,
# RPE 4.30 mm / 0.297 deg (was 14.57 mm, 4.39 mm / 0.441 deg by the CLI).
# The synthetic bounds stay: those cases were not re-run here.
# Colour term on intensities with per-pair gain, depth edges skipped
# (2026-12-17, session 7): tum_fr1_xyz_300 ATE 9.97 -> 11.51 mm, RPE 4.58 mm
# / 0.328 deg; the bound rises to 12 mm. The hand-held synthetic sequences
# gain 2-5x (bench_ablation); TUM prefers a 10x heavier colour term (CLI,
# one thread: colour weight 1e3 11.87 mm, 1e4 10.61 mm, none 12.93 mm), a
# case for weights from each term's measured noise (issue 15).
# The solver configs' gaps to the CHOLMOD reference are bounded by each
# file's compare.cost_tolerance (configs/solvers), not here.
# compare on tum_fr1_xyz_300 (issue 18 item 5, compare_tum_regression_test):
# the global problem's dense energy resolves its optimum to ~1e-4 (147 rows
# switch association at the frozen optimum), so the configs whose tolerance
# is finer are flagged by compare with that reason; the bound is the number
# of flagged configs measured (2026-12-17, build of issue18-convergence: 9
# of 13; the test leaves newton, one of the 9, out for its run time).
synthetic_loop:
  ate_rmse_m: 0.004
  mesh_mean_distance_m: 0.0025
  rpe_translation_rmse_m: 0.0023
  rpe_rotation_rmse_deg: 0.1
  max_invalid_frames: 0
synthetic_sweep:
  ate_rmse_m: 0.0013
  rpe_translation_rmse_m: 0.0006
  rpe_rotation_rmse_deg: 0.02
  mesh_mean_distance_m: 0.0065
  max_invalid_frames: 0
synthetic_fast:
  ate_rmse_m: 0.0013
  rpe_translation_rmse_m: 0.0005
  rpe_rotation_rmse_deg: 0.028
  mesh_mean_distance_m: 0.022
  max_invalid_frames: 0
compare_synthetic_44:
  keyframe_ate_rmse_m: 0.0031
tum_fr1_xyz_300:
  ate_rmse_m: 0.012
  rpe_translation_rmse_m: 0.0047
  rpe_rotation_rmse_deg: 0.33
  max_invalid_frames: 0
compare_tum_fr1_xyz_300:
  max_flagged: 8
