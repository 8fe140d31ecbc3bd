"""Design search: feasible, spaced, no worse than the evenly spaced start; robust check; bad specs."""

from __future__ import annotations

import numpy as np
import pytest

from chuteline.errors import ConfigError
from chuteline.optimize import OptimizeSpec, Robust, extraction_probability, optimize, positions_from_unit


def test_positions_keep_the_spacing():
    rng = np.random.default_rng(0)
    for _ in range(200):
        p = positions_from_unit(rng.random(6), 2.0, 22.0, 2.0)
        assert p == sorted(p)
        assert min(np.diff(p)) >= 2.0 - 1e-12
        assert p[0] >= 2.0 - 1e-12 and p[-1] <= 22.0 + 1e-12


def test_small_search_beats_or_equals_evenly_spaced():
    spec = OptimizeSpec(
        n_tapes=2,
        maxiter=3,
        popsize=4,
        verify_model="reduced",
        robust=Robust(n_samples=20, probability=0.5, strength_scatter=0.05),
    )
    res = optimize(spec)
    b, v = res["best"], res["verification"]
    assert b["full_extraction"]
    assert np.diff(b["positions_m"]).min() >= 2.0 - 1e-9
    # the evenly spaced layout is in the initial population: the search cannot end above it
    assert v["best"]["snatch_reduced_N"] <= v["evenly_spaced"]["snatch_reduced_N"] + 1e-6
    assert res["improvement_over_evenly_spaced_pct"] >= -1e-9
    assert 0.0 <= b["monte_carlo"]["probability"] <= 1.0


def test_extraction_probability_extremes(tapes6):
    weak = tapes6.model_copy(update={"tapes": tapes6.tapes.model_copy(update={"break_strength_N": (500.0,) * 6})})
    strong = tapes6.model_copy(update={"tapes": tapes6.tapes.model_copy(update={"break_strength_N": (9000.0,) * 6})})
    r = Robust(n_samples=12, strength_scatter=0.1)
    assert extraction_probability(weak, r)["probability"] == 1.0
    assert extraction_probability(strong, r)["probability"] == 0.0


def test_bad_spec(tmp_path):
    from chuteline.optimize import load_optimize_spec

    p = tmp_path / "o.yaml"
    p.write_text("n_tapes: 3\nbogus: 1\n")
    with pytest.raises(ConfigError, match="bogus: unknown key"):
        load_optimize_spec(p)
    p.write_text("n_tapes: 12\nmin_spacing_m: 2.0\n")
    with pytest.raises(ConfigError, match="do not fit"):
        optimize(load_optimize_spec(p))
