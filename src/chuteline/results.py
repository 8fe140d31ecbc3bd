"""Result objects shared by the models: tape events, the run summary, the simulation result.

The summary's keys and definitions follow MODEL.md section 1 (bundle forces, SI). Both models
fill the same :class:`Summary`; the lumped model adds the dT/dt keys.
"""

from __future__ import annotations

import dataclasses
import json
import math
import sys
from dataclasses import InitVar, dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import xarray as xr

from chuteline._version import __version__
from chuteline.config import Config
from chuteline.errors import ChutelineError


class NoFieldError(ChutelineError, AttributeError):
    """A result without a field (time, s_norm) was asked for one: the reduced model has none.

    An :class:`AttributeError` too, so ``getattr(result, "fields", None)`` gives None.
    """


@dataclass(frozen=True)
class TapeEvent:
    """What happened at one tie. Times in s, tension in N (bundle); None where not reached.

    ``t_break_s`` is when the tie gave way (a tape broke, a slip tie began to slide) and
    ``t_release_s`` when the line was free of it (a tape: at its break; a slip tie: when its
    slip length had slid through). ``peak_tension_N`` is the tie's own load (at most its
    strength).

    ``peak_tension_above_N`` (at ``peak_tension_above_time_s``) is the line's: the largest
    tension of the line just above the tie, s_tape < s <= s_tape + 0.05
    (:data:`chuteline.tapes.LOAD_BAND_S_NORM`), from its reach to 5 ms after its release
    (:data:`chuteline.tapes.LOAD_WINDOW_AFTER_S`), at the model's own time step, so a load
    pulse shorter than the output step is caught whole; ``reach_speed_m_s`` is the line's
    pay-out speed (relative to the pack, along the line) as it reaches the tie, m/s. Recorded by
    the lumped model; None where a model does not record them (the reduced model) or the tie
    was not reached.
    """

    position_m: float
    break_strength_N: float
    t_reach_s: float | None = None
    t_break_s: float | None = None
    peak_tension_N: float | None = None
    law: str = "break"
    t_release_s: float | None = None
    peak_tension_above_N: float | None = None
    peak_tension_above_time_s: float | None = None
    reach_speed_m_s: float | None = None

    def __post_init__(self) -> None:
        if self.law == "break":  # a tape frees the line when it breaks
            object.__setattr__(self, "t_release_s", self.t_break_s)

    @property
    def substage_b_ms(self) -> float | None:
        """Duration of substage B (tape reached to tape broken), ms; None unless it broke."""
        if self.t_reach_s is None or self.t_break_s is None:
            return None
        return 1e3 * (self.t_break_s - self.t_reach_s)

    @classmethod
    def from_dict(cls, d: dict[str, Any]) -> TapeEvent:
        """The event of one entry of summary.json's ``tapes`` (``substage_b_ms`` is derived)."""
        fields = {f.name: d.get(f.name) for f in dataclasses.fields(cls)}
        return cls(**{**fields, "law": d.get("law") or "break"})

    def to_dict(self) -> dict[str, Any]:
        return {
            "position_m": self.position_m,
            "break_strength_N": self.break_strength_N,
            "t_reach_s": self.t_reach_s,
            "t_break_s": self.t_break_s,
            "peak_tension_N": self.peak_tension_N,
            "substage_b_ms": self.substage_b_ms,
            "law": self.law,
            "t_release_s": self.t_release_s,
            "peak_tension_above_N": self.peak_tension_above_N,
            "peak_tension_above_time_s": self.peak_tension_above_time_s,
            "reach_speed_m_s": self.reach_speed_m_s,
        }


