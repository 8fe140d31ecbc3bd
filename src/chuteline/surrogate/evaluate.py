r"""Evaluation on held-out data: the paper's Table 4 metrics and RMS field errors.

Every metric but the inflation and fracture rows is read off a field on the solver's (t, s)
grid by the *same* function for the solver's field and for the surrogate's field (queried on
that grid), so the comparison is like for like (paper eq. 19: relative error = |surrogate -
reference| / |reference| x 100 %); those two rows compare the solver's own record at its time
step with the surrogate's field on a fine time grid (:data:`RECORDED_ROWS`):

``peak_inflation_tension``
    The pilot chute's own inflation peak, as the run's summary defines it
    (``Summary.peak_inflation_tension_N``): the largest tension at the pilot-chute end
    (s = 1) over the inflation window [0, t_f + 3 sigma] (:func:`chuteline.pilot_chute.inflation_window_s`;
    MODEL.md section 1) up to the first tape's reach (from then on the tension there is that
    tape's load, the fracture row's). The reference is the solver's own record of it at its
    time step; the surrogate's is the largest T(t, 1) of its field on a 0.05 ms grid
    (:data:`FRACTURE_FINE_DT_S`) up to the first reach of the events it is given (each field's
    own, as for the extraction time; the inflation window's end is the same). Where the
    records do not carry the solver's value, both read the output-step read-off below, and
    ``inflation_definition`` says which was used.
``peak_inflation_tension_output_step`` (the row's definition before the solver's record)
    :math:`\max_t T(t, s = 1)` of the field (1 ms output) over the whole inflation window, by
    the same function for both fields; kept beside the row with its relative error
    (``inflation_output_step``). Where a tape is reached inside the window it reads that tape's
    load pulse, aliased by the output step as the fracture read-off is.
``mean_tension_at_tape_fracture``
    For each tape that broke in the reference run, the largest tension of the line on its loaded
    side just above it (s_tape < s <= s_tape + 0.05, about 1.2 m) from its reach to 5 ms after
    its release (:data:`chuteline.tapes.LOAD_BAND_S_NORM`, :data:`~chuteline.tapes.LOAD_WINDOW_AFTER_S`);
    the mean over those tapes. The reference is the solver's own record of it at its time step
    (``TapeEvent.peak_tension_above_N``: the segments whose lower node lies in the band, every
    step), which no output step aliases; the surrogate's is the largest T of its field on the
    grid's nodes in the band, on a 0.05 ms grid (:data:`FRACTURE_FINE_DT_S`) over the same
    window of the reference run's events. Where the records do not carry the solver's band
    peak (a data cache made before it was recorded), both read the output-step read-off below,
    and ``fracture_definition`` in the configuration's entry says which was used.
``mean_tension_at_tape_fracture_output_step`` (the row's definition before the band peak)
    The largest T of the field (1 ms output) in the same band over [t_reach - 2 ms, t_break +
    5 ms], by the same function for both fields; kept beside the row, with its relative error
    (``fracture_output_step``). It aliases: on a stiff bundle the load pulse of a tape that breaks
    within a millisecond of its reach is shorter than the output step, and the 1 ms field
    catches it at a random phase (docs/dev/surrogate_0.1.0.md, "The tape loads"). (The node
    *at* the tape carries the mean of a loaded and a stowed segment, and a tape that breaks on
    contact is seen only as the release pulse passing the next nodes in the 1 ms output: hence
    a band, not a node.)
``extraction_time``
    The first time alpha at the lowest free node (grid index 1, the last to leave the pack)
    reaches 0.5, linearly interpolated between output steps.
``dv``
    At that field's own extraction time: payload speed minus pilot-chute speed along the line,
    :math:`\Delta v = -v_y(t_e, 0) + v_y(t_e, 1)` (vertical fall, y up; MODEL.md section 1).
``peak_snatch_load``
    :math:`\max T` over all s and t >= t_e - 10 ms (that field's own t_e).

Field errors: RMS of T (N, and in % of the reference snatch load), alpha and v_y over the
held-out points: all grid points of the held-out configurations (tape models), or the held-out
grid points of the single configuration (``paper-a``; its Table 4 metrics are read off the full
grid, most of whose points it was trained on: say so beside the numbers).

Also the RMS of T against the reference smoothed by a 5-step x 3-node box (``rms_T_vs_smoothed_N``)
and the solver's own RMS difference to that smoothed field (``rms_T_solver_sub_resolution_N``):
the lumped field carries node-scale waves (segment period ~0.4 ms) that the 1 ms output aliases
into point-to-point noise no smooth surrogate can predict, so the latter is a floor.

Each metric is given with and without the max() correction, with the correction's report.
"""

