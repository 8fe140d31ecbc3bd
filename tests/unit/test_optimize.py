"""Design search: constraints, no worse than G1 on the search model, robustness bisection, bad specs."""

from __future__ import annotations

import json
from types import SimpleNamespace

import numpy as np
import pytest
from typer.testing import CliRunner

from chuteline.config import derive
from chuteline.errors import ConfigError
from chuteline.optimize import (
    OptimizeSpec,
    Robust,
    extraction_probability,
    load_optimize_spec,
    optimize,
    positions_from_unit,
    robust_strength,
    unit_from_positions,
)


def test_positions_keep_the_spacing():
    rng = np.random.default_rng(0)
    for _ in range(200):
        p = positions_from_unit(rng.random(6), 2.0, 22.0, 2.0)
        assert p == sorted(p)
        assert min(np.diff(p)) >= 2.0 - 1e-12
        assert p[0] >= 2.0 - 1e-12 and p[-1] <= 22.0 + 1e-12
    g1 = [24 * k / 7 for k in range(1, 7)]
    assert positions_from_unit(np.array(unit_from_positions(g1, 2.0, 22.0, 2.0)), 2.0, 22.0, 2.0) == pytest.approx(g1)


def _check_result(res, spec):
    b, g1, s = res.best, res.evenly_spaced, res.search
    lo, hi = s.positions_range_m
    f_lo, f_hi = s.strength_range_N
    assert np.diff(b.positions_m).min() >= spec.min_spacing_m - 1e-9
    assert lo - 1e-9 <= min(b.positions_m) and max(b.positions_m) <= hi + 1e-9
    assert f_lo - 1e-9 <= b.strength_N <= f_hi + 1e-9
    # G1 is in the initial population: the search cannot end above it on the search model
    assert s.best_objective_N <= s.evenly_spaced_objective_N + 1e-6
    assert 1 <= len(res.candidates) <= spec.verify_top
    assert res.winner.verified.full_extraction
    mc = b.monte_carlo
    assert mc.n == spec.robust.n_samples and 0 <= mc.probability <= 1
    assert mc.probability_95ci[0] <= mc.probability <= mc.probability_95ci[1]
    assert res.robust == (mc.probability >= spec.robust.probability)
    assert g1.verified.snatch_N > 0 and b.verified.snatch_N > 0
    d = res.to_dict()
    json.dumps(d, allow_nan=False)  # strict JSON
    assert d["best"]["monte_carlo"]["probability"] == mc.probability and d["spec"]["n_tapes"] == spec.n_tapes


def test_small_reduced_search():
    spec = OptimizeSpec(
        n_tapes=2,
        search_model="reduced",
        strength_N=[1000, 2000],
        maxiter=3,
        popsize=4,
        verify_model="reduced",
        robust=Robust(n_samples=20, probability=0.5, strength_scatter=0.05, reference=False),
    )
    res = optimize(spec)
    _check_result(res, spec)
    # search model = verify model here: the winner is not worse than G1 on it either
    assert res.winner.verified.snatch_N <= res.evenly_spaced.verified.snatch_N + 1e-6


def test_small_surrogate_search_stays_in_the_trained_range(tmp_path):
    pytest.importorskip("torch")
    import yaml

    from chuteline.surrogate import Surrogate

    sur = Surrogate.pretrained("cpu")
    rng = sur.range
    base = tmp_path / "base.yaml"  # the model's own base: the presets may be recalibrated meanwhile
    base.write_text(yaml.safe_dump(sur.base))
    spec = OptimizeSpec(
        base=str(base),
        n_tapes=3,
        strength_N=rng["strengths_N"],
        maxiter=2,
        popsize=4,
        verify_model="reduced",
        verify_top=2,
        robust=Robust(n_samples=20, probability=0.9),
    )
    res = optimize(spec)
    _check_result(res, spec)
    assert res.search.model == "surrogate"
    p_lo, p_hi = rng["positions_m"]
    for c in res.candidates:
        assert p_lo - 1e-9 <= min(c.positions_m) and max(c.positions_m) <= p_hi + 1e-9
        assert np.diff(c.positions_m).min() >= rng["min_spacing_m"] - 1e-9
    assert res.evenly_spaced.monte_carlo.n == 20


