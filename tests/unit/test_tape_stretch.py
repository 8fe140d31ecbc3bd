"""Elastic binding tapes (``tapes.stretch_at_break_m``): a tape spring k_t = F_break / stretch in
series with the held line, in both models (MODEL.md section 3)."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from chuteline.config import load_config
from chuteline.errors import ConfigError
from chuteline.line_bundle import axial_stiffness_N, mass_per_length_kg_m
from chuteline.models import _reduced_kernel as RK
from chuteline.models import lumped as LM
from chuteline.models.lumped import simulate_lumped
from chuteline.models.reduced import Mode, _Integrator, parameter_vector, simulate_reduced
from chuteline.snatch import reduced_mass_kg
from chuteline.tapes import Tapes

# ---------------------------------------------------------------- configuration


def test_stretch_broadcasts_defaults_to_rigid_and_is_checked():
    t = Tapes(positions_m=(1.0, 2.0), break_strength_N=5.0, stretch_at_break_m=0.01)
    assert t.stretch_at_break_m == (0.01, 0.01)
    assert [t.stretch_m(i) for i in range(2)] == [0.01, 0.01]
    rigid = Tapes(positions_m=(1.0, 2.0), break_strength_N=5.0)
    assert rigid.stretch_at_break_m == () and rigid.stretch_m(1) == 0.0
    for bad in ("-0.001", "2.0", "[0.01, 0.02]"):
        with pytest.raises(ConfigError, match="stretch_at_break_m"):
            load_config("paper-tapes6", [f"tapes.stretch_at_break_m={bad}"])
    per_tape = load_config("paper-tapes6", ["tapes.stretch_at_break_m=[0, 0.005, 0.01, 0.01, 0.02, 0.02]"])
    assert per_tape.tapes.stretch_m(4) == 0.02


# ---------------------------------------------------------------- limit: a stiff tape is rigid


def test_zero_stretch_is_bit_identical_and_a_tiny_one_tends_to_rigid():
    base = ["solver.t_end_s=1.2"]
    rigid = simulate_lumped(load_config("paper-tapes6", base), record=False).summary
    zero = simulate_lumped(load_config("paper-tapes6", [*base, "tapes.stretch_at_break_m=0"]), record=False).summary
    assert (zero.extraction_time_s, zero.straightening_dv_m_s, zero.snatch_load_N) == (
        rigid.extraction_time_s,
        rigid.straightening_dv_m_s,
        rigid.snatch_load_N,
    )
    # k_t = F_break / 1 um = 1.5e9 N/m against the segment's EA / l0 = 5.3e5 N/m: the tension
    # differs from the rigid tape's by O(k_j / k_t) ~ 4e-4, and every tape breaks at the same step
    tiny = simulate_lumped(load_config("paper-tapes6", [*base, "tapes.stretch_at_break_m=1e-6"]), record=False)
    s = tiny.summary
    assert [e.t_break_s for e in s.tapes] == [e.t_break_s for e in rigid.tapes]
    assert s.extraction_time_s == pytest.approx(rigid.extraction_time_s, rel=1e-5)
    assert s.straightening_dv_m_s == pytest.approx(rigid.straightening_dv_m_s, rel=1e-5)
    assert s.snatch_load_N == pytest.approx(rigid.snatch_load_N, rel=1e-4)

    rr = simulate_reduced(load_config("paper-tapes6"), record=False).summary
    rt = simulate_reduced(load_config("paper-tapes6", ["tapes.stretch_at_break_m=1e-6"]), record=False).summary
    assert rt.extraction_time_s == pytest.approx(rr.extraction_time_s, rel=1e-5)
    assert rt.straightening_dv_m_s == pytest.approx(rr.straightening_dv_m_s, rel=1e-4)


# ---------------------------------------------------------------- energy


def _lumped_residual(stretch_m: float):
    res = simulate_lumped(load_config("paper-tapes6", ["solver.t_end_s=1.4", f"tapes.stretch_at_break_m={stretch_m}"]))
    ts = res.timeseries
    gained = (ts["kinetic_J"] + ts["elastic_J"] - ts["kinetic_J"][0] - ts["elastic_J"][0]).values
    lost = (ts["damping_J"] + ts["drag_J"] + ts["friction_J"] + ts["pickup_J"] + ts["tape_break_J"]).values
    own = (ts["damping_J"] + ts["friction_J"] + ts["pickup_J"]).values
    return res, gained + lost - ts["work_gravity_J"].values, own


def test_lumped_energy_budget_closes_with_the_tapes_stored_energy_booked():
    """kinetic + elastic + dissipated (with the tapes' energy lost at their breaks) = work of gravity."""
    d, fb = 0.05, 1500.0
    res, resid, own = _lumped_residual(d)
    _, resid_rigid, _ = _lumped_residual(0.0)
    assert np.max(np.abs(resid)) < 0.01 * own[-1]
    # six tapes, each 0.5 F_break^2 / k_t = 0.5 F_break d = 37.5 J (plus the step's overshoot of
    # F_break at the break); the residual (the integrator's, about 1.5 J per break with rigid
    # tapes too) moves by far less than that: the tapes' energy is booked, once
    booked = res.timeseries["tape_break_J"].values[-1]
    assert 6 * 0.5 * fb * d <= booked < 1.05 * 6 * 0.5 * fb * d
    assert abs(resid[-1] - resid_rigid[-1]) < 0.05 * booked
    assert res.summary.extra["dissipated_J"]["tape_break"] == booked


def test_reduced_energy_budget_closes_with_elastic_tapes():
    from chuteline.models.reduced import energy_budget, integrate

    run = integrate(load_config("paper-tapes6", ["tapes.stretch_at_break_m=0.05"]))
    e0 = energy_budget(run, 0.0)
    e = energy_budget(run, run.t_final)
    out = e["kinetic_J"] + e["elastic_J"] + e["friction_J"] + e["pickup_J"] + e["damping_J"] + e["release_J"]
    inp = e0["kinetic_J"] + e["work_gravity_J"] + e["work_drag_J"]
    assert abs(out - inp) < 1e-6 * e0["kinetic_J"]
    assert e["release_J"] > 6 * 0.5 * 1500.0 * 0.05  # the tapes' energy is among the release losses


# ---------------------------------------------------------------- the series spring


def _pulse_case(stretch_m: float):
    """One unbreakable tape at 3.4 m, no gravity, (almost) no air: a 2-body spring system."""
    return load_config(
        "paper-tapes6",
        [
            "flight.g_m_s2=0", "flight.air_density_kg_m3=1e-9", "pack.friction_N=5",
            "tapes.positions_m=[3.4]", "tapes.break_strength_N=5000",
            f"tapes.stretch_at_break_m={stretch_m}", "solver.t_end_s=0.5", "solver.output_dt_s=1e-4",
        ],
    )  # fmt: skip


def _series_half_period_s(cfg, l_m: float) -> float:
    ea = axial_stiffness_N(cfg.lines)
    k = 1.0 / (l_m / ea + cfg.tapes.stretch_m(0) / cfg.tapes.break_strength_N[0])
    mu = mass_per_length_kg_m(cfg.lines)
    mr = reduced_mass_kg(cfg.payload.mass_kg + mu * (cfg.lines.length_m - l_m), cfg.pilot_chute.mass_kg + mu * l_m)
    return math.pi * math.sqrt(mr / k)


def _lumped_pulse_s(stretch_m: float) -> float:
    """The lumped model: the pilot chute 10 m/s slower pays the line out onto the tape; the
    held line pulls the bodies for half a period of the series spring, then goes slack."""
    prob = LM.with_changes(LM.build_problem(_pulse_case(stretch_m)), ft_kg_m2=0.0, fn_kg_m2=0.0)
    vy0 = prob.vy0.copy()
    vy0[-1] += 10.0
    res = LM.result_from_run(LM.run_problem(dataclasses.replace(prob, vy0=vy0)))
    e = res.summary.tapes[0]
    assert e.t_reach_s is not None and e.t_break_s is None
    t = res.timeseries["time"].values
    T = res.timeseries["tension_pack_mouth_N"].values
    k0 = int(np.searchsorted(t, e.t_reach_s))
    on = T[k0:] > 0.01 * T[k0:].max()
    first = int(np.argmax(on))
    return float(t[k0 + first + int(np.argmax(~on[first:]))] - e.t_reach_s)


def _reduced_pulse_s(stretch_m: float) -> float:
    """The reduced model's substage B from contact at v_rel = 10 m/s to slack."""
    cfg = _pulse_case(stretch_m)
    p = parameter_vector(cfg)
    c_tape = cfg.tapes.stretch_m(0) / cfg.tapes.break_strength_N[0]
    integ = _Integrator("dopri5", p, 1e-10, 1e-12, 1e-3)
    y = np.zeros(RK.N_STATE)
    y[RK.XP], y[RK.VP], y[RK.XD], y[RK.VD] = 3.4, 55.0, 0.0, 45.0
    y[RK.XC], y[RK.VC] = y[RK.XD], y[RK.VD]
    status, t1, _, slot, _, _ = integ(Mode(RK.B, 3.4, 0, True, c_tape=c_tape), 0.0, 1.0, y, 3.4, 1e12)
    # slack and the pilot-chute end going slack (T_top = M_pc a_d) are one instant
    assert status == 1 and slot in (RK.Event.SLACKEN, RK.Event.PILOT)
    return t1


@pytest.mark.parametrize("stretch_m", [0.0, 0.44])
def test_held_line_pulse_is_half_the_series_spring_period_in_both_models(stretch_m):
    """0.44 m at 5000 N is k_t = 11.4 kN/m, about EA / l of the 3.4 m held: K halves, T x sqrt 2."""
    cfg = _pulse_case(stretch_m)
    want = _series_half_period_s(cfg, 3.4)
    reduced = _reduced_pulse_s(stretch_m)
    lumped = _lumped_pulse_s(stretch_m)
    assert reduced == pytest.approx(want, rel=2e-3)
    assert lumped == pytest.approx(want, rel=0.03)  # 17 segments, a line mass, the 0.1 ms samples


def test_elastic_tape_lengthens_the_pulse_by_the_series_spring_ratio():
    ea_over_l = axial_stiffness_N(_pulse_case(0.0).lines) / 3.4
    k_t = 5000.0 / 0.44
    want = math.sqrt(1.0 + ea_over_l / k_t)
    assert _lumped_pulse_s(0.44) / _lumped_pulse_s(0.0) == pytest.approx(want, rel=0.01)
    assert _reduced_pulse_s(0.44) / _reduced_pulse_s(0.0) == pytest.approx(want, rel=1e-3)


def test_reduced_and_lumped_agree_on_the_delay_elastic_tapes_add():
    """paper-tapes6 at 0.1 m: extraction later by the tapes' compliance, alike in both models."""
    delay = {}
    for name, sim in (("lumped", simulate_lumped), ("reduced", simulate_reduced)):
        t0 = sim(load_config("paper-tapes6"), record=False).summary.extraction_time_s
        t1 = sim(load_config("paper-tapes6", ["tapes.stretch_at_break_m=0.1"]), record=False).summary
        assert t1.tapes_broken == 6
        delay[name] = t1.extraction_time_s - t0
    assert delay["lumped"] > 0.005
    assert delay["reduced"] == pytest.approx(delay["lumped"], rel=0.15)


# ---------------------------------------------------------------- convergence of tape contact

STIFF_SET = [
    "lines.diameter_m=0.000763", "lines.elastic_modulus_Pa=21.5e9", "lines.cd_tangential=0.030",
    "pilot_chute.mass_kg=2.54", "pack.friction_N=614", "pack.friction_law=proportional_stowed",
    "payload.mass_kg=124", "payload.cds_m2=0.594", "lumped.numerical_damping_ratio=0",
    "solver.t_end_s=0.16",
]  # fmt: skip


def _first_tape_hold_s(*extra: str) -> float:
    e = simulate_lumped(load_config("paper-tapes6", [*STIFF_SET, *extra]), record=False).summary.tapes[0]
    assert e.t_break_s is not None
    return e.t_break_s - e.t_reach_s


def test_elastic_tape_makes_the_first_break_converge_in_step_and_nodes():
    """A light, stiff bundle (EA 98 kN): a rigid tape's break depends on how the chain resolves
    the sharp front (held 0.07 ms at the default step, 1.2 ms at half of it or at 244 nodes);
    a 10 mm tape low-passes its load (Z / k_t = 0.12 ms) and the three runs agree."""
    runs = ([], ["lumped.dt_safety=0.35"], ["lumped.n_nodes=244"])
    rigid = [_first_tape_hold_s(*r) for r in runs]
    elastic = [_first_tape_hold_s(*r, "tapes.stretch_at_break_m=0.01") for r in runs]
    assert max(rigid) - min(rigid) > 5e-4
    assert max(elastic) - min(elastic) < 0.05 * min(elastic)
