"""The names, units and dimensions of the variables a model's results hold (time series and field).

Every model writes the :data:`SERIES` variables in its time series (dimension ``time``, in s),
whatever else it adds; a model that has a field (``Capabilities.has_field``) writes the
:data:`FIELD` variables on (``time``, ``s_norm``). Code that reads results (plots, studies,
calibration, the surrogate's data, comparisons with flight tests) may rely on these names and
units for any registered model; :func:`check_result` is the test of that promise, and
docs/ARCHITECTURE.md ("To add a model") states it as a rule.

Conventions (docs/MODEL.md section 1): SI units; "along path" is along the initial flight path,
positive forward and down the path; tensions are whole-bundle forces; ``s_norm`` is the
normalised arc length, 0 at the payload and 1 at the pilot chute. The ``long_name`` a model
writes may say more than the one here (e.g. which segment a tension is read on); the units
must be these.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any


@dataclass(frozen=True)
class Variable:
    """One variable of a result: its name, its units (UDUNITS spelling) and what it is."""

    name: str
    units: str
    long_name: str
    dims: tuple[str, ...]


def _series(name: str, units: str, long_name: str) -> Variable:
    return Variable(name, units, long_name, ("time",))


def _field(name: str, units: str, long_name: str) -> Variable:
    return Variable(name, units, long_name, ("time", "s_norm"))


#: the time series every model writes (dimension ``time``)
SERIES: tuple[Variable, ...] = (
    _series("payload_along_path_m", "m", "payload position along the flight path"),
    _series("payload_v_along_path_m_s", "m/s", "payload velocity along the flight path"),
    _series("pilot_chute_along_path_m", "m", "pilot-chute position along the flight path"),
    _series("pilot_chute_v_along_path_m_s", "m/s", "pilot-chute velocity along the flight path"),
    _series("extracted_length_m", "m", "extracted (unstretched) line length"),
    _series("tension_pilot_end_N", "N", "bundle tension at the pilot-chute end"),
    _series("tension_pack_mouth_N", "N", "bundle tension at the pack mouth"),
    _series("cds_m2", "m^2", "pilot-chute drag area"),
)

#: the field a model with ``Capabilities.has_field`` writes (dimensions ``time``, ``s_norm``)
FIELD: tuple[Variable, ...] = (
    _field("tension_N", "N", "bundle tension"),
    _field("alpha", "1", "deployment: 0 stowed, 1 deployed"),
    _field("v_x_m_s", "m/s", "velocity, x (horizontal)"),
    _field("v_y_m_s", "m/s", "velocity, y (up)"),
    _field("x_m", "m", "position, x (horizontal, from the payload's start)"),
    _field("y_m", "m", "position, y (up, from the payload's start)"),
)

#: the coordinates: time (s) and the normalised arc length (1)
COORDS: tuple[Variable, ...] = (
    Variable("time", "s", "time", ("time",)),
    Variable("s_norm", "1", "normalised arc length, 0 payload, 1 pilot chute", ("s_norm",)),
)

_ALL = {v.name: v for v in (*SERIES, *FIELD, *COORDS)}


def variable(name: str) -> Variable:
    """The :class:`Variable` called ``name``; KeyError naming the known ones if there is none."""
    try:
        return _ALL[name]
    except KeyError:
        raise KeyError(f"{name!r} is not a result variable; known: {', '.join(_ALL)}") from None


def attrs(name: str, long_name: str | None = None) -> dict[str, str]:
    """netCDF attributes of ``name``: its units and its long name (``long_name`` may refine it)."""
    v = variable(name)
    return {"units": v.units, "long_name": long_name or v.long_name}


def _check(ds: Any, wanted: tuple[Variable, ...], what: str) -> list[str]:
    bad = []
    for v in wanted:
        if v.name not in ds.variables:
            bad.append(f"{what} lacks {v.name}")
            continue
        got = ds[v.name]
        if tuple(got.dims) != v.dims:
            bad.append(f"{what}.{v.name} has dims {tuple(got.dims)}, not {v.dims}")
        if got.attrs.get("units") != v.units:
            bad.append(f"{what}.{v.name} has units {got.attrs.get('units')!r}, not {v.units!r}")
    return bad


def check_result(result: Any, has_field: bool) -> list[str]:
    """What a :class:`~chuteline.results.SimulationResult` lacks of this schema (empty: it meets it).

    Parameters
    ----------
    result
        A recorded result (``record=True``).
    has_field
        The model's ``Capabilities.has_field``: its field is checked too.

    Returns
    -------
    list of str
        One line per missing variable, wrong dimension or wrong unit.
    """
    bad = _check(result.timeseries, (COORDS[0], *SERIES), "timeseries")
    if has_field:
        bad += _check(result.fields, (*COORDS, *FIELD), "fields")
    return bad
