"""Verification of the lumped-mass line model (MODEL.md section 5)."""

from __future__ import annotations

import dataclasses
import math
import subprocess
import sys

import numpy as np
import pytest
from lumped_lines import line_constants, taut_line_problem

from chuteline.config import Config, load_config
from chuteline.continuous_line import snatch_characteristics
from chuteline.errors import ConfigError, SimulationError
from chuteline.line_bundle import axial_stiffness_N, mass_per_length_kg_m
from chuteline.models import lumped as LM
from chuteline.models.lumped import (
    build_problem,
    effective_damping_Ns,
    run_problem,
    simulate_lumped,
    stability_limit_s,
    with_changes,
)
from chuteline.models.reduced import simulate_reduced

# the default line bundle (EA, mu from chuteline.line_bundle's defaults)
# the textbook wave and stability checks on the paper's bundle: E 4 GPa, its own damping BA
# (c = 0.05 N s/m per 0.198 m segment), not the presets' stiffer, damped cord
CFG = load_config("paper-notape", ["lines.elastic_modulus_Pa=4.0e9", "lines.damping_BA_Ns=0.0099"])
EA, MU, L, C_WAVE, Z, TAU = line_constants(CFG.lines)


def default_ba(n: int) -> float:
    return effective_damping_Ns(CFG, L / (n - 1))


def peak_tension(n, m_end, dv, t_end, ba, onset, m_body=None):
    prob = taut_line_problem(
        EA_N=EA, mu_kg_m=MU, length_m=L, n=n, m_end_kg=m_end, m_body_kg=m_body, dv_m_s=dv,
        t_end_s=t_end, BA_Ns=ba, onset_s=onset, field_dt_s=t_end,
    )  # fmt: skip
    return run_problem(prob).res["snatch_N"]


# ---------------------------------------------------------------- textbook checks


def test_elastic_wave_speed_and_impact_tension():
    """A taut line fixed at the far end, its near end pulled suddenly at v (n = 200)."""
    n, v = 200, 5.0
    prob = taut_line_problem(
        EA_N=EA, mu_kg_m=MU, length_m=L, n=n, m_end_kg=1e9, m_body_kg=None, dv_m_s=v,
        t_end_s=1.8 * TAU, BA_Ns=default_ba(n), onset_s=0.0, field_dt_s=TAU / 500,
    )  # fmt: skip
    run = run_problem(prob)
    f = LM.fields_dataset(run)
    t = f["time"].values
    T = f["tension_N"].values
    plateau = v * Z
    arrivals = []
    for s_at in (0.25, 0.75):
        i = int(round(s_at * (n - 1)))
        k = int(np.argmax(T[:, i] >= 0.5 * plateau))
        arrivals.append(t[k])
    speed = 0.5 * L / (arrivals[1] - arrivals[0])
    assert speed == pytest.approx(C_WAVE, rel=0.02)
    # plateau behind the front, before the reflection from the fixed end comes back
    i = int(round(0.25 * (n - 1)))
    window = (t > 0.5 * TAU) & (t < 1.6 * TAU)
    assert np.mean(T[window, i]) == pytest.approx(plateau, rel=0.03)


