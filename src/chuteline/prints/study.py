"""A rich table of a study's results."""

from __future__ import annotations

import json
import math

from rich.table import Table

from chuteline.studies import StudyResult

_COLS = [
    ("label", "case", None),
    ("extraction_time_s", "t_extract [s]", 4),
    ("straightening_dv_m_s", "dv [m/s]", 2),
    ("snatch_load_N", "snatch [N]", 0),
    ("tapes_broken", "broken", None),
    ("stagnation_time_s", "stagnation [s]", 3),
    ("n_pulses", "pulses", None),
    ("mean_pulse_amplitude_N", "mean pulse [N]", 0),
    ("mean_tension_N", "mean T [N]", 0),
]


def _cell(v, d):
    if v is None or (isinstance(v, float) and math.isnan(v)):
        return "-"
    return f"{v:.{d}f}" if d is not None else str(v)


def study_table(res: StudyResult) -> Table:
    """One row per case, the columns every study has, and the findings as a caption."""
    t = Table(
        title=f"{res.name} ({res.model} model)",
        caption=json.dumps({k: v for k, v in res.findings.items() if not isinstance(v, (dict, list))}, default=float),
    )
    for _, head, _d in _COLS:
        t.add_column(head)
    for _, row in res.table.iterrows():
        t.add_row(*[_cell(row.get(k), d) for k, _, d in _COLS])
    return t
