# Levenberg-Marquardt + PCG with a Cauchy loss (scale 2 cm): influence falls
# off as 1/r beyond the scale, stronger down-weighting than Huber while still
# smooth. Non-convex: start from a reasonable initialisation. Pick it for a
# moderate share of outliers.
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
  loss: cauchy
  loss_scale: 0.02           # metres
compare:
  cost_tolerance: 1.0e-8     # relative gap to the CHOLMOD + Cauchy reference
