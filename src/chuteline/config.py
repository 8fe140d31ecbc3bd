"""The full parameter set of a run, loading from YAML/presets/summary.json, and overrides.

A :class:`Config` is built from a preset name (shipped in ``chuteline/presets``), a YAML file,
or a ``summary.json`` written by an earlier run (its ``config`` key), then modified by
``--set dotted.path=value`` overrides (values parsed as YAML). Unknown keys, wrong types and
out-of-range values raise :class:`~chuteline.errors.ConfigError` with one line naming the
field and the allowed range.

The base of a YAML file is explicit. ``base: NAME`` (a preset, or another file, relative to
the file naming it) starts the file from that configuration and the file's keys override it;
``base: defaults`` starts it from the built-in defaults (``chuteline params``). A file with no
``base`` must give every physical parameter itself (sections payload, pilot_chute, lines, pack,
tapes, flight; only the keys in :data:`GENERIC_KEYS` may be left out), so that no value of
another parachute is inherited silently. Numerical settings (solver, reduced, lumped) always
fall back to the built-in defaults. :func:`load_config_sources` says where each value came from.
"""

from __future__ import annotations

import copy
import functools
import json
import re
from collections.abc import Mapping
from dataclasses import dataclass
from importlib import resources
from pathlib import Path
from typing import Any, Literal, TypeVar

import yaml
from pydantic import BaseModel, Field, ValidationError, model_validator

from chuteline._base import Params
from chuteline.errors import ConfigError, quote, validation_message
from chuteline.flight import Flight
from chuteline.line_bundle import LineBundle
from chuteline.pack import Pack
from chuteline.payload import Payload
from chuteline.pilot_chute import PilotChute
from chuteline.tapes import Tapes

T_END_LIMIT_S = 100.0  # the longest run, s (solver.t_end_s's upper bound)


class Solver(Params):
    """Integration settings shared by the models."""

    t_end_s: float = Field(
        3.5,
        gt=0,
        le=T_END_LIMIT_S,
        description="end time, s. Chosen >= 3 x the no-tape extraction time (~1 s) so that a "
        "stagnation can be decided (MODEL.md section 4)",
    )
    rtol: float = Field(1e-8, gt=0, le=1e-2, description="relative tolerance of the reduced model's ODE")
    atol: float = Field(1e-9, gt=0, le=1e-2, description="absolute tolerance of the reduced model's ODE")
    output_dt_s: float = Field(2e-4, gt=0, le=0.1, description="time step of the written time series, s")
    integrator: Literal["dopri5", "scipy"] = Field(
        "dopri5",
        description="reduced model's integrator: 'dopri5' (compiled Dormand-Prince 5(4) with "
        "dense-output event location) or 'scipy' (solve_ivp DOP853, the reference)",
    )


class Reduced(Params):
    """Options of the reduced two-body model."""

    tape_contact: Literal["damper", "impedance", "wave"] = Field(
        "impedance",
        description="load on a tape when the line comes taut at it: 'damper' is the massless "
        "spring-damper's jump c v_rel (the paper's model); 'impedance' adds the impact of a line "
        "with mass, sqrt(EA mu) v_rel, and the pack friction, as the lumped model sees it; "
        "'wave' keeps that impact on the tape load while the tape holds (docs/REDUCED_MODEL.md)",
    )

    release: Literal["absorb", "elastic"] = Field(
        "elastic",
        description="what happens to the line's stored stretch when a tape breaks: 'absorb' counts "
        "the stretch as extracted line and dissipates its elastic energy; 'elastic' returns the "
        "fraction release_energy_returned of it, less the friction work of paying the stretch out, "
        "to the relative motion (docs/REDUCED_MODEL.md)",
    )
    release_energy_returned: float = Field(
        0.2,
        ge=0,
        le=1,
        description="with release 'elastic': the fraction of the stored energy, less the friction work of "
        "paying the stretch out, returned to the relative motion of the bodies; 0.2 fitted to the lumped "
        "model (docs/LUMPED_MODEL.md section 5)",
    )


