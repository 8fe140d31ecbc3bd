"""Outputs replaced whole, never mixed: --overwrite, locks, stale temporaries, --out conflicts."""

from __future__ import annotations

import json
import os
import subprocess
import sys
import time

import pytest

from chuteline.errors import OutputError
from chuteline.io import MARKER, OutputDir, clean_stale, folder_lock

from .conftest import cli, refused


def test_an_earlier_run_is_refused_then_replaced_whole(work):
    r = cli("simulate", "paper-tapes6", "--out", "run", "--no-plots")
    assert r.exit_code == 0, r.stderr
    (work / "run" / "fields.nc").write_text("an earlier lumped run's field")  # as if left by another model
    refused(work, "simulate", "paper-tapes6", "--out", "run", "--no-plots", match="--overwrite")
    r = cli("simulate", "paper-notape", "--out", "run", "--no-plots", "--overwrite")
    assert r.exit_code == 0, r.stderr
    names = {p.name for p in (work / "run").iterdir()}
    assert "fields.nc" not in names and {"summary.json", "timeseries.nc", MARKER} <= names
    assert json.loads((work / "run" / "summary.json").read_text())["config"]["name"] == "paper-notape"
    assert sorted(p.name for p in work.iterdir()) == ["run"]  # no temporary, no lock left


def test_a_folder_of_other_files_is_never_replaced(work):
    (work / "mine").mkdir()
    (work / "mine" / "thesis.tex").write_text("precious")
    refused(work, "simulate", "paper-tapes6", "--out", "mine", "--overwrite", match="did not write")
    assert (work / "mine" / "thesis.tex").read_text() == "precious"


@pytest.mark.parametrize(
    "make",
    [
        lambda w: (w / "f").write_text("x"),  # a file where the folder goes
        lambda w: os.symlink(w / "nowhere", w / "f"),  # a dangling symbolic link
    ],
)
def test_out_conflicts_are_refused(work, make):
    make(work)
    refused(work, "simulate", "paper-tapes6", "--out", "f")


def test_an_empty_out_is_refused(work):
    refused(work, "simulate", "paper-tapes6", "--out", "", match="folder name")
    refused(work, "study", "tape-count", "--out", ".")


def test_stale_temporaries_are_cleaned_and_a_half_swap_restored(work):
    (work / ".run.tmp-abc").mkdir()
    (work / ".run.tmp-abc" / "summary.json").write_text("half written")
    (work / ".run.old-xyz").mkdir()
    (work / ".run.old-xyz" / MARKER).write_text("{}")
    with folder_lock(work / "run"):
        clean_stale(work / "run")
    assert not (work / ".run.tmp-abc").exists()
    assert (work / "run" / MARKER).is_file()  # the output set aside by a killed swap is back
    assert sorted(p.name for p in work.iterdir()) == ["run"]


def test_a_failed_writer_leaves_the_earlier_output(work):
    with OutputDir(work / "run", what="test") as tmp:
        (tmp / "a.txt").write_text("first")
    with pytest.raises(RuntimeError), OutputDir(work / "run", overwrite=True) as tmp:
        (tmp / "a.txt").write_text("second")
        raise RuntimeError("killed mid-run")
    assert (work / "run" / "a.txt").read_text() == "first"
    assert sorted(p.name for p in work.iterdir()) == ["run"]


def test_a_second_writer_refuses_while_the_first_holds_the_lock(work):
    holder = subprocess.Popen(
        [sys.executable, "-c",
         "import sys, time; from pathlib import Path; from chuteline.io import folder_lock\n"
         "with folder_lock(Path('run')):\n    print('held', flush=True); time.sleep(30)"],
        cwd=work, stdout=subprocess.PIPE, text=True,
    )  # fmt: skip
    try:
        assert holder.stdout.readline().strip() == "held"
        line = refused(work, "simulate", "paper-tapes6", "--out", "run", match="another chuteline process")
        assert "lock" in line
        with pytest.raises(OutputError, match="another chuteline process"), OutputDir(work / "run"):
            pass
    finally:
        holder.kill()
        holder.wait()
    time.sleep(0.05)
    with OutputDir(work / "run") as tmp:  # the lock died with its holder
        (tmp / "x").write_text("ok")
    assert (work / "run" / "x").is_file()


def test_outputs_checked_before_the_work(work):
    """study/optimize/calibrate refuse a bad --out at once, not after the run."""
    (work / "f").write_text("x")
    (work / "o.yaml").write_text("n_tapes: 2\nsearch_model: reduced\nmaxiter: 2\nverify_model: reduced\n")
    t0 = time.perf_counter()
    refused(work, "study", "tape-count", "--out", "f")
    refused(work, "optimize", "o.yaml", "--out", "f")
    assert time.perf_counter() - t0 < 20


def test_compare_and_study_replace_their_folder_only_with_overwrite(work):
    for name in ("a", "b"):
        assert cli("simulate", "paper-tapes6", "--out", name, "--no-plots").exit_code == 0
    r = cli("compare", "a", "b", "--out", "cmp")
    assert r.exit_code == 0, r.stderr
    refused(work, "compare", "a", "b", "--out", "cmp", match="--overwrite")
    assert cli("compare", "a", "b", "--out", "cmp", "--overwrite").exit_code == 0
    refused(work, "compare", "a", "b", "--out", "a/summary.json", match="not a folder")
