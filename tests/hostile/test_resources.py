"""Resources bounded before the work starts: each refusal states its estimate, within seconds."""

from __future__ import annotations

import time

import pytest

from chuteline.config import load_config
from chuteline.errors import ResourceError
from chuteline.models import simulate
from chuteline.resources import check_run, memory_limit_bytes

from .conftest import refused


@pytest.mark.parametrize(
    ("model", "sets", "word"),
    [
        ("reduced", ["solver.output_dt_s=1e-12"], "GiB"),
        ("lumped", ["lumped.dt_s=1e-12"], "time steps"),
        ("lumped", ["lumped.n_nodes=5000", "solver.t_end_s=100"], "time steps"),
        # 1000 nodes: at the preset's damping-limited step 2000 would exceed the step count first
        ("lumped", ["lumped.output_dt_s=1e-7", "lumped.n_nodes=1000"], "GiB"),
    ],
)
def test_runs_beyond_the_machine_are_refused_before_they_start(work, model, sets, word):
    args = [a for s in sets for a in ("--set", s)]
    t0 = time.perf_counter()
    line = refused(work, "simulate", "paper-tapes6", "--model", model, *args, "--out", "run", match=word)
    assert time.perf_counter() - t0 < 30
    assert "allowed" in line


def test_the_estimate_follows_the_memory_limit(monkeypatch):
    cfg = load_config("paper-tapes6", ["solver.output_dt_s=1e-6"])  # 3.5e6 samples x 20 x 8 B = 0.5 GiB
    check_run(cfg, "reduced")
    monkeypatch.setenv("CHUTELINE_MEMORY_LIMIT_GIB", "0.1")
    assert memory_limit_bytes() == int(0.1 * 2**30)
    with pytest.raises(ResourceError, match="0.1 GiB allowed"):
        simulate(cfg, "reduced")
    check_run(cfg, "reduced", record=False)  # the summary alone keeps no time series


def test_the_paper_presets_fit():
    for name in ("paper-tapes6", "paper-notape"):
        for model in ("reduced", "lumped"):
            check_run(load_config(name), model)
