"""Sweep runner on an in-process Dask cluster: table, failures, lost batches, resume; statistics."""

from __future__ import annotations

import json
import math

import numpy as np
import pandas as pd
import pytest
from scipy.stats import binomtest

from chuteline.config import load_config
from chuteline.models.reduced import simulate_reduced
from chuteline.sweep import runner
from chuteline.sweep.runner import run_sweep, summary_scalars
from chuteline.sweep.stats import percentile_table, stagnation, wilson_interval

pytest.importorskip("distributed")

SPEC = """\
base: paper-tapes6
mode: grid
overrides:
  solver.t_end_s: 3.5
parameters:
  tapes.break_strength_N: {values: [1500.0, 3500.0]}
  pilot_chute.mass_kg: {values: [2.0, -1.0, 2.2]}
"""


def _write(tmp_path, text=SPEC):
    p = tmp_path / "spec.yaml"
    p.write_text(text)
    return p


def _run(spec, out, **kw):
    kw.setdefault("n_workers", 1)
    return run_sweep(spec, out, processes=False, **kw)


def _counting(real, log):
    """A run_batch that logs the case ids it runs to a file (the task is pickled to the worker)."""

    def counting(base_raw, model, cases):
        with open(log, "a") as f:
            f.write("".join(f"{c.case_id}\n" for c in cases))
        return real(base_raw, model, cases)

    return counting


def _calls(log):
    return [int(x) for x in log.read_text().split()] if log.exists() else []


def test_table_failures_and_resume(tmp_path):
    spec, out = _write(tmp_path), tmp_path / "out"
    o = _run(spec, out, batch_size=2)
    assert (o.n_cases, o.n_ok, o.n_error, o.n_lost, o.n_reused) == (6, 4, 2, 0, 0)
    df = pd.read_parquet(out / "results.parquet")
    assert len(df) == 6 and list(df["case_id"]) == list(range(6))
    # inputs, and every scalar of summary.json, for an ok case equal to a direct run
    direct = simulate_reduced(
        load_config("paper-tapes6", ["tapes.break_strength_N=1500", "pilot_chute.mass_kg=2.0"]), record=False
    )
    expected = summary_scalars(direct.summary_dict())
    row = df.iloc[0]
    assert row["tapes.break_strength_N"] == 1500.0 and row["pilot_chute.mass_kg"] == 2.0
    for k, v in expected.items():
        assert k in df.columns
        if isinstance(v, float):
            assert row[k] == pytest.approx(v, rel=1e-12)
        elif v is None:
            assert pd.isna(row[k])
        else:
            assert row[k] == v
    # the invalid mass is recorded with its error, not dropped
    bad = df[df["pilot_chute.mass_kg"] == -1.0]
    assert list(bad["status"]) == ["error", "error"]
    assert all("ConfigError" in e and "pilot_chute.mass_kg" in e for e in bad["error"])
    assert df.loc[df.status == "ok", "error"].isna().all()
    # 3500 N stagnates (MODEL.md / paper Table 6): no extraction time, counted
    ok = df[df.status == "ok"]
    assert list(ok["stagnated"]) == [False, False, True, True]
    assert ok.loc[ok.stagnated, "extraction_time_s"].isna().all()
    st = json.loads((out / "stats.json").read_text())
    assert st["stagnation"]["n_stagnated"] == 2 and st["stagnation"]["n_ok"] == 4
    assert (out / "hist_snatch_load_N.png").stat().st_size > 1000
    assert (out / "percentiles.csv").is_file()
    assert len(list((out / "shards").glob("*.json"))) == 6

    # a rerun runs nothing (no cluster is even started)
    o2 = _run(spec, out)
    assert (o2.n_reused, o2.n_run, o2.n_workers) == (6, 0, 0)
    pd.testing.assert_frame_equal(pd.read_parquet(out / "results.parquet"), df)


