"""Parameter sweeps and Monte Carlo on Dask distributed (spec, runner, statistics).

Importing this package imports neither dask nor the spec's dependencies (pydantic, the
configuration): each name is imported when first used, and :func:`run_sweep` imports dask.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from chuteline.sweep.spec import SweepSpec, build_cases, load_spec, parse_spec

_LAZY = {name: "chuteline.sweep.spec" for name in ("SweepSpec", "build_cases", "load_spec", "parse_spec")}


def run_sweep(*args: Any, **kwargs: Any) -> Any:
    """Run or resume a sweep (see :func:`chuteline.sweep.runner.run_sweep`)."""
    from chuteline.sweep.runner import run_sweep as _run

    return _run(*args, **kwargs)


def __getattr__(name: str) -> Any:
    if name in _LAZY:
        import importlib

        return getattr(importlib.import_module(_LAZY[name]), name)
    raise AttributeError(f"module 'chuteline.sweep' has no attribute {name!r}")


__all__ = ["SweepSpec", "build_cases", "load_spec", "parse_spec", "run_sweep"]