class Lumped(Params):
    """Options of the lumped-mass line model."""

    n_nodes: int | None = Field(
        None,
        ge=10,
        le=5000,
        description="number of nodes (>= 10); default 122 with tapes, 100 without (paper Table 2)",
    )
    dt_s: float | None = Field(
        None, gt=0, description="time step, s; default from the stability limit of the stiffest segment"
    )
    dt_safety: float = Field(0.7, gt=0, le=1, description="fraction of the stability limit used for the default step")
    output_dt_s: float = Field(1e-3, gt=0, le=0.1, description="time step of the written field, s")
    numerical_damping_ratio: float = Field(
        0.0,
        ge=0,
        le=2,
        description="optional numerical damping, zeta_num: the segments get BA + zeta_num l_seg "
        "sqrt(EA mu) (l_seg = L / (n - 1)), a damping ratio zeta_num added to the chain's highest "
        "mode that vanishes as l_seg -> 0 (MoorDyn's damping-ratio form of BA). Default 0: the "
        "line's own BA only. A value > 0 smooths the dispersive ringing of a lumped line behind a "
        "sudden wave front at the price of accuracy at the front (docs/LUMPED_MODEL.md section 4)",
    )
    ringdown_periods: float = Field(
        2.0,
        gt=0,
        le=100,
        description="length of the snatch's ring-down window after line stretch, in periods "
        "2 pi sqrt(m_red L / EA) of the bulk spring-mass mode (payload against pilot chute + line): "
        "the first snatch peak lies within half a period, two periods hold its rebound. The "
        "summary's energy budget is stated at the window's end (docs/LUMPED_MODEL.md section 6)",
    )
    stop_after_ringdown: bool = Field(
        True,
        description="end the run at the end of the ring-down window (never before the pilot "
        "chute's inflation window) instead of at solver.t_end_s; a run whose line does not "
        "stretch goes on to solver.t_end_s, so a stagnation is still decided. false: always run "
        "to solver.t_end_s",
    )


class Config(Params):
    """Every parameter of a run. Sections mirror the physical parts."""

    name: str = Field("custom", description="a label for the configuration")
    payload: Payload = Field(default_factory=Payload)
    pilot_chute: PilotChute = Field(default_factory=PilotChute)
    lines: LineBundle = Field(default_factory=LineBundle)
    pack: Pack = Field(default_factory=Pack)
    tapes: Tapes = Field(default_factory=Tapes)
    flight: Flight = Field(default_factory=Flight)
    solver: Solver = Field(default_factory=Solver)
    reduced: Reduced = Field(default_factory=Reduced)
    lumped: Lumped = Field(default_factory=Lumped)

    @model_validator(mode="after")
    def _tapes_on_line(self) -> Config:
        L = self.lines.length_m
        for i, p in enumerate(self.tapes.positions_m):
            if not p < L:
                raise ValueError(
                    f"tapes.positions_m[{i}] = {p} m is outside the line: allowed 0 < position < lines.length_m = {L} m"
                )
            if p + self.tapes.slip_m(i) > L:
                raise ValueError(
                    f"tapes.slip_length_m[{i}] = {self.tapes.slip_m(i)} m slides past the line's end: allowed "
                    f"0 to lines.length_m - tapes.positions_m[{i}] = {L - p:.6g} m"
                )
        if self.tapes.positions_m and self.tapes.positions_m[0] <= self.flight.initial_extracted_length_m:
            raise ValueError(
                "tapes.positions_m[0] must be beyond flight.initial_extracted_length_m "
                f"({self.flight.initial_extracted_length_m} m)"
            )
        if not self.flight.initial_extracted_length_m < L:
            raise ValueError(f"flight.initial_extracted_length_m must be < lines.length_m = {L} m")
        return self

    def to_dict(self) -> dict[str, Any]:
        """The resolved parameters as plain JSON-able data (lists, floats)."""
        return json.loads(self.model_dump_json())


