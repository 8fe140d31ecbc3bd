"""The command line and the package import only what a command needs.

Each check runs in a fresh interpreter (a subprocess), since the test process itself has
imported everything by the time it runs. These are correctness checks of the import
structure, not timings: docs/PERFORMANCE.md and benchmarks/bench_cli.py give the times.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import xarray as xr

import chuteline
from chuteline import cli

HEAVY = ("torch", "matplotlib", "dask", "distributed", "xarray", "pandas", "scipy", "numba", "pydantic")


def _loaded_after(code: str, modules: tuple[str, ...] = HEAVY) -> list[str]:
    """Which of ``modules`` a fresh interpreter has imported after running ``code``."""
    probe = (
        f"{code}\nimport json, sys\nprint(json.dumps([m for m in {list(modules)!r} if sys.modules.get(m) is not None]))"
    )
    src = str(Path(chuteline.__file__).parents[1])  # this tree's chuteline, not an installed one
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([src, os.environ.get("PYTHONPATH", "")])}
    proc = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True, env=env, timeout=300)
    assert proc.returncode == 0, proc.stderr
    return json.loads(proc.stdout.strip().splitlines()[-1])


def _run_main(argv: list[str]) -> str:
    """Code that runs the ``chuteline`` entry point with ``argv`` and survives its exit."""
    return (
        "import sys\nfrom chuteline.cli import main\n"
        f"sys.argv = ['chuteline', *{argv!r}]\n"
        "try:\n    main()\nexcept SystemExit as e:\n    assert not e.code, e.code\n"
    )


@pytest.mark.parametrize("module", ["chuteline", "chuteline.cli", "chuteline.sweep", "chuteline.prints.console"])
def test_import_loads_no_heavy_library(module):
    assert _loaded_after(f"import {module}") == []


def test_help_loads_no_heavy_library():
    assert _loaded_after(_run_main(["--help"])) == []
    # a command's help: typer itself imports pydantic to convert the command's parameters
    assert _loaded_after(_run_main(["simulate", "--help"]), tuple(m for m in HEAVY if m != "pydantic")) == []


def test_lazy_names_resolve():
    from chuteline import prints, sweep

    assert chuteline.load_config("paper-tapes6").name
    assert isinstance(chuteline.load_config("paper-tapes6"), chuteline.Config)
    assert "paper-tapes6" in chuteline.preset_names()
    assert callable(chuteline.simulate) and callable(chuteline.simulate_many)
    assert callable(sweep.load_spec) and sweep.SweepSpec.__name__ == "SweepSpec"
    assert callable(prints.summary_table)
    for mod in (chuteline, sweep, prints):
        with pytest.raises(AttributeError):
            _ = mod.no_such_name


def test_command_name():
    assert cli._command_name(["simulate", "paper-tapes6", "--out", "x"]) == "simulate"
    assert cli._command_name(["-q", "-v", "simulate"]) == "simulate"
    assert cli._command_name(["--help"]) is None
    assert cli._command_name([]) is None


def test_simulate_command_without_dask_writes_the_same_run(tmp_path):
    """``chuteline simulate`` runs as if dask were absent; its files equal the API's run with dask loaded."""
    out = tmp_path / "cmd"
    loaded = _loaded_after(
        _run_main(["simulate", "paper-tapes6", "--model", "reduced", "--out", str(out), "-q"]),
        ("dask", "distributed", "torch"),
    )
    assert loaded == []
    assert (out / "tension.png").is_file()  # figures still written by default

    import dask.array  # noqa: F401  # the API run below with dask loaded, as in a sweep worker

    ref = chuteline.simulate(chuteline.load_config("paper-tapes6"), "reduced")
    ref.save(tmp_path / "api", plots=False)

    got, want = (json.loads((p / "summary.json").read_text()) for p in (out, tmp_path / "api"))
    for key in ("provenance",):
        got.pop(key), want.pop(key)
    assert got == want
    with xr.open_dataset(out / "timeseries.nc") as a, xr.open_dataset(tmp_path / "api" / "timeseries.nc") as b:
        assert set(a.data_vars) == set(b.data_vars) and a.data_vars
        for name in a.data_vars:
            np.testing.assert_array_equal(a[name].values, b[name].values, err_msg=name)


def test_simulate_without_plots_loads_no_matplotlib(tmp_path):
    out = str(tmp_path / "r")
    code = _run_main(["simulate", "paper-tapes6", "--model", "reduced", "--out", out, "--no-plots", "-q"])
    # scipy.integrate only for the scipy integrator (solver.integrator = 'scipy')
    assert _loaded_after(code, ("matplotlib", "dask", "distributed", "torch", "scipy.integrate")) == []
    assert not list((tmp_path / "r").glob("*.png"))
