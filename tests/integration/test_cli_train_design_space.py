"""``chuteline train --base --vary`` end to end: a tiny surrogate of a system that is not the paper's,
queried inside and outside its design space."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from typer.testing import CliRunner

pytest.importorskip("torch")

from chuteline.cli import app  # noqa: E402

MY_SYSTEM = str(Path(__file__).resolve().parents[2] / "examples" / "my_system.yaml")
runner = CliRunner()


def cli(*args):
    return runner.invoke(app, [str(a) for a in args])


@pytest.fixture(scope="module")
def model(tmp_path_factory):
    out = tmp_path_factory.mktemp("mine") / "model"
    r = cli(
        "-q", "train", "--arch", "cpu-fast", "--base", MY_SYSTEM, "--vary", "payload.mass_kg=80:120",
        "--n-configs", 5, "--steps", 20, "--batch-size", 256, "--n-nodes", 30, "--t-max-s", 0.6,
        "--points-per-config", 1000, "--threads", 1, "--out", out,
    )  # fmt: skip
    assert r.exit_code == 0, r.output
    assert r.stdout == ""  # -q: no progress, no summary
    return out


def query(model, *sets, extra=()):
    args = ["query", model, "--config", MY_SYSTEM, "--t", 0.3, "--s", 0.5, *extra]
    for s in sets:
        args += ["--set", s]
    return cli(*args)


def test_model_records_its_design_space(model):
    meta = json.loads((model / "model.json").read_text())
    assert meta["training_range"]["varied"] == [["payload.mass_kg", 80.0, 120.0]]
    assert meta["features"]["scalars"] == [["payload.mass_kg", 80.0, 120.0]]
    assert meta["base_config"]["lines"]["length_m"] == 9.0  # the user's system, not the paper's
    assert meta["arch"]["n_context"] == 19 + 1  # events+stretch context and the mass


def test_query_inside_and_outside_the_range(model):
    lo, hi = query(model, "payload.mass_kg=81"), query(model, "payload.mass_kg=119")
    assert lo.exit_code == 0 and hi.exit_code == 0, lo.output + hi.output
    a, b = json.loads(lo.stdout), json.loads(hi.stdout)
    assert set(a) == {"alpha", "tension_N", "v_y_m_s"}
    assert a["tension_N"] != b["tension_N"]  # the mass reaches the network
    out = query(model, "payload.mass_kg=130")
    assert out.exit_code == 2 and out.stdout == ""
    err = out.stderr.strip().splitlines()
    assert len(err) == 1 and "payload.mass_kg" in err[0] and "[80, 120]" in err[0]
    ok = query(model, "payload.mass_kg=130", extra=["--allow-extrapolation"])
    assert ok.exit_code == 0 and "warning: extrapolating: payload.mass_kg" in ok.stderr
    assert json.loads(ok.stdout)["tension_N"] == json.loads(ok.stdout)["tension_N"]  # a number, not NaN


def test_a_parameter_not_varied_is_refused(model):
    r = query(model, "flight.v0_m_s=55", extra=["--allow-extrapolation"])
    err = r.stderr.strip().splitlines()
    assert r.exit_code == 2 and len(err) == 1 and "flight.v0_m_s" in err[0]


def test_bad_vary_is_a_one_line_error(tmp_path):
    for item, key in (("payload.mass_kg=120:80", "payload.mass_kg"), ("payload.mas_kg=80:120", "payload.mas_kg")):
        r = cli("train", "--base", MY_SYSTEM, "--vary", item, "--out", tmp_path / "x")
        err = r.stderr.strip().splitlines()
        assert r.exit_code == 2 and len(err) == 1 and key in err[0], r.output
        assert not (tmp_path / "x" / "model.json").exists()
