"""Stowed geometry of the line in the pack (chuteline.stowage)."""

from __future__ import annotations

import numpy as np
import pytest

from chuteline.stowage import fold_layout, max_chord_ratio, stowed_positions

# paper Table 2: 24 m line, folded part s in [0.20, 0.81], 0.2 m fold height; 0.01 m spacing
L, S0, S1, H, W = 24.0, 0.20, 0.81, 0.2, 0.01


def _layout(n):
    s = np.linspace(0.0, 1.0, n)
    a, b = stowed_positions(s, L, S0, S1, H, W)
    return s, a, b


@pytest.mark.parametrize("n", [10, 61, 100, 122, 244, 488, 1000])
def test_no_segment_starts_stretched(n):
    s, a, b = _layout(n)
    assert max_chord_ratio(a, b, np.full(n - 1, L / (n - 1))) <= 1.0 + 1e-9


@pytest.mark.parametrize("n", [61, 122, 488])
def test_everything_inside_the_pack_and_both_ends_at_the_mouth(n):
    s, a, b = _layout(n)
    lay = fold_layout(L, S0, S1, H, W)
    assert np.all(a <= 1e-12) and np.all(a >= -lay.bight_height_m - 1e-12)
    assert np.all(b >= -W - 1e-12) and np.all(b <= lay.width_m + 1e-12)
    assert a[0] == pytest.approx(0.0, abs=1e-12) and a[-1] == pytest.approx(0.0, abs=1e-12)
    assert np.hypot(a[-1] - a[0], b[-1] - b[0]) <= W + 1e-12


def test_fold_layout_even_bights_near_the_fold_height():
    lay = fold_layout(L, S0, S1, H, W)
    assert lay.n_bights % 2 == 0
    assert lay.bight_height_m == pytest.approx(H, rel=0.01)
    # arc length of the fold: n_b (H + w) + w = (s1 - s0) L
    assert lay.n_bights * (lay.bight_height_m + W) + W == pytest.approx((S1 - S0) * L, rel=1e-12)


def test_the_folded_part_is_a_z_fold_with_true_arc_length():
    # a fine sampling of the folded part: it runs up and down between the pack bottom and
    # the mouth plane, and its polyline length equals the line length it holds
    lay = fold_layout(L, S0, S1, H, W)
    s = np.linspace(S0, S1, 200001)
    a, b = stowed_positions(s, L, S0, S1, H, W)
    length = np.sum(np.hypot(np.diff(a), np.diff(b)))
    assert length == pytest.approx((S1 - S0) * L, rel=1e-3)  # corners are cut by the sampling
    turns = np.sum(np.diff(np.sign(np.diff(a))) != 0)
    assert turns >= lay.n_bights - 1
    assert a.max() == pytest.approx(0.0, abs=1e-9) and a.min() == pytest.approx(-lay.bight_height_m, abs=1e-9)


def test_straight_runs_are_bunched_columns():
    s, a, b = _layout(1000)
    low = s < S0
    assert np.allclose(b[low], 0.0)  # one column, straight
    assert np.all(np.diff(a[low]) <= 0)  # from the mouth plane down to the bottom
    # bunched: 4.8 m of line in a column one pack height tall
    assert np.ptp(a[low]) <= H + 1e-9


def test_pure_function():
    s = np.linspace(0, 1, 77)
    a1, b1 = stowed_positions(s, L, S0, S1, H, W)
    a2, b2 = stowed_positions(s.copy(), L, S0, S1, H, W)
    assert np.array_equal(a1, a2) and np.array_equal(b1, b2)
