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
        136.7,
        gt=0,
        description="payload mass, kg. Calibrated on the lumped model (docs/CALIBRATION.md); the "
        "paper omits it.",
    )
    cds_m2: float = Field(
        0.6031,
        ge=0,
        description="payload drag area Cd*S, m^2. Calibrated (docs/CALIBRATION.md): 79 % of the "
        "area that holds the payload at v0; the paper's eq. 13 has none (0).",
    )


def payload_drag_N(cds_m2: float, rho_kg_m3: float, v_m_s: float) -> float:
    """Drag on the payload along the flight path, N (positive opposes motion).

    D = 0.5 rho |v| v CdS  (quadratic drag, textbook).
    """
    return 0.5 * rho_kg_m3 * abs(v_m_s) * v_m_s * cds_m2
