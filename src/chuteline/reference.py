"""The parameter reference, generated from the parameter schema (the pydantic models).

One row per parameter: its dotted key, unit, allowed range, built-in default and description
(which states the source of the default). ``chuteline params`` prints it, with the values of a
given preset or file beside the defaults; ``docs/PARAMETERS.md`` is :func:`parameters_markdown`
written out (``chuteline params --markdown > docs/PARAMETERS.md``). :func:`config_yaml` writes a
resolved configuration as YAML with every key, for ``chuteline show``.
"""

from __future__ import annotations

import json
import re
import typing
from dataclasses import dataclass
from functools import cache
from pathlib import Path
from typing import Any

import annotated_types as at
from pydantic import BaseModel
from pydantic.fields import FieldInfo

from chuteline.config import BUILT_IN, DEFAULTS_BASE, GENERIC_KEYS, Config, preset_text

#: unit of a key from its suffix (docs/PARAMETERS.md, "Units"); longest suffix first
UNIT_SUFFIXES = (
    ("_kg_m3", "kg/m^3"),
    ("_m_s2", "m/s^2"),
    ("_m_s", "m/s"),
    ("_m2", "m^2"),
    ("_Ns", "N s"),
    ("_Pa", "Pa"),
    ("_deg", "deg"),
    ("_kg", "kg"),
    ("_N", "N"),
    ("_m", "m"),
    ("_s", "s"),
)

MARKDOWN_COMMAND = "chuteline params --markdown > docs/PARAMETERS.md"


@dataclass(frozen=True)
class ParamInfo:
    """One parameter of the schema."""

    key: str  #: dotted key, e.g. ``lines.length_m``
    section: str  #: the section it belongs to ("" for top-level keys)
    type: str  #: float, int, str, list of float, or the choices
    unit: str  #: SI unit from the key's suffix; "-" for dimensionless numbers and names
    allowed: str  #: the allowed range or the choices ("any" when unconstrained)
    default: Any  #: the built-in default (JSON-able); None: computed (see the description)
    description: str  #: meaning and the source of the default
    generic: bool  #: may be left out of a file without ``base`` (docs/PARAMETERS.md, "Bases")


def unit_of(key: str) -> str:
    """The unit of a parameter from its name's suffix, or "-" (dimensionless, a count, a name)."""
    name = key.rsplit(".", 1)[-1]
    for suffix, unit in UNIT_SUFFIXES:
        if name.endswith(suffix):
            return unit
    return "-"


def _fmt(x: Any) -> str:
    return f"{x:g}" if isinstance(x, float) else str(x)


def _allowed(info: FieldInfo, annotation: Any) -> str:
    choices = _choices(annotation)
    if choices:
        return " | ".join(choices)
    lo = hi = ""
    for m in info.metadata:
        if isinstance(m, at.Gt):
            lo = f"{_fmt(m.gt)} <"
        elif isinstance(m, at.Ge):
            lo = f"{_fmt(m.ge)} <="
        elif isinstance(m, at.Lt):
            hi = f"< {_fmt(m.lt)}"
        elif isinstance(m, at.Le):
            hi = f"<= {_fmt(m.le)}"
    if not lo and not hi:
        return "any"
    return " ".join(p for p in (lo, "x", hi) if p)


def _choices(annotation: Any) -> list[str]:
    if typing.get_origin(annotation) is typing.Literal:
        return [str(a) for a in typing.get_args(annotation)]
    return []


def _type_name(annotation: Any) -> str:
    if _choices(annotation):
        return "choice"
    origin = typing.get_origin(annotation)
    args = [a for a in typing.get_args(annotation) if a is not type(None)]
    if origin is tuple:
        return f"list of {args[0].__name__}" if args else "list"
    if args and origin is not None:  # X | None
        return _type_name(args[0])
    return getattr(annotation, "__name__", str(annotation))


def _walk(model: type[BaseModel], prefix: str = "") -> list[ParamInfo]:
    rows: list[ParamInfo] = []
    defaults = model().model_dump(mode="json")
    for name, info in model.model_fields.items():
        ann = info.annotation
        key = f"{prefix}{name}"
        if isinstance(ann, type) and issubclass(ann, BaseModel):
            rows += _walk(ann, key + ".")
            continue
        rows.append(
            ParamInfo(
                key=key,
                section=prefix.rstrip("."),
                type=_type_name(ann),
                unit=unit_of(key),
                allowed=_allowed(info, ann),
                default=defaults[name],
                description=" ".join((info.description or "").split()),
                generic=key in GENERIC_KEYS or prefix.split(".")[0] in ("solver", "reduced", "lumped") or not prefix,
            )
        )
    return rows


