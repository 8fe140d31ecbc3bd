"""Python API of a trained surrogate: :class:`Surrogate`.

>>> from chuteline import load_config
>>> from chuteline.surrogate import Surrogate
>>> sur = Surrogate.pretrained("cpu")                          # doctest: +SKIP
>>> out = sur.predict(load_config("paper-notape"), t=[0.5, 1.0], s=[0.3, 0.3])  # doctest: +SKIP
>>> out["tension_N"]                                           # doctest: +SKIP

A query is refused (one-line :class:`~chuteline.errors.ChutelineError` naming the field and the
trained range) when its configuration or points lie outside what the model was trained on:
time outside [0, T_max], tape count, a tape position or strength outside the design range, tapes
closer than the trained minimum spacing, or any non-tape parameter different from the base
configuration the model was trained for. ``allow_extrapolation=True`` turns the refusal into a
warning (:class:`ExtrapolationWarning`). s outside [0, 1] is always refused.

A model trained over a design space of one's own (``train --vary``, its ``training_range``
holds ``varied``) also checks every varied scalar against its range (refused, or a warning
with ``allow_extrapolation``); a parameter it did not vary that differs from its base is always
refused (the network has no input for it), as are the base's tapes when they were kept fixed.
"""

from __future__ import annotations

import json
import math
import re
import warnings
from importlib import resources
from pathlib import Path
from typing import Any

import numpy as np

from chuteline.config import Config
from chuteline.errors import ChutelineError
from chuteline.surrogate.correction import CorrectionReport, apply_correction
from chuteline.surrogate.design_space import Vary, scalars_from_lists
from chuteline.surrogate.design_space import flatten as _flatten
from chuteline.surrogate.events import EventModel, source_state
from chuteline.surrogate.features import (
    FeatureSpec,
    ReducedState,
    TapeEvents,
    reduced_events,
    state_features,
    tape_features,
)
from chuteline.tapes import tape_s_norm

#: Top-level config sections a query may change without leaving the trained range.
FREE_SECTIONS = ("name", "tapes", "solver", "lumped", "reduced")


class ExtrapolationWarning(UserWarning):
    """A query outside the trained range was allowed with ``allow_extrapolation=True``."""


def pretrained_dir(name: str) -> Path:
    """Directory of a model shipped in the package (``chuteline/pretrained/<name>``)."""
    base = resources.files("chuteline").joinpath("pretrained").joinpath(name)
    return Path(str(base))


def resolve_model_dir(model: str | Path) -> Path:
    """A model directory, or the name of a shipped model (e.g. ``cpu``)."""
    p = Path(model)
    if p.is_dir():
        return p
    if not re.fullmatch(r"[A-Za-z0-9][A-Za-z0-9_.-]{0,63}", str(model)) or ".." in str(model):
        raise ChutelineError(f"{str(model)[:80]!r}: no such model directory (and not a shipped model's name)")
    q = pretrained_dir(str(model))
    if (q / "model.json").is_file():
        return q
    raise ChutelineError(f"{model}: no such model directory (and no shipped model of that name)")


def _same(a: Any, b: Any) -> bool:
    if isinstance(a, (int, float)) and isinstance(b, (int, float)) and not isinstance(a, bool):
        return math.isclose(float(a), float(b), rel_tol=1e-9, abs_tol=1e-12)
    if isinstance(a, list) and isinstance(b, list):
        return len(a) == len(b) and all(_same(x, y) for x, y in zip(a, b, strict=True))
    return a == b