# ---------------------------------------------------------------- validating


M = TypeVar("M", bound=BaseModel)


def validated(model: type[M], data: Any, what: str, hint: str, prefix: str | None = None, **fmt: str) -> M:
    """``model`` validated from the mapping ``data``, or a one-line :class:`ConfigError`.

    ``what: hint`` when ``data`` is not a mapping; else the first problem as
    :func:`~chuteline.errors.validation_message` words it, after ``prefix`` (default ``what``).
    Configs, sweep, calibration and optimisation specs are all read through here.
    """
    if not isinstance(data, dict):
        raise ConfigError(f"{what}: {hint}")
    try:
        return model.model_validate(data)
    except ValidationError as err:
        raise ConfigError(validation_message(err, what if prefix is None else prefix, **fmt)) from None


def config_from_dict(data: dict[str, Any]) -> Config:
    """Validate a plain mapping into a :class:`Config`, or raise one-line :class:`ConfigError`."""
    return validated(
        Config, data, "config", "the file must hold a mapping of sections (payload:, lines:, ...)",
        prefix="", unknown="unknown key (not a parameter of chuteline)", root="config",
    )  # fmt: skip


# ---------------------------------------------------------------- deriving a config from a config
#
# One way: derive(base, {"dotted.path": value, ...}), validated as a loaded config is. Dotted
# *strings* ("path=value", the value parsed as YAML) are read only at the command line and in
# spec files (apply_overrides, and the specs' overrides: mappings).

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
    """Parse and check a dotted path (``section.field`` or ``section.field[i]``) against :class:`Config`.

    Parameters
    ----------
    text
        ``section.field`` or ``section.field[i]`` (any depth: ``pilot_chute.cds_peak_m2``);
        ``name`` for the configuration's label.
    where
        Prefix of the error message (the spec field or argument that holds the path).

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


def set_paths(raw: dict[str, Any], resolved: dict[str, Any] | None, values: dict[ParamPath, Any]) -> dict[str, Any]:
    """A copy of the mapping ``raw`` with each path set to its value (not validated: :func:`derive` is).

    Parameters
    ----------
    raw
        The mapping of a preset or file (sections may be missing; defaults then apply), or a
        resolved config's.
    resolved
        The validated ``raw`` as a mapping, or None (then validated here when needed): an
        indexed path takes the whole list from it when ``raw`` holds a single number or
        nothing for it.
    values
        Path -> value (plain Python/YAML data).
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
            if resolved is None:
                resolved = config_from_dict(raw).to_dict()
            current = list(get_path(resolved, ParamPath(path.text, path.keys)))
        if path.index >= len(current):
            raise ConfigError(
                f"{path.text}: index {path.index} out of range ({len(current)} values in the base config)"
            )
        current[path.index] = value
        node[leaf] = current
    return out


def _plain(value: Any) -> Any:
    """A value as plain data: numpy numbers and arrays, tuples as Python numbers and lists."""
    if hasattr(value, "tolist"):  # numpy scalar or array
        return value.tolist()
    if isinstance(value, (list, tuple)):
        return [_plain(v) for v in value]
    return value