def test_momentum_conserved_through_releases_and_breaks():
    """No gravity, no drag; the pilot chute 30 m/s slower; tapes on: momentum to 1e-9."""
    cfg = load_config(
        "paper-tapes6",
        ["flight.g_m_s2=0", "pack.friction_N=20", "tapes.break_strength_N=80", "solver.t_end_s=1.5"],
    )
    prob = with_changes(build_problem(cfg), rho_kg_m3=0.0, ft_kg_m2=0.0, fn_kg_m2=0.0)
    vy0 = prob.vy0.copy()
    vy0[-1] += 30.0  # falling: +y is slower
    prob = dataclasses.replace(prob, vy0=vy0)
    res = LM.result_from_run(run_problem(prob))
    s = res.summary
    assert s.extraction_time_s is not None, "the line must snap taut for the test to mean anything"
    assert s.tapes_broken == cfg.tapes.count
    ts = res.timeseries
    px, py = ts["momentum_x_kg_m_s"].values, ts["momentum_y_kg_m_s"].values
    assert np.max(np.abs(ts["external_impulse_y_N_s"].values)) == 0.0
    p0 = math.hypot(px[0], py[0])
    drift = np.max(np.hypot(px - px[0], py - py[0]))
    assert drift / p0 < 1e-9
    # and relative to the momentum the line exchanged (pilot chute 30 m/s)
    assert drift / (cfg.pilot_chute.mass_kg * 30.0) < 1e-9
    # the tapes really took load (releases and breaks happened under tension)
    assert all(e.peak_tension_N is not None and e.peak_tension_N >= 80.0 for e in s.tapes)


@pytest.fixture(scope="module")
def tapes6_short():
    return simulate_lumped(load_config("paper-tapes6", ["solver.t_end_s=1.4"]))


def test_energy_balance_everything_on(tapes6_short):
    """kinetic + elastic + dissipated (damping, drag, friction, pickup) = work of gravity."""
    ts = tapes6_short.timeseries
    gained = (ts["kinetic_J"] + ts["elastic_J"] - ts["kinetic_J"][0] - ts["elastic_J"][0]).values
    lost = (ts["damping_J"] + ts["drag_J"] + ts["friction_J"] + ts["pickup_J"]).values
    wg = ts["work_gravity_J"].values
    resid = gained + lost - wg
    assert abs(resid[-1]) < 0.01 * wg[-1]
    # stricter: within 1 % of what the line itself dissipated (drag, mostly the pilot
    # chute's, is 10 x larger and would hide a missing term)
    own = (ts["damping_J"] + ts["friction_J"] + ts["pickup_J"]).values
    assert np.max(np.abs(resid)) < 0.01 * own[-1]
    assert ts["friction_J"].values[-1] > 0 and ts["pickup_J"].values[-1] > 0


# ---------------------------------------------------------------- snatch of a line with mass


@pytest.mark.parametrize("ratio", [0.01, 0.1])
def test_snatch_smooth_onset_matches_characteristics(ratio):
    """Damping off, relative velocity ramped over 3 transits: the exact peak within 3 %."""
    m_end = MU * L / ratio
    dv = 10.0
    t_end = 1.6 * 0.5 * math.pi * math.sqrt(m_end * L / EA)
    exact = snatch_characteristics(EA, MU, L, None, m_end, dv, t_end, onset_s=3 * TAU, n_per_transit=800)
    errs = [abs(peak_tension(n, m_end, dv, t_end, 0.0, 3 * TAU) / exact.peak_N - 1) for n in (50, 200)]
    assert errs[1] < 0.03
    assert errs[1] <= errs[0]


def test_sudden_onset_undamped_overshoots_and_does_not_converge():
    ratio, dv = 0.1, 10.0
    m_end = MU * L / ratio
    t_end = 1.6 * 0.5 * math.pi * math.sqrt(m_end * L / EA)
    exact = snatch_characteristics(EA, MU, L, None, m_end, dv, t_end, n_per_transit=800).peak_N
    over = [peak_tension(n, m_end, dv, t_end, 0.0, 0.0) / exact - 1 for n in (50, 100, 200)]
    assert min(over) > 0.05  # dispersive ringing at the front
    assert over[2] >= over[0]  # refining does not help


def test_sudden_onset_peak_converges_at_default_damping():
    ratio, dv = 0.01, 10.0
    m_end = MU * L / ratio
    t_end = 1.6 * 0.5 * math.pi * math.sqrt(m_end * L / EA)
    peaks = [peak_tension(n, m_end, dv, t_end, default_ba(n), 0.0) for n in (50, 100, 200, 400)]
    d = np.abs(np.diff(peaks)) / peaks[-1]
    assert d[2] < d[1] < d[0]
    assert d[2] < 0.01
    exact = snatch_characteristics(EA, MU, L, None, m_end, dv, t_end, n_per_transit=800).peak_N
    assert peaks[-1] == pytest.approx(exact, rel=0.03)  # the damping takes little off the peak


