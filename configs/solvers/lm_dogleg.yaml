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
  max_iterations: 50
compare:
  cost_tolerance: 1.0e-8     # relative gap to the CHOLMOD reference
