"""What every study shares: running cases with a progress bar, the result rows, the output."""

from __future__ import annotations

import json
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import pandas as pd
from rich.console import Console
from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn

from chuteline.config import Config, apply_overrides, derive, load_raw
from chuteline.errors import ChutelineError
from chuteline.results import SimulationResult
from chuteline.studies.metrics import extraction_metrics


@dataclass(frozen=True)
class Case:
    """One case of a study: an id, its label and its resolved config."""

    case_id: str
    label: str
    config: Config


@dataclass
class StudyResult:
    """A study's table (one row per case), its cases and results, and study-level findings."""

    name: str
    model: str
    table: pd.DataFrame
    cases: list[Case]
    results: list[SimulationResult]
    findings: dict[str, Any] = field(default_factory=dict)
    figures: list[Callable[[Path], Path]] = field(default_factory=list)


def make_cases(
    base: str, model_overrides: Sequence[str], variants: Sequence[tuple[str, str, Mapping[str, Any]]]
) -> list[Case]:
    """Cases from a base preset/file, ``--set`` strings common to all, and (id, label, updates) variants.

    Each variant's updates (dotted path -> value) are applied to the base's mapping with
    :func:`~chuteline.config.derive`, as a file's values are (one strength for every tape).
    """
    raw = apply_overrides(load_raw(base), list(model_overrides))
    return [Case(cid, label, derive(raw, updates)) for cid, label, updates in variants]


def run_cases(
    cases: Sequence[Case], model: str, console: Console | None = None, title: str = "cases", workers: int | None = 1
) -> list[SimulationResult]:
    """Run every case (:func:`~chuteline.models.simulate_many`, time series recorded) with a progress bar.

    ``workers`` processes (1: in this process, None: every core) take the cases ``workers`` at
    a time, so that the bar moves as they finish; the results equal those of ``simulate`` run
    one by one.
    """
    from chuteline.models.batch import available_cores

    console = console or Console(stderr=True)
    n_at_once = available_cores() if workers is None else max(1, workers)
    out: list[SimulationResult] = []
    with Progress(
        TextColumn("[bold]{task.description}"),
        BarColumn(),
        MofNCompleteColumn(),
        TimeElapsedColumn(),
        console=console,
        transient=False,
    ) as prog:
        task = prog.add_task(title, total=len(cases))
        for a in range(0, len(cases), n_at_once):
            group = [c.config for c in cases[a : a + n_at_once]]
            out.extend(simulate_all(group, model, workers=n_at_once, record=True, chunksize=1))
            prog.advance(task, len(group))
    return out


def simulate_all(
    configs: Sequence[Config],
    model: str,
    workers: int | None = 1,
    record: bool = False,
    chunksize: int | None = None,
) -> list[SimulationResult]:
    """:func:`~chuteline.models.simulate_many` on ``workers`` processes (1: this one, None: every core).

    A failed run raises its own error (type and message), as the same run through
    :func:`~chuteline.models.simulate` does: the first failed configuration is run again in
    this process (a run is deterministic), where its error is raised.
    """
    from chuteline.models import RunFailure, simulate, simulate_many

    done = simulate_many(
        list(configs), model, workers=workers, record=record, chunksize=chunksize, progress=False, on_error="keep"
    )
    for cfg, r in zip(configs, done, strict=True):
        if isinstance(r, RunFailure):
            simulate(cfg, model, record=record)
            raise ChutelineError(str(r))  # pragma: no cover - a run that fails once fails again
    return done  # type: ignore[return-value]


def base_row(case: Case, r: SimulationResult) -> dict[str, Any]:
    """The columns every study table has."""
    s = r.summary
    m = extraction_metrics(r)
    return {
        "case": case.case_id,
        "label": case.label,
        "extraction_time_s": s.extraction_time_s,
        "straightening_dv_m_s": s.straightening_dv_m_s,
        "snatch_load_N": s.snatch_load_N,
        "tapes_broken": s.tapes_broken,
        "tapes_total": s.tapes_total,
        "stagnated": s.stagnated,
        "stagnation_time_s": s.stagnation_time_s,
        "peak_inflation_tension_N": s.peak_inflation_tension_N,
        "n_pulses": m.n_pulses,
        "mean_pulse_amplitude_N": m.mean_pulse_amplitude_N,
        "mean_tension_N": m.mean_tension_N,
        "max_loading_rate_N_per_s": m.max_loading_rate_N_per_s,
        "max_loading_rate_time_s": m.max_loading_rate_time_s,
    }


def write_study(res: StudyResult, folder: Path) -> None:
    """Write table.csv, table.parquet, findings.json, cases/<id>.json (rerunnable) and figures."""
    res.table.to_csv(folder / "table.csv", index=False)
    res.table.to_parquet(folder / "table.parquet", index=False)
    (folder / "findings.json").write_text(json.dumps(res.findings, indent=2, default=float))
    cases = folder / "cases"
    cases.mkdir(exist_ok=True)
    for c in res.cases:
        case = {"model": res.model, "config": c.config.to_dict()}
        (cases / f"{c.case_id}.json").write_text(json.dumps(case, indent=1))
    for fig in res.figures:
        fig(folder)
