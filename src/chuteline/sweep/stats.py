"""What a recovery engineer reports from a sweep: percentiles, stagnation probability, responses, sensitivity.

Percentiles are over the cases that ran (status ``ok``) and have the quantity: extraction time,
dv and the snatch load exist only for a full extraction, so they are taken over the
non-stagnated cases, and the stagnation probability is reported beside them. In grid mode the
"percentiles" are over the grid points, not a probability distribution; the table says so.

Beyond the overall numbers: the response of the snatch load (P50, P95) and of P(stagnation)
(with its interval) to each swept parameter (:func:`response_table`), and the sensitivity of
the snatch load to each Monte Carlo input (:func:`sensitivity_table`, the tornado chart's
numbers). The figures are drawn by :mod:`chuteline.plots.sweep`; nothing here draws.
"""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd
from scipy import stats as sps

#: quantity -> (label, unit): the rows of the percentile table.
QUANTITIES: dict[str, tuple[str, str]] = {
    "snatch_load_N": ("snatch load", "N"),
    "extraction_time_s": ("extraction time", "s"),
    "straightening_dv_m_s": ("dv at line stretch", "m/s"),
    "peak_inflation_tension_N": ("peak inflation tension", "N"),
    "max_tension_N": ("largest tension", "N"),
    "max_line_strain": ("largest line strain", "1"),
}
PERCENTILES = (1, 5, 50, 95, 99)
HISTOGRAMS = ("snatch_load_N", "extraction_time_s")


def wilson_interval(k: int, n: int, z: float = 1.959964) -> tuple[float, float]:
    """Wilson score interval of a binomial proportion k / n (95 % by default)."""
    if n == 0:
        return (math.nan, math.nan)
    p = k / n
    den = 1 + z * z / n
    mid = (p + z * z / (2 * n)) / den
    half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / den
    lo = 0.0 if k == 0 else max(0.0, mid - half)  # exact ends: no rounding residue at k = 0 or n
    hi = 1.0 if k == n else min(1.0, mid + half)
    return (lo, hi)


def clopper_pearson_interval(k: int, n: int, confidence: float = 0.95) -> tuple[float, float]:
    """Clopper-Pearson ("exact") interval of a binomial proportion k / n.

    The bounds are Beta quantiles: ``low = B(a/2; k, n - k + 1)``, ``high = B(1 - a/2; k + 1, n - k)``
    with ``a = 1 - confidence`` (low = 0 at k = 0, high = 1 at k = n). Its coverage is at least
    ``confidence`` for every true proportion (Clopper and Pearson 1934), at the price of width.
    """
    if n == 0:
        return (math.nan, math.nan)
    a = 1.0 - confidence
    lo = 0.0 if k == 0 else float(sps.beta.ppf(a / 2, k, n - k + 1))
    hi = 1.0 if k == n else float(sps.beta.ppf(1 - a / 2, k + 1, n - k))
    return (lo, hi)


#: interval method name -> function (k, n, confidence) -> (low, high)
INTERVALS = {
    "wilson": lambda k, n, c: wilson_interval(k, n, z=float(sps.norm.ppf(0.5 + c / 2))),
    "clopper-pearson": clopper_pearson_interval,
}


def proportion_interval(k: int, n: int, confidence: float = 0.95, method: str = "wilson") -> tuple[float, float]:
    """Interval of a binomial proportion k / n: ``method`` 'wilson' (score) or 'clopper-pearson' (exact)."""
    if method not in INTERVALS:
        raise ValueError(f"method: {method!r}; choose one of {', '.join(INTERVALS)}")
    if not 0.0 < confidence < 1.0:
        raise ValueError(f"confidence: {confidence}; must be in (0, 1)")
    return INTERVALS[method](k, n, confidence)


def percentile_table(frame: pd.DataFrame) -> pd.DataFrame:
    """P1, P5, P50, P95, P99, mean and std (ddof 1) of :data:`QUANTITIES` over the ok cases.

    Returns
    -------
    DataFrame
        Index: quantity key; columns: label, unit, n, P1 ... P99, mean, std.
    """
    ok = frame[frame["status"] == "ok"] if "status" in frame else frame
    rows = []
    for key, (label, unit) in QUANTITIES.items():
        if key not in ok:
            continue
        x = pd.to_numeric(ok[key], errors="coerce").to_numpy(dtype=float)
        x = x[np.isfinite(x)]
        row: dict[str, Any] = {"quantity": key, "label": label, "unit": unit, "n": int(x.size)}
        for p in PERCENTILES:
            row[f"P{p}"] = float(np.percentile(x, p)) if x.size else math.nan
        row["mean"] = float(x.mean()) if x.size else math.nan
        row["std"] = float(x.std(ddof=1)) if x.size > 1 else math.nan
        rows.append(row)
    return pd.DataFrame(rows).set_index("quantity") if rows else pd.DataFrame()


