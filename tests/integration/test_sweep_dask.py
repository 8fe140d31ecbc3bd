"""A real Dask scheduler and two workers on loopback; a sweep through ``--scheduler``.

The scheduler and the workers are separate processes started with the ``dask`` command, as a
user would start them on several machines. A sweep run through them gives the same numbers as
the same sweep run locally. One worker is killed (SIGKILL, no nanny to restart it) after some cases are done: the sweep
must still finish every case on the other worker. A rerun of the same command resumes and
runs nothing. Every wait is bounded; every process is ended by its id.
"""

from __future__ import annotations

import os
import shutil
import signal
import socket
import subprocess
import sys
import time
from pathlib import Path

import pandas as pd
import pytest

pytest.importorskip("distributed")

N_CASES = 120
SPEC = f"""\
base: paper-tapes6
mode: random
n_samples: {N_CASES}
seed: 3
overrides:
  solver.t_end_s: 20.0   # ~25 ms a case: slow enough to kill a worker mid-sweep
parameters:
  pack.friction_N: {{dist: uniform, low: 350.0, high: 430.0}}
  pilot_chute.mass_kg: {{dist: truncnormal, mean: 2.0, std: 0.1, low: 1.8, high: 2.2}}
"""


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _dask() -> list[str]:
    exe = shutil.which("dask", path=str(Path(sys.executable).parent)) or shutil.which("dask")
    if exe is None:
        pytest.skip("the dask command is not installed")
    return [exe]


def _wait_for(pred, timeout: float, what: str, procs=()) -> None:
    t0 = time.monotonic()
    while not pred():
        for p in procs:
            if p.poll() is not None:
                raise AssertionError(f"{what}: a process exited early (rc {p.returncode})")
        if time.monotonic() - t0 > timeout:
            raise AssertionError(f"timed out after {timeout} s waiting for {what}")
        time.sleep(0.05)


def _stop(p: subprocess.Popen) -> None:
    if p.poll() is None:
        p.send_signal(signal.SIGTERM)
        try:
            p.wait(timeout=10)
        except subprocess.TimeoutExpired:
            p.kill()
            p.wait(timeout=10)


@pytest.fixture
def cluster(tmp_path):
    """A scheduler and two nanny-less single-thread workers, all on 127.0.0.1."""
    sport = _free_port()
    addr = f"tcp://127.0.0.1:{sport}"
    env = {**os.environ, "DASK_DISTRIBUTED__COMM__TIMEOUTS__CONNECT": "10s"}
    procs: list[subprocess.Popen] = []
    logs = []
    try:
        slog = open(tmp_path / "scheduler.log", "w")  # noqa: SIM115
        logs.append(slog)
        procs.append(subprocess.Popen(
            [*_dask(), "scheduler", "--host", "127.0.0.1", "--port", str(sport), "--no-dashboard"],
            stdout=slog, stderr=subprocess.STDOUT, env=env,
        ))  # fmt: skip
        workers = []
        for i in range(2):
            wport = _free_port()
            wlog_path = tmp_path / f"worker{i}.log"
            wlog = open(wlog_path, "w")  # noqa: SIM115
            logs.append(wlog)
            p = subprocess.Popen(
                [*_dask(), "worker", addr, "--no-nanny", "--nthreads", "1", "--host", "127.0.0.1",
                 "--worker-port", str(wport), "--no-dashboard", "--name", f"w{i}", "--death-timeout", "60"],
                stdout=wlog, stderr=subprocess.STDOUT, env=env,
            )  # fmt: skip
            procs.append(p)
            workers.append((p, f"tcp://127.0.0.1:{wport}", wlog_path))
        for _p, _a, log in workers:
            _wait_for(lambda log=log: "Registered to" in log.read_text(), 60, "workers to register", procs)
        yield addr, workers
    finally:
        for p in reversed(procs):
            _stop(p)
        for f in logs:
            f.close()


def _sweep_cmd(spec: Path, out: Path, addr: str) -> list[str]:
    return [sys.executable, "-m", "chuteline.sweep.cli", "sweep", str(spec), "--out", str(out),
            "--scheduler", addr, "--batch-size", "1"]  # fmt: skip


