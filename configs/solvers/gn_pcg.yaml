# Gauss-Newton with preconditioned conjugate gradients: BundleFusion's global
# (keyframe) schedule, 3 GN steps of up to 150 block-Jacobi PCG iterations on
# the assembled 6x6-block normal equations (Dai et al. 2017, sec. 5).
# Pick it to see what the paper's fixed budget reaches: fast, no
# factorisation, but the step count is fixed, so it may stop short of the
# optimum on a badly initialised problem.
solver:
  type: gauss_newton
  linear: pcg
  max_iterations: 3          # GN steps
  pcg_max_iterations: 150    # PCG iterations per step
  pcg_relative_tolerance: 1.0e-6
compare:
  # Relative gap (final - reference) / reference to the CHOLMOD reference
  # cost that this config is expected to close (tests/regression).
  cost_tolerance: 1.0e-6
