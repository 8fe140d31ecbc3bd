"""Acceptance: the calibrated presets against the paper's Table 6 (reduced model).

Targets typed from the paper (the package's data/paper_tables.json); tolerances are what
docs/CALIBRATION.md claims: extraction time within 2 %, dv within 5 %, the broken-tape count,
stagnation at 3500 N, and F_crit inside the paper's 2500-3000 N.
"""

from __future__ import annotations

import json
from importlib.resources import files

import pytest

from chuteline.config import load_config, load_raw
from chuteline.models.reduced import simulate_reduced
from chuteline.studies.tape_strength import critical_strength

TABLE6 = json.loads(files("chuteline").joinpath("data/paper_tables.json").read_text())["table6_tape_strength"]


@pytest.mark.parametrize("row", TABLE6, ids=lambda r: f"{r['F_break_N']}N")
def test_reduced_model_reproduces_table6(row):
    s = simulate_reduced(
        load_config("paper-tapes6", [f"tapes.break_strength_N={row['F_break_N']}"]), record=False
    ).summary
    assert s.tapes_broken == row["broken"]
    if row.get("stagnated"):
        assert s.stagnated and s.extraction_time_s is None
        return
    assert not s.stagnated
    assert s.extraction_time_s == pytest.approx(row["t_extract_s"], rel=0.02)
    assert s.straightening_dv_m_s == pytest.approx(row["dv_m_s"], rel=0.05)


def test_extraction_time_grows_and_dv_falls_with_strength():
    rows = [r for r in TABLE6 if not r.get("stagnated")]
    res = [
        simulate_reduced(
            load_config("paper-tapes6", [f"tapes.break_strength_N={r['F_break_N']}"]), record=False
        ).summary
        for r in rows
    ]
    times = [s.extraction_time_s for s in res]
    dvs = [s.straightening_dv_m_s for s in res]
    assert times == sorted(times)
    assert dvs == sorted(dvs, reverse=True)


def test_critical_strength_in_paper_range():
    f_crit, _ = critical_strength(load_raw("paper-tapes6"), "reduced", 2000.0, 4000.0, tol=20.0)
    assert 2500.0 < f_crit < 3000.0
