"""Convergence tables of docs/LUMPED_MODEL.md section 4 (node count, step, numerical damping).

Usage::

    python docs/scripts/lumped_convergence.py                  # presets, 61 ... 488 nodes (~1 min)
    python docs/scripts/lumped_convergence.py --max-nodes 1952 # adds 976 and 1952 (~3 min more)
    python docs/scripts/lumped_convergence.py --damping        # the numerical-damping tables

All runs at ``solver.t_end_s = 1.2`` (past line stretch and the snatch).

- Node table: extraction time, dv, snatch and peak inflation tension of paper-tapes6 (and
  paper-notape) at n = 61, 122, 244, ... (each about twice the last), default step; the
  differences between successive rows and the observed order p = log2(d_k / d_{k+1}).
- Step table: the presets at their own node counts with ``lumped.dt_safety`` halved and with
  the node count doubled (the convergence the unit test asserts, < 0.2 %).
- ``--damping``: what ``lumped.numerical_damping_ratio`` = 0.1 changes on both presets, and on
  a taut-line wave case (40 segments, the near end pulled suddenly at 5 m/s, the far end held):
  the RMS and largest difference of the tension between zeta_num = 0.1 and 0, and of each from
  the exact wave (plateau v sqrt(EA mu) behind a front moving at sqrt(EA / mu)), at three
  points, as % of the plateau.
"""

from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path

import numpy as np

from chuteline.config import Config, load_config
from chuteline.line_bundle import internal_damping_Ns
from chuteline.models import lumped as LM

sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "tests" / "unit"))
from lumped_lines import line_constants, pulled_line_field  # noqa: E402  (the tests' helpers)

D = Config().lumped.dt_safety
KEYS = ("extraction_time_s", "straightening_dv_m_s", "snatch_load_N", "peak_inflation_tension_N")


def run(preset: str, *over: str):
    return LM.simulate_lumped(load_config(preset, ["solver.t_end_s=1.2", *over])).summary


def values(s) -> list[float]:
    return [float(getattr(s, k)) for k in KEYS]


def node_table(preset: str, max_nodes: int) -> None:
    ns = [n for n in (61, 122, 244, 488, 976, 1952) if n <= max_nodes]
    rows = [values(run(preset, f"lumped.n_nodes={n}")) for n in ns]
    print(f"\n{preset}, default step ({D} of the limit)\n")
    print("| n | t_extract [s] | dv [m/s] | snatch [N] | peak inflation [N] | change of t / dv / snatch |")
    print("|---|---|---|---|---|---|")
    for i, (n, r) in enumerate(zip(ns, rows, strict=True)):
        ch = "-" if i == 0 else " / ".join(f"{100 * (r[q] / rows[i - 1][q] - 1):+.3f} %" for q in range(3))
        print(f"| {n} | {r[0]:.5f} | {r[1]:.4f} | {r[2]:.1f} | {r[3]:.1f} | {ch} |")
    if len(rows) >= 3:
        print("\nobserved order p = log2(|d_k| / |d_k+1|), d_k = change from n_k to n_k+1:\n")
        print("| n_k -> n_k+2 | t_extract | dv | snatch |\n|---|---|---|---|")
        for i in range(len(rows) - 2):
            ps = []
            for q in range(3):
                d1, d2 = rows[i + 1][q] - rows[i][q], rows[i + 2][q] - rows[i + 1][q]
                ps.append(f"{math.log2(abs(d1 / d2)):.2f}" if d2 != 0 and d1 != 0 else "-")
            print(f"| {ns[i]} -> {ns[i + 2]} | " + " | ".join(ps) + " |")


def step_table() -> None:
    print("\nThe presets at their node count: step halved and nodes doubled (change from the default)\n")
    print("| preset | n | t_extract [s] | dv [m/s] | snatch [N] | step halved: t / dv / snatch | 2 n: same |")
    print("|---|---|---|---|---|---|---|")
    for preset in ("paper-tapes6", "paper-notape"):
        n = LM.default_n_nodes(load_config(preset))
        b = values(run(preset))
        h = values(run(preset, f"lumped.dt_safety={D / 2}"))
        d = values(run(preset, f"lumped.n_nodes={2 * n}"))
        fh = " / ".join(f"{100 * (h[q] / b[q] - 1):+.3f} %" for q in range(3))
        fd = " / ".join(f"{100 * (d[q] / b[q] - 1):+.3f} %" for q in range(3))
        print(f"| {preset} | {n} | {b[0]:.5f} | {b[1]:.4f} | {b[2]:.1f} | {fh} | {fd} |")


