"""Calibration: spec validation, the covariance, recovery of known parameters from synthetic data."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from chuteline.calibration import (
    calibrate,
    calibrated_yaml,
    covariance,
    model_trace,
    parse_calibration_spec,
    read_trace,
)
from chuteline.config import load_config
from chuteline.errors import ConfigError

_PRESET = load_config("paper-tapes6")
# the truth of the recovery tests: the preset's own values (the synthetic data are made with them)
TRUE = {"pilot_chute.mass_kg": _PRESET.pilot_chute.mass_kg, "pack.friction_N": _PRESET.pack.friction_N}


@pytest.mark.parametrize(
    "data, expect",
    [
        ({"base": "paper-tapes6", "parameters": {"pack.friction_N": {}}}, "targets: give scalar targets"),
        (
            {"base": "paper-tapes6", "parameters": {"pack.frict": {}}, "targets": {"x": {"value": 1, "sigma": 1}}},
            "'frict' in pack",
        ),  # fmt: skip
        (
            {
                "base": "paper-tapes6",
                "parameters": {"pack.friction_N": {"low": 5, "high": 1}},
                "targets": {"x": {"value": 1, "sigma": 1}},
            },
            "must be > low",
        ),  # fmt: skip
        (
            {
                "base": "paper-tapes6",
                "parameters": {"pack.friction_N": {"initial": 9, "low": 1, "high": 5}},
                "targets": {"x": {"value": 1, "sigma": 1}},
            },
            "initial",
        ),  # fmt: skip
        (
            {
                "base": "paper-tapes6",
                "parameters": {"pack.friction_N": {}},
                "targets": {"extraction_time_s": {"value": 1, "sigma": 0}},
            },
            "targets.extraction_time_s.sigma",
        ),  # fmt: skip
        (
            {"base": "paper-tapes6", "parameters": {"pack.friction_N": {}}, "trace": {"file": "a.csv", "sigma": 3}},
            "trace.sigma: unknown key",
        ),  # fmt: skip
        (
            {
                "base": "paper-tapes6",
                "parameters": {"pack.friction_N": {}},
                "trace": {"file": "a.csv"},
                "targets": {"extraction_time_s": {"value": 1, "sigma": 1}},
            },
            "trace.sigma_N: required",
        ),  # fmt: skip
    ],
)
def test_bad_calibration_specs(data, expect):
    with pytest.raises(ConfigError) as err:
        parse_calibration_spec(data)
    assert "\n" not in str(err.value) and expect in str(err.value)


def test_unknown_target_names_the_summary_keys():
    s = parse_calibration_spec({"base": "paper-tapes6", "parameters": {"pack.friction_N": {}},
                                "targets": {"snatch_N": {"value": 1, "sigma": 1}}})  # fmt: skip
    with pytest.raises(ConfigError, match=r"targets.snatch_N: not a summary scalar .*snatch_load_N"):
        calibrate(s)


def test_covariance_matches_linear_least_squares():
    rng = np.random.default_rng(5)
    x = np.linspace(0, 1, 50)
    J = np.column_stack([np.ones_like(x), x])
    r = rng.normal(0, 0.7, x.size)
    cov, s2, ident = covariance(J, r)
    assert s2 == pytest.approx(r @ r / 48)
    np.testing.assert_allclose(cov, np.linalg.inv(J.T @ J) * s2, rtol=1e-10)
    assert ident == [True, True]
    # a parameter the residuals do not depend on is not identified
    cov2, _, ident2 = covariance(np.column_stack([J, np.zeros_like(x)]), r)
    assert ident2 == [True, True, False] and np.isinf(cov2[2, 2])
    # as many residuals as parameters: no residual variance, unscaled
    cov3, s3, _ = covariance(np.eye(2) * 2.0, np.array([0.1, 0.2]))
    assert s3 is None and np.allclose(cov3, np.eye(2) / 4)


# a soft bundle with constant friction and no payload drag: its tension trace is smooth, so
# least squares on it has one minimum (the preset's stiff line puts its tape impacts on the
# trace, and the fit from 25 % low stops in a local minimum)
SOFT = {"solver.t_end_s": 1.4, "pack.friction_law": "constant", "lines.elastic_modulus_Pa": 4.0e9,
        "lines.cd_tangential": 0.5, "payload.cds_m2": 0.0}  # fmt: skip


def test_recovers_mass_and_friction_from_a_noisy_synthetic_trace(tmp_path):
    cfg = load_config("paper-tapes6", [f"{k}={v}" for k, v in SOFT.items()])
    t = np.round(np.arange(0.005, 1.25, 1e-3), 6)
    sigma = 30.0
    y = model_trace(cfg, t, 1e-3) + np.random.default_rng(42).normal(0, sigma, t.size)
    pd.DataFrame({"t_s": t, "tension_N": y}).to_csv(tmp_path / "trace.csv", index=False)
    spec = parse_calibration_spec({
        "base": "paper-tapes6",
        "overrides": SOFT,
        "parameters": {
            # started 25 % low, inside wide bounds
            name: {"initial": 0.75 * v, "low": 0.15 * v, "high": 3.0 * v} for name, v in TRUE.items()
        },
        "trace": {"file": "trace.csv", "sigma_N": sigma},
    })  # fmt: skip
    r = calibrate(spec, tmp_path)
    assert r.success and r.names == list(TRUE)
    for name, v, s in zip(r.names, r.values, r.sigmas, strict=True):
        assert 0 < s < 0.005 * TRUE[name]  # the trace pins them down ...
        assert abs(v - TRUE[name]) < 3 * s  # ... and the truth lies within the uncertainty
    assert 0.85 < r.residual_variance < 1.15  # sigma_N was right
    assert r.trace_stats["rms_residual_N"] == pytest.approx(sigma, rel=0.1)
    assert r.trace_stats["initial_rms_residual_N"] > 10 * sigma
    assert not any(r.at_bound)
    # the calibrated YAML loads back with the fitted values
    (tmp_path / "cal.yaml").write_text(calibrated_yaml(r, "spec.yaml"))
    back = load_config(tmp_path / "cal.yaml")
    assert back.pilot_chute.mass_kg == pytest.approx(r.values[0], rel=1e-12)
    assert back.pack.friction_N == pytest.approx(r.values[1], rel=1e-12)
    assert back.name == "paper-tapes6-calibrated"


def test_recovers_friction_from_scalar_targets():
    from chuteline.models.reduced import simulate_reduced

    truth = simulate_reduced(load_config("paper-tapes6", ["pack.friction_N=350"]), record=False).summary
    spec = parse_calibration_spec({
        "base": "paper-tapes6",
        "parameters": {"pack.friction_N": {"initial": 420.0, "low": 100.0, "high": 700.0}},
        "targets": {
            "extraction_time_s": {"value": truth.extraction_time_s, "sigma": 0.002},
            "straightening_dv_m_s": {"value": truth.straightening_dv_m_s, "sigma": 0.1},
            "tapes[5].t_break_s": {"value": truth.tapes[5].t_break_s, "sigma": 0.002},
        },
    })  # fmt: skip
    r = calibrate(spec)
    assert r.values[0] == pytest.approx(350.0, abs=0.05)
    assert all(abs(row["normalised"]) < 1e-3 for row in r.scalar_residuals)


def test_read_trace_checks_columns_and_window(tmp_path):
    p = tmp_path / "t.csv"
    p.write_text("time,T\n0.0,1\n0.001,2\n0.002,3\n0.003,4\n")
    spec = parse_calibration_spec({"base": "paper-tapes6", "parameters": {"pack.friction_N": {}},
                                   "trace": {"file": "t.csv"}})  # fmt: skip
    with pytest.raises(ConfigError, match="no column 't_s'.*time, T"):
        read_trace(spec.trace, tmp_path)
    spec = parse_calibration_spec({"base": "paper-tapes6", "parameters": {"pack.friction_N": {}},
                                   "trace": {"file": "t.csv", "time_column": "time", "tension_column": "T",
                                             "t_min_s": 0.5005, "time_offset_s": 0.5}})  # fmt: skip
    tr = read_trace(spec.trace, tmp_path)
    np.testing.assert_allclose(tr.t_s, [0.501, 0.502, 0.503])
    assert tr.window_s == pytest.approx(0.001) and not tr.sigma_given


def test_calibrate_command_writes_config_and_report(tmp_path):
    import json

    from typer.testing import CliRunner

    from chuteline.models.reduced import simulate_reduced
    from chuteline.sweep.cli import app

    truth = simulate_reduced(_PRESET, record=False).summary  # targets made by the model at the preset's friction
    f0 = TRUE["pack.friction_N"]
    spec = tmp_path / "cal.yaml"
    spec.write_text(
        "base: paper-tapes6\n"
        f"parameters:\n  pack.friction_N: {{initial: {1.08 * f0}, low: {0.25 * f0}, high: {1.8 * f0}}}\n"
        f"targets:\n  extraction_time_s: {{value: {truth.extraction_time_s:.6f}, sigma: 0.002}}\n"
        f"  tapes[5].t_break_s: {{value: {truth.tapes[5].t_break_s:.6f}, sigma: 0.002}}\n"
    )
    out = tmp_path / "out"
    r = CliRunner().invoke(app, ["calibrate", str(spec), "--out", str(out)])
    assert r.exit_code == 0, r.output
    assert "pack.friction_N" in r.output and "tapes[5].t_break_s" in r.output
    rep = json.loads((out / "calibration.json").read_text())
    assert rep["parameters"]["pack.friction_N"]["value"] == pytest.approx(f0, abs=2.0)
    assert load_config(out / "calibrated.yaml").pack.friction_N == pytest.approx(
        rep["parameters"]["pack.friction_N"]["value"]
    )
    spec.write_text("base: paper-tapes6\nparameters: {pack.friction_N: {}}\ntargetz: {}\n")
    bad = CliRunner().invoke(app, ["calibrate", str(spec), "--out", str(tmp_path / "o2")])
    assert bad.exit_code == 2 and not (tmp_path / "o2").exists()


def test_a_lumped_fit_with_its_jacobian_on_two_processes_equals_the_fit_in_one():
    data = {
        "base": "paper-notape",
        "model": "lumped",
        "overrides": {"lumped.n_nodes": 12},
        "parameters": {"pack.friction_N": {"initial": 420.0, "low": 100.0, "high": 700.0},
                       "pilot_chute.mass_kg": {"initial": 3.0, "low": 1.0, "high": 6.0}},
        "targets": {"extraction_time_s": {"value": 1.0, "sigma": 0.002},
                    "straightening_dv_m_s": {"value": 20.0, "sigma": 0.1}},
        "fit": {"max_nfev": 3},
    }  # fmt: skip
    # the first lumped fit of a test process ends ~1e-11 (relative) from every later one, with any
    # worker count: one short fit first, so that the two compared are fits of the same kind
    calibrate(parse_calibration_spec({**data, "fit": {"max_nfev": 1}}), workers=1)
    spec = parse_calibration_spec(data)
    one, two = calibrate(spec, workers=1), calibrate(spec, workers=2)
    np.testing.assert_array_equal(one.values, two.values)
    np.testing.assert_array_equal(one.sigmas, two.sigmas)
    assert (one.cost, one.nfev, one.scalar_residuals) == (two.cost, two.nfev, two.scalar_residuals)
    assert one.nfev > 3  # the Jacobians' runs are counted too
