"""Binding tapes (line ties): where they sit, how strong they are, and when they break.

Conventions (MODEL.md section 1):

- A tape's position is the distance along the line from the pilot-chute end, m: the extracted
  length at which it is reached. Its normalised arc length is ``s_tape = 1 - position / L``
  (s = 0 at the payload); :func:`tape_s_norm` is the one place that conversion is made.
- Break strengths are whole-bundle forces, N. A tape breaks when the bundle tension at it
  reaches its strength: ``T >= F_break`` (:func:`tape_breaks`). On contact the damper term
  jumps to c v_rel, so a tape already overloaded when it is reached breaks at once.
- A tape is rigid unless ``stretch_at_break_m`` gives its stretch delta_break at F_break: then
  it is a spring k_t = F_break / delta_break in series with the held line
  (:func:`tape_stiffness_N_m`), whose stored energy is lost at the break.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from pydantic import Field, field_validator, model_validator

from chuteline._base import Params


class Tapes(Params):
    """Binding tapes: positions from the pilot-chute end (m) and break strengths (bundle N)."""

    positions_m: tuple[float, ...] = Field(
        (), description="tape positions from the pilot-chute end, m, strictly increasing"
    )
    break_strength_N: tuple[float, ...] = Field(
        (),
        description="break strength of each tape (whole bundle), N; a single number applies to all",
    )
    stretch_at_break_m: tuple[float, ...] = Field(
        (),
        description=(
            "stretch of each tape at its break strength, m (>= 0; a single number applies to all; "
            "empty or 0: rigid tapes). An elastic tape is a spring k_t = F_break / stretch in series "
            "with the line; textile ties of ~50 mm that stretch 10-30 % before they break: 0.005-0.02 m"
        ),
    )

    @model_validator(mode="before")
    @classmethod
    def _broadcast(cls, data: Any) -> Any:
        if isinstance(data, dict):
            pos = data.get("positions_m", ())
            n = len(pos) if isinstance(pos, (list, tuple)) else 0
            for key in ("break_strength_N", "stretch_at_break_m"):
                v = data.get(key, ())
                if isinstance(v, (int, float)) and not isinstance(v, bool):
                    data = {**data, key: [float(v)] * n}
        return data

    @field_validator("positions_m")
    @classmethod
    def _increasing(cls, v: tuple[float, ...]) -> tuple[float, ...]:
        if any(p <= 0 for p in v):
            raise ValueError("tape positions must be > 0 m (distance from the pilot-chute end)")
        if any(b <= a for a, b in zip(v, v[1:], strict=False)):
            raise ValueError("tape positions must be strictly increasing")
        if len(v) > 50:
            raise ValueError("at most 50 tapes")
        return v

    @field_validator("break_strength_N")
    @classmethod
    def _positive(cls, v: tuple[float, ...]) -> tuple[float, ...]:
        if any(f <= 0 for f in v):
            raise ValueError("break strengths must be > 0 N")
        return v

    @field_validator("stretch_at_break_m")
    @classmethod
    def _non_negative(cls, v: tuple[float, ...]) -> tuple[float, ...]:
        if any(not (d >= 0.0 and d <= 1.0) for d in v):
            raise ValueError("tape stretch at break must be >= 0 m (0: rigid) and at most 1 m")
        return v

    @model_validator(mode="after")
    def _same_length(self) -> Tapes:
        if len(self.break_strength_N) != len(self.positions_m):
            raise ValueError(
                f"break_strength_N has {len(self.break_strength_N)} values for "
                f"{len(self.positions_m)} positions (give one number or one per tape)"
            )
        if self.stretch_at_break_m and len(self.stretch_at_break_m) != len(self.positions_m):
            raise ValueError(
                f"stretch_at_break_m has {len(self.stretch_at_break_m)} values for "
                f"{len(self.positions_m)} positions (give one number, one per tape, or none for rigid tapes)"
            )
        if self.stretch_at_break_m and not any(self.stretch_at_break_m):
            # all rigid: one spelling for one meaning (0, [0, ...] and none compare equal)
            object.__setattr__(self, "stretch_at_break_m", ())
        return self

    def stretch_m(self, i: int) -> float:
        """Stretch of tape ``i`` at its break strength, m (0: rigid; also when none is given)."""
        return self.stretch_at_break_m[i] if self.stretch_at_break_m else 0.0

    @property
    def count(self) -> int:
        """Number of tapes."""
        return len(self.positions_m)


def tape_s_norm(position_m: float | np.ndarray, length_m: float) -> float | np.ndarray:
    """Normalised arc length of a tape, s = 1 - position / L (s = 0 at the payload end)."""
    return (
        1.0 - np.asarray(position_m, dtype=float) / length_m
        if np.ndim(position_m)
        else 1.0 - float(position_m) / length_m
    )


def tape_breaks(tension_N: float, break_strength_N: float) -> bool:
    """True when the bundle tension at a tape reaches its break strength (T >= F_break)."""
    return tension_N >= break_strength_N


def evenly_spaced_positions_m(n_tapes: int, length_m: float) -> list[float]:
    """Positions k L / (N + 1), k = 1..N (the paper's 'evenly spaced', as G1), m."""
    return [k * length_m / (n_tapes + 1) for k in range(1, n_tapes + 1)]


def tape_stiffness_N_m(break_strength_N: float, stretch_at_break_m: float) -> float:
    """Stiffness of an elastic tape, k_t = F_break / delta_break, N/m.

    A tape is a linear, massless, tension-only spring that breaks at F_break, where it has
    stretched delta_break (MODEL.md section 1). In series with the held line of stiffness
    EA / l it makes the holding spring 1 / K = l / EA + 1 / k_t, and the energy it holds at its
    break, 0.5 F_break^2 / k_t = 0.5 F_break delta_break, J, is lost with it.

    Parameters
    ----------
    break_strength_N
        F_break, the tape's break strength (whole bundle), N, > 0.
    stretch_at_break_m
        delta_break, the tape's stretch at F_break, m, >= 0 (0: a rigid tape).

    Returns
    -------
    float
        k_t in N/m; 0 for a rigid tape (the kernels' marker for "no tape spring").
    """
    return float(break_strength_N) / float(stretch_at_break_m) if stretch_at_break_m > 0.0 else 0.0


def tape_compliance_m_N(break_strength_N: float, stretch_at_break_m: float) -> float:
    """Compliance of an elastic tape, 1 / k_t = delta_break / F_break, m/N (0: a rigid tape).

    Parameters
    ----------
    break_strength_N
        F_break, N, > 0.
    stretch_at_break_m
        delta_break, m, >= 0.

    Returns
    -------
    float
        1 / k_t in m/N, added to the line's l / EA in the reduced model's substage B.
    """
    return float(stretch_at_break_m) / float(break_strength_N)
