# Ceres Solver's Powell dogleg trust region with SPARSE_NORMAL_CHOLESKY:
# mixes the Gauss-Newton and steepest-descent steps inside a trust region.
# Pick it as the second Ceres opinion when LM's damping schedule struggles.
solver:
  type: ceres
  ceres_minimizer: dogleg
  ceres_linear_solver: sparse_normal_cholesky
  max_iterations: 50
compare:
  cost_tolerance: 1.0e-8     # relative gap to the CHOLMOD reference