from __future__ import annotations

import json
import math
from collections.abc import Callable
from pathlib import Path
from typing import Any, NamedTuple

import numpy as np

from chuteline.errors import ChutelineError
from chuteline.pilot_chute import inflation_time_s, inflation_window_s
from chuteline.results import finite_json
from chuteline.surrogate import dataset as ds
from chuteline.surrogate.results import EvaluationResult
from chuteline.tapes import LOAD_BAND_S_NORM, LOAD_WINDOW_AFTER_S, tape_s_norm

METRICS = (
    "peak_inflation_tension_N",
    "mean_tension_at_tape_fracture_N",
    "peak_snatch_load_N",
    "extraction_time_s",
    "straightening_dv_m_s",
)
#: Paper Table 4 relative errors, % (copied from the paper; fracture, time, dv are "< 1.0").
PAPER_TABLE4_PCT = {
    "peak_inflation_tension_N": 0.5,
    "mean_tension_at_tape_fracture_N": 1.0,
    "peak_snatch_load_N": 0.4,
    "extraction_time_s": 1.0,
    "straightening_dv_m_s": 1.0,
}


#: Box (output steps, nodes) of the smoothed reference: the part of the solver field a smooth
#: surrogate can resolve. The solver's own RMS difference to it is the sub-resolution content
#: (node-scale waves of ~0.4 ms period, aliased by the 1 ms output), a floor for any smooth fit.
SMOOTH_BOX = (5, 3)
#: The loaded side of a tape read for its fracture tension: s_tape < s <= s_tape + this.
FRACTURE_BAND_S_NORM = LOAD_BAND_S_NORM
#: ... and times up to this after the release, s (the release pulse passing).
FRACTURE_AFTER_S = LOAD_WINDOW_AFTER_S
#: ... and, in the output-step read-off, from this before the reach, s.
FRACTURE_BEFORE_S = 2e-3
#: Time step of the surrogate's fracture read-off over each tape's band and window, s.
FRACTURE_FINE_DT_S = 5e-5


def _crossing(t: np.ndarray, y: np.ndarray, level: float) -> float | None:
    """First time y reaches ``level`` (linear interpolation), or None."""
    above = np.nonzero(y >= level)[0]
    if above.size == 0:
        return None
    k = int(above[0])
    if k == 0:
        return float(t[0])
    y0, y1 = float(y[k - 1]), float(y[k])
    return float(t[k - 1] + (level - y0) / (y1 - y0) * (t[k] - t[k - 1]))


