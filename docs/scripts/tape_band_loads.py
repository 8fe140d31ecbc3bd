"""The line's load at the tapes, recorded at the lumped model's own step, against simple structures.

Usage: ``python docs/scripts/tape_band_loads.py [--n 200] [--seed 1] [--workers 1] [--nodes 61 122 244 488]``

Draws ``--n`` configurations with tapes from the shipped surrogate's data (its DataSpec:
paper-notape, 122 nodes, 0-6 tapes at 1000-2000 N, t_max 1.5 s), runs them through
:func:`chuteline.models.simulate_many` with the lumped model (summaries only), and reads each
broken tape's ``TapeEvent.peak_tension_above_N``: the largest tension of the line in the band
s_tape < s <= s_tape + 0.05 from the reach to 5 ms after the release, at the model's step. It
prints that peak over F_break by hold-time class (break - reach, lumped), and how well simple
structures predict the peak: mean and 95th percentile of |prediction - peak| / peak.

v_rel is the lumped line's pay-out speed as it reaches the tape (``TapeEvent.reach_speed_m_s``),
or the reduced model's relative speed of the two bodies at its own reach (what a surrogate
queried without a lumped run knows); Z = sqrt(EA mu) the bundle's impedance; F_pack the pack
friction at the tape. The fitted structures are least squares on the even-numbered tapes,
evaluated on the odd ones (and the other way round: every tape is predicted out of its fit).

With ``--nodes`` it runs the ``--n`` drawn configurations at each node count instead and prints
the band peak over F_break by the hold-time class at the data's own node count (122): how far
the record is converged in the line's resolution.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import time
from importlib.resources import files
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "benchmarks"))
from _machine import cpu_model  # noqa: E402

from chuteline.config import config_from_dict  # noqa: E402
from chuteline.line_bundle import BundleProperties  # noqa: E402
from chuteline.models import simulate_many  # noqa: E402
from chuteline.pack import friction_force_N  # noqa: E402
from chuteline.surrogate import dataset as ds  # noqa: E402
from chuteline.surrogate.features import reduced_state  # noqa: E402

#: hold-time classes (break - reach, ms), as in docs/dev/surrogate_0.1.0.md
CLASSES = ((0.0, 0.05, "under 0.05 ms (breaks on contact)"), (0.05, 1.0, "0.05-1 ms"), (1.0, 3.0, "1-3 ms"),
           (3.0, 30.0, "3-30 ms"), (30.0, np.inf, "over 30 ms"))  # fmt: skip


def shipped_spec() -> ds.DataSpec:
    meta = json.loads((files("chuteline.pretrained") / "cpu" / "model.json").read_text())
    return ds.DataSpec.from_dict(meta["data"])


def tape_rows(configs, results, t_max_s: float) -> list[dict]:
    """One row per reached tape: its loads, hold time and the structures' inputs."""
    rows = []
    for cfg, res in zip(configs, results, strict=True):
        b = BundleProperties.from_config(cfg)
        L = cfg.lines.length_m
        st = reduced_state(cfg, t_max_s)
        red = sorted(st.summary.tapes, key=lambda e: e.position_m)
        lum = sorted(res.summary.tapes, key=lambda e: e.position_m)
        for k, e in enumerate(lum):
            if e.t_reach_s is None:
                continue
            tr_red = red[k].t_reach_s
            v_red = None
            if tr_red is not None:
                i = min(int(round(tr_red / st.dt_s)), len(st.table) - 1)
                v_red = abs(float(st.table[i, 0] - st.table[i, 1]))
            rows.append(
                {
                    "broken": e.t_break_s is not None,
                    "hold_ms": None if e.t_break_s is None else 1e3 * (e.t_break_s - e.t_reach_s),
                    "F": e.break_strength_N,
                    "peak": e.peak_tension_above_N,
                    "t_peak_after_reach_ms": 1e3 * (e.peak_tension_above_time_s - e.t_reach_s),
                    "Zv": b.impedance_N_s_m * e.reach_speed_m_s,
                    "Zv_red": None if v_red is None else b.impedance_N_s_m * v_red,
                    "F_pack": friction_force_N(cfg.pack, e.position_m, L),
                    "position_m": e.position_m,
                }
            )
    return rows


def rel_err(pred: np.ndarray, y: np.ndarray) -> tuple[float, float]:
    e = np.abs(pred - y) / y
    return float(e.mean()), float(np.quantile(e, 0.95))


def cross_fit(X: np.ndarray, y: np.ndarray) -> np.ndarray:
    """Least squares y ~ X on the even rows predicting the odd, and the other way round."""
    out = np.empty_like(y)
    idx = np.arange(len(y))
    for a in (0, 1):
        fit, use = idx % 2 == a, idx % 2 != a
        coef, *_ = np.linalg.lstsq(X[fit], y[fit], rcond=None)
        out[use] = X[use] @ coef
    return out