@dataclass(frozen=True)
class Summary:
    """Scalar results of one run (summary.json). SI units, bundle forces."""

    model: str
    extraction_time_s: float | None
    straightening_dv_m_s: float | None
    snatch_load_N: float | None
    snatch_time_s: float | None
    snatch_load_payload_end_N: float | None
    snatch_load_pilot_end_N: float | None
    snatch_closed_form_N: float | None
    snatch_paper_eq9_N: float | None
    #: the pilot chute's own inflation peak: the largest bundle tension at the pilot-chute end in
    #: the inflation window [0, t_f + 3 sigma] before the first tape is reached (after that the
    #: tension there is the tape's load: each tape's peak is its TapeEvent.peak_tension_N)
    peak_inflation_tension_N: float
    peak_inflation_time_s: float
    stagnated: bool
    stagnation_time_s: float | None
    tapes_total: int
    tapes_broken: int
    tapes: tuple[TapeEvent, ...]
    max_tension_N: float
    max_line_tension_N: float
    max_line_strain: float
    line_strength_margin: float
    warnings: tuple[str, ...] = ()
    extra: dict[str, Any] = field(default_factory=dict)

    @property
    def outcome(self) -> str:
        """'extracted' (the line stretched), 'stagnated' (a tape holds it) or 'undecided'.

        A run that ends before line stretch with no tape holding the line has decided
        neither: its extraction is slow or stalled, and a longer ``solver.t_end_s`` decides it.
        """
        if self.stagnated:
            return "stagnated"
        if self.extraction_time_s is not None:
            return "extracted"
        return "undecided"

    def to_dict(self, config: Config) -> dict[str, Any]:
        """JSON-able summary, with the resolved config so the run can be repeated from it."""
        out: dict[str, Any] = {"outcome": self.outcome}
        for f in dataclasses.fields(self):
            if f.name in ("tapes", "extra"):
                continue
            v = getattr(self, f.name)
            out[f.name] = list(v) if isinstance(v, tuple) else v
        out["tapes"] = [t.to_dict() for t in self.tapes]
        out.update(self.extra)
        out["chuteline_version"] = __version__
        out["config"] = config.to_dict()
        return finite_json(out)

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> Summary:
        """The summary of a summary.json mapping (written by :meth:`to_dict`, names of today).

        Keys that are not fields go to ``extra``, except the run's ``config``, ``provenance``
        and ``chuteline_version``. Old names are mapped first by :func:`chuteline.naming.upgrade_summary`.
        A field without a default that the mapping lacks raises :class:`ChutelineError`.
        """
        from chuteline.naming import upgrade_summary

        d = upgrade_summary(data)
        kwargs: dict[str, Any] = {}
        names = set()
        for f in dataclasses.fields(cls):
            names.add(f.name)
            if f.name == "extra":
                continue
            if f.name == "tapes":
                kwargs["tapes"] = tuple(TapeEvent.from_dict(e) for e in d.get("tapes", []))
            elif f.name in d:
                v = d[f.name]
                kwargs[f.name] = tuple(v) if isinstance(v, list) else v
            elif f.default is dataclasses.MISSING and f.default_factory is dataclasses.MISSING:
                raise ChutelineError(f"summary.json: missing key {f.name!r}")
        skip = names | {"config", "provenance", "chuteline_version", "outcome"}  # outcome is derived
        kwargs["extra"] = {k: v for k, v in d.items() if k not in skip}
        return cls(**kwargs)

    def __repr__(self) -> str:
        return f"Summary({self.model} model: {self.headline()})"

    def headline(self) -> str:
        """One line: line stretch, dv, snatch, tapes broken, stagnation."""
        parts = []
        if self.extraction_time_s is not None:
            parts.append(f"line stretch {self.extraction_time_s:.4f} s")
        if self.straightening_dv_m_s is not None:
            parts.append(f"dv {self.straightening_dv_m_s:.2f} m/s")
        if self.snatch_load_N is not None:
            at = f" at {self.snatch_time_s:.4f} s" if self.snatch_time_s is not None else ""
            parts.append(f"snatch {self.snatch_load_N:.0f} N{at}")
        parts.append(f"{self.tapes_broken}/{self.tapes_total} tapes broken")
        if self.stagnated:
            st = f" at {self.stagnation_time_s:.4f} s" if self.stagnation_time_s is not None else ""
            parts.append(f"stagnated{st}")
        return ", ".join(parts)

    def _repr_html_(self) -> str:
        from chuteline.prints.summary import html_table, summary_rows

        return html_table(summary_rows(self), caption=f"{self.model} model")


def finite_json(obj: Any) -> Any:
    """Replace non-finite floats by None (recursively through dicts and lists) so the JSON is strict."""
    if isinstance(obj, float):
        return obj if math.isfinite(obj) else None
    if isinstance(obj, dict):
        return {k: finite_json(v) for k, v in obj.items()}
    if isinstance(obj, list):
        return [finite_json(v) for v in obj]
    return obj


