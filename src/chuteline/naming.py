"""Names of the written quantities: the unit suffixes, and the names older versions wrote.

The rule is in docs/NAMING.md: a name ends in the unit of its value (``_s`` seconds, ``_m``
metres, ``_N`` newtons, ``_N_per_s`` newtons per second, ``_N_s`` newton seconds, ``_m_s``
metres per second, ...); a normalised arc length is ``s_norm``. The tables below map the names
that chuteline 0.1.0 wrote to today's, so that an old summary.json, timeseries.nc or fields.nc
still reads (:func:`upgrade_summary`, :func:`upgrade_dataset`).
"""

from __future__ import annotations

from typing import Any

import xarray as xr

#: Unit suffixes and what they mean (docs/NAMING.md prints this table).
SUFFIXES: dict[str, str] = {
    "_s": "seconds",
    "_ms": "milliseconds",
    "_m": "metres",
    "_m2": "square metres",
    "_kg": "kilograms",
    "_kg_m": "kilograms per metre",
    "_N": "newtons (bundle forces unless the name says per line)",
    "_N_per_s": "newtons per second (a loading rate)",
    "_N_s": "newton seconds (an impulse)",
    "_m_s": "metres per second",
    "_kg_m_s": "kilogram metres per second (a momentum)",
    "_J": "joules",
    "_Pa": "pascals",
    "_pct": "per cent",
    "s_norm": "normalised arc length, 0 at the payload end, 1 at the pilot-chute end (no unit)",
}

#: long_name of the ``s_norm`` coordinate in every fields.nc.
ARC_LONG_NAME = "normalised arc length, 0 payload, 1 pilot chute"

#: summary.json keys (top level) renamed since 0.1.0: old -> new.
SUMMARY_RENAMES: dict[str, str] = {
    "snatch_location_s": "snatch_location_s_norm",
    "max_tension_s": "max_tension_s_norm",
    "max_dT_dt_N_s": "max_dT_dt_N_per_s",
    "max_dT_dt_s": "max_dT_dt_s_norm",
}

#: timeseries.nc variables renamed since 0.1.0 (both models): old -> new.
TIMESERIES_RENAMES: dict[str, str] = {
    "x_payload_m": "payload_along_path_m",
    "v_payload_m_s": "payload_v_along_path_m_s",
    "x_pilot_chute_m": "pilot_chute_along_path_m",
    "v_pilot_chute_m_s": "pilot_chute_v_along_path_m_s",
}

#: fields.nc variables and coordinates renamed since 0.1.0 (lumped model, surrogate field): old -> new.
FIELDS_RENAMES: dict[str, str] = {
    "s": "s_norm",
    "v_x": "v_x_m_s",
    "v_y": "v_y_m_s",
    "x": "x_m",
    "y": "y_m",
    "dT_dt": "dT_dt_N_per_s",
}

#: Study table columns and findings keys renamed since 0.1.0: old -> new (None: column dropped).
STUDY_RENAMES: dict[str, str | None] = {
    "dv_m_s": "straightening_dv_m_s",
    "max_loading_rate_N_s": "max_loading_rate_N_per_s",
    "max_loading_rate_no_tapes_N_s": "max_loading_rate_no_tapes_N_per_s",
    "max_loading_rate_with_tapes_N_s": "max_loading_rate_with_tapes_N_per_s",
    "max_dT_dt_at_bends_N_s": "max_dT_dt_at_bends_N_per_s",
    "max_dT_dt_elsewhere_N_s": "max_dT_dt_elsewhere_N_per_s",
    "max_dT_dt_at_tapes_N_s": "max_dT_dt_at_tapes_N_per_s",
    "fold_bends_s_range": "fold_bends_s_norm_range",
    "s_target": "s_norm_target",
    "s_node": "s_norm_node",
    "straightening_tension_N": None,
}

#: Surrogate evaluation metrics renamed since 0.1.0: old -> new.
SURROGATE_RENAMES: dict[str, str] = {
    "dv_m_s": "straightening_dv_m_s",
}


def upgrade_summary(data: dict[str, Any]) -> dict[str, Any]:
    """A summary.json mapping with the keys of older versions renamed to today's (a copy).

    A key present under both names keeps today's value.
    """
    out = dict(data)
    for old, new in SUMMARY_RENAMES.items():
        if old in out:
            value = out.pop(old)
            out.setdefault(new, value)
    return out


def upgrade_dataset(ds: xr.Dataset) -> xr.Dataset:
    """A time series or field with the variable and coordinate names of older versions renamed."""
    names = {**TIMESERIES_RENAMES, **FIELDS_RENAMES}
    present = set(ds.variables) | set(ds.dims)
    renames = {old: new for old, new in names.items() if old in present and new not in present}
    return ds.rename(renames) if renames else ds


__all__ = [
    "ARC_LONG_NAME",
    "FIELDS_RENAMES",
    "STUDY_RENAMES",
    "SUFFIXES",
    "SUMMARY_RENAMES",
    "SURROGATE_RENAMES",
    "TIMESERIES_RENAMES",
    "upgrade_dataset",
    "upgrade_summary",
]
