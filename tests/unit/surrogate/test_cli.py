"""The surrogate's CLI functions on a throw-away typer app (the lead registers them on the main app)."""

import json

import pytest

pytest.importorskip("torch")

import typer  # noqa: E402
from typer.testing import CliRunner  # noqa: E402

from chuteline.surrogate.cli import evaluate_cmd, field_cmd, query_cmd, train_cmd  # noqa: E402

app = typer.Typer()
app.command("train")(train_cmd)
app.command("query")(query_cmd)
app.command("evaluate")(evaluate_cmd)
app.command("field")(field_cmd)


@pytest.fixture(autouse=True)
def _synthetic_reduced(monkeypatch):
    from synthetic_fields import synthetic_reduced

    import chuteline.surrogate.features as f
    import chuteline.surrogate.query as q

    fake = lambda c: f.events_from_summary(synthetic_reduced(c).summary)  # noqa: E731
    monkeypatch.setattr(f, "reduced_events", fake)
    monkeypatch.setattr(q, "reduced_events", fake)


def test_query_prints_json(tiny_model, tmp_path):
    cfg = tmp_path / "c.yaml"
    cfg.write_text("base: defaults\ntapes:\n  positions_m: [5.0]\n  break_strength_N: 1500\n")
    r = CliRunner().invoke(app, ["query", str(tiny_model.dir), "--config", str(cfg), "--t", "0.5", "--s", "0.3"])
    assert r.exit_code == 0, r.output
    out = json.loads(r.stdout.strip().splitlines()[-1])
    assert set(out) == {"alpha", "tension_N", "v_y_m_s"}
    assert 0 <= out["alpha"] <= 1 and out["tension_N"] >= 0


def test_query_out_of_range_exits_2(tiny_model, tmp_path):
    cfg = tmp_path / "c.yaml"
    cfg.write_text("base: defaults\ntapes:\n  positions_m: [5.0]\n  break_strength_N: 1500\n")
    r = CliRunner().invoke(app, ["query", str(tiny_model.dir), "--config", str(cfg), "--t", "9", "--s", "0.3"])
    assert r.exit_code == 2
    assert "outside the trained range" in r.output
    r = CliRunner().invoke(
        app,
        [
            "query",
            str(tiny_model.dir),
            "--config",
            str(cfg),
            "--t",
            "9",
            "--s",
            "0.3",
            "--allow-extrapolation",
        ],
    )
    assert r.exit_code == 0


def test_train_unknown_arch_exits_2(tmp_path):
    r = CliRunner().invoke(app, ["train", "--arch", "huge", "--out", str(tmp_path / "m")])
    assert r.exit_code == 2 and "choose one of" in r.output


def test_field_writes_netcdf_that_matches_query(tiny_model, tmp_path):
    import numpy as np
    import xarray as xr

    cfg = tmp_path / "c.yaml"
    cfg.write_text("base: defaults\ntapes:\n  positions_m: [5.0]\n  break_strength_N: 1500\n")
    out = tmp_path / "sub" / "field.nc"
    args = ["field", str(tiny_model.dir), "--config", str(cfg), "--out", str(out), "--dt-ms", "10", "--n-s", "11"]
    r = CliRunner().invoke(app, args)
    assert r.exit_code == 0, r.output
    ds = xr.open_dataset(out, engine="h5netcdf")
    assert ds["tension_N"].dims == ("time", "s_norm") and ds["tension_N"].shape == (121, 11)  # t_max 1.2 s
    assert ds["tension_N"].attrs["units"] == "N" and ds["v_y_m_s"].attrs["units"] == "m/s"
    assert ds.attrs["model"] == "surrogate"
    # provenance (CF-1.10), the configuration included
    assert ds.attrs["Conventions"] == "CF-1.10" and ds.attrs["history"].endswith(ds.attrs["command"])
    assert json.loads(ds.attrs["config"])["tapes"]["positions_m"] == [5.0]
    q = CliRunner().invoke(app, ["query", str(tiny_model.dir), "--config", str(cfg), "--t", "0.5", "--s", "0.3"])
    point = json.loads(q.stdout.strip().splitlines()[-1])
    it, js = int(np.argmin(np.abs(ds["time"].values - 0.5))), int(np.argmin(np.abs(ds["s_norm"].values - 0.3)))
    assert float(ds["tension_N"][it, js]) == pytest.approx(point["tension_N"], rel=1e-5)
    ds.close()


@pytest.mark.parametrize(
    ("extra", "match"),
    [
        (["--dt-ms", "0"], "--dt-ms = 0: must be in"),
        (["--n-s", "1"], "--n-s = 1: must be in"),
        (["--set", "flight.v0_m_s=80"], "differs from the trained base"),
    ],
)
def test_field_bad_input_one_line_and_nothing_written(tiny_model, tmp_path, extra, match):
    cfg = tmp_path / "c.yaml"
    cfg.write_text("base: defaults\ntapes:\n  positions_m: [5.0]\n  break_strength_N: 1500\n")
    out = tmp_path / "field.nc"
    r = CliRunner().invoke(app, ["field", str(tiny_model.dir), "--config", str(cfg), "--out", str(out), *extra])
    assert r.exit_code == 2
    assert match in r.output and len(r.output.strip().splitlines()) == 1
    assert not out.exists() and list(tmp_path.iterdir()) == [cfg]
    txt = str(tmp_path / "f.txt")
    bad = CliRunner().invoke(app, ["field", str(tiny_model.dir), "--config", str(cfg), "--out", txt])
    assert bad.exit_code == 2 and "give a .nc file name" in bad.output
