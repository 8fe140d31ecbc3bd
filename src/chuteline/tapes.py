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
- Each tie has a law (``tapes.law``): ``break`` (a binding tape, the default) breaks at its
  strength and frees the line at once; ``slip`` (a stow loop or rubber band) lets the line slide
  through it at a resisting force equal to its strength for ``slip_length_m`` of line, then lets
  go. A slip tie of slip length 0 is a break tape of the same strength; of strength 0 it is no
  tie; of a strength the line never reaches, a tape that never breaks. The models read the laws
  through :attr:`Tapes.items` (one :class:`TapeItem` per tie) or, in compiled kernels,
  :func:`tape_law_arrays`.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Literal

import numpy as np
from pydantic import Field, field_validator, model_validator

from chuteline._base import Params

#: Kernel code of each tape law (``tapes.law``), the values of :func:`tape_law_arrays`' first array.
LAW_BREAK = 0
LAW_SLIP = 1
LAW_CODES: dict[str, int] = {"break": LAW_BREAK, "slip": LAW_SLIP}

TapeLaw = Literal["break", "slip"]

#: The line's load at a tie is read in the band just above it, on its loaded side:
#: s_tape < s <= s_tape + LOAD_BAND_S_NORM (normalised arc length; 0.05 is 1.2 m of a 24 m line) ...
LOAD_BAND_S_NORM = 0.05
#: ... from the tie's reach to this long after it frees the line, s (the release pulse passing).
#: The lumped model records the largest tension there at its own step
#: (``TapeEvent.peak_tension_above_N``; its kernel's per-tape ``band_peak_N``); the surrogate's
#: evaluation reads its fracture row over the same band and window (:mod:`chuteline.surrogate.evaluate`).
LOAD_WINDOW_AFTER_S = 5e-3


@dataclass(frozen=True)
class TapeItem:
    """One tie on the line, as the models see it.

    Attributes
    ----------
    position_m
        Distance from the pilot-chute end at which it is reached, m.
    strength_N
        Force at which it gives way (whole bundle), N: a ``break`` tape breaks at it, a ``slip``
        tie lets the line slide through at it and resists the sliding line with it.
    law
        ``"break"`` or ``"slip"``.
    stretch_at_break_m
        A break tape's stretch at its strength, m (0: rigid; always 0 for a slip tie).
    slip_length_m
        A slip tie's length of line that slides through before it lets go, m (0 for a break tape).
    """

    position_m: float
    strength_N: float
    law: TapeLaw
    stretch_at_break_m: float
    slip_length_m: float

    @property
    def law_code(self) -> int:
        """The law's kernel code (:data:`LAW_BREAK` or :data:`LAW_SLIP`)."""
        return LAW_CODES[self.law]


