# Six tapes on the paper-tapes6 line: positions and common strength with the lowest snatch load,
# full extraction with >= 99 % probability under the tolerances below (illustrative; the paper
# states none), the paper's >= 2 m spacing. Verified on the lumped solver.
#   chuteline optimize examples/optimize_tapes6.yaml --out runs/optimize
base: paper-tapes6
n_tapes: 6
min_spacing_m: 2.0
strength_N: [500, 3000]
maxiter: 30
popsize: 10
seed: 1
verify_model: lumped
robust:
  n_samples: 200
  probability: 0.99
  strength_scatter: 0.1
  tolerances:
    pilot_chute.mass_kg: {dist: truncnormal, mean: 2.0, std: 0.1, low: 1.7, high: 2.3}
    pack.friction_N:     {dist: truncnormal, mean: 390.0, std: 39.0, low: 270.0, high: 510.0}
