"""The shipped surrogate through the installed CLI: the README's query and field commands."""

from __future__ import annotations

import json
import subprocess
import sys

import numpy as np
import pytest
import xarray as xr

pytest.importorskip("torch")


def chuteline(*args, cwd=None):
    return subprocess.run(
        [sys.executable, "-m", "chuteline.cli", *args], capture_output=True, text=True, cwd=cwd, timeout=600
    )


def _g1_on_the_models_base(tmp_path) -> str:
    """The shipped model's own base (the presets may be recalibrated since) with the G1 tapes."""
    import yaml

    from chuteline.surrogate import Surrogate

    base = dict(Surrogate.pretrained("cpu").base)
    base["tapes"] = {"positions_m": [3.4, 6.9, 10.3, 13.7, 17.1, 20.6], "break_strength_N": 1500.0}
    path = tmp_path / "g1.yaml"
    path.write_text(yaml.safe_dump(base))
    return str(path)


def test_shipped_field_and_query_agree(tmp_path):
    out = tmp_path / "sur.nc"
    g1 = _g1_on_the_models_base(tmp_path)
    r = chuteline("field", "cpu", "--config", g1, "--out", str(out), "--dt-ms", "5")
    assert r.returncode == 0, r.stderr
    with xr.open_dataset(out, engine="h5netcdf") as ds:
        T = ds["tension_N"]
        assert T.dims == ("time", "s_norm") and T.attrs["units"] == "N"
        assert float(T.min()) >= 0.0 and 2000.0 < float(T.max()) < 5000.0  # the snatch is there
        it = int(np.argmin(np.abs(ds["time"].values - 1.1)))
        js = int(np.argmin(np.abs(ds["s_norm"].values - 0.5)))
        t, s, T_grid = float(ds["time"][it]), float(ds["s_norm"][js]), float(T[it, js])
    q = chuteline("query", "cpu", "--config", g1, "--t", f"{t!r}", "--s", f"{s!r}")
    assert q.returncode == 0, q.stderr
    assert json.loads(q.stdout)["tension_N"] == pytest.approx(T_grid, rel=1e-4, abs=1e-3)
    x = str(tmp_path / "x.nc")
    bad = chuteline("field", "cpu", "--config", g1, "--out", x, "--set", "flight.v0_m_s=70")
    assert bad.returncode == 2 and len(bad.stderr.strip().splitlines()) == 1 and not (tmp_path / "x.nc").exists()
