"""Studies and the report through the CLI."""

from __future__ import annotations

import json
import subprocess
import sys

import pandas as pd


def chuteline(*args):
    return subprocess.run([sys.executable, "-m", "chuteline.cli", *args], capture_output=True, text=True, timeout=900)


def test_study_tape_position(tmp_path):
    out = tmp_path / "tp"
    r = chuteline("study", "tape-position", "--out", str(out))
    assert r.returncode == 0, r.stderr
    t = pd.read_parquet(out / "table.parquet")
    assert list(t.group) == ["G1", "G2", "G3", "G4", "G5"]
    assert (out / "table.csv").is_file() and (out / "tape_position.png").is_file()
    # each row reruns alone from its case file
    case = json.loads((out / "cases" / "G4.json").read_text())
    assert case["config"]["tapes"]["positions_m"] == [2.4, 4.9, 8.0, 12.3, 16.1, 19.2]
    again = tmp_path / "g4"
    r2 = chuteline("simulate", str(out / "cases" / "G4.json"), "--out", str(again), "--no-plots")
    assert r2.returncode == 0, r2.stderr
    s = json.loads((again / "summary.json").read_text())
    g4 = t[t.group == "G4"].iloc[0]
    assert s["snatch_load_N"] == g4.snatch_load_N


def test_unknown_study_exit_2(tmp_path):
    r = chuteline("study", "nope", "--out", str(tmp_path / "x"))
    assert r.returncode == 2 and "unknown study" in r.stderr
    assert not (tmp_path / "x").exists()


def test_report(tmp_path):
    r = chuteline("report", "--out", str(tmp_path / "docs"), "--model", "reduced")
    assert r.returncode == 0, r.stderr
    text = (tmp_path / "docs" / "REPRODUCTION.md").read_text()
    for heading in ("Table 6", "Table 5", "Fig. 6", "Fig. 9", "Table 3", "Fig. 5"):
        assert heading in text
    figs = list((tmp_path / "docs" / "figures").glob("*.png"))
    assert len(figs) >= 3