# ---------------------------------------------------------------- convergence and stability


@pytest.mark.slow
@pytest.mark.parametrize("preset", ["paper-tapes6", "paper-notape"])
def test_presets_converged_at_their_node_count(preset):
    """Halving the step and doubling the node count move t_extract, dv and snatch by < 0.2 %."""
    n = LM.default_n_nodes(load_config(preset))
    d = CFG.lumped.dt_safety

    def key(*over):
        s = simulate_lumped(load_config(preset, ["solver.t_end_s=1.2", *over])).summary
        return np.array([s.extraction_time_s, s.straightening_dv_m_s, s.snatch_load_N])

    base = key()
    half_step = key(f"lumped.dt_safety={d / 2}")
    twice_n = key(f"lumped.n_nodes={2 * n}")
    assert np.all(np.abs(half_step / base - 1) < 0.002), half_step / base - 1
    assert np.all(np.abs(twice_n / base - 1) < 0.002), twice_n / base - 1


def test_convergence_in_nodes_with_tapes_residual():
    """paper-tapes6 at 122, 244, 488 nodes. 122 -> 244 moves t_extract, dv and snatch by < 0.2 %;
    at 488 nodes the 1500 N tapes take no momentum and the run is the no-tape one (t_extract
    1.7 % shorter, dv 4.4 % higher): a residual docs/CALIBRATION.md documents."""
    rows = []
    for n in (122, 244, 488):
        s = simulate_lumped(load_config("paper-tapes6", [f"lumped.n_nodes={n}", "solver.t_end_s=1.2"])).summary
        rows.append([s.extraction_time_s, s.straightening_dv_m_s, s.snatch_load_N])
    rows = np.array(rows)
    assert np.all(np.abs(rows[1] / rows[0] - 1) < 0.002), rows
    move = rows[2] / rows[1] - 1
    assert -0.025 < move[0] < 0 and 0 < move[1] < 0.06 and abs(move[2]) < 0.01, move
    notape = simulate_lumped(load_config("paper-notape", ["solver.t_end_s=1.2"])).summary
    assert rows[2][1] == pytest.approx(notape.straightening_dv_m_s, rel=0.002)


def _chain_energy(x, v, m, k):
    return 0.5 * np.sum(m * v * v) + 0.5 * np.sum(k * np.diff(np.concatenate([[0.0], x, [0.0]])) ** 2)


def _rk2_chain(n, dt, steps, c_seg, rng):
    """Explicit RK2 (Heun) on the linear chain of the line, both ends fixed; energy growth."""
    l0 = L / (n - 1)
    m = np.full(n - 2, MU * l0)
    k = EA / l0

    def acc(x, v):
        xe = np.concatenate([[0.0], x, [0.0]])
        ve = np.concatenate([[0.0], v, [0.0]])
        f = k * (xe[2:] - 2 * xe[1:-1] + xe[:-2]) + c_seg * (ve[2:] - 2 * ve[1:-1] + ve[:-2])
        return f / m

    x = 1e-4 * rng.standard_normal(n - 2)
    v = np.zeros(n - 2)
    e0 = _chain_energy(x, v, m, k)
    for _ in range(steps):
        a1 = acc(x, v)
        x1, v1 = x + dt * v, v + dt * a1
        a2 = acc(x1, v1)
        x, v = x + 0.5 * dt * (v + v1), v + 0.5 * dt * (a1 + a2)
        if not np.isfinite(x).all():
            return math.inf
    return _chain_energy(x, v, m, k) / e0


