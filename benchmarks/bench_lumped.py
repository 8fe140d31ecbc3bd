"""Wall time and peak memory of the lumped-mass line model on paper-tapes6 against the node count.

Usage: ``python benchmarks/bench_lumped.py [--repeat R] [--nodes 61 122 244 488 1952]``

Each node count runs in a fresh Python process, so that its peak resident memory
(``getrusage(RUSAGE_SELF).ru_maxrss``) is that node count's own: the process first runs a
short 61-node case (the same compiled kernel, loaded from numba's disk cache) and records its
memory then ("RSS before": the imports and the kernel), then times R runs. The table gives
the best wall and CPU time of ``simulate_lumped`` (the kernel and building the outputs) and of
the kernel alone, over the preset's full t_end (3.5 s, the stop rule
``lumped.stop_after_ringdown`` switched off; benchmarks/bench_speed.py times it), on one
thread. The step follows the stability limit (dt ~ l_seg), so the cost grows as n^2.
The paper's ODE solution took 154.7 s (its Table 3).
"""

from __future__ import annotations

import argparse
import json
import math
import os
import subprocess
import sys
import time

from _machine import cpu_model, peak_rss_mib

from chuteline.config import load_config
from chuteline.models import lumped as LM

PAPER_ODE_S = 154.7  # paper Table 3


def one(preset: str, n: int, repeat: int) -> dict:
    """Time ``repeat`` runs of ``n`` nodes in this process; its memory before and at its peak."""
    LM.simulate_lumped(load_config(preset, ["lumped.n_nodes=61", "solver.t_end_s=0.3"]))  # load the kernel
    rss0 = peak_rss_mib()
    cfg = load_config(preset, [f"lumped.n_nodes={n}", "lumped.stop_after_ringdown=false"])
    best_w = best_c = best_k = math.inf
    for _ in range(repeat):
        w0, c0 = time.perf_counter(), time.process_time()
        res = LM.simulate_lumped(cfg)
        best_w = min(best_w, time.perf_counter() - w0)
        best_c = min(best_c, time.process_time() - c0)
        best_k = min(best_k, LM.run_problem(LM.build_problem(cfg)).wall_s)
    ex = res.summary.extra
    return {
        "n": n,
        "l_seg": cfg.lines.length_m / (n - 1),
        "dt": ex["dt_s"],
        "steps": round(cfg.solver.t_end_s / ex["dt_s"]),
        "wall": best_w,
        "cpu": best_c,
        "kernel": best_k,
        "rss0": rss0,
        "rss": peak_rss_mib(),
        "t_end": cfg.solver.t_end_s,
        "load": os.getloadavg()[0],
    }


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--nodes", type=int, nargs="+", default=[61, 122, 244, 488])
    ap.add_argument("--preset", default="paper-tapes6")
    ap.add_argument("--one", type=int, help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.one:
        print(json.dumps(one(args.preset, args.one, args.repeat)))
        return
    load0 = os.getloadavg()
    rows = []
    for n in args.nodes:
        cmd = [sys.executable, __file__, "--one", str(n), "--repeat", str(args.repeat), "--preset", args.preset]
        proc = subprocess.run(cmd, capture_output=True, text=True)
        if proc.returncode != 0:
            raise SystemExit(f"{n} nodes failed:\n{proc.stderr[-3000:]}")
        rows.append(json.loads(proc.stdout.strip().splitlines()[-1]))
    load1 = os.getloadavg()
    loads = f"before {load0[0]:.2f} {load0[1]:.2f} {load0[2]:.2f}, after {load1[0]:.2f} {load1[1]:.2f} {load1[2]:.2f}"
    print(f"# {args.preset}, t_end = {rows[0]['t_end']} s, best of {args.repeat}; "
          f"{cpu_model()}, {os.cpu_count()} CPUs, numba single thread; load average (1, 5, 15 min) "
          f"{loads}")  # fmt: skip
    print(
        "| nodes | l_seg [m] | dt [s] | steps | wall [s] | CPU [s] | kernel [s] | vs paper 154.7 s | "
        "growth exponent (CPU) | RSS before [MiB] | peak RSS [MiB] | load (1 min) after |"
    )
    print("|---|---|---|---|---|---|---|---|---|---|---|---|")
    for i, r in enumerate(rows):
        prev = rows[i - 1] if i else None
        g = "-" if prev is None else f"{math.log(r['cpu'] / prev['cpu']) / math.log(r['n'] / prev['n']):.2f}"
        print(
            f"| {r['n']} | {r['l_seg']:.4f} | {r['dt']:.3e} | {r['steps']} | {r['wall']:.3f} | {r['cpu']:.3f} "
            f"| {r['kernel']:.3f} | {PAPER_ODE_S / r['wall']:.0f} x | {g} | {r['rss0']:.0f} | {r['rss']:.0f} "
            f"| {r['load']:.2f} |"
        )


if __name__ == "__main__":
    main()
