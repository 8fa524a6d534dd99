# Levenberg-Marquardt with PCG: damped steps (H + lambda diag(H)) solved by
# block-Jacobi PCG, iterated to convergence. Pick it when GN overshoots
# (large initial errors, robust losses) and the problem is too large to
# factorise; it costs rejected steps and more PCG iterations than GN.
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
  lm_initial_lambda: 1.0e-4
compare:
  cost_tolerance: 1.0e-8     # relative gap to the CHOLMOD reference
