"""The pilot chute (drogue): Pflanz inflation time and the drag-area history.

Equations (paper eq. 5 and 6, MODEL.md section 3)::

    t_f   = K D0 / v0**n,                    D0 = sqrt(4 S0 / pi)          [s]
    CdS(t) = CdS_steady min(1, t / t_ramp)
             + (CdS_peak - CdS_steady) exp(-0.5 ((t - t_f) / sigma)**2)    [m^2]
    D(t)  = 0.5 rho |v| v CdS(t)                                           [N]

The paper's CdS_peak / CdS_steady = 14 gives a ~10.5 kN drag spike at 55 m/s; opening-load
factors are usually 1.1-2, so this spike is questionable. We keep it in the paper presets to
reproduce the paper (MODEL.md section 2, erratum on eq. 6).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit
from pydantic import Field

from chuteline._base import Params


class PilotChute(Params):
    """Pilot-chute parameters."""

    mass_kg: float = Field(
        3.8,
        gt=0,
        description="pilot-chute (drogue-side) mass, kg: the pilot chute with what rides with it to "
        "line stretch (bridle, deployment bag). Calibrated on the lumped model (docs/CALIBRATION.md); "
        "the paper omits it.",
    )
    s0_m2: float = Field(0.34, gt=0, description="nominal area S0, m^2 (paper Table 2)")
    cds_steady_m2: float = Field(0.43, ge=0, description="steady drag area, m^2 (paper eq. 6)")
    cds_peak_m2: float = Field(6.0, ge=0, description="peak drag area of the opening overshoot, m^2 (paper eq. 6)")
    sigma_s: float = Field(0.025, gt=0, description="width of the Gaussian overshoot, s (paper eq. 6)")
    ramp_s: float = Field(0.010, gt=0, description="linear rise time of the steady part, s (paper eq. 6)")
    pflanz_k: float = Field(7.0, gt=0, description="Pflanz fill constant K (paper eq. 5)")
    pflanz_n: float = Field(1.0, gt=0, description="Pflanz velocity exponent n (paper eq. 5)")


def nominal_diameter_m(pc: PilotChute) -> float:
    """Nominal diameter D0 = sqrt(4 S0 / pi), m."""
    return math.sqrt(4.0 * pc.s0_m2 / math.pi)


def inflation_time_s(pc: PilotChute, v0_m_s: float) -> float:
    """Pflanz inflation time t_f = K D0 / v0**n, s (paper eq. 5); 0.084 s for the paper."""
    return pc.pflanz_k * nominal_diameter_m(pc) / v0_m_s**pc.pflanz_n


def drag_area_m2(pc: PilotChute, t_s: float | np.ndarray, t_f_s: float) -> float | np.ndarray:
    """Drag area CdS(t), m^2 (paper eq. 6): linear rise plus Gaussian overshoot at t_f."""
    t = np.asarray(t_s, dtype=float)
    rise = pc.cds_steady_m2 * np.clip(t / pc.ramp_s, 0.0, 1.0)
    bump = (pc.cds_peak_m2 - pc.cds_steady_m2) * np.exp(-0.5 * ((t - t_f_s) / pc.sigma_s) ** 2)
    out = rise + bump
    return float(out) if out.ndim == 0 else out


@njit(cache=True)
def drag_area_scalar_m2(
    cds_steady: float, cds_peak: float, ramp_s: float, sigma_s: float, t_f_s: float, t_s: float
) -> float:
    """Scalar CdS(t), compiled, for the models' hot loops; same equation as :func:`drag_area_m2`."""
    r = t_s / ramp_s
    r = 0.0 if r < 0.0 else (1.0 if r > 1.0 else r)
    z = (t_s - t_f_s) / sigma_s
    return cds_steady * r + (cds_peak - cds_steady) * math.exp(-0.5 * z * z)


def inflation_window_s(pc: PilotChute, t_f_s: float) -> tuple[float, float]:
    """The inflation window in which the peak inflation tension is sought, s.

    Chosen as [0, t_f + 3 sigma]: the overshoot has decayed to exp(-4.5) = 1 % of its height.
    """
    return 0.0, t_f_s + 3.0 * pc.sigma_s
