"""Tape events and line stretch drawn on a time axis, each kind once in the legend."""

from __future__ import annotations

from typing import Any

from chuteline.results import Summary

REACH_STYLE: dict[str, Any] = {"color": "tab:gray", "ls": "--", "lw": 0.7}
BREAK_STYLE: dict[str, Any] = {"color": "tab:red", "marker": "x", "ls": "none", "ms": 6, "mew": 1.4}
STRETCH_STYLE: dict[str, Any] = {"color": "k", "ls": ":", "lw": 0.9}


def draw_events(ax: Any, summary: Summary, t_range: tuple[float, float] | None = None, numbers: bool = True) -> None:
    """Mark the tape events and line stretch of a run on ``ax`` (time on the x axis).

    A dashed grey line at each tape's reach time, a red cross at (break time, break strength)
    for each broken tape (the bundle force at the tape when it broke, by the break rule
    ``T >= F_break``), a dotted black line at line stretch. The legend says how many tapes were
    reached and broken. Events outside ``t_range`` are left out.
    """
    lo, hi = t_range if t_range is not None else (-float("inf"), float("inf"))
    tapes = summary.tapes
    reached = [(i, e) for i, e in enumerate(tapes) if e.t_reach_s is not None and lo <= e.t_reach_s <= hi]
    broken = [(i, e) for i, e in enumerate(tapes) if e.t_break_s is not None and lo <= e.t_break_s <= hi]
    n_reached = sum(e.t_reach_s is not None for e in tapes)
    for k, (_, e) in enumerate(reached):
        ax.axvline(e.t_reach_s, label=f"tape reached ({n_reached} of {len(tapes)})" if k == 0 else None, **REACH_STYLE)
    if broken:
        ax.plot(
            [e.t_break_s for _, e in broken],
            [e.break_strength_N for _, e in broken],
            label=f"tape broken at its strength ({summary.tapes_broken} of {len(tapes)})",
            **BREAK_STYLE,
        )
        if numbers:
            for i, e in broken:
                ax.annotate(
                    f"{i + 1}", (e.t_break_s, e.break_strength_N), fontsize=7, color="tab:red",
                    xytext=(3, 3), textcoords="offset points",
                )  # fmt: skip
    t_x = summary.extraction_time_s
    if t_x is not None and lo <= t_x <= hi:
        ax.axvline(t_x, label=f"line stretch {t_x:.3f} s", **STRETCH_STYLE)
