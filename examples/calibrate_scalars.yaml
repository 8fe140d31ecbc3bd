# Fit the pilot-chute side mass and the pack friction to the paper's 1500 N headline
# (Table 5 G1 / Table 6): extraction time 1.048 s and dv 25.6 m/s. Two targets, two unknowns:
# no residual variance is left, so the uncertainties follow from the targets' sigmas alone.
#   chuteline calibrate examples/calibrate_scalars.yaml --out runs/calibration_scalars
base: paper-tapes6
parameters:
  pilot_chute.mass_kg: {low: 0.5, high: 6.0}
  pack.friction_N:     {low: 50.0, high: 800.0}
targets:
  extraction_time_s:    {value: 1.048, sigma: 0.005}
  straightening_dv_m_s: {value: 25.6, sigma: 0.3}
