# The same search on the reduced model alone (no surrogate, so no trained-range limit on the
# strength). The reduced model's lowest snatch loads sit at its stagnation cliff, so the search
# winner is not robust on it: with the Monte Carlo on the reduced model (robust.model; the
# lumped solver's cliff lies higher, so this is the stricter check) the strength is bisected
# until full extraction reaches 99 %. The candidates and the final design are verified on the
# lumped solver.
#   chuteline optimize examples/optimize_tapes6_reduced.yaml --out runs/optimize-reduced
base: paper-tapes6
n_tapes: 6
min_spacing_m: 2.0
strength_N: [500, 3000]
search_model: reduced
maxiter: 15
popsize: 8
seed: 1
verify_model: lumped
verify_top: 3
robust:
  n_samples: 200
  probability: 0.99
  seed: 0
  strength_scatter: 0.1
  strength_tol_N: 25
  reference: false
  model: reduced
  tolerances:
    pilot_chute.mass_kg: {dist: truncnormal, mean: 3.4, std: 0.17, low: 2.9, high: 3.9}
    pack.friction_N:     {dist: truncnormal, mean: 480.0, std: 48.0, low: 336.0, high: 624.0}
