"""Sweeps: every input checked before anything is written; a folder of another spec refused."""

from __future__ import annotations

import json

import pytest

from chuteline.errors import ChutelineError
from chuteline.sweep import runner

from .conftest import refused

SPEC = """\
base: paper-tapes6
parameters:
  tapes.break_strength_N: {values: [1500.0, 3500.0]}
"""


def _spec(work, text=SPEC, name="spec.yaml"):
    (work / name).write_text(text)
    return name


@pytest.mark.parametrize(
    ("args", "word"),
    [
        (["--workers", "-1"], "--workers"),
        (["--workers", "0"], "--workers"),
        (["--workers", "1000000"], "--workers"),
        (["--batch-size", "0"], "--batch-size"),
        (["--scheduler", "garbage"], "--scheduler"),
        (["--case-timeout", "-3"], "--case-timeout"),
    ],
)
def test_bad_options_are_refused_before_any_write(work, args, word):
    spec = _spec(work)
    refused(work, "sweep", spec, "--out", "sw", *args, match=word)


@pytest.mark.parametrize(
    ("text", "word"),
    [
        ("", "empty"),
        ("# comment only\n", "empty"),
        ("base: paper-tapes6\nparameters:\n  payload.mass_kg: {values: [1.0, .nan]}\n", "finite"),
        ("base: paper-tapes6\nparameters:\n  payload.mass_kg: {values: [1.0, .inf]}\n", "finite"),
        ("base: paper-tapes6\nparameters:\n  payload.mass_kg: {dist: uniform, low: 1.0, high: .inf}\n", "finite"),
        ("base: paper-tapes6\nparameters:\n  tapes.positions_m[9]: {values: [1.0]}\n", "index 9"),
        ("base: paper-tapes6\nmode: random\nn_samples: 10000000\nparameters:\n"
         "  payload.mass_kg: {dist: uniform, low: 1.0, high: 2.0}\n", "n_samples"),
        ("base: paper-tapes6\nparameters:\n" + "".join(
            f"  {p}: {{values: [{', '.join(str(1.0 + i) for i in range(100))}]}}\n"
            for p in ("payload.mass_kg", "pilot_chute.mass_kg", "pack.friction_N", "flight.v0_m_s")), "cases"),
        ("base: paper-tapes6\nbase: paper-notape\nparameters:\n  payload.mass_kg: {values: [1.0]}\n", "duplicate"),
    ],
)  # fmt: skip
def test_bad_specs_are_spec_errors(work, text, word):
    spec = _spec(work, text)
    refused(work, "sweep", spec, "--out", "sw", match=word)


def test_a_folder_of_another_spec_is_refused_and_the_same_spec_resumed(work, tmp_path):
    a = work / "a.yaml"
    a.write_text(SPEC)
    o = runner.run_sweep(a, work / "sw", n_workers=1, processes=False)
    assert o.complete and o.n_run == 2 and o.n_workers_ran == 1
    meta = json.loads((work / "sw" / "sweep.json").read_text())
    assert meta["n_workers_ran"] == 1
    (work / "sw" / "shards" / ".0123.json.99.tmp").write_text('{"half')  # a killed shard write
    (work / ".sw.tmp-dead").mkdir()  # a killed final write
    o2 = runner.run_sweep(a, work / "sw", n_workers=1, processes=False)
    assert o2.n_reused == 2 and o2.n_run == 0
    assert not (work / "sw" / "shards" / ".0123.json.99.tmp").exists() and not (work / ".sw.tmp-dead").exists()
    other = SPEC.replace("tapes.break_strength_N", "pilot_chute.mass_kg").replace("1500.0, 3500.0", "2.0, 3.0")
    b = _spec(work, other, "b.yaml")
    refused(work, "sweep", b, "--out", "sw", match="another spec")
    o3 = runner.run_sweep(work / b, work / "sw", n_workers=1, processes=False, overwrite=True)
    assert o3.n_reused == 0 and o3.n_run == 2
    assert len(list((work / "sw" / "shards").glob("*.json"))) == 2  # the other spec's shards are gone


def test_a_folder_of_other_files_is_not_a_sweep(work):
    (work / "sw").mkdir()
    (work / "sw" / "notes.txt").write_text("mine")
    spec = _spec(work)
    refused(work, "sweep", spec, "--out", "sw", match="not a sweep")


def test_a_slow_case_is_recorded_as_failed(work, monkeypatch):
    import time

    real = runner.run_batch

    def slow(base_raw, model, cases):
        if any(c.inputs["tapes.break_strength_N"] == 3500.0 for c in cases):
            time.sleep(8)
        return real(base_raw, model, cases)

    monkeypatch.setattr(runner, "run_batch", slow)
    monkeypatch.setattr(runner, "POLL_S", 0.2)
    spec = _spec(work)
    o = runner.run_sweep(work / spec, work / "sw", n_workers=2, processes=False, batch_size=1, case_timeout_s=1.0)
    assert o.n_ok == 1 and o.n_error == 1
    assert any("time limit" in e for e in o.errors)


def test_no_scheduler_answers_within_the_stated_time(work, monkeypatch):
    import socket

    monkeypatch.setattr(runner, "SCHEDULER_TIMEOUT_S", 2)
    srv = socket.socket()
    srv.bind(("127.0.0.1", 0))
    srv.listen(1)  # accepts and never speaks Dask
    port = srv.getsockname()[1]
    spec = _spec(work)
    try:
        with pytest.raises(ChutelineError, match="within 2 s"):
            runner.run_sweep(work / spec, work / "sw", scheduler=f"tcp://127.0.0.1:{port}")
    finally:
        srv.close()
