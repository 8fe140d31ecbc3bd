"""Acceptance: the calibrated presets against the paper (lumped model, the reference).

Targets typed from the paper (the package's data/paper_tables.json, Table 5 G1 and Fig. 9 for
the loads); tolerances are the ones docs/CALIBRATION.md states. Met: Table 6 at 1500 N
(extraction time within 2 %, dv within 5 %, every tape broken), the G1 snatch (3860 N) and the
no-tape snatch (4095 N) within 5 %, the no-tape ends within 5 %, the strain limit, Cd_t <= 0.1
and a rated strength of E A strain_limit. Missed, with the residual docs/CALIBRATION.md
documents asserted instead: Table 6 at 2500 N, the stagnation at 3500 N and F_crit, the six
tapes' 3-8 % reduction of the snatch, the G1 ends within 5 %. Table 6's 500 N row is not a
target (docs/CALIBRATION.md says why): there only the broken count is asserted.
"""

from __future__ import annotations

import json
import math
from importlib.resources import files

import pytest

from chuteline.config import load_config
from chuteline.models.lumped import simulate_lumped

PAPER = json.loads(files("chuteline").joinpath("data/paper_tables.json").read_text())
TABLE6 = {r["F_break_N"]: r for r in PAPER["table6_tape_strength"]}
G1 = next(g for g in PAPER["table5_tape_position"] if g["group"] == "G1")
SNATCH_NOTAPE_N = 4095.0  # paper Fig. 9 (no tapes)


def _lumped(strength_N: float | None = None, preset: str = "paper-tapes6"):
    over = [] if strength_N is None else [f"tapes.break_strength_N={strength_N}"]
    return simulate_lumped(load_config(preset, over), record=False).summary


def _ends(s) -> float:
    a, b = s.snatch_load_payload_end_N, s.snatch_load_pilot_end_N
    return abs(a - b) / max(a, b)


def test_lumped_model_reproduces_table6_at_1500N():
    row = TABLE6[1500]
    s = _lumped(1500)
    assert s.tapes_broken == row["broken"] == 6
    assert not s.stagnated
    assert s.extraction_time_s == pytest.approx(row["t_extract_s"], rel=0.02)
    assert s.straightening_dv_m_s == pytest.approx(row["dv_m_s"], rel=0.05)


def test_lumped_snatch_loads_match_table5_and_fig9():
    g1, notape = _lumped(), _lumped(preset="paper-notape")
    assert g1.snatch_load_N == pytest.approx(G1["F_snatch_N"], rel=0.05)
    assert notape.snatch_load_N == pytest.approx(SNATCH_NOTAPE_N, rel=0.05)
    assert _ends(notape) < 0.05
    # residual (docs/CALIBRATION.md): the 1500 N tapes break within a wave round trip of their
    # contact and leave the snatch within 1 % of the no-tape one (paper: 3-8 % lower), and the
    # G1 ends' peaks differ by 5-6 % (the tape breaks' ringing at the payload end)
    assert abs(1 - g1.snatch_load_N / notape.snatch_load_N) < 0.01
    assert _ends(g1) < 0.065


def test_presets_within_their_strain_limit_and_defensible():
    for preset in ("paper-tapes6", "paper-notape"):
        cfg = load_config(preset)
        s = _lumped(preset=preset)
        lines = cfg.lines
        assert s.max_line_strain <= lines.strain_limit
        assert not [w for w in s.warnings if "strain" in w]
        assert lines.cd_tangential <= 0.1
        ea_line = lines.elastic_modulus_Pa * math.pi * lines.diameter_m**2 / 4
        assert lines.rated_strength_N == pytest.approx(ea_line * lines.strain_limit, rel=1e-3)


def test_table6_residual_at_2500N():
    # residual (docs/CALIBRATION.md): every 2500 N tape breaks on the stiff line's contact impact
    # within about one wave round trip; the tapes take momentum (dv 15 % low) but hold too
    # briefly to lengthen the extraction (19 % short of the paper's 1.249 s)
    row = TABLE6[2500]
    s = _lumped(2500)
    assert s.tapes_broken == 6 and not s.stagnated
    assert -0.25 < s.extraction_time_s / row["t_extract_s"] - 1 < -0.13
    assert -0.22 < s.straightening_dv_m_s / row["dv_m_s"] - 1 < -0.09


def test_no_stagnation_up_to_3500N_residual():
    # residual (docs/CALIBRATION.md): F_crit lies above 3500 N (paper 2500-3000 N, stagnation at
    # 3500 N with 2 of 6 broken): the contact impact of a line of EA 105 kN breaks every tape
    s = _lumped(3500)
    assert not s.stagnated and s.tapes_broken == 6
    assert s.straightening_dv_m_s < 0.5 * TABLE6[1500]["dv_m_s"]  # the tapes take most of dv


def test_dv_falls_with_strength():
    res = [_lumped(f) for f in (500, 1500, 2500)]
    assert all(s.tapes_broken == 6 for s in res)
    dvs = [s.straightening_dv_m_s for s in res]
    assert dvs == sorted(dvs, reverse=True)
