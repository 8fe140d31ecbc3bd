"""Typed results of :func:`~chuteline.surrogate.training.train` and
:func:`~chuteline.surrogate.evaluate.evaluate` (frozen dataclasses).

The files a run writes (model.json, train_log.json, evaluation.json) keep their JSON layout;
these classes are what the functions return, read off the same numbers. Units are in the field
names (``_N``, ``_s``, ``_m_s``); ``_pct`` is a percentage.
"""

from __future__ import annotations

from collections.abc import Iterator, Mapping
from dataclasses import dataclass, field, fields
from pathlib import Path
from types import MappingProxyType
from typing import Any

#: The Table 4 read-offs (paper Sect. 3.2), in the order of its rows: (attribute, evaluation.json key).
TABLE4_ROWS = (
    ("peak_inflation_tension", "peak_inflation_tension_N"),
    ("mean_tension_at_tape_fracture", "mean_tension_at_tape_fracture_N"),
    ("peak_snatch_load", "peak_snatch_load_N"),
    ("extraction_time", "extraction_time_s"),
    ("straightening_dv", "straightening_dv_m_s"),
)


def _frozen_map(d: Mapping[str, float] | None) -> Mapping[str, float]:
    return MappingProxyType({k: float(v) for k, v in (d or {}).items()})


# ---------------------------------------------------------------- training


@dataclass(frozen=True)
class ValidationMetrics:
    """Errors on the validation points: the loss and the RMS of each output (physical units)."""

    loss: float
    rms_alpha: float
    rms_T_N: float
    rms_v_y_m_s: float

    @classmethod
    def from_dict(cls, d: Mapping[str, Any]) -> ValidationMetrics:
        """From the ``val_*`` keys of train_log.json / model.json."""
        return cls(
            loss=float(d["val_loss"]),
            rms_alpha=float(d["val_rms_alpha"]),
            rms_T_N=float(d["val_rms_T_N"]),
            rms_v_y_m_s=float(d["val_rms_v_m_s"]),
        )


@dataclass(frozen=True)
class LogEntry:
    """One point of the learning curve (every ``eval_every`` steps, and step 0 before training).

    ``loss``, ``loss_smooth`` (exponential average, weight 0.02) and ``lr`` are None at step 0;
    ``terms`` holds the loss's terms by name (``alpha``, ``T``, ``v``, and ``physics`` with a
    physics residual).
    """

    step: int
    val: ValidationMetrics
    loss: float | None = None
    loss_smooth: float | None = None
    lr: float | None = None
    terms: Mapping[str, float] = field(default_factory=lambda: MappingProxyType({}))

    @classmethod
    def from_dict(cls, d: Mapping[str, Any]) -> LogEntry:
        named = {"step", "loss", "loss_smooth", "lr"}
        terms = {k: v for k, v in d.items() if k not in named and not k.startswith("val_")}
        return cls(
            step=int(d["step"]),
            val=ValidationMetrics.from_dict(d),
            loss=None if d.get("loss") is None else float(d["loss"]),
            loss_smooth=None if d.get("loss_smooth") is None else float(d["loss_smooth"]),
            lr=None if d.get("lr") is None else float(d["lr"]),
            terms=_frozen_map(terms),
        )


@dataclass(frozen=True)
class TrainResult:
    """What :func:`~chuteline.surrogate.training.train` returns.

    ``model_dir`` is None and ``stopped`` True when the run stopped at ``stop_after`` (a
    checkpoint, no model); ``val`` is then None. ``seconds`` is the optimisation's wall time in
    this run (not the data's), ``final_loss`` the smoothed training loss at the last step.
    """

    model_dir: Path | None
    steps: int
    stopped: bool
    n_parameters: int
    final_loss: float
    seconds: float
    history: tuple[LogEntry, ...]
    val: ValidationMetrics | None


# ---------------------------------------------------------------- evaluation


@dataclass(frozen=True)
class ErrorStat:
    """Mean and max of an error over the held-out configurations (``n`` of them where it is defined)."""

    mean: float
    max: float
    n: int | None = None

    @classmethod
    def from_dict(cls, d: Mapping[str, Any] | None) -> ErrorStat | None:
        if d is None:
            return None
        return cls(float(d["mean"]), float(d["max"]), None if d.get("n") is None else int(d["n"]))


