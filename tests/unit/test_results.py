"""The result objects for notebooks: load_result, reprs, plot, save, fields of the reduced model."""

from __future__ import annotations

import json
import subprocess
import sys

import numpy as np
import pytest
import xarray as xr
from matplotlib.figure import Figure

import chuteline
from chuteline.errors import ChutelineError
from chuteline.results import NoFieldError, SimulationResult, Summary


@pytest.fixture
def lumped(short_lumped_run):
    return short_lumped_run


@pytest.fixture
def reduced(short_reduced_run):
    return short_reduced_run


@pytest.mark.parametrize("which", ["reduced", "lumped"])
def test_load_result_gives_back_what_was_saved(which, lumped, reduced, tmp_path):
    res = lumped if which == "lumped" else reduced
    res.save(tmp_path / "run", plots=False)
    back = chuteline.load_result(tmp_path / "run")
    assert isinstance(back, SimulationResult)
    assert back.config == res.config
    assert back.summary == res.summary
    xr.testing.assert_identical(back.timeseries, res.timeseries)
    assert back.has_fields == res.has_fields
    if res.has_fields:
        xr.testing.assert_identical(back.fields, res.fields)
    assert back.provenance["model"] == which and back.provenance["chuteline_version"] == chuteline.__version__
    # the summary.json path works as well as the folder
    assert chuteline.load_result(tmp_path / "run" / "summary.json").summary == res.summary


def test_saving_a_loaded_result_keeps_its_provenance(reduced, tmp_path):
    reduced.save(tmp_path / "a", plots=False)
    first = json.loads((tmp_path / "a" / "summary.json").read_text())["provenance"]
    chuteline.load_result(tmp_path / "a").save(tmp_path / "b", plots=False)
    assert json.loads((tmp_path / "b" / "summary.json").read_text())["provenance"] == first
    # the .nc history keeps the run's line and adds the new writing's (CF audit trail)
    with xr.open_dataset(tmp_path / "b" / "timeseries.nc", engine="h5netcdf", decode_times=False) as ds:
        lines = ds.attrs["history"].splitlines()
    assert len(lines) == 2 and lines[0] == f"{first['created_utc']}: {first['command']}"


def test_save_writes_what_the_cli_writes(reduced, tmp_path):
    reduced.save(tmp_path / "api")
    r = subprocess.run(
        [sys.executable, "-m", "chuteline.cli", "simulate", "paper-tapes6", "--set", "solver.t_end_s=1.3"]
        + ["--out", str(tmp_path / "cli")],
        capture_output=True,
        text=True,
        timeout=600,
    )
    assert r.returncode == 0, r.stderr
    assert {p.name for p in (tmp_path / "api").iterdir()} == {p.name for p in (tmp_path / "cli").iterdir()}
    a = json.loads((tmp_path / "api" / "summary.json").read_text())
    c = json.loads((tmp_path / "cli" / "summary.json").read_text())
    assert a.pop("provenance")["command"] != c.pop("provenance")["command"]
    assert a == c


def test_load_result_of_a_folder_that_is_no_run(tmp_path):
    with pytest.raises(ChutelineError, match="no summary.json"):
        chuteline.load_result(tmp_path)
    (tmp_path / "summary.json").write_text("{}")
    with pytest.raises(ChutelineError, match="no timeseries.nc"):
        chuteline.load_result(tmp_path)


def test_a_summary_missing_a_key_is_a_one_line_error(reduced, tmp_path):
    reduced.save(tmp_path / "run", plots=False)
    d = json.loads((tmp_path / "run" / "summary.json").read_text())
    del d["snatch_load_N"]
    (tmp_path / "run" / "summary.json").write_text(json.dumps(d))
    with pytest.raises(ChutelineError, match="missing key 'snatch_load_N'"):
        chuteline.load_result(tmp_path / "run")


def test_reduced_fields_raise_a_clear_error(reduced):
    assert not reduced.has_fields
    with pytest.raises(NoFieldError, match="--model lumped"):
        _ = reduced.fields
    with pytest.raises(ChutelineError):  # a user error like the others
        _ = reduced.fields["tension_N"]
    assert getattr(reduced, "fields", None) is None


def test_replace_keeps_the_field(lumped, reduced):
    r2 = lumped.replace(provenance={"model": "lumped"})
    assert r2.fields is lumped.fields and r2.provenance == {"model": "lumped"}
    assert not reduced.replace(provenance={}).has_fields


