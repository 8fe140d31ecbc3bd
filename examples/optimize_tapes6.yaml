# Six tapes on the paper-tapes6 line: positions and common strength with the lowest straightening
# tension (snatch load), searched with the shipped surrogate (feasibility and event times from the
# reduced model), the 8 best distinct ones (>= 1 m RMS apart) verified on the lumped solver; full extraction with >= 99 %
# probability under the tolerances below (illustrative; the paper states none), in a Monte Carlo
# on the lumped solver, with a bisection on the strength if the winner falls short; the paper's
# >= 2 m spacing. The strength range is the surrogate's trained range (1000-2000 N, its model.json).
#   chuteline optimize examples/optimize_tapes6.yaml --out runs/optimize
base: paper-tapes6
n_tapes: 6
min_spacing_m: 2.0
strength_N: [1000, 2000]
search_model: surrogate
surrogate_dir: cpu
maxiter: 15
popsize: 8
seed: 1
verify_model: lumped
verify_top: 8
robust:
  n_samples: 200
  probability: 0.99
  seed: 0
  strength_scatter: 0.1
  strength_tol_N: 25
  tolerances:
    pilot_chute.mass_kg: {dist: truncnormal, mean: 3.4, std: 0.17, low: 2.9, high: 3.9}
    pack.friction_N:     {dist: truncnormal, mean: 480.0, std: 48.0, low: 336.0, high: 624.0}
