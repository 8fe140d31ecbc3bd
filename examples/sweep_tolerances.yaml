# Monte Carlo of paper-tapes6 under manufacturing / rigging tolerances (reduced model).
#   chuteline sweep examples/sweep_tolerances.yaml --out runs/tolerances
# The tolerances below are illustrative (the paper states none), around the preset's values
# (3.4 kg, 480 N, 1500 N): 1 sigma of 5 % on the pilot-chute side mass and 10 % on pack friction
# (both truncated at +-3 sigma), +-10 % (uniform) on the tape strength.
base: paper-tapes6
model: reduced
mode: random
n_samples: 1000
seed: 20240611
parameters:
  pilot_chute.mass_kg:    {dist: truncnormal, mean: 3.4, std: 0.17, low: 2.89, high: 3.91}
  pack.friction_N:        {dist: truncnormal, mean: 480.0, std: 48.0, low: 336.0, high: 624.0}
  tapes.break_strength_N: {dist: uniform, low: 1350.0, high: 1650.0}
  flight.v0_m_s:          {dist: normal, mean: 55.0, std: 1.5}
