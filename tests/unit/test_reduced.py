"""Reduced two-body model: analytical limits, conservation, events, snatch, stagnation."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import HealthCheck, example, given, settings
from hypothesis import strategies as st

from chuteline.config import load_config, preset_names
from chuteline.line_bundle import axial_stiffness_N
from chuteline.models.reduced import energy_budget, integrate, result_from_run, simulate_reduced
from chuteline.snatch import peak_total_force_N, reduced_mass_kg

# A line of (almost) no mass: the density is the smallest positive value that keeps mu > 0.
MASSLESS = "lines.density_kg_m3=1e-9"


def _cfg(*ov, base="paper-notape"):
    return load_config(base, list(ov))


def _assert_tension_only(r, tol_N: float = 1e-6) -> None:
    """No compressive line force anywhere in a run's time series or summary (tol_N: the event
    location's residual)."""
    ts, s = r.timeseries, r.summary
    assert float(ts.tension_pilot_end_N.min()) >= -tol_N
    assert float(ts.tension_pack_mouth_N.min()) >= -tol_N
    for v in (s.peak_inflation_tension_N, s.snatch_load_N, s.snatch_load_pilot_end_N, s.max_tension_N):
        assert v is None or v >= 0.0
    assert all(e.peak_tension_N is None or e.peak_tension_N >= 0.0 for e in s.tapes)


def test_free_fall_without_drag_friction_or_tapes():
    c = _cfg(
        "pilot_chute.cds_steady_m2=0",
        "pilot_chute.cds_peak_m2=0",
        "pack.friction_N=0",
        "payload.cds_m2=0",
        "lines.cd_tangential=0",
        "solver.t_end_s=2.0",
    )
    r = simulate_reduced(c)
    ts = r.timeseries
    t = ts.time.values
    g, v0 = c.flight.g_m_s2, c.flight.v0_m_s
    np.testing.assert_allclose(ts.payload_v_along_path_m_s, v0 + g * t, rtol=1e-10)
    np.testing.assert_allclose(ts.pilot_chute_v_along_path_m_s, v0 + g * t, rtol=1e-10)
    np.testing.assert_allclose(ts.payload_along_path_m, v0 * t + 0.5 * g * t**2, rtol=1e-9, atol=1e-9)
    assert r.summary.extraction_time_s is None  # nothing pulls the line out
    assert np.all(ts.extracted_length_m.values < 1e-9)


def test_quadratic_drag_closed_form():
    """No gravity, no friction, massless line, constant drag area: x_d = (m/k) ln(1 + k v0 t / m)."""
    c = _cfg(
        "flight.g_m_s2=0",
        "pack.friction_N=0",
        "payload.cds_m2=0",
        "lines.cd_tangential=0",
        MASSLESS,
        "pilot_chute.cds_peak_m2=0.43",
        "pilot_chute.ramp_s=1e-9",
        "solver.t_end_s=0.8",
        "pilot_chute.mass_kg=2.0",
    )
    r = simulate_reduced(c)
    ts = r.timeseries
    t = ts.time.values
    m = c.pilot_chute.mass_kg + 1e-9 * 0  # line mass is negligible
    k = 0.5 * c.flight.air_density_kg_m3 * 0.43
    v0 = c.flight.v0_m_s
    y_exact = v0 * t - (m / k) * np.log1p(k * v0 * t / m)
    sel = t < r.summary.extraction_time_s if r.summary.extraction_time_s else slice(None)
    np.testing.assert_allclose(ts.extracted_length_m.values[sel], y_exact[sel], rtol=2e-6, atol=1e-7)


def _snatch_only(zeta: float, integrator: str = "dopri5"):
    """Pilot chute slowed by a short drag pulse early, then free flight to an undisturbed snatch."""
    m_pc, m_body = 2.0, 60.0
    base = _cfg(MASSLESS)
    EA = axial_stiffness_N(base.lines)
    L = base.lines.length_m
    k = EA / L
    m_eff = reduced_mass_kg(m_body, m_pc)
    ba_line = 2 * zeta * math.sqrt(k * m_eff) * L / base.lines.n_lines
    c = _cfg(
        MASSLESS,
        "flight.g_m_s2=0",
        "pack.friction_N=0",
        "payload.cds_m2=0",
        "lines.cd_tangential=0",
        "pilot_chute.cds_steady_m2=0",
        "pilot_chute.cds_peak_m2=3.0",
        "pilot_chute.sigma_s=0.004",
        "pilot_chute.pflanz_k=2.0",
        f"pilot_chute.mass_kg={m_pc}",
        f"payload.mass_kg={m_body}",
        f"lines.damping_BA_Ns={ba_line}",
        "solver.t_end_s=3.0",
        f"solver.integrator={integrator}",
    )
    return c, k, ba_line * base.lines.n_lines / L, m_eff


