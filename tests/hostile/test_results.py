"""No silent wrong result: the snatch peak is reached, undecided runs say so, invalid runs are flagged."""

from __future__ import annotations

import dataclasses
import json
import math

import pytest

from chuteline.config import load_config
from chuteline.models import simulate
from chuteline.results import review, snatch_peak_reached

from .conftest import cli


def test_an_end_time_before_the_snatch_peak_is_extended():
    full = simulate(load_config("paper-tapes6"), "reduced", record=False).summary
    short = simulate(load_config("paper-tapes6", ["solver.t_end_s=1.05"]), "reduced", record=False)
    s = short.summary
    assert s.extraction_time_s is not None and s.extraction_time_s < 1.05  # it stretched before the end asked
    assert short.config.solver.t_end_s > 1.05
    assert any("extended" in w for w in s.warnings)
    assert s.snatch_load_N == pytest.approx(full.snatch_load_N, rel=1e-6)
    assert s.snatch_load_pilot_end_N > 0


def test_the_lumped_model_is_extended_too():
    ref = simulate(load_config("paper-notape", ["lumped.n_nodes=40"]), "lumped")
    t_st, t_pk = ref.summary.extraction_time_s, ref.summary.snatch_time_s
    t_end = round(0.5 * (t_st + t_pk), 4)  # after line stretch, before the peak
    r = simulate(load_config("paper-notape", [f"solver.t_end_s={t_end}", "lumped.n_nodes=40"]), "lumped")
    assert r.config.solver.t_end_s > t_end and any("extended" in w for w in r.summary.warnings)
    # the step is t_end / n_steps, so another end time changes it slightly: 0.1 %
    assert r.summary.snatch_load_N == pytest.approx(ref.summary.snatch_load_N, rel=1e-3)


def test_the_peak_check_is_model_neutral():
    s = simulate(load_config("paper-tapes6"), "reduced", record=False).summary
    assert snatch_peak_reached(s, 3.5)
    assert not snatch_peak_reached(s, s.snatch_time_s)  # a maximum at the last instant is no peak
    at_stretch = dataclasses.replace(s, snatch_time_s=s.extraction_time_s)
    assert not snatch_peak_reached(at_stretch, 3.5)


def test_an_undecided_run_says_so_in_summary_and_on_stderr(work):
    r = cli("simulate", "paper-tapes6", "--set", "solver.t_end_s=0.5", "--out", "run", "--no-plots")
    assert r.exit_code == 0, r.stderr
    s = json.loads((work / "run" / "summary.json").read_text())
    assert s["outcome"] == "undecided" and s["stagnated"] is False and s["extraction_time_s"] is None
    assert any("undecided" in w for w in s["warnings"])
    assert "warning: undecided" in r.stderr


def test_decided_runs_name_their_outcome():
    assert simulate(load_config("paper-tapes6"), record=False).summary.outcome == "extracted"
    held = simulate(load_config("paper-tapes6", ["tapes.break_strength_N=20000.0"]), record=False).summary
    assert held.outcome == "stagnated" and held.stagnated


def test_negative_tension_and_negative_dv_are_flagged():
    r = simulate(load_config("paper-tapes6"), record=False)
    bad = dataclasses.replace(r.summary, peak_inflation_tension_N=-450.0, straightening_dv_m_s=-18.6)
    flagged = review(r.replace(summary=bad)).summary.warnings
    assert any("peak_inflation_tension_N" in w and "validity" in w for w in flagged)
    assert any("straightening_dv_m_s" in w and "validity" in w for w in flagged)
    assert review(r).summary.warnings == r.summary.warnings  # a valid run gets nothing new


def test_summary_json_never_holds_nan(work):
    r = cli("simulate", "paper-tapes6", "--out", "run", "--no-plots")
    assert r.exit_code == 0
    text = (work / "run" / "summary.json").read_text()
    assert "NaN" not in text and "Infinity" not in text
    json.loads(text, parse_constant=lambda c: pytest.fail(f"{c} in summary.json"))
    assert math.isfinite(json.loads(text)["snatch_load_N"])


def test_a_run_whose_line_never_loads_again_says_so():
    """A light drogue and weak tapes: after line stretch the line goes slack and no peak follows."""
    sets = [
        "payload.mass_kg=275.8", "pilot_chute.mass_kg=0.6442", "pack.friction_N=217.8", "flight.v0_m_s=59.89",
        "lines.elastic_modulus_Pa=1.514e+09", "solver.t_end_s=1.704", "tapes.break_strength_N=823.9",
        # on the soft bundle's line drag, damping and friction law, without payload drag
        "lines.cd_tangential=0.5", "lines.damping_BA_Ns=0.0099", "pack.friction_law=constant", "payload.cds_m2=0",
    ]  # fmt: skip
    s = simulate(load_config("paper-tapes6", sets), "reduced", record=False).summary
    assert s.outcome == "extracted" and s.snatch_time_s == s.extraction_time_s
    assert any("no snatch peak" in w and "not a peak" in w for w in s.warnings)