def stagnation(frame: pd.DataFrame) -> dict[str, Any]:
    """Counts and the stagnation probability (with its 95 % Wilson interval) over the ok cases."""
    ok = frame[frame["status"] == "ok"]
    n = len(ok)
    k = int(ok["stagnated"].fillna(False).astype(bool).sum()) if "stagnated" in ok and n else 0
    lo, hi = wilson_interval(k, n)
    return {
        "n_ok": n,
        "n_stagnated": k,
        "probability": k / n if n else None,
        "ci95": [lo, hi] if n else None,
    }


def grid_point_table(frame: pd.DataFrame, grid_columns: list[str]) -> pd.DataFrame:
    """Per grid point of a grid-with-Monte-Carlo sweep: stagnation probability and key percentiles.

    Parameters
    ----------
    frame
        The results table.
    grid_columns
        The grid parameters (the columns that define a grid point).

    Returns
    -------
    DataFrame
        One row per grid point (in case order): the grid values, n, n_ok, n_stagnated,
        p_stagnation with its 95 % Wilson interval, and P50 / P95 / P99 of the snatch load and
        P50 / P95 of the extraction time over the extracted cases.
    """
    rows = []
    for idx in _groups(frame, grid_columns).values():
        g = frame.iloc[idx]
        row: dict[str, Any] = {c: g[c].iloc[0] for c in grid_columns}
        row.update(_group_row(g, (("snatch_load_N", (50, 95, 99)), ("extraction_time_s", (50, 95)))))
        rows.append(row)
    return pd.DataFrame(rows)


def _key(v: Any) -> str:
    return json.dumps(v.tolist() if hasattr(v, "tolist") else v, default=str)


def _groups(frame: pd.DataFrame, columns: list[str]) -> dict[str, list[int]]:
    """Row positions of each distinct combination of ``columns`` (first-seen order)."""
    groups: dict[str, list[int]] = {}
    for i, vals in enumerate(frame[columns].itertuples(index=False, name=None)):
        groups.setdefault(json.dumps([_key(v) for v in vals]), []).append(i)
    return groups


def _finite(frame: pd.DataFrame, key: str) -> np.ndarray:
    x = pd.to_numeric(frame.get(key, pd.Series(dtype=float)), errors="coerce").to_numpy(dtype=float)
    return x[np.isfinite(x)]


def _group_row(
    g: pd.DataFrame, percentiles: tuple[tuple[str, tuple[int, ...]], ...], method: str = "wilson"
) -> dict[str, Any]:
    """Counts, P(stagnation) with its 95 % interval and percentiles over the extracted cases of a group."""
    ok = g[g["status"] == "ok"]
    k = int(ok["stagnated"].fillna(False).astype(bool).sum()) if "stagnated" in ok else 0
    lo, hi = proportion_interval(k, len(ok), 0.95, method)
    row: dict[str, Any] = {"n": len(g), "n_ok": len(ok), "n_stagnated": k}
    row.update(p_stagnation=k / len(ok) if len(ok) else math.nan, p_stagnation_ci95_low=lo, p_stagnation_ci95_high=hi)
    for key, ps in percentiles:
        x = _finite(ok, key)
        for p in ps:
            row[f"{key}_P{p}"] = float(np.percentile(x, p)) if x.size else math.nan
    return row


def is_scalar_column(frame: pd.DataFrame, column: str) -> bool:
    """Whether a results column holds numbers (not lists such as tape positions)."""
    return (
        column in frame
        and pd.api.types.is_numeric_dtype(frame[column])
        and not pd.api.types.is_bool_dtype(frame[column])
    )