@dataclass(frozen=True)
class Readoffs:
    """The Table 4 quantities read off one field (None where the field has none, e.g. no tape broke)."""

    peak_inflation_tension_N: float | None
    mean_tension_at_tape_fracture_N: float | None
    peak_snatch_load_N: float | None
    extraction_time_s: float | None
    straightening_dv_m_s: float | None

    @classmethod
    def from_dict(cls, d: Mapping[str, Any]) -> Readoffs:
        return cls(**{key: None if d.get(key) is None else float(d[key]) for _, key in TABLE4_ROWS})


@dataclass(frozen=True)
class RelativeErrors:
    """|surrogate - solver| / |solver| x 100 of each Table 4 read-off, % (paper eq. 19); None
    where either is missing."""

    peak_inflation_tension: float | None
    mean_tension_at_tape_fracture: float | None
    peak_snatch_load: float | None
    extraction_time: float | None
    straightening_dv: float | None

    @classmethod
    def from_dict(cls, d: Mapping[str, Any]) -> RelativeErrors:
        return cls(**{attr: None if d.get(key) is None else float(d[key]) for attr, key in TABLE4_ROWS})


@dataclass(frozen=True)
class Table4:
    """Relative errors over the held-out configurations, % (mean, max, count per row)."""

    peak_inflation_tension: ErrorStat | None
    mean_tension_at_tape_fracture: ErrorStat | None
    peak_snatch_load: ErrorStat | None
    extraction_time: ErrorStat | None
    straightening_dv: ErrorStat | None

    @classmethod
    def from_dict(cls, d: Mapping[str, Any]) -> Table4:
        return cls(**{attr: ErrorStat.from_dict(d.get(key)) for attr, key in TABLE4_ROWS})

    def rows(self) -> Iterator[tuple[str, ErrorStat | None]]:
        """(evaluation.json key, statistic) per row, in the table's order."""
        for attr, key in TABLE4_ROWS:
            yield key, getattr(self, attr)


@dataclass(frozen=True)
class ConfigErrors:
    """A surrogate's errors on one held-out configuration (uncorrected or with the max() correction)."""

    surrogate: Readoffs
    relative_error_pct: RelativeErrors
    rms_T_N: float
    rms_T_pct_of_snatch: float
    rms_T_vs_smoothed_N: float
    rms_T_solver_sub_resolution_N: float
    max_abs_T_error_N: float
    rms_alpha: float
    rms_v_y_m_s: float
    n_points: int

    @classmethod
    def from_dict(cls, d: Mapping[str, Any]) -> ConfigErrors:
        scalars = {f.name for f in fields(cls)} - {"surrogate", "relative_error_pct", "n_points"}
        return cls(
            surrogate=Readoffs.from_dict(d["surrogate"]),
            relative_error_pct=RelativeErrors.from_dict(d["relative_error_pct"]),
            n_points=int(d["n_points"]),
            **{k: float(d[k]) for k in scalars},
        )


@dataclass(frozen=True)
class ConfigEvaluation:
    """One held-out configuration: its tapes, the solver's read-offs and the surrogate's errors."""

    index: int
    name: str
    tape_positions_m: tuple[float, ...]
    tape_break_strength_N: tuple[float, ...]
    reference: Readoffs
    uncorrected: ConfigErrors
    corrected: ConfigErrors

    @classmethod
    def from_dict(cls, d: Mapping[str, Any]) -> ConfigEvaluation:
        return cls(
            index=int(d["index"]),
            name=str(d["name"]),
            tape_positions_m=tuple(float(x) for x in d["tapes"]["positions_m"]),
            tape_break_strength_N=tuple(float(x) for x in d["tapes"]["break_strength_N"]),
            reference=Readoffs.from_dict(d["reference"]),
            uncorrected=ConfigErrors.from_dict(d["uncorrected"]),
            corrected=ConfigErrors.from_dict(d["corrected"]),
        )


