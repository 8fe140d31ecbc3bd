"""The reduced model's slip ties (tapes.law = slip): the vanishing force, energy, the tie record, both
integrators (the limits both models share: test_slip_tie_limits.py)."""

from __future__ import annotations

import numpy as np
import pytest

from chuteline.config import load_config
from chuteline.models.reduced import energy_budget, integrate, result_from_run, sample_run, simulate_reduced

SLIP = ["tapes.law=slip"]


def _cfg(*ov: str):
    return load_config("paper-tapes6", list(ov))


def _no_tapes():
    return _cfg("tapes.positions_m=[]", "tapes.break_strength_N=[]")


def test_a_vanishing_slip_force_approaches_no_tape():
    """With the tie force F -> 0 the run tends to the run without ties (its extraction time and
    dv at stretch), the difference shrinking in proportion to F."""
    free = simulate_reduced(_no_tapes()).summary
    gaps = []
    for force in (20.0, 2.0, 0.2):
        s = simulate_reduced(_cfg(*SLIP, "tapes.slip_length_m=1.0", f"tapes.break_strength_N={force}")).summary
        assert not s.stagnated and s.tapes_broken == 6
        gaps.append(
            (abs(s.extraction_time_s - free.extraction_time_s), abs(s.straightening_dv_m_s - free.straightening_dv_m_s))
        )
    for coarse, fine in zip(gaps, gaps[1:], strict=False):  # ten times less force, ~ten times closer
        assert fine[0] < 0.2 * coarse[0] and fine[1] < 0.2 * coarse[1]
    assert gaps[-1][0] < 2e-4 and gaps[-1][1] < 5e-3


@pytest.mark.parametrize("force_N", [300.0, 1500.0])
def test_energy_budget_closes_with_the_ties_work(force_N):
    run = integrate(_cfg(*SLIP, "tapes.slip_length_m=1.0", f"tapes.break_strength_N={force_N}"))
    b0, b = energy_budget(run, 0.0), energy_budget(run, run.t_final)
    lhs = b["kinetic_J"] + b["elastic_J"] + b["friction_J"] + b["pickup_J"] + b["damping_J"] + b["release_J"]
    rhs = b0["kinetic_J"] + b["work_gravity_J"] + b["work_drag_J"]
    assert lhs + b["tie_J"] == pytest.approx(rhs, rel=1e-6)
    assert b["tie_J"] > 1e-3 * rhs  # without the tie's work the budget would not close
    released = sum(1 for d in run.tapes if d["t_release"] is not None)
    # a released tie dissipated at most F l (less the stretch paid out at once when it began to slide)
    assert b["tie_J"] <= force_N * 1.0 * sum(1 for d in run.tapes if d["t_break"] is not None) + 1e-6
    if released:
        assert b["tie_J"] >= 0.95 * force_N * 1.0 * released
    assert b["momentum_kg_m_s"] == pytest.approx(b0["momentum_kg_m_s"] + b["external_impulse_N_s"], rel=1e-8)


def test_a_tie_of_negligible_stretch_dissipates_its_force_times_its_slip_length():
    """5 N slides at contact (no stored stretch): each of the 6 ties takes exactly F l."""
    res = simulate_reduced(_cfg(*SLIP, "tapes.slip_length_m=1.0", "tapes.break_strength_N=5"))
    assert res.summary.extra["tie_loss_J"] == pytest.approx(6 * 5.0 * 1.0, rel=1e-9)


def test_the_tie_record_reach_slide_release_peak():
    run = integrate(_cfg(*SLIP, "tapes.slip_length_m=0.5", "tapes.break_strength_N=300"))
    res = result_from_run(run, record=False)
    s = res.summary
    assert not s.stagnated
    for e in s.tapes:
        assert e.law == "slip"
        assert e.t_reach_s <= e.t_break_s < e.t_release_s
        assert e.peak_tension_N >= 300.0 * (1 - 1e-9)
        # released when the extracted length reached the tie's position plus its slip length
        (l_rel,) = sample_run(run, np.array([e.t_release_s]))["extracted_length_m"]
        assert l_rel == pytest.approx(e.position_m + 0.5, abs=1e-9)
        # and the line slid through the tie in between: the pack-mouth tension carries its force
        mid = 0.5 * (e.t_break_s + e.t_release_s)
        (t_mouth,) = sample_run(run, np.array([mid]))["tension_pack_mouth_N"]
        assert t_mouth >= 300.0
    written = res.summary_dict()["tapes"]  # summary.json's tie records
    assert [t["t_release_s"] for t in written] == [e.t_release_s for e in s.tapes]
    assert {t["law"] for t in written} == {"slip"}


def test_a_sliding_tie_that_stalls_grips_again_and_holds():
    """1500 N slip ties of 1 m: the second tie stops the sliding line and holds it (stagnation)."""
    s = simulate_reduced(_cfg(*SLIP, "tapes.slip_length_m=1.0")).summary
    assert s.stagnated
    held = next(e for e in s.tapes if e.t_reach_s is not None and e.t_release_s is None)
    assert held.t_break_s is not None  # it slid before it gripped again
    assert s.stagnation_time_s >= held.t_break_s


def test_both_integrators_agree_on_the_tie_events():
    ov = (*SLIP, "tapes.slip_length_m=0.5", "tapes.break_strength_N=300")
    a = simulate_reduced(_cfg(*ov), record=False).summary
    b = simulate_reduced(_cfg(*ov, "solver.integrator=scipy"), record=False).summary
    for ea, eb in zip(a.tapes, b.tapes, strict=True):
        for k in ("t_reach_s", "t_break_s", "t_release_s"):
            assert getattr(ea, k) == pytest.approx(getattr(eb, k), abs=1e-6)
    assert a.extraction_time_s == pytest.approx(b.extraction_time_s, abs=1e-6)
