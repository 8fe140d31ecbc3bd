"""Runs overlaid: tension at the pilot-chute end and at the payload end (compare_tension.png).

Left column the whole runs, right column a zoom on line stretch and the snatch (the union of
the runs' windows); one colour per run, its tape breaks as crosses in its colour.
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

import matplotlib
import numpy as np

from chuteline.plots._figure import new_figure, save
from chuteline.plots.events import BREAK_STYLE
from chuteline.plots.snatch import snatch_window_s
from chuteline.plots.tension import ENDS, draw_tension

if TYPE_CHECKING:
    from chuteline.compare import Comparison


def plot_compare_tension(comp: Comparison, path: Path) -> Path:
    """Write the overlaid tension traces of the compared runs (negative values drawn as 0)."""
    colors = matplotlib.colormaps["tab10"]
    wins = [
        w for r in comp.results if (w := snatch_window_s(r.summary, float(r.timeseries["time"].values[-1]))) is not None
    ]
    fig = new_figure(13, 7.5)
    axes = fig.subplots(2, 2 if wins else 1, squeeze=False)
    win = (min(w[0] for w in wins), max(w[1] for w in wins)) if wins else None
    for row, (var, end) in enumerate(ENDS):
        for k, (lab, r) in enumerate(zip(comp.labels, comp.results, strict=True)):
            ts = r.timeseries
            if var not in ts:
                continue
            t, T = ts["time"].values, ts[var].values
            c = colors(k % 10)
            label = f"{lab} ({r.summary.model})"
            for col, ax in enumerate(axes[row]):
                keep = np.ones_like(t, dtype=bool) if col == 0 else (t >= win[0]) & (t <= win[1])
                draw_tension(ax, t[keep], T[keep], lw=1.0, color=c, label=label)
                br = [
                    e
                    for e in r.summary.tapes
                    if e.t_break_s is not None and (col == 0 or win[0] <= e.t_break_s <= win[1])
                ]
                if row == 0 and br:
                    ax.plot([e.t_break_s for e in br], [e.break_strength_N for e in br], **{**BREAK_STYLE, "color": c})
        for col, ax in enumerate(axes[row]):
            ax.set_title(f"{end}" + (", line stretch and snatch" if col == 1 else ""), fontsize=9)
            ax.set_xlabel("time t [s]")
            ax.set_ylabel("bundle tension T [N]")
            ax.set_ylim(bottom=0.0)
            if col == 1:
                ax.set_xlim(*win)
            ax.grid(alpha=0.3)
    axes[0][0].legend(fontsize=8, loc="upper left", title="crosses: tape breaks", title_fontsize=7)
    fig.suptitle("tension of the compared runs", fontsize=10)
    return save(fig, path)
