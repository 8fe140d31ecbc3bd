"""The CLI's global options (--version, -q, -v), plain tables when piped, and `chuteline export`."""

from __future__ import annotations

import json
import subprocess
import sys

import pandas as pd
import pytest
import typer
from typer.testing import CliRunner

import chuteline
from chuteline.cli import app

FAST = ["--set", "solver.t_end_s=1.3", "--no-plots"]


def run(*args):
    return CliRunner().invoke(app, list(args))


def test_version():
    r = run("--version")
    assert r.exit_code == 0 and r.stdout.strip() == f"chuteline {chuteline.__version__}"


def test_every_command_takes_quiet_and_verbose():
    group = typer.main.get_command(app)
    names = group.list_commands(typer.Context(group))
    assert {"simulate", "study", "sweep", "optimize", "train", "export", "compare"} <= set(names)
    for name in names:
        r = run(name, "--help")
        assert r.exit_code == 0, name
        assert "--quiet" in r.stdout and "--verbose" in r.stdout, name


def test_quiet_prints_no_table_but_keeps_warnings(tmp_path):
    for where in (["-q", "simulate"], ["simulate", "-q"]):
        out = tmp_path / where[0]
        # a strain limit below the preset's 3.8 % strain: a run with a warning
        r = run(*where, "paper-tapes6", "--out", str(out), *FAST, "--set", "lines.strain_limit=0.03")
        assert r.exit_code == 0, r.output
        assert r.stdout == ""
        assert "warning: largest line strain" in r.stderr  # warnings are never silenced
        assert (out / "summary.json").is_file()


def test_verbose_logs_timings_before_or_after_the_command(tmp_path):
    for i, where in enumerate((["-v", "simulate"], ["simulate", "-v"])):
        r = run(*where, "paper-tapes6", "--out", str(tmp_path / f"v{i}"), *FAST)
        assert r.exit_code == 0, r.output
        assert "INFO chuteline.cli: reduced model:" in r.stderr
    r = run("simulate", "paper-tapes6", "--out", str(tmp_path / "n"), *FAST)
    assert "INFO" not in r.stderr  # the next command starts at the default level again


def test_piped_tables_are_plain_text(tmp_path):
    r = subprocess.run(
        [sys.executable, "-m", "chuteline.cli", "simulate", "paper-tapes6", "--out", str(tmp_path / "p"), *FAST],
        capture_output=True,
        text=True,
        timeout=600,
    )
    assert r.returncode == 0, r.stderr
    assert not set("│┃┏━─╭") & set(r.stdout)  # no box drawing when piped
    rows = {line.split("  ")[0]: line.split()[-2:] for line in r.stdout.splitlines() if "  " in line}
    s = json.loads((tmp_path / "p" / "summary.json").read_text())
    assert rows["snatch load (bundle)"] == [f"{s['snatch_load_N']:.0f}", "N"]


def test_optimize_shows_its_search_progress(tmp_path):
    p = tmp_path / "o.yaml"
    p.write_text(
        "n_tapes: 2\nsearch_model: reduced\nmaxiter: 2\npopsize: 4\nverify_model: reduced\nverify_top: 1\n"
        "robust: {n_samples: 10, probability: 0.5, reference: false}\n"
    )
    r = run("optimize", str(p), "--out", str(tmp_path / "out"))
    assert r.exit_code == 0, r.output
    assert "search" in r.stderr and "2/2" in r.stderr and "generations" in r.stderr
    q = run("optimize", str(p), "--out", str(tmp_path / "out2"), "-q")
    assert q.exit_code == 0 and "generations" not in q.stderr and q.stdout == ""


@pytest.mark.parametrize("fmt", ["csv", "parquet"])
def test_export_through_the_cli(fmt, tmp_path):
    runs = tmp_path / "run"
    assert run("simulate", "paper-tapes6", "--out", str(runs), *FAST).exit_code == 0
    r = run("export", str(runs), "--format", fmt, "--out", str(tmp_path / "x"))
    assert r.exit_code == 0, r.output
    table = (
        pd.read_csv(tmp_path / "x" / "timeseries.csv")
        if fmt == "csv"
        else pd.read_parquet(tmp_path / "x" / "timeseries.parquet")
    )
    assert table.columns[0] == "time_s" and "tension_pilot_end_N" in table.columns
    units = json.loads((tmp_path / "x" / "units.json").read_text())
    assert units[f"timeseries.{fmt}"]["tension_pilot_end_N"]["units"] == "N"


@pytest.mark.parametrize(
    ("args", "needle"), [(["--format", "xlsx"], "--format 'xlsx'"), (["--format", "csv"], "no timeseries.nc")]
)
def test_export_bad_input_exit_2_one_line_nothing_written(args, needle, tmp_path):
    r = subprocess.run(
        [sys.executable, "-m", "chuteline.cli", "export", str(tmp_path), *args, "--out", str(tmp_path / "x")],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert r.returncode == 2
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: ") and needle in lines[0]
    assert not (tmp_path / "x").exists()
