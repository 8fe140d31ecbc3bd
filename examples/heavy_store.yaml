# heavy-store: a lines-first system that is not the paper's, the base of the surrogate's worked
# example (docs/SURROGATE.md section 5):
#   chuteline train --arch cpu-fast --base examples/heavy_store.yaml --vary tapes.count=1:3 \
#       --vary tapes.positions_m=2:10 --vary tapes.break_strength_N=4000:10000 --vary payload.mass_kg=200:300 ...
#
# A 250 kg store at 70 m/s on a 60 deg descending flight path at about 1000 m. Its container
# holds a 12 m bundle of 16 nylon suspension lines, held by 3 break ties of 7000 N (the
# training varies their count, positions and strengths, and the store's mass).
# No 'base:' line: every physical parameter is given here. Numerical settings take the
# built-in defaults.
name: heavy-store
payload:
  mass_kg: 250.0           # the store with its container and risers
  cds_m2: 0.4              # the store's drag area (Cd 0.8 on a 0.8 m diameter)
pilot_chute:
  mass_kg: 6.0             # drogue side: pilot chute 0.6 + bridle 0.2 + bag 0.4 + canopy in the bag 4.8 kg
  s0_m2: 1.5               # nominal area of the pilot chute (D0 = 1.38 m)
  cds_steady_m2: 1.1       # steady drag area (Cd 0.73 on S0)
  cds_peak_m2: 1.8         # opening overshoot: an opening-load factor of 1.6
  sigma_s: 0.025           # width of the overshoot
  ramp_s: 0.01             # rise time of the steady drag after release
  pflanz_k: 7.0            # Pflanz fill constant K (t_f = K D0 / v0)
  pflanz_n: 1.0            # Pflanz velocity exponent n
lines:
  length_m: 12.0           # suspension-line length, from the riser links to the canopy skirt
  n_lines: 16
  diameter_m: 0.002        # braided nylon cord
  density_kg_m3: 1140.0    # of nylon 6.6: 3.6 g/m per line
  elastic_modulus_Pa: 3.0e9    # effective modulus of the braided nylon cord
  damping_BA_Ns: 0.05      # internal damping per line (an estimate for braided nylon)
  cd_normal: 1.2           # circular cylinder in cross-flow
  cd_tangential: 0.1       # skin friction of a paying-out bundle: an estimate
  rated_strength_N: 2500.0 # rated break strength of one line
  strain_limit: 0.2        # break strain of nylon cord, 15-25 %
pack:
  mass_kg: 0.0             # counted in payload.mass_kg
  friction_law: constant
  friction_N: 150.0        # pull needed to draw the bundle out of the container
  friction_floor_fraction: 0.0  # no effect with the constant law
tapes:
  positions_m: [3.0, 6.0, 9.0]   # from the pilot-chute (canopy) end
  break_strength_N: 7000.0       # each tie, as a whole-bundle force
  stretch_at_break_m: 0.0        # rigid ties
flight:
  v0_m_s: 70.0
  flight_path_angle_deg: 60.0    # below the horizontal
  air_density_kg_m3: 1.112       # standard atmosphere at 1000 m
