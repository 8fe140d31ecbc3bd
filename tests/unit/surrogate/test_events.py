"""The event model (lumped event times from the reduced run) and the aligned reduced state."""

from __future__ import annotations

import json

import numpy as np
import pytest

from chuteline import load_config
from chuteline.errors import ChutelineError
from chuteline.line_bundle import BundleProperties
from chuteline.surrogate.dataset import with_tapes
from chuteline.surrogate.events import (
    EVENTS,
    REGIME_RATIO,
    EventModel,
    EventSample,
    event_design,
    event_errors_ms,
    fit_event_model,
    source_state,
)
from chuteline.surrogate.features import ReducedState, TapeEvents, align_state, time_warp_knots

BASE = load_config("paper-notape")
DT = 2.5e-4
N_ROWS = 6001  # 1.5 s


def _state(events: TapeEvents, v_pc: float = -30.0, v_pl: float = -5.0) -> ReducedState:
    """A reduced run with constant body velocities and a bag mouth moving at 1 / s (for the
    alignment tests), carrying ``events``."""
    t = np.arange(N_ROWS) * DT
    table = np.stack([np.full_like(t, v_pc), np.full_like(t, v_pl), np.clip(1.0 - t, 0.0, 1.0), 0 * t, 0 * t], 1)
    return ReducedState(dt_s=DT, table=table, events=events, summary=None)


def _sample(rng: np.random.Generator, i: int, truth) -> EventSample:
    """A configuration of 1-6 tapes with made-up reduced events and reference = truth(reduced)."""
    n = 1 + i % 6
    pos = 2.0 + 3.0 * np.arange(n) + rng.uniform(0.0, 1.0, n)  # 2 m or more apart, within 2-19 m
    fb = rng.uniform(1000.0, 2000.0, n).round(-1)
    cfg = with_tapes(BASE, [round(float(p), 3) for p in pos], [float(f) for f in fb], f"s{i}")
    t = 0.05 + 0.04 * np.arange(n) + rng.uniform(0, 0.01, n)
    reach = tuple(float(x) for x in t)
    brk = tuple(float(x + rng.uniform(0.006, 0.02)) for x in t)
    red = TapeEvents(reach, brk, float(brk[-1] + 0.3))
    state = _state(red, v_pl=-float(rng.uniform(3.0, 8.0)))
    return EventSample(i, cfg, state, truth(cfg, red))


def _linear_truth(cfg, red: TapeEvents) -> TapeEvents:
    """Reference = reduced + (1 + 2 pos / L) ms for reaches, - (0.5 + F_break / 2000 N) ms for
    breaks, + 7 ms at stretch: linear in the event model's inputs, so a fit must recover it."""
    L = cfg.lines.length_m
    order = np.argsort(cfg.tapes.positions_m)
    pos = np.asarray(cfg.tapes.positions_m)[order]
    fb = np.asarray(cfg.tapes.break_strength_N)[order]
    reach = tuple(r + 1e-3 * (1.0 + 2.0 * p / L) for r, p in zip(red.t_reach_s, pos, strict=True))
    brk = tuple(b - 1e-3 * (0.5 + f / 2000.0) for b, f in zip(red.t_break_s, fb, strict=True))
    return TapeEvents(reach, brk, red.extraction_time_s + 7e-3)


def test_fit_recovers_a_known_linear_correction_on_held_out_samples():
    rng = np.random.default_rng(1)
    train = [_sample(rng, i, _linear_truth) for i in range(120)]
    val = [_sample(rng, i, _linear_truth) for i in range(120, 150)]
    test = [_sample(rng, i, _linear_truth) for i in range(150, 200)]
    model = fit_event_model(train, val)
    err = event_errors_ms(lambda smp: model.predict(smp.config, smp.state), test)
    assert err["missing"] == 0
    for kind in ("reach", "break", "stretch"):  # offsets of 1-8 ms; what is left is the ridge's bias
        assert err[kind]["mean"] < 0.01 and err[kind]["max"] < 0.05, (kind, err[kind])
    base = event_errors_ms(lambda smp: smp.state.events, test)  # the uncorrected reduced events
    assert base["stretch"]["mean"] == pytest.approx(7.0, abs=1e-9)
    assert base["reach"]["mean"] > 1.0


