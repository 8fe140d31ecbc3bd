"""Sweep throughput and memory on Dask: serial loop, LocalCluster, and separate dask processes.

Run: ``python benchmarks/bench_sweep.py [--cases 1000 10000] [--workers 1 2]``. Prints a
Markdown table, the machine's CPU and the load average before and after.

Each line is one measurement in a fresh Python process (so its peak resident memory is its
own):

- ``serial``: the cases in one loop in that process (:func:`chuteline.sweep.runner.run_batch`),
  without Dask or files: the local throughput of one core.
- ``LocalCluster``: :func:`chuteline.sweep.runner.run_sweep` on a ``distributed.LocalCluster``
  of worker processes (one thread each), as ``chuteline sweep --workers N`` runs it.
- ``dask scheduler + workers``: a ``dask scheduler`` process and N ``dask worker`` processes
  (``--nthreads 1``) started with the ``dask`` command on 127.0.0.1, as a user starts them on
  several machines; ``run_sweep`` connects to the scheduler's address (``--scheduler``).

Every worker is warmed up first (imports, numba's disk cache: "start" s). "run" is the time
from the first submission to the last result (Dask scheduling, the runs, one JSON shard per
case); "total" is the whole ``run_sweep`` (also the cases, the connection, results.parquet,
statistics and figures). "per worker" is cases/s (run) over the worker count, and "vs serial"
that figure over the serial loop's cases/s. Under load the wall times stretch; the CPU times do
not (much): "worker CPU ms/case" is the workers' CPU time during ``run_sweep`` over the cases
(the serial loop's own for it), "vs serial (CPU)" the serial loop's CPU per case over it (1.00:
a worker does a case for the same CPU as the loop), and "client + scheduler" the CPU of the
process that runs the sweep (with a LocalCluster, its scheduler too) plus, for separate
processes, the scheduler process's. Peak RSS is ``getrusage(...).ru_maxrss``: of the
process that runs the sweep (the client), and the largest of its workers'. The results of the
separate-process sweep are compared with the LocalCluster's of the same size, row by row
(every column but ``wall_s`` and ``worker``): "same numbers" says whether they are equal.

The spec is examples/sweep_tolerances.yaml (paper-tapes6 under tolerances, reduced model) with
``n_samples`` set to each size.
"""

from __future__ import annotations

import argparse
import json
import logging
import os
import platform
import resource
import shutil
import signal
import socket
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from _machine import cpu_model, peak_rss_mib

os.environ.setdefault("NUMBA_NUM_THREADS", "1")

ROOT = Path(__file__).resolve().parents[1]
SPEC = ROOT / "examples" / "sweep_tolerances.yaml"


def _spec(folder: Path, n: int) -> Path:
    text = SPEC.read_text()
    text = "\n".join(f"n_samples: {n}" if ln.startswith("n_samples:") else ln for ln in text.splitlines())
    p = folder / f"spec-{n}.yaml"
    p.write_text(text + "\n")
    return p


def _warm(dask_worker=None) -> None:
    from chuteline.config import load_config
    from chuteline.models.reduced import simulate_reduced

    simulate_reduced(load_config("paper-tapes6"), record=False)


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _dask_command() -> str:
    exe = shutil.which("dask", path=str(Path(sys.executable).parent)) or shutil.which("dask")
    if exe is None:
        raise SystemExit("the dask command is not installed (pip install 'chuteline[sweep]')")
    return exe


class SeparateProcesses:
    """``dask scheduler`` and ``n`` ``dask worker`` processes on 127.0.0.1, ended by their ids."""

    def __init__(self, n: int, folder: Path) -> None:
        self.procs: list[subprocess.Popen] = []
        self.logs = []
        port = _free_port()
        self.address = f"tcp://127.0.0.1:{port}"
        dask = _dask_command()
        try:
            self._start([dask, "scheduler", "--host", "127.0.0.1", "--port", str(port), "--no-dashboard"],
                        folder / "scheduler.log")  # fmt: skip
            for i in range(n):
                self._start([dask, "worker", self.address, "--nthreads", "1", "--host", "127.0.0.1",
                             "--no-dashboard", "--name", f"w{i}", "--death-timeout", "60"],
                            folder / f"worker{i}.log")  # fmt: skip
        except BaseException:
            self.close()
            raise

    def _start(self, argv: list[str], log: Path) -> None:
        fh = open(log, "w")  # noqa: SIM115 - closed in close()
        self.logs.append(fh)
        self.procs.append(subprocess.Popen(argv, stdout=fh, stderr=subprocess.STDOUT))

    def close(self) -> None:
        for p in reversed(self.procs):
            if p.poll() is None:
                p.send_signal(signal.SIGTERM)
                try:
                    p.wait(timeout=20)
                except subprocess.TimeoutExpired:
                    p.kill()
                    p.wait(timeout=10)
        for fh in self.logs:
            fh.close()