def field_metrics(
    t: np.ndarray,
    s: np.ndarray,
    T: np.ndarray,
    alpha: np.ndarray,
    v_y: np.ndarray,
    rec: ds.ConfigRecord,
) -> dict[str, float | None]:
    """The Table 4 quantities read off one field (see the module docstring)."""
    cfg = rec.config
    t_f = inflation_time_s(cfg.pilot_chute, cfg.flight.v0_m_s)
    lo, hi = inflation_window_s(cfg.pilot_chute, t_f)
    win = (t >= lo) & (t <= hi)
    out: dict[str, float | None] = {"peak_inflation_tension_N": float(T[win, -1].max())}
    fr = []
    order = np.argsort(cfg.tapes.positions_m)
    for k, j in enumerate(order):
        tr, tb = rec.events.t_reach_s[k], rec.events.t_break_s[k]
        if tr is None or tb is None:
            continue
        st = float(tape_s_norm(cfg.tapes.positions_m[j], cfg.lines.length_m))
        band = (s > st + 1e-9) & (s <= st + FRACTURE_BAND_S_NORM)
        w = (t >= tr - FRACTURE_BEFORE_S) & (t <= tb + FRACTURE_AFTER_S)
        if w.any() and band.any():
            fr.append(float(T[np.ix_(w, band)].max()))
    out["mean_tension_at_tape_fracture_N"] = float(np.mean(fr)) if fr else None
    t_e = _crossing(t, alpha[:, 1], 0.5)
    out["extraction_time_s"] = t_e
    if t_e is None:
        out["straightening_dv_m_s"] = None
        out["peak_snatch_load_N"] = None
    else:
        out["straightening_dv_m_s"] = float(-np.interp(t_e, t, v_y[:, 0]) + np.interp(t_e, t, v_y[:, -1]))
        after = t >= t_e - 0.01
        out["peak_snatch_load_N"] = float(T[after].max()) if after.any() else None
    return out


def _broken_tapes(rec: ds.ConfigRecord) -> list[dict[str, Any]]:
    """The reference run's broken tapes in position order (its summary's entries, with s_tape)."""
    cfg = rec.config
    tapes = sorted((rec.summary or {}).get("tapes") or [], key=lambda e: e["position_m"])
    out = []
    for k, e in enumerate(tapes):
        tr, tb = rec.events.t_reach_s[k], rec.events.t_break_s[k]
        if tr is None or tb is None:
            continue
        release = e.get("t_release_s")
        out.append(
            {
                **e,
                "t_reach_s": tr,
                "t_release_s": tb if release is None else release,
                "s_tape": float(tape_s_norm(e["position_m"], cfg.lines.length_m)),
            }
        )
    return out


def recorded_fracture_N(rec: ds.ConfigRecord) -> float | None:
    """The mean of the solver's recorded band peaks over the broken tapes (the row's reference),
    or None where the record does not carry one for every broken tape (or none broke)."""
    peaks = [e.get("peak_tension_above_N") for e in _broken_tapes(rec)]
    if not peaks or any(v is None for v in peaks):
        return None
    return float(np.mean(peaks))


def fine_fracture_N(sur: Any, rec: ds.ConfigRecord, events: Any, correction: bool) -> float | None:
    """The surrogate's fracture read-off: per broken tape of the reference run, the largest T on
    the grid's nodes in its band over [t_reach, t_release + 5 ms] (the reference's events) on a
    :data:`FRACTURE_FINE_DT_S` grid (up to the model's t_max); the mean over those tapes."""
    vals = []
    for e in _broken_tapes(rec):
        st = e["s_tape"]
        band = rec.s[(rec.s > st + 1e-9) & (rec.s <= st + FRACTURE_BAND_S_NORM)]
        t1 = min(e["t_release_s"] + FRACTURE_AFTER_S, sur.t_max_s)
        if band.size == 0 or t1 < e["t_reach_s"]:
            continue
        n = int(math.floor((t1 - e["t_reach_s"]) / FRACTURE_FINE_DT_S + 1e-9)) + 1
        t = e["t_reach_s"] + FRACTURE_FINE_DT_S * np.arange(n)
        p = sur.predict_grid(rec.config, t, band, events=events, allow_extrapolation=True, correction=correction)
        vals.append(float(p["tension_N"].max()))
    return float(np.mean(vals)) if vals else None


def inflation_window_end_s(rec: ds.ConfigRecord, events: Any = None) -> float:
    """End of the pilot chute's own inflation peak's window, s: the inflation window's end or the
    first tape reach of ``events`` (default: the reference run's), whichever comes first."""
    cfg = rec.config
    _, hi = inflation_window_s(cfg.pilot_chute, inflation_time_s(cfg.pilot_chute, cfg.flight.v0_m_s))
    reach = [t for t in (rec.events if events is None else events).t_reach_s if t is not None]
    return float(min([hi, *reach]))


