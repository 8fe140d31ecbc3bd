"""Snatch load at line stretch: closed forms for a massless spring-damper line.

At line stretch the bundle is a spring K = EA / L with damper c = BA / L between the payload
side and the drogue side, hit at the relative speed dv. With the reduced mass
M = M_p M_d / (M_p + M_d) (MODEL.md section 2, erratum on eq. 9; the extracted line's mass on
the drogue side), omega_n = sqrt(K / M), zeta = c / (2 sqrt(K M)), the separation obeys
M x'' + c x' + K x = 0, x(0) = 0, x'(0) = dv, and the bundle tension is T = K x + c x'.

Writing phi = omega_d t, beta = zeta / sqrt(1 - zeta^2)::

    T(phi) = dv sqrt(K M) exp(-beta phi) [a sin(phi) + b cos(phi)],
    a = (1 - 2 zeta^2) / sqrt(1 - zeta^2),   b = 2 zeta,

whose first maximum lies at tan(phi*) = (1 - 4 zeta^2) sqrt(1 - zeta^2) / (zeta (3 - 4 zeta^2))
(derived here from dT/dphi = 0). The spring force alone peaks at x' = 0:
K x_max = dv sqrt(K M) exp(-zeta arccos(zeta) / sqrt(1 - zeta^2)).
"""

from __future__ import annotations

import math


def damping_ratio(k_N_m: float, c_Ns_m: float, m_eff_kg: float) -> float:
    """zeta = c / (2 sqrt(K M)), dimensionless."""
    return c_Ns_m / (2.0 * math.sqrt(k_N_m * m_eff_kg))


def reduced_mass_kg(m_a_kg: float, m_b_kg: float) -> float:
    """Reduced mass M_a M_b / (M_a + M_b), kg (MODEL.md section 2, erratum on eq. 9)."""
    return m_a_kg * m_b_kg / (m_a_kg + m_b_kg)


def peak_total_force_N(dv_m_s: float, k_N_m: float, c_Ns_m: float, m_eff_kg: float) -> float:
    """Exact first peak of spring + damper force, T = K x + c x', of a damped mass-spring hit at dv, N.

    Valid for 0 <= zeta < 1; for zeta >= 0.5 the peak can be the contact jump c dv itself.
    """
    if dv_m_s <= 0:
        return 0.0
    zeta = damping_ratio(k_N_m, c_Ns_m, m_eff_kg)
    if zeta >= 1.0:
        raise ValueError(f"damping ratio {zeta:.3f} >= 1: no oscillation, use the integrated peak")
    scale = dv_m_s * math.sqrt(k_N_m * m_eff_kg)
    if zeta == 0.0:
        return scale
    sq = math.sqrt(1.0 - zeta * zeta)
    beta = zeta / sq
    a = (1.0 - 2.0 * zeta * zeta) / sq
    b = 2.0 * zeta
    phi = math.atan2((1.0 - 4.0 * zeta * zeta) * sq, zeta * (3.0 - 4.0 * zeta * zeta))
    if phi < 0:
        phi += math.pi
    peak = scale * math.exp(-beta * phi) * (a * math.sin(phi) + b * math.cos(phi))
    return max(peak, c_Ns_m * dv_m_s)


def peak_spring_force_N(dv_m_s: float, k_N_m: float, c_Ns_m: float, m_eff_kg: float) -> float:
    """Exact peak of the spring force alone, N.

    K x_max = dv sqrt(K M) exp(-zeta arccos(zeta) / sqrt(1 - zeta^2)) (MODEL.md section 2).
    """
    zeta = damping_ratio(k_N_m, c_Ns_m, m_eff_kg)
    if zeta >= 1.0:
        raise ValueError(f"damping ratio {zeta:.3f} >= 1")
    return dv_m_s * math.sqrt(k_N_m * m_eff_kg) * math.exp(-zeta * math.acos(zeta) / math.sqrt(1.0 - zeta * zeta))


def paper_eq9_snatch_N(dv_m_s: float, n_lines: int, k_single_N_m: float, m_eff_kg: float, zeta: float) -> float:
    """The paper's eq. 9, kept for comparison only: N dv D_zeta sqrt(k_single M_eff), N.

    D_zeta = exp(-pi zeta / (2 sqrt(1 - zeta^2))). It treats N parallel lines as N separate
    springs on the full mass, which is sqrt(N) too large (MODEL.md section 2); our result is
    :func:`peak_total_force_N` with K = N k_single.
    """
    d_zeta = math.exp(-math.pi * zeta / (2.0 * math.sqrt(1.0 - zeta * zeta)))
    return n_lines * dv_m_s * d_zeta * math.sqrt(k_single_N_m * m_eff_kg)
