"""Wall time of the lumped-mass line model on paper-tapes6 against the node count.

Usage: ``python benchmarks/bench_lumped.py [--repeat R] [--nodes 61 122 244 488]``

Each node count is run once to compile (numba, cached on disk) and warm up, then timed R
times; the table gives the best wall and CPU time of ``simulate_lumped`` (the kernel and
building the outputs) and of the kernel alone, over the preset's full t_end (3.5 s, the stop rule
``lumped.stop_after_ringdown`` switched off; benchmarks/bench_speed.py times it), on one
thread. The step follows the stability limit (dt ~ l_seg), so the cost grows as n^2.
The paper's ODE solution took 154.7 s (its Table 3).
"""

from __future__ import annotations

import argparse
import math
import os
import platform
import time

from chuteline.config import load_config
from chuteline.models import lumped as LM

PAPER_ODE_S = 154.7  # paper Table 3


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--nodes", type=int, nargs="+", default=[61, 122, 244, 488])
    ap.add_argument("--preset", default="paper-tapes6")
    args = ap.parse_args()
    rows = []
    for n in args.nodes:
        cfg = load_config(args.preset, [f"lumped.n_nodes={n}", "lumped.stop_after_ringdown=false"])
        LM.simulate_lumped(cfg)  # compile / warm up
        best_w = best_c = best_k = math.inf
        for _ in range(args.repeat):
            w0, c0 = time.perf_counter(), time.process_time()
            res = LM.simulate_lumped(cfg)
            best_w = min(best_w, time.perf_counter() - w0)
            best_c = min(best_c, time.process_time() - c0)
            best_k = min(best_k, LM.run_problem(LM.build_problem(cfg)).wall_s)
        ex = res.summary.extra
        rows.append(
            (
                n,
                cfg.lines.length_m / (n - 1),
                ex["dt_s"],
                round(cfg.solver.t_end_s / ex["dt_s"]),
                best_w,
                best_c,
                best_k,
            )
        )
    print(f"# {args.preset}, t_end = {cfg.solver.t_end_s} s, best of {args.repeat}; "
          f"{platform.processor() or platform.machine()}, {os.cpu_count()} CPUs, numba single thread")  # fmt: skip
    print(
        "| nodes | l_seg [m] | dt [s] | steps | wall [s] | CPU [s] | kernel [s] | vs paper 154.7 s | "
        "growth exponent (CPU) |"
    )
    print("|---|---|---|---|---|---|---|---|---|")
    for i, (n, lseg, dt, steps, w, c, k) in enumerate(rows):
        g = "-" if i == 0 else f"{math.log(c / rows[i - 1][5]) / math.log(n / rows[i - 1][0]):.2f}"
        print(
            f"| {n} | {lseg:.4f} | {dt:.3e} | {steps} | {w:.3f} | {c:.3f} | {k:.3f} | {PAPER_ODE_S / w:.0f} x | {g} |"
        )


if __name__ == "__main__":
    main()
