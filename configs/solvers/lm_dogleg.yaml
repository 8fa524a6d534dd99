# Powell's dogleg trust region on the Gauss-Newton model with an exact
# CHOLMOD solve: each iteration factorises once, and rejected steps only
# shrink the radius (no refactorisation, unlike LM's lambda). Pick it beside
# gn_cholmod when Gauss-Newton steps overshoot; it needs a factorisation, so
# not for problems that only PCG can solve (use lm_pcg).
solver:
  type: levenberg_marquardt
  trust_region: dogleg
  linear: cholmod
  lm_scaling: minpack
  max_iterations: 100
  # Stop only when a step no longer changes the cost or the poses: the dense
  # association makes the energy piecewise smooth, and near the optimum the
  # accepted steps decrease it by ~1e-10 relative long before the end (on
  # tum_fr1_xyz_300 the default 1e-10 stopped 1e-7..1e-6 short).
  function_tolerance: 1.0e-16
  parameter_tolerance: 1.0e-16
compare:
  cost_tolerance: 1.0e-8     # relative gap to the CHOLMOD reference
