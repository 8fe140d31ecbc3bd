"""Tension against time, with tape events and the snatch marked (tension.png)."""

from __future__ import annotations

from pathlib import Path

import matplotlib.pyplot as plt

from chuteline.results import SimulationResult


def plot_tension(result: SimulationResult, path: Path) -> Path:
    """Bundle tension at the pilot-chute end and at the pack mouth vs time.

    Dashed vertical lines: a tape reached; solid: a tape broken; a dot: the snatch peak.
    """
    ts = result.timeseries
    s = result.summary
    fig, ax = plt.subplots(figsize=(9, 4.8), dpi=110)
    t = ts["time"].values
    ax.plot(t, ts["tension_pilot_end_N"].values, lw=1.0, label="pilot-chute end")
    ax.plot(t, ts["tension_pack_mouth_N"].values, lw=1.0, alpha=0.8, label="pack mouth")
    for i, e in enumerate(s.tapes):
        if e.t_reach_s is not None:
            ax.axvline(e.t_reach_s, color="tab:gray", ls="--", lw=0.7)
        if e.t_break_s is not None:
            ax.axvline(e.t_break_s, color="tab:red", ls="-", lw=0.7, alpha=0.7)
            ax.annotate(
                f"T{i + 1}",
                (e.t_break_s, e.break_strength_N),
                fontsize=7,
                color="tab:red",
                xytext=(2, 2),
                textcoords="offset points",
            )
    if s.snatch_load_N is not None and s.snatch_time_s is not None:
        ax.plot([s.snatch_time_s], [s.snatch_load_N], "o", color="k", ms=4, label=f"snatch {s.snatch_load_N:.0f} N")
    if s.extraction_time_s is not None:
        ax.axvline(s.extraction_time_s, color="k", lw=0.8, ls=":", label="line stretch")
    title = f"{result.config.name}: {s.model} model, {s.tapes_broken}/{s.tapes_total} tapes broken"
    if s.stagnated:
        title += " (stagnated)"
    ax.set_title(title, fontsize=10)
    ax.set_xlabel("time t [s]")
    ax.set_ylabel("bundle tension T [N]")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8, loc="upper right")
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)
    return path
