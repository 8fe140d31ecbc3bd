"""Studies: the metric definitions on signals with known answers, the linear law, F_crit."""

from __future__ import annotations

import numpy as np
import pytest
import xarray as xr

from chuteline.studies import tape_count, tape_strength
from chuteline.studies.metrics import extraction_metrics


class _S:
    def __init__(self, t_x):
        self.extraction_time_s = t_x


class _R:
    def __init__(self, t, T, t_x, t_end=10.0):
        self.timeseries = xr.Dataset({"tension_pilot_end_N": ("time", T)}, coords={"time": t})
        self.summary = _S(t_x)

        class _C:
            class solver:
                t_end_s = t_end

        self.config = _C


def test_pulses_and_mean_on_a_known_signal():
    t = np.linspace(0, 1, 10001)
    base = 300.0
    T = base + 1000 * np.exp(-0.5 * ((t - 0.3) / 0.005) ** 2) + 600 * np.exp(-0.5 * ((t - 0.6) / 0.005) ** 2)
    T[t > 0.9] += 5000  # after line stretch: outside the window
    m = extraction_metrics(_R(t, T, 0.9))
    assert m.n_pulses == 2
    assert m.max_pulse_amplitude_N == pytest.approx(1000, rel=1e-3)
    assert m.min_pulse_amplitude_N == pytest.approx(600, rel=1e-3)
    assert m.pulse_times_s == pytest.approx((0.3, 0.6), abs=2e-4)
    # mean over [0, 0.9]: base + the two Gaussians' areas / 0.9
    area = (1000 + 600) * 0.005 * np.sqrt(2 * np.pi)
    assert m.mean_tension_N == pytest.approx(base + area / 0.9, rel=1e-4)
    # largest loading rate: a Gaussian's steepest rise is A / (sigma sqrt(e)) at t0 - sigma
    assert m.max_loading_rate_N_per_s == pytest.approx(1000 / (0.005 * np.sqrt(np.e)), rel=1e-3)
    assert m.max_loading_rate_time_s == pytest.approx(0.295, abs=2e-4)


def test_small_wiggles_are_not_pulses():
    t = np.linspace(0, 1, 2001)
    T = 400 + 20 * np.sin(40 * t)
    assert extraction_metrics(_R(t, T, 1.0)).n_pulses == 0


def test_linear_law():
    n = np.arange(11.0)
    y = 25.0 - 0.4 * n
    law = tape_count.linear_law(n, y)
    assert law["fit"]["slope"] == pytest.approx(-0.4)
    assert law["fit"]["slope_stderr"] == pytest.approx(0.0, abs=1e-9)
    assert law["linear_from"] == 0
    # flat up to N = 3, then linear: the line through N >= 3 is exact, the full fit is not
    y2 = np.where(n < 4, 25.0, 25.0 - 0.4 * (n - 3))
    law2 = tape_count.linear_law(n, y2)
    assert law2["linear_from"] == 3
    assert law2["fit"]["r2"] < 0.99
    assert law2["fit_linear_part"]["slope"] == pytest.approx(-0.4)


def test_critical_strength_bisection(monkeypatch):
    # a stand-in for the model with a known threshold: all tapes break below 2734 N
    monkeypatch.setattr(tape_strength, "all_break", lambda raw, f, model: f < 2734.0)
    f_crit, points = tape_strength.critical_strength({}, "reduced", 2500.0, 3500.0)
    assert 2734.0 <= f_crit <= 2734.0 + tape_strength.BISECTION_TOL_N
    assert all(ok == (p < 2734.0) for p, ok in points)


def test_tape_strength_study_reduced():
    res = tape_strength.run(console=None)
    t = res.table
    assert list(t.break_strength_N) == [500.0, 1500.0, 2500.0, 3500.0]
    # F_crit lies between the largest all-broken strength and the smallest not-all-broken one
    broke = dict(zip(t.break_strength_N, t.tapes_broken == t.tapes_total, strict=True))
    lo = max(f for f, b in broke.items() if b)
    hi = min(f for f, b in broke.items() if not b and f > lo)
    fc = res.findings["F_crit_N"]
    assert lo < fc <= hi
    assert tape_strength.all_break(__import__("chuteline.config").config.load_raw("paper-tapes6"), fc - 10.0, "reduced")
    assert not tape_strength.all_break(__import__("chuteline.config").config.load_raw("paper-tapes6"), fc, "reduced")
    # a stagnated case has no extraction time
    stag = t[t.stagnated]
    assert stag.extraction_time_s.isna().all() and stag.stagnation_time_s.notna().all()


def test_particles_needs_a_field_model():
    from chuteline.errors import ConfigError
    from chuteline.studies import particles

    with pytest.raises(ConfigError, match="--model lumped"):
        particles.run(model="reduced", console=None)


def test_particles_study_lumped():
    from chuteline.studies import particles

    res = particles.run(model="lumped", console=None)
    t = res.table
    assert set(t.case) == {"no-tapes", "tapes"}
    assert len(t) == 2 * len(particles.S_TARGETS)
    # the peak after stretch is the snatch: every node's is above its extraction peak
    assert (t.peak_after_stretch_N > t.peak_extraction_N).all()
    assert max(t[t.case == "tapes"].peak_after_stretch_N) == pytest.approx(
        res.results[1].summary.snatch_load_N, rel=0.05
    )
    f = res.findings["tapes"]
    assert f["max_dT_dt_at_tapes_N_per_s"] is not None and f["nearest_tape_peak_time_s"] > 0


def test_a_study_on_two_processes_equals_the_runs_one_by_one():
    from chuteline.models import simulate

    two = tape_count.run(counts=range(0, 4), workers=2)
    one = tape_count.run(counts=range(0, 4), workers=1)
    pd_cols = ["snatch_load_N", "extraction_time_s", "straightening_dv_m_s", "mean_tension_N", "n_pulses"]
    assert two.table[pd_cols].equals(one.table[pd_cols])
    for case, r in zip(two.cases, two.results, strict=True):
        alone = simulate(case.config, "reduced")
        assert r.summary == alone.summary
        np.testing.assert_array_equal(
            r.timeseries["tension_pilot_end_N"].values, alone.timeseries["tension_pilot_end_N"].values
        )
