"""The surrogate's CLI functions on a throw-away typer app (the lead registers them on the main app)."""

import json

import pytest

pytest.importorskip("torch")

import typer  # noqa: E402
from typer.testing import CliRunner  # noqa: E402

from chuteline.surrogate.cli import evaluate_cmd, query_cmd, train_cmd  # noqa: E402

app = typer.Typer()
app.command("train")(train_cmd)
app.command("query")(query_cmd)
app.command("evaluate")(evaluate_cmd)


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
    cfg.write_text("tapes:\n  positions_m: [5.0]\n  break_strength_N: 1500\n")
    r = CliRunner().invoke(app, ["query", str(tiny_model.dir), "--config", str(cfg), "--t", "0.5", "--s", "0.3"])
    assert r.exit_code == 0, r.output
    out = json.loads(r.stdout.strip().splitlines()[-1])
    assert set(out) == {"alpha", "tension_N", "v_y_m_s"}
    assert 0 <= out["alpha"] <= 1 and out["tension_N"] >= 0


def test_query_out_of_range_exits_2(tiny_model, tmp_path):
    cfg = tmp_path / "c.yaml"
    cfg.write_text("tapes:\n  positions_m: [5.0]\n  break_strength_N: 1500\n")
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
