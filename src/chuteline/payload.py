"""The payload (forebody) that carries the pack.

The payload side of the reduced model is the payload plus the pack plus the line still
stowed in it (MODEL.md section 4). Its own aerodynamic drag is ``0.5 rho |v| v CdS``.
"""

from __future__ import annotations

from pydantic import Field

from chuteline._base import Params


class Payload(Params):
    """Payload parameters."""

    mass_kg: float = Field(
        110.0,
        gt=0,
        description="payload mass, kg. Calibrated (docs/CALIBRATION.md): the paper omits it; its "
        "eq. 13 lets the payload fall freely, so it is much heavier than the drogue side.",
    )
    cds_m2: float = Field(
        0.0,
        ge=0,
        description="payload drag area Cd*S, m^2. Assumed 0 (the paper's eq. 13: gravity only).",
    )


def payload_drag_N(cds_m2: float, rho_kg_m3: float, v_m_s: float) -> float:
    """Drag on the payload along the flight path, N (positive opposes motion).

    D = 0.5 rho |v| v CdS  (quadratic drag, textbook).
    """
    return 0.5 * rho_kg_m3 * abs(v_m_s) * v_m_s * cds_m2
