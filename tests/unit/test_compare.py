"""chuteline.compare: the table holds each run's values, differences, input rows, run folders read back."""

from __future__ import annotations

import math

import pytest

from chuteline.compare import compare, read_run, unique_labels
from chuteline.config import load_config
from chuteline.errors import ChutelineError
from chuteline.io import write_result
from chuteline.models import simulate


@pytest.fixture(scope="module")
def pair():
    a = simulate(load_config("paper-tapes6"), "reduced")
    b = simulate(load_config("paper-tapes6", ["pack.friction_N=400"]), "reduced")
    return a, b


def test_table_values_and_relative_differences(pair):
    a, b = pair
    c = compare([a, b], labels=["G1", "less friction"])
    assert c.labels == ("G1", "less friction")
    t = c.table
    assert t.at["snatch_load_N", "G1"] == a.summary.snatch_load_N
    assert t.at["snatch_load_N", "less friction"] == b.summary.snatch_load_N
    rel = c.relative_pct()
    expected = 100 * (b.summary.snatch_load_N - a.summary.snatch_load_N) / a.summary.snatch_load_N
    assert rel.at["snatch_load_N", "less friction"] == pytest.approx(expected)
    assert math.isnan(rel.at["tapes_broken", "less friction"])  # counts get no percentage
    inputs = t[t.group == "input"]
    assert list(inputs.quantity) == ["input: pack.friction_N"]
    assert c.to_markdown().count("\n") == len(t) + 2


def test_needs_two_runs(pair):
    with pytest.raises(ChutelineError, match="at least two"):
        compare(pair[:1])


def test_unique_labels():
    assert unique_labels(["a", "b", "a", "a"]) == ["a", "b", "a#2", "a#3"]


def test_read_run_gives_back_the_summary(pair, tmp_path):
    a = pair[0]
    write_result(a, tmp_path / "run", plots=False)
    back = read_run(tmp_path / "run")
    for f in ("snatch_load_N", "extraction_time_s", "stagnated", "tapes_broken", "tapes", "model"):
        assert getattr(back.summary, f) == getattr(a.summary, f)
    assert back.config == a.config
    assert not back.has_fields
    assert float(back.timeseries["tension_pilot_end_N"].max()) == float(a.timeseries["tension_pilot_end_N"].max())


def test_read_run_of_an_older_version_gets_todays_names(pair, tmp_path):
    import xarray as xr

    from chuteline.naming import TIMESERIES_RENAMES

    a = pair[0]
    write_result(a, tmp_path / "run", plots=False)
    old = {new: old for old, new in TIMESERIES_RENAMES.items()}
    ts = xr.load_dataset(tmp_path / "run" / "timeseries.nc", engine="h5netcdf")
    ts = ts.rename({k: v for k, v in old.items() if k in ts})
    ts.to_netcdf(tmp_path / "run" / "timeseries.nc", engine="h5netcdf")
    back = read_run(tmp_path / "run")
    assert set(TIMESERIES_RENAMES.values()) & set(a.timeseries.data_vars) <= set(back.timeseries.data_vars)
    assert not set(TIMESERIES_RENAMES) & set(back.timeseries.data_vars)
