"""The deployment pack: its friction on the line paying out.

Pack friction resists extraction (MODEL.md section 2, erratum on eq. 12): it acts on the line
leaving the pack, toward the pack, only while line pays out (v_rel > 0); the pack (payload
side) feels the reaction, so momentum is conserved.

Friction laws (bundle force, N), with l the extracted length and L the line length:

- ``constant``:             F = friction_N
- ``proportional_stowed``:  F = friction_N (f + (1 - f) (L - l) / L)   (less stowed line, less
  grip), with f = ``friction_floor_fraction`` (f = 0: the friction fades to nothing at line
  stretch; f = 1 is the constant law; the built-in default is the presets' calibrated 0.301).
  The floor stands for the part of the grip that does not scale with the stowed length (the
  mouth's closing flap or a line tie at the mouth); with ``constant`` it has no effect.

The compiled kernels take the law as one number, the faded fraction phi (:func:`friction_law_code`):
F = friction_N (1 - phi l / L), phi = 0 for ``constant`` and 1 - f for ``proportional_stowed``.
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
        "proportional_stowed",
        description="friction law on the line paying out (see module docstring). Calibrated "
        "(docs/CALIBRATION.md): the grip falls as the stowed line shrinks",
    )
    friction_N: float = Field(
        440.0,
        ge=0,
        description="pack friction on the paying-out bundle with the whole line stowed, N. "
        "Calibrated (docs/CALIBRATION.md); the paper omits it.",
    )
    friction_floor_fraction: float = Field(
        0.301,
        ge=0,
        le=1,
        description="with friction_law 'proportional_stowed': the fraction f of friction_N left at line "
        "stretch, F = friction_N (f + (1 - f) (L - l) / L); 0: fades to nothing. Calibrated "
        "(docs/CALIBRATION.md): 0.301, the mouth's closing flap. No effect with 'constant'",
    )


def friction_law_code(pack: Pack) -> float:
    """The faded fraction phi of the friction law, the number the kernels take.

    F = friction_N (1 - phi l / L): phi = 0 for ``constant``, 1 - friction_floor_fraction for
    ``proportional_stowed``.
    """
    if pack.friction_law == "constant":
        return 0.0
    return 1.0 - pack.friction_floor_fraction


@njit(cache=True)
def friction_scalar_N(friction_N: float, law_code: float, extracted_length_m: float, length_m: float) -> float:
    """Pack friction on the paying-out line, N (bundle), compiled.

    F = friction_N (1 - phi) + friction_N phi (L - l) / L with phi = ``law_code`` in [0, 1]
    (:func:`friction_law_code`; 0 constant, 1 fading to nothing), l the extracted length,
    L the line length, (L - l) clipped at 0.
    """
    if law_code == 0.0:
        return friction_N
    stowed = length_m - extracted_length_m
    if stowed < 0.0:
        stowed = 0.0
    if law_code == 1.0:
        return friction_N * stowed / length_m
    return friction_N * ((1.0 - law_code) + law_code * stowed / length_m)


def friction_force_N(pack: Pack, extracted_length_m: float, length_m: float) -> float:
    """Pack friction on the paying-out line, N (bundle), by ``pack.friction_law`` and its floor."""
    return friction_scalar_N(pack.friction_N, friction_law_code(pack), extracted_length_m, length_m)
