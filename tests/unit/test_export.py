"""Export of a run's time series and field as CSV / Parquet tables."""

from __future__ import annotations

import json

import numpy as np
import pandas as pd
import pyarrow.parquet as pq
import pytest

from chuteline.config import load_config
from chuteline.errors import ChutelineError
from chuteline.export import export_run
from chuteline.models import simulate


@pytest.fixture(scope="module")
def lumped_dir(tmp_path_factory, short_lumped_run):
    out = tmp_path_factory.mktemp("exp") / "run"
    res = short_lumped_run
    res.save(out, plots=False)
    return out, res


def test_csv_holds_the_series_and_the_field(lumped_dir, tmp_path):
    run, res = lumped_dir
    files = export_run(run, "csv", tmp_path / "x")
    assert {"timeseries.csv", "fields.csv", "units.json"} <= {p.name for p in files}
    ts = pd.read_csv(tmp_path / "x" / "timeseries.csv")
    assert list(ts.columns) == ["time_s", *res.timeseries.data_vars]
    np.testing.assert_array_equal(ts["time_s"].to_numpy(), res.timeseries["time"].values)
    np.testing.assert_array_equal(ts["tension_pilot_end_N"].to_numpy(), res.timeseries["tension_pilot_end_N"].values)
    f = pd.read_csv(tmp_path / "x" / "fields.csv")
    nt, ns = res.fields.sizes["time"], res.fields.sizes["s_norm"]
    assert len(f) == nt * ns and list(f.columns[:2]) == ["time_s", "s_norm"]
    on_grid = [v for v in res.fields.data_vars if res.fields[v].dims == ("time", "s_norm")]
    assert list(f.columns[2:]) == on_grid
    # one row per (time, node): the row of node j at step i holds T[i, j]
    i, j = nt // 2, ns // 3
    row = f.iloc[i * ns + j]
    assert row["s_norm"] == res.fields["s_norm"].values[j]
    assert row["tension_N"] == res.fields["tension_N"].values[i, j]
    for dims in {res.fields[v].dims for v in res.fields.data_vars} - {("time", "s_norm")}:
        other = pd.read_csv(tmp_path / "x" / f"fields_{dims[-1]}.csv")  # e.g. per segment
        assert len(other) == res.fields.sizes[dims[0]] * res.fields.sizes[dims[-1]]
    units = json.loads((tmp_path / "x" / "units.json").read_text())
    assert units["fields.csv"]["dT_dt_N_per_s"]["units"] == "N/s"
    assert units["timeseries.csv"]["time_s"]["units"] == "s"


def test_parquet_carries_units_in_its_schema_and_keeps_the_csv_units(lumped_dir, tmp_path):
    run, res = lumped_dir
    export_run(run, "csv", tmp_path)
    export_run(run, "parquet", tmp_path)
    schema = pq.read_schema(tmp_path / "timeseries.parquet")
    assert schema.field("payload_v_along_path_m_s").metadata[b"units"] == b"m/s"
    back = pd.read_parquet(tmp_path / "fields.parquet")
    assert len(back) == res.fields.sizes["time"] * res.fields.sizes["s_norm"]
    np.testing.assert_array_equal(
        back["v_y_m_s"].to_numpy().reshape(res.fields["v_y_m_s"].shape), res.fields["v_y_m_s"].values
    )
    units = json.loads((tmp_path / "units.json").read_text())
    assert {"timeseries.csv", "fields.csv", "timeseries.parquet", "fields.parquet"} <= set(units)


def test_reduced_run_exports_its_series_only(tmp_path):
    run = tmp_path / "run"
    simulate(load_config("paper-tapes6", ["solver.t_end_s=1.3"])).save(run, plots=False)
    files = export_run(run, "csv")
    assert {p.name for p in files} == {"timeseries.csv", "units.json"}
    assert (run / "timeseries.csv").is_file() and not (run / "fields.csv").exists()


def test_bad_input_writes_nothing(lumped_dir, tmp_path):
    run, _ = lumped_dir
    with pytest.raises(ChutelineError, match="--format 'xlsx'"):
        export_run(run, "xlsx", tmp_path / "a")
    with pytest.raises(ChutelineError, match="no timeseries.nc"):
        export_run(tmp_path, "csv", tmp_path / "b")
    assert not (tmp_path / "a").exists() and not (tmp_path / "b").exists()
