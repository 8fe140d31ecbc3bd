"""Figures of a design search (``chuteline optimize``): its history and the best layout against G1.

- ``search_history.png``: the search objective of every feasible candidate per generation, the
  best so far, and G1's objective (the evenly spaced layout at the base strength).
- ``layout.png``: (a) the tape positions of G1 and of the final design along the line, with
  their strengths; (b) their loads verified on the verification model.

Drawn from the result of :func:`chuteline.optimize.optimize` (:class:`~chuteline.optimize.OptimizeResult`).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
from matplotlib.figure import Figure

from chuteline.plots._figure import new_figure

if TYPE_CHECKING:
    from chuteline.optimize import OptimizeResult


def search_history_figure(result: OptimizeResult) -> Figure:
    """The search history: objective per generation (feasible candidates), best so far, G1."""
    s = result.search
    gens = s.history_objective_N
    fig = new_figure(8.0, 4.6)
    ax = fig.add_subplot()
    best, best_so_far, n_infeasible = np.inf, [], []
    for g, values in enumerate(gens):
        v = np.array([np.nan if x is None else x for x in values], dtype=float)
        ok = v[np.isfinite(v)]
        n_infeasible.append(int(v.size - ok.size))
        if ok.size:
            ax.plot(
                np.full(ok.size, g), ok, ".", color="tab:blue", ms=3, alpha=0.5, label="candidate" if g == 0 else None
            )
            best = min(best, float(ok.min()))
        best_so_far.append(best if np.isfinite(best) else np.nan)
    if gens:
        ax.plot(range(len(gens)), best_so_far, "-", color="k", lw=1.4, label="best so far")
    g1 = s.evenly_spaced_objective_N
    if g1 is not None:
        ax.axhline(g1, color="tab:red", ls="--", lw=1.0, label=f"G1 (evenly spaced): {g1:.0f} N")
    ax.set_xlabel("generation (0: the initial population, G1 among it)")
    ax.set_ylabel(f"search objective [N] ({s.model} model)")
    ax.set_title(
        f"design search: {s.evaluations} evaluations, {s.infeasible} not fully extracting (not drawn)",
        fontsize=10,
    )
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8, loc="upper right")
    return fig


def layout_figure(result: OptimizeResult) -> Figure:
    """The final design's tape layout beside G1's, and their verified loads."""
    L = float(result.best_config.lines.length_m)
    designs = [("G1 (evenly spaced)", result.evenly_spaced), ("final design", result.best)]
    m = result.spec.verify_model
    fig = new_figure(12.0, 4.2)
    ax, axb = fig.subplots(1, 2, width_ratios=[3, 2])
    for i, (_, d) in enumerate(designs):
        y = len(designs) - 1 - i
        ax.plot([0.0, L], [y, y], "-", color="0.6", lw=2)
        ax.plot(d.positions_m, [y] * len(d.positions_m), "s", color="tab:red" if i else "tab:blue", ms=8)
        for p in d.positions_m:
            ax.annotate(f"{p:.1f}", (p, y), xytext=(0, 8), textcoords="offset points", ha="center", fontsize=7)
        ax.annotate(f"{d.strength_N:.0f} N per tape", (L, y), xytext=(6, 0), textcoords="offset points",
                    va="center", fontsize=8)  # fmt: skip
    ax.set_yticks(range(len(designs)), [n for n, _ in reversed(designs)])
    ax.set_ylim(-0.7, len(designs) - 0.3)
    ax.set_xlim(-0.02 * L, 1.25 * L)
    ax.set_xlabel("tape position from the pilot-chute end [m] (0: pilot chute, L: payload end)")
    ax.set_title("(a) tape layouts", fontsize=9)
    ax.grid(alpha=0.3, axis="x")
    keys = (("snatch_N", "snatch"), ("snatch_payload_end_N", "snatch, payload end"), ("max_tension_N", "max tension"))
    x = np.arange(len(keys))
    for i, (name, d) in enumerate(designs):
        vals = [np.nan if getattr(d.verified, k) is None else float(getattr(d.verified, k)) for k, _ in keys]
        bars = axb.bar(x + (i - 0.5) * 0.38, vals, width=0.38, color="tab:red" if i else "tab:blue", label=name)
        axb.bar_label(bars, fmt="%.0f", fontsize=7)
    axb.set_xticks(x, [lab for _, lab in keys], fontsize=8)
    axb.set_ylabel(f"bundle load verified on the {m} model [N]")
    gain = result.improvement_over_evenly_spaced_pct
    axb.set_title("(b) verified loads" + (f": snatch {-gain:+.1f} % vs G1" if gain is not None else ""), fontsize=9)
    axb.grid(alpha=0.3, axis="y")
    axb.legend(fontsize=8, loc="lower right")
    return fig