def response_table(
    frame: pd.DataFrame,
    parameter: str,
    discrete: bool,
    by: list[str] | None = None,
    n_bins: int | None = None,
    method: str = "wilson",
) -> pd.DataFrame:
    """The snatch load (P50, P95) and P(stagnation) against one swept parameter.

    Parameters
    ----------
    frame
        The results table (one row per case).
    parameter
        The swept parameter's column.
    discrete
        True for a parameter given by ``values`` (one group per value); False for a drawn one,
        whose cases are split into ``n_bins`` bins of equal count (quantile bins).
    by
        Other parameters to keep apart (one curve per combination of their values); the cases
        of every other parameter are pooled (a marginal response).
    n_bins
        Bins of a drawn parameter; default ``clip(n_ok / 40, 3, 10)``.
    method
        Interval of P(stagnation): 'wilson' or 'clopper-pearson' (95 %).

    Returns
    -------
    DataFrame
        One row per (curve, value or bin): ``curve`` (the ``by`` values as text, '' when none),
        ``x`` (the value, or the median of the parameter in the bin; NaN for a list value),
        ``x_label``, ``x_low`` / ``x_high`` (the bin's edges; the value itself when discrete),
        n, n_ok, n_stagnated, p_stagnation with ``p_stagnation_ci95_low`` / ``_high`` over the
        ok cases, and ``snatch_load_N_P50`` / ``_P95`` over the extracted cases.
    """
    by = list(by or [])
    numeric = is_scalar_column(frame, parameter)
    if not discrete and not numeric:
        raise ValueError(f"{parameter}: a drawn parameter must be numeric")
    work = frame.reset_index(drop=True)
    if discrete:
        bin_of = pd.Series([_key(v) for v in work[parameter]])
        order = list(dict.fromkeys(bin_of))
    else:
        x = pd.to_numeric(work[parameter], errors="coerce").to_numpy(dtype=float)
        n_ok = int((work["status"] == "ok").sum())
        nb = n_bins or int(np.clip(n_ok // 40, 3, 10))
        finite = x[np.isfinite(x)]
        if finite.size == 0:
            return pd.DataFrame()
        edges = np.unique(np.quantile(finite, np.linspace(0.0, 1.0, nb + 1)))
        if edges.size == 1:  # the parameter did not vary: one bin
            edges = np.repeat(edges, 2)
        idx = np.clip(np.searchsorted(edges, x, side="right") - 1, 0, max(0, len(edges) - 2))
        bin_of = pd.Series([str(i) for i in idx])
        order = [str(i) for i in range(max(1, len(edges) - 1))]
    curves = _groups(work, by) if by else {"": list(range(len(work)))}
    rows = []
    for cidx in curves.values():
        sub = work.iloc[cidx]
        sub_bins = bin_of.iloc[cidx]
        label = "" if not by else ", ".join(f"{c} = {sub[c].iloc[0]}" for c in by)
        for b in order:
            g = sub[(sub_bins == b).to_numpy()]
            if g.empty:
                continue
            vals = pd.to_numeric(g[parameter], errors="coerce").to_numpy(dtype=float) if numeric else None
            if discrete:
                v = g[parameter].iloc[0]
                xv = float(v) if numeric else math.nan
                row = {"curve": label, "x": xv, "x_label": str(v), "x_low": xv, "x_high": xv}
            else:
                row = {"curve": label, "x": float(np.median(vals)), "x_label": f"bin {int(b) + 1}",
                       "x_low": float(edges[int(b)]), "x_high": float(edges[int(b) + 1])}  # fmt: skip
            row.update(_group_row(g, (("snatch_load_N", (50, 95)),), method))
            rows.append(row)
    return pd.DataFrame(rows)


def fisher_interval(rho: float, n: int, confidence: float = 0.95) -> tuple[float, float]:
    """Interval of a Spearman rank correlation from Fisher's z with variance 1.06 / (n - 3).

    (Fieller, Hartley and Pearson 1957); NaN for n <= 3 or an undefined rho.
    """
    if n <= 3 or not math.isfinite(rho):
        return (math.nan, math.nan)
    z = math.atanh(min(max(rho, -0.999999), 0.999999))
    h = float(sps.norm.ppf(0.5 + confidence / 2)) * math.sqrt(1.06 / (n - 3))
    return (math.tanh(z - h), math.tanh(z + h))


def sensitivity_table(
    frame: pd.DataFrame,
    inputs: list[str],
    output: str = "snatch_load_N",
    strata: list[str] | None = None,
    tail: float = 0.2,
) -> pd.DataFrame:
    """Sensitivity of ``output`` to each Monte Carlo input, over the extracted cases.

    For each numeric input with at least 3 extracted cases: Spearman's rank correlation rho with its 95 % interval
    (:func:`fisher_interval`), and the one-input swing: the median of ``output`` over the cases
    whose input lies in its lowest ``tail`` fraction (``P50_low``) and in its highest
    (``P50_high``), beside the median over all (``P50_all``). With ``strata`` (the grid columns
    of a grid with Monte Carlo draws at each point), ``output`` is first taken relative to the
    median of its grid point, so the grid's own effect does not mask the inputs'; the P50
    columns are then differences from the grid-point medians.

    Returns
    -------
    DataFrame
        One row per input, sorted by ``|P50_high - P50_low|`` (largest first): input, n, rho,
        rho_ci95_low, rho_ci95_high, P50_low, P50_high, P50_all, swing (P50_high - P50_low).
    """
    ok = frame[(frame["status"] == "ok")] if "status" in frame else frame
    if "stagnated" in ok:
        ok = ok[~ok["stagnated"].fillna(False).astype(bool)]
    y = pd.to_numeric(ok.get(output, pd.Series(dtype=float)), errors="coerce").to_numpy(dtype=float)
    if strata:
        y = y.copy()
        for idx in _groups(ok, strata).values():
            m = np.isfinite(y[idx])
            if m.any():
                y[idx] = y[idx] - np.median(y[idx][m])
    rows = []
    for name in inputs:
        if not is_scalar_column(ok, name):
            continue
        x = pd.to_numeric(ok[name], errors="coerce").to_numpy(dtype=float)
        keep = np.isfinite(x) & np.isfinite(y)
        xs, ys = x[keep], y[keep]
        n = int(keep.sum())
        if n < 3:
            continue
        rho = float(sps.spearmanr(xs, ys).statistic) if n > 2 and np.ptp(xs) > 0 and np.ptp(ys) > 0 else math.nan
        lo_c, hi_c = fisher_interval(rho, n)
        q_lo, q_hi = np.quantile(xs, [tail, 1.0 - tail])
        p50_lo, p50_hi = float(np.median(ys[xs <= q_lo])), float(np.median(ys[xs >= q_hi]))
        rows.append({
            "input": name, "n": n, "rho": rho, "rho_ci95_low": lo_c, "rho_ci95_high": hi_c,
            "P50_low": p50_lo, "P50_high": p50_hi, "P50_all": float(np.median(ys)),
            "swing": p50_hi - p50_lo,
        })  # fmt: skip
    out = pd.DataFrame(rows)
    if not out.empty:
        out = out.reindex(out["swing"].abs().sort_values(ascending=False, na_position="last").index)
    return out.reset_index(drop=True)


def response_curves_by(frame: pd.DataFrame, parameter: str, kinds: dict[str, str], mode: str) -> list[str]:
    """Parameters kept apart in the response to ``parameter``: in a grid, the other ``values``
    parameters when their combinations give at most 6 curves; otherwise none (pooled). In random
    mode every input is drawn, and the response to one is over the others' draws (marginal)."""
    if mode != "grid":
        return []
    by = [p for p, k in kinds.items() if p != parameter and k == "values"]
    return by if by and len(_groups(frame, by)) <= 6 else []


def write_stats(
    frame: pd.DataFrame,
    folder: Path,
    mode: str = "random",
    grid_columns: list[str] | None = None,
    parameters: dict[str, str] | None = None,
) -> dict[str, Any]:
    """Write percentiles.csv, stats.json and, for a grid with Monte Carlo draws at each point
    (``grid_columns`` given), by_grid_point.csv into ``folder``; return the stats.

    With ``parameters`` (swept path -> 'values' or 'distribution'), also response.csv (the
    :func:`response_table` of every parameter, column ``parameter``) and, when there are Monte
    Carlo inputs (drawn parameters, and in random mode every numeric parameter), sensitivity.csv
    (:func:`sensitivity_table` of the snatch load). stats.json holds the same tables.
    """
    table = percentile_table(frame)
    if not table.empty:
        table.to_csv(folder / "percentiles.csv")
    counts = frame["status"].value_counts().to_dict() if "status" in frame else {}
    stats = {
        "mode": mode,
        "note": "grid mode: percentiles over the grid points, not a probability" if mode == "grid" else "",
        "n_cases": len(frame),
        "status_counts": {str(k): int(v) for k, v in counts.items()},
        "stagnation": stagnation(frame),
        "percentiles": json.loads(table.to_json(orient="index")) if not table.empty else {},
    }
    if grid_columns:
        by_point = grid_point_table(frame, grid_columns)
        by_point.to_csv(folder / "by_grid_point.csv", index=False)
        stats["by_grid_point"] = json.loads(by_point.to_json(orient="records"))
    if parameters:
        responses = []
        for p, kind in parameters.items():
            if kind != "values" and not is_scalar_column(frame, p):
                continue
            by = response_curves_by(frame, p, parameters, mode)
            r = response_table(frame, p, discrete=kind == "values", by=by)
            if not r.empty:
                responses.append(r.assign(parameter=p, by=", ".join(by)))
        if responses:
            resp = pd.concat(responses, ignore_index=True)
            resp.to_csv(folder / "response.csv", index=False)
            stats["response"] = {"interval": "Wilson score, 95 %", "rows": json.loads(resp.to_json(orient="records"))}
        mc_inputs = [p for p, k in parameters.items() if k != "values" or mode == "random"]
        sens = sensitivity_table(frame, mc_inputs, strata=grid_columns or None) if mc_inputs else pd.DataFrame()
        if not sens.empty:
            sens.to_csv(folder / "sensitivity.csv", index=False)
            stats["sensitivity"] = {
                "output": "snatch_load_N",
                "relative_to_grid_point_median": bool(grid_columns),
                "rows": json.loads(sens.to_json(orient="records")),
            }
    (folder / "stats.json").write_text(json.dumps(stats, indent=2))
    return stats
