"""Replaying a run through the CLI repeats it: same configuration, same model."""

from __future__ import annotations

import json
import subprocess
import sys

import pytest

#: A short, coarse lumped run (a few seconds) that still stretches its line.
LUMPED_FAST = ["--set", "lumped.n_nodes=41", "--set", "solver.t_end_s=1.3"]


def chuteline(*args):
    return subprocess.run([sys.executable, "-m", "chuteline.cli", *args], capture_output=True, text=True, timeout=600)


@pytest.fixture(scope="module")
def lumped_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("runs") / "lumped"
    r = chuteline("simulate", "paper-tapes6", "--model", "lumped", "--out", str(out), "--no-plots", *LUMPED_FAST)
    assert r.returncode == 0, r.stderr
    return out


def test_lumped_summary_replays_on_the_lumped_model(lumped_run, tmp_path):
    s = json.loads((lumped_run / "summary.json").read_text())
    again = tmp_path / "again"
    r = chuteline("simulate", str(lumped_run / "summary.json"), "--out", str(again), "--no-plots")
    assert r.returncode == 0, r.stderr
    s2 = json.loads((again / "summary.json").read_text())
    assert s2["model"] == "lumped" and (again / "fields.nc").is_file()
    assert s2["config"] == s["config"]
    for key in ("snatch_load_N", "extraction_time_s", "max_tension_s_norm", "tapes_broken"):
        assert s2[key] == s[key], key  # the run is deterministic: a replay repeats it exactly


def test_a_run_folder_replays_like_its_summary(lumped_run, tmp_path):
    r = chuteline("simulate", str(lumped_run), "--out", str(tmp_path / "again"), "--no-plots")
    assert r.returncode == 0, r.stderr
    s, s2 = (json.loads((d / "summary.json").read_text()) for d in (lumped_run, tmp_path / "again"))
    assert s2["model"] == "lumped" and s2["snatch_load_N"] == s["snatch_load_N"]


def test_explicit_model_overrides_the_recorded_one(lumped_run, tmp_path):
    out = tmp_path / "reduced"
    r = chuteline("simulate", str(lumped_run / "summary.json"), "--model", "reduced", "--out", str(out), "--no-plots")
    assert r.returncode == 0, r.stderr
    assert json.loads((out / "summary.json").read_text())["model"] == "reduced"
    assert not (out / "fields.nc").exists()


def test_old_summary_without_new_names_replays(lumped_run, tmp_path):
    """A 0.1.0 summary.json (old key names, chuteline_version at the top) still replays on its model."""
    s = json.loads((lumped_run / "summary.json").read_text())
    old = {k: v for k, v in s.items() if k not in ("provenance", "snatch_location_s_norm")}
    old["snatch_location_s"] = s["snatch_location_s_norm"]
    src = tmp_path / "old" / "summary.json"
    src.parent.mkdir()
    src.write_text(json.dumps(old))
    out = tmp_path / "new"
    r = chuteline("simulate", str(src), "--out", str(out), "--no-plots")
    assert r.returncode == 0, r.stderr
    s2 = json.loads((out / "summary.json").read_text())
    assert s2["model"] == "lumped" and s2["snatch_location_s_norm"] == s["snatch_location_s_norm"]


def test_study_case_replays_on_the_study_model(tmp_path):
    out = tmp_path / "study"
    r = chuteline("study", "tape-position", "--model", "reduced", "--out", str(out), "--set", "solver.t_end_s=1.3")
    assert r.returncode == 0, r.stderr
    case = json.loads((out / "cases" / "G2.json").read_text())
    assert case["model"] == "reduced"
    # a case written with another model replays on that model
    case["model"] = "lumped"
    case["config"]["lumped"]["n_nodes"] = 41
    src = tmp_path / "G2.json"
    src.write_text(json.dumps(case))
    again = tmp_path / "again"
    r2 = chuteline("simulate", str(src), "--out", str(again), "--no-plots")
    assert r2.returncode == 0, r2.stderr
    s = json.loads((again / "summary.json").read_text())
    assert s["model"] == "lumped" and s["config"]["tapes"] == case["config"]["tapes"]
