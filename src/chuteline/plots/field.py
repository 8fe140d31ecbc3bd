"""The tension field T(t, s) of a field model as a heat map (field_tension.png).

Left: the whole run; right: a zoom on line stretch and the snatch. s = 0 is the payload end,
s = 1 the pilot-chute end; tapes sit at ``s_tape = 1 - position / L`` (dashed white lines).
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import matplotlib
import numpy as np

from chuteline.plots._figure import field_tension, new_figure, save
from chuteline.plots.snatch import snatch_window_s
from chuteline.results import SimulationResult
from chuteline.tapes import tape_s_norm

#: at most this many time columns are drawn; longer runs are binned, each column the largest
#: tension of its bin (a short pulse is never dropped)
MAX_COLUMNS = 1200


def _binned_max(t: np.ndarray, T: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    step = max(1, -(-len(t) // MAX_COLUMNS))
    n = len(t) // step * step
    if step == 1 or n == 0:
        return t, T
    tb = t[:n].reshape(-1, step).mean(axis=1)
    Tb = T[:n].reshape(-1, step, T.shape[1]).max(axis=1)
    if n < len(t):
        tb, Tb = np.append(tb, t[n:].mean()), np.vstack([Tb, T[n:].max(axis=0)])
    return tb, Tb


def _heat(ax: Any, t: np.ndarray, s: np.ndarray, T: np.ndarray, vmax: float) -> Any:
    t, T = _binned_max(t, T)
    mesh = ax.pcolormesh(
        t, s, T.T, shading="nearest", cmap=matplotlib.colormaps["inferno"], vmin=0.0, vmax=vmax, rasterized=True
    )
    mesh.set_in_layout(False)  # inside the axes anyway; measuring its extent for the layout is slow
    return mesh


def plot_field(result: SimulationResult, path: Path) -> Path:
    """Write the heat map of the bundle tension T(t, s) [N] of a field result.

    Negative values (none in a lumped run, whose segments carry no compression) would be drawn
    as 0. The colour scale runs from 0 to the largest tension of the run.
    """
    t, s, T = field_tension(result, "plot_field")
    summ = result.summary
    cfg = result.config
    vmax = float(T.max()) if T.size and T.max() > 0 else 1.0
    win = snatch_window_s(summ, float(t[-1]))
    peak = None
    if summ.snatch_time_s is not None:  # where along the line the field peaks at the snatch time
        j = int(np.argmin(np.abs(t - summ.snatch_time_s)))
        peak = (float(t[j]), float(s[int(np.argmax(T[j]))]))
    fig = new_figure(13, 4.8)
    axes = fig.subplots(1, 2 if win is not None else 1, squeeze=False)[0]
    mesh = _heat(axes[0], t, s, T, vmax)
    axes[0].set_title("(a) the whole run", fontsize=9)
    if win is not None:
        keep = (t >= win[0]) & (t <= win[1])
        _heat(axes[1], t[keep], s, T[keep], vmax)
        axes[1].set_title("(b) line stretch and snatch", fontsize=9)
    for ax in axes:
        for pos in cfg.tapes.positions_m:
            ax.axhline(float(tape_s_norm(pos, cfg.lines.length_m)), color="w", ls="--", lw=0.6, alpha=0.8)
        if summ.extraction_time_s is not None:
            ax.axvline(summ.extraction_time_s, color="c", ls=":", lw=1.0)
        if peak is not None:
            ax.plot(*peak, "o", mfc="none", mec="c", ms=8)
        ax.set_xlabel("time t [s]")
        ax.set_ylabel("s_norm [-] (0 payload, 1 pilot chute)")
        ax.set_ylim(0.0, 1.0)
    fig.colorbar(mesh, ax=list(axes), label="bundle tension T [N]", shrink=0.9)
    fig.suptitle(
        f"{cfg.name}: {summ.model} model, T(t, s_norm); tapes dashed, line stretch dotted, snatch circled", fontsize=10
    )
    return save(fig, path)
