# Limited-memory BFGS (10 correction pairs, Armijo backtracking) on the same
# evaluator and manifolds: no linear solves at all, only gradients. Pick it
# when memory for the normal equations is short or as a baseline; it needs
# many more iterations than GN/LM on this least-squares problem and stops
# further from the optimum.
solver:
  type: lbfgs
  max_iterations: 300
  lbfgs_memory: 10
  lbfgs_armijo: 1.0e-4
  function_tolerance: 1.0e-12
compare:
  cost_tolerance: 2.0e-5     # relative gap to the CHOLMOD reference
