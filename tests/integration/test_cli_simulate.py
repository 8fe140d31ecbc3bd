"""The CLI end to end: simulate, presets, errors (exit 2, one line, nothing written), demo."""

from __future__ import annotations

import json
import subprocess
import sys

import pytest
import xarray as xr


def chuteline(*args, cwd=None):
    return subprocess.run(
        [sys.executable, "-m", "chuteline.cli", *args], capture_output=True, text=True, cwd=cwd, timeout=600
    )


def test_presets_lists_both():
    r = chuteline("presets")
    assert r.returncode == 0
    assert "paper-notape" in r.stdout and "paper-tapes6" in r.stdout


def test_simulate_reduced_writes_outputs(tmp_path):
    out = tmp_path / "run"
    r = chuteline("simulate", "paper-tapes6", "--model", "reduced", "--out", str(out))
    assert r.returncode == 0, r.stderr
    assert {"summary.json", "timeseries.nc", "tension.png"} <= {p.name for p in out.iterdir()}
    s = json.loads((out / "summary.json").read_text())
    assert s["model"] == "reduced" and s["tapes_total"] == 6
    ds = xr.open_dataset(out / "timeseries.nc", engine="h5netcdf")
    for v in (
        "payload_along_path_m",
        "payload_v_along_path_m_s",
        "pilot_chute_along_path_m",
        "pilot_chute_v_along_path_m_s",
        "extracted_length_m",
        "tension_pilot_end_N",
        "tension_pack_mouth_N",
        "cds_m2",
        "stage",
    ):
        assert v in ds and "units" in ds[v].attrs
    assert ds.time.attrs["units"] == "s"
    ds.close()
    # the summary is a source: the run repeats from it
    again = tmp_path / "again"
    r2 = chuteline("simulate", str(out / "summary.json"), "--out", str(again))
    assert r2.returncode == 0, r2.stderr
    s2 = json.loads((again / "summary.json").read_text())
    assert s2["config"] == s["config"]
    assert s2["extraction_time_s"] == s["extraction_time_s"]


def test_set_overrides(tmp_path):
    out = tmp_path / "o"
    r = chuteline(
        "simulate",
        "paper-tapes6",
        "--set",
        "tapes.positions_m=[3, 8]",
        "--set",
        "tapes.break_strength_N=800",
        "--out",
        str(out),
        "--no-plots",
    )
    assert r.returncode == 0, r.stderr
    s = json.loads((out / "summary.json").read_text())
    assert [t["position_m"] for t in s["tapes"]] == [3.0, 8.0]
    assert s["config"]["tapes"]["break_strength_N"] == [800.0, 800.0]


@pytest.mark.parametrize(
    ("args", "needle"),
    [
        (["simulate", "no-such-preset"], "unknown preset"),
        (["simulate", "missing.yaml"], "no such file"),
        (["simulate", "bad.yaml"], "not valid YAML"),
        (["simulate", "paper-tapes6", "--set", "lines.bogus=1"], "lines.bogus: unknown key"),
        (["simulate", "paper-tapes6", "--set", "payload.mass_kg=-3"], "payload.mass_kg"),
        (["simulate", "paper-tapes6", "--set", "tapes.positions_m=[30]"], "tapes.positions_m"),
        (["simulate", "paper-tapes6", "--model", "nope"], "--model"),
        (["simulate", "paper-tapes6", "--set", "solver.t_end_s"], "dotted.path=value"),
    ],
)
def test_bad_input_exit_2_one_line_nothing_written(tmp_path, args, needle):
    (tmp_path / "bad.yaml").write_text("lines: [unclosed\n")
    out = tmp_path / "out"
    r = chuteline(*args, "--out", str(out), cwd=tmp_path)
    assert r.returncode == 2
    assert needle in r.stderr
    assert "Traceback" not in r.stderr
    assert len(r.stderr.strip().splitlines()) == 1
    assert not out.exists()
    assert not [p for p in tmp_path.iterdir() if p.name.startswith(".out.tmp")]


def test_failed_run_leaves_existing_output_untouched(tmp_path):
    out = tmp_path / "o"
    assert chuteline("simulate", "paper-notape", "--out", str(out), "--no-plots").returncode == 0
    before = (out / "summary.json").read_text()
    r = chuteline("simulate", "paper-notape", "--set", "lines.n_lines=0", "--out", str(out))
    assert r.returncode == 2
    assert (out / "summary.json").read_text() == before


def test_demo(tmp_path):
    out = tmp_path / "demo"
    r = chuteline("demo", "--out", str(out))
    assert r.returncode == 0, r.stderr
    assert (out / "summary.md").is_file()
    for preset in ("paper-notape", "paper-tapes6"):
        d = out / f"{preset}-reduced"
        assert (d / "summary.json").is_file() and (d / "tension.png").is_file()


def test_model_auto_picks_and_records_the_model(tmp_path):
    out = tmp_path / "auto"
    r = chuteline("simulate", "paper-notape", "--model", "auto", "--out", str(out), "--no-plots")
    assert r.returncode == 0, r.stderr
    s = json.loads((out / "summary.json").read_text())
    assert s["model"] == "lumped" and s["model_choice"]["model"] == "lumped"
    assert s["model_choice"]["requested"] == "auto" and s["model_choice"]["reasons"]
    assert s["adequacy"]["use_lumped"] is True
    assert "outside its domain" not in r.stderr
    # the reduced model alone warns, on stderr and in summary.json
    red = tmp_path / "red"
    r = chuteline("simulate", "paper-notape", "--model", "reduced", "--out", str(red), "--no-plots")
    assert r.returncode == 0, r.stderr
    assert "reduced model outside its domain" in r.stderr
    s = json.loads((red / "summary.json").read_text())
    assert any("outside its domain" in w for w in s["warnings"]) and s["adequacy"]["impact_ratio"] > 0.1
