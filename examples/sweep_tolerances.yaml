# Monte Carlo of paper-tapes6 under manufacturing / rigging tolerances (reduced model).
#   chuteline sweep examples/sweep_tolerances.yaml --out runs/tolerances
# The tolerances below are illustrative (the paper states none): 1 sigma of 5 % on the
# pilot-chute side mass, 10 % on pack friction, +-10 % (uniform) on the tape strength.
base: paper-tapes6
model: reduced
mode: random
n_samples: 1000
seed: 20240611
parameters:
  pilot_chute.mass_kg:    {dist: truncnormal, mean: 2.0, std: 0.1, low: 1.7, high: 2.3}
  pack.friction_N:        {dist: truncnormal, mean: 390.0, std: 39.0, low: 270.0, high: 510.0}
  tapes.break_strength_N: {dist: uniform, low: 1350.0, high: 1650.0}
  flight.v0_m_s:          {dist: normal, mean: 55.0, std: 1.5}
