# Ceres Solver's Levenberg-Marquardt with SPARSE_NORMAL_CHOLESKY over the
# autodiff versions of the same residuals: the independent check of the
# hand-written solvers (same energy, different code). Pick it to verify a
# result or to try Ceres features; it is several times slower (autodiff,
# per-block cost functions).
solver:
  type: ceres
  ceres_minimizer: lm
  ceres_linear_solver: sparse_normal_cholesky
  max_iterations: 100
  # Stop only when a step no longer changes the cost or the poses: the dense
  # association makes the energy piecewise smooth, and near the optimum the
  # accepted steps decrease it by ~1e-10 relative long before the end (on
  # tum_fr1_xyz_300 the default 1e-10 stopped 1e-7..1e-6 short).
  function_tolerance: 1.0e-16
  parameter_tolerance: 1.0e-16
  gradient_tolerance: 1.0e-20
compare:
  cost_tolerance: 1.0e-8     # relative gap to the CHOLMOD reference
