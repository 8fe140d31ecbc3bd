"""The design space of ``train --vary``: parsing, drawing, context inputs and the query's range check."""

from __future__ import annotations

import dataclasses
import warnings
from pathlib import Path

import numpy as np
import pytest

from chuteline.config import load_config
from chuteline.errors import ChutelineError
from chuteline.surrogate.dataset import DataSpec, sample_configs
from chuteline.surrogate.design_space import flatten, parse_design_space, parse_range, scalar_features
from chuteline.surrogate.features import FeatureSpec, tape_features
from chuteline.surrogate.training import design_data

MY_SYSTEM = str(Path(__file__).resolve().parents[3] / "examples" / "my_system.yaml")


@pytest.fixture(scope="module")
def base():
    return load_config(MY_SYSTEM)


@pytest.mark.parametrize(
    ("item", "words"),
    [
        ("payload.mass_kg", "KEY=LO:HI"),
        ("=80:120", "KEY=LO:HI"),
        ("payload.mass_kg=80", "LO:HI"),
        ("payload.mass_kg=a:b", "LO:HI"),
        ("payload.mass_kg=80:nan", "finite"),
        ("payload.mass_kg=120:80", "below"),
        ("payload.mass_kg=80:80", "below"),
    ],
)
def test_malformed_ranges_are_one_line_errors(item, words):
    with pytest.raises(ChutelineError) as e:
        parse_range(item)
    msg = str(e.value)
    assert words in msg and "\n" not in msg and msg.startswith("--vary")


@pytest.mark.parametrize(
    ("item", "words"),
    [
        ("payload.mas_kg=80:120", ["payload.mas_kg", "no such parameter", "mass_kg"]),
        ("nosuch.x=1:2", ["nosuch.x", "no such parameter"]),
        ("payload=1:2", ["payload", "a section"]),
        ("pack.friction_law=1:2", ["pack.friction_law", "not a numeric scalar"]),
        ("solver.t_end_s=1:2", ["solver.t_end_s", "numerical setting"]),
        ("payload.mass_kg=-10:100", ["payload.mass_kg = -10", "not valid"]),
        ("tapes.positions_m=1:8", ["tapes.break_strength_N"]),
        ("tapes.colour=1:2", ["tapes.colour"]),
    ],
)
def test_bad_keys_are_one_line_errors_naming_the_key(base, item, words):
    with pytest.raises(ChutelineError) as e:
        parse_design_space(base, [item])
    msg = str(e.value)
    assert "\n" not in msg
    for w in words:
        assert w in msg


def test_a_key_given_twice_and_bad_tape_ranges(base):
    with pytest.raises(ChutelineError, match="given twice"):
        parse_design_space(base, ["payload.mass_kg=80:120", "payload.mass_kg=90:100"])
    with pytest.raises(ChutelineError, match=r"inside the line \(0, 9\)"):
        parse_design_space(base, ["tapes.positions_m=1:12", "tapes.break_strength_N=300:500"])
    with pytest.raises(ChutelineError, match="whole numbers in 0 .. 6"):
        parse_design_space(base, ["tapes.positions_m=1:8", "tapes.break_strength_N=300:500", "tapes.count=0:7"])


def test_parsed_space_and_the_data_it_makes(base):
    space = parse_design_space(base, ["payload.mass_kg=80:120", "pack.friction_N=50:110"])
    assert not space.varies_tapes and [v.key for v in space.scalars] == ["payload.mass_kg", "pack.friction_N"]
    data = design_data(DataSpec(n_configs=12, n_nodes=30), MY_SYSTEM, ["payload.mass_kg=80:120"], "cpu")
    assert data.fixed_tapes and data.scalars == (("payload.mass_kg", 80.0, 120.0),)
    configs, split = sample_configs(data)
    masses = [c.payload.mass_kg for c in configs]
    assert all(80.0 <= m <= 120.0 for m in masses) and len(set(masses)) == len(masses)
    for c in configs:  # the base's tapes everywhere; nothing else but the mass moves
        assert c.tapes.positions_m == base.tapes.positions_m
        assert c.flight.v0_m_s == base.flight.v0_m_s
    assert sorted(split["train"] + split["val"] + split["test"]) == list(range(12))
    # the stored spec reads back the same (model.json)
    assert DataSpec.from_dict(data.to_dict()) == data
    with pytest.raises(ChutelineError, match="paper-a"):
        design_data(DataSpec(), MY_SYSTEM, ["payload.mass_kg=80:120"], "paper-a")
    with pytest.raises(ChutelineError, match="at most 4"):
        design_data(
            DataSpec(), MY_SYSTEM, ["tapes.positions_m=1:7", "tapes.break_strength_N=300:500", "tapes.count=1:6"], "cpu"
        )


def test_scalars_leave_the_tape_draws_unchanged():
    tapes_only = DataSpec(n_configs=10, n_nodes=30)
    with_mass = dataclasses.replace(tapes_only, scalars=(("payload.mass_kg", 70.0, 90.0),))
    a, split_a = sample_configs(tapes_only)
    b, split_b = sample_configs(with_mass)
    assert split_a == split_b
    for x, y in zip(a, b, strict=True):
        assert x.tapes == y.tapes
        assert 70.0 <= y.payload.mass_kg <= 90.0