@pytest.mark.parametrize("zeta", [0.0, 0.1, 0.2, 0.3])
def test_snatch_matches_damped_mass_spring(zeta):
    c, k, cc, m_eff = _snatch_only(zeta)
    s = simulate_reduced(c, record=False).summary
    assert s.extraction_time_s is not None
    expected = peak_total_force_N(s.straightening_dv_m_s, k, cc, m_eff)
    assert s.snatch_load_N == pytest.approx(expected, rel=1e-3)
    assert s.snatch_closed_form_N == pytest.approx(expected, rel=1e-12)
    if zeta == 0.0:
        assert s.snatch_load_N == pytest.approx(s.straightening_dv_m_s * math.sqrt(k * m_eff), rel=1e-3)


def test_integrators_agree(tapes6):
    a = simulate_reduced(tapes6, record=False).summary
    b = simulate_reduced(
        tapes6.model_copy(update={"solver": tapes6.solver.model_copy(update={"integrator": "scipy"})}),
        record=False,
    ).summary
    assert a.tapes_broken == b.tapes_broken and a.stagnated == b.stagnated
    for ea, eb in zip(a.tapes, b.tapes, strict=True):
        for x, y in ((ea.t_reach_s, eb.t_reach_s), (ea.t_break_s, eb.t_break_s)):
            assert (x is None) == (y is None)
            if x is not None:
                assert x == pytest.approx(y, abs=1e-6)
    if a.extraction_time_s is not None:
        assert a.extraction_time_s == pytest.approx(b.extraction_time_s, abs=1e-6)
        assert a.snatch_load_N == pytest.approx(b.snatch_load_N, rel=1e-5)


def _event_times(s):
    out = [s.extraction_time_s or -1.0]
    for e in s.tapes:
        out += [e.t_reach_s or -1.0, e.t_break_s or -1.0]
    return np.array(out)


@pytest.mark.parametrize("preset", ["paper-notape", "paper-tapes6"])
def test_event_times_converge_with_tolerance(preset):
    a = simulate_reduced(load_config(preset), record=False).summary
    b = simulate_reduced(load_config(preset, ["solver.rtol=1e-9", "solver.atol=1e-10"]), record=False).summary
    np.testing.assert_allclose(_event_times(a), _event_times(b), atol=1e-6)


def test_strong_tape_stagnates():
    c = _cfg("tapes.positions_m=[5.0]", "tapes.break_strength_N=1e7")
    s = simulate_reduced(c, record=False).summary
    assert s.stagnated
    assert s.tapes_broken == 0
    assert s.extraction_time_s is None and s.straightening_dv_m_s is None and s.snatch_load_N is None
    assert s.stagnation_time_s is not None and s.stagnation_time_s >= s.tapes[0].t_reach_s
    assert 0 < s.tapes[0].peak_tension_N < 1e7


def test_weak_tape_breaks_at_contact():
    # break strength below the damper's contact jump c v_rel: breaks the instant it is reached
    c = _cfg("tapes.positions_m=[5.0]", "tapes.break_strength_N=1e-3")
    s = simulate_reduced(c, record=False).summary
    e = s.tapes[0]
    assert e.t_break_s == e.t_reach_s
    assert e.substage_b_ms == 0.0
    assert not s.stagnated and s.extraction_time_s is not None


