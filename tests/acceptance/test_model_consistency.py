"""Acceptance: the reduced model agrees with the lumped-mass line model on the presets.

Both presets and paper-tapes6 at the Table 6 strengths: extraction time within 2 %, dv at
stretch within 5 %, the same tapes broken, the same stagnation verdict. The snatch is not
compared here: the line's mass raises the lumped peak, which the last test checks against the
continuous line.
"""

from __future__ import annotations

import pytest

from chuteline.config import load_config
from chuteline.models import simulate

CASES = [
    ("paper-notape", None),
    ("paper-tapes6", None),
    ("paper-tapes6", 500.0),
    ("paper-tapes6", 2500.0),
    ("paper-tapes6", 3000.0),
    ("paper-tapes6", 3500.0),
]


@pytest.mark.parametrize(("preset", "strength"), CASES, ids=lambda v: str(v))
def test_lumped_agrees_with_reduced(preset, strength):
    over = [] if strength is None else [f"tapes.break_strength_N={strength}"]
    cfg = load_config(preset, over)
    red = simulate(cfg, "reduced").summary
    lum = simulate(cfg, "lumped").summary
    assert lum.tapes_broken == red.tapes_broken
    assert lum.stagnated == red.stagnated
    if red.stagnated:
        return
    assert lum.extraction_time_s == pytest.approx(red.extraction_time_s, rel=0.02)
    assert lum.straightening_dv_m_s == pytest.approx(red.straightening_dv_m_s, rel=0.05)


@pytest.mark.parametrize("preset", ["paper-notape", "paper-tapes6"])
def test_lumped_snatch_matches_the_continuous_line(preset):
    # the lumped line's first snatch peak against the exact continuous line (characteristics)
    # with the same dv, masses, pre-tension (the pack friction it carries at stretch) and the
    # rise of the pilot chute's steady drag; and it exceeds the massless reduced model's peak
    from chuteline.continuous_line import config_snatch_peak_N
    from chuteline.pack import friction_force_N

    cfg = load_config(preset)
    lum = simulate(cfg, "lumped")
    s = lum.summary
    v_pc = float(lum.timeseries["pilot_chute_v_along_path_m_s"].sel(time=s.extraction_time_s, method="nearest"))
    T0 = friction_force_N(cfg.pack, cfg.lines.length_m, cfg.lines.length_m)
    exact = config_snatch_peak_N(cfg, s.straightening_dv_m_s, T0_N=T0, drogue_airspeed_m_s=v_pc, n_per_transit=500)
    assert s.extra["first_snatch_peak_N"] == pytest.approx(exact, rel=0.05)
    assert s.extra["first_snatch_peak_N"] > 1.05 * simulate(cfg, "reduced").summary.snatch_load_N
