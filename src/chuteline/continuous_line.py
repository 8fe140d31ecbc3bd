"""Exact snatch of an elastic line with mass between two masses (method of characteristics).

The reference for the lumped model's snatch (MODEL.md section 2, erratum on eq. 9, and
section 5). A uniform, undamped elastic line (axial stiffness EA, mass per length mu, length
L; wave speed c = sqrt(EA / mu), impedance Z = sqrt(EA mu)) joins mass M0 at x = 0 to mass M1
at x = L. Velocities are positive toward +x (from end 0 to end 1). Longitudinal motion
(textbook wave equation, e.g. Graff, *Wave Motion in Elastic Solids*, ch. 2)::

    mu dv/dt = dT/dx,    dT/dt = EA dv/dx

has the Riemann invariants R+ = v - T / Z, constant along dx/dt = +c, and R- = v + T / Z,
constant along dx/dt = -c. The end masses close the problem::

    M0 dv0/dt = +T(0, t) + F0,    M1 dv1/dt = -T(L, t) + F1,

with T(0) = Z (R-_in - v0) and T(L) = Z (v1 - R+_in), R_in the invariant arriving from the
other end one transit tau = L / c earlier. Each end is a linear first-order ODE driven by the
arriving invariant; over a sub-step h = tau / n it is solved in closed form with the arriving
invariant linear in time, so the solution is exact up to O(h^2) in that interpolation (n =
2000 sub-steps per transit by default: relative errors ~1e-7). The tension anywhere is
T(x, t) = Z (R-(x, t) - R+(x, t)) / 2.

Initial state: the line and M1 at rest with a uniform tension T0 (held by constant end forces
F0 = -T0, F1 = +T0, so the state is in equilibrium), M0 moving at -dv (a sudden onset). With
``m0_kg=None`` end 0 is driven instead: its velocity is -dv S(t / t_onset), S the smoothstep
3 r^2 - 2 r^3 (a step if t_onset = 0). The line carries no compression: the solution is linear
and valid until the tension first falls below zero (``t_valid_s``).

Massless limit: a spring K = EA / L between the masses, peak dv sqrt(K M_r), M_r the reduced
mass (:func:`chuteline.snatch.peak_total_force_N` with c = 0). MODEL.md section 2 gives the
ratio of the exact peak to that value for one heavy end (M0 -> infinity): 1.03, 1.11, 1.38 at
m_line / M1 = 0.001, 0.01, 0.1 (close to 1 + sqrt(m_line / M1) for small ratios).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np


@dataclass(frozen=True)
class LineSnatch:
    """Result of :func:`snatch_characteristics` (SI units)."""

    t_s: np.ndarray  # times of the boundary histories, s
    tension_end0_N: np.ndarray  # T(0, t)
    tension_end1_N: np.ndarray  # T(L, t)
    v0_m_s: np.ndarray  # end-mass velocities
    v1_m_s: np.ndarray
    peak_N: float  # largest tension anywhere on the line, t <= t_valid
    peak_time_s: float
    peak_x_m: float
    t_valid_s: float  # first time the tension went negative (inf if never)
    massless_peak_N: float  # dv sqrt(K M_r), K = EA / L (T0 not included)
    wave_speed_m_s: float
    impedance_Ns_m: float
    pretension_N: float = 0.0

    @property
    def ratio(self) -> float:
        """Rise of the peak above the pre-tension over the massless-spring peak."""
        return (self.peak_N - self.pretension_N) / self.massless_peak_N


def _step_linear(v: float, r0: float, r1: float, x: float) -> float:
    """v(h) of v' = a (r(t) - v) with r linear from r0 to r1 over [0, h], x = a h.

    v(h) = v e^-x + r0 (1 - e^-x) + (r1 - r0)(1 - phi), phi = (1 - e^-x) / x, written with
    expm1 so that it stays exact for x -> 0 (a heavy end mass).
    """
    if x <= 0.0:
        return v
    om = -math.expm1(-x)  # 1 - e^-x
    phi = om / x
    return v * (1.0 - om) + r0 * om + (r1 - r0) * (1.0 - phi)


def snatch_characteristics(
    EA_N: float,
    mu_kg_m: float,
    length_m: float,
    m0_kg: float | None,
    m1_kg: float,
    dv_m_s: float,
    t_end_s: float,
    *,
    T0_N: float = 0.0,
    onset_s: float = 0.0,
    n_per_transit: int = 2000,
    n_x: int = 400,
    m1_drag_kg_m: float = 0.0,
    m1_airspeed_m_s: float = 0.0,
) -> LineSnatch:
    """Exact (characteristics) snatch of an undamped elastic line between two masses.

    Parameters
    ----------
    EA_N, mu_kg_m, length_m
        Axial stiffness (N), mass per length (kg/m) and length (m) of the line (bundle totals).
    m0_kg
        Mass at x = 0 (kg), initially moving away from the line at dv; ``None``: end 0 is driven
        at -dv S(t / onset_s) instead (an infinite mass with a prescribed velocity).
    m1_kg
        Mass at x = L (kg), initially at rest with the line.
    dv_m_s
        Relative speed at which the ends open, m/s.
    t_end_s
        Duration, s.
    T0_N
        Uniform initial tension, N, held by constant end forces (default 0).
    onset_s
        Ramp time of the driven end (only with ``m0_kg=None``), s.
    n_per_transit
        Sub-steps per wave transit L / c.
    n_x
        Points along the line at which the peak is sought (plus both ends).
    m1_drag_kg_m, m1_airspeed_m_s
        Quadratic drag of M1 (a drogue), q = 0.5 rho CdS [kg/m], and its airspeed at t = 0
        toward -x [m/s]: F1 = T0 + q (V |V| - V0^2) with V = V0 - v1, i.e. the rise of its
        drag above the initial value (which T0 holds) as the line yanks it toward end 0. The
        force is taken explicitly over each sub-step (first order in h = L / (c n)). Default 0:
        no drag.

    Returns
    -------
    LineSnatch
        Boundary histories, the peak anywhere on the line and where and when it occurred.
    """
    if EA_N <= 0 or mu_kg_m <= 0 or length_m <= 0 or m1_kg <= 0 or dv_m_s < 0:
        raise ValueError("EA, mu, L, m1 must be > 0 and dv >= 0")
    if m0_kg is not None and m0_kg <= 0:
        raise ValueError("m0_kg must be > 0 or None (driven end)")
    c = math.sqrt(EA_N / mu_kg_m)
    Z = math.sqrt(EA_N * mu_kg_m)
    tau = length_m / c
    N = int(n_per_transit)
    h = tau / N
    K = int(math.ceil(t_end_s / h))
    t = np.arange(K + 1) * h
    # outgoing invariants by emission time index, as right limits (after a front passes the
    # end at that instant) and left limits (before): fronts arrive exactly on sub-steps
    rp0 = np.empty(K + 1)  # R+ leaving x = 0, right limit
    rp0l = np.empty(K + 1)  # left limit
    rmL = np.empty(K + 1)  # R- leaving x = L
    rmLl = np.empty(K + 1)
    v0 = np.empty(K + 1)
    v1 = np.empty(K + 1)
    T0e = np.empty(K + 1)
    T1e = np.empty(K + 1)
    r_init_p = -T0_N / Z  # R+ of the initial line (v = 0, T = T0)
    r_init_m = T0_N / Z
    F0, F1 = -T0_N, T0_N

    def drive(tt: float) -> float:
        if onset_s <= 0:
            return -dv_m_s
        q = min(max(tt / onset_s, 0.0), 1.0)
        return -dv_m_s * q * q * (3.0 - 2.0 * q)

    x0 = Z / m0_kg * h if m0_kg is not None else 0.0
    x1 = Z / m1_kg * h
    v0[0] = -dv_m_s if m0_kg is not None else drive(0.0)
    v1[0] = 0.0

    def arriving(arr_r: np.ndarray, arr_l: np.ndarray, k: int, init: float) -> tuple[float, float]:
        if k > N:
            return arr_r[k - N], arr_l[k - N]
        if k == N:
            return arr_r[0], init  # the front that left at t = 0 arrives now
        return init, init

    for k in range(K + 1):
        in0r, in0l = arriving(rmL, rmLl, k, r_init_m)
        in1r, in1l = arriving(rp0, rp0l, k, r_init_p)
        T0e[k] = Z * (in0r - v0[k])
        T1e[k] = Z * (v1[k] - in1r)
        rp0[k] = 2.0 * v0[k] - in0r
        rmL[k] = 2.0 * v1[k] - in1r
        if k == 0:
            rp0l[0] = r_init_p  # before t = 0 the end moved with the line
            rmLl[0] = r_init_m
        else:
            rp0l[k] = 2.0 * v0[k] - in0l
            rmLl[k] = 2.0 * v1[k] - in1l
        if k == K:
            break
        kn = k + 1
        _, in0n = arriving(rmL, rmLl, kn, r_init_m)
        _, in1n = arriving(rp0, rp0l, kn, r_init_p)
        if m0_kg is None:
            v0[kn] = drive(kn * h)
        else:
            v0[kn] = _step_linear(v0[k], in0r + F0 / Z, in0n + F0 / Z, x0)
        f1 = F1
        if m1_drag_kg_m > 0.0:
            va = m1_airspeed_m_s - v1[k]
            f1 += m1_drag_kg_m * (va * abs(va) - m1_airspeed_m_s * m1_airspeed_m_s)
        v1[kn] = _step_linear(v1[k], in1r + f1 / Z, in1n + f1 / Z, x1)

    # tension on a grid of x aligned with the sub-steps (fronts cross grid points on sub-steps);
    # both one-sided limits are looked at, so a jump's larger side is the one seen
    stride = max(1, N // max(1, n_x))
    ii = np.arange(0, N + 1, stride)
    if ii[-1] != N:
        ii = np.append(ii, N)
    kk = np.arange(K + 1)

    def tension_at(i: int, lim: int) -> np.ndarray:
        kp = kk[:lim] - i
        km = kk[:lim] - (N - i)
        out = np.full(lim, -np.inf)
        for rp_a, rm_a in ((rp0, rmL), (rp0l, rmLl)):
            rp = np.where(kp >= 0, rp_a[np.clip(kp, 0, K)], r_init_p)
            rm = np.where(km >= 0, rm_a[np.clip(km, 0, K)], r_init_m)
            out = np.maximum(out, 0.5 * Z * (rm - rp))
        return out

    def tension_min_at(i: int) -> np.ndarray:
        kp = kk - i
        km = kk - (N - i)
        rp = np.where(kp >= 0, rp0[np.clip(kp, 0, K)], r_init_p)
        rm = np.where(km >= 0, rmL[np.clip(km, 0, K)], r_init_m)
        return 0.5 * Z * (rm - rp)

    t_valid = math.inf
    tol = 1e-9 * max(1.0, Z * dv_m_s, abs(T0_N))
    for i in ii:
        neg = np.nonzero(tension_min_at(int(i)) < -tol)[0]
        if len(neg):
            t_valid = min(t_valid, float(t[neg[0]]))
    lim = K + 1 if not math.isfinite(t_valid) else max(1, int(np.searchsorted(t, t_valid)))
    peak, pk, pi = -math.inf, 0, 0
    for i in ii:
        tx = tension_at(int(i), lim)
        j = int(np.argmax(tx))
        if tx[j] > peak:
            peak, pk, pi = float(tx[j]), j, int(i)
    m_r = m1_kg if m0_kg is None else m0_kg * m1_kg / (m0_kg + m1_kg)
    massless = dv_m_s * math.sqrt(EA_N / length_m * m_r)
    return LineSnatch(
        t_s=t,
        tension_end0_N=T0e,
        tension_end1_N=T1e,
        v0_m_s=v0,
        v1_m_s=v1,
        peak_N=peak,
        peak_time_s=float(t[pk]),
        peak_x_m=float(pi * length_m / N),
        t_valid_s=t_valid,
        massless_peak_N=massless,
        wave_speed_m_s=c,
        impedance_Ns_m=Z,
        pretension_N=T0_N,
    )


def peak_ratio(mass_ratio: float, *, transits: float = 12.0, n_per_transit: int = 2000) -> float:
    """Exact first-peak tension over the massless value dv sqrt(K M), one end fixed.

    The line (mass m_line = ratio * M) and the mass M start at rest; the other end moves away
    at constant dv (infinite mass). Dimensionless: independent of dv, EA and L. The peak is
    sought over ``transits`` wave transits (the first peak comes after about
    (pi / 2) sqrt(M / m_line) transits, so raise it for small ratios).
    """
    M = 1.0
    L = 1.0
    mu = mass_ratio * M / L
    EA = 1.0
    c = math.sqrt(EA / mu)
    t_quarter = 0.5 * math.pi * math.sqrt(M * L / EA)
    t_end = max(transits * L / c, 1.6 * t_quarter)
    r = snatch_characteristics(EA, mu, L, None, M, 1.0, t_end, n_per_transit=n_per_transit)
    return r.peak_N / r.massless_peak_N


def config_snatch_peak_N(
    config: Any,
    dv_m_s: float,
    *,
    T0_N: float = 0.0,
    drogue_airspeed_m_s: float = 0.0,
    n_per_transit: int = 1000,
) -> float:
    """Exact first-peak snatch tension for a configuration's line and end masses, N.

    :func:`snatch_characteristics` with the bundle of ``config.lines`` (EA, mu, L) between the
    payload plus pack (end 0) and the pilot chute (end 1), closing at ``dv_m_s``, pre-tension
    ``T0_N``; with ``drogue_airspeed_m_s`` > 0 the pilot chute also feels the rise of its
    steady drag 0.5 rho CdS_steady V^2 above its value at that airspeed. The window covers
    about 1.5 quarter periods of the massless spring plus four wave transits, where the first
    peak lies.
    """
    from chuteline.line_bundle import BundleProperties

    bundle = BundleProperties.from_lines(config.lines)
    EA, mu, L = bundle.axial_stiffness_N, bundle.mass_per_length_kg_m, bundle.length_m
    m0 = config.payload.mass_kg + config.pack.mass_kg
    m1 = config.pilot_chute.mass_kg
    q = 0.5 * config.flight.air_density_kg_m3 * config.pilot_chute.cds_steady_m2 if drogue_airspeed_m_s > 0 else 0.0
    t_end = 0.75 * math.pi * math.sqrt(m1 * L / EA) + 4.0 * L / math.sqrt(EA / mu)
    return snatch_characteristics(
        EA, mu, L, m0, m1, dv_m_s, t_end, T0_N=T0_N, n_per_transit=n_per_transit, m1_drag_kg_m=q,
        m1_airspeed_m_s=drogue_airspeed_m_s,
    ).peak_N  # fmt: skip