@dataclass(frozen=True)
class HeldOutErrors:
    """The errors over the evaluated held-out configurations, uncorrected or corrected.

    ``rms_T_N_pooled`` is the RMS over all their points; the other RMS fields are the mean and
    max of the per-configuration RMS.
    """

    table4: Table4
    rms_T_N_pooled: float
    rms_T_N: ErrorStat
    rms_T_pct_of_snatch: ErrorStat
    rms_T_vs_smoothed_N: ErrorStat
    rms_T_solver_sub_resolution_N: ErrorStat
    rms_alpha: ErrorStat
    rms_v_y_m_s: ErrorStat

    @classmethod
    def from_dict(cls, d: Mapping[str, Any]) -> HeldOutErrors:
        stats = {f.name for f in fields(cls)} - {"table4", "rms_T_N_pooled"}
        return cls(
            table4=Table4.from_dict(d["relative_error_pct"]),
            rms_T_N_pooled=float(d["rms_T_N_pooled"]),
            **{k: ErrorStat.from_dict(d[k]) for k in stats},
        )


@dataclass(frozen=True)
class EventTimeErrors:
    """|given - solver| of the event times, ms, per kind (None where there is none of that kind);
    ``missing`` counts events present in only one of the two."""

    reach: ErrorStat | None
    tape_break: ErrorStat | None
    stretch: ErrorStat | None
    all: ErrorStat | None
    missing: int
    p95_ms: Mapping[str, float] = field(default_factory=lambda: MappingProxyType({}))

    @classmethod
    def from_dict(cls, d: Mapping[str, Any] | None) -> EventTimeErrors | None:
        if d is None:
            return None
        kinds = {"reach": "reach", "tape_break": "break", "stretch": "stretch", "all": "all"}
        p95 = {k: d[k]["p95"] for k in kinds.values() if d.get(k) is not None}
        return cls(
            missing=int(d.get("missing", 0)),
            p95_ms=_frozen_map(p95),
            **{attr: ErrorStat.from_dict(d.get(key)) for attr, key in kinds.items()},
        )


@dataclass(frozen=True)
class EvaluationResult:
    """What :func:`~chuteline.surrogate.evaluate.evaluate` returns (evaluation.json holds the same
    numbers, with the max() correction's report per configuration).

    ``events_given`` and ``events_reduced`` are the errors of the event times the model was given
    and of the reduced model's own (``events+state`` models with tapes; else None).
    """

    model_dir: Path
    json_path: Path
    arch: str
    n_parameters: int | None
    held_out: str
    n_held_out_evaluated: int
    n_held_out: int
    events_from: str
    uncorrected: HeldOutErrors
    corrected: HeldOutErrors
    per_config: tuple[ConfigEvaluation, ...]
    events_given: EventTimeErrors | None = None
    events_reduced: EventTimeErrors | None = None
    figure: Path | None = None

    @classmethod
    def from_dict(cls, d: Mapping[str, Any], json_path: Path, figure: Path | None) -> EvaluationResult:
        ev = d.get("events") or {}
        return cls(
            model_dir=Path(d["model_dir"]),
            json_path=json_path,
            arch=str(d["arch"]),
            n_parameters=d.get("n_parameters"),
            held_out=str(d["held_out"]),
            n_held_out_evaluated=int(d["n_held_out_evaluated"]),
            n_held_out=int(d["n_held_out"]),
            events_from=str(ev.get("events_from", "reduced")),
            uncorrected=HeldOutErrors.from_dict(d["uncorrected"]),
            corrected=HeldOutErrors.from_dict(d["corrected"]),
            per_config=tuple(ConfigEvaluation.from_dict(r) for r in d["per_config"]),
            events_given=EventTimeErrors.from_dict(ev.get("given_ms")),
            events_reduced=EventTimeErrors.from_dict(ev.get("reduced_model_ms")),
            figure=figure,
        )


__all__ = [
    "TABLE4_ROWS",
    "ConfigErrors",
    "ConfigEvaluation",
    "ErrorStat",
    "EvaluationResult",
    "EventTimeErrors",
    "HeldOutErrors",
    "LogEntry",
    "Readoffs",
    "RelativeErrors",
    "Table4",
    "TrainResult",
    "ValidationMetrics",
]
