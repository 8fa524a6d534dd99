# BFGS with the dense inverse-Hessian update and a strong-Wolfe line search
# (the curvature condition keeps the update positive definite). Superlinear
# near the optimum with gradients only, but it stores and updates an n x n
# matrix: O(n^2) memory and time per iteration, refused above 4000 tangent
# parameters (about 660 poses). Pick it for small problems without a good
# Gauss-Newton model (general smooth costs); for bundling gauss_newton is
# far faster (the 16-pose regression problem: about 420 BFGS iterations,
# n = 90, against 4 GN steps), and lbfgs is the same idea in O(n) memory.
solver:
  type: bfgs
  line_search: wolfe
  max_iterations: 1000
  line_search_sufficient_decrease: 1.0e-4
  line_search_curvature: 0.9
  function_tolerance: 1.0e-14
compare:
  cost_tolerance: 1.0e-6     # relative gap to the CHOLMOD reference
