r"""The lumped model's event times, predicted from the reduced model's run: :class:`EventModel`.

The surrogate learns the lumped (reference) field, whose transients sit at the lumped model's
tape reach and break times and line stretch. The reduced two-body model's events scatter by
several milliseconds around those: on the shipped data set's held-out layouts its tape reaches
come 5 ms early on average (more for later tapes), its breaks 3 ms off, its line stretch 10 ms
early. An :class:`EventModel` corrects them:

.. math::

    t^{L}_{e} = t^{R}_{e} + \phi(\text{layout}, \text{reduced run})^\top w_{e}

for each event e (the reach and the break of tape slot k = 0 .. 5, by position from the
pilot-chute end, and line stretch), a ridge regression (closed form, numpy) per event, fitted
to the lumped runs of the training configurations; the ridge weight is chosen on the validation
configurations. :func:`event_design` builds phi: per tape slot the position / L, F_break / 2000
N, the reduced model's reach time, reach-to-break time and line stretch time, its relative
velocity at the reach, and the regime of the lumped line's break (below), plus the tape count.

Break regime. In the lumped line a tape reached at the relative velocity v_rel is loaded at
once to about F_pack + Z v_rel (Z = sqrt(EA mu), the line's impedance); if that does not break
it, the tension at the tape rises in steps each time the wave reflected at the pilot chute
returns, one round trip 2 x / c later (x the tape's distance from the pilot-chute end,
c = sqrt(EA / mu)). With the load ratio :math:`r = (F_{break} - F_{pack}) / (Z v_{rel})`
(:math:`F_{pack}` = ``pack.friction_N``, the friction law's nominal value) the
break is immediate for r below about 1.7, after one round trip up to about 2.8, after one to two
above. The features of a break include :math:`h_1 = \sigma((r - 1.7) / 0.03)`,
:math:`h_2 = \sigma((r - 2.8) / 0.03)` and the products with the round-trip time, so the linear
fit can place those steps. The thresholds were read off the lumped runs (docs/dev/surrogate_0.1.0.md).

The model is stored in model.json (``event_model``: JSON arrays, no pickles) and used at query
time in place of the reduced model's events (:mod:`chuteline.surrogate.query`).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from chuteline.config import Config
from chuteline.errors import ChutelineError
from chuteline.surrogate.features import MAX_TAPES, ReducedState, TapeEvents

#: Format tag of a stored event model (model.json ``event_model.format``).
FORMAT = "chuteline-event-model/1"
#: Load-ratio thresholds of the break regimes (immediate / one round trip / one to two).
REGIME_RATIO = (1.7, 2.8)
#: Width of the logistic regime steps, in load ratio.
REGIME_WIDTH = 0.03
#: Ridge weights tried on the validation configurations (times the number of samples).
RIDGE_GRID = (1e-5, 1e-4, 1e-3, 1e-2, 1e-1)
#: Smallest time between consecutive predicted events, s (keeps the sequence ordered).
MIN_GAP_S = 1e-4
#: Event names in the order of :attr:`EventModel.weights`.
EVENTS = tuple([f"reach{k}" for k in range(MAX_TAPES)] + [f"break{k}" for k in range(MAX_TAPES)] + ["stretch"])


def _line_constants(config: Config) -> tuple[float, float]:
    """Impedance Z = sqrt(EA mu) (N s/m) and wave speed c = sqrt(EA / mu) (m/s) of the bundle."""
    from chuteline.line_bundle import BundleProperties

    b = BundleProperties.from_lines(config.lines)
    return float(b.impedance_N_s_m), float(b.wave_speed_m_s)


def _at(state: ReducedState, t: float, col: int) -> float:
    """Column ``col`` of the reduced state table, linearly interpolated at t (s)."""
    tab = state.table
    u = min(max(t / state.dt_s, 0.0), len(tab) - 1.0)
    j = min(int(u), len(tab) - 2)
    w = u - j
    return float(tab[j, col] * (1.0 - w) + tab[j + 1, col] * w)


def _sig(x: float) -> float:
    return 0.5 * (1.0 + math.tanh(0.5 * x))


N_SLOT = 7  # features per tape slot in the common part


def event_design(config: Config, state: ReducedState) -> tuple[np.ndarray, np.ndarray]:
    r"""The regression inputs of one configuration.

    Returns
    -------
    common : float64 array (1 + 7 * 6 + 3,): a constant, per tape slot (position / L, F_break /
        2000 N, t_reach, (t_break - t_reach) / 50 ms, v_rel / 40 m/s at the reach, the load
        ratio r / 3, the round trip 2 x / c / 20 ms; zeros for an empty slot), the tape count / 6,
        the reduced model's stretch time (s; 2 when it does not stretch) and v_rel / 40 m/s there.
    regime : float64 array (6, 6): per slot :math:`[h_1, \tau h_1, \tau h_2, \tau h_1 (r - r_1)^+,
        \tau h_2 (r - r_2)^+, \tau]` with :math:`\tau` the round trip in ms (module docstring).
    """
    tapes = config.tapes
    n = tapes.count
    if n > MAX_TAPES:
        raise ChutelineError(f"tapes.positions_m: {n} tapes; the event model takes at most {MAX_TAPES}")
    Z, c = _line_constants(config)
    F_pack = float(config.pack.friction_N)
    L = config.lines.length_m
    order = np.argsort(tapes.positions_m)
    pos = np.asarray(tapes.positions_m, dtype=float)[order]
    fb = np.asarray(tapes.break_strength_N, dtype=float)[order]
    ev = state.events
    if len(ev.t_reach_s) != n:
        raise ChutelineError(f"event model: {len(ev.t_reach_s)} reduced-model tape events for {n} tapes")
    slots = np.zeros((MAX_TAPES, N_SLOT))
    regime = np.zeros((MAX_TAPES, 6))
    for k in range(n):
        tr, tb = ev.t_reach_s[k], ev.t_break_s[k]
        if tr is None:
            continue
        v_rel = abs(_at(state, tr, 0) - _at(state, tr, 1))
        ratio = (fb[k] - F_pack) / max(Z * v_rel, 1e-9)
        rt_s = 2.0 * pos[k] / c
        slots[k] = [
            pos[k] / L,
            fb[k] / 2000.0,
            tr,
            (tb - tr) / 0.05 if tb is not None else 2.0,
            v_rel / 40.0,
            ratio / 3.0,
            rt_s / 0.02,
        ]
        h1 = _sig((ratio - REGIME_RATIO[0]) / REGIME_WIDTH)
        h2 = _sig((ratio - REGIME_RATIO[1]) / REGIME_WIDTH)
        rt_ms = rt_s * 1e3
        r1 = min(max(ratio - REGIME_RATIO[0], 0.0), 3.0)
        r2 = min(max(ratio - REGIME_RATIO[1], 0.0), 3.0)
        regime[k] = [h1, rt_ms * h1, rt_ms * h2, rt_ms * h1 * r1, rt_ms * h2 * r2, rt_ms]
    te = ev.extraction_time_s
    v_e = abs(_at(state, te, 0) - _at(state, te, 1)) if te is not None else 0.0
    common = np.concatenate([[1.0], slots.ravel(), [n / MAX_TAPES, te if te is not None else 2.0, v_e / 40.0]])
    return common, regime


def _row(common: np.ndarray, regime: np.ndarray, e: int) -> np.ndarray:
    """The input row of event e (:data:`EVENTS` index): breaks add their slot's regime features."""
    if MAX_TAPES <= e < 2 * MAX_TAPES:
        return np.concatenate([common, regime[e - MAX_TAPES]])
    return np.concatenate([common, np.zeros(regime.shape[1])])