def regime_design(F: np.ndarray, Zv: np.ndarray, Fp: np.ndarray, r1: float, r2: float) -> np.ndarray:
    """Three regimes of the load ratio r = (F_break - F_pack) / (Z v_rel): below r1 the line's
    contact load a (F_pack + Z v_rel); from r1 to r2 and above r2, a F_break + b Z v_rel each."""
    r = (F - Fp) / Zv
    lo, mid, hi = r < r1, (r >= r1) & (r < r2), r >= r2
    return np.column_stack([lo * (Fp + Zv), mid * F, mid * Zv, hi * F, hi * Zv])


def regime_fit(F: np.ndarray, Zv: np.ndarray, Fp: np.ndarray, y: np.ndarray) -> tuple[np.ndarray, list]:
    """:func:`regime_design` fitted on each half (its thresholds by a grid search there) and
    evaluated on the other; returns the predictions and each half's (r1, r2, coefficients)."""
    out = np.empty_like(y)
    idx = np.arange(len(y))
    fits = []
    for a in (0, 1):
        fit, use = idx % 2 == a, idx % 2 != a
        best = None
        for r1 in np.arange(0.5, 1.81, 0.05):
            for r2 in np.arange(r1 + 0.05, 3.01, 0.05):
                X = regime_design(F[fit], Zv[fit], Fp[fit], r1, r2)
                coef, *_ = np.linalg.lstsq(X, y[fit], rcond=None)
                err = float(np.mean(np.abs(X @ coef - y[fit]) / y[fit]))
                if best is None or err < best[0]:
                    best = (err, r1, r2, coef)
        _, r1, r2, coef = best
        out[use] = regime_design(F[use], Zv[use], Fp[use], r1, r2) @ coef
        fits.append((round(float(r1), 2), round(float(r2), 2), coef.round(3).tolist()))
    return out, fits


def structures(F: np.ndarray, Zv: np.ndarray, Fp: np.ndarray, y: np.ndarray) -> tuple[dict, list]:
    """The predictions of each structure, and the regime fit's parameters."""
    one = np.ones_like(F)
    contact = Fp + Zv
    regimes, fits = regime_fit(F, Zv, Fp, y)
    return {
        "F_break": F,
        "F_break + Z v_rel": F + Zv,
        "max(F_break, F_pack + Z v_rel)": np.maximum(F, contact),
        "fit a F_break + b Z v_rel + c": cross_fit(np.column_stack([F, Zv, one]), y),
        "fit a F_break + b (F_pack + Z v_rel) + c": cross_fit(np.column_stack([F, contact, one]), y),
        "three regimes of r = (F_break - F_pack) / (Z v_rel), fitted": regimes,
    }, fits


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=200, help="configurations drawn (with tapes)")
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--workers", type=int, default=1)
    ap.add_argument("--save", type=Path, help="also write the per-tape rows to this JSON file")
    ap.add_argument("--from-rows", type=Path, help="read the per-tape rows of --save instead of running")
    ap.add_argument("--nodes", type=int, nargs="+", help="node counts: the convergence table instead")
    args = ap.parse_args()
    spec = shipped_spec()
    if args.from_rows:
        return report(json.loads(args.from_rows.read_text()), spec, f"# rows of {args.from_rows}")
    configs, _ = ds.sample_configs(spec)
    with_tapes = [i for i, c in enumerate(configs) if c.tapes.count]
    pick = sorted(np.random.default_rng(args.seed).choice(with_tapes, size=min(args.n, len(with_tapes)), replace=False))
    sel = [configs[i] for i in pick]
    if args.nodes:
        return convergence(sel, args.nodes, spec, args.workers)
    load0 = os.getloadavg()
    t0 = time.perf_counter()
    results = simulate_many(sel, "lumped", workers=args.workers, record=False, progress=False)
    wall = time.perf_counter() - t0
    rows = tape_rows(sel, results, spec.t_max_s)
    if args.save:
        args.save.write_text(json.dumps(rows, indent=0) + "\n")
    load1 = os.getloadavg()
    head = (f"# {len(sel)} configurations (seed {args.seed}) of the shipped surrogate's data, lumped model, "
            f"{wall:.0f} s on {args.workers} worker(s); {cpu_model()}, {os.cpu_count()} CPUs, load average "
            f"{load0[0]:.2f} before, {load1[0]:.2f} after")  # fmt: skip
    report(rows, spec, head)