@pytest.mark.parametrize("preset", ["paper-notape", "paper-tapes6"])
def test_energy_budget_closes(preset):
    run = integrate(load_config(preset, ["tapes.break_strength_N=900"] if preset == "paper-tapes6" else []))
    b0, b = energy_budget(run, 0.0), energy_budget(run, run.t_final)
    lhs = b["kinetic_J"] + b["elastic_J"] + b["friction_J"] + b["pickup_J"] + b["damping_J"] + b["release_J"]
    rhs = b0["kinetic_J"] + b["work_gravity_J"] + b["work_drag_J"]
    assert lhs == pytest.approx(rhs, rel=1e-6)  # 0.1 % would do; the budget closes far tighter
    for k in ("friction_J", "pickup_J", "damping_J", "release_J"):
        assert b[k] >= -1e-9
    # the dissipations are not negligible: the check has teeth
    assert b["friction_J"] + b["release_J"] > 1e-3 * rhs


@pytest.mark.parametrize("preset", ["paper-notape", "paper-tapes6"])
def test_momentum_changes_only_by_external_forces(preset):
    run = integrate(load_config(preset, ["tapes.break_strength_N=900"] if preset == "paper-tapes6" else []))
    b0, b = energy_budget(run, 0.0), energy_budget(run, run.t_final)
    assert b["momentum_kg_m_s"] == pytest.approx(b0["momentum_kg_m_s"] + b["external_impulse_N_s"], rel=1e-8)


def test_summary_round_trip(tapes6, tmp_path):
    import json

    r = simulate_reduced(tapes6, record=False)
    d = json.loads(r.summary_json())
    p = tmp_path / "summary.json"
    p.write_text(json.dumps(d))
    assert load_config(str(p)) == tapes6
    for key in (
        "extraction_time_s",
        "straightening_dv_m_s",
        "snatch_load_N",
        "snatch_closed_form_N",
        "snatch_paper_eq9_N",
        "peak_inflation_tension_N",
        "peak_inflation_time_s",
        "stagnated",
        "stagnation_time_s",
        "tapes_total",
        "tapes_broken",
        "tapes",
        "max_line_strain",
        "line_strength_margin",
        "model",
        "chuteline_version",
        "config",
    ):
        assert key in d


def test_peak_inflation_tension_is_the_window_maximum(notape):
    r = simulate_reduced(notape)
    ts = r.timeseries
    s = r.summary
    w = ts.time.values <= s.peak_inflation_time_s + 0.2
    win = ts.tension_pilot_end_N.values[ts.time.values <= 0.084 + 3 * 0.025]
    assert s.peak_inflation_tension_N >= win.max() - 1e-6
    assert s.peak_inflation_tension_N <= win.max() * 1.01
    assert w.any()


def test_tension_never_negative_and_stages(tapes6):
    r = simulate_reduced(tapes6)
    ts = r.timeseries
    assert np.all(ts.tension_pilot_end_N.values >= -1e-6)
    assert np.all(ts.tension_pack_mouth_N.values >= 0)
    assert ts.tension_pack_mouth_N.attrs["units"] == "N"
    # the extracted length never decreases
    assert np.all(np.diff(ts.extracted_length_m.values) >= -1e-9)


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(
    length=st.floats(5.0, 30.0),
    n_lines=st.integers(2, 20),
    d=st.floats(0.0008, 0.003),
    cd_t=st.floats(0.005, 0.5),
    m_pc=st.floats(0.2, 6.0),
    cds=st.floats(0.1, 2.0),
    fric=st.floats(0.0, 800.0),
    n_tapes=st.integers(0, 6),
    fb=st.floats(100.0, 5000.0),
    payload=st.floats(20.0, 300.0),
    v0=st.floats(20.0, 80.0),
    angle=st.floats(10.0, 90.0),
)
# a pilot-end tension that dips through zero and back within one integrator step
@example(length=9.9375, n_lines=2, d=0.002953229665141063, cd_t=0.078125, m_pc=5.7890625, cds=0.611328125,
         fric=360.0, n_tapes=5, fb=2660.0, payload=50.5, v0=55.0, angle=13.5)
