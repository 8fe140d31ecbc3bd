"""Tape conventions: positions from the pilot-chute end, s = 1 - position / L."""

from __future__ import annotations

import pytest
from pydantic import ValidationError

from chuteline.tapes import Tapes, evenly_spaced_positions_m, tape_breaks, tape_s_norm


def test_tape_s_convention():
    assert tape_s_norm(0.0, 24.0) == 1.0  # reached first: at the pilot-chute end
    assert tape_s_norm(24.0, 24.0) == 0.0
    assert tape_s_norm(6.0, 24.0) == pytest.approx(0.75)


def test_evenly_spaced_is_g1_like():
    pos = evenly_spaced_positions_m(6, 24.0)
    assert pos == pytest.approx([24 * k / 7 for k in range(1, 7)])
    # the paper's G1 is these positions rounded to 0.1 m
    assert [round(p, 1) for p in pos] == [3.4, 6.9, 10.3, 13.7, 17.1, 20.6]


def test_broadcast_and_checks():
    t = Tapes(positions_m=(1.0, 2.0), break_strength_N=5.0)
    assert t.break_strength_N == (5.0, 5.0)
    with pytest.raises(ValidationError):
        Tapes(positions_m=(2.0, 1.0), break_strength_N=5.0)
    with pytest.raises(ValidationError):
        Tapes(positions_m=(1.0,), break_strength_N=-1.0)


def test_break_rule():
    assert tape_breaks(1500.0, 1500.0)
    assert not tape_breaks(1499.999, 1500.0)


def test_all_zero_stretch_is_the_same_tapes_as_none():
    from chuteline.tapes import Tapes

    rigid = Tapes(positions_m=(2.0, 5.0), break_strength_N=1000.0)
    assert Tapes(positions_m=(2.0, 5.0), break_strength_N=1000.0, stretch_at_break_m=0.0) == rigid
    assert Tapes(positions_m=(2.0, 5.0), break_strength_N=1000.0, stretch_at_break_m=[0.0, 0.0]) == rigid
    elastic = Tapes(positions_m=(2.0, 5.0), break_strength_N=1000.0, stretch_at_break_m=[0.0, 0.01])
    assert elastic.stretch_at_break_m == (0.0, 0.01) and elastic != rigid
