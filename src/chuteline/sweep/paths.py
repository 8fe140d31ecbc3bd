"""Dotted parameter paths of the specs (``pilot_chute.mass_kg``, ``tapes.positions_m[2]``).

The paths themselves (:class:`ParamPath`, :func:`parse_path`, :func:`get_path`,
:func:`set_paths`) are :mod:`chuteline.config`'s, where :func:`chuteline.config.derive` uses
them; this module adds the check a spec's validator makes. Used by the sweeps, the
calibration and the design search; dask-free.
"""

from __future__ import annotations

from collections.abc import Iterable

from chuteline.config import ParamPath, get_path, parse_path, set_paths

__all__ = ["ParamPath", "check_model_and_paths", "get_path", "parse_path", "set_paths"]


def check_model_and_paths(model: str, parameters: Iterable[str], overrides: Iterable[str]) -> None:
    """Raise ValueError (for a pydantic validator) on an unknown model or dotted path of a spec."""
    from chuteline.errors import ConfigError
    from chuteline.models import check_model_name

    try:
        check_model_name(model, "model", auto=False)
    except ConfigError as e:
        raise ValueError(str(e)) from None
    try:
        for p in parameters:
            parse_path(p, "parameters:")
        for p in overrides:
            parse_path(p, "overrides:")
    except ConfigError as err:
        raise ValueError(str(err)) from None