def test_held_out_error_statistics_are_computed_from_the_differences():
    ref = TapeEvents((0.1, 0.3), (0.2, None), 0.9)
    got = TapeEvents((0.101, 0.298), (0.2005, 0.35), 0.904)  # +1 ms, -2 ms; +0.5 ms; an extra break; +4 ms
    smp = EventSample(0, BASE, _state(ref), ref)
    err = event_errors_ms(lambda _: got, [smp])
    assert err["reach"]["mean"] == pytest.approx(1.5, abs=1e-9)
    assert err["reach"]["max"] == pytest.approx(2.0, abs=1e-9)
    assert err["break"]["n"] == 1 and err["break"]["mean"] == pytest.approx(0.5, abs=1e-9)
    assert err["stretch"]["mean"] == pytest.approx(4.0, abs=1e-9)
    assert err["missing"] == 1
    assert err["all"]["n"] == 4 and err["all"]["max"] == pytest.approx(4.0, abs=1e-9)


def test_save_load_round_trip_predicts_the_same():
    rng = np.random.default_rng(2)
    train = [_sample(rng, i, _linear_truth) for i in range(60)]
    model = fit_event_model(train)
    back = EventModel.from_dict(json.loads(json.dumps(model.to_dict(), allow_nan=False)))
    smp = _sample(rng, 999, _linear_truth)
    assert back.predict(smp.config, smp.state) == model.predict(smp.config, smp.state)
    np.testing.assert_array_equal(back.weights, model.weights)


@pytest.mark.parametrize(
    "bad, match",
    [
        ({"format": "other"}, "event_model: not a"),
        ({"format": "chuteline-event-model/1"}, "event_model.weights"),
        ({"format": "chuteline-event-model/1", "weights": [[1.0, 2.0]]}, r"event_model.weights: shape"),
    ],
)
def test_malformed_event_model_is_refused_in_one_line(bad, match):
    with pytest.raises(ChutelineError, match=match) as e:
        EventModel.from_dict(bad)
    assert "\n" not in str(e.value)


def test_predicted_sequence_stays_ordered_and_keeps_missing_events():
    w = np.zeros((len(EVENTS), 1 + 7 * 6 + 3 + 6))
    w[:, 0] = -50.0  # every event 50 ms earlier: would reverse the order without the guard
    w[EVENTS.index("reach0"), 0] = 0.0
    model = EventModel(weights=w, ridge=[0.0] * len(EVENTS))
    red = TapeEvents((0.10, 0.12), (0.11, None), None)
    cfg = with_tapes(BASE, [3.0, 8.0], [1500.0, 1500.0], "x")
    got = model.predict(cfg, _state(red))
    seq = [got.t_reach_s[0], got.t_break_s[0], got.t_reach_s[1]]
    assert got.t_break_s[1] is None and got.extraction_time_s is None
    assert all(b > a for a, b in zip(seq, seq[1:], strict=False))
    assert got.t_reach_s[0] == pytest.approx(0.10)


def test_design_has_the_break_regime_of_the_load_ratio():
    """A strong tape reached slowly breaks one round trip later (h1 = 1), a weak one at once."""
    red = TapeEvents((0.1,), (0.12,), 0.9)
    weak = with_tapes(BASE, [5.0], [1000.0], "w")
    strong = with_tapes(BASE, [5.0], [2000.0], "s")
    _, r_weak = event_design(weak, _state(red, v_pc=-45.0, v_pl=-5.0))
    _, r_strong = event_design(strong, _state(red, v_pc=-20.0, v_pl=-5.0))
    assert r_weak[0, 0] < 0.01 and r_strong[0, 0] > 0.99
    b = BundleProperties.from_lines(BASE.lines)
    assert r_strong[0, -1] == pytest.approx(2 * 5.0 / b.wave_speed_m_s * 1e3, rel=1e-9)  # round trip, ms
    ratio = (2000.0 - BASE.pack.friction_N) / (b.impedance_N_s_m * 15.0)
    assert ratio > REGIME_RATIO[1] + 0.2  # the strong case's load ratio, as the design reads it
    assert np.all(r_weak[1:] == 0.0)


