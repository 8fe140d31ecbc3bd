# Monte Carlo of examples/my_system.yaml (docs/GETTING_STARTED.md) under rigging and release
# tolerances, reduced model:
#   chuteline sweep examples/sweep_my_system.yaml --out runs/my-system-mc
# The tolerances are illustrative: 1 sigma of 5 % on the drogue-side mass (the canopy's packing),
# 20 % on the container friction, +-10 % on the ties, and the release speed 60 +- 3 m/s.
base: my_system.yaml      # relative to this file
model: reduced
mode: random
n_samples: 500
seed: 20261215
parameters:
  pilot_chute.mass_kg:    {dist: truncnormal, mean: 3.7, std: 0.185, low: 3.15, high: 4.25}
  pack.friction_N:        {dist: truncnormal, mean: 80.0, std: 16.0, low: 32.0, high: 128.0}
  tapes.break_strength_N: {dist: uniform, low: 360.0, high: 440.0}
  flight.v0_m_s:          {dist: normal, mean: 60.0, std: 3.0}
