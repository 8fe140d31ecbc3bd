"""Figures (presentation only; no physics here).

Every figure is a :class:`matplotlib.figure.Figure` on its own Agg canvas
(:mod:`chuteline.plots._figure`): pyplot's global state and the user's backend are never touched.
One module per figure family: ``tension`` (both ends against time), ``snatch`` (the zoom on line
stretch), ``field`` (the heat map T(t, s)), ``shape`` (line-shape snapshots), ``particles``
(node tensions, paper Fig. 9/10), ``studies``, ``compare`` (runs overlaid), ``sweep``
(histograms, response plots, tornado chart), ``optimize`` (search history, layouts).
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from chuteline.plots.snatch import plot_snatch
from chuteline.plots.tension import plot_tension
from chuteline.results import SimulationResult

#: file name -> what it shows, of the figures :func:`plot_result` writes
RUN_FIGURES: dict[str, str] = {
    "tension.png": "tension at both ends against time, tape events, snatch (every model)",
    "snatch.png": "zoom on line stretch and the snatch (when the line stretched)",
    "field_tension.png": "heat map of T(t, s) (field models)",
    "line_shape.png": "line-shape snapshots x, y (field models)",
    "particles.png": "node tensions at s = 0 ... 1 and profiles along s (field models)",
}


def plot_result(result: SimulationResult, out_dir: Path) -> list[Path]:
    """Write every figure of a result into ``out_dir`` (see :data:`RUN_FIGURES`); returns the files."""
    out_dir = Path(out_dir)
    paths = [plot_tension(result, out_dir / "tension.png")]
    snatch = plot_snatch(result, out_dir / "snatch.png")
    if snatch is not None:
        paths.append(snatch)
    if result.has_fields:
        from chuteline.plots.field import plot_field
        from chuteline.plots.particles import plot_particles
        from chuteline.plots.shape import plot_shape

        paths.append(plot_field(result, out_dir / "field_tension.png"))
        paths.append(plot_shape(result, out_dir / "line_shape.png"))
        paths.append(plot_particles(result, out_dir / "particles.png"))
    return paths


def result_figure(result: SimulationResult, kind: str = "tension") -> Any:
    """One figure of a result as a matplotlib Figure, by name: the stem of a :data:`RUN_FIGURES` file.

    ``snatch`` gives None when the line never stretched; the field figures raise ValueError
    for a result without a field.
    """
    from chuteline.plots.field import plot_field
    from chuteline.plots.particles import plot_particles
    from chuteline.plots.shape import plot_shape

    draw = {
        "tension": plot_tension,
        "snatch": plot_snatch,
        "field_tension": plot_field,
        "line_shape": plot_shape,
        "particles": plot_particles,
    }
    if kind not in draw:
        raise ValueError(f"plot: unknown figure {kind!r}; choose one of {', '.join(draw)}")
    return draw[kind](result, None)


__all__ = ["RUN_FIGURES", "plot_result", "plot_snatch", "plot_tension", "result_figure"]
