r"""Tape features: 3 numbers per tape for up to 6 tapes (18), padded and masked.

The paper adds "binding tape event features" as inputs, 3 per tape, 18 in all (Sect. 2.4), without
saying which three. Tapes are ordered as they are reached (by position from the pilot-chute end,
MODEL.md section 1); slot k holds the k-th tape reached; slots past the tape count are zeros
(the mask ``present`` says which slots are real). Two choices are implemented:

``design`` (from the parameter file alone, no solver):
    :math:`(s_{tape}, F_{break} / F_{ref}, 1)`, with :math:`s_{tape} = 1 - position / L`
    (:func:`chuteline.tapes.tape_s_norm`) and :math:`F_{ref}` the top of the trained strength range.

``events`` (design plus the tape's event times from the reduced two-body model, which costs
milliseconds; strength is implied by how long the tape held):
    :math:`(s_{tape}, t_{reach} / T_{max}, t_{break} / T_{max})`. A tape that is not reached or
    does not break gets the time :data:`NEVER` (= 2, beyond the normalised time range [0, 1]).

``events+stretch``:
    ``events`` plus one global feature, the reduced model's extraction (line-stretch) time
    :math:`t_{stretch} / T_{max}` (NEVER if it stagnates): 19 context values.

``events+state``:
    the context of ``events+stretch`` (19 values) and, per query point, 6 inputs read off the
    same reduced-model run at the point's time (:class:`ReducedState`,
    :func:`state_features`): where the bag mouth is along the line and which side of it the
    point lies, the two bodies' velocities, and the reduced model's tension there. The network
    then learns the lumped field as a correction to the reduced model's picture of it.

Padded slots are all zeros in every choice (s_tape = 0 is the payload end, where no tape can
sit, so the slot is unambiguous even without a present flag).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Literal

import numpy as np

from chuteline.config import Config
from chuteline.errors import ChutelineError
from chuteline.surrogate.design_space import Vary, scalar_features, scalars_from_lists
from chuteline.tapes import tape_s_norm

#: Most tapes a tape model takes (the paper's 18 = 3 x 6 features).
MAX_TAPES = 6
#: Normalised time given to an event that does not happen (outside [0, 1]).
NEVER = 2.0

FeatureKind = Literal["none", "design", "events", "events+stretch", "events+state"]
KINDS: tuple[str, ...] = ("none", "design", "events", "events+stretch", "events+state")
#: Number of per-point reduced-state inputs of the ``events+state`` kind.
N_STATE = 6
#: Width and offset of the deployed-side indicator of the state features, normalised s: the
#: step sits half a node spacing of the 122-node training line above the bag mouth, so that the
#: node at the mouth (after line stretch: the payload's own node, s = 0) is on the stowed side.
STATE_FRONT_WIDTH = 0.001
STATE_FRONT_OFFSET = 0.004
#: Time step of the reduced-state table, s.
STATE_DT_S = 2.5e-4
#: Sources of the event times (:attr:`FeatureSpec.events_from`).
EVENT_SOURCES: tuple[str, ...] = ("reduced", "event-model", "lumped")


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
    from chuteline.models import get_model

    summary = get_model("reduced").simulate(config, record=False).summary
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
    scalars : the varied scalars of the design space
        (:class:`~chuteline.surrogate.design_space.Vary`), appended to the context normalised
        to their ranges; empty for a tape-only design space.
    events_from : where the event times come from (:data:`EVENT_SOURCES`): ``reduced``, the
        reduced model's own; ``event-model``, the lumped model's as predicted by the model's
        :class:`~chuteline.surrogate.events.EventModel`, with the reduced state aligned to them
        (:func:`align_state`); ``lumped``, the lumped run's own (training and evaluation only:
        a query has no lumped run).
    """

    kind: str = "events"
    t_max_s: float = 1.5
    F_ref_N: float = 2000.0
    scalars: tuple[Vary, ...] = ()
    events_from: str = "reduced"

    def __post_init__(self) -> None:
        if self.kind not in KINDS:
            raise ChutelineError(f"features: unknown kind {self.kind!r}; choose one of {', '.join(KINDS)}")
        if self.events_from not in EVENT_SOURCES:
            raise ChutelineError(
                f"features.events_from: unknown source {self.events_from!r}; choose one of {', '.join(EVENT_SOURCES)}"
            )
        if self.events_from != "reduced" and self.kind != "events+state":
            raise ChutelineError(
                f"features.events_from = {self.events_from!r} needs the events+state kind (got {self.kind!r})"
            )
        if any(not isinstance(v, Vary) for v in self.scalars):  # as read from model.json: [key, lo, hi]
            object.__setattr__(self, "scalars", scalars_from_lists(self.scalars))  # type: ignore[arg-type]

    @property
    def n_context(self) -> int:
        """Length of the context vector: 0, 18 or 19 tape values, plus one per varied scalar."""
        n_tape = {"none": 0, "design": 3 * MAX_TAPES, "events": 3 * MAX_TAPES}.get(self.kind, 3 * MAX_TAPES + 1)
        return n_tape + len(self.scalars)

    @property
    def needs_events(self) -> bool:
        return self.kind.startswith("events")

    @property
    def n_state(self) -> int:
        """Number of per-point reduced-state inputs (:func:`state_features`): 0 or 6."""
        return N_STATE if self.kind == "events+state" else 0

    def to_dict(self) -> dict[str, Any]:
        d: dict[str, Any] = {"kind": self.kind, "t_max_s": self.t_max_s, "F_ref_N": self.F_ref_N}
        if self.events_from != "reduced":
            d["events_from"] = self.events_from
        if self.scalars:
            d["scalars"] = [v.to_list() for v in self.scalars]
        return d