def recorded_inflation_N(rec: ds.ConfigRecord) -> float | None:
    """The solver's own peak inflation tension (its summary's, at its time step), or None."""
    v = (rec.summary or {}).get("peak_inflation_tension_N")
    return None if v is None else float(v)


def fine_inflation_N(sur: Any, rec: ds.ConfigRecord, events: Any, correction: bool) -> float:
    """The surrogate's inflation read-off: the largest T(t, s = 1) of its field on a
    :data:`FRACTURE_FINE_DT_S` grid over [0, :func:`inflation_window_end_s`] of the events it is
    given (its own picture of the first reach, as each field's t_e is its own; up to the model's t_max)."""
    t1 = min(inflation_window_end_s(rec, events), sur.t_max_s)
    t = FRACTURE_FINE_DT_S * np.arange(int(math.floor(t1 / FRACTURE_FINE_DT_S + 1e-9)) + 1)
    p = sur.predict_grid(rec.config, t, np.array([1.0]), events=events, allow_extrapolation=True, correction=correction)
    return float(p["tension_N"].max())


class RecordedRow(NamedTuple):
    """A row read off the solver's own record, and how."""

    output_step: str  # the key of its output-step read-off in each configuration's block
    definition_key: str  # the key naming the definition used, in each configuration's entry
    definition: str  # that name where the solver's record was read ("output step" otherwise)
    recorded: Callable[[ds.ConfigRecord], float | None]  # the solver's record (None: not recorded)
    fine: Callable[..., float | None]  # the surrogate's read-off on the fine grid


#: The rows read off the solver's own record (the module docstring).
RECORDED_ROWS = {
    "peak_inflation_tension_N": RecordedRow(
        "inflation_output_step", "inflation_definition", "solver record", recorded_inflation_N, fine_inflation_N
    ),
    "mean_tension_at_tape_fracture_N": RecordedRow(
        "fracture_output_step", "fracture_definition", "solver band peak", recorded_fracture_N, fine_fracture_N
    ),
}


def _output_step_block(key: str, ref_N: float | None, sur_N: float | None) -> dict[str, Any]:
    """A row's output-step read-off for both fields, with its relative error."""
    return {
        "reference_N": ref_N,
        "surrogate_N": sur_N,
        "relative_error_pct": relative_errors_pct({key: sur_N}, {key: ref_N})[key],
    }


def relative_errors_pct(sur: dict, ref: dict) -> dict[str, float | None]:
    """|sur - ref| / |ref| x 100 per metric (paper eq. 19); None where either is missing."""
    out: dict[str, float | None] = {}
    for k in METRICS:
        a, b = sur.get(k), ref.get(k)
        out[k] = None if a is None or b is None or b == 0 else 100.0 * abs(a - b) / abs(b)
    return out


def _rms(a: np.ndarray) -> float:
    return float(np.sqrt(np.mean(np.square(a)))) if a.size else math.nan