def derive(
    base: Config | dict[str, Any],
    updates: Mapping[str, Any],
    *,
    where: str = "parameter",
    resolved: dict[str, Any] | None = None,
) -> Config:
    """A new configuration: ``base`` with ``updates`` applied, validated as a loaded config is.

    ``derive(cfg, {"pack.friction_N": 400.0, "tapes.positions_m[2]": 14.0})``. Every value is
    checked (range, type, unknown keys, the checks across sections), so a derived config is
    as valid as one read from a file; a :class:`Config` is never modified in place.

    Parameters
    ----------
    base
        A :class:`Config` (every value of it is the starting point), or the raw mapping of a
        preset or file (:func:`load_raw`): then the config's own rules apply to the result as
        they do to a file (a single ``tapes.break_strength_N`` is every tape's, a value not
        given takes its default).
    updates
        Dotted path (``section.field``, ``section.field[i]``, ``name``) -> value: numbers,
        lists, strings (numpy numbers and arrays are taken as such).
    where
        Prefix of the error for a path that names no parameter.
    resolved
        With a raw ``base``: its validated mapping, where the caller holds it (an indexed path
        takes its list from it); default: validated here when an indexed path needs it.

    Raises
    ------
    ConfigError
        One line naming the path or field and the allowed range.
    """
    values = {parse_path(k, where): _plain(v) for k, v in updates.items()}
    if isinstance(base, Config):
        data = base.to_dict()
        return config_from_dict(set_paths(data, data, values))
    return config_from_dict(set_paths(base, resolved, values))


# ---------------------------------------------------------------- presets and files


def preset_names() -> list[str]:
    """Names of the presets shipped in the package."""
    files = resources.files("chuteline.presets").iterdir()
    return sorted(f.name[: -len(".yaml")] for f in files if f.name.endswith(".yaml"))


def preset_text(name: str) -> str:
    """The YAML text of a shipped preset (with its comments on each default's source)."""
    if name not in preset_names():
        raise ConfigError(f"unknown preset {name!r}: choose one of {', '.join(preset_names())}")
    return resources.files("chuteline.presets").joinpath(f"{name}.yaml").read_text()


MAX_CONFIG_BYTES = 1_000_000  # a parameter file is a few kB; anything larger is not one
MAX_YAML_DEPTH = 20  # sections nest 3 deep; a deeper file is refused before it is built


class _Loader(yaml.SafeLoader):
    """SafeLoader for parameter files.

    Reads '1e7' and '2E-3' as floats (YAML 1.2 style), not strings; refuses a duplicated key
    in one mapping, an alias of a mapping or list (the "billion laughs" expansion), nesting
    deeper than :data:`MAX_YAML_DEPTH`, and integers of more than 100 digits.
    """

    def compose_node(self, parent, index):  # noqa: ANN001 - PyYAML's signature
        if self.check_event(yaml.AliasEvent):
            event = self.peek_event()
            anchor = event.anchor
            if anchor in self.anchors and not isinstance(self.anchors[anchor], yaml.ScalarNode):
                raise _Refused(f"an alias (*{anchor}) of a section or list is not allowed")
        self._depth = getattr(self, "_depth", 0) + 1
        try:
            if self._depth > MAX_YAML_DEPTH:
                raise _Refused(f"nested deeper than {MAX_YAML_DEPTH} levels")
            return super().compose_node(parent, index)
        finally:
            self._depth -= 1

    def construct_mapping(self, node, deep=False):  # noqa: ANN001 - PyYAML's signature
        seen = set()
        for key_node, _ in node.value:
            key = self.construct_object(key_node, deep=True)
            try:
                dup = key in seen
            except TypeError:  # an unhashable key: let PyYAML say so
                break
            if dup:
                raise _Refused(f"duplicate key {quote(key)} at line {key_node.start_mark.line + 1}")
            seen.add(key)
        return super().construct_mapping(node, deep=deep)

    def construct_yaml_int(self, node):  # noqa: ANN001 - PyYAML's signature
        if len(str(node.value)) > 100:
            raise _Refused(f"an integer of {len(str(node.value))} digits at line {node.start_mark.line + 1}")
        return super().construct_yaml_int(node)


class _Refused(Exception):
    """A YAML construct the loader refuses (message names it)."""