class Surrogate:
    """A trained surrogate: network, metadata, range checks, features and the correction."""

    def __init__(self, net: Any, meta: dict[str, Any], model_dir: Path | None = None) -> None:
        import torch

        self.net = net
        self.meta = meta
        self.model_dir = model_dir
        self.features = FeatureSpec(**meta["features"])
        self.t_max_s = float(meta["normalisation"]["t_max_s"])
        self.range = meta["training_range"]
        self.base = meta["base_config"]
        self._torch = torch
        #: use the exact fast path (:class:`~chuteline.surrogate.network.BoundNet`) in :meth:`raw`
        self.fast = True
        self._bound: tuple[bytes, Any] | None = None
        self._state: tuple[str, ReducedState] | None = None
        #: the lumped model's events from the reduced run (``features.events_from = 'event-model'``)
        self.event_model: EventModel | None = None
        if meta.get("event_model") is not None:
            self.event_model = EventModel.from_dict(meta["event_model"])
        if self.features.events_from == "event-model" and self.event_model is None:
            raise ChutelineError("model.json: features.events_from is 'event-model' but event_model is missing")

    # ------------------------------------------------------------------ construction

    @classmethod
    def load(cls, model_dir: str | Path) -> Surrogate:
        """Load a model directory (or a shipped model's name)."""
        from chuteline.surrogate.model_io import load

        d = resolve_model_dir(model_dir)
        net, meta = load(d)
        try:
            return cls(net, meta, d)
        except (KeyError, TypeError, ValueError, AttributeError) as err:
            raise ChutelineError(f"{d}/model.json: malformed ({type(err).__name__}: {str(err)[:100]})") from None

    @classmethod
    def pretrained(cls, name: str = "cpu") -> Surrogate:
        """The model shipped in the package under ``chuteline/pretrained/<name>``."""
        return cls.load(pretrained_dir(name))

    @property
    def uses_tapes(self) -> bool:
        return self.features.kind != "none"

    # ------------------------------------------------------------------ range

    def range_problems(self, config: Config, t_s: np.ndarray) -> list[str]:
        """Every way ``config`` and times ``t_s`` leave the trained range (empty: inside)."""
        probs: list[str] = []
        t = np.asarray(t_s, dtype=float)
        lo, hi = self.range["t_range_s"]
        if t.size and (t.min() < lo - 1e-12 or t.max() > hi + 1e-12):
            probs.append(f"t = {t.min():g} .. {t.max():g} s is outside the trained range [{lo:g}, {hi:g}] s")
        tapes = config.tapes
        c_lo, c_hi = self.range["tape_count"]
        if not c_lo <= tapes.count <= c_hi:
            probs.append(f"tapes.positions_m: {tapes.count} tapes; trained on {c_lo} to {c_hi}")
        if tapes.count and self.range.get("positions_m"):
            p_lo, p_hi = self.range["positions_m"]
            for i, p in enumerate(tapes.positions_m):
                if not p_lo - 1e-9 <= p <= p_hi + 1e-9:
                    probs.append(
                        f"tapes.positions_m[{i}] = {p:g} m is outside the trained range [{p_lo:g}, {p_hi:g}] m"
                    )
                    break
            sp = self.range.get("min_spacing_m")
            gaps = np.diff(tapes.positions_m)
            if sp is not None and gaps.size and gaps.min() < sp - 1e-9:
                probs.append(f"tapes.positions_m: spacing {gaps.min():g} m is below the trained minimum {sp:g} m")
        if tapes.count and self.range.get("strengths_N"):
            f_lo, f_hi = self.range["strengths_N"]
            for i, f in enumerate(tapes.break_strength_N):
                if not f_lo - 1e-9 <= f <= f_hi + 1e-9:
                    probs.append(
                        f"tapes.break_strength_N[{i}] = {f:g} N is outside the trained range [{f_lo:g}, {f_hi:g}] N"
                    )
                    break
        mine = _flatten(config.to_dict())
        for v in self.varied:
            x = mine.get(v.key)
            if not isinstance(x, (int, float)) or not v.lo - 1e-9 * abs(v.lo) <= x <= v.hi + 1e-9 * abs(v.hi):
                probs.append(f"{v.key} = {x!r} is outside the trained range [{v.lo:g}, {v.hi:g}]")
        other = self.base_problem(config)
        if other is not None:
            probs.append(other)
        return probs

    @property
    def varied(self) -> tuple[Vary, ...]:
        """The scalars the model was trained over (empty for a tape-only design space)."""
        return scalars_from_lists(self.range.get("varied"))

    def base_problem(self, config: Config) -> str | None:
        """The first parameter, neither varied nor free, in which ``config`` differs from the base."""
        free = set(FREE_SECTIONS) - ({"tapes"} if self.range.get("tapes_fixed") else set())
        varied = {v.key for v in self.varied}
        mine = _flatten({k: v for k, v in config.to_dict().items() if k not in free})
        base = _flatten({k: v for k, v in self.base.items() if k not in free})
        for key in sorted(set(mine) | set(base)):
            if key not in varied and not _same(mine.get(key), base.get(key)):
                what = ", ".join(["the tapes"] * (not self.range.get("tapes_fixed")) + sorted(varied)) or "nothing"
                return (
                    f"{key} = {mine.get(key)!r} differs from the trained base configuration "
                    f"({base.get(key)!r}); the surrogate varies {what} only"
                )
        return None

    def check(self, config: Config, t_s: np.ndarray, allow_extrapolation: bool = False) -> None:
        """Raise (or warn, with ``allow_extrapolation``) when the query leaves the trained range."""
        if "varied" in self.range:  # a design space of one's own: the network has no input for the rest
            other = self.base_problem(config)
            if other is not None:
                raise ChutelineError(other)
        probs = self.range_problems(config, t_s)  # a tape-only model: the base is a range problem
        if not probs:
            return
        if not allow_extrapolation:
            more = f" (and {len(probs) - 1} more)" if len(probs) > 1 else ""
            raise ChutelineError(
                f"{probs[0]}{more}; pass allow_extrapolation=True (--allow-extrapolation) to query anyway"
            )
        for p in probs:
            warnings.warn(f"extrapolating: {p}", ExtrapolationWarning, stacklevel=3)

    # ------------------------------------------------------------------ prediction

    def reduced(self, config: Config, reference: TapeEvents | None = None) -> ReducedState:
        """The reduced model's tabulated run of ``config`` (cached for the last configuration).

        With ``features.events_from = 'event-model'`` its time axis is aligned to the lumped
        events that :attr:`event_model` predicts (:func:`~chuteline.surrogate.events.source_state`),
        so that the state inputs, the event features and the max() correction all use them. A
        model trained on the lumped run's own events (``lumped``) needs them as ``reference``.
        """
        src = self.features.events_from
        if src == "lumped" and reference is None:
            raise ChutelineError(
                "features.events_from is 'lumped': this model needs the lumped run's events "
                "(events=...), so it answers for solved configurations only"
            )
        key = json.dumps(config.to_dict(), sort_keys=True) + (
            json.dumps(reference.to_dict()) if src == "lumped" and reference else ""
        )
        if self._state is None or self._state[0] != key:
            self._state = (key, source_state(config, self.t_max_s, src, self.event_model, reference))
        return self._state[1]

    def context(
        self, config: Config, events: TapeEvents | None = None, state: ReducedState | None = None
    ) -> tuple[np.ndarray, TapeEvents | None]:
        """Feature vector of ``config`` and the reduced-model events used (None if not needed).

        With per-point state inputs (``events+state``) the events come from the same reduced
        run as the state (``state``, else :meth:`reduced`), so that both agree.
        """
        if self.features.n_state:
            events = (state or self.reduced(config, events)).events
        elif self.features.needs_events and events is None:
            events = reduced_events(config)
        f, _ = tape_features(config, self.features, events)
        return f, events

    def inputs(self, config: Config, t_s: Any, s: Any, state: ReducedState | None = None) -> np.ndarray:
        """Network inputs of points (t [s], s [-]): (n, 2) = (t / T_max, s), plus the per-point
        reduced-state columns of ``events+state`` (:func:`~chuteline.surrogate.features.state_features`)."""
        tt = np.asarray(t_s, dtype=float).ravel()
        ss = np.asarray(s, dtype=float).ravel()
        X = np.stack([tt / self.t_max_s, ss], axis=1)
        if self.features.n_state:
            st = state or self.reduced(config)
            spec = self.net.spec
            X = np.concatenate([X, state_features(st, tt, ss, spec.T_scale_N, spec.v_scale_m_s)], axis=1)
        return X

    def bound(self, context: np.ndarray) -> Any:
        """The network with the configuration ``context`` folded in (cached for the last one).

        A :class:`~chuteline.surrogate.network.BoundNet`: the per-configuration work (the tape
        features' part of the first layer, the event-feature constants) done once, exact to
        float32 rounding against the plain forward.
        """
        from chuteline.surrogate.network import BoundNet

        c = np.ascontiguousarray(context, dtype=np.float32)
        key = c.tobytes()
        if self._bound is None or self._bound[0] != key:
            ctx = self._torch.from_numpy(c.copy()) if c.size else None
            self._bound = (key, BoundNet(self.net, ctx))
        return self._bound[1]

    def raw(self, X: np.ndarray, context: np.ndarray) -> np.ndarray:
        """Network outputs in physical units for inputs X (n, 2 + n_state) of :meth:`inputs`, (n, 3).

        ``context`` is one configuration's feature vector, or one row per point (n, n_context).
        With :attr:`fast` (the default) through :meth:`bound`, once per run of consecutive rows
        with the same context, else the plain ``net.physical(x, context)``; the two agree to
        float32 rounding.
        """
        torch = self._torch
        x = torch.from_numpy(np.ascontiguousarray(X, dtype=np.float32))
        with torch.inference_mode():
            if self.fast and context.ndim == 2 and len(context) == len(X) and len(X):
                C = np.ascontiguousarray(context, dtype=np.float32)
                starts = [0, *(np.nonzero(np.any(C[1:] != C[:-1], axis=1))[0] + 1).tolist(), len(C)]
                return np.concatenate(
                    [self.bound(C[i]).physical(x[i:j]).numpy() for i, j in zip(starts[:-1], starts[1:], strict=True)]
                )
            if self.fast and context.ndim <= 1:
                return self.bound(context).physical(x).numpy()
            c = torch.as_tensor(context, dtype=torch.float32) if context.size else None
            return self.net.physical(x, c).numpy()

    def predict(
        self,
        config: Config,
        t: Any,
        s: Any,
        *,
        correction: bool = False,
        allow_extrapolation: bool = False,
        events: TapeEvents | None = None,
    ) -> dict[str, Any]:
        """alpha, tension_N (bundle, N) and v_y_m_s (m/s) at points (t [s], s [-]).

        ``t`` and ``s`` broadcast against each other (scalars or arrays). ``correction``
        applies the max() correction of eq. 18 (off by default: on the lumped model's fields it
        adds tension pulses along the whole line above a tape that the solver does not show,
        docs/SURROGATE.md section 6). Returns a dict
        with arrays of the broadcast shape, and ``correction`` (a
        :class:`~chuteline.surrogate.correction.CorrectionReport` or None).
        """
        tt, ss = np.broadcast_arrays(np.asarray(t, dtype=float), np.asarray(s, dtype=float))
        if not np.all(np.isfinite(ss)):
            raise ChutelineError("s: every position must be a finite number in [0, 1] (0 payload, 1 pilot chute)")
        if ss.size and (ss.min() < 0.0 or ss.max() > 1.0):
            raise ChutelineError(f"s = {ss.min():g} .. {ss.max():g} is outside [0, 1] (0 payload, 1 pilot chute)")
        if not np.all(np.isfinite(tt)):
            raise ChutelineError("t: times must be finite numbers, s")
        self.check(config, tt, allow_extrapolation)
        state = self.reduced(config, events) if self.features.n_state else None  # one cache lookup for both
        ctx, events = self.context(config, events, state)
        X = self.inputs(config, tt, ss, state)
        out = self.raw(X, ctx).astype(np.float64)
        T = out[:, 1]
        report: CorrectionReport | None = None
        if correction and config.tapes.count:
            T, report = self._correct(config, tt.ravel(), ss.ravel(), T, events)  # context's events
        shape = tt.shape
        return {
            "alpha": out[:, 0].reshape(shape),
            "tension_N": T.reshape(shape),
            "v_y_m_s": out[:, 2].reshape(shape),
            "correction": report,
        }

    def correct(
        self, config: Config, t_s: np.ndarray, s: np.ndarray, T_N: np.ndarray, events: TapeEvents | None = None
    ) -> tuple[np.ndarray, CorrectionReport]:
        """The max() correction of eq. 18 applied to surrogate tensions ``T_N`` at (t [s], s [-]).

        ``T_N`` is what :meth:`predict` returns uncorrected, for the same points; the tape event
        times are those :meth:`context` uses (``events``, else the reduced model's run), so that
        ``correct(predict(...))`` equals ``predict(..., correction=True)``. Returns the corrected
        tensions (never lower) and the :class:`~chuteline.surrogate.correction.CorrectionReport`.
        """
        if self.features.n_state:
            events = self.reduced(config, events).events
        return self._correct(config, t_s, s, T_N, events)

    def _correct(
        self, config: Config, t_s: np.ndarray, s: np.ndarray, T_N: np.ndarray, events: TapeEvents | None
    ) -> tuple[np.ndarray, CorrectionReport]:
        """:meth:`correct` with the events already resolved (None: the reduced model's run)."""
        if events is None:
            events = reduced_events(config)
        order = np.argsort(config.tapes.positions_m)
        s_t = np.atleast_1d(tape_s_norm(np.asarray(config.tapes.positions_m)[order], config.lines.length_m))
        fb = np.asarray(config.tapes.break_strength_N, dtype=float)[order]
        return apply_correction(
            np.asarray(T_N, dtype=float).ravel(),
            np.asarray(t_s, dtype=float).ravel(),
            np.asarray(s, dtype=float).ravel(),
            s_t,
            fb,
            list(events.t_reach_s),
            list(events.t_break_s),
        )

    def predict_grid(self, config: Config, t: np.ndarray, s: np.ndarray, **kw: Any) -> dict[str, Any]:
        """:meth:`predict` on the grid t x s; arrays of shape (len(t), len(s))."""
        tt, ss = np.meshgrid(np.asarray(t, float), np.asarray(s, float), indexing="ij")
        return self.predict(config, tt, ss, **kw)

    def field(
        self,
        config: Config,
        t_s: Any = None,
        s: Any = None,
        *,
        correction: bool = False,
        allow_extrapolation: bool = False,
    ) -> Any:
        """The surrogate's field on a grid, as the lumped model's ``fields`` Dataset is laid out.

        An ``xarray.Dataset`` with dims (time, s_norm) and variables ``tension_N`` (bundle, N),
        ``alpha`` (1) and ``v_y_m_s`` (m/s, y up), units in the attributes. ``t_s`` defaults to
        0 ... T_max every 1 ms (the training fields' output step) and ``s`` to the training
        line's nodes (0 payload, 1 pilot chute), so the result can be set beside a solver's
        ``fields.nc``. The same range checks as :meth:`predict`.
        """
        import xarray as xr

        from chuteline.naming import ARC_LONG_NAME

        t = np.arange(0.0, self.t_max_s + 5e-7, 1e-3) if t_s is None else np.asarray(t_s, dtype=float).ravel()
        if s is None:
            n = self.meta.get("data", {}).get("n_nodes") or self.base.get("lumped", {}).get("n_nodes") or 101
            s = np.linspace(0.0, 1.0, int(n))
        s = np.asarray(s, dtype=float).ravel()
        p = self.predict_grid(config, t, s, correction=correction, allow_extrapolation=allow_extrapolation)
        what = "surrogate" + (" with the max() correction of eq. 18" if correction and config.tapes.count else "")
        dv = {
            "tension_N": (("time", "s_norm"), p["tension_N"], {"units": "N", "long_name": f"bundle tension ({what})"}),
            "alpha": (("time", "s_norm"), p["alpha"], {"units": "1", "long_name": "deployment: 0 stowed, 1 deployed"}),
            "v_y_m_s": (("time", "s_norm"), p["v_y_m_s"], {"units": "m/s", "long_name": "velocity, y (up)"}),
        }
        coords = {
            "time": ("time", t, {"units": "s", "long_name": "time"}),
            "s_norm": ("s_norm", s, {"units": "1", "long_name": ARC_LONG_NAME}),
        }
        attrs = {
            "model": "surrogate",
            "title": "chuteline neural surrogate field",
            "arch": str(self.meta["arch"]["name"]),
            "features": str(self.features.kind),
            "model_dir": str(self.model_dir) if self.model_dir is not None else "",
            "config_name": config.name,
            "correction": int(bool(correction and config.tapes.count)),
        }
        return xr.Dataset(dv, coords=coords, attrs=attrs)
