# Newton's method with the exact Hessian of the cost (the residuals' second
# derivatives where the terms have them, as the NIST models do; the bundling
# terms have none, so here the Hessian is central differences of the
# analytic gradient: 2n gradient evaluations per iteration), made positive
# definite by adding a multiple of the identity, and a strong-Wolfe line
# search. Quadratic convergence, dense n x n: small problems only (refused
# above 4000 tangent parameters). Pick it to see what the second-order term
# of the residuals adds over Gauss-Newton (little on bundling, where the
# residuals are small at the optimum: 7 Newton iterations against 4 GN steps
# on the regression problem, each costing 180 gradients) or for small
# costs that are not least squares.
solver:
  type: newton
  line_search: wolfe
  max_iterations: 50
  function_tolerance: 1.0e-14
compare:
  cost_tolerance: 1.0e-8     # relative gap to the CHOLMOD reference