_Loader.add_constructor("tag:yaml.org,2002:int", _Loader.construct_yaml_int)
_Loader.add_implicit_resolver(
    "tag:yaml.org,2002:float",
    re.compile(
        r"""^(?:[-+]?(?:[0-9][0-9_]*)\.[0-9_]*(?:[eE][-+]?[0-9]+)?
        |[-+]?(?:[0-9][0-9_]*)(?:[eE][-+]?[0-9]+)
        |\.[0-9_]+(?:[eE][-+][0-9]+)?
        |[-+]?\.(?:inf|Inf|INF)
        |\.(?:nan|NaN|NAN))$""",
        re.X,
    ),
    list("-+0123456789."),
)


def parse_yaml(text: str, where: str) -> Any:
    """Parse YAML text with :class:`_Loader`; any failure is a one-line :class:`ConfigError`."""
    try:
        return yaml.load(text, Loader=_Loader)  # noqa: S506 - a SafeLoader subclass
    except _Refused as err:
        raise ConfigError(f"{where}: {err}") from None
    except yaml.YAMLError as err:
        mark = getattr(err, "problem_mark", None)
        at = f" at line {mark.line + 1}" if mark is not None else ""
        problem = getattr(err, "problem", None)
        why = f" ({problem})" if problem else ""
        raise ConfigError(f"{where}: not valid YAML{at}{why}"[:300]) from None
    except (RecursionError, ValueError, OverflowError, MemoryError) as err:
        raise ConfigError(f"{where}: cannot be read as YAML ({type(err).__name__})") from None


_parse_yaml = parse_yaml


def read_text_file(path: Path, label: str | None = None, limit: int = MAX_CONFIG_BYTES) -> str:
    """The UTF-8 text of a user's file, or a one-line :class:`ConfigError`.

    Refused: a missing or unreadable file, a folder, more than ``limit`` bytes, bytes that are
    not UTF-8 (a binary file, UTF-16, Latin-1), and NUL characters.
    """
    label = label or str(path)
    try:
        if not path.is_file():
            raise ConfigError(f"{label}: no such file")
        size = path.stat().st_size
        if size > limit:
            raise ConfigError(f"{label}: {size} bytes is too large for a parameter file (limit {limit})")
        raw = path.read_bytes()
    except OSError as err:
        raise ConfigError(f"{label}: cannot be read ({err.strerror})") from None
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError:
        raise ConfigError(f"{label}: not a UTF-8 text file (binary, UTF-16 or Latin-1?)") from None
    if "\x00" in text:
        raise ConfigError(f"{label}: not a text file (holds NUL bytes)")
    return text.removeprefix("\ufeff")


def load_raw(source: str | Path) -> dict[str, Any]:
    """The raw mapping of a preset name, a YAML file, or a run's summary.json, its base applied."""
    return resolve_raw(source)[0]


def check_source_name(source: str | Path) -> str:
    """A preset name or file path as text; a name no file system holds is a one-line error."""
    s = str(source)
    if not s.strip():
        raise ConfigError("config: an empty name is neither a preset nor a file")
    if len(s) > 4096 or "\x00" in s or any(len(part.encode()) > 255 for part in s.split("/")):
        raise ConfigError(f"config {quote(s)}: neither a preset name nor a file path")
    return s


def _read_raw(source: str | Path) -> dict[str, Any]:
    """The raw mapping of one preset name, YAML file, or a run's summary.json (no base applied).

    An empty file, or one holding only comments, is an error (it would silently run the
    built-in defaults).
    """
    s = check_source_name(source)
    try:
        return _load_raw(s, Path(s))
    except OSError as err:  # a path through a file, a folder without permission, ...
        raise ConfigError(f"{quote(s)}: cannot be read ({err.strerror or type(err).__name__})") from None