def strength_checks(config: Config, max_tension_N: float) -> tuple[float, float, float, list[str]]:
    """Largest per-line tension, strain and strength margin, with warnings when exceeded.

    strain = T_line / (E A_line) (linear elastic); margin = rated strength / T_line_max - 1.
    """
    from chuteline.line_bundle import BundleProperties

    lines = config.lines
    t_line = max_tension_N / lines.n_lines
    strain = t_line / BundleProperties.from_lines(lines).axial_stiffness_per_line_N
    margin = lines.rated_strength_N / t_line - 1.0 if t_line > 0 else math.inf
    warns = []
    if margin < 0:
        warns.append(
            f"line tension {t_line:.0f} N per line exceeds the rated strength "
            f"{lines.rated_strength_N:.0f} N (margin {margin:+.2f})"
        )
    if strain > lines.strain_limit:
        warns.append(f"largest line strain {strain:.3f} exceeds lines.strain_limit = {lines.strain_limit}")
    return t_line, strain, margin, warns


def tape_outcome(events: tuple[TapeEvent, ...] | list[TapeEvent]) -> tuple[int, int | None]:
    """How many ties gave way, and the first tie that was reached and still holds the line (None: none).

    A tie gave way when it broke (a tape) or began to slide (a slip tie, ``t_break_s``); it
    frees the line at ``t_release_s`` (a tape: its break). A reached tie that has not freed the
    line means the run stagnated there.
    """
    broken = sum(1 for e in events if e.t_break_s is not None)
    held = [i for i, e in enumerate(events) if e.t_reach_s is not None and e.t_release_s is None]
    return broken, (held[0] if held else None)


@dataclass(frozen=True)
class SnatchLoads:
    """A model's snatch peak after line stretch: the largest bundle tension, N, its time, s, and
    the largest tension at each end of the line, N."""

    load_N: float
    time_s: float
    payload_end_N: float
    pilot_end_N: float


@dataclass(frozen=True)
class RunRecord:
    """What a model hands to :func:`summarize`: the raw events and peaks of one run (SI, bundle forces).

    Attributes
    ----------
    model
        The model's registered name (the summary's ``model``).
    tapes
        One :class:`TapeEvent` per tie, in the configuration's order.
    tape_stop_s
        Per tie, the first time the line stopped while that tie held it (None: it did not).
    t_stretch_s, dv_stretch_m_s
        Line stretch: its time and the payload's speed minus the pilot chute's along the line
        then (None: the line did not stretch).
    m_eff_stretch_kg
        The two bodies' reduced mass at stretch (the snatch's closed forms).
    snatch
        The snatch peak (None: no line stretch, or not sought).
    peak_inflation_N, peak_inflation_time_s
        The pilot chute's own inflation peak (:attr:`Summary.peak_inflation_tension_N`).
    max_tension_N
        The largest bundle tension of the run, anywhere, at any time.
    extra
        The model's own values, passed to :attr:`Summary.extra`.
    """

    model: str
    tapes: tuple[TapeEvent, ...]
    tape_stop_s: tuple[float | None, ...]
    t_stretch_s: float | None
    dv_stretch_m_s: float | None
    m_eff_stretch_kg: float | None
    snatch: SnatchLoads | None
    peak_inflation_N: float
    peak_inflation_time_s: float
    max_tension_N: float
    extra: dict[str, Any] = field(default_factory=dict)


def snatch_closed_forms(config: Config, dv_m_s: float, m_eff_kg: float) -> tuple[float, float]:
    """The snatch load of the closed form and of the paper's eq. 9 at line stretch, N (bundle).

    The line as one spring-damper k_l = EA / L, c_l = BA / L between the reduced mass m_eff of
    the two bodies, struck at the relative speed dv (:func:`chuteline.snatch.peak_total_force_N`,
    :func:`chuteline.snatch.paper_eq9_snatch_N`; MODEL.md section 6).
    """
    from chuteline.line_bundle import BundleProperties
    from chuteline.snatch import damping_ratio, paper_eq9_snatch_N, peak_total_force_N

    lines = config.lines
    bundle = BundleProperties.from_lines(lines)
    k_l = bundle.axial_stiffness_N / lines.length_m
    c_l = bundle.internal_damping_Ns / lines.length_m
    closed = float(peak_total_force_N(dv_m_s, k_l, c_l, m_eff_kg))
    zeta = damping_ratio(k_l, c_l, m_eff_kg)
    return closed, paper_eq9_snatch_N(dv_m_s, lines.n_lines, k_l / lines.n_lines, m_eff_kg, zeta)


