"""Figures of a sweep: histograms, the response to each swept parameter, the tornado chart.

Drawn from the results table and the statistics of :func:`chuteline.sweep.stats.write_stats`
(its ``response`` and ``sensitivity`` entries); nothing is computed here but the layout.

- ``hist_snatch_load_N.png``, ``hist_extraction_time_s.png``: histograms, P5 / P50 / P95 marked.
- ``response_<parameter>.png``: (a) P50 and P95 of the snatch load over the extracted cases,
  (b) P(stagnation) with its 95 % interval, against the parameter (one curve per combination
  of the other grid parameters, or pooled over them; a drawn parameter in bins of equal count).
- ``tornado.png``: median snatch load with each Monte Carlo input in its lowest and highest
  20 %, largest swing on top, Spearman's rho beside each bar.
"""

from __future__ import annotations

import re
from pathlib import Path
from typing import Any

import matplotlib
import numpy as np
import pandas as pd

from chuteline.plots._figure import new_figure, save
from chuteline.sweep.stats import HISTOGRAMS, QUANTITIES


def _file_part(path: str) -> str:
    return re.sub(r"[^A-Za-z0-9._-]", "_", path)


def _floats(frame: pd.DataFrame, keep: tuple[str, ...]) -> pd.DataFrame:
    """Every column but ``keep`` as float (JSON's nulls back to NaN)."""
    return frame.astype({c: float for c in frame.columns if c not in keep})


def plot_histograms(frame: pd.DataFrame, folder: Path) -> list[Path]:
    """hist_snatch_load_N.png and hist_extraction_time_s.png (ok, non-stagnated cases)."""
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
        fig = new_figure(6.4, 4.0, dpi=120)
        ax = fig.add_subplot()
        bins = int(np.clip(np.sqrt(x.size) * 2, 10, 60)) if np.ptp(x) > 0 else 1
        ax.hist(x, bins=bins, color="#3b6ea8", edgecolor="white", linewidth=0.5)
        for p, style in ((5, ":"), (50, "--"), (95, ":")):
            v = float(np.percentile(x, p))
            ax.axvline(v, color="k", linestyle=style, linewidth=1)
            ax.annotate(f"P{p}", (v, 1), xycoords=("data", "axes fraction"), ha="center", va="bottom", fontsize=8)
        ax.set_xlabel(f"{label} [{unit}]")
        ax.set_ylabel("cases [-]")
        ax.set_title(f"{label}: {x.size} extracted cases", fontsize=10, pad=14)
        paths.append(save(fig, folder / f"hist_{key}.png"))
    return paths


def plot_response(rows: pd.DataFrame, parameter: str, path: Path, others: list[str] | None = None) -> Path:
    """One response figure from the rows of :func:`chuteline.sweep.stats.response_table`.

    ``others``: the other swept parameters, named in the title as pooled (or as the curves).
    """
    fig = new_figure(7.5, 6.5, dpi=110)
    ax1, ax2 = fig.subplots(2, 1, sharex=True)
    numeric = bool(np.isfinite(rows["x"]).all())
    labels = list(dict.fromkeys(rows["x_label"]))
    single = bool((rows["n_ok"] <= 1).all())  # a grid of values only: one run per point
    colors = matplotlib.colormaps["tab10"]
    binned = bool((rows["x_low"] != rows["x_high"]).any())
    for k, (curve, g) in enumerate(rows.groupby("curve", sort=False)):
        c = colors(k % 10)
        x = g["x"].to_numpy() if numeric else np.array([labels.index(v) for v in g["x_label"]], dtype=float)
        tag = f" ({curve})" if curve else ""
        if single:
            ax1.plot(x, g["snatch_load_N_P50"], "o-", color=c, label=f"snatch load{tag}")
            ax2.plot(x, g["p_stagnation"], "s", color=c, label=f"stagnated: 1, extracted: 0{tag}")
            continue
        ax1.plot(x, g["snatch_load_N_P50"], "o-", color=c, label=curve or "P50")
        ax1.plot(x, g["snatch_load_N_P95"], "^--", color=c, label=None if curve else "P95")
        p = g["p_stagnation"].to_numpy()
        err = np.vstack([p - g["p_stagnation_ci95_low"].to_numpy(), g["p_stagnation_ci95_high"].to_numpy() - p])
        ax2.errorbar(x, 100 * p, yerr=100 * err, fmt="o-", color=c, capsize=3, label=curve or "P(stagnation)")
    what = "snatch load of the extracted cases" if not single else "snatch load (one run per point)"
    if rows["curve"].nunique() > 1 and not single:
        what = "snatch load, P50 solid, P95 dashed"
    ax1.set_ylabel(f"{what} [N]", fontsize=9)
    ax1.grid(alpha=0.3)
    ax1.legend(fontsize=7)
    if single:
        ax2.set_ylabel("stagnated [-]")
        ax2.set_ylim(-0.1, 1.1)
    else:
        ax2.set_ylabel("P(stagnation) [%], 95 % Wilson interval", fontsize=9)
        ax2.set_ylim(bottom=-2.0)
    ax2.grid(alpha=0.3)
    if rows["curve"].nunique() == 1:
        ax2.legend(fontsize=7)
    if not numeric:
        ax2.set_xticks(range(len(labels)), labels, rotation=20, fontsize=7)
    note = "median of each bin of equal count" if binned else "each value"
    ax2.set_xlabel(f"{parameter} ({note})")
    n = int(rows["n"].sum())
    by = [b for b in str(rows["by"].iloc[0] if "by" in rows else "").split(", ") if b]
    pooled = [p for p in (others or []) if p not in by]
    how = (f"; one curve per {', '.join(by)}" if by else "") + (f"; pooled over {', '.join(pooled)}" if pooled else "")
    ax1.set_title(f"response to {parameter}: {n} cases{how}", fontsize=9)
    return save(fig, path)


