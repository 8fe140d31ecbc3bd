r"""The design space of a surrogate: which parameters of the base configuration vary, and how far.

A design space is a base configuration (a preset or a YAML file) and a list of ranges
``KEY=LO:HI`` (``chuteline train --vary``). Two kinds of key:

- the tapes: ``tapes.positions_m`` (m from the pilot-chute end) and
  ``tapes.break_strength_N`` (bundle, N) set the ranges the tape layouts are drawn from
  (:mod:`chuteline.surrogate.dataset`); ``tapes.count`` (integers) the tape count. Either both
  ranges are given, or neither: then every training configuration keeps the base's tapes;
- any other numeric scalar of the configuration's physical sections (``payload.mass_kg``,
  ``pack.friction_N``, ``flight.v0_m_s``, ``lines.elastic_modulus_Pa``, ...): each training
  configuration draws it uniformly in [LO, HI], and the network is told it as one context input
  normalised to the range, :math:`u = (x - LO) / (HI - LO) \in [0, 1]`
  (:func:`scalar_features`).

Numerical settings (``solver``, ``lumped``, ``reduced``) are not design parameters. Every
problem is a one-line :class:`~chuteline.errors.ChutelineError` naming the key.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from chuteline.config import Config, derive
from chuteline.errors import ChutelineError

#: Sections of the configuration that hold numerical settings, not design parameters.
NUMERICS_SECTIONS = ("solver", "lumped", "reduced")
#: The tape keys and what they set.
TAPE_KEYS = ("tapes.positions_m", "tapes.break_strength_N", "tapes.count")


@dataclass(frozen=True)
class Vary:
    """One varied scalar: its dotted key and its range [lo, hi] (the key's units)."""

    key: str
    lo: float
    hi: float

    def to_list(self) -> list[Any]:
        return [self.key, self.lo, self.hi]

    def normalise(self, value: float) -> float:
        """(value - lo) / (hi - lo): 0 at the bottom of the range, 1 at the top."""
        return (value - self.lo) / (self.hi - self.lo)


def flatten(d: dict[str, Any], prefix: str = "") -> dict[str, Any]:
    """A nested mapping as {dotted.key: leaf value}."""
    out: dict[str, Any] = {}
    for k, v in d.items():
        key = f"{prefix}{k}"
        if isinstance(v, dict):
            out.update(flatten(v, key + "."))
        else:
            out[key] = v
    return out


def _is_number(v: Any) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool)


def parse_range(item: str) -> tuple[str, float, float]:
    """``KEY=LO:HI`` as (key, lo, hi); a one-line error when malformed or LO >= HI."""
    key, eq, text = item.partition("=")
    key = key.strip()
    if not eq or not key:
        raise ChutelineError(f"--vary {item!r}: expected KEY=LO:HI (e.g. payload.mass_kg=80:120)")
    lo_s, colon, hi_s = text.partition(":")
    try:
        if not colon:
            raise ValueError
        lo, hi = float(lo_s), float(hi_s)
    except ValueError:
        raise ChutelineError(f"--vary {key}: range {text!r} is not LO:HI (two numbers)") from None
    if not (math.isfinite(lo) and math.isfinite(hi)):
        raise ChutelineError(f"--vary {key}: range {text!r} must be finite numbers")
    if lo >= hi:
        raise ChutelineError(f"--vary {key}: LO = {lo:g} must be below HI = {hi:g}")
    return key, lo, hi


def scalar_keys(base: Config) -> list[str]:
    """The keys of ``base`` that ``--vary`` accepts as scalars (numeric leaves of physical sections)."""
    flat = flatten({k: v for k, v in base.to_dict().items() if k not in (*NUMERICS_SECTIONS, "tapes", "name")})
    return sorted(k for k, v in flat.items() if _is_number(v))


def check_scalar(base: Config, key: str, lo: float, hi: float) -> Vary:
    """A :class:`Vary` for a scalar key of ``base``, after checking that the key is one and that
    configurations at both ends of the range are valid."""
    section = key.split(".", 1)[0]
    if section in NUMERICS_SECTIONS:
        raise ChutelineError(f"--vary {key}: a numerical setting ({section}), not a design parameter")
    flat = flatten(base.to_dict())
    if key not in flat:
        if any(k.startswith(key + ".") for k in flat):
            raise ChutelineError(f"--vary {key}: a section, not a scalar; give one of its keys ({key}.NAME)")
        near = [k for k in scalar_keys(base) if k.startswith(section + ".")]
        hint = f"; {section} has {', '.join(k.split('.', 1)[1] for k in near)}" if near else ""
        raise ChutelineError(f"--vary {key}: no such parameter{hint}")
    if not _is_number(flat[key]):
        raise ChutelineError(f"--vary {key}: not a numeric scalar (its value is {flat[key]!r})")
    for end in (lo, hi):
        try:
            with_scalars(base, {key: end})
        except ChutelineError as err:
            raise ChutelineError(f"--vary {key}={lo:g}:{hi:g}: {key} = {end:g} is not valid ({err})") from None
    return Vary(key, lo, hi)


