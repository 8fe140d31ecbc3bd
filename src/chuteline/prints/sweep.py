"""Rich tables of a sweep's statistics (the numbers behind tornado.png)."""

from __future__ import annotations

import math
from typing import Any

from rich.markup import escape
from rich.table import Table


def _n(v: Any, fmt: str) -> str:
    return "-" if v is None or (isinstance(v, float) and not math.isfinite(v)) else format(v, fmt)


def sensitivity_table(stats: dict[str, Any]) -> Table | None:
    """One row per Monte Carlo input, largest swing first; None when the sweep has no such input."""
    sens = stats.get("sensitivity")
    if not sens or not sens.get("rows"):
        return None
    rel = " (relative to each grid point's median)" if sens.get("relative_to_grid_point_median") else ""
    t = Table(title=f"sensitivity of the snatch load to the Monte Carlo inputs{rel}")
    for col in ("input", "n", "Spearman rho [95 % interval]", "P50, input low 20 % [N]", "P50, input high 20 % [N]",
                "swing [N]"):  # fmt: skip
        t.add_column(escape(col), justify="left" if col == "input" else "right")
    for r in sens["rows"]:
        rho = f"{_n(r['rho'], '+.2f')} [{_n(r['rho_ci95_low'], '+.2f')}, {_n(r['rho_ci95_high'], '+.2f')}]"
        t.add_row(
            escape(r["input"]), str(r["n"]), escape(rho), _n(r["P50_low"], ".0f"), _n(r["P50_high"], ".0f"),
            _n(r["swing"], "+.0f"),
        )  # fmt: skip
    return t
