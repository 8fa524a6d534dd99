# Levenberg-Marquardt + PCG with a Huber loss (scale 2 cm) on every residual
# block, by IRLS: quadratic up to 2 cm, linear beyond, so a few bad
# correspondences pull less. Convex: the safest robust choice. Pick it when
# outlier pairs survive the filters (repeating texture, false loop closures).
# The reference it is measured against is CHOLMOD with the same loss.
solver:
  type: levenberg_marquardt
  linear: pcg
  max_iterations: 100
  # Stop only when a step no longer changes the cost or the poses: the dense
  # association makes the energy piecewise smooth, and near the optimum the
  # accepted steps decrease it by ~1e-10 relative long before the end (on
  # tum_fr1_xyz_300 the default 1e-10 stopped 1e-7..1e-6 short).
  function_tolerance: 1.0e-16
  parameter_tolerance: 1.0e-16
  pcg_max_iterations: 150
  pcg_relative_tolerance: 1.0e-8
  loss: huber
  loss_scale: 0.02           # metres (sparse and depth residuals)
compare:
  cost_tolerance: 1.0e-8     # relative gap to the CHOLMOD + Huber reference
