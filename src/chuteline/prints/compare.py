"""A rich table of a comparison: the runs side by side, differences to the first run."""

from __future__ import annotations

import math

from rich.markup import escape
from rich.table import Table

from chuteline.compare import Comparison, format_value


def compare_table(comp: Comparison) -> Table:
    """One row per quantity, one column per run; runs after the first show their difference
    to the first in %, and the inputs in which the runs differ follow the results."""
    t = Table(title="runs compared (differences relative to the first run)", header_style="bold")
    t.add_column("quantity")
    t.add_column("unit")
    for lab in comp.labels:
        t.add_column(escape(lab), justify="right")
    rel = comp.relative_pct()
    inputs_started = False
    for key, row in comp.table.iterrows():
        if row["group"] == "input" and not inputs_started:
            t.add_section()
            inputs_started = True
        cells = [format_value(row[comp.labels[0]])]
        for lab in comp.labels[1:]:
            cell = format_value(row[lab])
            if key in rel.index and math.isfinite(rel.at[key, lab]):
                cell += f" ({rel.at[key, lab]:+.1f} %)"
            cells.append(cell)
        t.add_row(escape(str(row["quantity"])), row["unit"], *(escape(c) for c in cells))
    return t