def plot_tornado(sens: pd.DataFrame, path: Path, relative: bool = False, tail: float = 0.2) -> Path:
    """The tornado chart from the rows of :func:`chuteline.sweep.stats.sensitivity_table`."""
    rows = sens.iloc[::-1].reset_index(drop=True)  # largest swing on top
    fig = new_figure(8.0, 2.2 + 0.55 * len(rows), dpi=110)
    ax = fig.add_subplot()
    mid = float(np.nanmedian(rows["P50_all"])) if len(rows) else 0.0
    labelled: set[str] = set()
    for i, r in rows.iterrows():
        for value, color, label in (
            (r["P50_low"], "#3b6ea8", f"input in its lowest {100 * tail:.0f} %"),
            (r["P50_high"], "#dd8452", f"input in its highest {100 * tail:.0f} %"),
        ):
            if np.isfinite(value):
                ax.barh(i, value - mid, left=mid, color=color, height=0.6, label=None if label in labelled else label)
                labelled.add(label)
        rho = (
            "-"
            if not np.isfinite(r["rho"])
            else f"{r['rho']:+.2f} [{r['rho_ci95_low']:+.2f}, {r['rho_ci95_high']:+.2f}]"
        )
        ax.annotate(f"rho {rho}", (1.0, i), xycoords=("axes fraction", "data"), xytext=(4, 0),
                    textcoords="offset points", va="center", fontsize=7)  # fmt: skip
    ax.axvline(mid, color="k", lw=0.8)
    ax.set_yticks(range(len(rows)), list(rows["input"]), fontsize=8)
    what = "snatch load minus its grid point's median" if relative else "median snatch load"
    ax.set_xlabel(f"{what} [N] (extracted cases)")
    ax.set_title(f"sensitivity of the snatch load (n = {int(rows['n'].max()) if len(rows) else 0})", fontsize=10)
    ax.grid(alpha=0.3, axis="x")
    if labelled:
        fig.legend(fontsize=7, loc="outside lower center", ncol=2)
    return save(fig, path)


def plot_sweep(frame: pd.DataFrame, stats: dict[str, Any], folder: Path) -> list[Path]:
    """Every figure of a sweep into ``folder``: histograms, response_<parameter>.png, tornado.png."""
    folder = Path(folder)
    paths = plot_histograms(frame, folder)
    resp = stats.get("response")
    if resp and resp["rows"]:
        table = pd.DataFrame(resp["rows"])
        swept = list(dict.fromkeys(table["parameter"]))
        for p, rows in table.groupby("parameter", sort=False):
            rows = _floats(rows, keep=("curve", "x_label", "parameter", "by")).fillna({"by": ""})
            others = [q for q in swept if q != p]
            paths.append(plot_response(rows, str(p), folder / f"response_{_file_part(str(p))}.png", others))
    sens = stats.get("sensitivity")
    if sens and sens["rows"]:
        paths.append(
            plot_tornado(
                _floats(pd.DataFrame(sens["rows"]), keep=("input",)),
                folder / "tornado.png",
                relative=sens["relative_to_grid_point_median"],
            )
        )
    return paths