def _load_raw(s: str, path: Path) -> dict[str, Any]:
    if path.suffix == ".json" or path.name == "summary.json":
        try:
            data = json.loads(read_text_file(path, s), parse_constant=_no_constant)
        except (json.JSONDecodeError, RecursionError, ValueError):
            raise ConfigError(f"{s}: not valid JSON") from None
        if not isinstance(data, dict) or "config" not in data:
            raise ConfigError(f"{s}: a summary.json must hold a 'config' key")
        return data["config"]
    if path.suffix in (".yaml", ".yml") or path.exists():
        data = parse_yaml(read_text_file(path, s), s)
    else:
        data = parse_yaml(preset_text(s), f"preset {s}")
    if data is None:
        raise ConfigError(f"{s}: the file is empty (or holds only comments); give at least one section")
    if not isinstance(data, dict):
        raise ConfigError(f"{s}: the file must hold a mapping of sections (payload:, lines:, ...)")
    return data


def _no_constant(name: str) -> Any:
    raise ValueError(f"{name} is not a number")


def section(root: dict[str, Any], keys: list[str] | tuple[str, ...], label: str, suffix: str = "") -> dict[str, Any]:
    """The nested mapping at ``keys`` in ``root``, creating missing sections.

    Raises ``ConfigError("<label>: <key> is not a section<suffix>")`` where a key on the way
    holds a value instead of a mapping.
    """
    node = root
    for k in keys:
        nxt = node.get(k)
        if nxt is None:
            nxt = node[k] = {}
        if not isinstance(nxt, dict):
            raise ConfigError(f"{label}: {k} is not a section{suffix}")
        node = nxt
    return node


def apply_overrides(data: dict[str, Any], overrides: list[str] | tuple[str, ...]) -> dict[str, Any]:
    """Apply ``dotted.path=value`` overrides (value parsed as YAML) to a raw mapping."""
    out = copy.deepcopy(data)
    for item in overrides:
        if "=" not in item:
            raise ConfigError(f"--set {item!r}: expected dotted.path=value")
        key, _, text = item.partition("=")
        parts = [p for p in key.strip().split(".") if p]
        if not parts:
            raise ConfigError(f"--set {item!r}: empty parameter path")
        value = _parse_yaml(text, f"--set {key}")
        section(out, parts[:-1], f"--set {key}")[parts[-1]] = value
    return out


def load_config(source: str | Path, overrides: list[str] | tuple[str, ...] = ()) -> Config:
    """Load a preset name, YAML file or summary.json, apply overrides, and validate."""
    return config_from_dict(apply_overrides(load_raw(source), overrides))


# ---------------------------------------------------------------- bases and the source of each value

#: the value of ``base`` that starts a file from the built-in defaults
DEFAULTS_BASE = "defaults"
#: where a value came from when neither the preset, the file nor ``--set`` gave it
BUILT_IN = "built-in default"
#: sections that describe the physical system: a file without ``base`` must give their keys
PHYSICAL_SECTIONS = ("payload", "pilot_chute", "lines", "pack", "tapes", "flight")
#: physical keys a file without ``base`` may leave out: constants of nature, neutral zeros,
#: "no tapes", rigid tapes and break tapes (no slip ties)
GENERIC_KEYS = frozenset(
    {
        "flight.g_m_s2",
        "flight.initial_extracted_length_m",
        "payload.cds_m2",
        "pack.mass_kg",
        "pack.friction_law",
        "pack.friction_floor_fraction",
        "tapes.positions_m",
        "tapes.break_strength_N",
        "tapes.stretch_at_break_m",
        "tapes.law",
        "tapes.slip_length_m",
    }
)


def leaf_keys(data: dict[str, Any], prefix: str = "") -> list[str]:
    """Dotted keys of the values (not sections) of a nested mapping, in order."""
    out: list[str] = []
    for k, v in data.items():
        key = f"{prefix}{k}"
        out += leaf_keys(v, key + ".") if isinstance(v, dict) else [key]
    return out


def required_without_base() -> list[str]:
    """The physical keys a file without ``base`` must give (dotted, in schema order)."""
    full = Config().to_dict()
    return [k for k in leaf_keys({s: full[s] for s in PHYSICAL_SECTIONS}) if k not in GENERIC_KEYS]


