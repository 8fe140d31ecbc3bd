"""The models' public face: the registry of models by name and ``simulate`` (as scipy's solve_ivp keeps its methods).

A model is an object meeting :class:`Model` (a ``name``, its :class:`Capabilities`,
``simulate(config, *, record=True)``), put in the table by :func:`register_model`; the reduced
and lumped models register themselves here. ``simulate(config, model="reduced")`` runs one by
name and returns a :class:`~chuteline.results.SimulationResult`. ``model="auto"`` runs the
reduced model and, where :func:`chuteline.adequacy.assess` refers it to the lumped model, the
lumped model; the summary's ``model_choice`` records which ran and why. How to add a model:
docs/ARCHITECTURE.md.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Iterator, Mapping
from typing import Any

from chuteline.config import T_END_LIMIT_S, Config, derive
from chuteline.errors import SimulationError
from chuteline.models._registry import (
    AUTO,
    Capabilities,
    Model,
    available_models,
    check_model_name,
    check_tape_laws,
    get_model,
    register_model,
    source_files,
    source_fingerprint,
    unregister_model,
)
from chuteline.models.lumped import LumpedModel, simulate_lumped
from chuteline.models.reduced import ReducedModel, simulate_reduced
from chuteline.results import SimulationResult, review, snatch_peak_reached

register_model(ReducedModel())
register_model(LumpedModel())


class _SimulateTable(Mapping[str, Any]):
    """A read-only view of the registry: model name -> its ``simulate``."""

    def __getitem__(self, name: str) -> Any:
        if name not in available_models():
            raise KeyError(name)
        return get_model(name).simulate

    def __iter__(self) -> Iterator[str]:
        return iter(available_models())

    def __len__(self) -> int:
        return len(available_models())


#: the registered models' ``simulate`` by name (a live view of the registry)
MODELS: Mapping[str, Any] = _SimulateTable()


def __getattr__(name: str) -> Any:
    if name == "MODEL_NAMES":  # the registered names and "auto", as of now
        return available_models(auto=True)
    raise AttributeError(f"module 'chuteline.models' has no attribute {name!r}")


def _run(model: Model, config: Config, record: bool) -> SimulationResult:
    """One model run; arithmetic that fails on the inputs is a one-line :class:`SimulationError`."""
    from chuteline.resources import check_run

    try:
        check_run(config, model.name, record=record)
        return model.simulate(config, record=record)
    except (OverflowError, FloatingPointError, ZeroDivisionError, ValueError) as err:
        msg = str(err).splitlines()[0] if str(err) else type(err).__name__
        raise SimulationError(
            f"the model cannot run this configuration: {msg[:200]} ({type(err).__name__}; a parameter is "
            "outside the range the model computes)"
        ) from None


MAX_EXTENSIONS = 4  # a run that still ends before its snatch peak after this many is refused
PEAK_SEARCH_S = 2.0  # a snatch peak comes within this time of line stretch (the paper presets: 0.1 s)


def simulate_auto(config: Config, *, record: bool = True) -> SimulationResult:
    """The reduced model where :func:`chuteline.adequacy.assess` trusts it, else the lumped model.

    The returned summary carries ``adequacy`` (the reduced run's) and ``model_choice``:
    ``{"requested": "auto", "model": <the model that ran>, "reasons": [...]}``.
    """
    reduced = simulate(config, "reduced", record=record)
    adequacy = reduced.summary.extra["adequacy"]
    result = simulate(config, "lumped", record=record) if adequacy["use_lumped"] else reduced
    choice = {
        "requested": "auto",
        "model": result.summary.model,
        "reasons": adequacy["reasons"] or ["the reduced model is inside its domain (docs/REDUCED_MODEL.md)"],
    }
    s = result.summary
    warnings = s.warnings
    if result is not reduced:  # the reduced run's advice has been followed
        warnings = tuple(w for w in warnings if "use --model lumped" not in w)
    extra = {**s.extra, "adequacy": adequacy, "model_choice": choice}
    return result.replace(summary=dataclasses.replace(s, warnings=warnings, extra=extra))


def simulate(config: Config, model: str = "reduced", *, record: bool = True) -> SimulationResult:
    """Run ``model`` (a registered model's name, or ``"auto"``: :func:`simulate_auto`) on ``config``.

    ``record=False`` asks for the summary only: the reduced model then skips its time series
    (several times faster); the lumped model needs its series for the summary and keeps them.

    A run that stretches the line but ends before the snatch peak
    (:func:`~chuteline.results.snatch_peak_reached`) would report the load at its last
    instant as the snatch; it is rerun with ``solver.t_end_s`` extended (at least doubled
    past line stretch, up to the field's limit) and says so in its warnings; the result's
    config holds the extended end time. If the peak is still not reached, the run raises
    :class:`~chuteline.errors.SimulationError` instead of reporting the tension at its end as
    the snatch load; a run with no peak at all in :data:`PEAK_SEARCH_S` after line stretch
    (the line never loads again) says so in its warnings. Every result goes through
    :func:`~chuteline.results.review` (undecided runs and runs outside the model's validity
    flagged in the warnings).
    """
    if check_model_name(model) == AUTO:
        return simulate_auto(config, record=record)
    fn = get_model(model)
    check_tape_laws(fn, config)
    t_asked = config.solver.t_end_s
    result = _run(fn, config, record)
    for _ in range(MAX_EXTENSIONS):
        t_end = result.config.solver.t_end_s
        t_st = result.summary.extraction_time_s
        if snatch_peak_reached(result.summary, t_end) or t_end >= T_END_LIMIT_S:
            break
        if t_st is not None and t_end - t_st >= PEAK_SEARCH_S:
            break  # long enough after stretch: a longer run would not find a peak either
        t_st = t_end if t_st is None else t_st
        t_new = min(T_END_LIMIT_S, max(2.0 * t_end, t_st + 2.0 * (t_end - t_st) + 0.2))
        config = derive(config, {"solver.t_end_s": t_new})
        result = _run(fn, config, record)
    t_end = result.config.solver.t_end_s
    notes = []
    if not snatch_peak_reached(result.summary, t_end):
        s = result.summary
        if t_end - (s.extraction_time_s or 0.0) < PEAK_SEARCH_S:
            raise SimulationError(
                f"solver.t_end_s: the run ends at {t_end:g} s before its snatch peak (line stretch at "
                f"{s.extraction_time_s:.4g} s); give a longer solver.t_end_s"
            )
        notes.append(
            f"no snatch peak in the {t_end - s.extraction_time_s:.3g} s after line stretch at "
            f"{s.extraction_time_s:.4g} s (the line did not load again): snatch_load_N is the tension "
            "at line stretch, not a peak"
        )
    if t_end != t_asked:
        notes.insert(
            0,
            f"solver.t_end_s = {t_asked:g} s ended too soon after line stretch to find the snatch peak; "
            f"the run was extended to {t_end:g} s (the config in this summary)",
        )
    if notes:
        result = result.replace(
            summary=dataclasses.replace(result.summary, warnings=(*notes, *result.summary.warnings))
        )
    return review(result)


from chuteline.models.batch import BatchError, RunFailure, simulate_many  # noqa: E402 - uses simulate

__all__ = [
    "AUTO",
    "MODELS",
    "BatchError",
    "Capabilities",
    "Model",
    "RunFailure",
    "available_models",
    "check_model_name",
    "check_tape_laws",
    "get_model",
    "register_model",
    "simulate",
    "simulate_auto",
    "simulate_lumped",
    "simulate_many",
    "simulate_reduced",
    "source_files",
    "source_fingerprint",
    "unregister_model",
]
