"""Closed-form snatch peaks against an independent numerical integration of the oscillator."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from chuteline.snatch import (
    damping_ratio,
    paper_eq9_snatch_N,
    peak_spring_force_N,
    peak_total_force_N,
    reduced_mass_kg,
)


def _numerical_peaks(dv, k, c, m):
    sol = solve_ivp(
        lambda t, y: [y[1], -(k * y[0] + c * y[1]) / m],
        (0, 4 * math.pi * math.sqrt(m / k)),
        [0.0, dv],
        rtol=1e-12,
        atol=1e-14,
        dense_output=True,
    )
    t = np.linspace(0, sol.t[-1], 400001)
    x, v = sol.sol(t)
    return float(np.max(k * x + c * v)), float(np.max(k * x))


@pytest.mark.parametrize("zeta", [0.0, 0.1, 0.2, 0.3, 0.6])
def test_peaks_match_integration(zeta):
    k, m, dv = 570.0, 3.2, 25.0
    c = 2 * zeta * math.sqrt(k * m)
    total, spring = _numerical_peaks(dv, k, c, m)
    assert peak_total_force_N(dv, k, c, m) == pytest.approx(total, rel=1e-6)
    assert peak_spring_force_N(dv, k, c, m) == pytest.approx(spring, rel=1e-6)


def test_model_md_factors():
    # MODEL.md section 2: zeta = 0.2 -> 0.726 (paper), 0.756 (spring), 0.821 (spring + damper)
    k, m = 1.0, 1.0
    c = 0.4
    assert damping_ratio(k, c, m) == pytest.approx(0.2)
    assert peak_total_force_N(1, k, c, m) == pytest.approx(0.821, abs=5e-4)
    assert peak_spring_force_N(1, k, c, m) == pytest.approx(0.756, abs=5e-4)
    assert paper_eq9_snatch_N(1, 1, k, m, 0.2) == pytest.approx(0.726, abs=5e-4)


def test_paper_eq9_is_sqrt_n_larger():
    n, k_single, m, dv = 10, 57.0, 4.0, 25.0
    ours = peak_total_force_N(dv, n * k_single, 0.0, m)
    assert paper_eq9_snatch_N(dv, n, k_single, m, 0.0) == pytest.approx(math.sqrt(n) * ours)


def test_reduced_mass():
    assert reduced_mass_kg(2.0, 2.0) == 1.0
    assert reduced_mass_kg(1e9, 3.0) == pytest.approx(3.0)