def test_resume_runs_only_new_and_lost_cases(tmp_path, monkeypatch):
    text = SPEC.replace("[2.0, -1.0, 2.2]", "[2.0, 2.2]")
    spec, out = _write(tmp_path, text), tmp_path / "out"
    real = runner.run_batch

    def flaky(base_raw, model, cases):
        if any(c.inputs["pilot_chute.mass_kg"] == 2.2 and c.inputs["tapes.break_strength_N"] == 3500 for c in cases):
            raise OSError("worker went away")  # as a batch lost with its worker
        return real(base_raw, model, cases)

    monkeypatch.setattr(runner, "run_batch", flaky)
    o = _run(spec, out, batch_size=1)
    assert (o.n_ok, o.n_lost) == (3, 1) and not o.complete
    df = pd.read_parquet(out / "results.parquet")
    lost = df[df.status == "lost"]
    assert len(lost) == 1 and "OSError: worker went away" in lost["error"].iloc[0]
    assert len(list((out / "shards").glob("*.json"))) == 3  # no shard: retried next time

    log = tmp_path / "calls.txt"
    monkeypatch.setattr(runner, "run_batch", _counting(real, log))
    o2 = _run(spec, out, batch_size=1)
    assert o2.complete and (o2.n_reused, o2.n_run, o2.n_ok) == (3, 1, 4)
    assert _calls(log) == [3]
    # more values: only the new cases run
    log.unlink()
    spec.write_text(text.replace("[2.0, 2.2]", "[2.0, 2.2, 2.4]"))
    o3 = _run(spec, out, batch_size=1)
    assert (o3.n_cases, o3.n_reused, o3.n_run) == (6, 4, 2)
    assert sorted(_calls(log)) == [2, 5]


def test_retry_failed_reruns_error_cases(tmp_path, monkeypatch):
    spec, out = _write(tmp_path), tmp_path / "out"
    _run(spec, out, batch_size=6)
    log = tmp_path / "calls.txt"
    monkeypatch.setattr(runner, "run_batch", _counting(runner.run_batch, log))
    o = _run(spec, out, retry_failed=True)
    assert sorted(_calls(log)) == [1, 4] and o.n_error == 2


def test_model_exception_is_recorded_with_type_and_place(tmp_path, monkeypatch):
    import chuteline.models

    spec, out = _write(tmp_path, SPEC.replace("[2.0, -1.0, 2.2]", "[2.0, 2.2]")), tmp_path / "out"
    real = chuteline.models.simulate

    def boom(config, model, **kw):
        if config.pilot_chute.mass_kg == 2.2:
            raise FloatingPointError("step size underflow")
        return real(config, model, **kw)

    monkeypatch.setattr(chuteline.models, "simulate", boom)
    o = _run(spec, out)
    df = pd.read_parquet(out / "results.parquet")
    assert o.n_error == 2
    assert all(e.startswith("FloatingPointError: step size underflow [") for e in df[df.status == "error"]["error"])


def test_bad_spec_and_out_are_user_errors(tmp_path):
    from chuteline.errors import ChutelineError, ConfigError

    spec = _write(tmp_path, SPEC.replace("pilot_chute.mass_kg", "pilot_chute.mass"))
    with pytest.raises(ConfigError, match="'mass' in pilot_chute"):
        _run(spec, tmp_path / "o")
    f = tmp_path / "file"
    f.write_text("x")
    with pytest.raises(ChutelineError, match="not a folder"):
        _run(_write(tmp_path), f)


def test_percentiles_and_stagnation_statistics():
    rng = np.random.default_rng(0)
    x = rng.normal(3000, 100, 500)
    frame = pd.DataFrame({
        "status": ["ok"] * 500 + ["error"] * 3,
        "snatch_load_N": list(x) + [1e9] * 3,
        "extraction_time_s": [1.0] * 500 + [None] * 3,
        "stagnated": [False] * 480 + [True] * 20 + [None] * 3,
    })  # fmt: skip
    t = percentile_table(frame)
    row = t.loc["snatch_load_N"]
    assert row["n"] == 500  # the error rows are out
    for p in (1, 5, 50, 95, 99):
        assert row[f"P{p}"] == pytest.approx(np.percentile(x, p))
    assert row["mean"] == pytest.approx(x.mean()) and row["std"] == pytest.approx(x.std(ddof=1))
    assert t.loc["extraction_time_s", "std"] == 0.0
    st = stagnation(frame)
    assert st["n_ok"] == 500 and st["n_stagnated"] == 20 and st["probability"] == pytest.approx(0.04)
    lo, hi = st["ci95"]
    assert lo < 0.04 < hi
    ref = binomtest(20, 500).proportion_ci(confidence_level=0.95, method="wilson")
    assert (lo, hi) == (pytest.approx(ref.low, rel=1e-6), pytest.approx(ref.high, rel=1e-6))
    lo0, hi0 = wilson_interval(0, 100)
    assert lo0 == 0.0 and hi0 == pytest.approx(0.037, abs=5e-4)  # "rule of three" ~ 3 / n
    assert math.isnan(wilson_interval(0, 0)[0])


