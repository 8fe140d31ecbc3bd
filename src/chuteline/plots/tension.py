"""Tension against time at both ends of the line, with the tape events and the snatch (tension.png)."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from chuteline.plots._figure import new_figure, nonnegative, save, spans
from chuteline.plots.events import draw_events
from chuteline.results import SimulationResult

#: the two time series every model writes: (variable, legend label)
ENDS: tuple[tuple[str, str], ...] = (
    ("tension_pilot_end_N", "pilot-chute end"),
    ("tension_pack_mouth_N", "pack mouth (payload end after line stretch)"),
)


def draw_tension(ax: Any, t: np.ndarray, tension_N: np.ndarray, shade_slack: bool = False, **kwargs: Any) -> None:
    """Plot a bundle tension trace with negative values drawn as 0 (a line does not push).

    With ``shade_slack``, the intervals where the computed value is negative are shaded and
    labelled once in the legend.
    """
    drawn, slack = nonnegative(tension_N)
    (line,) = ax.plot(t, drawn, **kwargs)
    if shade_slack:
        for k, (i0, i1) in enumerate(spans(slack)):
            ax.axvspan(
                t[i0], t[i1], color=line.get_color(), alpha=0.12, lw=0,
                label=f"{kwargs.get('label', '')}: slack (computed T < 0, drawn as 0)" if k == 0 else None,
            )  # fmt: skip


def plot_tension(result: SimulationResult, path: Path) -> Path:
    """Write the bundle tension at the pilot-chute end and at the pack mouth against time.

    Tape events as in :func:`chuteline.plots.events.draw_events`; a black dot at the snatch
    peak; a shaded band where a computed tension is negative (slack).
    """
    ts = result.timeseries
    s = result.summary
    t = ts["time"].values
    fig = new_figure(9, 4.8)
    ax = fig.add_subplot()
    for var, label in ENDS:
        if var in ts:
            draw_tension(ax, t, ts[var].values, shade_slack=True, lw=1.0, label=label)
    draw_events(ax, s)
    if s.snatch_load_N is not None and s.snatch_time_s is not None:
        ax.plot([s.snatch_time_s], [s.snatch_load_N], "o", color="k", ms=4, label=f"snatch {s.snatch_load_N:.0f} N")
    if s.stagnated and s.stagnation_time_s is not None:
        ax.axvline(s.stagnation_time_s, color="tab:purple", lw=1.0, label=f"stagnation {s.stagnation_time_s:.3f} s")
    title = f"{result.config.name}: {s.model} model, {s.tapes_broken}/{s.tapes_total} tapes broken"
    if s.stagnated:
        title += " (stagnated)"
    ax.set_title(title, fontsize=10)
    ax.set_xlabel("time t [s]")
    ax.set_ylabel("bundle tension T [N]")
    ax.set_ylim(bottom=0.0)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7, loc="upper right")
    return save(fig, path)
