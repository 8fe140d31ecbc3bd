"""The deployment pack: its friction on the line paying out, and the stowage geometry.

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
from pydantic import Field, model_validator

from chuteline._base import Params


class Stowage(Params):
    """Stowage geometry of the line in the pack (used by the lumped-mass model)."""

    folded_s_start: float = Field(
        0.20, ge=0, le=1, description="lower end of the Z-folded part, normalised s (paper Table 2)"
    )
    folded_s_end: float = Field(
        0.81, ge=0, le=1, description="upper end of the Z-folded part, normalised s (paper Table 2)"
    )
    fold_height_m: float = Field(
        0.2, gt=0, le=5, description="height of one Z-fold bight, m (paper Table 2 'folded height')"
    )
    fold_spacing_m: float = Field(
        0.01,
        gt=0,
        le=1,
        description="spacing between neighbouring fold layers, m (assumed: ~ a few line diameters of a 10-line bundle)",
    )

    @model_validator(mode="after")
    def _ordered(self) -> Stowage:
        if not self.folded_s_start < self.folded_s_end:
            raise ValueError(
                "pack.stowage.folded_s_start must be < folded_s_end (both in [0, 1]); got "
                f"{self.folded_s_start} and {self.folded_s_end}"
            )
        return self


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
    stowage: Stowage = Field(default_factory=Stowage)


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