def test_grid_point_table_gives_stagnation_per_point():
    from chuteline.sweep.stats import grid_point_table

    frame = pd.DataFrame({
        "status": ["ok"] * 8,
        "tapes.break_strength_N": [1500.0] * 4 + [3000.0] * 4,
        "pack.friction_N": [380.0, 390.0, 400.0, 410.0] * 2,
        "stagnated": [False] * 4 + [True, True, True, False],
        "snatch_load_N": [2700.0, 2750.0, 2800.0, 2850.0, None, None, None, 2600.0],
        "extraction_time_s": [1.0, 1.1, 1.2, 1.3, None, None, None, 1.5],
    })  # fmt: skip
    t = grid_point_table(frame, ["tapes.break_strength_N"])
    assert list(t["tapes.break_strength_N"]) == [1500.0, 3000.0]
    assert list(t["n_stagnated"]) == [0, 3] and list(t["p_stagnation"]) == [0.0, 0.75]
    assert t["snatch_load_N_P50"].iloc[0] == pytest.approx(2775.0)
    assert t["extraction_time_s_P50"].iloc[1] == pytest.approx(1.5)
    assert t["p_stagnation_ci95_low"].iloc[1] < 0.75 < t["p_stagnation_ci95_high"].iloc[1]


def test_local_executor_gives_the_dask_table_and_the_one_by_one_runs(tmp_path):
    from chuteline.config import config_from_dict
    from chuteline.models import simulate
    from chuteline.sweep.spec import base_mapping, build_cases, case_config, load_spec

    spec = _write(tmp_path)
    dask = _run(spec, tmp_path / "dask", batch_size=2)
    local = run_sweep(spec, tmp_path / "local", n_workers=2, batch_size=2, executor="local")
    assert (local.n_ok, local.n_error, local.n_workers_ran) == (dask.n_ok, dask.n_error, 2)
    where = ["wall_s", "worker"]
    a = pd.read_parquet(tmp_path / "dask" / "results.parquet").drop(columns=where)
    b = pd.read_parquet(tmp_path / "local" / "results.parquet").drop(columns=where)
    pd.testing.assert_frame_equal(a, b)
    # each ok row is what simulate gives for its case run on its own
    s = load_spec(spec)
    raw, cfg = base_mapping(s.base, spec.parent, s.overrides)
    resolved = config_from_dict(raw).to_dict()
    for case, row in zip(build_cases(s, raw), b.itertuples(), strict=True):
        if row.status != "ok":
            continue
        one = summary_scalars(simulate(case_config(raw, resolved, case.inputs), s.model, record=False).summary_dict())
        for key in ("snatch_load_N", "extraction_time_s", "straightening_dv_m_s", "tapes_broken"):
            got, want = getattr(row, key), one[key]
            assert (pd.isna(got) and want is None) or got == want, (key, got, want)
    assert json.loads((tmp_path / "local" / "sweep.json").read_text())["executor"] == "local"


def test_local_executor_refuses_a_scheduler(tmp_path):
    from chuteline.errors import ChutelineError

    with pytest.raises(ChutelineError, match="--scheduler: needs --executor dask"):
        run_sweep(_write(tmp_path), tmp_path / "o", scheduler="tcp://127.0.0.1:1", executor="local")
    with pytest.raises(ChutelineError, match="--executor 'ray': allowed dask or local"):
        run_sweep(_write(tmp_path), tmp_path / "o", executor="ray")
