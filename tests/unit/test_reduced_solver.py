"""The compiled Dormand-Prince solver on dynamics of its own, and the reduced model's stage machine tables."""

from __future__ import annotations

import math

import numpy as np
import pytest
from numba import njit

from chuteline.models import _dopri5 as D
from chuteline.models import _reduced_kernel as K
from chuteline.models.reduced import TRANSITIONS, _Deployment


@njit
def _oscillator(t, y, m, p, dy):
    """y'' = -omega^2 y with omega = p[0]."""
    dy[0] = y[1]
    dy[1] = -p[0] * p[0] * y[0]


@njit
def _oscillator_events(t, y, m, p, g):
    """Slot 0: y = m[0] (terminal); slot 1: y' = 0 (the minima, where y' rises through 0; recorded)."""
    g[0] = y[0] - m[0]
    g[1] = y[1]


@njit
def _solve_oscillator(y, m, p, ctl, spec, dense, hits):
    return D.solve(_oscillator, _oscillator_events, y, m, p, ctl, spec, dense, 0, hits)


def _run(level: float, t_end: float):
    y = np.array([1.0, 0.0])
    ctl = np.array([0.0, t_end, 1e-10, 1e-12, 0.05])
    spec = np.array([[-1.0, 1.0], [1.0, 0.0], [1.0, 1.0]])  # direction, terminal, active
    dense = np.empty((4000, D.dense_columns(2)))
    hits = np.empty((16, D.H_Y + 2))
    status, t, slot, n_dense, n_hits = _solve_oscillator(y, np.array([level]), np.array([2.0]), ctl, spec, dense, hits)
    return status, t, slot, y, dense[:n_dense], hits[:n_hits]


def test_solver_finds_a_terminal_event_of_other_dynamics():
    """cos(2 t) falls through 0.5 at t = pi / 6."""
    status, t, slot, y, _, hits = _run(0.5, 10.0)
    assert status == D.TERMINAL_EVENT and slot == 0
    assert t == pytest.approx(math.pi / 6, abs=1e-9)
    assert y[0] == pytest.approx(0.5, abs=1e-9)
    assert len(hits) == 0  # y' = 0 at t = 0 before it, where y' falls: not a rising crossing


def test_solver_records_non_terminal_events_and_its_dense_output_is_the_solution():
    """Below the reach of cos (level -2) the run goes to t_end; y' rises through 0 at the minimum
    t = pi / 2 (the next, 3 pi / 2, is past t_end) and the dense output follows cos(2 t)."""
    status, t, slot, y, dense, hits = _run(-2.0, 4.0)
    assert status == D.REACHED_END and slot == -1 and t == pytest.approx(4.0)
    assert hits[:, D.H_T] == pytest.approx([math.pi / 2], abs=1e-9)
    assert hits[:, D.H_SLOT].tolist() == [1.0]
    times = np.linspace(0.0, 4.0, 101)
    out = np.empty((len(times), 2))
    D.sample_dense(np.ascontiguousarray(dense), times, out)
    assert np.max(np.abs(out[:, 0] - np.cos(2 * times))) < 1e-7


def test_every_terminal_event_a_stage_watches_has_a_transition():
    terminal = {(st, ev) for st, _taut, ev, _d, term in K.EVENT_TABLE if term}
    terminal |= {(st, K.Event.PILOT) for st in K.Stage}
    assert terminal == set(TRANSITIONS)
    for handler, _targets in TRANSITIONS.values():
        assert callable(getattr(_Deployment, handler))


def test_event_spec_follows_the_table():
    """Substage B, taut, with a tape: slack, break, pilot terminal; tension maxima and v_rel = 0 recorded."""
    spec = K.event_spec(K.B, True, True, 3.0)
    active = {K.Event(i) for i in np.nonzero(spec[D.E_ACTIVE])[0]}
    assert active == {K.Event.SLACKEN, K.Event.BREAK, K.Event.PEAK, K.Event.STOP, K.Event.PILOT}
    assert {K.Event(i) for i in np.nonzero(spec[D.E_TERM])[0]} == {K.Event.SLACKEN, K.Event.BREAK, K.Event.PILOT}
    no_tape = K.event_spec(K.B, True, False, 3.0)
    assert no_tape[D.E_ACTIVE, K.Event.BREAK] == 0.0
    stick_at_zero = K.event_spec(K.STICK, True, False, 0.0)
    assert stick_at_zero[D.E_ACTIVE, K.Event.UNLOAD] == 0.0 and stick_at_zero[D.E_ACTIVE, K.Event.SLIDE] == 1.0


def test_compiled_sampling_of_a_run_equals_each_segments_own_sampler():
    """The one-call sampler of all segments gives the same states, bit for bit, as each segment's
    sampler, at times that fall on stage switches too (the later segment wins there)."""
    from chuteline.config import load_config
    from chuteline.models.reduced import integrate

    run = integrate(load_config("paper-tapes6"))
    switches = np.array([s.t1 for s in run.segments])
    times = np.unique(np.concatenate([np.linspace(0.0, run.t_final, 3001), switches]))
    fast, seg_fast = run.sample_with_segments(times)
    each, seg_each = run._sample_each(times)
    assert run.tables is not None and len(run.segments) > 10
    assert seg_fast.tolist() == seg_each
    np.testing.assert_array_equal(fast, each)
