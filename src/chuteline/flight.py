"""Flight conditions at pilot-chute release: speed, flight-path angle, air, gravity."""

from __future__ import annotations

import math

from pydantic import Field

from chuteline._base import Params


class Flight(Params):
    """Flight and environment parameters (SI)."""

    v0_m_s: float = Field(
        55.0, gt=0, le=400, description="speed of payload and pilot chute at t = 0, m/s (paper Table 2)"
    )
    flight_path_angle_deg: float = Field(
        90.0,
        ge=-90,
        le=90,
        description="flight-path angle below the horizontal, deg; 90 = vertical fall. Assumed: the "
        "paper omits it; its eq. 12-13 use the full g (vertical fall).",
    )
    air_density_kg_m3: float = Field(1.156, gt=0, le=2.0, description="air density, kg/m^3 (paper Table 2)")
    g_m_s2: float = Field(9.80665, ge=0, le=30, description="gravity, m/s^2 (standard gravity)")
    initial_extracted_length_m: float = Field(
        0.0, ge=0, description="extracted line length at t = 0, m (MODEL.md section 1: 0 by default)"
    )


def gravity_along_path_m_s2(flight: Flight) -> float:
    """Component of gravity along the direction of motion, m/s^2: g sin(gamma)."""
    return flight.g_m_s2 * math.sin(math.radians(flight.flight_path_angle_deg))
