"""Tape conventions: positions from the pilot-chute end, s = 1 - position / L."""

from __future__ import annotations

import re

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


# ---------------------------------------------------------------- tie laws (tapes.law)


def _tapes(**kw):
    from chuteline.tapes import Tapes

    return Tapes(**{"positions_m": [2.0, 5.0, 8.0], "break_strength_N": 1000.0, **kw})


def test_law_defaults_to_break_and_one_spelling():
    from chuteline.tapes import LAW_BREAK

    a, b = _tapes(), _tapes(law="break")
    assert a == b and a.law == () and not a.has_slip
    assert all(t.law == "break" and t.law_code == LAW_BREAK and t.slip_length_m == 0.0 for t in a.items)


def test_slip_tie_items_and_kernel_arrays():
    import numpy as np

    from chuteline.tapes import LAW_BREAK, LAW_SLIP, tape_law_arrays

    t = _tapes(law=["break", "slip", "break"], slip_length_m=[0.0, 0.4, 0.0], break_strength_N=[900.0, 300.0, 1200.0])
    assert t.has_slip
    items = t.items
    assert [i.law for i in items] == ["break", "slip", "break"]
    assert items[1].strength_N == 300.0 and items[1].slip_length_m == 0.4 and items[1].position_m == 5.0
    codes, slip = tape_law_arrays(t)
    assert codes.dtype == np.int64 and list(codes) == [LAW_BREAK, LAW_SLIP, LAW_BREAK]
    assert list(slip) == [0.0, 0.4, 0.0]


@pytest.mark.parametrize(
    ("kw", "needle"),
    [
        ({"law": ["slip", "break"]}, "law has 2 values for 3"),
        ({"law": "slip"}, "give its slip_length_m"),
        ({"law": "knot", "slip_length_m": 0.1}, "law"),
        ({"law": "slip", "slip_length_m": -0.1}, "slip lengths must be >= 0"),
        ({"law": "slip", "slip_length_m": 3.5}, "slip_length_m[0] must be <= 3"),
        ({"slip_length_m": 0.2}, "no tie has law 'slip'"),
        ({"law": "slip", "slip_length_m": 0.1, "stretch_at_break_m": 0.01}, "stretch_at_break_m[0] must be 0"),
    ],
)
def test_bad_slip_ties_are_refused(kw, needle):
    from pydantic import ValidationError

    with pytest.raises(ValidationError, match=re.escape(needle) if "[" in needle else needle):
        _tapes(**kw)


def test_slip_past_the_line_end_is_a_config_error():
    from chuteline.config import load_config
    from chuteline.errors import ConfigError

    base = load_config("paper-tapes6")
    last = base.tapes.positions_m[-1]
    room = base.lines.length_m - last
    n = base.tapes.count
    law = "[" + ",".join(["break"] * (n - 1) + ["slip"]) + "]"
    ok = load_config("paper-tapes6", [f"tapes.law={law}", f"tapes.slip_length_m={room}"])
    assert ok.tapes.items[-1].slip_length_m == room
    with pytest.raises(ConfigError, match=r"tapes.slip_length_m\[5\]"):
        load_config("paper-tapes6", [f"tapes.law={law}", f"tapes.slip_length_m={room + 0.1}"])


def test_a_model_without_the_slip_law_refuses_it_in_one_line():
    from chuteline.config import load_config
    from chuteline.errors import ConfigError
    from chuteline.models import Capabilities, get_model, register_model, simulate, unregister_model
    from chuteline.results import SimulationResult

    class BreakOnly:
        name = "break-only-toy"
        capabilities = Capabilities()

        def simulate(self, config, *, record=True) -> SimulationResult:  # pragma: no cover - refused first
            raise AssertionError("not reached")

    register_model(BreakOnly())
    try:
        cfg = load_config("paper-tapes6", ["tapes.law=slip", "tapes.slip_length_m=0.1"])
        with pytest.raises(ConfigError, match=r"tapes.law\[0\] = 'slip': the break-only-toy model") as e:
            simulate(cfg, "break-only-toy")
        assert "\n" not in str(e.value)
        assert get_model("break-only-toy").capabilities.tape_laws == ("break",)
    finally:
        unregister_model("break-only-toy")