def summarize(config: Config, record: RunRecord) -> Summary:
    """The :class:`Summary` of any model's run, from its :class:`RunRecord`.

    The run stagnated where a reached tie still holds the line (:func:`tape_outcome`), from the
    time the line stopped there (else its reach). Its extraction time, dv and snatch loads are
    those of line stretch, and None for a stagnated run; the closed forms of the snatch
    (:func:`snatch_closed_forms`) stand beside the model's peak. The strength checks
    (:func:`strength_checks`) read the largest tension; a run that neither stretched the line
    nor stagnated says so in its warnings.
    """
    tapes = record.tapes
    broken, held = tape_outcome(tapes)
    stagnated = held is not None
    stag_time = None
    if held is not None:
        stop = record.tape_stop_s[held]
        stag_time = stop if stop is not None else tapes[held].t_reach_s
    extracted = record.t_stretch_s is not None and not stagnated
    loads: dict[str, float | None] = dict.fromkeys(
        ("snatch_load_N", "snatch_time_s", "snatch_load_payload_end_N", "snatch_load_pilot_end_N",
         "snatch_closed_form_N", "snatch_paper_eq9_N")
    )  # fmt: skip
    if extracted and record.snatch is not None:
        sn = record.snatch
        loads.update(
            snatch_load_N=sn.load_N,
            snatch_time_s=sn.time_s,
            snatch_load_payload_end_N=sn.payload_end_N,
            snatch_load_pilot_end_N=sn.pilot_end_N,
        )
        if record.dv_stretch_m_s is not None and record.m_eff_stretch_kg is not None:
            closed, eq9 = snatch_closed_forms(config, record.dv_stretch_m_s, record.m_eff_stretch_kg)
            loads.update(snatch_closed_form_N=closed, snatch_paper_eq9_N=eq9)
    warns: list[str] = []
    if record.t_stretch_s is None and not stagnated:
        warns.append(
            f"the line did not stretch by solver.t_end_s = {config.solver.t_end_s} s and no tape holds "
            "it: extraction is stalled or slow (pack.friction_N against the pilot-chute drag)"
        )
    t_line, strain, margin, w2 = strength_checks(config, record.max_tension_N)
    return Summary(
        model=record.model,
        extraction_time_s=record.t_stretch_s if extracted else None,
        straightening_dv_m_s=record.dv_stretch_m_s if extracted else None,
        **loads,
        peak_inflation_tension_N=record.peak_inflation_N,
        peak_inflation_time_s=record.peak_inflation_time_s,
        stagnated=stagnated,
        stagnation_time_s=stag_time,
        tapes_total=config.tapes.count,
        tapes_broken=broken,
        tapes=tuple(tapes),
        max_tension_N=record.max_tension_N,
        max_line_tension_N=t_line,
        max_line_strain=strain,
        line_strength_margin=margin,
        warnings=(*warns, *w2),
        extra=dict(record.extra),
    )


def snatch_peak_reached(summary: Summary, t_end_s: float) -> bool:
    """Whether a run that stretched the line also reached its snatch peak before ``t_end_s``.

    The peak counts as reached when it lies after line stretch and the run goes on past it
    for at least a quarter of its rise time (stretch to peak): a maximum that sits at the
    stretch itself or at the end of the run is where the run stopped, not the peak. Runs
    that did not stretch the line have no snatch peak to reach (True).
    """
    t_st, t_pk = summary.extraction_time_s, summary.snatch_time_s
    if t_st is None or summary.stagnated:
        return True
    if t_pk is None or summary.snatch_load_N is None:
        return False
    rise = t_pk - t_st
    return rise > 0 and t_end_s - t_pk >= 0.25 * rise


VALIDITY_TOLERANCE_N = 1.0  # a tension below -max(1 N, 0.1 % of the largest) is outside the model


