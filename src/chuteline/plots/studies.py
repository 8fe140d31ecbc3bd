"""Figures of the paper's studies (presentation only; the studies are in chuteline.studies)."""

from __future__ import annotations

from collections.abc import Iterable
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from chuteline.plots._figure import new_figure, save
from chuteline.plots.tension import draw_tension
from chuteline.results import SimulationResult

if TYPE_CHECKING:
    from chuteline.studies import StudyResult


def tension_curves(ax, items: Iterable[tuple[str, SimulationResult]], title: str) -> None:
    """Pilot-chute-end tension against time, one curve per (label, result)."""
    for label, r in items:
        ts = r.timeseries
        draw_tension(ax, ts["time"].values, ts["tension_pilot_end_N"].values, lw=0.8, label=label)
    ax.set_xlabel("time t [s]")
    ax.set_ylabel("tension at pilot-chute end [N]")
    ax.set_title(title)
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)


def tape_count_figure(res: StudyResult, folder: Path) -> Path:
    """Tension curves for 0, 2, 6, 10 tapes (cf. paper Fig. 6); dv and snatch against the count with fits."""
    fig = new_figure(15, 4.5, dpi=100)
    axes = fig.subplots(1, 3)
    items = [(f"{n} tapes", r) for n, r in zip(res.table.n_tapes, res.results, strict=True) if n in (0, 2, 6, 10)]
    tension_curves(axes[0], items, "tension curves (cf. paper Fig. 6)")
    for ax, col, key, unit in (
        (axes[1], "straightening_dv_m_s", "dv_vs_count", "m/s"),
        (axes[2], "snatch_load_N", "snatch_vs_count", "N"),
    ):
        ax.plot(res.table.n_tapes, res.table[col], "o", label=res.model)
        fit = res.findings[key]["fit"]
        if fit:
            n = np.arange(0, res.table.n_tapes.max() + 1)
            ax.plot(
                n,
                fit["intercept"] + fit["slope"] * n,
                "-",
                lw=1,
                label=f"fit: {fit['slope']:+.3g} ± {fit['slope_stderr']:.2g} {unit}/tape",
            )
        ax.set_xlabel("number of tapes N")
        ax.set_ylabel(("dv at line stretch" if col == "straightening_dv_m_s" else "snatch load") + f" [{unit}]")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
    return save(fig, folder / "tape_count.png")


def tape_position_figure(res: StudyResult, folder: Path) -> Path:
    """Tension curves of G1-G5 (cf. paper Fig. 7) and the layouts with their snatch loads."""
    fig = new_figure(13, 4.5, dpi=100)
    axes = fig.subplots(1, 2)
    items = [(c.case_id, r) for c, r in zip(res.cases, res.results, strict=True)]
    tension_curves(axes[0], items, "layouts G1-G5 (cf. paper Fig. 7)")
    ax = axes[1]
    for i, c in enumerate(res.cases):
        ax.plot(c.config.tapes.positions_m, [i] * c.config.tapes.count, "s", ms=6)
    labels = [f"{c.case_id}: {s:.0f} N" for c, s in zip(res.cases, res.table.snatch_load_N, strict=True)]
    ax.set_yticks(range(len(res.cases)), labels)
    ax.set_xlabel("tape position from the pilot-chute end [m]")
    ax.set_title("tape layouts and snatch load")
    ax.grid(alpha=0.3)
    return save(fig, folder / "tape_position.png")


def tape_strength_figure(res: StudyResult, folder: Path) -> Path:
    """Tension curves per break strength (cf. paper Table 6); dv against strength with F_crit and the design band."""
    fig = new_figure(13, 4.5, dpi=100)
    axes = fig.subplots(1, 2)
    items = [
        (c.label + (" (stagnated)" if r.summary.stagnated else ""), r)
        for c, r in zip(res.cases, res.results, strict=True)
    ]
    tension_curves(axes[0], items, "break strength (cf. paper Table 6)")
    ax = axes[1]
    t = res.table
    ax.plot(t.break_strength_N, t.straightening_dv_m_s, "o-", label="dv at line stretch [m/s]")
    ax.set_xlabel("tape break strength F_break [N]")
    ax.set_ylabel("dv at line stretch [m/s]")
    if "F_crit_N" in res.findings:
        fc = res.findings["F_crit_N"]
        ax.axvline(fc, color="tab:red", lw=1, label=f"F_crit = {fc:.0f} N")
        ax.axvspan(0.5 * fc, 0.8 * fc, color="tab:green", alpha=0.15, label="design band 50-80 % F_crit")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    return save(fig, folder / "tape_strength.png")
