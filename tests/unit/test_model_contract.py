"""The model contract: the registry, a third model added through the public API alone, the source fingerprint.

The toy model below is written here only: a massless line paid out by the pilot chute's steady
drag against the pack friction, with the closed-form snatch of a spring-mass at line stretch.
It is registered with :func:`chuteline.models.register_model` and then run through every entry
point that takes a model name (``chuteline.simulate``, ``simulate_many``, the CLI, a study, a
sweep), none of which is edited for it.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest
import xarray as xr
from typer.testing import CliRunner

import chuteline
from chuteline import models
from chuteline.config import Config, load_config
from chuteline.errors import ConfigError
from chuteline.line_bundle import axial_stiffness_N
from chuteline.models import Capabilities, Model, register_model, unregister_model
from chuteline.results import RunRecord, SimulationResult, SnatchLoads, TapeEvent, summarize
from chuteline.snatch import reduced_mass_kg

TOY = "toy-snatch"


class SnatchToy:
    """Massless line: constant relative acceleration a = (D_pc - F) / M_pc, snatch dv sqrt(k m_eff)."""

    name = TOY
    capabilities = Capabilities(has_field=False, summary_only=True)

    def simulate(self, config: Config, *, record: bool = True) -> SimulationResult:
        pc, fl, L = config.pilot_chute, config.flight, config.lines.length_m
        drag_N = 0.5 * fl.air_density_kg_m3 * pc.cds_steady_m2 * fl.v0_m_s**2
        a = (drag_N - config.pack.friction_N) / pc.mass_kg
        t_st = math.sqrt(2.0 * L / a)
        dv = a * t_st
        k = axial_stiffness_N(config.lines) / L
        m_eff = reduced_mass_kg(config.payload.mass_kg + config.pack.mass_kg, pc.mass_kg)
        snatch = dv * math.sqrt(k * m_eff)
        t_pk = t_st + 0.5 * math.pi * math.sqrt(m_eff / k)
        tapes = tuple(
            TapeEvent(p, f) for p, f in zip(config.tapes.positions_m, config.tapes.break_strength_N, strict=True)
        )
        record_ = RunRecord(
            model=self.name,
            tapes=tapes,
            tape_stop_s=(None,) * len(tapes),
            t_stretch_s=t_st,
            dv_stretch_m_s=dv,
            m_eff_stretch_kg=m_eff,
            snatch=SnatchLoads(load_N=snatch, time_s=t_pk, payload_end_N=snatch, pilot_end_N=snatch),
            peak_inflation_N=drag_N,
            peak_inflation_time_s=0.0,
            max_tension_N=snatch,
        )
        summary = summarize(config, record_)
        ts = xr.Dataset()
        if record:
            t = np.arange(0.0, config.solver.t_end_s, config.solver.output_dt_s)
            w = math.sqrt(k / m_eff)
            tension = np.where(t < t_st, config.pack.friction_N, snatch * np.sin(np.clip(w * (t - t_st), 0, math.pi)))
            ts = xr.Dataset(
                {
                    "tension_pilot_end_N": ("time", tension, {"units": "N"}),
                    "extracted_length_m": ("time", np.minimum(0.5 * a * t**2, L), {"units": "m"}),
                },
                coords={"time": ("time", t, {"units": "s"})},
            )
        return SimulationResult(config=config, summary=summary, timeseries=ts)


@pytest.fixture
def toy():
    model = register_model(SnatchToy())
    yield model
    unregister_model(TOY)


def test_builtin_models_meet_the_contract():
    assert models.available_models() == ("reduced", "lumped")
    assert models.available_models(auto=True)[-1] == "auto"
    for name in models.available_models():
        m = models.get_model(name)
        assert isinstance(m, Model) and m.name == name
    assert models.available_models(has_field=True) == ("lumped",)
    assert models.get_model("reduced").capabilities.summary_only


def test_unknown_model_is_a_one_line_error_naming_the_option():
    with pytest.raises(ConfigError, match=r"^--model: unknown model 'nope'; choose one of reduced, lumped, auto$"):
        chuteline.simulate(load_config("paper-notape"), "nope")
    with pytest.raises(ConfigError, match=r"^model: unknown model 'auto'; choose one of reduced, lumped$"):
        models.get_model("auto", "model")


def test_register_refuses_what_is_not_a_model():
    class NoSimulate:
        name = "x"
        capabilities = Capabilities()

    with pytest.raises(ValueError, match="lacks"):
        register_model(NoSimulate())  # type: ignore[arg-type]
    for bad in ("", "auto", "a b"):
        m = SnatchToy()
        m.name = bad
        with pytest.raises(ValueError, match="bad model name"):
            register_model(m)
    with pytest.raises(ValueError, match="registered already"):
        register_model(type("Other", (SnatchToy,), {"name": "reduced"})())
    assert models.get_model("reduced").name == "reduced"


def test_a_third_model_runs_through_simulate(toy):
    assert models.available_models() == ("reduced", "lumped", TOY)
    assert models.available_models(has_field=False) == ("reduced", TOY)
    cfg = load_config("paper-notape")
    r = chuteline.simulate(cfg, TOY)
    assert r.summary.model == TOY and r.summary.outcome == "extracted"
    assert 0.5 < r.summary.extraction_time_s < 2.0  # a massless line pays out faster than the reduced model's
    assert r.summary.snatch_load_N == pytest.approx(toy.simulate(cfg).summary.snatch_load_N, rel=0, abs=0)
    # the shared summary builder put the closed forms beside the toy's own snatch: the toy's is
    # the undamped spring-mass's dv sqrt(k m_eff), the closed form adds the line's light damping
    assert r.summary.snatch_closed_form_N == pytest.approx(r.summary.snatch_load_N, rel=0.05)
    assert r.summary.snatch_closed_form_N != r.summary.snatch_load_N
    assert r.summary.snatch_paper_eq9_N is not None and r.summary.max_line_strain > 0
    sol = r.solution  # no continuous solution of its own: its recorded series, interpolated
    assert sol is not None and not sol.exact
    t = r.timeseries["time"].values
    mid = 0.5 * (t[10] + t[11])
    want = 0.5 * (r.timeseries["extracted_length_m"].values[10] + r.timeseries["extracted_length_m"].values[11])
    assert sol(np.array([mid]))["extracted_length_m"][0] == pytest.approx(want, rel=1e-12)
    many = chuteline.simulate_many([cfg, load_config("paper-tapes6")], TOY, workers=1)
    assert [m.summary.model for m in many] == [TOY, TOY]


def test_a_third_model_runs_from_the_cli(toy, tmp_path: Path):
    from chuteline.cli import app

    out = tmp_path / "run"
    res = CliRunner().invoke(app, ["simulate", "paper-notape", "--model", TOY, "--out", str(out), "--no-plots"])
    assert res.exit_code == 0, res.output
    assert json.loads((out / "summary.json").read_text())["model"] == TOY


def test_a_third_model_runs_a_study_and_a_sweep(toy):
    from chuteline.config import load_raw
    from chuteline.studies import STUDIES
    from chuteline.sweep.runner import run_batch
    from chuteline.sweep.spec import Case, SweepSpec

    study = STUDIES["tape-count"](base="paper-tapes6", model=TOY, overrides=[], console=None)
    assert study.model == TOY and len(study.cases) >= 2
    spec = SweepSpec(base="paper-notape", model=TOY, parameters={"pack.friction_N": {"values": [300.0, 400.0]}})
    cases = [Case(i, f"k{i}", {"pack.friction_N": f}) for i, f in enumerate((300.0, 400.0))]
    rows = run_batch(load_raw(spec.base), spec.model, cases)
    assert [r["status"] for r in rows] == ["ok", "ok"], rows
    assert rows[0]["extraction_time_s"] < rows[1]["extraction_time_s"]  # more friction, slower pay-out


def test_the_particle_study_asks_for_a_field_model(toy):
    from chuteline.studies import STUDIES

    with pytest.raises(ConfigError, match=f"--model {TOY} gives no field; use --model lumped$"):
        STUDIES["particles"](base="paper-tapes6", model=TOY, overrides=[], console=None)


def test_calibration_reads_a_third_models_trace_from_its_series(toy):
    from chuteline.calibration import evaluate

    cfg = load_config("paper-notape")
    ev = evaluate(cfg, TOY, trace_until_s=1.5)
    assert ev.summary["model"] == TOY
    assert ev.tension_N is not None and ev.tension_N.max() == pytest.approx(ev.summary["snatch_load_N"], rel=1e-3)
    dense = evaluate(cfg, "reduced", trace_until_s=1.5)  # the reduced model's dense output
    assert dense.t is not None and np.min(np.diff(dense.t)) < 1e-6  # both sides of its stage switches


def test_a_removed_model_is_unknown_again(toy):
    unregister_model(TOY)
    with pytest.raises(ConfigError, match="unknown model"):
        chuteline.simulate(load_config("paper-notape"), TOY)


# ---------------------------------------------------------------- the source fingerprint

PHYSICS = (
    "pack.py",
    "pilot_chute.py",
    "line_bundle.py",
    "tapes.py",
    "payload.py",
    "flight.py",
    "snatch.py",
    "results.py",
    "config.py",
    "models/_lumped_kernel.py",
    "models/_reduced_kernel.py",
    "models/lumped.py",
    "models/reduced.py",
    "models/__init__.py",
)


def test_the_fingerprint_covers_every_module_the_models_run():
    files = {"/".join(p.parts[-2:]) if p.parent.name == "models" else p.name for p in models.source_files()}
    assert set(PHYSICS) <= files
    assert not {"io.py", "cli.py", "plots"} & files  # output code does not invalidate solver caches


@pytest.mark.parametrize("name", PHYSICS)
def test_editing_a_physics_module_changes_the_fingerprint(name: str, monkeypatch):
    from chuteline.surrogate.dataset import solver_fingerprint

    before, before_data = models.source_fingerprint(), solver_fingerprint()
    real = Path.read_bytes

    def edited(self: Path) -> bytes:
        data = real(self)
        return data + b"\n# edited\n" if self.as_posix().endswith("chuteline/" + name) else data

    monkeypatch.setattr(Path, "read_bytes", edited)
    assert models.source_fingerprint() != before
    assert solver_fingerprint() != before_data


def test_the_fingerprint_follows_the_file_list(monkeypatch, tmp_path: Path):
    from chuteline.models import _registry

    a, b = tmp_path / "chuteline" / "a.py", tmp_path / "chuteline" / "b.py"
    a.parent.mkdir()
    a.write_text("x = 1\n")
    b.write_text("y = 2\n")
    monkeypatch.setattr(_registry, "source_files", lambda names=None: [a])
    one = models.source_fingerprint()
    monkeypatch.setattr(_registry, "source_files", lambda names=None: [a, b])
    two = models.source_fingerprint()
    a.write_text("x = 3\n")
    assert len({one, two, models.source_fingerprint()}) == 3