def test_reprs_are_short_and_html_is_a_table(lumped, reduced):
    for res in (lumped, reduced):
        text = repr(res)
        assert len(text) < 300 and "\n" not in text
        assert f"{res.summary.snatch_load_N:.0f} N" in text and res.summary.model in text
        assert len(repr(res.summary)) < 200
        html = res._repr_html_()
        assert html.startswith("<table>") and html.count("<tr>") == 12  # header + 11 rows
        assert f"{res.summary.snatch_load_N:.0f} N" in html
        assert res.summary._repr_html_().startswith("<table>")
    assert "field " in repr(lumped)
    assert "field" not in repr(reduced)


def test_plot_returns_figures(lumped, reduced):
    fig = reduced.plot()
    assert isinstance(fig, Figure) and fig.axes[0].get_ylabel().startswith("bundle tension")
    assert len(lumped.plot("particles").axes) == 2
    assert lumped.plot("field_tension") is not None and lumped.plot("line_shape") is not None
    with pytest.raises(ValueError, match="field result"):
        reduced.plot("particles")
    with pytest.raises(ValueError, match="unknown figure"):
        reduced.plot("nope")


def test_summary_from_dict_maps_old_names_and_keeps_extra(lumped):
    d = lumped.summary_dict()
    d["snatch_location_s"] = d.pop("snatch_location_s_norm")
    s = Summary.from_dict(d)
    assert s == lumped.summary
    assert s.extra["snatch_location_s_norm"] == lumped.summary.extra["snatch_location_s_norm"]


def test_import_and_use_do_not_change_the_matplotlib_backend(tmp_path):
    code = f"""
import matplotlib
matplotlib.use("svg")
import chuteline
res = chuteline.simulate(chuteline.load_config("paper-tapes6", ["solver.t_end_s=1.2"]))
res.save({str(tmp_path / "run")!r})
res.plot()
chuteline.load_result({str(tmp_path / "run")!r})
print(matplotlib.get_backend())
"""
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, r.stderr
    assert r.stdout.strip() == "svg"
    assert (tmp_path / "run" / "tension.png").read_bytes()[:4] == b"\x89PNG"


def test_arrays_survive_the_round_trip_exactly(lumped, tmp_path):
    lumped.save(tmp_path / "run", plots=False)
    back = chuteline.load_result(tmp_path / "run")
    np.testing.assert_array_equal(back.fields["tension_N"].values, lumped.fields["tension_N"].values)


def test_reduced_solution_is_the_recorded_series_at_output_times_and_finer_between(reduced):
    sol = reduced.solution
    assert sol.exact and sol.t_final_s == pytest.approx(reduced.config.solver.t_end_s)
    t = reduced.timeseries["time"].values
    got = sol(t)
    for name in ("tension_pilot_end_N", "extracted_length_m", "payload_v_along_path_m_s"):
        np.testing.assert_array_equal(got[name], reduced.timeseries[name].values, err_msg=name)
    # between two output steps around line stretch the continuous solution is not the chord
    t_st = reduced.summary.extraction_time_s
    fine = np.linspace(t_st, t_st + 0.02, 401)
    dense = sol(fine)["tension_pilot_end_N"]
    chord = np.interp(fine, t, reduced.timeseries["tension_pilot_end_N"].values)
    assert np.max(np.abs(dense - chord)) > 1e-3 * np.max(np.abs(dense))


def test_a_summary_only_reduced_run_keeps_its_continuous_solution(reduced):
    from chuteline.models import get_model

    bare = get_model("reduced").simulate(reduced.config, record=False)
    assert len(bare.timeseries.variables) == 0
    t = reduced.timeseries["time"].values[::7]
    np.testing.assert_array_equal(
        bare.solution(t)["tension_pack_mouth_N"], reduced.timeseries["tension_pack_mouth_N"].values[::7]
    )
    assert bare.replace(summary=bare.summary).solution is bare.solution  # replace keeps it


def test_the_lumped_solution_interpolates_its_series_and_a_pickled_result_drops_the_dense_one(lumped, reduced):
    import pickle

    sol = lumped.solution
    assert not sol.exact and sol.switch_times_s.size == 0
    t = lumped.timeseries["time"].values
    mid = 0.5 * (t[3:-1] + t[4:])
    T = lumped.timeseries["tension_pilot_end_N"].values
    np.testing.assert_allclose(sol(mid)["tension_pilot_end_N"], 0.5 * (T[3:-1] + T[4:]), rtol=1e-12, atol=1e-9)
    back = pickle.loads(pickle.dumps(reduced))
    assert back.summary == reduced.summary and not back.solution.exact
    tr = reduced.timeseries["time"].values[:50]
    np.testing.assert_array_equal(back.solution(tr)["cds_m2"], reduced.timeseries["cds_m2"].values[:50])
    empty = SimulationResult(config=reduced.config, summary=reduced.summary, timeseries=xr.Dataset())
    assert empty.solution is None