def test_symplectic_step_stable_where_rk2_blows_up():
    n = 122
    l0 = L / (n - 1)
    ba = default_ba(n)
    period = math.pi * l0 / C_WAVE  # the segment period of MODEL.md section 5
    m_node = np.full(n, MU * l0)
    dt_default = CFG.lumped.dt_safety * stability_limit_s(m_node, np.full(n - 1, l0), EA, ba)
    rng = np.random.default_rng(1)
    # explicit RK2 with the line's own damping BA: blows up near a tenth of the segment period
    # (at P / 9; and at our step, which is longer), is fine at a twentieth
    c_line = CFG.lines.damping_BA_Ns * CFG.lines.n_lines / l0
    assert _rk2_chain(n, period / 9, 3000, c_line, rng) > 1e6
    assert _rk2_chain(n, dt_default, 3000, c_line, rng) > 1e6
    assert _rk2_chain(n, period / 20, 3000, c_line, rng) < 1.0
    assert dt_default > period / 9
    # the production kernel at its default step, pre-stretched line (all segments taut),
    # every mode excited through the free nodes (both ends held: the 1e9 kg end at rest), no
    # damping at all: the perturbation's energy oscillates (symplectic Euler's shadow energy at
    # omega_max dt ~ 1.2) but does not grow from the first 4000 steps to the next 4000
    prob = taut_line_problem(
        EA_N=EA, mu_kg_m=MU, length_m=L, n=n, m_end_kg=1e9, m_body_kg=None, dv_m_s=0.0,
        t_end_s=8000 * dt_default, BA_Ns=0.0, field_dt_s=1.0,
    )  # fmt: skip
    free = (np.arange(n) > 0) & (np.arange(n) < n - 1)
    prob = dataclasses.replace(prob, dt_s=dt_default, y0=prob.y0 * 1.01, vy0=0.05 * rng.standard_normal(n) * free)
    ts = LM.timeseries_dataset(run_problem(prob))
    e_static = ts["elastic_J"].values[0]
    e = (ts["kinetic_J"] + ts["elastic_J"]).values - e_static
    assert np.all(np.isfinite(e)) and e[0] > 0
    half = len(e) // 2
    assert 0.3 < e.min() / e[0] and e.max() / e[0] < 2.5
    assert e[half:].max() < 1.1 * e[:half].max()


# ---------------------------------------------------------------- tapes, stagnation, events


def test_strong_tape_keeps_its_node_and_stagnates():
    ov = ["tapes.positions_m=[6.9]", "tapes.break_strength_N=1.0e6", "solver.t_end_s=1.5"]
    cfg = load_config("paper-tapes6", ov)
    res = simulate_lumped(cfg)
    s = res.summary
    e = s.tapes[0]
    assert e.t_reach_s is not None and e.t_break_s is None
    assert s.stagnated and s.stagnation_time_s is not None and s.stagnation_time_s >= e.t_reach_s
    assert s.extraction_time_s is None and s.straightening_dv_m_s is None and s.snatch_load_N is None
    # the tape's node and everything below it never left the pack
    j = LM.tape_nodes(cfg, res.fields.sizes["s_norm"])[0]
    assert np.all(res.fields["alpha"].values[:, : j + 1] == 0.0)
    assert e.peak_tension_N < 1.0e6
    # same verdict as the reduced model
    assert simulate_reduced(cfg).summary.stagnated


