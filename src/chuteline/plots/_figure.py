"""Figures without pyplot: a :class:`matplotlib.figure.Figure` on its own Agg canvas.

No global state is touched: the figures are not registered with pyplot, and the backend the
user chose (``matplotlib.use``, ``MPLBACKEND``, a notebook's inline backend) is left as it is.
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

if TYPE_CHECKING:
    from chuteline.results import SimulationResult


def new_figure(width_in: float, height_in: float, dpi: int = 110, **kwargs: Any) -> Figure:
    """A figure of ``width_in`` x ``height_in`` inches with constrained layout and an Agg canvas."""
    kwargs.setdefault("layout", "constrained")
    fig = Figure(figsize=(width_in, height_in), dpi=dpi, **kwargs)
    FigureCanvasAgg(fig)
    return fig


def save(fig: Figure, path: str | Path | None) -> Any:
    """Write ``fig`` to ``path`` (the format from the suffix) and return the path.

    With ``path=None`` nothing is written and the figure itself is returned: every
    ``plot_*(result, None)`` gives its Figure (what :meth:`SimulationResult.plot` shows).
    """
    if path is None:
        return fig
    fig.savefig(path)
    return Path(path)


def nonnegative(tension_N: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """A tension trace as drawn: negative values (a slack line carries no load) set to 0.

    Returns
    -------
    (drawn, slack)
        ``drawn = max(T, 0)`` and the boolean mask where the computed ``T < 0``.
    """
    T = np.asarray(tension_N, dtype=float)
    slack = T < 0.0
    return np.where(slack, 0.0, T), slack


def spans(mask: np.ndarray) -> list[tuple[int, int]]:
    """Index ranges ``[i0, i1]`` (inclusive) of the runs of True in a boolean mask."""
    m = np.asarray(mask, dtype=bool)
    if not m.any():
        return []
    d = np.diff(np.concatenate(([0], m.view(np.int8), [0])))
    starts, ends = np.flatnonzero(d == 1), np.flatnonzero(d == -1) - 1
    return list(zip(starts.tolist(), ends.tolist(), strict=True))


def field_tension(result: SimulationResult, what: str) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(time [s], s [-], T(time, s) [N] drawn: negative values as 0) of a field result.

    Raises ValueError naming ``what`` (the figure) for a result without fields (the reduced model).
    """
    if not result.has_fields:
        raise ValueError(f"{what} needs a field result (the lumped model); the reduced model has no T(t, s)")
    f = result.fields
    return f["time"].values, f["s_norm"].values, nonnegative(f["tension_N"].values)[0]
