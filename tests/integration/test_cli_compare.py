"""``chuteline compare`` end to end: two reduced runs, a reduced and a lumped run, bad input."""

from __future__ import annotations

import pandas as pd
import pytest
from typer.testing import CliRunner

from chuteline.cli import app
from chuteline.compare import read_run

runner = CliRunner()
LUMPED_CHEAP = ["--set", "lumped.n_nodes=40", "--set", "solver.t_end_s=1.6"]


def invoke(*args: str):
    return runner.invoke(app, list(args))


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    root = tmp_path_factory.mktemp("runs")
    made = {
        "weak": ["paper-tapes6", "--set", "tapes.break_strength_N=1000"],
        "base": ["paper-tapes6"],
        "lumped": ["paper-tapes6", "--model", "lumped", *LUMPED_CHEAP],
    }
    for name, args in made.items():
        r = invoke("simulate", *args, "--out", str(root / name))
        assert r.exit_code == 0, r.output
    return root


def test_two_reduced_runs(runs, tmp_path):
    out = tmp_path / "cmp"
    r = invoke("compare", str(runs / "base"), str(runs / "weak"), "--out", str(out))
    assert r.exit_code == 0, r.output
    assert {"compare.csv", "compare.md", "compare_tension.png"} <= {p.name for p in out.iterdir()}
    assert (out / "compare_tension.png").stat().st_size > 10_000
    table = pd.read_csv(out / "compare.csv", index_col="key")
    assert list(table.columns[-2:]) == ["base", "weak"]
    # the table holds each run's own summary values
    for name in ("base", "weak"):
        s = read_run(runs / name).summary
        assert float(table.at["snatch_load_N", name]) == pytest.approx(s.snatch_load_N, rel=1e-12)
        assert float(table.at["extraction_time_s", name]) == pytest.approx(s.extraction_time_s, rel=1e-12)
    # the one input that differs, and only that one
    inputs = table[table.group == "input"]
    assert list(inputs.quantity) == ["input: tapes.break_strength_N"]
    assert "1000.0" in inputs.at["input:tapes.break_strength_N", "weak"]
    md = (out / "compare.md").read_text()
    assert md.startswith("| quantity | unit | base | weak |")
    assert "snatch load (bundle)" in r.output and "%" in r.output


def test_reduced_and_lumped(runs, tmp_path):
    out = tmp_path / "cmp"
    r = invoke("compare", str(runs / "base"), str(runs / "lumped"), "--out", str(out))
    assert r.exit_code == 0, r.output
    table = pd.read_csv(out / "compare.csv", index_col="key")
    assert table.at["model", "base"] == "reduced" and table.at["model", "lumped"] == "lumped"
    assert "input:lumped.n_nodes" in table.index
    assert (out / "compare_tension.png").stat().st_size > 10_000


def test_same_folder_name_twice_gets_unique_labels(runs, tmp_path):
    out = tmp_path / "cmp"
    r = invoke("compare", str(runs / "base"), str(runs / "base"), "--out", str(out))
    assert r.exit_code == 0, r.output
    table = pd.read_csv(out / "compare.csv", index_col="key")
    assert {"base", "base#2"} <= set(table.columns)
    assert not (table.group == "input").any()  # identical runs: no input differs


@pytest.mark.parametrize(
    ("which", "message"),
    [("missing", "no such folder"), ("empty", "no summary.json"), ("one", "at least two runs")],
)
def test_bad_input_one_line_exit_2_nothing_written(runs, tmp_path, which, message):
    (tmp_path / "empty").mkdir()
    args = {
        "missing": [str(runs / "base"), str(tmp_path / "nope")],
        "empty": [str(runs / "base"), str(tmp_path / "empty")],
        "one": [str(runs / "base")],
    }[which]
    out = tmp_path / "cmp"
    r = invoke("compare", *args, "--out", str(out))
    assert r.exit_code == 2
    assert message in r.output and "Traceback" not in r.output
    assert not out.exists()


def test_broken_summary_is_one_line(runs, tmp_path):
    bad = tmp_path / "bad"
    bad.mkdir()
    (bad / "summary.json").write_text("{not json")
    (bad / "timeseries.nc").write_bytes((runs / "base" / "timeseries.nc").read_bytes())
    r = invoke("compare", str(runs / "base"), str(bad), "--out", str(tmp_path / "cmp"))
    assert r.exit_code == 2 and "not valid JSON" in r.output


def test_labels_name_the_columns(runs, tmp_path):
    out = tmp_path / "cmp"
    args = ["compare", str(runs / "base"), str(runs / "weak"), "--out", str(out)]
    r = invoke(*args, "--label", "G1 1500 N", "--label", "G1 1000 N")
    assert r.exit_code == 0, r.output
    assert list(pd.read_csv(out / "compare.csv", index_col="key").columns[-2:]) == ["G1 1500 N", "G1 1000 N"]
    r = invoke(*args[:-1], str(tmp_path / "other"), "--label", "only one")
    assert r.exit_code == 2 and "--label: 1 given for 2 runs" in r.output
    assert not (tmp_path / "other").exists()
