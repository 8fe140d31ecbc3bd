"""chuteline: parachute suspension-line deployment with binding tapes."""

from chuteline._version import __version__
from chuteline.config import Config, load_config, preset_names
from chuteline.errors import ChutelineError, ConfigError, SimulationError

__all__ = [
    "Config",
    "ChutelineError",
    "ConfigError",
    "SimulationError",
    "__version__",
    "load_config",
    "preset_names",
]