def validity_warnings(summary: Summary) -> list[str]:
    """Warnings for a run that left the model's validity, and for an undecided run.

    A line carries no compression, so a negative reported tension (peak inflation tension,
    snatch loads; beyond the tolerance :data:`VALIDITY_TOLERANCE_N` or 0.1 % of the largest
    tension) and a negative relative velocity at line stretch (the bodies closing, not
    separating) are outside what the models describe; the result is flagged, not reported
    as a plain result. The time series are not scanned: the reduced model's pilot-end
    tension is the spring force less the force accelerating the extracted line, which dips
    below zero in the recoil after the snatch of ordinary runs.
    """
    out: list[str] = []
    if summary.outcome == "undecided":
        out.append(
            "undecided: the run ended before line stretch with no tape holding the line; "
            "neither extraction nor stagnation is decided (raise solver.t_end_s)"
        )
    tol = max(VALIDITY_TOLERANCE_N, 1e-3 * abs(summary.max_tension_N or 0.0))
    scalars = {
        "peak_inflation_tension_N": summary.peak_inflation_tension_N,
        "snatch_load_N": summary.snatch_load_N,
        "snatch_load_pilot_end_N": summary.snatch_load_pilot_end_N,
        "snatch_load_payload_end_N": summary.snatch_load_payload_end_N,
    }
    for name, v in scalars.items():
        if v is not None and math.isfinite(v) and v < -tol:
            out.append(
                f"outside the model's validity: {name} = {v:.4g} N is a compression (a line carries "
                "none); this configuration is not described by the model"
            )
    dv = summary.straightening_dv_m_s
    if dv is not None and math.isfinite(dv) and dv < 0:
        out.append(
            f"outside the model's validity: straightening_dv_m_s = {dv:.4g} m/s < 0 at line stretch "
            "(the bodies close instead of separating)"
        )
    for name in ("max_tension_N", "peak_inflation_tension_N", "peak_inflation_time_s"):
        v = getattr(summary, name)
        if isinstance(v, float) and not math.isfinite(v):
            out.append(f"outside the model's validity: {name} is not a finite number")
    return out


def review(result: SimulationResult) -> SimulationResult:
    """The result with :func:`validity_warnings` added to its summary's warnings (once each)."""
    new = [w for w in validity_warnings(result.summary) if w not in result.summary.warnings]
    if not new:
        return result
    summary = dataclasses.replace(result.summary, warnings=(*result.summary.warnings, *new))
    return result.replace(summary=summary)


def warn(messages: tuple[str, ...] | list[str]) -> None:
    """Print run warnings on stderr, one line each."""
    for m in messages:
        print(f"warning: {m}", file=sys.stderr)


class SeriesSolution:
    """A run's recorded time series as a function of time: each variable linearly interpolated.

    The :attr:`SimulationResult.solution` of a model without a continuous solution of its own
    (the lumped model: its series at its output step). Called with sorted times (s) it returns
    ``{variable: values}`` for every time-series variable on ``time``; a time outside
    [0, ``t_final_s``] takes the nearest end's value. ``switch_times_s`` is empty (the recorded
    series has no state jumps of its own).
    """

    exact = False

    def __init__(self, timeseries: xr.Dataset) -> None:
        self._ts = timeseries
        self.t_final_s = float(timeseries["time"].values[-1])
        self.switch_times_s = np.empty(0)

    def __call__(self, times_s: Any) -> dict[str, np.ndarray]:
        t = np.asarray(times_s, dtype=float)
        grid = self._ts["time"].values
        return {
            name: np.interp(t, grid, np.asarray(var.values, dtype=float))
            for name, var in self._ts.data_vars.items()
            if var.dims == ("time",) and np.issubdtype(var.dtype, np.number)
        }


