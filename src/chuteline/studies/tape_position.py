"""Tape-position study (paper Table 5, Fig. 7): the five six-tape layouts G1 to G5 at one strength."""

from __future__ import annotations

import pandas as pd
from rich.console import Console

from chuteline.config import load_config
from chuteline.plots import studies as plots
from chuteline.studies._common import StudyResult, base_row, make_cases, run_cases
from chuteline.studies.metrics import extraction_metrics
from chuteline.studies.paper import paper_tables


def layouts() -> dict[str, list[float]]:
    """The paper's Table 5 layouts, positions from the pilot-chute end, m."""
    return {g["group"]: g["positions_m"] for g in paper_tables()["table5_tape_position"]}


def run(
    base: str = "paper-tapes6",
    model: str = "reduced",
    overrides: list[str] | None = None,
    console: Console | None = None,
    workers: int | None = 1,
) -> StudyResult:
    """Run G1..G5 on ``base`` (its first break strength applies to every tape)."""
    cfg0 = load_config(base, overrides or [])
    fb = cfg0.tapes.break_strength_N[0] if cfg0.tapes.count else 1500.0
    variants = [
        (
            g,
            f"{g} {pos}",
            {"tapes.positions_m": pos, "tapes.break_strength_N": fb, "name": f"tape-position-{g}"},
        )
        for g, pos in layouts().items()
    ]
    cases = make_cases(base, overrides or [], variants)
    results = run_cases(cases, model, console, title=f"tape-position ({model})", workers=workers)
    rows = []
    for c, r in zip(cases, results, strict=True):
        m = extraction_metrics(r)
        rows.append(
            {
                "group": c.case_id,
                "positions_m": list(c.config.tapes.positions_m),
                **base_row(c, r),
                "min_pulse_amplitude_N": m.min_pulse_amplitude_N,
                "max_pulse_amplitude_N": m.max_pulse_amplitude_N,
                "min_spacing_m": min(
                    b - a for a, b in zip(c.config.tapes.positions_m, c.config.tapes.positions_m[1:], strict=False)
                ),
            }
        )
    table = pd.DataFrame(rows)
    findings = {
        "break_strength_N": fb,
        "snatch_spread_N": float(table.snatch_load_N.max() - table.snatch_load_N.min()),
        "extraction_time_spread_s": float(table.extraction_time_s.max() - table.extraction_time_s.min()),
    }
    res = StudyResult("tape-position", model, table, cases, results, findings)
    res.figures = [lambda d: plots.tape_position_figure(res, d)]
    return res