def test_align_state_moves_the_reduced_events_to_the_given_times():
    red = TapeEvents((0.2,), (0.3,), 0.8)
    target = TapeEvents((0.21,), (0.305,), 0.815)
    st = _state(red)
    al = align_state(st, target)
    assert al.events == target
    t = np.arange(N_ROWS) * DT
    # the mouth position (1 - t in the reduced run) is read at the warped time
    for a, b in ((0.2, 0.21), (0.3, 0.305), (0.8, 0.815)):
        np.testing.assert_allclose(np.interp(b, t, al.table[:, 2]), 1.0 - a, atol=1e-9)
    np.testing.assert_allclose(np.interp(1.0, t, al.table[:, 2]), 1.0 - (1.0 - 0.015), atol=1e-9)  # slope 1 after
    kt, ks = time_warp_knots(red, target)
    assert list(kt) == [0.0, 0.21, 0.305, 0.815] and list(ks) == [0.0, 0.2, 0.3, 0.8]


def test_models_default_to_the_reduced_models_events(tiny_model):
    pytest.importorskip("torch")
    from chuteline.surrogate.query import Surrogate

    sur = Surrogate.load(tiny_model.dir)
    assert sur.features.events_from == "reduced" and sur.event_model is None
    assert "event_model" not in sur.meta


def test_source_state_needs_the_model_or_the_reference():
    cfg = with_tapes(BASE, [6.0], [1500.0], "x")
    with pytest.raises(ChutelineError, match="holds no event_model"):
        source_state(cfg, 1.5, "event-model", None)
    with pytest.raises(ChutelineError, match="lumped run's events"):
        source_state(cfg, 1.5, "lumped", None, None)


def test_trained_model_carries_its_event_model_and_uses_it(tmp_path):
    """Trained with events_from = event-model, a model fits an event model, stores it in
    model.json, and a query's state and events are the reduced run aligned to its prediction;
    without it the model is refused."""
    pytest.importorskip("torch")
    from synthetic_fields import TINY_DATA, synthetic_reduced, synthetic_simulate

    from chuteline.surrogate.dataset import DataSpec
    from chuteline.surrogate.features import reduced_state
    from chuteline.surrogate.model_io import load
    from chuteline.surrogate.query import Surrogate
    from chuteline.surrogate.training import TrainSpec, train

    out = tmp_path / "m"
    train(
        "cpu",
        out,
        data=DataSpec(**TINY_DATA),
        events_from="event-model",
        arch_overrides={"width": 16, "n_blocks": 1, "n_frequencies": 8},
        train_spec=TrainSpec(steps=20, batch_size=128, eval_every=20, checkpoint_every=20, threads=1,
                             val_points_per_config=200),
        simulate=synthetic_simulate,
        simulate_reduced=synthetic_reduced,
        progress=False,
    )  # fmt: skip
    sur = Surrogate.load(out)
    assert sur.features.events_from == "event-model" and sur.event_model is not None
    assert sur.meta["event_model"]["errors_ms"]["test"]["all"]["n"] > 0
    cfg = with_tapes(_base_of(sur), [6.0, 12.0], [1400.0, 1600.0], "q")
    want = sur.event_model.predict(cfg, reduced_state(cfg, sur.t_max_s))
    assert sur.reduced(cfg).events == want
    assert want != reduced_state(cfg, sur.t_max_s).events
    net, meta = load(out)
    meta = dict(meta)
    meta.pop("event_model")
    with pytest.raises(ChutelineError, match="event_model is missing"):
        Surrogate(net, meta)


def _base_of(sur):
    from chuteline.config import config_from_dict

    return config_from_dict({**sur.base, "name": "base"})
