# Binding tapes or slip ties on examples/my_system.yaml (docs/GETTING_STARTED.md), reduced model:
# the four 400 N ties become stow loops that let the line slide through them at their strength
# (tapes.law: slip) over a slip length from 0 (the same as a tape of that strength) to 1 m,
# at three strengths. Each slid metre costs the line its tie's strength in joules, so longer
# slips bring the line to stretch slower and snatch it less.
#   chuteline sweep examples/sweep_slip_ties.yaml --out runs/slip-ties
base: my_system.yaml      # relative to this file
model: reduced
mode: grid
overrides:
  tapes.law: slip
  tapes.slip_length_m: 0.0   # the grid below sets it for each case
parameters:
  tapes.slip_length_m:    {values: [0.0, 0.1, 0.2, 0.4, 0.7, 1.0]}
  tapes.break_strength_N: {values: [200.0, 400.0, 800.0]}
