"""Provenance in summary.json and every .nc file (CF-1.10 attributes)."""

from __future__ import annotations

import json
import subprocess
import sys
from datetime import UTC, datetime

import pytest
import xarray as xr

import chuteline
from chuteline import provenance as P
from chuteline.config import load_config


@pytest.fixture(scope="module")
def run_dir(tmp_path_factory, short_lumped_run):
    out = tmp_path_factory.mktemp("prov") / "run"
    short_lumped_run.save(out, plots=False)
    return out


def test_summary_carries_provenance(run_dir):
    s = json.loads((run_dir / "summary.json").read_text())
    p = s["provenance"]
    assert p["chuteline_version"] == chuteline.__version__ and p["model"] == "lumped"
    for lib in ("numpy", "scipy", "numba", "python"):
        assert p["libraries"][lib]
    t = datetime.strptime(p["created_utc"], "%Y-%m-%dT%H:%M:%SZ").replace(tzinfo=UTC)
    assert abs((datetime.now(UTC) - t).total_seconds()) < 3600
    assert p["command"]
    if "git_commit" in p:
        assert len(p["git_commit"]) == 40 and int(p["git_commit"], 16) >= 0


@pytest.mark.parametrize("name", ["timeseries.nc", "fields.nc"])
def test_netcdf_carries_cf_and_provenance_attributes(run_dir, name):
    with xr.open_dataset(run_dir / name, engine="h5netcdf", decode_times=False) as ds:
        a = ds.attrs
        assert a["Conventions"] == "CF-1.10"
        assert a["title"] and a["source"].startswith("chuteline")
        assert a["chuteline_version"] == chuteline.__version__ and a["model"] == "lumped"
        assert a["history"].endswith(a["command"]) and a["history"].startswith(a["date_created"])
        assert "numpy=" in a["libraries"] and "scipy=" in a["libraries"]
        assert load_config(str(run_dir / "summary.json")).to_dict() == json.loads(a["config"])
        for v in list(ds.data_vars) + list(ds.coords):
            assert ds[v].attrs.get("units") is not None, v
            assert ds[v].attrs.get("long_name"), v
        assert ds["time"].attrs["standard_name"] == "time"


def test_no_git_checkout_is_not_an_error(monkeypatch, tmp_path):
    assert P._checkout_commit(tmp_path) is None  # a folder that is no checkout
    monkeypatch.setattr(P, "_checkout_commit", lambda root: None)
    monkeypatch.setattr(P, "_installed_commit", lambda: None)
    P.git_info.cache_clear()
    try:
        p = P.provenance("reduced")
        assert "git_commit" not in p and "git_commit" not in P.netcdf_attributes(p, "t")
    finally:
        P.git_info.cache_clear()


def test_provenance_does_not_import_torch():
    code = "import sys, chuteline.provenance as p; p.provenance('reduced'); print('torch' in sys.modules)"
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr
    assert r.stdout.strip() == "False"


def test_command_line_names_the_program_not_its_path():
    assert P.command_line(["/usr/bin/chuteline", "simulate", "a b"]) == "chuteline simulate 'a b'"
