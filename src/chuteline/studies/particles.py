"""Particle-force study (paper Fig. 9 and 10): node tensions of the lumped-mass field.

Needs a field model (``--model lumped``). For paper-notape and paper-tapes6 (or ``--base`` with
and without its tapes) it tabulates, for the nodes nearest s = 0.0, 0.1, ..., 1.0, the peak
tension during extraction and after line stretch with their times; and the loading at the
tapes: the largest dT/dt during extraction at the nodes nearest each tape, against the largest
dT/dt at the other nodes (paper conclusion 3; the paper's fold bends have no counterpart: no
stowage geometry acts in the lumped model, docs/LUMPED_MODEL.md section 2).
"""

from __future__ import annotations

from functools import partial
from pathlib import Path

import numpy as np
import pandas as pd
import xarray as xr
from numpy.typing import ArrayLike
from rich.console import Console

from chuteline.errors import ConfigError
from chuteline.results import SimulationResult
from chuteline.studies._common import Case, StudyResult, make_cases, run_cases
from chuteline.studies.metrics import extraction_window_end_s
from chuteline.tapes import tape_s_norm

S_TARGETS = tuple(round(0.1 * k, 1) for k in range(11))


def _fields(r: SimulationResult) -> xr.Dataset:
    if not r.has_fields:
        raise ConfigError("study particles needs a field result (--model lumped)")
    return r.fields


def _nearest(s_grid: np.ndarray, targets: ArrayLike) -> np.ndarray:
    return np.unique(np.abs(s_grid[None, :] - np.asarray(targets)[:, None]).argmin(axis=1))


def node_rows(case: Case, r: SimulationResult) -> list[dict]:
    """Peak tension of the nodes nearest s_norm = 0.0 ... 1.0, during extraction and after stretch."""
    f = _fields(r)
    t, s, T = f["time"].values, f["s_norm"].values, f["tension_N"].values
    t_x = extraction_window_end_s(r)
    during, after = t <= t_x, t > t_x
    rows = []
    for st in S_TARGETS:
        j = int(np.abs(s - st).argmin())
        row = {"case": case.case_id, "s_norm_target": st, "s_norm_node": float(s[j])}
        for name, w in (("extraction", during), ("after_stretch", after)):
            if w.any():
                i = int(np.nanargmax(T[w, j]))
                row[f"peak_{name}_N"] = float(T[w, j][i])
                row[f"peak_{name}_time_s"] = float(t[w][i])
            else:
                row[f"peak_{name}_N"] = row[f"peak_{name}_time_s"] = None
        rows.append(row)
    return rows


def loading_findings(r: SimulationResult) -> dict:
    """Largest dT/dt during extraction at the tapes and elsewhere; the nearest tape's peak."""
    f, cfg = _fields(r), r.config
    t, s = f["time"].values, f["s_norm"].values
    T, dT = f["tension_N"].values, f["dT_dt_N_per_s"].values
    w = t <= extraction_window_end_s(r)
    tapes = (
        _nearest(s, tape_s_norm(np.array(cfg.tapes.positions_m), cfg.lines.length_m))
        if cfg.tapes.count
        else np.array([], dtype=int)
    )
    other = np.setdiff1d(np.arange(len(s)), tapes)

    def peak(nodes, arr):
        if len(nodes) == 0:
            return None
        with np.errstate(all="ignore"):
            v = np.nanmax(arr[w][:, nodes]) if np.isfinite(arr[w][:, nodes]).any() else None
        return None if v is None else float(v)

    out = {
        "max_dT_dt_elsewhere_N_per_s": peak(other, dT),
    }
    if cfg.tapes.count:
        j = int(_nearest(s, np.atleast_1d(tape_s_norm(cfg.tapes.positions_m[0], cfg.lines.length_m)))[0])
        i = int(np.nanargmax(np.where(w, T[:, j], -np.inf)))
        out.update(
            {
                "max_dT_dt_at_tapes_N_per_s": peak(tapes, dT),
                "nearest_tape_peak_time_s": float(t[i]),
                "nearest_tape_peak_N": float(T[i, j]),
            }
        )
    s_sum = r.summary
    if s_sum.snatch_load_payload_end_N and s_sum.snatch_load_pilot_end_N:
        a, b = s_sum.snatch_load_payload_end_N, s_sum.snatch_load_pilot_end_N
        out["end_to_end_difference_pct"] = 100 * abs(a - b) / max(a, b)
    return out


def run(
    base: str = "paper-tapes6",
    model: str = "lumped",
    overrides: list[str] | None = None,
    console: Console | None = None,
    workers: int | None = 1,
) -> StudyResult:
    """Run ``base`` without and with its tapes on a field model (``Capabilities.has_field``)."""
    from chuteline.models import available_models, get_model

    if not get_model(model).capabilities.has_field:
        fields = " or ".join(f"--model {m}" for m in available_models(has_field=True))
        raise ConfigError(f"study particles: --model {model} gives no field; use {fields}")
    cases = make_cases(
        base,
        overrides or [],
        [
            (
                "no-tapes",
                "no tapes",
                {"tapes.positions_m": [], "tapes.break_strength_N": [], "name": "particles-no-tapes"},
            ),
            ("tapes", "with tapes", {"name": "particles-tapes"}),
        ],
    )
    if cases[1].config.tapes.count == 0:
        cases = cases[:1]
    results = run_cases(cases, model, console, title=f"particles ({model})", workers=workers)
    if not all(r.has_fields for r in results):
        raise ConfigError(f"study particles: model {model!r} returned a result without a field")
    rows = [row for c, r in zip(cases, results, strict=True) for row in node_rows(c, r)]
    findings = {c.case_id: loading_findings(r) for c, r in zip(cases, results, strict=True)}
    for c, r in zip(cases, results, strict=True):
        s = r.summary
        findings[c.case_id].update(
            {
                "extraction_time_s": s.extraction_time_s,
                "snatch_load_N": s.snatch_load_N,
                "snatch_time_s": s.snatch_time_s,
            }
        )
    res = StudyResult("particles", model, pd.DataFrame(rows), cases, results, findings)
    res.figures = [partial(_figure, c, r) for c, r in zip(cases, results, strict=True)]
    return res


def _figure(case: Case, r: SimulationResult, folder: Path) -> Path:
    """particles_<case>.png (paper Fig. 9/10)."""
    from chuteline.plots.particles import plot_particles

    return plot_particles(r, folder / f"particles_{case.case_id}.png")
