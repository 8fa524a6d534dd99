# Ceres Solver's Levenberg-Marquardt with SPARSE_NORMAL_CHOLESKY over the
# autodiff versions of the same residuals: the independent check of the
# hand-written solvers (same energy, different code). Pick it to verify a
# result or to try Ceres features; it is several times slower (autodiff,
# per-block cost functions).
solver:
  type: ceres
  ceres_minimizer: lm
  ceres_linear_solver: sparse_normal_cholesky
  max_iterations: 50
compare:
  cost_tolerance: 1.0e-8     # relative gap to the CHOLMOD reference
