"""The max() correction of eq. 18: never lowers T, acts above the tape inside the window."""

import numpy as np

from chuteline.surrogate.correction import TAU_S, analytic_lower_bound, apply_correction

S_TAPE = np.array([0.8, 0.5])
FB = np.array([1500.0, 1200.0])
TR = [0.10, 0.30]
TB = [0.12, 0.33]


def test_never_lowers_T():
    rng = np.random.default_rng(0)
    for _ in range(20):
        t = rng.uniform(0, 0.6, 4000)
        s = rng.uniform(0, 1, 4000)
        T_net = rng.uniform(0, 3000, 4000) * (rng.random(4000) < 0.7)
        T, rep = apply_correction(T_net, t, s, S_TAPE, FB, TR, TB)
        assert np.all(T >= T_net)
        assert np.array_equal(rep.acted, T > T_net + 1e-3)
        assert np.allclose(rep.raise_N, T - T_net)


def test_value_at_break_above_the_tape_is_the_break_strength():
    v = analytic_lower_bound(np.array([0.12]), np.array([0.95]), S_TAPE, FB, TR, TB)
    assert np.isclose(v[0], 1500.0, rtol=1e-6)


def test_linear_ramp_and_decay():
    t = np.array([0.10, 0.11, 0.12, 0.12 + TAU_S])
    v = analytic_lower_bound(t, np.full(4, 0.99), S_TAPE[:1], FB[:1], TR[:1], TB[:1])
    assert np.allclose(v, [0.0, 750.0, 1500.0, 1500.0 / np.e], rtol=1e-6)


def test_mask_is_active_only_above_the_tape():
    below = analytic_lower_bound(np.array([0.12]), np.array([0.8 - 0.05]), S_TAPE[:1], FB[:1], TR[:1], TB[:1])
    at = analytic_lower_bound(np.array([0.12]), np.array([0.8]), S_TAPE[:1], FB[:1], TR[:1], TB[:1])
    assert below[0] < 1500.0 * 1e-4
    assert np.isclose(at[0], 750.0)


def test_outside_every_window_it_does_nothing():
    t = np.array([0.05, 0.2, 0.6])
    T, rep = apply_correction(np.zeros(3), t, np.ones(3), S_TAPE, FB, TR, TB)
    assert rep.n_acted == 0
    assert rep.max_raise_N < 1e-3


def test_unbroken_tape_gives_no_term_and_per_line_form():
    v = analytic_lower_bound(np.array([0.12]), np.array([0.99]), S_TAPE[:1], FB[:1], [0.1], [None])
    assert v[0] == 0.0
    w = analytic_lower_bound(
        np.array([0.12]), np.array([0.99]), S_TAPE[:1], FB[:1], TR[:1], TB[:1], per_line_divisor=10
    )
    assert np.isclose(w[0], 150.0)