def _deep_merge(base: dict[str, Any], top: dict[str, Any]) -> dict[str, Any]:
    out = copy.deepcopy(base)
    for k, v in top.items():
        if isinstance(v, dict) and isinstance(out.get(k), dict):
            out[k] = _deep_merge(out[k], v)
        else:
            out[k] = copy.deepcopy(v)
    return out


def _kind(source: str | Path) -> str:
    path = Path(str(source))
    if path.suffix == ".json" or path.name == "summary.json":
        return "summary"
    if path.suffix in (".yaml", ".yml") or path.exists():
        return "file"
    return "preset"


def _base_ref(base: Any, naming: str | Path, kind: str) -> str:
    """Where ``base`` points: a preset name, or a path made relative to the file naming it."""
    if not isinstance(base, str) or not base.strip():
        raise ConfigError(f"{naming}: base: expected a preset name or a file path (got {base!r})")
    base = base.strip()
    looks_like_path = "/" in base or Path(base).suffix in (".yaml", ".yml", ".json")
    if kind == "file" and looks_like_path and not Path(base).is_absolute():
        return str(Path(str(naming)).parent / base)
    return base


def resolve_raw(
    source: str | Path, _chain: tuple[str, ...] = ()
) -> tuple[dict[str, Any], dict[str, str]]:
    """The raw mapping of ``source`` with its base applied, and where each given value came from.

    Returns ``(data, origins)``: ``origins`` maps the dotted key of every value in ``data`` to
    ``"preset NAME"``, ``"file PATH"`` or ``"summary PATH"``. Raises :class:`ConfigError` for a
    base that does not exist, a circular chain of bases, or a file without ``base`` that leaves
    out a physical parameter.
    """
    kind = _kind(check_source_name(source))
    label = f"{kind} {source}"
    ident = str(Path(str(source)).resolve()) if kind != "preset" else f"preset:{source}"
    if ident in _chain:
        raise ConfigError(f"{source}: base: circular chain of bases")
    data = _read_raw(source)
    base = data.pop("base", None) if kind != "summary" else None
    if base is None:
        if kind == "file":
            given = set(leaf_keys(data))
            missing = [k for k in required_without_base() if k not in given]
            if missing:
                more = f" (and {len(missing) - 1} more)" if len(missing) > 1 else ""
                raise ConfigError(
                    f"{source}: no base named and {missing[0]} not given{more}: add 'base: PRESET' "
                    f"(e.g. base: paper-tapes6) or 'base: FILE' to start from another configuration, "
                    f"'base: {DEFAULTS_BASE}' for the built-in defaults, or give every physical parameter"
                )
        merged: dict[str, Any] = {}
        origins: dict[str, str] = {}
    elif base == DEFAULTS_BASE:
        merged, origins = {}, {}
    else:
        merged, origins = resolve_raw(_base_ref(base, source, kind), (*_chain, ident))
    merged = _deep_merge(merged, data)
    origins.update(dict.fromkeys(leaf_keys(data), label))
    return merged, origins


def load_config_sources(
    source: str | Path, overrides: list[str] | tuple[str, ...] = ()
) -> tuple[Config, dict[str, str]]:
    """Like :func:`load_config`, and where every value came from.

    The second item maps every dotted key of the resolved config (in schema order) to
    ``"preset NAME"``, ``"file PATH"``, ``"summary PATH"``, ``"--set"`` or :data:`BUILT_IN`.
    """
    raw, origins = resolve_raw(source)
    data = apply_overrides(raw, overrides)
    for item in overrides:
        key = item.partition("=")[0].strip().strip(".")
        for leaf in leaf_keys(data):
            if leaf == key or leaf.startswith(key + "."):
                origins[leaf] = "--set"
    cfg = config_from_dict(data)
    return cfg, {k: origins.get(k, BUILT_IN) for k in leaf_keys(cfg.to_dict())}
