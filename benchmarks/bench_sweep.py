"""Sweep throughput on Dask: 1000 reduced cases, cases per second with 1 and 2 workers.

Run: ``python benchmarks/bench_sweep.py [--cases 1000] [--workers 1 2]``. Prints a table.

For each worker count a LocalCluster (processes, one thread each) is started and every worker
is warmed up first (imports and the numba cache: seconds per process, reported apart as
"start"); then :func:`chuteline.sweep.runner.run_sweep` runs the sweep through the cluster's
address into a fresh folder. "run" is the time from the first submission to the last result
(Dask scheduling, the runs, one JSON shard per case); "total" is the whole run_sweep: also the
cases, the connection, results.parquet, statistics and histograms. The serial line is the same
cases in one loop in this process, without Dask or files. The spec is
examples/sweep_tolerances.yaml (paper-tapes6 under tolerances; some cases stagnate).
"""

from __future__ import annotations

import argparse
import logging
import os
import platform
import shutil
import tempfile
import time
from pathlib import Path

os.environ.setdefault("NUMBA_NUM_THREADS", "1")

from rich.console import Console  # noqa: E402
from rich.table import Table  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
SPEC = ROOT / "examples" / "sweep_tolerances.yaml"


def _spec(folder: Path, n: int) -> Path:
    text = SPEC.read_text()
    text = "\n".join(f"n_samples: {n}" if ln.startswith("n_samples:") else ln for ln in text.splitlines())
    p = folder / "spec.yaml"
    p.write_text(text + "\n")
    return p


def _warm(dask_worker=None) -> None:
    from chuteline.config import load_config
    from chuteline.models.reduced import simulate_reduced

    simulate_reduced(load_config("paper-tapes6"), record=False)


def serial(spec: Path) -> float:
    from chuteline.sweep.runner import run_batch
    from chuteline.sweep.spec import base_mapping, build_cases, load_spec

    s = load_spec(spec)
    raw, _ = base_mapping(s.base, spec.parent, s.overrides)
    cases = build_cases(s, raw)
    _warm()
    t0 = time.perf_counter()
    run_batch(raw, s.model, cases)
    return time.perf_counter() - t0


def on_cluster(spec: Path, n_workers: int, batch_size: int | None, folder: Path) -> tuple[float, float, float, int]:
    from distributed import Client, LocalCluster

    from chuteline.sweep.runner import run_sweep

    t0 = time.perf_counter()
    cluster = LocalCluster(
        n_workers=n_workers, threads_per_worker=1, processes=True, dashboard_address=None, silence_logs=logging.ERROR
    )
    client = Client(cluster)
    client.run(_warm)
    start = time.perf_counter() - t0
    out = folder / f"out-{n_workers}-{batch_size}"
    shutil.rmtree(out, ignore_errors=True)
    try:
        o = run_sweep(spec, out, scheduler=cluster.scheduler_address, batch_size=batch_size)
    finally:
        client.close()
        cluster.close()
    assert o.complete and o.n_run == o.n_cases, o
    return start, o.run_s, o.wall_s, o.batch_size


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--cases", type=int, default=1000)
    ap.add_argument("--workers", type=int, nargs="+", default=[1, 2])
    args = ap.parse_args()
    table = Table(
        title=f"sweep of {args.cases} reduced cases ({platform.machine()}, {os.cpu_count()} CPUs), "
        "run: submit to last result (incl. shards); total: run_sweep (incl. Parquet, stats, figures)"
    )
    for col in ("how", "workers", "batch", "start s", "run s", "cases / s (run)", "total s", "cases / s (total)"):
        table.add_column(col, justify="left" if col == "how" else "right")
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp)
        spec = _spec(folder, args.cases)
        dt = serial(spec)
        rate = f"{args.cases / dt:.0f}"
        table.add_row("serial loop, no Dask", "1", "-", "-", f"{dt:.2f}", rate, f"{dt:.2f}", rate)
        for n in args.workers:
            for bs in (None, 1):
                start, run, wall, used = on_cluster(spec, n, bs, folder)
                how = "LocalCluster, auto batch" if bs is None else "LocalCluster, 1 case / task"
                table.add_row(
                    how, str(n), str(used), f"{start:.1f}", f"{run:.2f}", f"{args.cases / run:.0f}",
                    f"{wall:.2f}", f"{args.cases / wall:.0f}",
                )  # fmt: skip
    Console(width=130).print(table)


if __name__ == "__main__":
    main()
