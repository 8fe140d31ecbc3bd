"""The deployment pack: its friction on the line paying out.

Pack friction resists extraction (MODEL.md section 2, erratum on eq. 12): it acts on the line
leaving the pack, toward the pack, only while line pays out (v_rel > 0); the pack (payload
side) feels the reaction, so momentum is conserved.

Friction laws (bundle force, N), with l the extracted length and L the line length:

- ``constant``:             F = friction_N
- ``proportional_stowed``:  F = friction_N (L - l) / L   (less stowed line, less grip)
"""

from __future__ import annotations

from typing import Literal

from numba import njit
from pydantic import Field

from chuteline._base import Params


class Pack(Params):
    """Pack parameters."""

    mass_kg: float = Field(
        0.0, ge=0, description="pack mass riding with the payload, kg (assumed 0: counted in payload.mass_kg)"
    )
    friction_law: Literal["constant", "proportional_stowed"] = Field(
        "constant", description="friction law on the line paying out (see module docstring)"
    )
    friction_N: float = Field(
        480.0,
        ge=0,
        description="pack friction on the paying-out bundle, N. Calibrated (docs/CALIBRATION.md); "
        "the paper omits it; its ~900-1000 N mean extraction tension (Sect. 3.2) implies several "
        "hundred N.",
    )


#: ``friction_law`` as the number the compiled kernels take.
FRICTION_LAW_CODE = {"constant": 0.0, "proportional_stowed": 1.0}


@njit(cache=True)
def friction_scalar_N(friction_N: float, law_code: float, extracted_length_m: float, length_m: float) -> float:
    """Pack friction on the paying-out line, N (bundle), compiled; law codes of :data:`FRICTION_LAW_CODE`."""
    if law_code == 0.0:
        return friction_N
    stowed = length_m - extracted_length_m
    if stowed < 0.0:
        stowed = 0.0
    return friction_N * stowed / length_m


def friction_force_N(pack: Pack, extracted_length_m: float, length_m: float) -> float:
    """Pack friction on the paying-out line, N (bundle), by ``pack.friction_law``."""
    return friction_scalar_N(pack.friction_N, FRICTION_LAW_CODE[pack.friction_law], extracted_length_m, length_m)