def test_bisection_reaches_the_probability():
    # a strength at the stagnation cliff fails; the bisection brings it down until P >= 0.99
    r = Robust(n_samples=30, probability=0.99, strength_scatter=0.1, strength_tol_N=20)
    spec = OptimizeSpec(
        n_tapes=2,
        search_model="reduced",
        strength_N=[500, 6000],
        maxiter=4,
        popsize=5,
        verify_model="reduced",
        verify_top=1,
        robust=r,
    )
    res = optimize(spec)
    steps, b = res.bisection, res.best
    assert res.robust and b.monte_carlo.probability >= 0.99
    if not steps[0].passes:  # the winner failed: bisection, ending within tol of a failing strength
        assert b.strength_N < res.winner.strength_N
        failing = [s.strength_N for s in steps if not s.passes]
        assert min(f - b.strength_N for f in failing if f > b.strength_N) <= r.strength_tol_N + 1e-9
        assert b.verified.snatch_N is not None


def test_robust_strength_bisection_on_a_threshold():
    calls = []

    def check(f):
        calls.append(f)
        return SimpleNamespace(passes=f <= 1234.0)

    f, m, ok, why = robust_strength(check, 2000.0, 1000.0, 10.0, 20)
    assert ok and why is None and m.passes and 1224.0 <= f <= 1234.0
    f, m, ok, why = robust_strength(check, 1200.0, 1000.0, 10.0, 20)
    assert ok and f == 1200.0 and len(calls) == 2 + 7 + 1
    f, m, ok, why = robust_strength(lambda f: SimpleNamespace(passes=False), 2000.0, 1000.0, 10.0, 20)
    assert not ok and f == 1000.0 and "lowest strength" in why


def test_fcrit_band():
    spec = OptimizeSpec(
        n_tapes=2,
        search_model="reduced",
        strength_N=[500, 6000],
        fcrit_band=[0.5, 0.8],
        maxiter=2,
        popsize=4,
        verify_model="reduced",
        verify_top=1,
        robust=Robust(n_samples=10, probability=0.5, reference=False),
    )
    res = optimize(spec)
    f_crit = res.F_crit_N
    assert res.F_crit_model == "reduced" and f_crit > 0
    lo, hi = res.search.strength_range_N
    assert lo == pytest.approx(max(500, 0.5 * f_crit)) and hi == pytest.approx(min(6000, 0.8 * f_crit))
    assert lo - 1e-9 <= res.best.strength_N <= hi + 1e-9


def test_extraction_probability_extremes(tapes6):
    weak = derive(tapes6, {"tapes.break_strength_N": 500.0})
    strong = derive(tapes6, {"tapes.break_strength_N": 9000.0})
    r = Robust(n_samples=12, strength_scatter=0.1)
    assert extraction_probability(weak, r).probability == 1.0
    assert extraction_probability(strong, r).probability == 0.0


def test_bad_spec(tmp_path):
    p = tmp_path / "o.yaml"
    p.write_text("n_tapes: 3\nbogus: 1\n")
    with pytest.raises(ConfigError, match="bogus: unknown key"):
        load_optimize_spec(p)
    p.write_text("search_model: magic\n")
    with pytest.raises(ConfigError, match="search_model: unknown"):
        load_optimize_spec(p)
    p.write_text("n_tapes: 12\nmin_spacing_m: 2.0\nsearch_model: reduced\n")
    with pytest.raises(ConfigError, match="do not fit"):
        optimize(load_optimize_spec(p))


@pytest.mark.parametrize(
    ("text", "needle"),
    [
        ("n_tapes: 3\nbogus: 1\n", "bogus: unknown key"),
        ("robust: {n_samples: 5}\n", "robust.n_samples"),
        ("strength_N: [500, 3000]\n", "outside the surrogate's trained range"),
        ("n_tapes: 7\n", "outside the surrogate's trained tape count"),
        ("positions_m: [1.0, 22.0]\n", "positions_m"),
        ("min_spacing_m: 1.5\n", "below the surrogate's trained minimum spacing"),
    ],
)
def test_cli_bad_input_exits_2_one_line(tmp_path, text, needle):
    if not needle.startswith(("bogus", "robust")):
        pytest.importorskip("torch")  # the default search model is the surrogate
    from chuteline.cli import app

    p = tmp_path / "o.yaml"
    p.write_text(text)
    r = CliRunner().invoke(app, ["optimize", str(p), "--out", str(tmp_path / "out")])
    assert r.exit_code == 2, r.output
    lines = [x for x in r.stderr.splitlines() if x.strip()]
    assert len(lines) == 1 and lines[0].startswith("error: ") and needle in lines[0], r.output
    assert not (tmp_path / "out").exists()