def wave_traces(zeta_num: float, n: int = 41, v: float = 5.0):
    """Segment tensions / (v Z) at s = 0.25, 0.5, 0.75 of a taut line, far end held, near end
    pulled suddenly at v; with the exact wave (a step front at s L / c) and the times."""
    cfg = load_config("paper-tapes6")
    EA, mu, L, _, Z, tau = line_constants(cfg.lines)
    ba = internal_damping_Ns(cfg.lines) + zeta_num * (L / (n - 1)) * Z
    f = pulled_line_field(
        EA_N=EA, mu_kg_m=mu, length_m=L, n=n, v_m_s=v, BA_Ns=ba, t_end_s=1.9 * tau, field_dt_s=tau / 400
    )
    t = f["time"].values
    mid = f["segment_mid_s_norm"].values
    js = [int(np.argmin(np.abs(mid - s))) for s in (0.25, 0.5, 0.75)]
    T = f["segment_tension_N"].values[:, js] / (v * Z)
    exact = np.array([np.where(t >= mid[j] * tau, 1.0, 0.0) for j in js]).T
    # before the reflection from the held end returns; "away" leaves out 0.1 L / c around the front
    win = np.array([t < (2.0 - mid[j]) * tau for j in js]).T
    away = win & np.array([np.abs(t - mid[j] * tau) > 0.1 * tau for j in js]).T
    return t, T, exact, win, away


def _rms_max(d: np.ndarray, sel: np.ndarray) -> str:
    return " | ".join(
        f"{100 * np.sqrt(np.mean(d[sel[:, q], q] ** 2)):.2f} / {100 * np.max(np.abs(d[sel[:, q], q])):.1f}"
        for q in range(d.shape[1])
    )


def damping_tables() -> None:
    print("\nlumped.numerical_damping_ratio on the presets (default node counts and step)\n")
    print("| preset | zeta_num | t_extract [s] | dv [m/s] | snatch [N] | peak inflation [N] | last tape break [s] |")
    print("|---|---|---|---|---|---|---|")
    for preset in ("paper-tapes6", "paper-notape"):
        for z in (0.0, 0.1):
            s = run(preset, f"lumped.numerical_damping_ratio={z}")
            r = values(s)
            tps = f"{s.tapes[-1].t_break_s:.4f}" if s.tapes else "-"
            print(f"| {preset} | {z:g} | {r[0]:.5f} | {r[1]:.4f} | {r[2]:.1f} | {r[3]:.1f} | {tps} |")
    print("\nTaut-line wave (40 segments, near end pulled suddenly at 5 m/s, far end held, line's BA),")
    print("before the reflection returns: RMS / largest difference, % of the plateau v sqrt(EA mu)\n")
    print("| comparison | s = 0.25 | s = 0.5 | s = 0.75 |\n|---|---|---|---|")
    t, T0, exact, win, away = wave_traces(0.0)
    t1, T1r, exact1, win1, away1 = wave_traces(0.1)  # its step differs (the damping lowers the limit)
    T1 = np.array([np.interp(t, t1, T1r[:, q]) for q in range(3)]).T
    print("| zeta_num = 0.1 against 0 | " + _rms_max(T1 - T0, win) + " |")
    print("| zeta_num = 0 against the exact wave | " + _rms_max(T0 - exact, win) + " |")
    print("| zeta_num = 0.1 against the exact wave | " + _rms_max(T1r - exact1, win1) + " |")
    print("| zeta_num = 0 against the exact wave, > 0.1 L / c from the front | " + _rms_max(T0 - exact, away) + " |")
    far = "> 0.1 L / c from the front"
    print(f"| zeta_num = 0.1 against the exact wave, {far} | " + _rms_max(T1r - exact1, away1) + " |")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--max-nodes", type=int, default=488)
    ap.add_argument("--damping", action="store_true", help="only the numerical-damping tables")
    ap.add_argument("--preset", nargs="+", default=["paper-tapes6", "paper-notape"])
    args = ap.parse_args()
    if args.damping:
        damping_tables()
        return
    for preset in args.preset:
        node_table(preset, args.max_nodes)
    step_table()


if __name__ == "__main__":
    main()
