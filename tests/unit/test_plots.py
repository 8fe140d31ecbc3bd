"""Figures: each file is written (no pixel tests), slack drawn as zero, the backend left alone."""

from __future__ import annotations

import json
import subprocess
import sys

import numpy as np
import pandas as pd
import pytest

from chuteline.config import load_config
from chuteline.models import simulate
from chuteline.plots import RUN_FIGURES, plot_result
from chuteline.plots._figure import nonnegative, spans

CHEAP_LUMPED = ["lumped.n_nodes=40", "solver.t_end_s=1.6"]


@pytest.fixture(scope="module")
def lumped():
    return simulate(load_config("paper-tapes6", CHEAP_LUMPED), "lumped")


def test_reduced_run_writes_tension_and_snatch(tmp_path):
    r = simulate(load_config("paper-tapes6"), "reduced")
    names = {p.name for p in plot_result(r, tmp_path)}
    assert names == {"tension.png", "snatch.png"}
    for n in names:
        assert (tmp_path / n).stat().st_size > 10_000


def test_field_run_writes_every_figure(lumped, tmp_path):
    names = {p.name for p in plot_result(lumped, tmp_path)}
    assert names == set(RUN_FIGURES)
    for n in names:
        assert (tmp_path / n).stat().st_size > 10_000


def test_stagnated_run_has_no_snatch_zoom(tmp_path):
    r = simulate(load_config("paper-tapes6", ["tapes.break_strength_N=3500"]), "reduced")
    assert r.summary.stagnated
    names = {p.name for p in plot_result(r, tmp_path)}
    assert names == {"tension.png"} and not (tmp_path / "snatch.png").exists()


def test_negative_tension_is_drawn_as_zero_and_marked_slack():
    drawn, slack = nonnegative(np.array([5.0, -2.0, -0.5, 3.0, -1.0]))
    assert drawn.tolist() == [5.0, 0.0, 0.0, 3.0, 0.0]
    assert slack.tolist() == [False, True, True, False, True]
    assert spans(slack) == [(1, 2), (4, 4)]
    assert spans(np.zeros(3, bool)) == []


def test_reduced_pilot_end_slack_never_drawn_below_zero(tmp_path):
    """The reduced model's pilot-chute-end tension is never negative (the pilot chute flies free
    where the line goes slack); a computed series that dips below 0 is still drawn at 0."""
    from chuteline.plots._figure import new_figure
    from chuteline.plots.tension import draw_tension

    r = simulate(load_config("paper-tapes6"), "reduced")
    T = r.timeseries["tension_pilot_end_N"].values
    assert T.min() >= -1e-6
    T = T - 300.0  # a series with slack intervals, the case the drawing guards against
    assert T.min() < 0
    fig = new_figure(4, 3)
    ax = fig.add_subplot()
    draw_tension(ax, r.timeseries["time"].values, T, shade_slack=True, label="pilot-chute end")
    assert ax.lines[0].get_ydata().min() == 0.0
    assert any("slack" in (h.get_label() or "") for h in ax.patches)


def test_figures_leave_the_backend_and_pyplot_alone(tmp_path):
    code = f"""
import matplotlib, sys
matplotlib.use("svg")
import chuteline, chuteline.plots, chuteline.compare, chuteline.sweep.stats, chuteline.plots.sweep
from chuteline.config import load_config
from chuteline.models import simulate
from chuteline.plots import plot_result
plot_result(simulate(load_config("paper-tapes6"), "reduced"), __import__("pathlib").Path({str(tmp_path)!r}))
assert matplotlib.get_backend() == "svg", matplotlib.get_backend()
assert "matplotlib.pyplot" not in sys.modules
"""
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr


def test_sweep_figures_are_written(tmp_path):
    from chuteline.plots.sweep import plot_sweep
    from chuteline.sweep.stats import write_stats

    rng = np.random.default_rng(0)
    n = 120
    frame = pd.DataFrame({
        "status": "ok", "tapes.break_strength_N": np.repeat([1500.0, 2500.0, 3000.0], n // 3),
        "pack.friction_N": rng.normal(480, 30, n), "pilot_chute.mass_kg": rng.normal(3.4, 0.2, n),
    })  # fmt: skip
    frame["stagnated"] = rng.random(n) < (frame["tapes.break_strength_N"] - 1500) / 2000
    frame["snatch_load_N"] = np.where(frame.stagnated, np.nan, 3000 - 0.5 * frame["pack.friction_N"])
    frame["extraction_time_s"] = np.where(frame.stagnated, np.nan, 1.0)
    kinds = {
        "tapes.break_strength_N": "values",
        "pack.friction_N": "distribution",
        "pilot_chute.mass_kg": "distribution",
    }
    stats = write_stats(frame, tmp_path, mode="grid", grid_columns=["tapes.break_strength_N"], parameters=kinds)
    stats = json.loads(json.dumps(stats))  # as read back from stats.json
    names = {p.name for p in plot_sweep(frame, stats, tmp_path)}
    assert names == {
        "hist_snatch_load_N.png", "hist_extraction_time_s.png", "tornado.png",
        "response_tapes.break_strength_N.png", "response_pack.friction_N.png", "response_pilot_chute.mass_kg.png",
    }  # fmt: skip
    for n_ in names:
        assert (tmp_path / n_).stat().st_size > 5_000


def test_grid_of_values_only_draws_single_runs(tmp_path):
    from chuteline.plots.sweep import plot_sweep
    from chuteline.sweep.stats import write_stats

    frame = pd.DataFrame({
        "status": "ok", "tapes.positions_m": [[3.0, 8.0], [4.0, 9.0], [5.0, 10.0]],
        "stagnated": [False, False, True], "snatch_load_N": [2800.0, 2750.0, np.nan],
    })  # fmt: skip
    stats = write_stats(frame, tmp_path, mode="grid", parameters={"tapes.positions_m": "values"})
    names = {p.name for p in plot_sweep(frame, stats, tmp_path)}
    assert "response_tapes.positions_m.png" in names and "tornado.png" not in names  # no Monte Carlo inputs


def test_heat_map_bins_keep_short_pulses():
    from chuteline.plots.field import MAX_COLUMNS, _binned_max

    t = np.linspace(0.0, 1.0, 5 * MAX_COLUMNS + 3)
    T = np.zeros((t.size, 4))
    T[1234, 2] = 9.0  # a one-sample pulse
    T[-1, 0] = 5.0  # in the last, shorter bin
    tb, Tb = _binned_max(t, T)
    assert len(tb) <= MAX_COLUMNS + 1 and Tb.shape == (len(tb), 4)
    assert Tb[:, 2].max() == 9.0 and Tb[-1, 0] == 5.0
    assert np.all(np.diff(tb) > 0) and tb[0] >= t[0] and tb[-1] <= t[-1]
