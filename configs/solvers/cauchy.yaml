# Levenberg-Marquardt + PCG with a Cauchy loss (scale 2 cm): influence falls
# off as 1/r beyond the scale, stronger down-weighting than Huber while still
# smooth. Non-convex: start from a reasonable initialisation. Pick it for a
# moderate share of outliers.
solver:
  type: levenberg_marquardt
  linear: pcg
  max_iterations: 50
  pcg_max_iterations: 150
  pcg_relative_tolerance: 1.0e-8
  loss: cauchy
  loss_scale: 0.02           # metres
compare:
  cost_tolerance: 1.0e-8     # relative gap to the CHOLMOD + Cauchy reference
