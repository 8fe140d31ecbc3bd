"""Statistics behind the sweep's response plots and tornado chart (chuteline.sweep.stats)."""

from __future__ import annotations

import math

import numpy as np
import pandas as pd
import pytest
from scipy.stats import binom, binomtest, norm

from chuteline.sweep.stats import (
    clopper_pearson_interval,
    fisher_interval,
    proportion_interval,
    response_table,
    sensitivity_table,
    wilson_interval,
    write_stats,
)


def coverage(n: int, p: float, method: str) -> float:
    """Exact coverage of a 95 % interval at true proportion p: the binomial mass of the k whose interval holds p."""
    total = 0.0
    for k in range(n + 1):
        lo, hi = proportion_interval(k, n, 0.95, method)
        if lo <= p <= hi:
            total += binom.pmf(k, n, p)
    return total


@pytest.mark.parametrize("n", [20, 60])
def test_clopper_pearson_coverage_is_at_least_nominal(n):
    ps = np.linspace(0.01, 0.99, 49)
    assert min(coverage(n, p, "clopper-pearson") for p in ps) >= 0.95 - 1e-12


@pytest.mark.parametrize("n", [20, 60])
def test_wilson_coverage_is_nominal_on_average(n):
    cov = np.array([coverage(n, p, "wilson") for p in np.linspace(0.02, 0.98, 49)])
    assert abs(cov.mean() - 0.95) < 0.01  # Wilson: close to nominal on average, below it at some p
    assert cov.min() > 0.90


def test_clopper_pearson_closed_forms_and_reference():
    # k = 0: the upper bound solves (1 - p)^n = alpha / 2
    assert clopper_pearson_interval(0, 10) == (0.0, pytest.approx(1 - 0.025 ** (1 / 10), rel=1e-9))
    assert clopper_pearson_interval(10, 10) == (pytest.approx(0.025 ** (1 / 10), rel=1e-9), 1.0)
    for k, n in ((3, 17), (40, 90), (1, 200)):
        ref = binomtest(k, n).proportion_ci(confidence_level=0.95, method="exact")
        lo, hi = clopper_pearson_interval(k, n)
        assert (lo, hi) == (pytest.approx(ref.low, rel=1e-7), pytest.approx(ref.high, rel=1e-7))


def test_wilson_endpoints_solve_the_score_equation():
    # the Wilson bounds are the p with (k/n - p)^2 = z^2 p (1 - p) / n
    for k, n, conf in ((7, 40, 0.95), (25, 30, 0.9)):
        z = norm.ppf(0.5 + conf / 2)
        for p in proportion_interval(k, n, conf, "wilson"):
            assert (k / n - p) ** 2 == pytest.approx(z * z * p * (1 - p) / n, rel=1e-9)
    assert proportion_interval(7, 40) == tuple(pytest.approx(v, rel=1e-7) for v in wilson_interval(7, 40))


def test_interval_bad_arguments():
    with pytest.raises(ValueError, match="method"):
        proportion_interval(1, 2, method="agresti")
    with pytest.raises(ValueError, match="confidence"):
        proportion_interval(1, 2, confidence=1.5)
    assert all(math.isnan(v) for v in clopper_pearson_interval(0, 0))


def _frame(rng: np.random.Generator, n_per: int = 30) -> pd.DataFrame:
    strengths = [1500.0, 2500.0, 3000.0]
    rows = []
    for f in strengths:
        for _ in range(n_per):
            stag = bool(rng.random() < (f - 1500.0) / 2000.0)
            rows.append({
                "status": "ok", "tapes.break_strength_N": f, "pack.friction_N": rng.normal(480, 30),
                "stagnated": stag, "snatch_load_N": None if stag else rng.normal(3000 - 0.1 * f, 40),
            })  # fmt: skip
    rows.append({"status": "error", "tapes.break_strength_N": 1500.0, "pack.friction_N": 480.0})
    return pd.DataFrame(rows)


def test_response_percentiles_and_counts_per_value_match_numpy():
    frame = _frame(np.random.default_rng(1))
    t = response_table(frame, "tapes.break_strength_N", discrete=True)
    assert list(t["x"]) == [1500.0, 2500.0, 3000.0]
    for _, row in t.iterrows():
        g = frame[frame["tapes.break_strength_N"] == row["x"]]
        ok = g[g.status == "ok"]
        ext = ok.loc[~ok.stagnated.astype(bool), "snatch_load_N"].astype(float).to_numpy()
        assert row["n"] == len(g) and row["n_ok"] == len(ok)
        assert row["n_stagnated"] == int(ok.stagnated.astype(bool).sum())
        assert row["snatch_load_N_P50"] == pytest.approx(np.percentile(ext, 50))
        assert row["snatch_load_N_P95"] == pytest.approx(np.percentile(ext, 95))
        lo, hi = wilson_interval(int(row["n_stagnated"]), int(row["n_ok"]))
        assert row["p_stagnation_ci95_low"] == pytest.approx(lo, abs=1e-7)
        assert row["p_stagnation_ci95_high"] == pytest.approx(hi, rel=1e-7)