def evaluate_record(sur: Any, rec: ds.ConfigRecord, mask: np.ndarray | None = None) -> dict[str, Any]:
    """Metrics of one held-out configuration, with and without the correction."""
    t, s = rec.t, rec.s
    keep = t <= sur.t_max_s + 1e-12
    t = t[keep]
    ref = {"T": rec.T[keep], "alpha": rec.alpha[keep], "v_y": rec.v_y[keep]}
    m = None if mask is None else mask[keep]
    ref_metrics = field_metrics(t, s, ref["T"], ref["alpha"], ref["v_y"], rec)
    ref_output_step = {key: ref_metrics[key] for key in RECORDED_ROWS}
    recorded = {key: row.recorded(rec) for key, row in RECORDED_ROWS.items()}
    for key, v in recorded.items():
        if v is not None:
            ref_metrics[key] = v
    from scipy.ndimage import uniform_filter

    T_smooth = uniform_filter(ref["T"].astype(float), size=SMOOTH_BOX, mode="nearest")
    result: dict[str, Any] = {
        "index": rec.index,
        "name": rec.config.name,
        "tapes": {
            "positions_m": list(rec.config.tapes.positions_m),
            "break_strength_N": list(rec.config.tapes.break_strength_N),
        },
        "reference": ref_metrics,
        **{
            row.definition_key: "output step" if recorded[key] is None else row.definition
            for key, row in RECORDED_ROWS.items()
        },
        "solver_summary": {
            k: rec.summary.get(k)
            for k in (
                "extraction_time_s",
                "straightening_dv_m_s",
                "snatch_load_N",
                "peak_inflation_tension_N",
            )
        },
    }
    # one network pass; the correction is applied to its tensions (what predict(correction=True) does)
    ev = rec.events if sur.features.events_from == "lumped" else rec.reduced  # lumped: the solver's own
    p0 = sur.predict_grid(rec.config, t, s, events=ev, allow_extrapolation=True)
    for corr in (False, True):
        if corr and not rec.config.tapes.count:
            result["corrected"] = result["uncorrected"]
            continue
        p = dict(p0)
        if corr:
            tt, ss = np.meshgrid(t, s, indexing="ij")
            Tc, rep_c = sur.correct(rec.config, tt, ss, p0["tension_N"], ev)
            p["tension_N"], p["correction"] = Tc.reshape(tt.shape), rep_c
        sm = field_metrics(t, s, p["tension_N"], p["alpha"], p["v_y_m_s"], rec)
        output_step = {
            row.output_step: _output_step_block(k, ref_output_step[k], sm[k]) for k, row in RECORDED_ROWS.items()
        }
        for key, row in RECORDED_ROWS.items():
            if recorded[key] is not None:
                sm[key] = row.fine(sur, rec, ev, corr)
        sel = np.ones_like(ref["T"], dtype=bool) if m is None else m
        eT = (p["tension_N"] - ref["T"])[sel]
        snatch = ref_metrics.get("peak_snatch_load_N") or float(ref["T"].max())
        block: dict[str, Any] = {
            "surrogate": sm,
            "relative_error_pct": relative_errors_pct(sm, ref_metrics),
            **output_step,
            "rms_T_N": _rms(eT),
            "rms_T_pct_of_snatch": 100.0 * _rms(eT) / snatch,
            "rms_T_vs_smoothed_N": _rms((p["tension_N"] - T_smooth)[sel]),
            "rms_T_solver_sub_resolution_N": _rms((ref["T"] - T_smooth)[sel]),
            "max_abs_T_error_N": float(np.abs(eT).max()) if eT.size else math.nan,
            "rms_alpha": _rms((p["alpha"] - ref["alpha"])[sel]),
            "rms_v_y_m_s": _rms((p["v_y_m_s"] - ref["v_y"])[sel]),
            "n_points": int(sel.sum()),
        }
        rep = p["correction"]
        if rep is not None:
            block["correction"] = rep.to_dict()
            acted = rep.acted.reshape(p["tension_N"].shape)
            if acted.any():
                it, js = np.nonzero(acted)
                block["correction"]["t_range_s"] = [float(t[it].min()), float(t[it].max())]
                block["correction"]["s_range"] = [float(s[js].min()), float(s[js].max())]
                # did it move T toward the solver or away from it, where it acted?
                before = np.abs(p["tension_N"] - rep.raise_N.reshape(acted.shape) - ref["T"])[acted]
                after = np.abs(p["tension_N"] - ref["T"])[acted]
                block["correction"]["mean_abs_error_where_acted_before_N"] = float(before.mean())
                block["correction"]["mean_abs_error_where_acted_after_N"] = float(after.mean())
        result["corrected" if corr else "uncorrected"] = block
    return result