def test_random_valid_parameters(length, n_lines, d, cd_t, m_pc, cds, fric, n_tapes, fb, payload, v0, angle):
    pos = [round(length * k / (n_tapes + 1), 6) for k in range(1, n_tapes + 1)]
    c = _cfg(
        f"lines.length_m={length}",
        f"lines.n_lines={n_lines}",
        f"lines.diameter_m={d}",
        f"lines.cd_tangential={cd_t}",
        f"pilot_chute.mass_kg={m_pc}",
        f"pilot_chute.cds_steady_m2={cds}",
        f"pilot_chute.cds_peak_m2={4 * cds}",
        f"pack.friction_N={fric}",
        f"tapes.positions_m={pos}",
        f"tapes.break_strength_N={fb}",
        f"payload.mass_kg={payload}",
        f"flight.v0_m_s={v0}",
        f"flight.flight_path_angle_deg={angle}",
        "solver.t_end_s=2.0",
    )
    run = integrate(c)
    r = result_from_run(run, record=True)
    s = r.summary
    assert run.t_final == pytest.approx(c.solver.t_end_s)
    # tension-only; with (almost) no pack friction the first 1e-6 M_pc / mu of line may read T_top
    # a few 0.01 N below zero (MIN_FREE_LINE_MASS_FRACTION)
    _assert_tension_only(r, tol_N=1e-6 if fric >= 1.0 else 0.1)
    b0, b = energy_budget(run, 0.0), energy_budget(run, run.t_final)
    lhs = b["kinetic_J"] + b["elastic_J"] + b["friction_J"] + b["pickup_J"] + b["damping_J"] + b["release_J"]
    assert lhs == pytest.approx(b0["kinetic_J"] + b["work_gravity_J"] + b["work_drag_J"], rel=1e-6)
    assert b["momentum_kg_m_s"] == pytest.approx(b0["momentum_kg_m_s"] + b["external_impulse_N_s"], rel=1e-8)
    breaks = [e.t_break_s for e in s.tapes if e.t_break_s is not None]
    assert breaks == sorted(breaks)
    assert s.tapes_broken == len(breaks)
    # tapes break in order: no tape breaks after an unbroken one
    flags = [e.t_break_s is not None for e in s.tapes]
    assert flags == sorted(flags, reverse=True)
    assert s.stagnated == (s.tapes_broken < s.tapes_total and s.tapes[s.tapes_broken].t_reach_s is not None)


def test_snatch_ends(tapes6):
    s = simulate_reduced(tapes6, record=False).summary
    # the spring tension is the payload-end value; the pilot-chute end is less by the force that
    # accelerates the extracted line lumped with the drogue side
    assert s.snatch_load_payload_end_N == s.snatch_load_N
    assert 0 < s.snatch_load_pilot_end_N < s.snatch_load_N


def test_impedance_contact_breaks_a_tape_the_damper_contact_does_not():
    import math

    from chuteline.line_bundle import mass_per_length_kg_m
    from chuteline.pack import friction_force_N

    base = _cfg("tapes.positions_m=[5.0]", "tapes.break_strength_N=1e7")
    t_reach = simulate_reduced(base, record=False).summary.tapes[0].t_reach_s
    # v_rel at contact, from the run without the tape reaching its strength
    r = simulate_reduced(base)
    ts = r.timeseries.sel(time=t_reach, method="nearest")
    v_rel = float(ts.payload_v_along_path_m_s - ts.pilot_chute_v_along_path_m_s)
    z = math.sqrt(axial_stiffness_N(base.lines) * mass_per_length_kg_m(base.lines))
    contact = friction_force_N(base.pack, 5.0, base.lines.length_m) + z * v_rel  # the grip at the tape
    fb = 0.97 * contact  # above the damper's jump c v_rel (< 1 N), below the impact load
    for mode, at_once in (("impedance", True), ("damper", False)):
        c = _cfg("tapes.positions_m=[5.0]", f"tapes.break_strength_N={fb}", f"reduced.tape_contact={mode}")
        e = simulate_reduced(c, record=False).summary.tapes[0]
        assert (e.t_break_s == e.t_reach_s) == at_once, mode


