"""chuteline: parachute suspension-line deployment with binding tapes.

>>> import chuteline
>>> result = chuteline.simulate(chuteline.load_config("paper-tapes6"), "lumped")  # doctest: +SKIP
>>> result.save("run")                                                             # doctest: +SKIP
>>> again = chuteline.load_result("run")                                           # doctest: +SKIP

Every name below is imported when first used, so ``import chuteline`` (and the command line's
``--help``) loads neither numba, pydantic, xarray, matplotlib, torch nor dask.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

from chuteline._version import __version__
from chuteline.errors import ChutelineError, ConfigError, SimulationError

if TYPE_CHECKING:
    from chuteline.config import Config, load_config, preset_names
    from chuteline.io import load_result
    from chuteline.models import simulate, simulate_many
    from chuteline.results import NoFieldError, SimulationResult, Summary

_LAZY = {
    "Config": "chuteline.config",
    "load_config": "chuteline.config",
    "preset_names": "chuteline.config",
    "simulate": "chuteline.models",
    "simulate_many": "chuteline.models",
    "load_result": "chuteline.io",
    "SimulationResult": "chuteline.results",
    "Summary": "chuteline.results",
    "NoFieldError": "chuteline.results",
}


def __getattr__(name: str) -> Any:
    if name in _LAZY:
        import importlib

        return getattr(importlib.import_module(_LAZY[name]), name)
    raise AttributeError(f"module 'chuteline' has no attribute {name!r}")


__all__ = [
    "ChutelineError",
    "Config",
    "ConfigError",
    "NoFieldError",
    "SimulationError",
    "SimulationResult",
    "Summary",
    "__version__",
    "load_config",
    "load_result",
    "preset_names",
    "simulate",
    "simulate_many",
]
