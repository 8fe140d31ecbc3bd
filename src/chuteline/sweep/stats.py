"""What a recovery engineer reports from a sweep: percentiles, histograms, stagnation probability.

Percentiles are over the cases that ran (status ``ok``) and have the quantity: extraction time,
dv and the snatch load exist only for a full extraction, so they are taken over the
non-stagnated cases, and the stagnation probability is reported beside them. In grid mode the
"percentiles" are over the grid points, not a probability distribution; the table says so.
"""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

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
    groups: dict[str, list[int]] = {}
    for i, vals in enumerate(frame[grid_columns].itertuples(index=False, name=None)):
        key = json.dumps([v.tolist() if hasattr(v, "tolist") else v for v in vals], default=str)
        groups.setdefault(key, []).append(i)
    rows = []
    for idx in groups.values():
        g = frame.iloc[idx]
        ok = g[g["status"] == "ok"]
        k = int(ok["stagnated"].fillna(False).astype(bool).sum()) if "stagnated" in ok else 0
        lo, hi = wilson_interval(k, len(ok))
        row: dict[str, Any] = {c: g[c].iloc[0] for c in grid_columns}
        row.update(n=len(g), n_ok=len(ok), n_stagnated=k, p_stagnation=k / len(ok) if len(ok) else math.nan)
        row.update(p_stagnation_ci95_low=lo, p_stagnation_ci95_high=hi)
        for key, ps in (("snatch_load_N", (50, 95, 99)), ("extraction_time_s", (50, 95))):
            x = pd.to_numeric(ok.get(key, pd.Series(dtype=float)), errors="coerce").to_numpy(dtype=float)
            x = x[np.isfinite(x)]
            for p in ps:
                row[f"{key}_P{p}"] = float(np.percentile(x, p)) if x.size else math.nan
        rows.append(row)
    return pd.DataFrame(rows)


def plot_histograms(frame: pd.DataFrame, folder: Path) -> list[Path]:
    """hist_snatch_load_N.png and hist_extraction_time_s.png (ok, non-stagnated cases)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    ok = frame[frame["status"] == "ok"]
    paths = []
    for key in HISTOGRAMS:
        if key not in ok:
            continue
        x = pd.to_numeric(ok[key], errors="coerce").to_numpy(dtype=float)
        x = x[np.isfinite(x)]
        if x.size == 0:
            continue
        label, unit = QUANTITIES[key]
        fig, ax = plt.subplots(figsize=(6.4, 4.0), constrained_layout=True)
        bins = int(np.clip(np.sqrt(x.size) * 2, 10, 60)) if np.ptp(x) > 0 else 1
        ax.hist(x, bins=bins, color="#3b6ea8", edgecolor="white", linewidth=0.5)
        for p, style in ((5, ":"), (50, "--"), (95, ":")):
            v = float(np.percentile(x, p))
            ax.axvline(v, color="k", linestyle=style, linewidth=1)
            ax.annotate(f"P{p}", (v, 1), xycoords=("data", "axes fraction"), ha="center", va="bottom", fontsize=8)
        ax.set_xlabel(f"{label} [{unit}]")
        ax.set_ylabel("cases [-]")
        ax.set_title(f"{label}: {x.size} extracted cases", fontsize=10, pad=14)
        path = folder / f"hist_{key}.png"
        fig.savefig(path, dpi=120)
        plt.close(fig)
        paths.append(path)
    return paths


def write_stats(
    frame: pd.DataFrame, folder: Path, mode: str = "random", grid_columns: list[str] | None = None
) -> dict[str, Any]:
    """Write percentiles.csv, stats.json, the histograms and, for a grid with Monte Carlo draws
    at each point (``grid_columns`` given), by_grid_point.csv into ``folder``; return the stats."""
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
    (folder / "stats.json").write_text(json.dumps(stats, indent=2))
    plot_histograms(frame, folder)
    return stats