def test_elastic_release_fraction_zero_is_absorb_and_more_returned_extracts_sooner():
    over = ["tapes.break_strength_N=2000"]
    absorb = simulate_reduced(_cfg(*over, "reduced.release=absorb", base="paper-tapes6"), record=False).summary
    runs = [
        simulate_reduced(
            _cfg(*over, "reduced.release=elastic", f"reduced.release_energy_returned={r}", base="paper-tapes6"),
            record=False,
        )
        for r in (0.0, 0.2, 0.5, 1.0)
    ]
    assert runs[0].summary.extraction_time_s == pytest.approx(absorb.extraction_time_s, rel=1e-9)
    times = [r.summary.extraction_time_s for r in runs]
    assert times == sorted(times, reverse=True) and times[-1] < 0.97 * times[0]
    losses = [r.summary.extra["release_loss_J"] for r in runs]
    assert losses == sorted(losses, reverse=True) and losses[-1] >= 0.0


@pytest.mark.parametrize("release", ["absorb", "elastic"])
def test_budgets_close_with_either_release(release):
    run = integrate(load_config("paper-tapes6", ["tapes.break_strength_N=2000", f"reduced.release={release}"]))
    b0, b = energy_budget(run, 0.0), energy_budget(run, run.t_final)
    lhs = b["kinetic_J"] + b["elastic_J"] + b["friction_J"] + b["pickup_J"] + b["damping_J"] + b["release_J"]
    assert lhs == pytest.approx(b0["kinetic_J"] + b["work_gravity_J"] + b["work_drag_J"], rel=1e-6)
    assert b["momentum_kg_m_s"] == pytest.approx(b0["momentum_kg_m_s"] + b["external_impulse_N_s"], rel=1e-8)


def test_wave_contact_keeps_the_impact_on_the_tape_load():
    # 'wave' adds F + sqrt(EA mu) v_rel at contact to the tape load while it holds: the tape
    # breaks sooner than with 'impedance', and the recorded peak reaches the strength
    over = ["tapes.positions_m=[10.0]", "tapes.break_strength_N=2000"]
    imp = simulate_reduced(_cfg(*over, "reduced.tape_contact=impedance"), record=False).summary.tapes[0]
    wave = simulate_reduced(_cfg(*over, "reduced.tape_contact=wave"), record=False).summary.tapes[0]
    assert imp.t_reach_s == pytest.approx(wave.t_reach_s, abs=1e-9)
    assert 0 < wave.substage_b_ms < imp.substage_b_ms
    assert wave.peak_tension_N == pytest.approx(2000.0, rel=1e-6)


# ------------------------------------------------------------------ tension-only line


@pytest.mark.parametrize("strength", [None, 500.0, 2500.0])
@pytest.mark.parametrize("preset", preset_names())
def test_tension_only_on_every_preset(preset, strength):
    over = [] if strength is None else [f"tapes.break_strength_N={strength}"]
    run = integrate(load_config(preset, over))
    _assert_tension_only(result_from_run(run))
    # the presets' bundle is far draggier per kg than the pilot chute: the line goes slack at
    # the pilot chute when the pull at the mouth drops (at the stretch at least)
    assert run.detachments


def test_slack_pilot_chute_flies_free():
    """While the line is slack at the pilot chute, the pilot chute is a falling body with
    quadratic drag: dv/dt = g' - k v^2, k = rho CdS / (2 M_pc), whose solution from v0 > v_inf
    is v(t) = v_inf / tanh(g' t / v_inf + artanh(v_inf / v0)), v_inf = sqrt(g' / k)."""
    c = _cfg("pilot_chute.cds_peak_m2=0.43", "pilot_chute.mass_kg=2.0")  # CdS constant after the ramp
    run = integrate(c)
    free = [sg for sg in run.segments if sg.mode.pc_free and sg.t1 - sg.t0 > 1e-3]
    assert free
    g = c.flight.g_m_s2
    k = 0.5 * c.flight.air_density_kg_m3 * c.pilot_chute.cds_steady_m2 / c.pilot_chute.mass_kg
    v_inf = math.sqrt(g / k)
    for sg in free:
        t = np.linspace(sg.t0, sg.t1, 50)
        y = sg.sampler(t)
        vc0 = y[0, 11]
        assert vc0 > v_inf
        exact = v_inf / np.tanh(g * (t - sg.t0) / v_inf + math.atanh(v_inf / vc0))
        np.testing.assert_allclose(y[:, 11], exact, rtol=1e-6)
        # the pilot chute stays ahead of the line's end (the slack is open)
        assert np.all(y[1:, 10] - y[1:, 2] > -1e-9)
