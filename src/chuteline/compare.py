"""Runs side by side: one table of their summary quantities and the inputs in which they differ.

``compare(results)`` takes results of any models (a reduced and a lumped run of one design,
or two designs on one model) and returns a :class:`Comparison`; ``chuteline compare RUN_DIR
RUN_DIR... --out DIR`` writes it as compare.csv / compare.md and draws the runs' tensions
overlaid (:mod:`chuteline.plots.compare`). Presentation lives in :mod:`chuteline.prints.compare`
and :mod:`chuteline.plots.compare`; this module only gathers numbers.
"""

from __future__ import annotations

import json
import math
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import pandas as pd

from chuteline.errors import ChutelineError
from chuteline.io import load_result
from chuteline.results import SimulationResult

#: (summary attribute, label, unit) of the result rows, in table order
QUANTITIES: tuple[tuple[str, str, str], ...] = (
    ("model", "model", ""),
    ("extraction_time_s", "extraction (line-stretch) time", "s"),
    ("straightening_dv_m_s", "dv at line stretch", "m/s"),
    ("snatch_load_N", "snatch load (bundle)", "N"),
    ("snatch_time_s", "snatch time", "s"),
    ("snatch_load_pilot_end_N", "snatch load, pilot-chute end", "N"),
    ("snatch_load_payload_end_N", "snatch load, payload end", "N"),
    ("snatch_closed_form_N", "snatch, closed form (massless damped spring)", "N"),
    ("peak_inflation_tension_N", "peak inflation tension", "N"),
    ("peak_inflation_time_s", "peak inflation time", "s"),
    ("tapes_broken", "tapes broken", ""),
    ("tapes_total", "tapes", ""),
    ("stagnated", "stagnated", ""),
    ("stagnation_time_s", "stagnation time", "s"),
    ("max_tension_N", "largest bundle tension", "N"),
    ("max_line_tension_N", "largest tension per line", "N"),
    ("max_line_strain", "largest line strain", "1"),
    ("line_strength_margin", "line strength margin", "1"),
)


# ------------------------------------------------------------------ reading a run folder
# The one place that reads a run folder; it gives the same SimulationResult as a simulation.


def read_run(folder: str | Path) -> SimulationResult:
    """Read a run folder: :func:`chuteline.io.load_result` (old names mapped, one-line errors)."""
    return load_result(folder)


# ------------------------------------------------------------------ the comparison


def _flatten(d: Any, prefix: str = "") -> dict[str, Any]:
    if isinstance(d, dict):
        out: dict[str, Any] = {}
        for k, v in d.items():
            out.update(_flatten(v, f"{prefix}{k}."))
        return out
    return {prefix[:-1]: d}


def _input_text(v: Any) -> str:
    return json.dumps(v) if isinstance(v, (list, tuple, dict)) else str(v)


def unique_labels(names: Sequence[str]) -> list[str]:
    """The names, with ``#2``, ``#3``, ... appended to repeats so that every label is unique."""
    seen: dict[str, int] = {}
    out = []
    for n in names:
        seen[n] = seen.get(n, 0) + 1
        out.append(n if seen[n] == 1 else f"{n}#{seen[n]}")
    return out


@dataclass(frozen=True)
class Comparison:
    """Runs side by side.

    Attributes
    ----------
    labels
        One unique label per run (the column names).
    results
        The runs, in the order given.
    table
        One row per quantity (index: the summary key, or ``input:<dotted.path>`` for an input),
        columns ``group`` ("result" or "input"), ``quantity``, ``unit`` and one column per run.
        Result rows are every quantity of :data:`QUANTITIES`; input rows are the configuration
        values that are not the same in every run (all inputs equal: no input rows), their
        ``quantity`` reading ``input: <dotted.path>``.
    """

    labels: tuple[str, ...]
    results: tuple[SimulationResult, ...]
    table: pd.DataFrame

    def relative_pct(self) -> pd.DataFrame:
        """Result rows relative to the first run: 100 (x - x_first) / x_first, %.

        NaN where either value is missing or not a float (counts, flags, the model's name) or
        the first is 0. Columns: the other runs' labels.
        """
        res = self.table[self.table["group"] == "result"]
        ref = self.labels[0]
        out = {}
        for lab in self.labels[1:]:
            col = []
            for key in res.index:
                a, b = res.at[key, lab], res.at[key, ref]
                ok = all(isinstance(v, float) for v in (a, b))  # not counts, flags or names
                col.append(100.0 * (a - b) / b if ok and b and math.isfinite(a) and math.isfinite(b) else math.nan)
            out[lab] = col
        return pd.DataFrame(out, index=res.index)

    def to_markdown(self) -> str:
        """The table as Markdown (results first, then the inputs that differ)."""
        cols = ["quantity", "unit", *self.labels]
        lines = ["| " + " | ".join(cols) + " |", "|" + "---|" * len(cols)]
        for _, row in self.table.iterrows():
            lines.append("| " + " | ".join(format_value(row[c]) for c in cols) + " |")
        return "\n".join(lines) + "\n"