def test_response_to_a_drawn_parameter_uses_equal_count_bins():
    frame = _frame(np.random.default_rng(2))
    t = response_table(frame, "pack.friction_N", discrete=False, n_bins=4)
    assert len(t) == 4 and t["n"].sum() == len(frame)
    assert set(t["n"]) <= {22, 23}  # 91 cases in 4 bins of equal count
    assert (t["x_low"] <= t["x"]).all() and (t["x"] <= t["x_high"]).all()
    assert t["x"].is_monotonic_increasing
    # with one curve per strength, every curve has its own rows
    by = response_table(frame, "pack.friction_N", discrete=False, n_bins=3, by=["tapes.break_strength_N"])
    assert by["curve"].nunique() == 3 and by["n"].sum() == len(frame)


def test_sensitivity_ranks_the_input_that_drives_the_load():
    rng = np.random.default_rng(3)
    n = 400
    a, b = rng.normal(0, 1, n), rng.normal(0, 1, n)
    frame = pd.DataFrame(
        {"status": "ok", "stagnated": False, "a": a, "b": b, "snatch_load_N": 3000 - 80 * a + 5 * rng.normal(0, 1, n)}
    )
    s = sensitivity_table(frame, ["a", "b"])
    assert list(s["input"]) == ["a", "b"]  # largest swing first
    ra, rb = s.iloc[0], s.iloc[1]
    assert ra["rho"] < -0.95 and abs(rb["rho"]) < 0.15
    assert ra["rho_ci95_low"] < ra["rho"] < ra["rho_ci95_high"]
    assert ra["P50_low"] > ra["P50_all"] > ra["P50_high"] and ra["swing"] < -100
    # P50_low is the median over the cases with a in its lowest 20 %
    q = np.quantile(a, 0.2)
    assert ra["P50_low"] == pytest.approx(np.median(frame.snatch_load_N[a <= q]))


def test_sensitivity_within_grid_points():
    rng = np.random.default_rng(4)
    x = rng.normal(0, 1, 50)
    frame = pd.concat(
        [
            pd.DataFrame({"status": "ok", "stagnated": False, "g": g, "x": x, "snatch_load_N": 1000 * g + 10 * x})
            for g in (1, 2, 3)
        ]
    )
    pooled = sensitivity_table(frame, ["x"]).iloc[0]
    within = sensitivity_table(frame, ["x"], strata=["g"]).iloc[0]
    assert pooled["rho"] < 0.5  # the grid's effect masks x when pooled
    assert within["rho"] == pytest.approx(1.0, abs=1e-3)


def test_fisher_interval():
    lo, hi = fisher_interval(0.5, 103)
    h = 1.959964 * math.sqrt(1.06 / 100)
    assert (lo, hi) == (pytest.approx(math.tanh(math.atanh(0.5) - h)), pytest.approx(math.tanh(math.atanh(0.5) + h)))
    assert math.isnan(fisher_interval(0.5, 3)[0])


def test_write_stats_writes_response_and_sensitivity(tmp_path):
    frame = _frame(np.random.default_rng(5))
    kinds = {"tapes.break_strength_N": "values", "pack.friction_N": "distribution"}
    st = write_stats(frame, tmp_path, mode="grid", grid_columns=["tapes.break_strength_N"], parameters=kinds)
    resp = pd.read_csv(tmp_path / "response.csv")
    assert set(resp["parameter"]) == set(kinds)
    assert set(pd.read_csv(tmp_path / "sensitivity.csv")["input"]) == {"pack.friction_N"}  # the grid is not an MC input
    assert st["sensitivity"]["relative_to_grid_point_median"] is True
    assert len(st["response"]["rows"]) == len(resp)


def test_degenerate_sweeps_still_give_tables():
    const = pd.DataFrame({"status": "ok", "stagnated": False, "a": 450.0, "snatch_load_N": np.linspace(1, 2, 50)})
    t = response_table(const, "a", discrete=False)
    assert len(t) == 1 and t["n"].iloc[0] == 50 and t["x"].iloc[0] == 450.0
    s = sensitivity_table(const, ["a"])
    assert math.isnan(s["rho"].iloc[0]) and s["swing"].iloc[0] == 0.0
    stagnated = const.assign(stagnated=True, snatch_load_N=np.nan)
    assert sensitivity_table(stagnated, ["a"]).empty  # no extracted case: no sensitivity
    t = response_table(stagnated, "a", discrete=False)
    assert t["p_stagnation"].iloc[0] == 1.0 and math.isnan(t["snatch_load_N_P50"].iloc[0])