@cache
def parameter_table() -> tuple[ParamInfo, ...]:
    """Every parameter of :class:`~chuteline.config.Config`, in schema order."""
    return tuple(_walk(Config))


def section_docs() -> dict[str, str]:
    """The first docstring line of each section's parameter model, by section key."""
    out = {"": "The configuration's label."}

    def visit(model: type[BaseModel], prefix: str) -> None:
        for name, info in model.model_fields.items():
            ann = info.annotation
            if isinstance(ann, type) and issubclass(ann, BaseModel):
                out[prefix + name] = (ann.__doc__ or "").strip().splitlines()[0]
                visit(ann, prefix + name + ".")

    visit(Config, "")
    return out


def format_value(value: Any) -> str:
    """A value as a YAML flow scalar or list (JSON, which YAML reads); 4.0e+9 rather than 4000000000.0."""
    if isinstance(value, list):
        return "[" + ", ".join(format_value(v) for v in value) + "]"
    if isinstance(value, float) and value != 0 and (abs(value) >= 1e5 or abs(value) < 1e-3):
        mantissa, exponent = f"{value:.15e}".split("e")
        mantissa = mantissa.rstrip("0")
        return f"{mantissa}{'0' if mantissa.endswith('.') else ''}e{int(exponent):+d}"
    return json.dumps(value)


# ---------------------------------------------------------------- notes written beside values

_KEY_LINE = re.compile(r"^(?P<indent>\s*)(?P<key>[A-Za-z_][A-Za-z0-9_]*)\s*:(?P<rest>.*)$")


def yaml_comments(text: str) -> dict[str, str]:
    """The comment written after each ``key: value`` line of a YAML text, by dotted key.

    Only block-style mappings are read (as the presets are written); a comment is what follows
    the first ``#`` that is outside quotes on the key's line.
    """
    notes: dict[str, str] = {}
    stack: list[tuple[int, str]] = []
    for line in text.splitlines():
        if not line.strip() or line.lstrip().startswith("#"):
            continue
        m = _KEY_LINE.match(line)
        if not m:
            continue
        indent = len(m["indent"].expandtabs())
        while stack and stack[-1][0] >= indent:
            stack.pop()
        key = ".".join([k for _, k in stack] + [m["key"]])
        rest = m["rest"]
        value, comment = _split_comment(rest)
        if not value.strip():
            stack.append((indent, m["key"]))
        if comment:
            notes[key] = comment
    return notes


def _split_comment(rest: str) -> tuple[str, str]:
    quote = ""
    for i, ch in enumerate(rest):
        if quote:
            quote = "" if ch == quote else quote
        elif ch in "'\"":
            quote = ch
        elif ch == "#" and (i == 0 or rest[i - 1].isspace()):
            return rest[:i], rest[i + 1 :].strip()
    return rest, ""


def origin_notes(origin: str) -> dict[str, str]:
    """The comments of the preset or file an origin label (``"preset X"``, ``"file P"``) names."""
    kind, _, name = origin.partition(" ")
    try:
        if kind == "preset":
            return yaml_comments(preset_text(name))
        if kind == "file":
            return yaml_comments(Path(name).read_text())
    except (OSError, UnicodeDecodeError):
        return {}
    return {}


def value_notes(origins: dict[str, str]) -> dict[str, str]:
    """For each key, the comment written beside its value where the value came from."""
    cache: dict[str, dict[str, str]] = {}
    out = {}
    for key, origin in origins.items():
        if origin not in cache:
            cache[origin] = origin_notes(origin)
        if key in cache[origin]:
            out[key] = cache[origin][key]
    return out


# ---------------------------------------------------------------- outputs


def config_yaml(
    cfg: Config, origins: dict[str, str] | None = None, notes: dict[str, str] | None = None, header: str = ""
) -> str:
    """The resolved configuration as YAML with every key, a comment beside each value.

    The comment is the note written beside the value where it came from (``notes``), preceded
    by its origin when ``origins`` is given. The text loads back to the same configuration.
    """
    notes = notes or {}
    lines = [f"# {h}" for h in header.splitlines()]

    def emit(data: dict[str, Any], prefix: str, depth: int) -> None:
        for k, v in data.items():
            key = prefix + k
            pad = "  " * depth
            if isinstance(v, dict):
                lines.append(f"{pad}{k}:")
                emit(v, key + ".", depth + 1)
                continue
            parts = [origins[key]] if origins else []
            if key in notes:
                parts.append(notes[key])
            comment = f"  # {': '.join(parts)}" if parts else ""
            lines.append(f"{pad}{k}: {format_value(v)}{comment}")

    emit(cfg.to_dict(), "", 0)
    return "\n".join(lines) + "\n"


