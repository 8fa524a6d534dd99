# Gauss-Newton with an exact sparse Cholesky (CHOLMOD) of the normal
# equations: the reference answer (DESIGN.md "beyond BundleFusion"). Pick it
# for the exact optimum of problems up to a few thousand poses; each step
# factorises, so it gets slow where fill-in grows (dense loop closures).
solver:
  type: gauss_newton
  linear: cholmod
  max_iterations: 30
compare:
  cost_tolerance: 1.0e-9     # it is the reference
