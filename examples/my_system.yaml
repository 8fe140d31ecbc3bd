# my-system: a lines-first system that is not the paper's, set up from nothing
# (docs/GETTING_STARTED.md walks through every value).
#
# A 90 kg store at 60 m/s on a 45 deg descending flight path at about 2000 m. Its container
# holds a 9 m bundle of 12 suspension lines, tied to the container by 4 break ties of 400 N.
# The pilot chute pulls the deployment bag (with the canopy inside) off the store; the lines
# pay out of the container, pilot-chute (canopy) end first.
#
# No 'base:' line: every physical parameter is given here, so nothing of another parachute
# is inherited. Numerical settings (solver, reduced, lumped) take the built-in defaults.
#   chuteline show examples/my_system.yaml --sources
#   chuteline simulate examples/my_system.yaml --model reduced --out mine-reduced
#   chuteline simulate examples/my_system.yaml --model lumped --out mine-lumped
name: my-system
payload:
  mass_kg: 90.0            # the store with its container and risers (the stowed lines are added by the model)
  cds_m2: 0.25             # the store's drag area (Cd 0.8 on a 0.63 m diameter), from its aerodynamic data
pilot_chute:
  mass_kg: 3.7             # drogue side: pilot chute 0.3 + bridle 0.1 + bag 0.3 + canopy in the bag 3.0 kg
  s0_m2: 0.8               # nominal area of the pilot chute (D0 = 1.01 m)
  cds_steady_m2: 0.6       # steady drag area (Cd 0.75 on S0), from its drop tests
  cds_peak_m2: 1.0         # opening overshoot: an opening-load factor of 1.7
  sigma_s: 0.02            # width of the overshoot
  ramp_s: 0.01             # rise time of the steady drag after release
  pflanz_k: 7.0            # Pflanz fill constant K (t_f = K D0 / v0)
  pflanz_n: 1.0            # Pflanz velocity exponent n
lines:
  length_m: 9.0            # suspension-line length, from the riser links to the canopy skirt
  n_lines: 12
  diameter_m: 0.0016       # braided aramid cord
  density_kg_m3: 1100.0    # of the cord: weighed, 2.2 g/m per line
  elastic_modulus_Pa: 2.0e10   # effective modulus of the braided cord, from its load-strain curve
  damping_BA_Ns: 0.01      # internal damping per line (the paper's value; not measured)
  cd_normal: 1.2           # circular cylinder in cross-flow
  cd_tangential: 0.1       # skin friction of a paying-out, flapping bundle: an estimate, to be calibrated
  rated_strength_N: 2000.0 # rated break strength of one line
  strain_limit: 0.04       # break strain of aramid cord, 3-4 %
pack:
  mass_kg: 0.0             # counted in payload.mass_kg
  friction_law: constant
  friction_N: 80.0         # pull needed to draw the bundle out of the container, measured on the bench
  friction_floor_fraction: 0.0  # no effect with the constant law
tapes:
  positions_m: [1.8, 3.6, 5.4, 7.2]   # from the pilot-chute (canopy) end: evenly spaced, k L / 5
  break_strength_N: 400.0             # each tie, as a whole-bundle force
  stretch_at_break_m: 0.0             # rigid ties (a textile tie stretches 5-20 mm before it breaks)
flight:
  v0_m_s: 60.0
  flight_path_angle_deg: 45.0   # below the horizontal
  air_density_kg_m3: 1.007      # standard atmosphere at 2000 m