def test_sweep_survives_a_killed_worker_and_resumes(cluster, tmp_path):
    addr, workers = cluster
    spec = tmp_path / "spec.yaml"
    spec.write_text(SPEC)
    out = tmp_path / "out"
    shards = out / "shards"
    run = subprocess.Popen(_sweep_cmd(spec, out, addr), stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        victim, victim_addr, _ = workers[1]

        def both_busy() -> bool:  # >= 20 cases done, some of them by the victim
            files = list(shards.glob("*.json")) if shards.is_dir() else []
            return len(files) >= 20 and any(victim_addr in f.read_text() for f in files)

        _wait_for(both_busy, 90, "20 cases done, some by each worker", [run])
        done_at_kill = len(list(shards.glob("*.json")))
        victim.send_signal(signal.SIGKILL)
        victim.wait(timeout=10)
        stdout, stderr = run.communicate(timeout=120)
    finally:
        if run.poll() is None:
            run.kill()
            run.wait(timeout=10)
    assert run.returncode == 0, stderr[-3000:]
    assert done_at_kill < N_CASES, "the worker was killed only after the sweep had finished"
    df = pd.read_parquet(out / "results.parquet")
    assert len(df) == N_CASES and sorted(df["case_id"]) == list(range(N_CASES))
    assert (df["status"] == "ok").all(), df.loc[df.status != "ok", "error"].tolist()[:3]
    by_worker = df["worker"].value_counts().to_dict()
    assert by_worker.get(victim_addr, 0) >= 1  # the killed worker had done cases ...
    assert by_worker.get(workers[0][1], 0) > N_CASES / 2  # ... and the survivor did the rest
    assert f"{N_CASES} cases: {N_CASES} ok, 0 error, 0 lost" in stdout

    # the same command again: every case is found finished, nothing runs
    again = subprocess.run(_sweep_cmd(spec, out, addr), capture_output=True, text=True, timeout=120)
    assert again.returncode == 0, again.stderr[-3000:]
    assert f"{N_CASES} reused from earlier runs, 0 run" in again.stdout
    pd.testing.assert_frame_equal(pd.read_parquet(out / "results.parquet"), df)


N_SAME = 200
SPEC_SAME = f"""\
base: paper-tapes6
mode: random
n_samples: {N_SAME}
seed: 11
parameters:
  pack.friction_N: {{dist: uniform, low: 300.0, high: 450.0}}
  pilot_chute.mass_kg: {{dist: truncnormal, mean: 2.0, std: 0.15, low: 1.7, high: 2.3}}
  tapes.break_strength_N: {{values: [1000, 1500, 2000]}}
"""


@pytest.mark.slow
def test_sweep_on_separate_processes_equals_the_local_run(cluster, tmp_path):
    """The same spec through ``--scheduler`` (2 worker processes) and locally: equal tables, row by row."""
    from chuteline.sweep.runner import run_sweep

    addr, workers = cluster
    spec = tmp_path / "spec.yaml"
    spec.write_text(SPEC_SAME)
    remote = subprocess.run(_sweep_cmd(spec, tmp_path / "remote", addr)[:-2], capture_output=True, text=True,
                            timeout=300)  # fmt: skip
    assert remote.returncode == 0, remote.stderr[-3000:]
    local = run_sweep(spec, tmp_path / "local", n_workers=1, processes=False)  # in this process
    assert local.complete and local.n_run == N_SAME

    a = pd.read_parquet(tmp_path / "remote" / "results.parquet")
    b = pd.read_parquet(tmp_path / "local" / "results.parquet")
    assert len(a) == N_SAME and sorted(a["worker"].unique()) == sorted(w[1] for w in workers)  # both worked
    assert (a["status"] == "ok").mean() > 0.9  # the numbers compared below are mostly real runs
    where = ["wall_s", "worker"]  # how long each case took and where it ran: the only differences
    pd.testing.assert_frame_equal(a.drop(columns=where), b.drop(columns=where))
    for name in ("percentiles.csv", "stats.json", "response.csv"):
        assert (tmp_path / "remote" / name).read_text() == (tmp_path / "local" / name).read_text(), name


def test_unreachable_scheduler_is_a_one_line_error(tmp_path):
    spec = tmp_path / "spec.yaml"
    spec.write_text(SPEC.replace(f"n_samples: {N_CASES}", "n_samples: 2"))
    port = _free_port()  # nothing listens there
    env = {**os.environ, "DASK_DISTRIBUTED__COMM__TIMEOUTS__CONNECT": "2s"}
    cmd = [sys.executable, "-m", "chuteline.sweep.cli", "sweep", str(spec), "--out", str(tmp_path / "o"),
           "--scheduler", f"tcp://127.0.0.1:{port}"]  # fmt: skip
    r = subprocess.run(cmd, capture_output=True, text=True, timeout=60, env=env)
    assert r.returncode == 2
    last = r.stderr.strip().splitlines()[-1]
    assert last.startswith("error: --scheduler tcp://127.0.0.1:") and "cannot connect" in last