def test_context_carries_the_normalised_scalars(base):
    space = parse_design_space(base, ["payload.mass_kg=80:120"])
    cfg = load_config(MY_SYSTEM, ["payload.mass_kg=110"])
    assert scalar_features(cfg, space.scalars) == pytest.approx([0.75])
    spec = FeatureSpec(kind="design", scalars=space.scalars)
    assert spec.n_context == 18 + 1
    f, _ = tape_features(cfg, spec)
    assert len(f) == spec.n_context and f[-1] == pytest.approx(0.75)
    # model.json round trip; a tape-only spec writes no scalars (as the shipped model's)
    assert FeatureSpec(**spec.to_dict()) == spec
    assert "scalars" not in FeatureSpec(kind="events").to_dict()


def _surrogate(base_cfg, varied=None, tapes_fixed=False):
    from chuteline.surrogate.query import Surrogate

    rng = {
        "t_range_s": [0.0, 0.6],
        "tape_count": [4, 4] if tapes_fixed else [0, 6],
        "positions_m": [],
        "min_spacing_m": None,
        "strengths_N": [],
    }
    if varied is not None:
        rng.update(varied=varied, tapes_fixed=tapes_fixed)
    meta = {
        "features": {"kind": "design", "t_max_s": 0.6, "F_ref_N": 500.0},
        "normalisation": {"t_max_s": 0.6},
        "training_range": rng,
        "base_config": {k: v for k, v in base_cfg.to_dict().items() if k != "name"},
    }
    return Surrogate(None, meta)


def test_range_check_on_every_varied_key(base):
    sur = _surrogate(base, [["payload.mass_kg", 80.0, 120.0], ["pack.friction_N", 50.0, 110.0]], tapes_fixed=True)
    t = np.array([0.1, 0.5])
    sur.check(load_config(MY_SYSTEM, ["payload.mass_kg=120", "pack.friction_N=50"]), t)  # the ends are inside
    for over, key in (("payload.mass_kg=121", "payload.mass_kg"), ("pack.friction_N=40", "pack.friction_N")):
        cfg = load_config(MY_SYSTEM, [over])
        with pytest.raises(ChutelineError) as e:
            sur.check(cfg, t)
        assert key in str(e.value) and "trained range" in str(e.value) and "allow_extrapolation" in str(e.value)
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            sur.check(cfg, t, allow_extrapolation=True)
        assert any(key in str(w.message) for w in caught)
    # a key not varied (and the fixed tapes) is refused even with allow_extrapolation
    for over, key in (("flight.v0_m_s=55", "flight.v0_m_s"), ("tapes.break_strength_N=300", "tapes.break_strength_N")):
        with pytest.raises(ChutelineError) as e:
            sur.check(load_config(MY_SYSTEM, [over]), t, allow_extrapolation=True)
        msg = str(e.value)
        assert msg.startswith(key) and "\n" not in msg and "payload.mass_kg" in msg


def test_tape_only_model_keeps_its_range_check(base):
    sur = _surrogate(base)  # no 'varied': today's design space
    cfg = load_config(MY_SYSTEM, ["payload.mass_kg=100", "tapes.positions_m=[]", "tapes.break_strength_N=[]"])
    probs = sur.range_problems(cfg, np.zeros(0))
    assert len(probs) == 1 and probs[0].startswith("payload.mass_kg") and "tapes only" in probs[0]
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        sur.check(cfg, np.zeros(1), allow_extrapolation=True)  # a warning, as before
    assert len(caught) == 1


def test_flatten_is_dotted():
    assert flatten({"a": {"b": 1, "c": {"d": 2}}, "e": 3}) == {"a.b": 1, "a.c.d": 2, "e": 3}


def test_the_worked_example_draws_layouts_and_masses_in_its_ranges():
    """docs/SURROGATE.md section 5's example: examples/heavy_store.yaml with its tie count,
    positions, strengths and the store's mass varied (configurations only, no solver run)."""
    heavy = str(Path(MY_SYSTEM).with_name("heavy_store.yaml"))
    vary = [
        "tapes.count=1:3",
        "tapes.positions_m=2:10",
        "tapes.break_strength_N=4000:10000",
        "payload.mass_kg=200:300",
    ]
    data = design_data(DataSpec(n_configs=40, n_nodes=61, t_max_s=0.6), heavy, vary, "cpu-fast")
    assert data.tape_count == (1, 3) and data.positions_m == (2.0, 10.0) and data.strengths_N == (4000.0, 10000.0)
    assert data.scalars == (("payload.mass_kg", 200.0, 300.0),)
    configs, split = sample_configs(data)
    assert len(configs) == 40 and configs[0].tapes.count == 0  # layout 0: no ties
    for c in configs:
        assert c.lines.length_m == 12.0 and c.lines.n_lines == 16  # the file's system, not the paper's
        assert 200.0 <= c.payload.mass_kg <= 300.0
        p = np.asarray(c.tapes.positions_m)
        assert c.tapes.count <= 3 and np.all((p >= 2.0) & (p <= 10.0)) and np.all(np.diff(p) >= 2.0 - 1e-9)
        assert all(4000.0 <= f <= 10000.0 for f in c.tapes.break_strength_N)
    assert {c.tapes.count for c in configs[1:]} == {1, 2, 3}
    assert not any(c.name == "paper-G1" for c in configs)
