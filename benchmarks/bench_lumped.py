"""Wall time and peak memory of the lumped-mass line model on paper-tapes6 against the node count.

Usage: ``python benchmarks/bench_lumped.py [--repeat R] [--nodes 61 122 244 488 1952] [--stop-rule]``

Each node count runs in a fresh Python process, so that its peak resident memory
(``getrusage(RUSAGE_SELF).ru_maxrss``) is that node count's own: the process first runs a
short 61-node case (the same compiled kernel, loaded from numba's disk cache) and records its
memory then ("RSS before": the imports and the kernel), then times R runs. The table gives
the best wall and CPU time of ``simulate_lumped`` (the kernel and building the outputs) and of
the kernel alone, over the preset's full t_end (3.5 s, the stop rule
``lumped.stop_after_ringdown`` switched off; ``--stop-rule`` keeps it on, the default of a
run), on one thread. "ns / node-step" is the kernel's best CPU time divided by the steps it
took and the node count. The step follows the stability limit (dt ~ l_seg), so the cost grows
as n^2. The paper's ODE solution took 154.7 s (its Table 3).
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


def one(preset: str, n: int, repeat: int, stop_rule: bool) -> dict:
    """Time ``repeat`` runs of ``n`` nodes in this process; its memory before and at its peak."""
    LM.simulate_lumped(load_config(preset, ["lumped.n_nodes=61", "solver.t_end_s=0.3"]))  # load the kernel
    rss0 = peak_rss_mib()
    cfg = load_config(preset, [f"lumped.n_nodes={n}", f"lumped.stop_after_ringdown={str(stop_rule).lower()}"])
    best_w = best_c = best_k = best_kc = math.inf
    for _ in range(repeat):
        w0, c0 = time.perf_counter(), time.process_time()
        res = LM.simulate_lumped(cfg)
        best_w = min(best_w, time.perf_counter() - w0)
        best_c = min(best_c, time.process_time() - c0)
        prob = LM.build_problem(cfg)
        c0 = time.process_time()
        run = LM.run_problem(prob)
        best_kc = min(best_kc, time.process_time() - c0)
        best_k = min(best_k, run.wall_s)
    ex = res.summary.extra
    steps = run.steps_done
    return {
        "n": n,
        "l_seg": cfg.lines.length_m / (n - 1),
        "dt": ex["dt_s"],
        "steps": steps,
        "wall": best_w,
        "cpu": best_c,
        "kernel": best_k,
        "kernel_cpu": best_kc,
        "ns_node_step": 1e9 * best_kc / (steps * n),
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
    ap.add_argument("--stop-rule", action="store_true", help="keep the stop rule on (the default of a run)")
    ap.add_argument("--one", type=int, help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.one:
        print(json.dumps(one(args.preset, args.one, args.repeat, args.stop_rule)))
        return
    load0 = os.getloadavg()
    rows = []
    for n in args.nodes:
        cmd = [sys.executable, __file__, "--one", str(n), "--repeat", str(args.repeat), "--preset", args.preset]
        cmd += ["--stop-rule"] if args.stop_rule else []
        proc = subprocess.run(cmd, capture_output=True, text=True)
        if proc.returncode != 0:
            raise SystemExit(f"{n} nodes failed:\n{proc.stderr[-3000:]}")
        rows.append(json.loads(proc.stdout.strip().splitlines()[-1]))
    load1 = os.getloadavg()
    loads = f"before {load0[0]:.2f} {load0[1]:.2f} {load0[2]:.2f}, after {load1[0]:.2f} {load1[1]:.2f} {load1[2]:.2f}"
    rule = "stop rule on" if args.stop_rule else f"to t_end = {rows[0]['t_end']} s"
    print(f"# {args.preset}, {rule}, best of {args.repeat}; "
          f"{cpu_model()}, {os.cpu_count()} CPUs, numba single thread; load average (1, 5, 15 min) "
          f"{loads}")  # fmt: skip
    print(
        "| nodes | l_seg [m] | dt [s] | steps | wall [s] | CPU [s] | kernel [s] | kernel CPU [s] | ns / node-step | "
        "vs paper 154.7 s | growth exponent (CPU) | RSS before [MiB] | peak RSS [MiB] | load (1 min) after |"
    )
    print("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|")
    for i, r in enumerate(rows):
        prev = rows[i - 1] if i else None
        g = "-" if prev is None else f"{math.log(r['cpu'] / prev['cpu']) / math.log(r['n'] / prev['n']):.2f}"
        print(
            f"| {r['n']} | {r['l_seg']:.4f} | {r['dt']:.3e} | {r['steps']} | {r['wall']:.3f} | {r['cpu']:.3f} "
            f"| {r['kernel']:.3f} | {r['kernel_cpu']:.4f} | {r['ns_node_step']:.2f} "
            f"| {PAPER_ODE_S / r['wall']:.0f} x | {g} | {r['rss0']:.0f} | {r['rss']:.0f} "
            f"| {r['load']:.2f} |"
        )


if __name__ == "__main__":
    main()
