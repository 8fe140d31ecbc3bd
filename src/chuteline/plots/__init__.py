"""Figures (presentation only; no physics here). matplotlib with the Agg backend."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")

from chuteline.plots.tension import plot_tension  # noqa: E402
from chuteline.results import SimulationResult  # noqa: E402


def plot_result(result: SimulationResult, out_dir: Path) -> list[Path]:
    """All figures of a result: tension.png, and particles.png for field models."""
    paths = [plot_tension(result, out_dir / "tension.png")]
    if result.fields is not None:
        from chuteline.plots.particles import plot_particles

        paths.append(plot_particles(result, out_dir / "particles.png"))
    return paths


__all__ = ["plot_result", "plot_tension"]
