"""The model contract (:class:`Model`), the registry of models by name, the fingerprint of their source.

A model is any object with a ``name``, its :class:`Capabilities` and a
``simulate(config, *, record=True)`` that returns a :class:`~chuteline.results.SimulationResult`
(docs/ARCHITECTURE.md, "To add a model", states the rules). :func:`register_model` puts it in
the table that :func:`chuteline.models.simulate`, ``simulate_many``, the CLI's ``--model``, the
studies, sweeps, calibration and the report look names up in; nothing else names a model.

:func:`source_files` finds the modules a model's physics runs: the module that defines the
model and, transitively, every ``chuteline`` module imported at the top level of those
modules (a model's kernels, the bundle, pack, pilot chute, tapes, flight, the summary code).
:func:`source_fingerprint` hashes their bytes, so that a cache of solver output (the
surrogate's training data) is invalidated by any change of the physics it came from.
"""

from __future__ import annotations

import ast
import hashlib
import importlib.util
import inspect
import sys
from collections.abc import Iterable
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Protocol, runtime_checkable

from chuteline.errors import ConfigError

if TYPE_CHECKING:
    from chuteline.config import Config
    from chuteline.results import SimulationResult

#: the name that :func:`chuteline.models.simulate` resolves to a registered model by adequacy
AUTO = "auto"
_PACKAGE = "chuteline"


@dataclass(frozen=True)
class Capabilities:
    """What a model's results hold, for the code that chooses models by what they can do.

    Attributes
    ----------
    has_field
        Its results carry a field on (time, s_norm) (``result.fields``, ``fields.nc``): the
        particle study, the report's field sections and the surrogate's targets need one.
    summary_only
        ``record=False`` skips its time series and is faster; False: the model always keeps
        its series (its summary is read from them), whatever ``record`` says.
    dense_output
        Its results' :attr:`~chuteline.results.SimulationResult.solution` is its own continuous
        solution, exact between output steps and present with ``record=False`` (``solution(times)
        -> dict`` of its time series, ``switch_times_s`` where its state may jump, ``t_final_s``):
        calibration samples a measured trace's times from it instead of the written series.
    tape_laws
        The tie laws (``tapes.law``, :data:`chuteline.tapes.LAW_CODES`) it models;
        :func:`check_tape_laws` refuses a configuration with any other.
    """

    has_field: bool = False
    summary_only: bool = False
    dense_output: bool = False
    tape_laws: tuple[str, ...] = ("break",)


@runtime_checkable
class Model(Protocol):
    """A simulation model, as :func:`register_model` takes it.

    ``simulate`` runs one configuration and returns a result whose summary's ``model`` is the
    model's ``name``; ``record=False`` may drop the time series (and field) but not change the
    summary. It raises :class:`~chuteline.errors.ConfigError` or
    :class:`~chuteline.errors.SimulationError` (one line) on input it cannot run.
    """

    name: str
    capabilities: Capabilities

    def simulate(self, config: Config, *, record: bool = True) -> SimulationResult: ...


_MODELS: dict[str, Model] = {}


def register_model(model: Model, *, replace: bool = False) -> Model:
    """Add ``model`` to the registry under ``model.name``; returns it (usable as a decorator on an instance).

    Raises ValueError if it does not meet :class:`Model`, if its name is empty, ``"auto"`` or
    not a plain word (letters, digits, '-', '_'), or if the name is taken and ``replace`` is False.
    """
    if not isinstance(model, Model) or not isinstance(model.capabilities, Capabilities):
        raise ValueError(f"register_model: {model!r} lacks name, capabilities (Capabilities) or simulate()")
    name = model.name
    if not isinstance(name, str) or not name or name == AUTO or not name.replace("-", "").replace("_", "").isalnum():
        raise ValueError(f"register_model: bad model name {name!r} (a plain word, not {AUTO!r})")
    if name in _MODELS and not replace and _MODELS[name] is not model:
        raise ValueError(f"register_model: a model named {name!r} is registered already")
    _MODELS[name] = model
    return model


def unregister_model(name: str) -> None:
    """Remove a registered model (no error if it is not there)."""
    _MODELS.pop(name, None)


def available_models(*, auto: bool = False, has_field: bool | None = None) -> tuple[str, ...]:
    """Names of the registered models, in registration order; ``auto=True`` appends ``"auto"``.

    ``has_field`` keeps only the models whose :attr:`Capabilities.has_field` is that value.
    """
    names = tuple(n for n, m in _MODELS.items() if has_field is None or m.capabilities.has_field == has_field)
    return (*names, AUTO) if auto and has_field is None else names


