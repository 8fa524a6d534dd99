# Ceres Solver's Powell dogleg trust region with SPARSE_NORMAL_CHOLESKY:
# mixes the Gauss-Newton and steepest-descent steps inside a trust region.
# Pick it as the second Ceres opinion when LM's damping schedule struggles.
solver:
  type: ceres
  ceres_minimizer: dogleg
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
