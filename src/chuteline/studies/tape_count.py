"""Tape-count study (paper Fig. 6): 0 to 10 evenly spaced tapes, positions k L / (N + 1).

dv and the snatch load against the tape count with a least-squares line (slope per tape and its
standard error, scipy.stats.linregress), and where the linear law holds: from the smallest
count k0 whose fit over N >= k0 has R^2 >= 0.99 (see :func:`linear_law`).
"""

from __future__ import annotations

import numpy as np
import pandas as pd
from rich.console import Console
from scipy.stats import linregress

from chuteline.config import load_config
from chuteline.plots import studies as plots
from chuteline.studies._common import StudyResult, base_row, make_cases, run_cases
from chuteline.tapes import evenly_spaced_positions_m

R2_LINEAR = 0.99


def _fit(n: np.ndarray, y: np.ndarray) -> dict[str, float]:
    lr = linregress(n, y)
    return {
        "slope": float(lr.slope),
        "slope_stderr": float(lr.stderr),
        "intercept": float(lr.intercept),
        "r2": float(lr.rvalue**2),
    }


def linear_law(n: np.ndarray, y: np.ndarray) -> dict[str, object]:
    """Least-squares line of y(n) over all points, and from which count on the law is linear.

    ``linear_from`` is the smallest k0 such that the fit over n >= k0 (at least 4 points) has
    R^2 >= 0.99; the fits over n <= k (``r2_up_to``) show where a law fitted from N = 0 bends.
    """
    ok = np.isfinite(y)
    n, y = n[ok], y[ok]
    if len(n) < 3:
        return {"fit": None, "linear_from": None, "r2_up_to": {}}
    fit = _fit(n, y)
    linear_from = None
    for k0 in range(0, len(n) - 3):
        if _fit(n[k0:], y[k0:])["r2"] >= R2_LINEAR:
            linear_from = int(n[k0])
            break
    r2_up_to = {int(n[k]): _fit(n[: k + 1], y[: k + 1])["r2"] for k in range(2, len(n))}
    tail = None
    if linear_from is not None:
        sel = n >= linear_from
        tail = _fit(n[sel], y[sel])
    return {"fit": fit, "linear_from": linear_from, "fit_linear_part": tail, "r2_up_to": r2_up_to}


def run(
    base: str = "paper-tapes6",
    model: str = "reduced",
    overrides: list[str] | None = None,
    counts: range = range(0, 11),
    console: Console | None = None,
    workers: int | None = 1,
) -> StudyResult:
    """Run the study on ``base`` (its break strength applies to every tape)."""
    cfg0 = load_config(base, overrides or [])
    L = cfg0.lines.length_m
    fb = cfg0.tapes.break_strength_N[0] if cfg0.tapes.count else 1500.0
    variants = []
    for n in counts:
        pos = [round(p, 6) for p in evenly_spaced_positions_m(n, L)]
        updates = {"tapes.positions_m": pos, "tapes.break_strength_N": fb, "name": f"tape-count-{n}"}
        variants.append((f"n{n:02d}", f"{n} tapes", updates))
    cases = make_cases(base, overrides or [], variants)
    results = run_cases(cases, model, console, title=f"tape-count ({model})", workers=workers)
    rows = []
    for n, c, r in zip(counts, cases, results, strict=True):
        row = {"n_tapes": n, **base_row(c, r)}
        rows.append(row)
    table = pd.DataFrame(rows)
    ns = table["n_tapes"].to_numpy(float)
    dv = table["straightening_dv_m_s"].to_numpy(float)
    sn = table["snatch_load_N"].to_numpy(float)
    findings = {
        "break_strength_N": fb,
        "dv_vs_count": linear_law(ns, dv),
        "snatch_vs_count": linear_law(ns, sn),
        "snatch_reduction_6_tapes_pct": _reduction(table, 6),
        "max_loading_rate_no_tapes_N_per_s": float(table.loc[table.n_tapes == 0, "max_loading_rate_N_per_s"].iloc[0])
        if (table.n_tapes == 0).any()
        else None,
        "max_loading_rate_with_tapes_N_per_s": float(table.loc[table.n_tapes > 0, "max_loading_rate_N_per_s"].max())
        if (table.n_tapes > 0).any()
        else None,
    }
    res = StudyResult("tape-count", model, table, cases, results, findings)
    res.figures = [lambda d: plots.tape_count_figure(res, d)]
    return res


def _reduction(table: pd.DataFrame, n: int) -> float | None:
    a = table.loc[table.n_tapes == 0, "snatch_load_N"]
    b = table.loc[table.n_tapes == n, "snatch_load_N"]
    if a.empty or b.empty or pd.isna(a.iloc[0]) or pd.isna(b.iloc[0]):
        return None
    return float(100 * (a.iloc[0] - b.iloc[0]) / a.iloc[0])
