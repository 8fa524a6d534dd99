# Gradient descent (steepest descent) with a strong-Wolfe line search: the
# first method of the lectures, on the same evaluator and manifolds. Each
# iteration costs only gradients (and the line search's), but convergence is
# linear with a rate set by the condition number: on the 16-pose regression
# problem 500 iterations end 2e-3 above the optimum (GN needs 4). Pick it to
# teach or as the slowest baseline; never for production solves (use
# gauss_newton, or lbfgs when the normal equations do not fit in memory).
solver:
  type: gradient_descent
  line_search: wolfe
  max_iterations: 500
  line_search_sufficient_decrease: 1.0e-4
  line_search_curvature: 0.9
  function_tolerance: 1.0e-14
compare:
  cost_tolerance: 5.0e-3     # relative gap to the CHOLMOD reference
