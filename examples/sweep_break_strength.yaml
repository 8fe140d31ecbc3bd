# Grid over the tape break strength (the paper's Table 6 study, finer), with a small Monte Carlo
# of pack friction at each grid point (the same 20 draws at every strength: common random
# numbers, so the strengths compare without sampling noise between them).
#   chuteline sweep examples/sweep_break_strength.yaml --out runs/break_strength
base: paper-tapes6
mode: grid
n_samples: 20
seed: 7
overrides:
  solver.t_end_s: 3.5
parameters:
  tapes.break_strength_N: {values: [500, 1000, 1500, 2000, 2250, 2500, 2600, 2650, 2750, 3000, 3500]}
  pack.friction_N:        {dist: normal, mean: 480.0, std: 30.0}
