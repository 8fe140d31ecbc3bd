"""Acceptance: the reduced model agrees with the lumped-mass line model on the presets.

Both presets and paper-tapes6 at 500 N: extraction time within 2 %, dv at stretch within 5 %,
the same tapes broken, the same stagnation verdict. At 2500-3500 N the two part (residual
asserted below, docs/CALIBRATION.md): the lumped line's contact impact breaks each tape within
a wave round trip and the tapes take momentum the reduced model's release gives back. The
snatch is not compared here: the line's mass raises the lumped peak, which the last test
checks against the continuous line.
"""

from __future__ import annotations

import pytest

from chuteline.config import load_config
from chuteline.models import simulate

CASES = [
    ("paper-notape", None),
    ("paper-tapes6", None),
    ("paper-tapes6", 500.0),
]


def _both(preset, strength):
    over = [] if strength is None else [f"tapes.break_strength_N={strength}"]
    cfg = load_config(preset, over)
    return simulate(cfg, "reduced").summary, simulate(cfg, "lumped").summary


@pytest.mark.parametrize(("preset", "strength"), CASES, ids=lambda v: str(v))
def test_lumped_agrees_with_reduced(preset, strength):
    red, lum = _both(preset, strength)
    assert lum.tapes_broken == red.tapes_broken
    assert lum.stagnated == red.stagnated
    if red.stagnated:
        return
    assert lum.extraction_time_s == pytest.approx(red.extraction_time_s, rel=0.02)
    assert lum.straightening_dv_m_s == pytest.approx(red.straightening_dv_m_s, rel=0.05)


@pytest.mark.parametrize("strength", [2500.0, 3000.0], ids=lambda v: f"{v:.0f}N")
def test_strong_tapes_residual(strength):
    # residual (docs/CALIBRATION.md): every tape breaks in both models, the reduced model's
    # extraction 10-25 % longer and its dv 12-32 % higher than the lumped one's
    red, lum = _both("paper-tapes6", strength)
    assert red.tapes_broken == lum.tapes_broken == 6
    assert 0.10 < red.extraction_time_s / lum.extraction_time_s - 1 < 0.25
    assert 0.12 < red.straightening_dv_m_s / lum.straightening_dv_m_s - 1 < 0.32


def test_3500N_residual():
    # residual (docs/CALIBRATION.md): the reduced model stagnates at 3500 N with 3 of 6 broken
    # (the paper: 2 of 6), the lumped line breaks all six
    red, lum = _both("paper-tapes6", 3500.0)
    assert red.stagnated and red.tapes_broken == 3
    assert not lum.stagnated and lum.tapes_broken == 6


@pytest.mark.parametrize("preset", ["paper-notape", "paper-tapes6"])
def test_lumped_snatch_matches_the_continuous_line(preset):
    # the lumped line's first snatch peak against the exact continuous line (characteristics)
    # with the same dv, masses, pre-tension (the pack friction it carries at stretch) and the
    # rise of the pilot chute's steady drag; and it exceeds the massless reduced model's peak.
    # The continuous line is undamped: it is compared with the line at the paper's BA
    # (0.0099 N s); the preset's BA (0.3 N s, docs/CALIBRATION.md) rounds the wave steps of the
    # peak and takes 5-12 % off it
    from chuteline.continuous_line import config_snatch_peak_N
    from chuteline.pack import friction_force_N

    def peaks(*over):
        cfg = load_config(preset, list(over))
        lum = simulate(cfg, "lumped")
        s = lum.summary
        v_pc = float(lum.timeseries["pilot_chute_v_along_path_m_s"].sel(time=s.extraction_time_s, method="nearest"))
        T0 = friction_force_N(cfg.pack, cfg.lines.length_m, cfg.lines.length_m)
        exact = config_snatch_peak_N(cfg, s.straightening_dv_m_s, T0_N=T0, drogue_airspeed_m_s=v_pc, n_per_transit=500)
        return s.extra["first_snatch_peak_N"], exact

    undamped, exact = peaks("lines.damping_BA_Ns=0.0099")
    assert undamped == pytest.approx(exact, rel=0.05)
    damped, exact = peaks()
    assert 0.88 < damped / exact < 0.95
    assert damped > 1.05 * simulate(load_config(preset), "reduced").summary.snatch_load_N
