"""A rich table of the parameter reference, with a configuration's values beside the defaults."""

from __future__ import annotations

from typing import Any

from rich.markup import escape
from rich.table import Table

from chuteline.config import BUILT_IN
from chuteline.reference import format_value, parameter_table


def params_table(
    values: dict[str, Any] | None = None, origins: dict[str, str] | None = None, title: str = "parameters"
) -> Table:
    """Every parameter: key, unit, allowed range, default (and value, origin), description."""
    t = Table(title=title, show_header=True, header_style="bold", show_lines=False)
    t.add_column("key", no_wrap=True)
    t.add_column("unit")
    t.add_column("allowed")
    t.add_column("default")
    if values is not None:
        t.add_column("value")
        t.add_column("from")
    t.add_column("description and source", ratio=1)
    for r in parameter_table():
        cells = [r.key, r.unit, r.allowed, format_value(r.default)]
        if values is not None:
            cells += [format_value(values.get(r.key)), (origins or {}).get(r.key, BUILT_IN)]
        cells.append(r.description)
        t.add_row(*(escape(c) for c in cells))
    return t


def params_text(values: dict[str, Any] | None = None, origins: dict[str, str] | None = None) -> str:
    """The same rows as plain text, one key per block (for pipes and narrow terminals)."""
    out = []
    for r in parameter_table():
        head = f"{r.key} [{r.unit}]  allowed: {r.allowed}  default: {format_value(r.default)}"
        if values is not None:
            head += f"  value: {format_value(values.get(r.key))} ({(origins or {}).get(r.key, BUILT_IN)})"
        out += [head, f"    {r.description}"]
    return "\n".join(out) + "\n"
