# Fit the pilot-chute side mass and the pack friction of paper-tapes6 to a tension trace at
# the pilot-chute end. data/synthetic_trace.csv was made by the model itself (mass 3.4 kg,
# friction 480 N, 1 kHz, 1 ms sensor window, noise sigma 30 N; make_synthetic_trace.py), so the
# fit should return those values within its uncertainties.
#   chuteline calibrate examples/calibrate_trace.yaml --out runs/calibration
base: paper-tapes6
overrides:
  solver.t_end_s: 1.4       # the trace ends at 1.25 s; no need to integrate further
parameters:
  pilot_chute.mass_kg: {initial: 2.55, low: 0.5, high: 6.0}
  pack.friction_N:     {initial: 360.0, low: 50.0, high: 800.0}
trace:
  file: data/synthetic_trace.csv
  time_column: t_s
  tension_column: tension_N
  sigma_N: 30.0