@dataclass(frozen=True)
class SimulationResult:
    """One run: its summary, its time series (dim time) and, for field models, fields (time, s_norm).

    ``fields`` is given to the constructor as ``fields=`` and read as ``result.fields``; a
    result without one (the reduced model) raises :class:`NoFieldError` there, naming the
    model to use (``has_fields`` says which). ``provenance`` is what produced the result, as
    read back from a run folder (None for a result made in this process: it is recorded when
    the result is written). Build changed copies with :meth:`replace`.
    """

    config: Config
    summary: Summary
    timeseries: xr.Dataset
    fields: InitVar[xr.Dataset | None] = None
    provenance: dict[str, Any] | None = None
    solution: InitVar[Any] = None
    _fields: xr.Dataset | None = field(default=None, init=False, repr=False, compare=False)
    _solution: Any = field(default=None, init=False, repr=False, compare=False)

    def __post_init__(self, fields: xr.Dataset | None, solution: Any) -> None:
        object.__setattr__(self, "_fields", fields)
        object.__setattr__(self, "_solution", solution)

    def __getstate__(self) -> dict[str, Any]:
        # a model's continuous solution holds its integrator's state and stays in the process
        # that ran it; a result sent to another process keeps the interpolated series
        state = dict(self.__dict__)
        state["_solution"] = None
        return state

    def __setstate__(self, state: dict[str, Any]) -> None:
        for k, v in state.items():
            object.__setattr__(self, k, v)

    @property
    def has_fields(self) -> bool:
        """Whether the result has a field (time, s_norm): the lumped model's results do."""
        return self._fields is not None

    def replace(self, **changes: Any) -> SimulationResult:
        """A copy with some attributes changed (``fields=`` included); ``dataclasses.replace`` for results."""
        kwargs: dict[str, Any] = {f.name: getattr(self, f.name) for f in dataclasses.fields(self) if f.init}
        kwargs["fields"] = self._fields
        kwargs["solution"] = self._solution
        kwargs.update(changes)
        return SimulationResult(**kwargs)

    def summary_dict(self) -> dict[str, Any]:
        return self.summary.to_dict(self.config)

    def summary_json(self, provenance: dict[str, Any] | None = None) -> str:
        """summary.json's text; with ``provenance`` (:func:`chuteline.provenance.provenance`) under that key."""
        d = self.summary_dict()
        if provenance is not None:
            d["provenance"] = finite_json(provenance)
        return json.dumps(d, indent=2, allow_nan=False)

    def save(self, out_dir: str | Path, plots: bool = True, overwrite: bool = False) -> Path:
        """Write the run folder (summary.json, timeseries.nc, fields.nc, figures), as ``chuteline simulate`` does.

        The folder is written whole; one holding an earlier output needs ``overwrite``.
        """
        from chuteline.io import write_result

        return write_result(self, out_dir, plots=plots, overwrite=overwrite)

    def plot(self, kind: str = "tension"):
        """A matplotlib Figure of the result (nothing written; pyplot and the backend untouched).

        ``kind``: ``tension`` (default, both ends against time), ``snatch`` (the zoom on line
        stretch; None if the line never stretched), and for field models ``field_tension``
        (T(t, s) heat map), ``line_shape`` and ``particles``.
        """
        from chuteline.plots import result_figure

        return result_figure(self, kind)

    def __repr__(self) -> str:
        ts = self.timeseries
        parts = [f"{ts.sizes.get('time', 0)} times x {len(ts.data_vars)} series"]
        if self._fields is not None:
            f = self._fields
            parts.append(f"field {f.sizes.get('time', 0)} x {f.sizes.get('s_norm', 0)} (time, s_norm)")
        head = f"{self.config.name}, {self.summary.model} model: {self.summary.headline()}"
        return f"SimulationResult({head}; {', '.join(parts)})"

    def _repr_html_(self) -> str:
        from chuteline.prints.summary import html_table, summary_rows

        caption = f"{self.config.name} ({self.summary.model} model)"
        return html_table(summary_rows(self.summary), caption=caption)


def _fields_of(self: SimulationResult) -> xr.Dataset:
    """The field (time, s_norm) of a field model's run: tension_N, alpha, v_x_m_s, v_y_m_s, x_m, y_m, dT_dt_N_per_s."""
    if self._fields is None:
        raise NoFieldError(
            f"this {self.summary.model} model result has no field (time, s_norm): only the lumped model "
            "resolves the line; rerun with --model lumped (simulate(config, 'lumped'))"
        )
    return self._fields


def _solution_of(self: SimulationResult) -> Any:
    """The run's solution as a function of time, as scipy's ``OdeResult.sol``: ``result.solution(t)``.

    Called with sorted times (s), it returns ``{variable: values}`` of the model's time-series
    variables there (the names of :data:`chuteline.schema.SERIES`). A model with a continuous
    solution (:attr:`chuteline.models.Capabilities.dense_output`: the reduced model) gives its
    own, exact between output steps and present with ``record=False`` too, with its
    ``switch_times_s`` (where its state may jump) and ``t_final_s``; any other result gives its
    recorded series, linearly interpolated (:class:`SeriesSolution`), or None if it has none.
    The continuous solution stays in the process that ran the model: a result that came back
    from another process (``simulate_many``'s workers) gives its recorded series.
    """
    if self._solution is not None:
        return self._solution
    if "time" in self.timeseries.coords and self.timeseries.sizes.get("time", 0) > 0:
        return SeriesSolution(self.timeseries)
    return None


# ``fields`` and ``solution`` are init-only arguments of the dataclass and read-only properties
# of its instances
SimulationResult.fields = property(_fields_of, doc=_fields_of.__doc__)  # type: ignore[assignment,method-assign]
SimulationResult.solution = property(_solution_of, doc=_solution_of.__doc__)  # type: ignore[assignment,method-assign]
