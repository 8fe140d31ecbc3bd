"""The models, in a table by name (as scipy's solve_ivp keeps its methods).

``simulate(config, model="reduced")`` runs one and returns a
:class:`~chuteline.results.SimulationResult`.
"""

from __future__ import annotations

from collections.abc import Callable

from chuteline.config import Config
from chuteline.errors import ConfigError
from chuteline.models.reduced import simulate_reduced
from chuteline.results import SimulationResult

MODELS: dict[str, Callable[..., SimulationResult]] = {
    "reduced": simulate_reduced,
}

try:  # the lumped-mass model registers itself when present
    from chuteline.models.lumped import simulate_lumped

    MODELS["lumped"] = simulate_lumped
except ImportError:  # pragma: no cover - during development only
    pass


def simulate(config: Config, model: str = "reduced", *, record: bool = True) -> SimulationResult:
    """Run ``model`` (a key of :data:`MODELS`) on ``config``.

    ``record=False`` asks for the summary only: the reduced model then skips its time series
    (several times faster); the lumped model needs its series for the summary and keeps them.
    """
    try:
        fn = MODELS[model]
    except KeyError:
        raise ConfigError(f"--model: unknown model {model!r}; choose one of {', '.join(MODELS)}") from None
    return fn(config, record=record)


__all__ = ["MODELS", "simulate", "simulate_reduced"]
