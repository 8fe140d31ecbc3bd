"""The pack friction laws, and the fading law's floor (pack.friction_floor_fraction)."""

from __future__ import annotations

import pytest

from chuteline.config import load_config
from chuteline.errors import ConfigError
from chuteline.models.lumped import simulate_lumped
from chuteline.models.reduced import simulate_reduced
from chuteline.pack import friction_force_N, friction_law_code, friction_scalar_N

FADING = "pack.friction_law=proportional_stowed"
CONSTANT = ["pack.friction_law=constant"]


def _pack(*over):
    return load_config("paper-tapes6", list(over)).pack


def test_fading_law_with_a_floor_by_hand():
    # F = F0 (f + (1 - f) (L - l) / L), F0 = 400 N, L = 24 m, f = 0.25
    pack = _pack(FADING, "pack.friction_N=400", "pack.friction_floor_fraction=0.25")
    assert friction_force_N(pack, 0.0, 24.0) == pytest.approx(400.0, rel=1e-12)
    assert friction_force_N(pack, 12.0, 24.0) == pytest.approx(400.0 * (0.25 + 0.75 * 0.5), rel=1e-12)
    assert friction_force_N(pack, 24.0, 24.0) == pytest.approx(100.0, rel=1e-12)
    assert friction_force_N(pack, 30.0, 24.0) == pytest.approx(100.0, rel=1e-12)  # stowed length clipped at 0


def test_floor_zero_is_the_fading_law_bit_for_bit_and_floor_one_the_constant_law():
    fading = _pack(FADING, "pack.friction_N=400", "pack.friction_floor_fraction=0")
    assert friction_law_code(fading) == 1.0
    for l in (0.0, 3.3, 17.1, 24.0):
        assert friction_force_N(fading, l, 24.0) == 400.0 * (24.0 - l) / 24.0
    assert friction_law_code(_pack(FADING, "pack.friction_floor_fraction=1")) == 0.0
    assert friction_law_code(_pack(*CONSTANT)) == 0.0
    assert friction_scalar_N(400.0, 0.0, 20.0, 24.0) == 400.0


def test_floor_is_a_fraction_and_idle_with_the_constant_law():
    for bad in ("-0.1", "1.5"):
        with pytest.raises(ConfigError, match="pack.friction_floor_fraction"):
            load_config("paper-tapes6", [FADING, f"pack.friction_floor_fraction={bad}"])
    pack = _pack("pack.friction_law=constant", "pack.friction_N=400", "pack.friction_floor_fraction=0.3")
    assert friction_law_code(pack) == 0.0
    assert friction_force_N(pack, 20.0, 24.0) == 400.0


@pytest.mark.parametrize("simulate", [simulate_reduced, simulate_lumped], ids=["reduced", "lumped"])
def test_both_models_take_the_floor(simulate):
    over = ["solver.t_end_s=2.0", "pack.friction_N=300"]

    def t_extract(*more):
        return simulate(load_config("paper-notape", over + list(more)), record=False).summary.extraction_time_s

    constant = t_extract(*CONSTANT)
    floor_one = t_extract(FADING, "pack.friction_floor_fraction=1")
    half = t_extract(FADING, "pack.friction_floor_fraction=0.5")
    fading = t_extract(FADING, "pack.friction_floor_fraction=0")
    assert floor_one == constant  # the same law code: the same run
    assert fading < half < constant  # less friction late in the extraction, a shorter one
