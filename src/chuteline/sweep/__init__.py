"""Parameter sweeps and Monte Carlo on Dask distributed (spec, runner, statistics).

Importing this package does not import dask; :func:`run_sweep` does.
"""

from __future__ import annotations

from typing import Any

from chuteline.sweep.spec import SweepSpec, build_cases, load_spec, parse_spec


def run_sweep(*args: Any, **kwargs: Any) -> Any:
    """Run or resume a sweep (see :func:`chuteline.sweep.runner.run_sweep`)."""
    from chuteline.sweep.runner import run_sweep as _run

    return _run(*args, **kwargs)


__all__ = ["SweepSpec", "build_cases", "load_spec", "parse_spec", "run_sweep"]
