# Levenberg-Marquardt + PCG with Tukey's biweight (scale 5 cm): residuals
# beyond the scale get zero weight, i.e. are ignored. Strongly non-convex:
# only from a good start (after a first L2 or Huber solve). Pick it when
# gross outliers (wrong loop closures) must have no influence at all.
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
  loss: tukey
  loss_scale: 0.05           # metres
compare:
  cost_tolerance: 1.0e-8     # relative gap to the CHOLMOD + Tukey reference
