"""Tension of the line's particles (particles.png): the paper's Fig. 9 / 10 for the field model.

(a) the bundle tension of the nodes nearest s = 0.0, 0.1, ..., 1.0 against time (Fig. 9a/10a);
(b) the tension along s at chosen times (Fig. 9b/10b). Tapes are marked: their reach and
break times in (a), their positions s_tape = 1 - position / L in (b). Presentation only.
"""

from __future__ import annotations

from pathlib import Path

import matplotlib
import numpy as np

from chuteline.plots._figure import field_tension, new_figure, save
from chuteline.plots.events import draw_events
from chuteline.results import SimulationResult
from chuteline.tapes import tape_s_norm


def profile_times_s(result: SimulationResult, n: int = 6) -> list[float]:
    """Times for the profiles of panel (b), s: spread over the extraction, plus the snatch peak.

    n - 1 times at equal fractions of the extraction time (or of t_end if the line never
    stretched), then the snatch peak's time (or t_end).
    """
    s = result.summary
    if not result.has_fields:
        raise ValueError("profile_times_s needs a field result (the lumped model)")
    t = result.fields["time"].values
    t_ext = s.extraction_time_s or float(t[-1])
    out = [t_ext * k / (n - 1) for k in range(1, n)]
    out[-1] = t_ext * 0.98
    out.append(s.snatch_time_s if s.snatch_time_s is not None else float(t[-1]))
    return [float(min(max(x, t[0]), t[-1])) for x in out]


def plot_particles(result: SimulationResult, path: Path, times_s: list[float] | None = None) -> Path:
    """Write the two-panel particle-tension figure of a field result to ``path``.

    Parameters
    ----------
    result
        A result with ``fields`` (dims time, s_norm; variable ``tension_N``).
    path
        Output file (PNG).
    times_s
        Times of the profiles in panel (b); default :func:`profile_times_s`.
    """
    t, sn, T = field_tension(result, "plot_particles")
    s = result.summary
    cfg = result.config
    fig = new_figure(13, 4.8)
    ax1, ax2 = fig.subplots(1, 2)
    cmap = matplotlib.colormaps["viridis"]
    for k, s_target in enumerate(np.linspace(0.0, 1.0, 11)):
        i = int(np.argmin(np.abs(sn - s_target)))
        ax1.plot(t, T[:, i], lw=0.8, color=cmap(k / 10), label=f"s = {s_target:.1f}")
    draw_events(ax1, s, numbers=False)
    ax1.set_xlabel("time t [s]")
    ax1.set_ylabel("bundle tension T [N]")
    ax1.set_title("(a) tension of the particles at s = 0.0 ... 1.0", fontsize=9)
    ax1.grid(alpha=0.3)
    ax1.legend(fontsize=7, ncol=2, loc="upper left")

    times = times_s if times_s is not None else profile_times_s(result)
    cm2 = matplotlib.colormaps["plasma"]
    for k, tq in enumerate(times):
        j = int(np.argmin(np.abs(t - tq)))
        ax2.plot(sn, T[j], lw=1.0, color=cm2(k / max(1, len(times) - 1) * 0.9), label=f"t = {t[j]:.3f} s")
    for pos in cfg.tapes.positions_m:
        ax2.axvline(float(tape_s_norm(pos, cfg.lines.length_m)), color="tab:red", ls="--", lw=0.6)
    ax2.set_xlabel("normalised arc length s [-] (0 payload, 1 pilot chute; tapes dashed)")
    ax2.set_ylabel("bundle tension T [N]")
    ax2.set_title("(b) tension along the line at chosen times", fontsize=9)
    ax2.set_xlim(0.0, 1.0)
    ax2.grid(alpha=0.3)
    ax2.legend(fontsize=7, loc="upper left")
    fig.suptitle(f"{cfg.name}: lumped-mass line, {len(sn)} nodes", fontsize=10)
    return save(fig, path)
