"""``chuteline sweep`` writes its response plots, tornado chart and their tables beside results.parquet."""

from __future__ import annotations

import pandas as pd
import pytest
from typer.testing import CliRunner

from chuteline.cli import app

pytest.importorskip("distributed")

SPEC = """\
base: paper-tapes6
mode: random
n_samples: 12
seed: 5
parameters:
  pack.friction_N:     {dist: uniform, low: 400.0, high: 560.0}
  pilot_chute.mass_kg: {dist: normal, mean: 3.4, std: 0.1}
"""


def test_sweep_writes_response_plots_and_tornado(tmp_path):
    spec = tmp_path / "mc.yaml"
    spec.write_text(SPEC)
    out = tmp_path / "mc"
    r = CliRunner().invoke(app, ["sweep", str(spec), "--out", str(out), "--workers", "1"])
    assert r.exit_code == 0, r.output
    for name in ("response_pack.friction_N.png", "response_pilot_chute.mass_kg.png", "tornado.png"):
        assert (out / name).stat().st_size > 5_000, name
    resp = pd.read_csv(out / "response.csv")
    assert set(resp["parameter"]) == {"pack.friction_N", "pilot_chute.mass_kg"}
    assert resp.groupby("parameter")["n"].sum().tolist() == [12, 12]  # every case in one bin
    sens = pd.read_csv(out / "sensitivity.csv")
    assert set(sens["input"]) == {"pack.friction_N", "pilot_chute.mass_kg"}
    assert "sensitivity of the snatch load" in r.output


def test_sweep_on_the_local_executor_writes_the_same_table(tmp_path):
    spec = tmp_path / "mc.yaml"
    spec.write_text(SPEC)
    runner = CliRunner()
    a = runner.invoke(app, ["sweep", str(spec), "--out", str(tmp_path / "dask"), "--workers", "1"])
    b = runner.invoke(app, ["sweep", str(spec), "--out", str(tmp_path / "local"), "--workers", "2",
                            "--executor", "local"])  # fmt: skip
    assert a.exit_code == 0 and b.exit_code == 0, b.output
    assert "12 cases: 12 ok, 0 error, 0 lost" in b.output and "12/12 0 failed" in b.output  # the progress bar
    where = ["wall_s", "worker"]
    pd.testing.assert_frame_equal(
        pd.read_parquet(tmp_path / "dask" / "results.parquet").drop(columns=where),
        pd.read_parquet(tmp_path / "local" / "results.parquet").drop(columns=where),
    )
    bad = runner.invoke(app, ["sweep", str(spec), "--out", str(tmp_path / "x"), "--executor", "ray"])
    assert bad.exit_code == 2 and "--executor 'ray': allowed dask or local" in bad.stderr
    assert not (tmp_path / "x").exists()
