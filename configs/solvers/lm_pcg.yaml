# Levenberg-Marquardt with PCG: damped steps (H + lambda diag(H)) solved by
# block-Jacobi PCG, iterated to convergence. Pick it when GN overshoots
# (large initial errors, robust losses) and the problem is too large to
# factorise; it costs rejected steps and more PCG iterations than GN.
solver:
  type: levenberg_marquardt
  linear: pcg
  max_iterations: 50
  pcg_max_iterations: 150
  pcg_relative_tolerance: 1.0e-8
  lm_initial_lambda: 1.0e-4
compare:
  cost_tolerance: 1.0e-8     # relative gap to the CHOLMOD reference