def format_value(v: Any) -> str:
    """A table cell: '-' for a missing value, 4 significant digits for a float, yes/no for a flag."""
    if v is None or (isinstance(v, float) and not math.isfinite(v)):
        return "-"
    if isinstance(v, bool):
        return "yes" if v else "no"
    if isinstance(v, float):
        return f"{v:.4g}" if abs(v) < 1e4 else f"{v:.0f}"
    return str(v)


def compare(results: Sequence[SimulationResult], labels: Sequence[str] | None = None) -> Comparison:
    """Set runs side by side (any mix of models).

    Parameters
    ----------
    results
        Two or more results (``chuteline.models.simulate`` or :func:`read_run`).
    labels
        One label per run; default the configurations' names, made unique.

    Returns
    -------
    Comparison
    """
    results = tuple(results)
    if len(results) < 2:
        raise ChutelineError(f"compare: give at least two runs (got {len(results)})")
    if labels is not None and len(labels) != len(results):
        raise ChutelineError(f"--label: {len(labels)} given for {len(results)} runs (give one per run, or none)")
    labs = unique_labels(list(labels) if labels is not None else [r.config.name for r in results])
    rows: dict[str, dict[str, Any]] = {}
    for key, label, unit in QUANTITIES:
        rows[key] = {"group": "result", "quantity": label, "unit": unit}
        for lab, r in zip(labs, results, strict=True):
            rows[key][lab] = getattr(r.summary, key)
    flat = [_flatten(r.config.to_dict()) for r in results]
    for path in dict.fromkeys(k for f in flat for k in f):
        vals = [_input_text(f.get(path, "-")) for f in flat]
        if len(set(vals)) > 1:
            rows[f"input:{path}"] = {
                "group": "input",
                "quantity": f"input: {path}",
                "unit": "",
                **dict(zip(labs, vals, strict=True)),
            }
    table = pd.DataFrame.from_dict(rows, orient="index")
    return Comparison(labels=tuple(labs), results=results, table=table)


def compare_runs(folders: Sequence[str | Path], labels: Sequence[str] | None = None) -> Comparison:
    """:func:`compare` of run folders; the labels default to the folders' names (made unique)."""
    results = [read_run(f) for f in folders]
    return compare(results, labels if labels is not None else [Path(f).resolve().name for f in folders])


def write_comparison(comp: Comparison, out_dir: str | Path, overwrite: bool = False) -> list[Path]:
    """Write compare.csv, compare.md and compare_tension.png into ``out_dir``, as a whole folder.

    An earlier output in ``out_dir`` needs ``overwrite`` (:class:`~chuteline.io.OutputDir`).
    """
    from chuteline.io import OutputDir
    from chuteline.plots.compare import plot_compare_tension

    names = ["compare.csv", "compare.md", "compare_tension.png"]
    with OutputDir(out_dir, overwrite=overwrite, what="compare") as tmp:
        comp.table.to_csv(tmp / names[0], index_label="key")
        (tmp / names[1]).write_text(comp.to_markdown())
        plot_compare_tension(comp, tmp / names[2])
    return [Path(out_dir) / n for n in names]


__all__ = ["QUANTITIES", "Comparison", "compare", "compare_runs", "read_run", "write_comparison"]