class Tapes(Params):
    """Ties on the line: positions from the pilot-chute end (m), strengths (bundle N) and laws."""

    positions_m: tuple[float, ...] = Field(
        (), description="tape positions from the pilot-chute end, m, strictly increasing"
    )
    break_strength_N: tuple[float, ...] = Field(
        (),
        description=(
            "force at which each tie gives way (whole bundle), N; a single number applies to all: "
            "a tape (law break) breaks at it, a slip tie (law slip) lets the line slide through at it"
        ),
    )
    stretch_at_break_m: tuple[float, ...] = Field(
        (),
        description=(
            "stretch of each tape at its break strength, m (>= 0; a single number applies to all; "
            "empty or 0: rigid tapes). An elastic tape is a spring k_t = F_break / stretch in series "
            "with the line; textile ties of ~50 mm that stretch 10-30 % before they break: 0.005-0.02 m"
        ),
    )
    law: tuple[TapeLaw, ...] = Field(
        (),
        description=(
            "law of each tie, 'break' or 'slip' (a single value applies to all; empty: all 'break'). "
            "break: a binding tape that breaks at its strength; slip: a stow loop or rubber band "
            "that lets the line slide through at its strength for slip_length_m, then lets go"
        ),
    )
    slip_length_m: tuple[float, ...] = Field(
        (),
        description=(
            "length of line that slides through each slip tie before it lets go, m (>= 0; a single "
            "number applies to all; ignored for break tapes; the tie's position plus it must not "
            "pass the next tie or the line's end); a stow loop's bight, twice its depth: 0.05-0.3 m"
        ),
    )

    @model_validator(mode="before")
    @classmethod
    def _broadcast(cls, data: Any) -> Any:
        if isinstance(data, dict):
            pos = data.get("positions_m", ())
            n = len(pos) if isinstance(pos, (list, tuple)) else 0
            for key in ("break_strength_N", "stretch_at_break_m", "slip_length_m"):
                v = data.get(key, ())
                if isinstance(v, (int, float)) and not isinstance(v, bool):
                    data = {**data, key: [float(v)] * n}
            law = data.get("law", ())
            if isinstance(law, str):
                data = {**data, "law": [law] * n}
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
        self._check_laws()
        return self

    def _check_laws(self) -> None:
        n = len(self.positions_m)
        if self.law and len(self.law) != n:
            raise ValueError(
                f"law has {len(self.law)} values for {n} positions (give one, one per tape, or none for all 'break')"
            )
        if self.law and all(law == "break" for law in self.law):
            # all break tapes: one spelling for one meaning (none and ['break', ...] compare equal)
            object.__setattr__(self, "law", ())
        if self.slip_length_m and len(self.slip_length_m) != n:
            raise ValueError(
                f"slip_length_m has {len(self.slip_length_m)} values for {n} positions "
                "(give one number, one per tape, or none)"
            )
        if not self.law:
            if self.slip_length_m and any(self.slip_length_m):
                raise ValueError("slip_length_m is given but no tie has law 'slip' (tapes.law)")
            object.__setattr__(self, "slip_length_m", ())
            return
        if not self.slip_length_m:
            raise ValueError("tapes.law names a 'slip' tie: give its slip_length_m (>= 0 m)")
        for i, law in enumerate(self.law):
            if law != "slip":
                continue
            if self.stretch_at_break_m and self.stretch_at_break_m[i] > 0.0:
                raise ValueError(
                    f"tape {i} is a slip tie: stretch_at_break_m[{i}] must be 0 (it applies to break tapes)"
                )
            end = self.positions_m[i] + self.slip_length_m[i]
            if i + 1 < n and end > self.positions_m[i + 1]:
                raise ValueError(
                    f"slip tie {i} at {self.positions_m[i]} m slides {self.slip_length_m[i]} m, past the next "
                    f"tie at {self.positions_m[i + 1]} m: slip_length_m[{i}] must be <= "
                    f"{self.positions_m[i + 1] - self.positions_m[i]:.6g} m"
                )

    def law_of(self, i: int) -> TapeLaw:
        """Law of tie ``i`` ('break' when none is given)."""
        return self.law[i] if self.law else "break"

    def slip_m(self, i: int) -> float:
        """Slip length of tie ``i``, m (0 for a break tape and when none is given)."""
        return self.slip_length_m[i] if self.law and self.law[i] == "slip" else 0.0

    @property
    def has_slip(self) -> bool:
        """True when any tie is a slip tie."""
        return any(law == "slip" for law in self.law)

    @property
    def items(self) -> tuple[TapeItem, ...]:
        """One :class:`TapeItem` per tie, from the pilot-chute end to the payload."""
        return tuple(
            TapeItem(
                position_m=self.positions_m[i],
                strength_N=self.break_strength_N[i],
                law=self.law_of(i),
                stretch_at_break_m=self.stretch_m(i),
                slip_length_m=self.slip_m(i),
            )
            for i in range(self.count)
        )

    @field_validator("slip_length_m")
    @classmethod
    def _slip_non_negative(cls, v: tuple[float, ...]) -> tuple[float, ...]:
        if any(not (d >= 0.0 and d <= 100.0) for d in v):
            raise ValueError("slip lengths must be >= 0 m and at most 100 m")
        return v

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


def tape_law_arrays(tapes: Tapes) -> tuple[np.ndarray, np.ndarray]:
    """The ties' laws as the compiled kernels take them.

    Parameters
    ----------
    tapes
        The configuration's ties.

    Returns
    -------
    law_code : numpy.ndarray of int64, shape (n,)
        :data:`LAW_BREAK` or :data:`LAW_SLIP` per tie.
    slip_length_m : numpy.ndarray of float64, shape (n,)
        Each tie's slip length, m (0 for a break tape).
    """
    items = tapes.items
    return (
        np.array([t.law_code for t in items], dtype=np.int64),
        np.array([t.slip_length_m for t in items], dtype=np.float64),
    )