def _aggregate(per: list[dict[str, Any]], key: str) -> dict[str, Any]:
    agg: dict[str, Any] = {"relative_error_pct": {}}
    for k in METRICS:
        vals = [r[key]["relative_error_pct"][k] for r in per if r[key]["relative_error_pct"][k] is not None]
        agg["relative_error_pct"][k] = (
            {"mean": float(np.mean(vals)), "max": float(np.max(vals)), "n": len(vals)} if vals else None
        )
    for name in (row.output_step for row in RECORDED_ROWS.values()):
        vals = [r[key][name]["relative_error_pct"] for r in per]
        vals = [v for v in vals if v is not None]
        agg[f"{name}_relative_error_pct"] = (
            {"mean": float(np.mean(vals)), "max": float(np.max(vals)), "n": len(vals)} if vals else None
        )
    for k in (
        "rms_T_N",
        "rms_T_pct_of_snatch",
        "rms_T_vs_smoothed_N",
        "rms_T_solver_sub_resolution_N",
        "rms_alpha",
        "rms_v_y_m_s",
    ):
        arr = np.array([r[key][k] for r in per], dtype=float)
        agg[k] = {"mean": float(arr.mean()), "max": float(arr.max())}
    # pooled RMS over all held-out points
    n = np.array([r[key]["n_points"] for r in per], dtype=float)
    agg["rms_T_N_pooled"] = float(np.sqrt(np.sum(n * np.array([r[key]["rms_T_N"] for r in per]) ** 2) / n.sum()))
    return agg


def _event_report(sur: Any, records: list[ds.ConfigRecord]) -> dict[str, Any]:
    """Errors (ms) of the event times the model is given against the solver's, on the evaluated
    held-out configurations, beside the reduced model's own (:func:`~chuteline.surrogate.events.event_errors_ms`)."""
    from chuteline.surrogate.events import EventSample, event_errors_ms
    from chuteline.surrogate.features import reduced_state

    if not sur.features.n_state or not any(r.config.tapes.count for r in records):
        return {"events_from": sur.features.events_from}
    samples = [EventSample(r.index, r.config, reduced_state(r.config, sur.t_max_s), r.events) for r in records]
    given = event_errors_ms(lambda smp: sur.reduced(smp.config, smp.reference).events, samples)
    return {
        "events_from": sur.features.events_from,
        "given_ms": given,
        "reduced_model_ms": event_errors_ms(lambda smp: smp.state.events, samples),
    }


def tension_figure(sur: Any, rec: ds.ConfigRecord, path: Path) -> Path:
    """Surrogate (dashed; dotted: with the max() correction) vs solver (solid) tension at s = 0.1 ... 1.0."""
    from chuteline.plots._figure import new_figure

    keep = rec.t <= sur.t_max_s + 1e-12
    t = rec.t[keep]
    s_probe = np.round(np.arange(1, 11) / 10.0, 3)
    cols = [int(np.argmin(np.abs(rec.s - sp))) for sp in s_probe]
    kw = {"events": rec.events if sur.features.events_from == "lumped" else rec.reduced, "allow_extrapolation": True}
    p = sur.predict_grid(rec.config, t, rec.s[cols], **kw)
    pc = sur.predict_grid(rec.config, t, rec.s[cols], correction=True, **kw) if rec.config.tapes.count else None
    fig = new_figure(11, 12, dpi=110, layout="tight")
    axes = fig.subplots(5, 2, sharex=True)
    for ax, j, c in zip(axes.T.ravel(), range(10), cols, strict=True):
        ax.plot(t, rec.T[keep, c], "k-", lw=1.0, label="lumped solver")
        if pc is not None:
            ax.plot(t, pc["tension_N"][:, j], "b:", lw=0.8, label="surrogate + max() correction")
        ax.plot(t, p["tension_N"][:, j], "r--", lw=1.0, label="surrogate")
        ax.set_title(f"s = {rec.s[c]:.3f}", fontsize=9)
        ax.set_ylabel("tension, N")
    for ax in axes[-1]:
        ax.set_xlabel("t, s")
    axes[0, 0].legend(fontsize=8)
    fig.suptitle(
        f"bundle tension, held-out configuration {rec.config.name} ({rec.config.tapes.count} tapes)",
        fontsize=10,
    )
    fig.savefig(path)
    return path