def _worker_peak_rss_mib(dask_worker=None) -> float:
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024


def _worker_cpu_s(dask_worker=None) -> float:
    ru = resource.getrusage(resource.RUSAGE_SELF)
    return ru.ru_utime + ru.ru_stime


def _proc_cpu_s(pid: int) -> float:
    """CPU seconds (user + system) of a running process (Linux /proc/PID/stat)."""
    fields = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")


def one(mode: str, n_cases: int, n_workers: int, folder: Path) -> dict:
    """One measurement (in this process); returns its figures."""
    spec = _spec(folder, n_cases)
    if mode == "serial":
        from chuteline.sweep.runner import run_batch
        from chuteline.sweep.spec import base_mapping, build_cases, load_spec

        s = load_spec(spec)
        raw, _ = base_mapping(s.base, spec.parent, s.overrides)
        cases = build_cases(s, raw)
        _warm()
        t0, c0 = time.perf_counter(), time.process_time()
        rows = run_batch(raw, s.model, cases)
        dt, cpu = time.perf_counter() - t0, time.process_time() - c0
        ok = sum(r["status"] == "ok" for r in rows)
        return {"run_s": dt, "total_s": dt, "start_s": 0.0, "batch": n_cases, "ok": ok, "worker_cpu_s": cpu,
                "client_cpu_s": 0.0, "client_rss_mib": peak_rss_mib(), "worker_rss_mib": None}  # fmt: skip

    from distributed import Client, LocalCluster

    from chuteline.sweep.runner import run_sweep

    t0 = time.perf_counter()
    cluster = separate = None
    if mode == "local":
        cluster = LocalCluster(n_workers=n_workers, threads_per_worker=1, processes=True, dashboard_address=None,
                               silence_logs=logging.ERROR)  # fmt: skip
        address = cluster.scheduler_address
    else:
        separate = SeparateProcesses(n_workers, folder)
        address = separate.address
    try:
        client = Client(address, timeout="60s")
        client.wait_for_workers(n_workers, timeout=120)
        client.run(_warm)
        start = time.perf_counter() - t0
        out = folder / f"out-{mode}-{n_cases}-{n_workers}"
        shutil.rmtree(out, ignore_errors=True)
        w0, c0 = client.run(_worker_cpu_s), time.process_time()
        s0 = _proc_cpu_s(separate.procs[0].pid) if separate else 0.0
        o = run_sweep(spec, out, scheduler=address)
        client_cpu = time.process_time() - c0 + ((_proc_cpu_s(separate.procs[0].pid) - s0) if separate else 0.0)
        w1 = client.run(_worker_cpu_s)
        worker_cpu = sum(w1[k] - w0[k] for k in w1)
        assert o.complete and o.n_run == o.n_cases, o
        worker_rss = max(client.run(_worker_peak_rss_mib).values())
        client.close()
    finally:
        if cluster is not None:
            cluster.close()
        if separate is not None:
            separate.close()
    return {"run_s": o.run_s, "total_s": o.wall_s, "start_s": start, "batch": o.batch_size, "ok": o.n_ok,
            "worker_cpu_s": worker_cpu, "client_cpu_s": client_cpu, "client_rss_mib": peak_rss_mib(),
            "worker_rss_mib": worker_rss, "workers_ran": o.n_workers_ran,
            "out": str(out)}  # fmt: skip


