"""Speed table: reduced runs/s, lumped s/run with and without the stop rule, simulate_many scaling.

Run: ``python benchmarks/bench_speed.py [--quick]``. Every figure has its baseline measured in
the same process: the reduced model's summary-only run against the run with time series, the
lumped run with the stop rule (``lumped.stop_after_ringdown``) against the run to
``solver.t_end_s``, and :func:`chuteline.simulate_many` on 2 workers against 1. Each case is
timed after a warm-up run (numba kernels compiled or loaded from the cache). The machine's CPU
and its load average (before and after) are printed with the table: figures taken while other
jobs load the machine are not valid benchmark figures and are marked "under load".
"""

from __future__ import annotations

import argparse
import os
import resource
import time

os.environ.setdefault("NUMBA_NUM_THREADS", "1")

from _machine import cpu_model  # noqa: E402
from rich.console import Console  # noqa: E402
from rich.table import Table  # noqa: E402

from chuteline import load_config, simulate_many  # noqa: E402
from chuteline.models import simulate  # noqa: E402


def children_cpu_s() -> float:
    ru = resource.getrusage(resource.RUSAGE_CHILDREN)
    return ru.ru_utime + ru.ru_stime


def timed(fn, min_time_s: float, min_n: int = 3) -> tuple[float, float, int]:
    """(wall s per call, CPU s per call of this process and its children, calls), after a warm-up."""
    fn()
    n = 0
    w0, c0, k0 = time.perf_counter(), time.process_time(), children_cpu_s()
    while time.perf_counter() - w0 < min_time_s or n < min_n:
        fn()
        n += 1
    wall = (time.perf_counter() - w0) / n
    cpu = (time.process_time() - c0 + children_cpu_s() - k0) / n
    return wall, cpu, n


def _reduced_rows(t_min: float) -> list[tuple[str, str, str, str, str]]:
    tapes6 = load_config("paper-tapes6")
    w_ts, c_ts, _ = timed(lambda: simulate(tapes6, "reduced", record=True), t_min)
    w_s, c_s, _ = timed(lambda: simulate(tapes6, "reduced", record=False), t_min)
    return [
        ("reduced, paper-tapes6, with time series", f"{1 / w_ts:.0f} runs/s", f"{1e3 * c_ts:.2f} ms", "baseline", ""),
        ("reduced, paper-tapes6, summary only", f"{1 / w_s:.0f} runs/s", f"{1e3 * c_s:.2f} ms", f"{w_ts / w_s:.2f} x", ""),
    ]


def _lumped_rows(reps: int) -> list[tuple[str, str, str, str, str]]:
    full = load_config("paper-tapes6", ["lumped.n_nodes=122", "lumped.stop_after_ringdown=false"])
    stop = load_config("paper-tapes6", ["lumped.n_nodes=122"])
    w_f, c_f, _ = timed(lambda: simulate(full, "lumped"), 0.0, reps)
    w_r, c_r, _ = timed(lambda: simulate(stop, "lumped"), 0.0, reps)
    t_stop = simulate(stop, "lumped").timeseries["time"].values[-1]
    return [
        ("lumped, paper-tapes6, 122 nodes, to t_end", f"{w_f:.3f} s/run", f"{c_f:.3f} s", "baseline",
         f"to {full.solver.t_end_s} s"),
        ("lumped, paper-tapes6, 122 nodes, stop rule", f"{w_r:.3f} s/run", f"{c_r:.3f} s", f"{w_f / w_r:.2f} x",
         f"to {t_stop:.3f} s"),
    ]  # fmt: skip


def _many_rows(model: str, cases: list, reps: int, per_run: str) -> list[tuple[str, str, str, str, str]]:
    """simulate_many on 1 and 2 workers (``per_run``: "rate" as runs/s, "time" as s/run)."""
    n = len(cases)
    start = ""
    if model == "reduced":  # pool start-up: a 2-worker batch of 2 runs (process start, imports, kernels)
        w0 = time.perf_counter()
        simulate_many(cases[:2], model, workers=2, progress=False)
        start = f"; pool start {time.perf_counter() - w0:.2f} s"
    per_w = {}
    for workers in (1, 2):
        per_w[workers] = timed(lambda w=workers: simulate_many(cases, model, workers=w, progress=False), 0.0, reps)[:2]
    rows = []
    for workers, (w, c) in per_w.items():
        rate = f"{n / w:.0f} runs/s" if per_run == "rate" else f"{w / n:.3f} s/run"
        cpu = f"{1e3 * c / n:.2f} ms" if per_run == "rate" else f"{c / n:.3f} s"
        vs = "baseline" if workers == 1 else f"{per_w[1][0] / w:.2f} x"
        note = f"{n} runs, {w:.2f} s" + (start if workers == 2 else "")
        rows.append((f"simulate_many {model}, {workers} worker{'s' * (workers > 1)}", rate, cpu, vs, note))
    return rows


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="shorter timings (a smoke run)")
    ap.add_argument("--batch", type=int, default=2000, help="reduced runs per simulate_many batch")
    ap.add_argument("--lumped-batch", type=int, default=8, help="lumped runs (122 nodes) per batch")
    ap.add_argument("--skip-lumped", action="store_true", help="the reduced model's rows only")
    args = ap.parse_args()
    t_min = 0.3 if args.quick else 2.0
    reps = 1 if args.quick else 3
    nb = 200 if args.quick else args.batch
    nl = 2 if args.quick else args.lumped_batch
    load0 = os.getloadavg()
    rows = _reduced_rows(t_min)
    if not args.skip_lumped:
        rows += _lumped_rows(reps)
    cases = [load_config("paper-tapes6", [f"pack.friction_N={300.0 + 400.0 * i / nb:.6f}"]) for i in range(nb)]
    rows += _many_rows("reduced", cases, reps, "rate")
    if not args.skip_lumped:
        lcases = [
            load_config("paper-tapes6", ["lumped.n_nodes=122", f"pack.friction_N={400.0 + 20.0 * i:.1f}"])
            for i in range(nl)
        ]
        rows += _many_rows("lumped", lcases, 1, "time")
    load1 = os.getloadavg()
    loaded = max(load0[0], load1[0]) > 0.5
    title = f"chuteline speed, {cpu_model()}, {os.cpu_count()} cores" + (" (under load)" if loaded else "")
    table = Table(title=title)
    for col in ("case", "wall rate", "CPU per run", "vs baseline (wall)", "note"):
        table.add_column(col)
    for r in rows:
        table.add_row(*r)
    con = Console()
    con.print(table)
    fmt = " ".join(["{:.2f}"] * 3)
    con.print(f"load average (1, 5, 15 min): before {fmt.format(*load0)}, after {fmt.format(*load1)}")
    con.print("CPU per run: this process's CPU time plus its worker processes', per run")


if __name__ == "__main__":
    main()