def test_summary_keys_fields_and_units(tapes6_short):
    res = tapes6_short
    red = simulate_reduced(load_config("paper-tapes6", ["solver.t_end_s=1.4"]))
    assert set(red.summary_dict()) - {"release_loss_J", "stages", "adequacy"} <= set(res.summary_dict())
    assert set(red.timeseries.data_vars) - {"stage"} <= set(res.timeseries.data_vars)
    f = res.fields
    assert f["tension_N"].dims == ("time", "s_norm")
    assert f["s_norm"].values[0] == 0.0 and f["s_norm"].values[-1] == 1.0
    for name in ("tension_N", "alpha", "v_x_m_s", "v_y_m_s", "x_m", "y_m", "dT_dt_N_per_s"):
        assert "units" in f[name].attrs
    for name in res.timeseries.data_vars:
        assert "units" in res.timeseries[name].attrs
    a = f["alpha"].values
    assert a.min() >= 0.0 and a.max() <= 1.0
    assert np.all(np.diff(a, axis=0) >= 0)  # deployment never reverses
    s = res.summary
    assert s.tapes_broken == 6 and not s.stagnated
    assert s.snatch_load_N >= max(s.snatch_load_payload_end_N, s.snatch_load_pilot_end_N)
    assert {"max_dT_dt_N_per_s", "max_dT_dt_s_norm", "max_dT_dt_time_s"} <= set(s.extra)
    # the tapes break in order, each after it was reached
    times = [(e.t_reach_s, e.t_break_s) for e in s.tapes]
    assert all(r <= b for r, b in times)
    assert all(b1 < r2 for (_, b1), (r2, _) in zip(times, times[1:], strict=False))
    # extracted length reaches the line length at stretch
    ts = res.timeseries
    assert float(ts["extracted_length_m"].sel(time=s.extraction_time_s + 0.01, method="nearest")) == pytest.approx(L)


def test_default_node_counts():
    assert LM.default_n_nodes(load_config("paper-tapes6")) == 122
    assert LM.default_n_nodes(load_config("paper-notape")) == 100


# ---------------------------------------------------------------- bad input


def test_bad_input_messages_name_the_field():
    with pytest.raises(ConfigError, match="lumped.n_nodes"):
        load_config("paper-tapes6", ["lumped.n_nodes=9"])
    with pytest.raises(ConfigError, match=r"lumped\.dt_s .*stability limit"):
        build_problem(load_config("paper-tapes6", ["lumped.dt_s=0.01"]))
    with pytest.raises(ConfigError, match="tapes.positions_m"):
        load_config("paper-tapes6", ["tapes.positions_m=[3.4, 30.0]", "tapes.break_strength_N=1500"])
    with pytest.raises(ConfigError, match=r"tapes\.positions_m\[0\].*same node"):
        build_problem(load_config("paper-tapes6", ["tapes.positions_m=[10.1, 10.15]", "tapes.break_strength_N=1500"]))


def test_unstable_step_stops_with_a_clear_error():
    prob = build_problem(load_config("paper-tapes6", ["solver.t_end_s=0.3"]))
    prob = dataclasses.replace(prob, dt_s=3.0 * prob.dt_limit_s)
    with pytest.raises(SimulationError, match=r"unstable.*lumped\.dt_safety"):
        run_problem(prob)


def test_cli_exit_2_for_a_step_above_the_limit(tmp_path):
    r = subprocess.run(
        [sys.executable, "-m", "chuteline.cli", "simulate", "paper-tapes6", "--model", "lumped",
         "--out", str(tmp_path / "o"), "--set", "lumped.dt_s=0.01"],
        capture_output=True, text=True, timeout=300,
    )  # fmt: skip
    assert r.returncode == 2
    assert "lumped.dt_s" in r.stderr and "stability limit" in r.stderr
    assert not (tmp_path / "o").exists()


# ---------------------------------------------------------------- nodes at tapes, no hidden numerics