def check_model_name(name: object, option: str = "--model", *, auto: bool = True) -> str:
    """``name`` if it is a registered model (or ``"auto"`` where allowed), else :class:`ConfigError`.

    The message is one line naming ``option`` and the allowed names.
    """
    allowed = available_models(auto=auto)
    if not isinstance(name, str) or name not in allowed:
        raise ConfigError(f"{option}: unknown model {name!r}; choose one of {', '.join(allowed)}")
    return name


def get_model(name: str, option: str = "--model") -> Model:
    """The registered model called ``name``; :class:`ConfigError` (naming ``option``) if none is."""
    check_model_name(name, option, auto=False)
    return _MODELS[name]


def check_tape_laws(model: Model, config: Config) -> None:
    """:class:`ConfigError` naming ``tapes.law`` when ``config`` has a tie law ``model`` does not model."""
    laws = model.capabilities.tape_laws
    for i, item in enumerate(config.tapes.items):
        if item.law not in laws:
            others = [n for n, m in _MODELS.items() if item.law in m.capabilities.tape_laws]
            where = f"; models that do: {', '.join(others)}" if others else ""
            raise ConfigError(
                f"tapes.law[{i}] = {item.law!r}: the {model.name} model does not model this law; "
                f"allowed with it: {', '.join(laws)}{where}"
            )


# ---------------------------------------------------------------- the source fingerprint


def _module_file(module: str) -> Path | None:
    try:
        spec = importlib.util.find_spec(module)
    except (ImportError, ValueError):
        return None
    if spec is None or not spec.origin or not spec.origin.endswith(".py"):
        return None
    return Path(spec.origin)


def _is_type_checking(test: ast.expr) -> bool:
    return (isinstance(test, ast.Name) and test.id == "TYPE_CHECKING") or (
        isinstance(test, ast.Attribute) and test.attr == "TYPE_CHECKING"
    )


def _top_level_imports(path: Path) -> set[str]:
    """The ``chuteline`` modules a module imports at its top level (also inside top-level if / try)."""
    found: set[str] = set()
    stack = list(ast.parse(path.read_bytes()).body)
    while stack:
        node = stack.pop()
        if isinstance(node, ast.Import):
            found.update(a.name for a in node.names if a.name.split(".")[0] == _PACKAGE)
        elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
            if node.module.split(".")[0] == _PACKAGE:
                found.add(node.module)
                found.update(f"{node.module}.{a.name}" for a in node.names if _module_file(f"{node.module}.{a.name}"))
        elif isinstance(node, ast.If) and _is_type_checking(node.test):
            stack += node.orelse  # imports for annotations only run no code
        elif isinstance(node, (ast.If, ast.Try)):
            stack += [*node.body, *node.orelse]
            stack += [s for h in getattr(node, "handlers", []) for s in h.body]
            stack += getattr(node, "finalbody", [])
    parents = {".".join(m.split(".")[:i]) for m in found for i in range(1, m.count(".") + 1)}
    return found | parents


def _defining_module(model: Model) -> str:
    module = inspect.getmodule(type(model)) if not inspect.ismodule(model) else model
    return module.__name__ if module is not None else type(model).__module__


def source_files(names: Iterable[str] | None = None) -> list[Path]:
    """The source files the physics of the named models (default: all registered) runs, sorted.

    The module defining each model, and every ``chuteline`` module in the transitive closure
    of the top-level imports from it.
    """
    chosen = available_models() if names is None else tuple(names)
    todo: list[str] = [_defining_module(get_model(n, "model")) for n in chosen]
    seen: dict[str, Path] = {}
    while todo:
        mod = todo.pop()
        if mod in seen:
            continue
        path = _module_file(mod)
        if path is None and mod in sys.modules:  # e.g. a model defined in __main__
            path = Path(getattr(sys.modules[mod], "__file__", "") or "")
        if path is None or not path.is_file():
            continue
        seen[mod] = path
        todo += sorted(_top_level_imports(path))
    return sorted(set(seen.values()))


def source_fingerprint(names: Iterable[str] | None = None) -> str:
    """A 10-hex-digit hash of :func:`source_files` (each file's package-relative name and bytes)."""
    h = hashlib.sha1()
    for path in source_files(names):
        parts = path.parts
        root = max((i for i, p in enumerate(parts[:-1]) if p == _PACKAGE), default=len(parts) - 1)
        rel = "/".join(parts[root:])
        h.update(rel.encode() + b"\0" + path.read_bytes() + b"\0")
    return h.hexdigest()[:10]
