"""The exact continuous-line snatch (method of characteristics), chuteline.continuous_line."""

from __future__ import annotations

import math

import numpy as np
import pytest

from chuteline.continuous_line import peak_ratio, snatch_characteristics


@pytest.mark.parametrize(("ratio", "expected"), [(0.001, 1.03), (0.01, 1.11), (0.1, 1.38)])
def test_model_md_check_values(ratio, expected):
    # MODEL.md section 2: peak over the massless value for an undamped line, one heavy end
    assert peak_ratio(ratio, n_per_transit=500) == pytest.approx(expected, abs=0.006)


def test_small_line_mass_tends_to_one_plus_sqrt_ratio():
    r = 1e-4
    assert peak_ratio(r, n_per_transit=200) == pytest.approx(1.0 + math.sqrt(r), abs=0.003)


def test_massless_limit_two_finite_masses():
    # a line of negligible mass between 3 kg and 1 kg: dv sqrt(K M_r), M_r = 0.75 kg
    res = snatch_characteristics(1.0e3, 1e-7, 2.0, 3.0, 1.0, 2.0, 0.2, n_per_transit=50)
    assert res.peak_N == pytest.approx(2.0 * math.sqrt(1.0e3 / 2.0 * 0.75), rel=2e-3)


def test_impact_plateau_and_wave_speed():
    # driven end pulled suddenly at dv: T = Z dv behind the front until the reflection returns
    EA, mu, L, dv = 5.0e4, 0.03, 20.0, 4.0
    c, Z = math.sqrt(EA / mu), math.sqrt(EA * mu)
    tau = L / c
    res = snatch_characteristics(EA, mu, L, None, 1.0e6, dv, 3.0 * tau, n_per_transit=400)
    early = (res.t_s > 0.1 * tau) & (res.t_s < 1.9 * tau)
    assert np.allclose(res.tension_end0_N[early], Z * dv, rtol=1e-9)
    # the far end feels nothing before one transit, then the doubled (fixed-end) front
    assert np.all(res.tension_end1_N[res.t_s < 0.99 * tau] == pytest.approx(0.0, abs=1e-9))
    after = (res.t_s > 1.01 * tau) & (res.t_s < 1.5 * tau)
    assert np.allclose(res.tension_end1_N[after], 2 * Z * dv, rtol=1e-3)
    assert res.wave_speed_m_s == pytest.approx(c)


def test_pretension_adds_uniformly_while_taut():
    a = snatch_characteristics(1.0e4, 0.01, 10.0, None, 2.0, 3.0, 0.2, n_per_transit=300)
    b = snatch_characteristics(1.0e4, 0.01, 10.0, None, 2.0, 3.0, 0.2, T0_N=100.0, n_per_transit=300)
    assert b.peak_N - a.peak_N == pytest.approx(100.0, rel=1e-6)
    assert b.ratio == pytest.approx(a.ratio, rel=1e-9)


def test_converges_with_sub_steps():
    args = (1.0e4, 0.02, 10.0, 50.0, 1.0, 5.0, 0.3)
    p1 = snatch_characteristics(*args, n_per_transit=200).peak_N
    p2 = snatch_characteristics(*args, n_per_transit=800).peak_N
    assert p1 == pytest.approx(p2, rel=1e-4)


def test_drogue_drag_in_the_massless_limit_matches_the_two_mass_ode():
    # a nearly massless line (spring K = EA / L) between 100 kg and a 3 kg drogue with drag
    # q (V |V| - V0^2) (the rise above its initial drag, which T0 holds): against solve_ivp
    from scipy.integrate import solve_ivp

    EA, L, m0, m1, dv, T0, q, V0 = 2.0e4, 10.0, 100.0, 3.0, 20.0, 300.0, 0.25, 30.0
    K = EA / L
    t_end = 0.06
    res = snatch_characteristics(EA, 1e-6, L, m0, m1, dv, t_end, T0_N=T0, n_per_transit=20, m1_drag_kg_m=q,
                                 m1_airspeed_m_s=V0)  # fmt: skip

    def rhs(t, y):
        x0, v0, x1, v1 = y
        T = T0 + K * (x1 - x0)  # positions from the initial (pre-tensioned) state
        va = V0 - v1
        f1 = T0 + q * (va * abs(va) - V0 * V0)
        return [v0, (T - T0) / m0, v1, (-T + f1) / m1]

    sol = solve_ivp(rhs, (0, t_end), [0.0, -dv, 0.0, 0.0], rtol=1e-10, atol=1e-12, dense_output=True)
    tt = np.linspace(0, t_end, 20001)
    x0, _, x1, _ = sol.sol(tt)
    peak_ode = float(np.max(T0 + K * (x1 - x0)))
    no_drag = snatch_characteristics(EA, 1e-6, L, m0, m1, dv, t_end, T0_N=T0, n_per_transit=20).peak_N
    assert res.peak_N == pytest.approx(peak_ode, rel=2e-3)
    assert res.peak_N > no_drag * 1.02  # the drag's rise matters here, so the check can fail