def test_cli_writes_the_table(tmp_path):
    from chuteline.cli import app

    p = tmp_path / "o.yaml"
    p.write_text(
        "n_tapes: 2\nsearch_model: reduced\nmaxiter: 2\npopsize: 4\nverify_model: reduced\nverify_top: 1\n"
        "robust: {n_samples: 10, probability: 0.5, reference: false}\n"
    )
    out = tmp_path / "out"
    r = CliRunner().invoke(app, ["optimize", str(p), "--out", str(out)])
    assert r.exit_code == 0, r.output
    assert "G1" in r.stdout and "improvement over G1" in r.stdout
    assert {f.name for f in out.iterdir()} == {
        "optimize.json",
        "table.md",
        "best.yaml",
        "search_history.png",
        "layout.png",
        ".chuteline-output",
    }
    for f in ("search_history.png", "layout.png"):
        assert (out / f).stat().st_size > 10_000
    res = json.loads((out / "optimize.json").read_text())
    assert "| G1 (evenly spaced) |" in (out / "table.md").read_text()
    assert res["best"]["monte_carlo"]["n"] == 10
    # the history: the initial population and one entry per generation, popsize x variables each
    hist = res["search"]["history_objective_N"]
    lo, hi = res["search"]["strength_range_N"]
    n_vars = 2 + (hi > lo)  # two positions, and the strength when it may vary
    assert len(hist) == res["search"]["generations"] + 1 and all(len(g) == 4 * n_vars for g in hist)
    assert sum(len(g) for g in hist) == res["search"]["evaluations"]
    assert sum(v is None for g in hist for v in g) == res["search"]["infeasible"]
    best = min(v for g in hist for v in g if v is not None)
    assert best == pytest.approx(res["search"]["best_objective_N"])


def test_verified_candidates_are_spread_out():
    from chuteline.optimize import _Objective

    obj = _Objective.__new__(_Objective)
    obj.records = [
        (100.0, [3.0, 8.0], 1500.0),
        (100.5, [3.1, 8.1], 1500.0),  # within 1 m RMS and 10 % of the best: skipped
        (101.0, [3.1, 8.1], 2000.0),  # same place, other strength: kept
        (102.0, [6.0, 12.0], 1500.0),  # elsewhere: kept
        (103.0, [3.0, 8.0], 1500.0),  # a repeat: skipped
    ]
    assert [r[0] for r in obj.top(5, 1.0)] == [100.0, 101.0, 102.0]
    assert [r[0] for r in obj.top(5, 0.0)] == [100.0, 100.5, 101.0, 102.0]
    assert [r[0] for r in obj.top(2, 1.0)] == [100.0, 101.0]


def test_the_search_on_two_processes_gives_the_same_design():
    spec = OptimizeSpec(
        n_tapes=2,
        search_model="reduced",
        strength_N=[1000, 2000],
        maxiter=2,
        popsize=4,
        verify_model="reduced",
        verify_top=2,
        robust=Robust(n_samples=12, probability=0.5, strength_scatter=0.05),
    )
    one, two = optimize(spec, workers=1).to_dict(), optimize(spec, workers=2).to_dict()
    one.pop("wall_s"), two.pop("wall_s")
    assert one == two


def test_extraction_probability_equals_the_runs_one_by_one(tapes6):
    from chuteline.models import simulate
    from chuteline.sweep.spec import build_cases, case_config

    r = Robust(n_samples=12, strength_scatter=0.1, tolerances={"pack.friction_N": {"dist": "uniform", "low": 400.0,
               "high": 500.0}})  # fmt: skip
    got = extraction_probability(tapes6, r, workers=2)
    raw, rng, n_ok, loads = tapes6.to_dict(), np.random.default_rng(r.seed), 0, []
    for case in build_cases(r.tolerance_spec(), raw):
        c = case_config(raw, raw, case.inputs)
        f = rng.uniform(0.9, 1.1, c.tapes.count) * np.asarray(c.tapes.break_strength_N)
        s = simulate(derive(c, {"tapes.break_strength_N": f}), "reduced", record=False).summary
        full = not s.stagnated and s.tapes_broken == s.tapes_total and s.snatch_load_N is not None
        n_ok += full
        loads += [s.snatch_load_N] if full else []
    assert got.full_extractions == n_ok and got.n == 12
    assert got.snatch_p50_N == (float(np.percentile(loads, 50)) if loads else None)