def _event_time(ev: TapeEvents, e: int) -> float | None:
    """The time of event e (:data:`EVENTS` index) in ``ev``, s (None where it does not happen)."""
    if e < MAX_TAPES:
        return ev.t_reach_s[e] if e < len(ev.t_reach_s) else None
    if e < 2 * MAX_TAPES:
        k = e - MAX_TAPES
        return ev.t_break_s[k] if k < len(ev.t_break_s) else None
    return ev.extraction_time_s


@dataclass
class EventModel:
    """Ridge corrections of the reduced model's event times to the lumped model's.

    Attributes
    ----------
    weights : one weight vector per event of :data:`EVENTS` (ms of offset per unit input);
        an event never seen in training has all-zero weights (offset 0).
    ridge : the ridge weight per event, chosen on the validation configurations.
    errors_ms : the errors measured when it was fitted (``{"test": {"reach": {...}, ...}, ...}``),
        in model.json.
    n_fit : training samples per event.
    """

    weights: np.ndarray
    ridge: list[float]
    errors_ms: dict[str, Any] = field(default_factory=dict)
    n_fit: list[int] = field(default_factory=list)

    # -------------------------------------------------------------- prediction

    def offsets_ms(self, config: Config, state: ReducedState) -> np.ndarray:
        """Predicted lumped-minus-reduced offset of every event of :data:`EVENTS`, ms."""
        common, regime = event_design(config, state)
        return np.array([_row(common, regime, e) @ self.weights[e] for e in range(len(EVENTS))])

    def predict(self, config: Config, state: ReducedState) -> TapeEvents:
        """The lumped model's events of ``config``, from the reduced run ``state`` (s).

        An event the reduced model does not reach stays None. The sequence reach_0 <= break_0 <
        reach_1 ... is kept ordered (each at least :data:`MIN_GAP_S` after the one before, a
        break never before its reach).
        """
        ev = state.events
        n = len(ev.t_reach_s)
        off = self.offsets_ms(config, state) * 1e-3
        reach: list[float | None] = []
        brk: list[float | None] = []
        last = 0.0
        for k in range(n):
            tr, tb = ev.t_reach_s[k], ev.t_break_s[k]
            r = None if tr is None else max(tr + off[k], last + MIN_GAP_S)
            if r is not None:
                last = r
            b = None if tb is None else max(tb + off[MAX_TAPES + k], last + MIN_GAP_S)
            if b is not None:
                last = b
            reach.append(r)
            brk.append(b)
        te = ev.extraction_time_s
        stretch = None if te is None else max(te + off[-1], last + MIN_GAP_S)
        return TapeEvents(tuple(reach), tuple(brk), stretch)

    # -------------------------------------------------------------- storage

    def to_dict(self) -> dict[str, Any]:
        return {
            "format": FORMAT,
            "events": list(EVENTS),
            "weights": [[float(x) for x in w] for w in self.weights],
            "ridge": [float(x) for x in self.ridge],
            "n_fit": [int(x) for x in self.n_fit],
            "errors_ms": self.errors_ms,
        }

    @classmethod
    def from_dict(cls, d: dict[str, Any]) -> EventModel:
        """An event model from model.json's ``event_model``; one-line error if malformed."""
        if not isinstance(d, dict) or d.get("format") != FORMAT:
            raise ChutelineError(f"event_model: not a {FORMAT} record (retrain the model)")
        try:
            w = np.asarray(d["weights"], dtype=float)
        except (KeyError, TypeError, ValueError):
            raise ChutelineError("event_model.weights: missing or not a numeric array") from None
        n_in = 1 + N_SLOT * MAX_TAPES + 3 + 6
        if w.shape != (len(EVENTS), n_in) or not np.all(np.isfinite(w)):
            raise ChutelineError(f"event_model.weights: shape {w.shape}, expected ({len(EVENTS)}, {n_in}), finite")
        return cls(
            weights=w, ridge=list(d.get("ridge", [])), errors_ms=d.get("errors_ms", {}), n_fit=list(d.get("n_fit", []))
        )


