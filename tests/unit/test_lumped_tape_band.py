"""The lumped model's record of the line's load just above each tape, at its own step."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from chuteline.config import load_config
from chuteline.models import lumped as LM
from chuteline.tapes import LOAD_BAND_S_NORM, LOAD_WINDOW_AFTER_S

#: three tapes on a coarse line, a field sample at every step (output step below the step)
OVER = [
    "lumped.n_nodes=41",
    "solver.t_end_s=0.45",
    "lumped.output_dt_s=1e-7",
    "tapes.positions_m=[3.4,6.9,10.3]",
    "tapes.break_strength_N=[1500,900,1500]",
]


@pytest.fixture(scope="module")
def every_step():
    cfg = load_config("paper-tapes6", OVER)
    prob = LM.build_problem(cfg)
    return cfg, prob, LM.run_problem(prob)


def _band(prob, node: int, width: float) -> np.ndarray:
    """Segments whose lower node lies above the tape's node by 0 < ds <= width."""
    ds = prob.s[:-1] - prob.s[node]
    return np.flatnonzero((ds > 1e-9) & (ds <= width + 1e-9))


def test_band_peak_is_the_largest_band_tension_of_every_step(every_step):
    cfg, prob, run = every_step
    assert run.problem.field_dt_s < run.problem.dt_s  # a field sample at every step
    t = run.t_field
    T = run.fields["Tseg"]
    nodes = LM.tape_nodes(cfg, prob.n)
    reached = 0
    for i, node in enumerate(nodes):
        r = run.tape_rec[i]
        if not np.isfinite(r["reach_s"]):
            continue
        reached += 1
        band = _band(prob, node, LOAD_BAND_S_NORM)
        assert band[0] == node + 1 and band.size >= 1  # the held junction (segment node) is not in it
        window = (t >= r["reach_s"]) & (t <= r["release_s"] + LOAD_WINDOW_AFTER_S)
        block = T[np.ix_(window, band)]
        assert r["band_peak_N"] == block.max()
        first = np.flatnonzero(window)[int(np.argmax(block.max(axis=1) == block.max()))]
        assert r["band_peak_time_s"] == pytest.approx(t[first], abs=1e-12)
        # the pay-out speed at the reach: the line runs out of the pack, tens of m/s
        assert 5.0 < r["reach_v_m_s"] < 80.0
    assert reached >= 2


def test_band_width_and_window_are_parameters(every_step):
    cfg, prob, run = every_step
    wide = LM.run_problem(dataclasses.replace(prob, tape_band_s_norm=0.1, tape_band_after_s=0.02))
    short = LM.run_problem(dataclasses.replace(prob, tape_band_after_s=0.0))
    for i in range(len(cfg.tapes.positions_m)):
        if not np.isfinite(run.tape_rec[i]["reach_s"]):
            continue
        assert wide.tape_rec[i]["band_peak_N"] >= run.tape_rec[i]["band_peak_N"]
        assert short.tape_rec[i]["band_peak_N"] <= run.tape_rec[i]["band_peak_N"]
        assert short.tape_rec[i]["band_peak_time_s"] <= short.tape_rec[i]["release_s"]
    # nothing else moves
    for name in ("reach_s", "break_s", "peak_N", "release_s"):
        np.testing.assert_array_equal(wide.tape_rec[name], run.tape_rec[name])
    np.testing.assert_array_equal(wide.fields["T"], run.fields["T"])


def test_a_tape_never_reached_has_no_band_peak():
    cfg = load_config("paper-tapes6", ["lumped.n_nodes=41", "solver.t_end_s=0.1"])
    run = LM.run_problem(LM.build_problem(cfg))
    last = run.tape_rec[-1]
    assert np.isnan(last["reach_s"]) and last["band_peak_N"] == 0.0 and np.isnan(last["band_peak_time_s"])


def test_tape_events_carry_the_record_and_the_reduced_model_none():
    from chuteline.models import simulate
    from chuteline.results import TapeEvent

    cfg = load_config("paper-tapes6", OVER[:2] + OVER[3:])
    run = LM.run_problem(LM.build_problem(cfg))
    events = LM.simulate_lumped(cfg).summary.tapes
    for i, e in enumerate(events):
        r = run.tape_rec[i]
        if e.t_reach_s is None:
            assert e.peak_tension_above_N is None and e.reach_speed_m_s is None
            continue
        assert e.peak_tension_above_N == r["band_peak_N"] > 0.0
        assert e.t_reach_s <= e.peak_tension_above_time_s <= e.t_release_s + LOAD_WINDOW_AFTER_S
        assert e.reach_speed_m_s == r["reach_v_m_s"]
        assert TapeEvent.from_dict(e.to_dict()) == e
    for e in simulate(cfg, "reduced").summary.tapes:
        assert (e.peak_tension_above_N, e.peak_tension_above_time_s, e.reach_speed_m_s) == (None, None, None)
