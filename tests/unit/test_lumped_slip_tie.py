"""The lumped model's slip ties (tapes.law = slip): the vanishing force, energy, the tie record, the reduced
model beside it (the limits both models share: test_slip_tie_limits.py)."""

from __future__ import annotations

import numpy as np
import pytest

from chuteline.config import load_config
from chuteline.models import simulate
from chuteline.models.lumped import simulate_lumped

SLIP = ("tapes.law=slip",)
#: paper-tapes6 at 500 N, slipping 0.5 m through each tie: every tie slides through and lets go
SLIDING = (*SLIP, "tapes.slip_length_m=0.5", "tapes.break_strength_N=500")


def _run(*ov: str):
    return simulate_lumped(load_config("paper-tapes6", list(ov)))


def test_a_vanishing_slip_force_approaches_no_tape():
    free = _run("tapes.positions_m=[]", "tapes.break_strength_N=[]").summary
    gaps = []
    for strength in (300.0, 30.0, 0.3):
        s = _run(*SLIP, "tapes.slip_length_m=0.5", f"tapes.break_strength_N={strength}").summary
        assert s.tapes_broken == 6 and not s.stagnated
        gaps.append(abs(s.extraction_time_s / free.extraction_time_s - 1))
    assert gaps[2] < gaps[1] < gaps[0]
    assert gaps[2] < 2e-3


def test_the_energy_budget_closes_with_the_ties_work():
    s = _run(*SLIDING).summary
    ex = s.extra
    released = [e for e in s.tapes if e.t_release_s is not None]
    assert len(released) == 6
    # the tie resists the sliding line with its strength over its slip length
    assert ex["tie_loss_J"] == pytest.approx(sum(e.break_strength_N * 0.5 for e in released), rel=0.02)
    assert ex["dissipated_J"]["tie"] == ex["tie_loss_J"]
    assert abs(ex["energy_residual_J"]) < 1e-3 * sum(ex["dissipated_J"].values())
    assert ex["tie_loss_J"] > 50 * abs(ex["energy_residual_J"])  # leaving it out would not close


def test_the_tie_record():
    r = _run(*SLIDING)
    t = r.timeseries["time"].values
    extracted = r.timeseries["extracted_length_m"].values
    for e in r.summary.tapes:
        assert e.law == "slip"
        assert e.t_reach_s <= e.t_break_s < e.t_release_s
        assert e.peak_tension_N == e.break_strength_N  # it held the line until its strength
        # the line slides from the tie's position and lets go 0.5 m further on
        assert np.interp(e.t_break_s, t, extracted) == pytest.approx(e.position_m, abs=0.05)
        assert np.interp(e.t_release_s, t, extracted) == pytest.approx(e.position_m + 0.5, abs=0.05)


def test_the_models_agree_on_the_slip_ties_times():
    # with break tapes at 500 N the models agree on the extraction time within 2 %
    # (tests/acceptance/test_model_consistency.py); the slip ties' reach, slide and release
    # times agree to the same 2 %, give or take the stretch of the later ties' events
    cfg = load_config("paper-tapes6", list(SLIDING))
    lum, red = simulate(cfg, "lumped").summary, simulate(cfg, "reduced").summary
    assert lum.tapes_broken == red.tapes_broken == 6
    for a, b in zip(lum.tapes, red.tapes, strict=True):
        for k in ("t_reach_s", "t_break_s", "t_release_s"):
            assert getattr(a, k) == pytest.approx(getattr(b, k), rel=0.025), k
    assert lum.extraction_time_s == pytest.approx(red.extraction_time_s, rel=0.02)