@dataclass(frozen=True)
class ReducedState:
    r"""The reduced model's run of one configuration, tabulated for per-point features.

    Columns of ``table`` (rows at times ``k * dt_s``, k = 0 .. n-1; held at the last value after
    the run ends): pilot-chute and payload velocity as the field's component v_y (m/s, y up:
    :math:`v_y = -\sin\gamma\, v_{path}` for a path angle gamma below the horizontal), the bag
    mouth's normalised arc length :math:`s_{front} = 1 - l_{out} / L` (the line above it is
    deployed), bundle tension at the pilot-chute end and at the pack mouth (N).
    ``events`` are the same run's tape and stretch events, ``summary`` its summary.
    """

    dt_s: float
    table: np.ndarray
    events: TapeEvents
    summary: Any


def reduced_state(config: Config, t_max_s: float, dt_s: float = STATE_DT_S) -> ReducedState:
    """Integrate the reduced model once and tabulate its state on [0, t_max_s] (ms of CPU)."""
    from chuteline.models import get_model

    result = get_model("reduced").simulate(config, record=False)
    summary, solution = result.summary, result.solution
    n = int(round(t_max_s / dt_s)) + 1
    t = np.minimum(np.arange(n) * dt_s, solution.t_final_s)
    d = solution(t)
    L = config.lines.length_m
    to_y = -math.sin(math.radians(config.flight.flight_path_angle_deg))  # along the path -> v_y (y up)
    table = np.stack(
        [
            to_y * d["pilot_chute_v_along_path_m_s"],
            to_y * d["payload_v_along_path_m_s"],
            np.clip(1.0 - d["extracted_length_m"] / L, 0.0, 1.0),
            d["tension_pilot_end_N"],
            d["tension_pack_mouth_N"],
        ],
        axis=1,
    )
    return ReducedState(dt_s=dt_s, table=np.nan_to_num(table), events=events_from_summary(summary), summary=summary)


def _event_list(ev: TapeEvents) -> list[float | None]:
    """The events in their order in time: reach_0, break_0, reach_1, ..., stretch."""
    out: list[float | None] = []
    for a, b in zip(ev.t_reach_s, ev.t_break_s, strict=True):
        out += [a, b]
    return [*out, ev.extraction_time_s]


def time_warp_knots(source: TapeEvents, target: TapeEvents) -> tuple[np.ndarray, np.ndarray]:
    r"""Knots (t_target, t_source) of the monotone piecewise-linear map between two runs' events.

    Pairs of the same event in both runs, in time order, from (0, 0); a pair that would make
    either sequence decrease is dropped. Beyond the last knot the map has slope 1.
    """
    tt, ts = [0.0], [0.0]
    for a, b in zip(_event_list(target), _event_list(source), strict=True):
        if a is None or b is None or a < tt[-1] or b < ts[-1]:
            continue
        tt.append(float(a))
        ts.append(float(b))
    return np.asarray(tt), np.asarray(ts)


