"""The naming rule (docs/NAMING.md): every written name's suffix agrees with its unit."""

from __future__ import annotations

import numpy as np
import pytest
import xarray as xr

from chuteline.naming import (
    FIELDS_RENAMES,
    SUMMARY_RENAMES,
    TIMESERIES_RENAMES,
    upgrade_dataset,
    upgrade_summary,
)

#: The netCDF ``units`` attribute each suffix stands for, longest suffix first.
UNITS_OF_SUFFIX = [
    ("_kg_m_s", "kg m/s"),
    ("_N_per_s", "N/s"),
    ("_N_s", "N s"),
    ("_m_s", "m/s"),
    ("_m2", "m^2"),
    ("_ms", "ms"),
    ("_J", "J"),
    ("_N", "N"),
    ("_m", "m"),
    ("_s", "s"),
]


def _unit_of(name: str) -> str:
    for suffix, unit in UNITS_OF_SUFFIX:
        if name.endswith(suffix):
            return unit
    return "1"


@pytest.fixture
def lumped_short(short_lumped_run):
    return short_lumped_run


@pytest.fixture
def reduced_run(short_reduced_run):
    return short_reduced_run


@pytest.mark.parametrize("which", ["reduced", "lumped"])
def test_every_netcdf_variable_has_the_unit_its_name_says(which, lumped_short, reduced_run):
    res = lumped_short if which == "lumped" else reduced_run
    datasets = [res.timeseries] + ([res.fields] if res.has_fields else [])
    for ds in datasets:
        for name in ds.data_vars:
            expected = "1" if name in ("stage", "mouth_node", "alpha") else _unit_of(name)
            assert ds[name].attrs["units"] == expected, name
            assert ds[name].attrs.get("long_name"), name
    if res.has_fields:
        assert res.fields["tension_N"].dims == ("time", "s_norm")
        assert res.fields["s_norm"].attrs["units"] == "1"


def test_summary_arc_lengths_are_normalised_and_times_within_the_run(lumped_short):
    d = lumped_short.summary_dict()
    t_end = lumped_short.config.solver.t_end_s
    arc = [k for k in d if k.endswith("_s_norm")]
    assert {"snatch_location_s_norm", "max_tension_s_norm", "max_dT_dt_s_norm"} <= set(arc)
    for k in arc:
        assert 0.0 <= d[k] <= 1.0, k
    times = [k for k in d if k.endswith("_time_s") and d[k] is not None]
    assert times
    for k in times:
        assert 0.0 <= d[k] <= t_end + 1e-9, k
    # no key carries an old name
    assert not set(d) & set(SUMMARY_RENAMES)
    assert not set(lumped_short.timeseries.data_vars) & set(TIMESERIES_RENAMES)
    assert not set(lumped_short.fields.variables) & set(FIELDS_RENAMES)


def test_upgrade_summary_maps_old_keys_and_keeps_new_ones():
    old = {"snatch_location_s": 0.2, "max_dT_dt_N_s": 5.0e5, "snatch_load_N": 3000.0}
    new = upgrade_summary(old)
    assert new == {"snatch_location_s_norm": 0.2, "max_dT_dt_N_per_s": 5.0e5, "snatch_load_N": 3000.0}
    assert "snatch_location_s" in old  # the input is not changed
    both = upgrade_summary({"max_tension_s": 0.1, "max_tension_s_norm": 0.3})
    assert both == {"max_tension_s_norm": 0.3}


def test_upgrade_dataset_renames_old_variables_and_the_arc_coordinate():
    t, s = np.linspace(0, 1, 4), np.linspace(0, 1, 3)
    old = xr.Dataset(
        {"tension_N": (("time", "s"), np.ones((4, 3))), "v_y": (("time", "s"), np.zeros((4, 3)))},
        coords={"time": t, "s": s},
    )
    new = upgrade_dataset(old)
    assert set(new.data_vars) == {"tension_N", "v_y_m_s"}
    assert new["tension_N"].dims == ("time", "s_norm")
    np.testing.assert_array_equal(new["s_norm"].values, s)
    ts = upgrade_dataset(xr.Dataset({"x_payload_m": ("time", t)}, coords={"time": t}))
    assert list(ts.data_vars) == ["payload_along_path_m"]
