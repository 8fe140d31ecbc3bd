"""A zoom on the snatch: the tension at both ends around line stretch (snatch.png)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from chuteline.plots._figure import new_figure, save
from chuteline.plots.events import draw_events
from chuteline.plots.tension import ENDS, draw_tension
from chuteline.results import SimulationResult, Summary


def snatch_window_s(summary: Summary, t_end_s: float) -> tuple[float, float] | None:
    """Time window of the zoom, s: from 30 ms before line stretch to the snatch peak plus
    the rise time (line stretch to peak) again, at least 60 ms; None if the line never stretched."""
    t_x, t_p = summary.extraction_time_s, summary.snatch_time_s
    if t_x is None:
        return None
    rise = max(0.0, (t_p if t_p is not None else t_x) - t_x)
    return max(0.0, t_x - 0.03), min(t_end_s, (t_p if t_p is not None else t_x) + max(0.06, rise))


def plot_snatch(result: SimulationResult, path: Path) -> Path | None:
    """Write the zoom on the snatch; None (nothing written) when the line never stretched.

    Both ends' tensions (negative values drawn as 0), the snatch peak, and the closed form of
    a massless damped spring from the summary as a reference level.
    """
    ts = result.timeseries
    s = result.summary
    t = ts["time"].values
    win = snatch_window_s(s, float(t[-1]))
    if win is None:
        return None
    keep = (t >= win[0]) & (t <= win[1])
    fig = new_figure(8, 4.6)
    ax = fig.add_subplot()
    for var, label in ENDS:
        if var in ts:
            draw_tension(ax, t[keep], ts[var].values[keep], lw=1.2, label=label)
    draw_events(ax, s, t_range=win)
    if s.snatch_load_N is not None and s.snatch_time_s is not None:
        ax.plot([s.snatch_time_s], [s.snatch_load_N], "o", color="k", ms=5, label=f"snatch {s.snatch_load_N:.0f} N")
    cf = s.snatch_closed_form_N
    if cf is not None and np.isfinite(cf):
        ax.axhline(cf, color="tab:green", ls="-.", lw=0.9, label=f"closed form, massless damped spring: {cf:.0f} N")
    dv = "-" if s.straightening_dv_m_s is None else f"{s.straightening_dv_m_s:.2f} m/s"
    ax.set_title(f"{result.config.name}: {s.model} model, snatch (dv at line stretch {dv})", fontsize=10)
    ax.set_xlim(*win)
    ax.set_ylim(bottom=0.0)
    ax.set_xlabel("time t [s]")
    ax.set_ylabel("bundle tension T [N]")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7, loc="upper left")
    return save(fig, path)
