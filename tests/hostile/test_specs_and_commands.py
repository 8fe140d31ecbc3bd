"""optimize, calibrate, show, report, study: hostile specs and options refused before any work."""

from __future__ import annotations

import time

import pytest

from .conftest import cli, refused

OPT = "n_tapes: 2\nsearch_model: reduced\nmaxiter: 2\npopsize: 4\nverify_model: reduced\nverify_top: 1\n"


@pytest.mark.parametrize(
    ("text", "word"),
    [
        ("", "empty"),
        ("# nothing\n", "empty"),
        (OPT + "strength_N: [1000.0, .inf]\n", "finite"),
        (OPT + "positions_m: [.nan, 20.0]\n", "finite"),
        (OPT + "n_tapes: 3\n", "duplicate"),
        (OPT.replace("maxiter: 2\n", "maxiter: true\n"), "boolean"),
        (OPT + "robust: {tolerances: {payload.mass: {dist: normal, mean: 1.0, std: 0.1}}}\n", "tolerances"),
        (OPT + "robust: {tolerances: {payload.mass_kg: {dist: normal, mean: 1.0, std: -0.1}}}\n", "tolerances"),
        (OPT + "robust: {tolerances: {'tapes.positions_m[9]': {values: [3.0]}}}\n", "index 9"),
    ],
)
def test_optimize_specs_are_refused_before_the_search(work, text, word):
    (work / "o.yaml").write_text(text)
    t0 = time.perf_counter()
    refused(work, "optimize", "o.yaml", "--out", "opt", match=word)
    assert time.perf_counter() - t0 < 30  # no search ran


CAL = "base: paper-tapes6\nparameters:\n  pack.friction_N: {low: 100.0, high: 900.0}\n"


@pytest.mark.parametrize(
    ("text", "word"),
    [
        (CAL + "targets:\n  extraction_time_s: {value: 1.0, sigma: .inf}\n", "finite"),
        (CAL + "targets:\n  extraction_time_s: {value: true, sigma: 0.01}\n", "boolean"),
        (CAL + "targets:\n  extraction_time_s: {value: .nan, sigma: 0.01}\n", "finite"),
        ("base: paper-tapes6\nparameters:\n  pack.friction_N: {low: 100.0, high: .nan}\n"
         "targets:\n  extraction_time_s: {value: 1.0, sigma: 0.01}\n", "finite"),
        (CAL + "trace: {file: trace.csv, sigma_N: 10.0}\n", "finite numbers"),
    ],
)  # fmt: skip
def test_calibration_specs_are_refused(work, text, word):
    rows = ["t_s,tension_N"] + [f"{0.001 * i},{'nan' if i % 4 else 100.0}" for i in range(400)]
    (work / "trace.csv").write_text("\n".join(rows) + "\n")  # three quarters NaN
    (work / "c.yaml").write_text(text)
    refused(work, "calibrate", "c.yaml", "--out", "cal", match=word)


def test_show_and_report_refuse_names_outside_the_presets(work):
    refused(work, "show", "../../../etc/passwd", match="unknown preset")
    refused(work, "show", "", match="preset")
    refused(work, "report", "--out", "docs", "--model", "bogus", match="--model")
    refused(work, "study", "tape-count", "--model", "bogus", "--out", "s", match="--model")
    refused(work, "study", "bogus", "--out", "s", match="unknown study")


def test_presets_and_show_run(work):
    assert cli("presets").exit_code == 0
    r = cli("show", "paper-tapes6")
    assert r.exit_code == 0 and "tapes:" in r.stdout
