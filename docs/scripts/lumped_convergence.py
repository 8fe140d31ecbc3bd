"""Convergence tables of docs/LUMPED_MODEL.md section 4 (numerical damping scan, nodes and step).

Usage: ``python docs/scripts/lumped_convergence.py [--skip-scan]`` (about 15 s).

Both tables at ``solver.t_end_s = 1.2`` (past line stretch and the snatch):

- the scan of ``lumped.numerical_damping_ratio`` (paper-tapes6 snatch at 122 nodes, and its
  change at 244 nodes, with the step halved and with a quarter of the default step);
- extraction time, dv, snatch, peak inflation tension and largest dT/dt for both presets at
  n = 61, 122, 244, 488 at the default ``lumped.dt_safety`` and at 122 nodes with half of it.
"""

from __future__ import annotations

import argparse

from chuteline.config import Config, load_config
from chuteline.models.lumped import simulate_lumped

D = Config().lumped.dt_safety  # the default fraction of the stability limit


def run(preset: str, n: int, safety: float, *extra: str):
    over = [f"lumped.n_nodes={n}", f"lumped.dt_safety={safety}", "solver.t_end_s=1.2", *extra]
    return simulate_lumped(load_config(preset, over)).summary


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--skip-scan", action="store_true")
    args = ap.parse_args()
    if not args.skip_scan:
        print(f"| zeta_num | snatch [N] | 122 -> 244 nodes | step halved | step / 4 |  (dt_safety {D})")
        print("|---|---|---|---|---|")
        for z in (0.0, 0.05, 0.1, 0.25):
            zz = f"lumped.numerical_damping_ratio={z}"
            f1 = run("paper-tapes6", 122, D, zz).snatch_load_N
            f2 = run("paper-tapes6", 244, D, zz).snatch_load_N
            f3 = run("paper-tapes6", 122, D / 2, zz).snatch_load_N
            f4 = run("paper-tapes6", 122, D / 4, zz).snatch_load_N
            lab = f"{z:g} (default)" if z == Config().lumped.numerical_damping_ratio else f"{z:g}"
            pct = [f"{100 * (f / f1 - 1):+.2f} %" for f in (f2, f3, f4)]
            print(f"| {lab} | {f1:.0f} | " + " | ".join(pct) + " |")
        print()
    print(
        "| preset | n | dt_safety | t_extract [s] | dv [m/s] | snatch [N] | peak inflation [N] | "
        "max dT/dt [MN/s] |\n|---|---|---|---|---|---|---|---|"
    )
    for preset in ("paper-notape", "paper-tapes6"):
        for n, safety in ((61, D), (122, D), (122, D / 2), (244, D), (488, D)):
            s = run(preset, n, safety)
            print(
                f"| {preset} | {n} | {safety:g} | {s.extraction_time_s:.4f} | {s.straightening_dv_m_s:.3f} | "
                f"{s.snatch_load_N:.0f} | {s.peak_inflation_tension_N:.0f} | {s.extra['max_dT_dt_N_per_s'] / 1e6:.2f} |"
            )


if __name__ == "__main__":
    main()
