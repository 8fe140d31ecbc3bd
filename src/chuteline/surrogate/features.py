r"""Tape features: 3 numbers per tape for up to 6 tapes (18), padded and masked.

The paper adds "binding tape event features" as inputs, 3 per tape, 18 in all (Sect. 2.4), without
saying which three. Tapes are ordered as they are reached (by position from the pilot-chute end,
MODEL.md section 1); slot k holds the k-th tape reached; slots past the tape count are zeros
(the mask ``present`` says which slots are real). Two choices are implemented:

``design`` (from the parameter file alone, no solver):
    :math:`(s_{tape}, F_{break} / F_{ref}, 1)`, with :math:`s_{tape} = 1 - position / L`
    (:func:`chuteline.tapes.tape_s`) and :math:`F_{ref}` the top of the trained strength range.

``events`` (design plus the tape's event times from the reduced two-body model, which costs
milliseconds; strength is implied by how long the tape held):
    :math:`(s_{tape}, t_{reach} / T_{max}, t_{break} / T_{max})`. A tape that is not reached or
    does not break gets the time :data:`NEVER` (= 2, beyond the normalised time range [0, 1]).

``events+stretch``:
    ``events`` plus one global feature, the reduced model's extraction (line-stretch) time
    :math:`t_{stretch} / T_{max}` (NEVER if it stagnates): 19 context values.

Padded slots are all zeros in every choice (s_tape = 0 is the payload end, where no tape can
sit, so the slot is unambiguous even without a present flag).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Literal

import numpy as np

from chuteline.config import Config
from chuteline.errors import ChutelineError
from chuteline.tapes import tape_s

#: Most tapes a tape model takes (the paper's 18 = 3 x 6 features).
MAX_TAPES = 6
#: Normalised time given to an event that does not happen (outside [0, 1]).
NEVER = 2.0

FeatureKind = Literal["none", "design", "events", "events+stretch"]
KINDS: tuple[str, ...] = ("none", "design", "events", "events+stretch")


@dataclass(frozen=True)
class TapeEvents:
    """Event times of one configuration, from the reduced model (s; None where not happening).

    ``t_reach_s[k]``, ``t_break_s[k]`` per tape in reach order; ``extraction_time_s`` the line
    stretch time.
    """

    t_reach_s: tuple[float | None, ...]
    t_break_s: tuple[float | None, ...]
    extraction_time_s: float | None

    def to_dict(self) -> dict[str, Any]:
        return {
            "t_reach_s": list(self.t_reach_s),
            "t_break_s": list(self.t_break_s),
            "extraction_time_s": self.extraction_time_s,
        }


def reduced_events(config: Config) -> TapeEvents:
    """Tape reach / break times and the extraction time from the reduced model (ms of CPU)."""
    from chuteline.models.reduced import simulate_reduced

    summary = simulate_reduced(config).summary
    return events_from_summary(summary)


def events_from_summary(summary: Any) -> TapeEvents:
    """:class:`TapeEvents` from a :class:`chuteline.results.Summary` (any model)."""
    tapes = sorted(summary.tapes, key=lambda e: e.position_m)
    return TapeEvents(
        t_reach_s=tuple(e.t_reach_s for e in tapes),
        t_break_s=tuple(e.t_break_s for e in tapes),
        extraction_time_s=summary.extraction_time_s,
    )


@dataclass(frozen=True)
class FeatureSpec:
    """How the context vector is built (stored in model.json).

    Attributes
    ----------
    kind : one of :data:`KINDS` ("none" for ``paper-a``: no context).
    t_max_s : the time normalisation T_max, s (t_norm = t / T_max).
    F_ref_N : strength normalisation of the ``design`` choice, N (bundle).
    """

    kind: str = "events"
    t_max_s: float = 1.5
    F_ref_N: float = 2000.0

    def __post_init__(self) -> None:
        if self.kind not in KINDS:
            raise ChutelineError(f"features: unknown kind {self.kind!r}; choose one of {', '.join(KINDS)}")

    @property
    def n_context(self) -> int:
        """Length of the context vector: 0, 18 or 19."""
        return {"none": 0, "design": 3 * MAX_TAPES, "events": 3 * MAX_TAPES}.get(self.kind, 3 * MAX_TAPES + 1)

    @property
    def needs_events(self) -> bool:
        return self.kind.startswith("events")

    def to_dict(self) -> dict[str, Any]:
        return {"kind": self.kind, "t_max_s": self.t_max_s, "F_ref_N": self.F_ref_N}


def _tnorm(t: float | None, t_max: float) -> float:
    return NEVER if t is None else float(t) / t_max


def tape_features(config: Config, spec: FeatureSpec, events: TapeEvents | None = None) -> tuple[np.ndarray, np.ndarray]:
    """The context vector of a configuration and the mask of real tape slots.

    Parameters
    ----------
    config : the configuration (its ``tapes`` and ``lines.length_m`` are read).
    spec : which features.
    events : reduced-model events; computed with :func:`reduced_events` when needed and None.

    Returns
    -------
    features : float64 array of length ``spec.n_context``.
    present : bool array of length :data:`MAX_TAPES`.

    Raises
    ------
    ChutelineError
        When the configuration has more than :data:`MAX_TAPES` tapes.
    """
    n = config.tapes.count
    if n > MAX_TAPES:
        raise ChutelineError(f"tapes.positions_m: {n} tapes; the surrogate takes at most {MAX_TAPES}")
    present = np.zeros(MAX_TAPES, dtype=bool)
    present[:n] = True
    if spec.kind == "none":
        return np.zeros(0), present
    order = np.argsort(config.tapes.positions_m)
    pos = np.asarray(config.tapes.positions_m, dtype=float)[order]
    fb = np.asarray(config.tapes.break_strength_N, dtype=float)[order]
    s_tape = np.atleast_1d(tape_s(pos, config.lines.length_m)) if n else np.zeros(0)
    feats = np.zeros((MAX_TAPES, 3))
    if spec.kind == "design":
        for k in range(n):
            feats[k] = (s_tape[k], fb[k] / spec.F_ref_N, 1.0)
        return feats.ravel(), present
    if events is None:
        events = reduced_events(config)
    if len(events.t_reach_s) != n:
        raise ChutelineError(f"features: {len(events.t_reach_s)} tape events for {n} tapes")
    for k in range(n):
        feats[k] = (
            s_tape[k],
            _tnorm(events.t_reach_s[k], spec.t_max_s),
            _tnorm(events.t_break_s[k], spec.t_max_s),
        )
    out = feats.ravel()
    if spec.kind == "events+stretch":
        out = np.concatenate([out, [_tnorm(events.extraction_time_s, spec.t_max_s)]])
    return out, present