def align_state(state: ReducedState, events: TapeEvents) -> ReducedState:
    r"""The reduced run ``state`` with its time axis moved so that its events fall at ``events``.

    With the knots of :func:`time_warp_knots` (reduced events -> ``events``), the table row at
    time t is the reduced state at :math:`w(t)`, w piecewise linear through the knots (slope 1
    after the last), interpolated linearly in the original table. So the bag mouth reaches each
    tape, and the reduced velocities and tensions change, at the given event times; the
    returned state carries ``events``. float64, same step and length as ``state``.
    """
    kt, ks = time_warp_knots(state.events, events)
    n = len(state.table)
    t = np.arange(n) * state.dt_s
    w = np.interp(t, kt, ks) if len(kt) > 1 else t.copy()
    beyond = t > kt[-1]
    w[beyond] = ks[-1] + (t[beyond] - kt[-1])
    u = np.clip(w / state.dt_s, 0.0, n - 1.0)
    i0 = np.minimum(u.astype(np.int64), max(n - 2, 0))
    i1 = np.minimum(i0 + 1, n - 1)
    f = (u - i0)[:, None]
    table = state.table[i0] * (1.0 - f) + state.table[i1] * f
    return ReducedState(dt_s=state.dt_s, table=table, events=events, summary=state.summary)


def state_features(
    state: ReducedState, t_s: np.ndarray, s: np.ndarray, T_scale_N: float, v_scale_m_s: float
) -> np.ndarray:
    r"""The 6 per-point inputs of ``events+state`` at times ``t_s`` (s) and arc lengths ``s``.

    With the reduced state linearly interpolated to t (:class:`ReducedState`),
    :math:`d = s - s_{front}(t)`, the deployed-side indicator
    :math:`\chi = \sigma((d - 0.004) / 0.001)` (:data:`STATE_FRONT_OFFSET`, :data:`STATE_FRONT_WIDTH`):

    .. math::

        [\chi,\; d,\; (\chi v_{pc} + (1 - \chi) v_{pl}) / v_s,\;
         \chi (T_{mouth} + (T_{top} - T_{mouth}) \min(1, d^+ / (1 - s_{front}))) / T_s,\;
         v_{pc} / v_s,\; v_{pl} / v_s]

    i.e. the reduced model's velocity of the point (the deployed line moves with the pilot
    chute, the stowed line with the payload), its tension there (linear between the pack
    mouth and the pilot-chute end on the deployed part, zero in the pack), and the two
    velocities. float32 array (n, 6).
    """
    tq = np.asarray(t_s, dtype=np.float64).ravel()
    sq = np.asarray(s, dtype=np.float64).ravel()
    tab = state.table
    u = np.clip(tq / state.dt_s, 0.0, len(tab) - 1.0)
    i0 = np.minimum(u.astype(np.int64), len(tab) - 2) if len(tab) > 1 else np.zeros(len(u), dtype=np.int64)
    w = (u - i0)[:, None]
    i1 = np.minimum(i0 + 1, len(tab) - 1)
    v = tab[i0] * (1.0 - w) + tab[i1] * w
    v_pc, v_pl, s_f, T_top, T_mouth = v.T
    d = sq - s_f
    chi = 0.5 * (1.0 + np.tanh(0.5 * (d - STATE_FRONT_OFFSET) / STATE_FRONT_WIDTH))  # logistic, overflow-free
    frac = np.clip(d, 0.0, None) / np.maximum(1.0 - s_f, 1e-6)
    T_here = chi * (T_mouth + (T_top - T_mouth) * np.minimum(frac, 1.0))
    out = np.stack(
        [
            chi,
            d,
            (chi * v_pc + (1.0 - chi) * v_pl) / v_scale_m_s,
            T_here / T_scale_N,
            v_pc / v_scale_m_s,
            v_pl / v_scale_m_s,
        ],
        axis=1,
    )
    return out.astype(np.float32)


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
    extra = scalar_features(config, spec.scalars)  # the design space's varied scalars, in [0, 1]
    if spec.kind == "none":
        return extra, present
    order = np.argsort(config.tapes.positions_m)
    pos = np.asarray(config.tapes.positions_m, dtype=float)[order]
    fb = np.asarray(config.tapes.break_strength_N, dtype=float)[order]
    s_tape = np.atleast_1d(tape_s_norm(pos, config.lines.length_m)) if n else np.zeros(0)
    feats = np.zeros((MAX_TAPES, 3))
    if spec.kind == "design":
        for k in range(n):
            feats[k] = (s_tape[k], fb[k] / spec.F_ref_N, 1.0)
        return np.concatenate([feats.ravel(), extra]), present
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
    if spec.kind in ("events+stretch", "events+state"):
        out = np.concatenate([out, [_tnorm(events.extraction_time_s, spec.t_max_s)]])
    return np.concatenate([out, extra]), present