@pytest.mark.parametrize("n", [61, 122, 244, 977])
def test_every_tape_lies_exactly_on_a_node(n):
    cfg = load_config("paper-tapes6", [f"lumped.n_nodes={n}"])
    s, nodes = LM.node_grid(cfg, n)
    L_line = cfg.lines.length_m
    assert len(s) == n and s[0] == 0.0 and s[-1] == 1.0
    assert np.all(np.diff(s) > 0)
    for pos, j in zip(cfg.tapes.positions_m, nodes, strict=True):
        assert s[j] * L_line == pytest.approx(L_line - pos, abs=1e-9)
    # segments stay close to the nominal length (uniform between tapes)
    h = np.diff(s) * (n - 1)
    assert h.min() > 1 - (cfg.tapes.count + 1) / (n - 1) and h.max() < 1 + (cfg.tapes.count + 1) / (n - 1)
    prob = build_problem(cfg)
    assert prob.l0.sum() == pytest.approx(L_line, rel=1e-12)
    assert prob.m_node[:-1].sum() + prob.m_node[-1] - cfg.pilot_chute.mass_kg == pytest.approx(
        mass_per_length_kg_m(cfg.lines) * L_line, rel=1e-12
    )
    assert [int(i) for i in np.nonzero(prob.tape_of_node >= 0)[0]] == sorted(nodes)


def test_no_tapes_gives_the_uniform_grid():
    cfg = load_config("paper-notape")
    s, nodes = LM.node_grid(cfg, 100)
    assert nodes == [] and np.allclose(s, np.linspace(0, 1, 100), rtol=0, atol=1e-15)


def test_default_damping_is_the_lines_own():
    cfg = load_config("paper-tapes6")
    assert Config().lumped.numerical_damping_ratio == 0.0
    from chuteline.line_bundle import internal_damping_Ns

    assert build_problem(cfg).p["BA_Ns"] == internal_damping_Ns(cfg.lines)
    z = load_config("paper-tapes6", ["lumped.numerical_damping_ratio=0.1"])
    added = build_problem(z).p["BA_Ns"] - internal_damping_Ns(cfg.lines)
    assert added == pytest.approx(0.1 * cfg.lines.length_m / 121 * math.sqrt(EA_T6 * MU_T6), rel=1e-12)


CFG_T6 = load_config("paper-tapes6")
EA_T6 = axial_stiffness_N(CFG_T6.lines)
MU_T6 = mass_per_length_kg_m(CFG_T6.lines)


def law_tension(f, it):
    """Segment tensions from the written positions, velocities and line constants, N."""
    x, y = f["x_m"].values[it], f["y_m"].values[it]
    vx, vy = f["v_x_m_s"].values[it], f["v_y_m_s"].values[it]
    l0 = f["rest_length_m"].values
    dx, dy = np.diff(x), np.diff(y)
    ln = np.hypot(dx, dy)
    rate = (np.diff(vx) * dx + np.diff(vy) * dy) / np.where(ln > 0, ln, 1.0)
    T = (f.attrs["axial_stiffness_N"] * (ln - l0) + f.attrs["damping_BA_N_s"] * rate) / l0
    return np.where(ln > l0, np.maximum(T, 0.0), 0.0)


def test_written_tension_is_the_law_at_every_segment_with_tapes():
    """fields.nc: x, y, v, EA, BA and T = max(0, (EA (l - l0) + BA dl/dt) / l0) give the tension.

    On paper-tapes6 through all six tape holds and breaks, line stretch and the snatch; also at
    the tape segments and the payload segment, where a rest length once drifted.
    """
    cfg = load_config("paper-tapes6", ["solver.t_end_s=1.2", "lumped.output_dt_s=2e-4"])
    res = simulate_lumped(cfg)
    f = res.fields
    el = f["segment_elastic"].values.astype(bool)
    Tw = f["segment_tension_N"].values
    tape_nodes = LM.tape_nodes(cfg, f.sizes["s_norm"])
    held_checked = 0
    worst = 0.0
    for it in range(f.sizes["time"]):
        Tl = law_tension(f, it)
        e = el[it]
        worst = max(worst, float(np.max(np.abs(Tl[e] - Tw[it, e]) / np.maximum(Tw[it, e], 1.0), initial=0.0)))
        # a segment not elastic is stowed (0) or being drawn out (the pack friction, <= F)
        assert np.all(Tw[it, ~e] <= cfg.pack.friction_N * (1 + 1e-12))
        held_checked += sum(1 for j in tape_nodes if e[j] and Tw[it, j] > cfg.pack.friction_N)
    assert worst < 1e-6
    assert held_checked > 20, "tape segments under load must be among the checked ones"
    assert el[-1, 0], "the payload segment is elastic after line stretch"
    # node tension is the mean of its segments
    T = f["tension_N"].values
    assert np.allclose(T[:, 1:-1], 0.5 * (Tw[:, :-1] + Tw[:, 1:]), rtol=1e-12, atol=1e-9)


