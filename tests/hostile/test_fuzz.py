"""Random in-range configurations: never NaN, never an unflagged compression, never undecided as decided."""

from __future__ import annotations

import json
import math

from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from chuteline.config import load_config
from chuteline.models import simulate
from chuteline.tapes import evenly_spaced_positions_m

TENSIONS = ("snatch_load_N", "snatch_load_pilot_end_N", "snatch_load_payload_end_N", "peak_inflation_tension_N")


@st.composite
def configs(draw):
    n = draw(st.integers(0, 6))
    sets = [
        f"payload.mass_kg={draw(st.floats(20.0, 300.0)):.4g}",
        f"pilot_chute.mass_kg={draw(st.floats(0.5, 10.0)):.4g}",
        f"pack.friction_N={draw(st.floats(0.0, 1500.0)):.4g}",
        f"flight.v0_m_s={draw(st.floats(20.0, 80.0)):.4g}",
        f"lines.elastic_modulus_Pa={draw(st.floats(1e9, 1e10)):.4g}",
        f"solver.t_end_s={draw(st.floats(0.3, 4.0)):.4g}",
        f"tapes.positions_m={[round(p, 3) for p in evenly_spaced_positions_m(n, 24.0)]}",
        f"tapes.break_strength_N={draw(st.floats(200.0, 5000.0)):.4g}",
    ]
    return load_config("paper-tapes6", sets)


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow], derandomize=True)
@given(configs())
def test_random_configurations_are_reported_honestly(cfg):
    r = simulate(cfg, "reduced", record=False)
    s = r.summary
    d = json.loads(r.summary_json())  # strict JSON: NaN or inf would not serialise
    for k, v in d.items():
        if isinstance(v, float):
            assert math.isfinite(v), k
    flagged = " ".join(s.warnings)
    for k in TENSIONS:
        v = getattr(s, k)
        if v is not None and v < -1.0:
            assert "validity" in flagged and k in flagged, (k, v)
    if s.straightening_dv_m_s is not None and s.straightening_dv_m_s < 0:
        assert "straightening_dv_m_s" in flagged
    if s.outcome == "undecided":
        assert s.extraction_time_s is None and not s.stagnated and "undecided" in flagged
        assert d["outcome"] == "undecided"
    if s.outcome == "extracted":
        assert s.snatch_load_N is not None and r.config.solver.t_end_s > s.snatch_time_s
        if "no snatch peak" not in flagged:
            assert s.snatch_time_s > s.extraction_time_s  # a peak after stretch, and the run went past it
    if s.outcome == "stagnated":
        assert s.snatch_load_N is None and s.stagnation_time_s is not None
