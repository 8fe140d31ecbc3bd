"""Dotted parameter paths (``pilot_chute.mass_kg``, ``tapes.positions_m[2]``): check and set.

A path names one leaf of a :class:`~chuteline.config.Config`: sections joined by dots, and an
optional ``[i]`` index into a list-valued leaf (one tape's position or strength). Paths are
checked against the fields of :class:`Config` (so a typo fails before any run) and set on the
*raw* mapping of a preset or file, which keeps the config's own rules (a single
``tapes.break_strength_N`` applies to every tape) intact. Used by the sweeps and by the
calibration; dask-free.
"""

from __future__ import annotations

import copy
import functools
import re
from collections.abc import Iterable
from dataclasses import dataclass
from typing import Any

from chuteline.config import Config, section
from chuteline.errors import ConfigError

_PATH = re.compile(r"^(?P<dotted>[A-Za-z_][A-Za-z0-9_]*(?:\.[A-Za-z_][A-Za-z0-9_]*)*)(?:\[(?P<index>\d+)\])?$")


@dataclass(frozen=True)
class ParamPath:
    """A parsed parameter path: the dotted keys and an optional list index."""

    text: str
    keys: tuple[str, ...]
    index: int | None = None


@functools.cache
def _default_tree() -> dict[str, Any]:
    return Config().to_dict()


def parse_path(text: str, where: str = "parameter") -> ParamPath:
    """Parse and check a dotted path against the fields of :class:`Config`.

    Parameters
    ----------
    text
        ``section.field`` or ``section.field[i]`` (any depth: ``pilot_chute.cds_peak_m2``).
    where
        Prefix of the error message (the spec field that holds the path).

    Returns
    -------
    ParamPath

    Raises
    ------
    ConfigError
        One line naming the path and the valid keys where it went wrong.
    """
    m = _PATH.match(text.strip()) if isinstance(text, str) else None
    if m is None:
        raise ConfigError(f"{where} {text!r}: not a parameter path (expected section.field or section.field[i])")
    keys = tuple(m["dotted"].split("."))
    node: Any = _default_tree()
    for depth, k in enumerate(keys):
        if not isinstance(node, dict):
            sec = ".".join(keys[:depth])
            raise ConfigError(f"{where} {text!r}: {sec} is a value, not a section")
        if k not in node:
            sec = ".".join(keys[:depth]) or "the config"
            raise ConfigError(f"{where} {text!r}: unknown parameter {k!r} in {sec} (one of: {', '.join(sorted(node))})")
        node = node[k]
    if isinstance(node, dict):
        raise ConfigError(f"{where} {text!r}: is a section, not a parameter (name one of its fields)")
    index = None if m["index"] is None else int(m["index"])
    if index is not None and not isinstance(node, list):
        raise ConfigError(f"{where} {text!r}: [{index}] indexes a list parameter, and {m['dotted']} is not one")
    return ParamPath(text=text.strip(), keys=keys, index=index)


def get_path(data: dict[str, Any], path: ParamPath) -> Any:
    """Value at ``path`` in a resolved config mapping (:meth:`Config.to_dict`)."""
    node: Any = data
    for k in path.keys:
        node = node[k]
    if path.index is not None:
        if not isinstance(node, list) or path.index >= len(node):
            n = len(node) if isinstance(node, list) else 0
            raise ConfigError(f"{path.text}: index {path.index} out of range ({n} values in the base config)")
        node = node[path.index]
    return node


def set_paths(raw: dict[str, Any], resolved: dict[str, Any], values: dict[ParamPath, Any]) -> dict[str, Any]:
    """A copy of the raw mapping ``raw`` with each path set to its value.

    Parameters
    ----------
    raw
        The mapping of a preset or file (sections may be missing; defaults then apply).
    resolved
        The validated base config as a mapping; an indexed path takes the whole list from here
        when ``raw`` holds a single number or nothing for it.
    values
        Path -> value (plain Python/YAML data).

    Returns
    -------
    dict
        The new raw mapping (validate it with :func:`chuteline.config.config_from_dict`).
    """
    out = copy.deepcopy(raw)
    for path, value in values.items():
        node = section(out, path.keys[:-1], path.text, " in the base config")
        leaf = path.keys[-1]
        if path.index is None:
            node[leaf] = value
            continue
        current = node.get(leaf)
        if not isinstance(current, list):
            current = list(get_path(resolved, ParamPath(path.text, path.keys)))
        if path.index >= len(current):
            raise ConfigError(
                f"{path.text}: index {path.index} out of range ({len(current)} values in the base config)"
            )
        current[path.index] = value
        node[leaf] = current
    return out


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
