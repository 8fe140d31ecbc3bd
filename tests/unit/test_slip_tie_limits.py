"""Both models' slip ties (tapes.law = slip) in their limits: a slip length of 0 is a break tape
of the same strength, a huge slip force a tape that never breaks.

The lumped model's run is then the same run to the bit; the reduced model's agrees to rtol 1e-9
(its event times are located by root finding).
"""

from __future__ import annotations

import numpy as np
import pytest

from chuteline.config import load_config
from chuteline.models.lumped import simulate_lumped
from chuteline.models.reduced import simulate_reduced

SLIP = ("tapes.law=slip",)
RTOL_REDUCED = 1e-9


def _exactly(x, y, what: str) -> None:
    if isinstance(x, np.ndarray):
        np.testing.assert_array_equal(x, y, err_msg=what)
    else:
        assert x == y, what


def _within_rtol(x, y, what: str) -> None:
    if isinstance(x, np.ndarray):
        assert np.max(np.abs(x - y)) <= RTOL_REDUCED * np.max(np.abs(y)) + 1e-12, what
        return
    assert (x is None) == (y is None), what
    if x is not None:
        assert x == pytest.approx(y, rel=RTOL_REDUCED, abs=1e-12), what


#: model -> (its simulate, how two of its runs of the same case agree)
MODELS = {"lumped": (simulate_lumped, _exactly), "reduced": (simulate_reduced, _within_rtol)}


@pytest.fixture(params=sorted(MODELS))
def model(request):
    return MODELS[request.param]


def _run(model, *ov: str):
    simulate, _ = model
    return simulate(load_config("paper-tapes6", list(ov)))


def _same_run(model, a, b) -> None:
    """Two results are the same run: every tape record, the headline numbers, the time series."""
    _, agree = model
    for ea, eb in zip(a.summary.tapes, b.summary.tapes, strict=True):
        for k in ("t_reach_s", "t_break_s", "t_release_s", "peak_tension_N"):
            agree(getattr(ea, k), getattr(eb, k), k)
    for k in ("extraction_time_s", "straightening_dv_m_s", "snatch_load_N", "stagnation_time_s"):
        agree(getattr(a.summary, k), getattr(b.summary, k), k)
    for var in ("tension_pack_mouth_N", "extracted_length_m", "payload_v_along_path_m_s"):
        agree(a.timeseries[var].values, b.timeseries[var].values, var)


def test_slip_length_zero_is_a_break_tape_of_the_same_strength(model):
    brk, slip = _run(model), _run(model, *SLIP, "tapes.slip_length_m=0")
    assert all(e.law == "slip" for e in slip.summary.tapes)
    assert slip.summary.tapes_broken == 6
    _same_run(model, slip, brk)
    assert slip.summary.extra["tie_loss_J"] == 0.0


def test_a_huge_slip_force_holds_the_line_as_a_tape_that_never_breaks(model):
    held_slip = _run(model, *SLIP, "tapes.slip_length_m=1.0", "tapes.break_strength_N=1e7")
    held_tape = _run(model, "tapes.break_strength_N=1e7")
    s = held_slip.summary
    assert s.stagnated and s.tapes_broken == 0
    first = s.tapes[0]
    assert first.t_reach_s is not None and first.t_break_s is None and first.t_release_s is None
    assert first.peak_tension_N < 1e7
    _same_run(model, held_slip, held_tape)