def same_numbers(a: str, b: str) -> bool:
    import pandas as pd

    where = ["wall_s", "worker"]
    fa = pd.read_parquet(Path(a) / "results.parquet").drop(columns=where)
    fb = pd.read_parquet(Path(b) / "results.parquet").drop(columns=where)
    try:
        pd.testing.assert_frame_equal(fa, fb)
    except AssertionError:
        return False
    return True


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--cases", type=int, nargs="+", default=[1000], help="sweep sizes (cases)")
    ap.add_argument("--workers", type=int, nargs="+", default=[1, 2])
    ap.add_argument("--modes", nargs="+", default=["serial", "local", "separate"],
                    choices=["serial", "local", "separate"])  # fmt: skip
    ap.add_argument("--one", nargs=4, metavar=("MODE", "CASES", "WORKERS", "FOLDER"), help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.one:
        mode, n, w, folder = args.one
        print(json.dumps(one(mode, int(n), int(w), Path(folder))))
        return

    load0 = os.getloadavg()
    results = []
    with tempfile.TemporaryDirectory(prefix="bench-sweep-") as tmp:
        for n in args.cases:
            for mode in args.modes:
                for w in [1] if mode == "serial" else args.workers:
                    sub = Path(tmp) / f"{mode}-{n}-{w}"
                    sub.mkdir()
                    proc = subprocess.run([sys.executable, __file__, "--one", mode, str(n), str(w), str(sub)],
                                          capture_output=True, text=True)  # fmt: skip
                    if proc.returncode != 0:
                        raise SystemExit(f"{mode} {n} cases {w} workers failed:\n{proc.stderr[-3000:]}")
                    r = json.loads(proc.stdout.strip().splitlines()[-1])
                    r.update(mode=mode, cases=n, workers=w, load=os.getloadavg()[0])
                    results.append(r)
                    print(f"  {mode} {n} cases, {w} workers: {json.dumps(r)}", file=sys.stderr)
        for r in results:
            if r["mode"] == "separate":
                key = (r["cases"], r["workers"])
                ref = next((q for q in results if q["mode"] == "local" and (q["cases"], q["workers"]) == key), None)
                r["same"] = "yes" if ref and same_numbers(r["out"], ref["out"]) else ("no" if ref else "")
    load1 = os.getloadavg()

    names = {"serial": "serial loop, no Dask", "local": "LocalCluster", "separate": "dask scheduler + workers"}
    print(f"machine: {cpu_model()}, {os.cpu_count()} CPUs; python {platform.python_version()}")
    print(f"load average (1, 5, 15 min): before {load0[0]:.2f} {load0[1]:.2f} {load0[2]:.2f}, "
          f"after {load1[0]:.2f} {load1[1]:.2f} {load1[2]:.2f}")  # fmt: skip
    print("spec: examples/sweep_tolerances.yaml (reduced model)\n")
    print(
        "| how | cases | workers | batch | start s | run s | cases/s | per worker | vs serial | total s "
        "| worker CPU ms/case | vs serial (CPU) | client + scheduler CPU ms/case "
        "| peak RSS client MiB | peak RSS worker MiB | same numbers | load (1 min) after |"
    )
    print("|" + "---|" * 17)
    for r in results:
        serial = next((q for q in results if q["mode"] == "serial" and q["cases"] == r["cases"]), None)
        rate = r["cases"] / r["run_s"]
        per = rate / r["workers"]
        vs = f"{per / (serial['cases'] / serial['run_s']):.2f}" if serial else ""
        wrss = "" if r["worker_rss_mib"] is None else f"{r['worker_rss_mib']:.0f}"
        wcpu = r["worker_cpu_s"] / r["cases"] * 1e3
        vs_cpu = f"{(serial['worker_cpu_s'] / serial['cases'] * 1e3) / wcpu:.2f}" if serial else ""
        ccpu = r["client_cpu_s"] / r["cases"] * 1e3
        print(f"| {names[r['mode']]} | {r['cases']} | {r['workers']} | {r['batch']} | {r['start_s']:.1f} "
              f"| {r['run_s']:.2f} | {rate:.0f} | {per:.0f} | {vs} | {r['total_s']:.2f} | {wcpu:.2f} | {vs_cpu} "
              f"| {ccpu:.2f} | {r['client_rss_mib']:.0f} | {wrss} | {r.get('same', '')} "
              f"| {r['load']:.2f} |")  # fmt: skip


if __name__ == "__main__":
    main()