def evaluate(
    model_dir: str | Path,
    out_dir: str | Path | None = None,
    *,
    data_dir: str | Path | None = None,
    simulate=None,
    simulate_reduced=None,
    figure: bool = True,
    progress: bool = True,
    records: list[ds.ConfigRecord] | None = None,
    max_configs: int | None = None,
    workers: int | None = None,
    threads: int | None = 1,
) -> EvaluationResult:
    """Evaluate a model on its held-out data; writes ``evaluation.json`` (and the figure).

    Returns an :class:`~chuteline.surrogate.results.EvaluationResult`: Table 4 and the field
    errors, uncorrected and with the max() correction, per configuration and over them.

    ``records`` gives the solver data directly (its test-split members are used) instead of
    remaking them. ``max_configs`` evaluates a subset (for the large presets on this CPU): the
    last held-out configuration (the paper's G1 layout when the data has it) and the first
    ``max_configs - 1`` others by index; evaluation.json says which.

    ``threads`` is the torch thread count of the network's passes (None: torch's default; 1, the
    default: on a shared machine two threads wait for each other at every operation).
    The held-out configurations are remade from the model's ``data`` spec with the solvers (and
    cached in ``data_dir``, default ``<out_dir>/data``; for a model trained in ``out_dir`` that is
    its training cache, so nothing is solved again).
    """
    from chuteline.surrogate.query import Surrogate

    if max_configs is not None and max_configs < 1:  # before anything is written
        raise ChutelineError(f"--max-configs = {max_configs}: must be at least 1")
    if threads is not None:
        import torch

        torch.set_num_threads(threads)
    sur = Surrogate.load(model_dir)
    model_path = sur.model_dir
    assert model_path is not None
    out = Path(out_dir) if out_dir is not None else model_path
    out.mkdir(parents=True, exist_ok=True)
    spec = ds.DataSpec.from_dict(sur.meta["data"])
    split = sur.meta["split"]
    test = list(split["test"])
    if max_configs is not None and max_configs < len(test):
        test = sorted([*test[: max_configs - 1], test[-1]])
    if data_dir is None:
        data_dir = out / "data"
    if records is None:
        records, _ = ds.generate(
            spec,
            data_dir,
            indices=test,
            simulate=simulate,
            simulate_reduced=simulate_reduced,
            progress=progress,
            workers=workers,
        )
    else:
        records = [r for r in records if r.index in test]
    from chuteline.prints.console import progress_bar, progress_console

    per = []
    # the network on each held-out configuration's grid: a bar on a terminal, else a line every 10 %
    lines = ds.LineProgress("held-out configurations", len(records), progress and not progress_console.is_terminal)
    with progress_bar(enabled=progress and progress_console.is_terminal) as bar:
        task = bar.add_task("held-out configurations", total=len(records))
        for rec in records:
            mask = ds.grid_split_masks(rec, spec.point_split, spec.seed)["test"] if spec.single_config else None
            per.append(evaluate_record(sur, rec, mask))
            bar.advance(task)
            lines.advance()
    if not per:
        raise ChutelineError("no held-out configurations to evaluate")
    result = {
        "events": _event_report(sur, records),
        "model_dir": str(model_path),
        "arch": sur.meta["arch"]["name"],
        "features": sur.meta["features"],
        "n_parameters": sur.meta.get("n_parameters"),
        "held_out": "grid points of the one configuration" if spec.single_config else "configurations",
        "n_held_out_evaluated": len(per),
        "n_held_out": len(split["test"]),
        "paper_table4_pct": PAPER_TABLE4_PCT,
        "uncorrected": _aggregate(per, "uncorrected"),
        "corrected": _aggregate(per, "corrected"),
        "per_config": per,
        "definitions": __doc__,
    }
    json_path = out / "evaluation.json"
    json_path.write_text(json.dumps(finite_json(result), indent=1, allow_nan=False) + "\n")
    fig = None
    if figure:
        pick = next((r for r in records if r.config.name == "paper-G1"), records[0])
        fig = tension_figure(sur, pick, out / "evaluation_tension.png")
    return EvaluationResult.from_dict(result, json_path, fig)