def _md(text: Any) -> str:
    return str(text).replace("|", "\\|")


def parameters_markdown(
    values: dict[str, Any] | None = None, origins: dict[str, str] | None = None, title: str = ""
) -> str:
    """The parameter reference as Markdown (docs/PARAMETERS.md when called without values).

    With ``values`` (dotted key -> value of a resolved config) and ``origins``, each table also
    has the value and where it came from.
    """
    heads = ["key", "unit", "allowed", "default"]
    if values is not None:
        heads += ["value", "from"]
    heads.append("description and source of the default")
    out = [
        f"# {title or 'Parameters'}",
        "",
        "Every parameter of a chuteline configuration: its key (sections as in a YAML file, dotted",
        "for `--set`), unit, allowed range, built-in default, and what it means and where its",
        "default comes from. Generated from the parameter schema by `chuteline params --markdown`;",
        "`chuteline params PRESET_OR_FILE` adds the values of that configuration and where each",
        "came from. The theory behind each parameter is in [MODEL.md](MODEL.md).",
        "",
        "**Units** follow from the key's suffix: `_m` m, `_s` s, `_kg` kg, `_N` N, `_m2` m^2,",
        "`_m_s` m/s, `_m_s2` m/s^2, `_kg_m3` kg/m^3, `_Pa` Pa, `_Ns` N s, `_deg` degrees; a key",
        "without a unit suffix is dimensionless, a count or a name (`-`). Forces are whole-bundle",
        "forces, tape positions are measured from the pilot-chute end (MODEL.md section 1).",
        "",
        "**Bases.** A YAML file names the configuration it starts from with `base: PRESET` or",
        "`base: FILE`; its keys override that base. `base: defaults` starts from the built-in",
        "defaults below: the paper's system without tapes (as calibrated for the paper presets,",
        "docs/CALIBRATION.md), not a generic parachute. A file without `base` must give every",
        "physical parameter itself; the keys marked * in the *key* column may be left out of it",
        "(numerical settings, constants and \"no tapes\"), and then take the built-in default.",
        "`chuteline show FILE --sources` prints every value with where it came from.",
        "",
        "A value of `null` for a default means it is computed (the description says how).",
        "",
    ]
    docs = section_docs()
    rows = parameter_table()
    sections = list(dict.fromkeys(r.section for r in rows))
    for sec in sections:
        out += [f"## {sec or 'name'}", "", docs.get(sec, ""), ""]
        out.append("| " + " | ".join(heads) + " |")
        out.append("|" + "---|" * len(heads))
        for r in (r for r in rows if r.section == sec):
            cells = [
                f"`{r.key}`" + ("" if not r.generic else " *"),
                r.unit,
                _md(r.allowed),
                _md(f"`{format_value(r.default)}`"),
            ]
            if values is not None:
                cells += [
                    _md(f"`{format_value(values.get(r.key))}`"),
                    _md((origins or {}).get(r.key, BUILT_IN)),
                ]
            cells.append(_md(r.description))
            out.append("| " + " | ".join(cells) + " |")
        out.append("")
    out += [
        "Whoever changes a parameter regenerates this page:",
        "",
        "```bash",
        MARKDOWN_COMMAND,
        "```",
        "",
    ]
    return "\n".join(out)


def flat_values(cfg: Config) -> dict[str, Any]:
    """Dotted key -> value of a resolved configuration."""
    out: dict[str, Any] = {}

    def visit(data: dict[str, Any], prefix: str) -> None:
        for k, v in data.items():
            if isinstance(v, dict):
                visit(v, prefix + k + ".")
            else:
                out[prefix + k] = v

    visit(cfg.to_dict(), "")
    return out


__all__ = [
    "DEFAULTS_BASE",
    "MARKDOWN_COMMAND",
    "ParamInfo",
    "config_yaml",
    "flat_values",
    "parameter_table",
    "parameters_markdown",
    "unit_of",
    "value_notes",
    "yaml_comments",
]