def test_tape_break_peak_and_contact_without_rest_length_change():
    """The tape records its load; the junction starts at the friction force (no step overshoot)."""
    # at the paper's BA: the preset's 0.3 N s adds BA / l0 v_rel (~0.4 kN) to the junction at once
    over = ["solver.t_end_s=0.2", "solver.output_dt_s=1e-5", "lines.damping_BA_Ns=0.0099"]
    cfg = load_config("paper-tapes6", over)
    res = simulate_lumped(cfg)
    e = res.summary.tapes[0]
    ts = res.timeseries
    t = ts["time"].values
    T = ts["tension_pack_mouth_N"].values
    k = int(np.searchsorted(t, e.t_reach_s))
    # at the reach the junction carries the pack friction plus its damper, not F + k v dt
    assert T[k] < cfg.pack.friction_N + 0.2 * cfg.pack.friction_N
    # the tape's load rises to its strength and no further: there it breaks
    assert e.peak_tension_N == cfg.tapes.break_strength_N[0]


OTHER_SYSTEM = [
    "lines.length_m=9", "lines.n_lines=12", "tapes.positions_m=[1.8, 3.6, 5.4, 7.2]",
    "tapes.break_strength_N=400", "payload.mass_kg=90", "flight.v0_m_s=60",
    "flight.flight_path_angle_deg=45", "solver.t_end_s=0.6",
]  # fmt: skip


def test_peak_inflation_is_the_pilot_chutes_own_and_converges():
    """A 9 m bundle with four 400 N tapes in the inflation window: the peak inflation tension is
    the pilot chute's own (before the first tape is reached), converged in n, and the reduced
    model reports the same quantity; tape loads stay in the tape events, at most F_break."""
    peaks = []
    for n in (61, 122, 244):
        s = simulate_lumped(load_config("paper-tapes6", [*OTHER_SYSTEM, f"lumped.n_nodes={n}"])).summary
        first_reach = min(e.t_reach_s for e in s.tapes if e.t_reach_s is not None)
        assert s.peak_inflation_time_s <= first_reach
        assert all(e.peak_tension_N <= e.break_strength_N for e in s.tapes if e.t_break_s is not None)
        peaks.append(s.peak_inflation_tension_N)
    assert max(peaks) / min(peaks) - 1 < 0.02, peaks
    red = simulate_reduced(load_config("paper-tapes6", OTHER_SYSTEM)).summary
    assert red.peak_inflation_time_s <= min(e.t_reach_s for e in red.tapes if e.t_reach_s is not None)
    assert red.peak_inflation_tension_N == pytest.approx(peaks[-1], rel=0.03)


def test_stowage_geometry_is_not_a_parameter():
    """No fold geometry acts in either model, so none is offered: the keys are refused."""
    for key in ("pack.stowage.fold_height_m=0.3", "pack.stowage.folded_s_start=0.1"):
        with pytest.raises(ConfigError, match="pack.stowage"):
            load_config("paper-tapes6", [key])
    # the stowed line is written where it acts: at the pack mouth, with the payload
    res = simulate_lumped(load_config("paper-tapes6", ["solver.t_end_s=0.05"]))
    f = res.fields
    stowed = f["alpha"].values[-1] == 0.0
    assert stowed.sum() > 10
    assert np.allclose(f["x_m"].values[-1, stowed], f["x_m"].values[-1, 0])
    assert np.allclose(f["y_m"].values[-1, stowed], f["y_m"].values[-1, 0])


