"""Tape-strength study (paper Table 6): 500, 1500, 2500, 3500 N, and the critical strength.

F_crit is the smallest break strength at which not every tape breaks, located by bisection to
10 N between a strength at which all tapes break and one at which one holds (the bracket is
widened from the table's strengths). It assumes the all-broken verdict flips once in the
bracket; every bisection point is kept in the findings so a second flip would show. The
paper's design advice, 50-80 % of F_crit, is reported as a band.
"""

from __future__ import annotations

import pandas as pd
from rich.console import Console

from chuteline.config import Config, derive, load_config
from chuteline.models import simulate
from chuteline.plots import studies as plots
from chuteline.studies._common import StudyResult, base_row, make_cases, run_cases

STRENGTHS_N = (500.0, 1500.0, 2500.0, 3500.0)
BISECTION_TOL_N = 10.0


def all_break(base: Config | dict, strength_N: float, model: str) -> bool:
    """True when every tape of ``base`` breaks at this (common) strength."""
    s = simulate(derive(base, {"tapes.break_strength_N": strength_N}), model, record=False).summary
    return s.tapes_broken == s.tapes_total


def critical_strength(base: Config | dict, model: str, lo: float, hi: float, tol: float = BISECTION_TOL_N):
    """Bisection for F_crit in (lo, hi], lo all-broken, hi not; returns (F_crit, evaluated points)."""
    points: list[tuple[float, bool]] = []
    while hi - lo > tol:
        mid = 0.5 * (lo + hi)
        ok = all_break(base, mid, model)
        points.append((mid, ok))
        if ok:
            lo = mid
        else:
            hi = mid
    return hi, points


def run(
    base: str = "paper-tapes6",
    model: str = "reduced",
    overrides: list[str] | None = None,
    strengths: tuple[float, ...] = STRENGTHS_N,
    console: Console | None = None,
    workers: int | None = 1,
) -> StudyResult:
    """Run the Table 6 strengths on ``base`` and locate F_crit."""
    variants = [
        (f"F{int(f)}", f"{f:.0f} N", {"tapes.break_strength_N": f, "name": f"tape-strength-{f:.0f}"}) for f in strengths
    ]
    cases = make_cases(base, overrides or [], variants)
    results = run_cases(cases, model, console, title=f"tape-strength ({model})", workers=workers)
    rows = []
    for f, c, r in zip(strengths, cases, results, strict=True):
        s = r.summary
        last = s.tapes[-1] if s.tapes else None
        rows.append(
            {
                "break_strength_N": f,
                **base_row(c, r),
                "substage_b_last_tape_ms": last.substage_b_ms if last else None,
                "tapes_left": s.tapes_total - s.tapes_broken,
            }
        )
    table = pd.DataFrame(rows)
    base_cfg = load_config(base, overrides or [])
    broke = [bool(t == n) for t, n in zip(table.tapes_broken, table.tapes_total, strict=True)]
    findings: dict = {"strengths_N": list(strengths)}
    lo = max((f for f, b in zip(strengths, broke, strict=True) if b), default=None)
    hi = min((f for f, b in zip(strengths, broke, strict=True) if not b and (lo is None or f > lo)), default=None)
    if lo is not None and hi is None:  # widen upward
        hi = lo * 2
        while all_break(base_cfg, hi, model) and hi < 1e6:
            lo, hi = hi, hi * 2
    if lo is None and hi is not None:
        lo = hi / 2
        while not all_break(base_cfg, lo, model) and lo > 1.0:
            hi, lo = lo, lo / 2
    if lo is not None and hi is not None:
        f_crit, points = critical_strength(base_cfg, model, lo, hi)
        findings.update(
            {
                "F_crit_N": f_crit,
                "F_crit_tol_N": BISECTION_TOL_N,
                "design_band_N": [0.5 * f_crit, 0.8 * f_crit],
                "bisection": [{"strength_N": p, "all_broken": b} for p, b in points],
            }
        )
    res = StudyResult("tape-strength", model, table, cases, results, findings)
    res.figures = [lambda d: plots.tape_strength_figure(res, d)]
    return res
