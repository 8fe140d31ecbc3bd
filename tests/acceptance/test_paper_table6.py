"""Acceptance: the calibrated presets against the paper's Table 6 (lumped model, the reference).

Targets typed from the paper (the package's data/paper_tables.json); tolerances are what
docs/CALIBRATION.md claims: at 1500 and 2500 N extraction time within 2 % and dv within 5 %,
every tape broken; at 3500 N stagnation with 2 of 6 broken; F_crit inside the paper's
2500-3000 N. Table 6's 500 N row is not a target (docs/CALIBRATION.md says why): there only the
broken count and the ordering of the rows are asserted.
"""

from __future__ import annotations

import json
from importlib.resources import files

import pytest

from chuteline.config import load_config, load_raw
from chuteline.models.lumped import simulate_lumped
from chuteline.studies.tape_strength import all_break

TABLE6 = {r["F_break_N"]: r for r in json.loads(files("chuteline").joinpath("data/paper_tables.json").read_text())[
    "table6_tape_strength"
]}  # fmt: skip


def _lumped(strength_N: float):
    return simulate_lumped(load_config("paper-tapes6", [f"tapes.break_strength_N={strength_N}"]), record=False).summary


@pytest.mark.parametrize("strength", [1500, 2500], ids=lambda v: f"{v}N")
def test_lumped_model_reproduces_table6_timings(strength):
    row = TABLE6[strength]
    s = _lumped(strength)
    assert s.tapes_broken == row["broken"] == 6
    assert not s.stagnated
    assert s.extraction_time_s == pytest.approx(row["t_extract_s"], rel=0.02)
    assert s.straightening_dv_m_s == pytest.approx(row["dv_m_s"], rel=0.05)


def test_lumped_model_stagnates_at_3500N_with_two_tapes_broken():
    s = _lumped(3500)
    assert s.stagnated and s.extraction_time_s is None
    assert s.tapes_broken == TABLE6[3500]["broken"] == 2


def test_extraction_time_grows_and_dv_falls_with_strength():
    res = [_lumped(f) for f in (500, 1500, 2500)]
    assert all(s.tapes_broken == 6 for s in res)
    times = [s.extraction_time_s for s in res]
    dvs = [s.straightening_dv_m_s for s in res]
    assert times == sorted(times)
    assert dvs == sorted(dvs, reverse=True)


def test_lumped_critical_strength_in_paper_range():
    # F_crit in (2500, 3000] N: every tape breaks at 2500 N and the run stagnates at 3000 N
    raw = load_raw("paper-tapes6")
    assert all_break(raw, 2500.0, "lumped")
    assert not all_break(raw, 3000.0, "lumped")