def convergence(sel: list, nodes: list[int], spec: ds.DataSpec, workers: int) -> None:
    """The band peak over F_break of the same tapes at each node count, by the hold-time class
    at the data's node count."""
    ratio, hold = {}, {}
    load0 = os.getloadavg()
    walls = []
    for n in nodes:
        cfgs = [config_from_dict({**c.to_dict(), "lumped": {**c.to_dict()["lumped"], "n_nodes": n}}) for c in sel]
        t0 = time.perf_counter()
        results = simulate_many(cfgs, "lumped", workers=workers, record=False, progress=False)
        walls.append(f"{n}: {time.perf_counter() - t0:.0f} s")
        tapes = [e for r in results for e in sorted(r.summary.tapes, key=lambda e: e.position_m)]
        ratio[n] = np.array([e.peak_tension_above_N / e.break_strength_N for e in tapes])
        hold[n] = np.array([1e3 * (e.t_break_s - e.t_reach_s) if e.t_break_s is not None else np.inf for e in tapes])
    load1 = os.getloadavg()
    ref = spec.n_nodes if spec.n_nodes in nodes else nodes[0]
    print(f"# {len(sel)} configurations of the shipped surrogate's data at {nodes} nodes ({', '.join(walls)} on "
          f"{workers} worker(s)); {cpu_model()}, {os.cpu_count()} CPUs, load average {load0[0]:.2f} before, "
          f"{load1[0]:.2f} after\n")  # fmt: skip
    print(f"| hold time at {ref} nodes | tapes | " + " | ".join(f"{n} nodes" for n in nodes) + " |")
    print("|---|---|" + "---|" * len(nodes))
    edges = [c[1] for c in CLASSES[:-1]]
    for lo, hi, name in CLASSES:
        m = (hold[ref] >= lo) & (hold[ref] < hi)
        if m.any():
            cells = [f"{ratio[n][m].mean():.3f} +- {ratio[n][m].std():.3f}" for n in nodes]
            print(f"| {name} | {int(m.sum())} | " + " | ".join(cells) + " |")
    moved = [int(np.sum(np.digitize(hold[n], edges) != np.digitize(hold[ref], edges))) for n in nodes]
    print(f"| tapes in another hold class than at {ref} nodes | | " + " | ".join(map(str, moved)) + " |")


def report(rows: list[dict], spec: ds.DataSpec, head: str) -> None:
    """Print the tables of the module docstring for the per-tape rows."""
    print(head)
    brk = [r for r in rows if r["broken"]]
    held = [r for r in rows if not r["broken"]]
    y = np.array([r["peak"] for r in brk])
    F = np.array([r["F"] for r in brk])
    Zv = np.array([r["Zv"] for r in brk])
    Fp = np.array([r["F_pack"] for r in brk])
    hold = np.array([r["hold_ms"] for r in brk])
    has_red = np.array([r["Zv_red"] is not None for r in brk])
    Zr = np.array([r["Zv_red"] if r["Zv_red"] is not None else np.nan for r in brk])
    contact = Fp + Zv
    preds, fits = structures(F, Zv, Fp, y)
    print(f"\n{len(rows)} tapes reached, {len(brk)} broken, {len(held)} held to the end of the run "
          f"(t_max {spec.t_max_s} s)\n")  # fmt: skip
    print("| hold time (break - reach) | tapes | band peak / F_break, mean +- sd | min | max | "
          "(F_pack + Z v_rel) / F_break, mean | peak after reach [ms], median |")  # fmt: skip
    print("|---|---|---|---|---|---|---|")
    t_after = np.array([r["t_peak_after_reach_ms"] for r in brk])
    for lo, hi, name in CLASSES:
        m = (hold >= lo) & (hold < hi)
        if not m.any():
            continue
        q = y[m] / F[m]
        print(f"| {name} | {int(m.sum())} | {q.mean():.3f} +- {q.std():.3f} | {q.min():.3f} | {q.max():.3f} "
              f"| {(contact[m] / F[m]).mean():.3f} | {np.median(t_after[m]):.2f} |")  # fmt: skip
    q = y / F
    print(f"| all broken | {len(y)} | {q.mean():.3f} +- {q.std():.3f} | {q.min():.3f} | {q.max():.3f} "
          f"| {(contact / F).mean():.3f} | {np.median(t_after):.2f} |")  # fmt: skip
    if held:
        qh = np.array([r["peak"] / r["F"] for r in held])
        stat = f"{qh.mean():.3f} +- {qh.std():.3f} | {qh.min():.3f} | {qh.max():.3f}"
        print(f"| held (not broken) | {len(held)} | {stat} | | |")
    print("\n| structure (v_rel: the lumped reach speed) | mean rel. error | p95 | "
          + " | ".join(f"mean, {name}" for _, _, name in CLASSES[:4]) + " |")  # fmt: skip
    print("|---|---|---|" + "---|" * 4)
    for name, pred in preds.items():
        mean, p95 = rel_err(pred, y)
        per = []
        for lo, hi, _ in CLASSES[:4]:
            m = (hold >= lo) & (hold < hi)
            per.append(f"{rel_err(pred[m], y[m])[0] * 100:.1f} %" if m.any() else "-")
        print(f"| {name} | {mean * 100:.1f} % | {p95 * 100:.1f} % | " + " | ".join(per) + " |")
    print(f"\nThe regime fit on each half (r1, r2, [a_low, a_mid, b_mid, a_high, b_high]): {fits}")
    m = has_red
    if m.any():
        print(f"\nWith the reduced model's v_rel at its own reach ({int(m.sum())} tapes the reduced model reaches):\n")
        print("| structure (v_rel: the reduced model's) | mean rel. error | p95 |")
        print("|---|---|---|")
        preds_r, fits_r = structures(F[m], Zr[m], Fp[m], y[m])
        for name, pred in preds_r.items():
            mean, p95 = rel_err(pred, y[m])
            print(f"| {name} | {mean * 100:.1f} % | {p95 * 100:.1f} % |")
        print(f"\nThe regime fit on each half: {fits_r}")


if __name__ == "__main__":
    main()