def with_scalars(config: Config, values: dict[str, float]) -> Config:
    """``config`` with the scalars ``values`` ({dotted.key: value}) set (validated)."""
    if not values:
        return config
    return derive(config, values, where="--vary")


@dataclass(frozen=True)
class DesignSpace:
    """What ``--vary`` asked for: tape ranges (None: the base's tapes, fixed) and scalar ranges."""

    positions_m: tuple[float, float] | None
    strengths_N: tuple[float, float] | None
    tape_count: tuple[int, int] | None
    scalars: tuple[Vary, ...]

    @property
    def varies_tapes(self) -> bool:
        return self.positions_m is not None


def parse_design_space(base: Config, items: Iterable[str]) -> DesignSpace:
    """The design space of ``--vary`` items over ``base``; one-line errors naming the key.

    Raises
    ------
    ChutelineError
        Malformed item, LO >= HI, a key given twice, an unknown or non-scalar key, a numerical
        setting, a range whose ends give an invalid configuration, only one of the two tape
        ranges, or a tape count outside 0 .. 6.
    """
    from chuteline.surrogate.features import MAX_TAPES

    seen: set[str] = set()
    tape: dict[str, tuple[float, float]] = {}
    scalars: list[Vary] = []
    for item in items:
        key, lo, hi = parse_range(item)
        if key in seen:
            raise ChutelineError(f"--vary {key}: given twice")
        seen.add(key)
        if key in TAPE_KEYS:
            tape[key] = (lo, hi)
        elif key.startswith("tapes."):
            raise ChutelineError(f"--vary {key}: the tapes vary by {', '.join(TAPE_KEYS)}")
        else:
            scalars.append(check_scalar(base, key, lo, hi))
    pos, fb, cnt = (tape.get(k) for k in TAPE_KEYS)
    if (pos is None) != (fb is None):
        given, missing = ("tapes.positions_m", "tapes.break_strength_N")[:: 1 if pos else -1]
        raise ChutelineError(f"--vary {given}: give --vary {missing}=LO:HI too (the tapes vary together)")
    if cnt is not None and pos is None:
        raise ChutelineError(
            "--vary tapes.count: give the tapes' ranges too (tapes.positions_m, tapes.break_strength_N)"
        )
    count: tuple[int, int] | None = None
    if cnt is not None:
        c_lo, c_hi = cnt
        if c_lo != int(c_lo) or c_hi != int(c_hi) or c_lo < 0 or c_hi > MAX_TAPES:
            raise ChutelineError(f"--vary tapes.count={c_lo:g}:{c_hi:g}: whole numbers in 0 .. {MAX_TAPES}")
        count = (int(c_lo), int(c_hi))
    if pos is not None:
        L = base.lines.length_m
        if pos[0] <= 0.0 or pos[1] >= L:
            raise ChutelineError(
                f"--vary tapes.positions_m={pos[0]:g}:{pos[1]:g}: must lie inside the line (0, {L:g}) m"
            )
        if fb is not None and fb[0] <= 0.0:
            raise ChutelineError(f"--vary tapes.break_strength_N={fb[0]:g}:{fb[1]:g}: strengths must be > 0 N")
    return DesignSpace(positions_m=pos, strengths_N=fb, tape_count=count, scalars=tuple(scalars))


def scalars_from_lists(items: Sequence[Sequence[Any]] | None) -> tuple[Vary, ...]:
    """Scalar ranges as stored in model.json ([key, lo, hi] lists)."""
    return tuple(Vary(str(k), float(lo), float(hi)) for k, lo, hi in (items or ()))


def draw_scalars(rng: np.random.Generator, scalars: Sequence[Vary]) -> dict[str, float]:
    """One uniform draw of each varied scalar in its range, rounded to 6 significant digits."""
    return {v.key: float(f"{rng.uniform(v.lo, v.hi):.6g}") for v in scalars}


def scalar_features(config: Config, scalars: Sequence[Vary]) -> np.ndarray:
    """The varied scalars of ``config`` normalised to their ranges, :math:`(x - LO) / (HI - LO)`."""
    if not scalars:
        return np.zeros(0)
    flat = flatten(config.to_dict())
    return np.array([v.normalise(float(flat[v.key])) for v in scalars], dtype=float)