# ---------------------------------------------------------------- stop rule (ring-down window)


def _same(a, b, path="summary"):
    """Assert two summary values are identical (floats bit for bit; nan equals nan)."""
    if isinstance(a, dict):
        assert a.keys() == b.keys(), f"{path}: keys differ"
        for k in a:
            _same(a[k], b[k], f"{path}.{k}")
    elif isinstance(a, (list, tuple)):
        assert len(a) == len(b), f"{path}: lengths differ"
        for i, (x, y) in enumerate(zip(a, b, strict=True)):
            _same(x, y, f"{path}[{i}]")
    elif isinstance(a, float) and isinstance(b, float) and math.isnan(a):
        assert math.isnan(b), f"{path}: nan against {b}"
    else:
        assert a == b, f"{path}: {a!r} with the stop rule against {b!r} without"


STOP_CASES = {
    "tapes6": ("paper-tapes6", []),
    "notape": ("paper-notape", []),
    "stagnation": ("paper-tapes6", ["tapes.positions_m=[6.9]", "tapes.break_strength_N=1.0e6", "lumped.n_nodes=61"]),
    "notape-heavy": ("paper-notape", ["payload.mass_kg=200.0", "lumped.n_nodes=61"]),
}


@pytest.mark.slow
@pytest.mark.parametrize("case", list(STOP_CASES))
def test_stop_rule_keeps_every_summary_quantity_and_the_series_up_to_the_stop(case):
    name, ov = STOP_CASES[case]
    on = simulate_lumped(load_config(name, ov))
    off = simulate_lumped(load_config(name, [*ov, "lumped.stop_after_ringdown=false"]))
    assert load_config(name, ov).lumped.stop_after_ringdown, "the stop rule is on by default"
    _same(dataclasses.asdict(on.summary), dataclasses.asdict(off.summary))
    t_on = on.timeseries["time"].values
    t_off = off.timeseries["time"].values
    assert t_off[-1] == pytest.approx(load_config(name).solver.t_end_s, abs=load_config(name).solver.output_dt_s)
    if on.summary.extraction_time_s is None:  # no line stretch: runs to t_end as before
        assert len(t_on) == len(t_off)
        assert case == "stagnation" and on.summary.stagnated
    else:
        assert t_on[-1] < 0.6 * t_off[-1], "the stop rule ended the run after the ring-down window"
        w = LM.ringdown_window_s(load_config(name, ov))
        assert on.summary.extraction_time_s + w <= t_on[-1] < on.summary.extraction_time_s + w + 1e-3
        assert on.summary.extra["budget_time_s"] == t_on[-1]
    n = len(t_on)
    np.testing.assert_array_equal(t_on, t_off[:n])
    for v in on.timeseries.data_vars:
        np.testing.assert_array_equal(on.timeseries[v].values, off.timeseries[v].values[:n], err_msg=v)
    nf = on.fields.sizes["time"]
    for v in on.fields.data_vars:
        a, b = on.fields[v].values, off.fields[v].values[:nf]
        if v == "dT_dt_N_per_s":  # the rate at the last sample needs the next interval
            a, b = a[:-1], b[:-1]
        np.testing.assert_array_equal(a, b, err_msg=v)


def test_ringdown_window_is_two_bulk_periods():
    cfg = load_config("paper-tapes6")
    ea, mu, length = line_constants(cfg.lines)[:3]
    m_p = cfg.payload.mass_kg + cfg.pack.mass_kg
    m_d = cfg.pilot_chute.mass_kg + mu * length
    period = 2 * math.pi * math.sqrt(m_p * m_d / (m_p + m_d) / (ea / length))
    assert LM.ringdown_window_s(cfg) == pytest.approx(2 * period, rel=1e-12)
    assert LM.ringdown_window_s(load_config("paper-tapes6", ["lumped.ringdown_periods=0.5"])) == pytest.approx(
        0.5 * period, rel=1e-12
    )
