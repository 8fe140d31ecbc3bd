# paper-tapes6: the paper's tape model (Table 2, Table 5 G1, Table 6 at 1500 N).
# Every value says where it comes from. "assumed" values are not in the paper; they were
# chosen (and the calibrated ones fitted) as documented in docs/CALIBRATION.md.
name: paper-tapes6
payload:
  mass_kg: 136.7            # calibrated on the lumped model (docs/CALIBRATION.md); the paper omits it
  cds_m2: 0.6031            # calibrated (docs/CALIBRATION.md): the payload's own drag area, 79 % of the one that holds it at v0; the paper's eq. 13 has none
pilot_chute:
  mass_kg: 3.80             # calibrated (docs/CALIBRATION.md): the drogue side, the pilot chute with what rides with it to line stretch (bridle, deployment bag); omitted by the paper (eq. 9 with 3860 N implies ~4 kg)
  s0_m2: 0.34            # paper Table 2
  cds_steady_m2: 0.43    # paper eq. 6
  cds_peak_m2: 6.0       # paper eq. 6 (a 14x overshoot: questionable, kept to reproduce)
  sigma_s: 0.025         # paper eq. 6
  ramp_s: 0.010          # paper eq. 6
  pflanz_k: 7.0          # paper eq. 5
  pflanz_n: 1.0          # paper eq. 5
lines:
  length_m: 24.0         # paper Table 2 (the "14.64 m" of the text is the folded part)
  n_lines: 10            # paper Table 2
  diameter_m: 0.001107  # the paper's node mass 1.345e-4 kg per 0.198 m (Table 2) at 704.8 kg/m^3 (paper_diameter_m())
  density_kg_m3: 704.8   # paper Table 2
  elastic_modulus_Pa: 1.089e10 # calibrated (docs/CALIBRATION.md): EA = 105 kN for the bundle, a braided textile cord's modulus on its gross section; Table 2's 1.412 GPa lets no tape matter
  damping_BA_Ns: 0.300      # assumed (docs/CALIBRATION.md): a textile cord's internal damping, loss factor BA omega_1 / EA = 1.5 % at the 24 m line's fundamental; the paper's 0.0099 (c = 0.05 N s/m per 0.198 m) leaves the ringing of the tape breaks undamped
  cd_normal: 1.2         # assumed: circular cylinder in cross-flow (Hoerner)
  cd_tangential: 0.0752     # calibrated (docs/CALIBRATION.md), <= 0.1: skin friction of a paying-out textile bundle; a smooth cable is ~0.01-0.02
  rated_strength_N: 419.2   # per line: E A strain_limit, the linear cord's strength at its break strain
  strain_limit: 0.04        # assumed: break strain of the cord, 4 %
pack:
  mass_kg: 0.0           # assumed: counted in payload.mass_kg
  friction_law: proportional_stowed # calibrated (docs/CALIBRATION.md): the grip falls as the stowed line shrinks
  friction_N: 440           # calibrated (docs/CALIBRATION.md): with the whole line stowed; the paper omits it
  friction_floor_fraction: 0.301 # calibrated (docs/CALIBRATION.md): the part of the grip left at line stretch (the mouth's closing flap)
tapes:
  positions_m: [3.4, 6.9, 10.3, 13.7, 17.1, 20.6]   # paper Table 5, G1
  break_strength_N: 1500.0                          # paper Table 5 / Table 6 (whole bundle)
flight:
  v0_m_s: 55.0           # paper Table 2
  flight_path_angle_deg: 90.0   # assumed: vertical fall (the paper's eq. 12-13 use full g)
  air_density_kg_m3: 1.156      # paper Table 2
  g_m_s2: 9.80665
  initial_extracted_length_m: 0.0
solver:
  t_end_s: 3.5           # >= 3 x the no-tape extraction time, so stagnation can be decided
  rtol: 1.0e-8
  atol: 1.0e-9
  output_dt_s: 2.0e-4
reduced:
  tape_contact: impedance  # the line's impact on a tape, sqrt(EA mu) v_rel + friction, as the lumped model sees it
  release: elastic         # docs/REDUCED_MODEL.md
  release_energy_returned: 0.2  # fitted to the lumped model (docs/LUMPED_MODEL.md section 5)
lumped:
  n_nodes: 122           # paper Table 2
