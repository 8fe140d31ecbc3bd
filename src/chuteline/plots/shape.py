"""Snapshots of the line's shape (x, y of every node) during extraction (line_shape.png).

Each snapshot is drawn relative to the payload (node 0) and shifted sideways by a fixed step
so that the snapshots stand side by side; both axes in metres at the same scale. The
pilot-chute end (s = 1) is a dot, the nodes nearest the tapes red ticks.
"""

from __future__ import annotations

from pathlib import Path

import matplotlib
import numpy as np

from chuteline.plots._figure import new_figure, save
from chuteline.results import SimulationResult
from chuteline.tapes import tape_s_norm


def snapshot_times_s(result: SimulationResult, n: int = 8) -> list[float]:
    """n times, s: t = 0, then evenly over the extraction, the snatch peak last (or t_end)."""
    if not result.has_fields:
        raise ValueError("snapshot_times_s needs a field result (the lumped model)")
    t = result.fields["time"].values
    s = result.summary
    t_x = s.extraction_time_s if s.extraction_time_s is not None else float(t[-1])
    last = s.snatch_time_s if s.snatch_time_s is not None else float(t[-1])
    out = [t_x * k / (n - 2) for k in range(n - 1)] + [last]
    return sorted({float(t[int(np.argmin(np.abs(t - q)))]) for q in out})


def plot_shape(result: SimulationResult, path: Path, times_s: list[float] | None = None) -> Path:
    """Write the line-shape snapshots of a field result (variables ``x_m``, ``y_m`` over (time, s_norm))."""
    if not result.has_fields:
        raise ValueError("plot_shape needs a field result (the lumped model); the reduced model has no line shape")
    f = result.fields
    cfg = result.config
    t = f["time"].values
    sn = f["s_norm"].values
    X, Y = f["x_m"].values, f["y_m"].values
    times = times_s if times_s is not None else snapshot_times_s(result)
    width = float(np.nanmax(np.abs(X - X[:, :1]))) if X.size else 0.0
    step = max(1.0, 2.5 * width + 0.5)
    tape_nodes = [int(np.argmin(np.abs(sn - tape_s_norm(p, cfg.lines.length_m)))) for p in cfg.tapes.positions_m]
    cmap = matplotlib.colormaps["viridis"]
    fig = new_figure(7.0, 6.5)
    ax = fig.add_subplot()
    for k, tq in enumerate(times):
        j = int(np.argmin(np.abs(t - tq)))
        x = X[j] - X[j, 0] + k * step
        y = Y[j] - Y[j, 0]
        c = cmap(k / max(1, len(times) - 1) * 0.9)
        ax.plot(x, y, "-", lw=1.0, color=c)
        ax.plot(x[-1], y[-1], "o", color=c, ms=4)
        ax.plot(x[tape_nodes], y[tape_nodes], "_", color="tab:red", ms=8, mew=1.5)
        ax.annotate(f"{t[j]:.3f} s", (x[-1], y[-1]), xytext=(0, 5), textcoords="offset points",
                    ha="center", fontsize=7, rotation=90)  # fmt: skip
    ax.set_xlim(-0.5 * step, (len(times) - 0.5) * step)
    ax.margins(y=0.1)
    ax.set_aspect("equal", adjustable="box")
    ax.set_xlabel("x - x_payload [m], snapshots shifted sideways in time order")
    ax.set_ylabel("y - y_payload [m]")
    ax.set_title(f"{cfg.name}: line shape at {len(times)} times (dot: pilot-chute end; red ticks: tapes)", fontsize=10)
    ax.grid(alpha=0.3)
    return save(fig, path)