# ------------------------------------------------------------------ fitting


@dataclass
class EventSample:
    """One configuration's inputs and its reference (lumped) events, for fitting and scoring."""

    index: int
    config: Config
    state: ReducedState
    reference: TapeEvents


def _design_rows(samples: list[EventSample]) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Stacked rows: inputs (m, p), target offsets ms (m,), event index (m,), sample position (m,)."""
    X, y, ev, who = [], [], [], []
    for j, smp in enumerate(samples):
        common, regime = event_design(smp.config, smp.state)
        for e in range(len(EVENTS)):
            tr, tl = _event_time(smp.state.events, e), _event_time(smp.reference, e)
            if tr is None or tl is None:
                continue
            X.append(_row(common, regime, e))
            y.append((tl - tr) * 1e3)
            ev.append(e)
            who.append(j)
    p = 1 + N_SLOT * MAX_TAPES + 3 + 6
    return (
        np.asarray(X, dtype=float).reshape(-1, p),
        np.asarray(y, dtype=float),
        np.asarray(ev, dtype=np.int64),
        np.asarray(who, dtype=np.int64),
    )


def _solve(A: np.ndarray, y: np.ndarray, lam: float) -> np.ndarray:
    """Ridge solution argmin |A w - y|^2 + lam m |w|^2 (the constant column not penalised)."""
    m, p = A.shape
    P = np.eye(p) * lam * max(m, 1)
    P[0, 0] = 0.0
    return np.linalg.solve(A.T @ A + P + 1e-12 * np.eye(p), A.T @ y)


def fit_event_model(train: list[EventSample], val: list[EventSample] | None = None) -> EventModel:
    """Fit one ridge regression per event on ``train``; the ridge weight by the lowest mean
    absolute error on ``val`` (on ``train`` itself when no validation samples have that event).

    Raises ChutelineError when ``train`` holds no events at all.
    """
    X, y, ev, _ = _design_rows(train)
    if not len(y):
        raise ChutelineError("event model: the training configurations have no events to fit")
    Xv, yv, evv, _ = _design_rows(val or [])
    W = np.zeros((len(EVENTS), X.shape[1]))
    ridge, n_fit = [], []
    for e in range(len(EVENTS)):
        m = ev == e
        n_fit.append(int(m.sum()))
        if not m.any():
            ridge.append(0.0)
            continue
        mv = evv == e
        Xs, ys = (Xv[mv], yv[mv]) if mv.any() else (X[m], y[m])
        best: tuple[float, float, np.ndarray] | None = None
        for lam in RIDGE_GRID:
            w = _solve(X[m], y[m], lam)
            err = float(np.mean(np.abs(Xs @ w - ys)))
            if best is None or err < best[0]:
                best = (err, lam, w)
        assert best is not None
        W[e] = best[2]
        ridge.append(best[1])
    return EventModel(weights=W, ridge=ridge, n_fit=n_fit)


def event_errors_ms(predict: Any, samples: list[EventSample]) -> dict[str, Any]:
    """|predicted - reference| per event kind, ms: mean, 95th percentile, max and count.

    ``predict(sample) -> TapeEvents`` gives the events scored (the event model's, or the
    reduced model's own for comparison). Kinds: ``reach``, ``break``, ``stretch``, ``all``. An
    event present in only one of the two is counted in ``missing``.
    """
    errs: dict[str, list[float]] = {"reach": [], "break": [], "stretch": []}
    missing = 0
    for smp in samples:
        got = predict(smp)
        for e in range(len(EVENTS)):
            a, b = _event_time(got, e), _event_time(smp.reference, e)
            if a is None and b is None:
                continue
            if a is None or b is None:
                missing += 1
                continue
            kind = "reach" if e < MAX_TAPES else "break" if e < 2 * MAX_TAPES else "stretch"
            errs[kind].append(abs(a - b) * 1e3)
    errs["all"] = errs["reach"] + errs["break"] + errs["stretch"]
    out: dict[str, Any] = {"missing": missing}
    for k, v in errs.items():
        a = np.asarray(v)
        out[k] = (
            {"mean": float(a.mean()), "p95": float(np.percentile(a, 95)), "max": float(a.max()), "n": len(a)}
            if a.size
            else None
        )
    return out


def source_state(
    config: Config,
    t_max_s: float,
    events_from: str,
    event_model: EventModel | None = None,
    reference: TapeEvents | None = None,
) -> ReducedState:
    """The reduced run of ``config`` tabulated on [0, t_max_s], its events from ``events_from``.

    ``reduced``: as integrated (:func:`~chuteline.surrogate.features.reduced_state`);
    ``event-model``: aligned (:func:`~chuteline.surrogate.features.align_state`) to
    ``event_model``'s prediction; ``lumped``: aligned to ``reference``, a lumped run's events.
    One-line error when the model or the reference that the source needs is missing.
    """
    from chuteline.surrogate.features import align_state, reduced_state

    state = reduced_state(config, t_max_s)
    if events_from == "reduced":
        return state
    if events_from == "event-model":
        if event_model is None:
            raise ChutelineError("features.events_from = 'event-model' but model.json holds no event_model")
        return align_state(state, event_model.predict(config, state))
    if events_from == "lumped":
        if reference is None:
            raise ChutelineError("features.events_from = 'lumped' needs the lumped run's events (training data only)")
        return align_state(state, reference)
    raise ChutelineError(f"features.events_from: unknown source {events_from!r}")


def samples_from_records(
    records: list[Any], indices: list[int], t_max_s: float, tick: Callable[[], None] | None = None
) -> list[EventSample]:
    """:class:`EventSample` of the records with the given indices (one reduced run each, ms);
    ``tick`` is called after each (a progress bar)."""
    from chuteline.surrogate.features import reduced_state

    want = set(indices)
    out = []
    for r in records:
        if r.index in want:
            out.append(EventSample(r.index, r.config, reduced_state(r.config, t_max_s), r.events))
            if tick is not None:
                tick()
    return out


def fit_from_records(
    records: list[Any], split: dict[str, list[int]], t_max_s: float, tick: Callable[[], None] | None = None
) -> EventModel:
    """Fit on the training split, the ridge weights chosen on the validation split; the held-out
    (test split) errors of the model and of the reduced model's own events are stored in
    ``errors_ms`` (``test``, ``test_reduced``) and the training-split errors in ``train``.
    ``tick`` is called once per configuration read."""
    train = samples_from_records(records, split["train"], t_max_s, tick)
    val = samples_from_records(records, split["val"], t_max_s, tick)
    test = samples_from_records(records, split["test"], t_max_s, tick)
    model = fit_event_model(train, val)
    model.errors_ms = {
        "train": event_errors_ms(lambda smp: model.predict(smp.config, smp.state), train),
        "test": event_errors_ms(lambda smp: model.predict(smp.config, smp.state), test),
        "test_reduced": event_errors_ms(lambda smp: smp.state.events, test),
        "n_configs": {"train": len(train), "val": len(val), "test": len(test)},
    }
    return model
