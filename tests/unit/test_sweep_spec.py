"""Sweep specs: validation, dotted paths, grid and random cases reproducible from the seed."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from scipy import stats

from chuteline.errors import ConfigError
from chuteline.sweep.paths import parse_path, set_paths
from chuteline.sweep.spec import base_mapping, build_cases, case_config, load_spec, parse_spec

HERE = Path(".")


def spec(**kw):
    data = {"base": "paper-tapes6", "parameters": {"pack.friction_N": {"values": [300.0, 390.0]}}}
    data.update(kw)
    return parse_spec(data)


def cases_of(s):
    raw, _ = base_mapping(s.base, HERE, s.overrides)
    return build_cases(s, raw)


# ---------------------------------------------------------------- bad input: one line naming the field


@pytest.mark.parametrize(
    "data, expect",
    [
        ({"base": "paper-tapes6", "parameters": {"pilot_chute.mas_kg": {"values": [1]}}}, "'mas_kg' in pilot_chute"),
        ({"base": "paper-tapes6", "parameters": {"pilotchute.mass_kg": {"values": [1]}}}, "'pilotchute'"),
        ({"base": "paper-tapes6", "parameters": {"pack": {"values": [1]}}}, "is a section"),
        ({"base": "paper-tapes6", "parameters": {"pack.friction_N[0]": {"values": [1]}}}, "not one"),
        ({"base": "paper-tapes6", "parameters": {"pack.friction_N": {"values": [1], "step": 2}}}, "step: unknown key"),
        ({"base": "paper-tapes6", "parameterz": {}, "parameters": {"pack.friction_N": {"values": [1]}}}, "parameterz"),
        ({"base": "paper-tapes6", "parameters": {"pack.friction_N": {"dist": "lognormal"}}}, "pack.friction_N"),
        ({"base": "paper-tapes6", "parameters": {"pack.friction_N": {"dist": "uniform", "low": 5}}}, "high"),
        (
            {"base": "paper-tapes6", "parameters": {"pack.friction_N": {"dist": "uniform", "low": 5, "high": 1}}},
            "must be > low",
        ),
        ({"base": "paper-tapes6", "parameters": {"pack.friction_N": {"dist": "normal", "mean": 1, "std": 0}}}, "std"),
        ({"base": "paper-tapes6", "mode": "random", "parameters": {"pack.friction_N": {"values": [1]}}}, "n_samples"),
        (
            {"base": "paper-tapes6", "parameters": {"pack.friction_N": {"dist": "normal", "mean": 1, "std": 1}}},
            "needs n_samples",
        ),
        ({"base": "paper-tapes6", "model": "nope", "parameters": {"pack.friction_N": {"values": [1]}}}, "nope"),
        (
            {
                "base": "paper-tapes6",
                "overrides": {"solver.tend": 1},
                "parameters": {"pack.friction_N": {"values": [1]}},
            },
            "overrides: 'solver.tend'",
        ),  # fmt: skip
        ({"base": "paper-tapes6", "parameters": {}}, "parameters"),
    ],
)
def test_bad_specs_give_one_line_naming_the_field(data, expect):
    with pytest.raises(ConfigError) as err:
        parse_spec(data)
    msg = str(err.value)
    assert "\n" not in msg
    assert msg.startswith("sweep spec:")
    assert expect in msg


def test_bad_base_and_bad_override_values_are_config_errors(tmp_path):
    with pytest.raises(ConfigError, match="unknown preset"):
        cases_of(spec(base="no-such-preset"))
    with pytest.raises(ConfigError, match="pack.friction_N"):
        cases_of(spec(overrides={"pack.friction_N": -5.0}))
    bad = tmp_path / "s.yaml"
    bad.write_text("base: paper-tapes6\nparameters: [1, 2\n")
    with pytest.raises(ConfigError, match="not valid YAML"):
        load_spec(bad)


def test_parse_path_index_and_set_paths_keeps_broadcast():
    raw, cfg = base_mapping("paper-tapes6", HERE, {})
    p = parse_path("tapes.break_strength_N[2]")
    assert p.keys == ("tapes", "break_strength_N") and p.index == 2
    new = set_paths(raw, cfg.to_dict(), {p: 2000.0})
    c = case_config(new, cfg.to_dict(), {})
    assert c.tapes.break_strength_N == (1500.0, 1500.0, 2000.0, 1500.0, 1500.0, 1500.0)
    with pytest.raises(ConfigError, match="out of range"):
        set_paths(raw, cfg.to_dict(), {parse_path("tapes.positions_m[6]"): 1.0})
    # a case value outside the allowed range is an error of that case, naming the field
    with pytest.raises(ConfigError, match="pilot_chute.mass_kg"):
        case_config(raw, cfg.to_dict(), {"pilot_chute.mass_kg": -1.0})


# ---------------------------------------------------------------- cases


def test_grid_is_the_product_last_parameter_fastest():
    s = spec(
        parameters={
            "tapes.break_strength_N": {"values": [1000.0, 2000.0]},
            "pack.friction_N": {"values": [300.0, 350.0, 400.0]},
        }
    )
    cs = cases_of(s)
    assert [c.case_id for c in cs] == list(range(6))
    assert [(c.inputs["tapes.break_strength_N"], c.inputs["pack.friction_N"]) for c in cs] == [
        (1000.0, 300.0), (1000.0, 350.0), (1000.0, 400.0), (2000.0, 300.0), (2000.0, 350.0), (2000.0, 400.0),
    ]  # fmt: skip
    assert len({c.key for c in cs}) == 6


def test_list_values_set_whole_tape_layouts():
    s = spec(parameters={"tapes.positions_m": {"values": [[3.0, 9.0], [5.0, 12.0]]}},
             overrides={"tapes.break_strength_N": 1500.0})  # fmt: skip
    raw, cfg = base_mapping(s.base, HERE, s.overrides)
    cs = build_cases(s, raw)
    c = case_config(raw, cfg.to_dict(), cs[1].inputs)
    assert c.tapes.positions_m == (5.0, 12.0) and c.tapes.break_strength_N == (1500.0, 1500.0)


RANDOM = {
    "mode": "random",
    "n_samples": 300,
    "seed": 11,
    "parameters": {
        "pilot_chute.mass_kg": {"dist": "truncnormal", "mean": 2.0, "std": 0.2, "low": 1.8, "high": 2.3},
        "pack.friction_N": {"dist": "uniform", "low": 300.0, "high": 480.0},
        "payload.mass_kg": {"dist": "normal", "mean": 250.0, "std": 10.0},
        "tapes.break_strength_N": {"values": [1000.0, 1500.0, 2000.0]},
    },
}


def test_random_cases_reproducible_from_the_seed():
    a, b = cases_of(spec(**RANDOM)), cases_of(spec(**RANDOM))
    assert [c.inputs for c in a] == [c.inputs for c in b]
    assert [c.key for c in a] == [c.key for c in b]
    other = cases_of(spec(**{**RANDOM, "seed": 12}))
    assert all(x.inputs["pack.friction_N"] != y.inputs["pack.friction_N"] for x, y in zip(a, other, strict=True))


def test_more_samples_keep_the_first_and_new_parameters_leave_others_unchanged():
    a = cases_of(spec(**RANDOM))
    more = cases_of(spec(**{**RANDOM, "n_samples": 400}))
    assert [c.key for c in more[:300]] == [c.key for c in a]
    params = dict(RANDOM["parameters"])
    params["lines.cd_tangential"] = {"dist": "uniform", "low": 0.05, "high": 0.07}
    wider = cases_of(spec(**{**RANDOM, "parameters": params}))
    for x, y in zip(a, wider, strict=True):
        assert all(x.inputs[k] == y.inputs[k] for k in RANDOM["parameters"])


def test_draws_follow_their_distributions():
    s = spec(**{**RANDOM, "n_samples": 4000})
    cs = cases_of(s)
    m = np.array([c.inputs["pilot_chute.mass_kg"] for c in cs])
    f = np.array([c.inputs["pack.friction_N"] for c in cs])
    p = np.array([c.inputs["payload.mass_kg"] for c in cs])
    fb = [c.inputs["tapes.break_strength_N"] for c in cs]
    assert m.min() >= 1.8 and m.max() <= 2.3
    assert f.min() >= 300 and f.max() <= 480
    tn = stats.truncnorm((1.8 - 2.0) / 0.2, (2.3 - 2.0) / 0.2, loc=2.0, scale=0.2)
    # Kolmogorov-Smirnov against the stated laws (p < 1e-3 would be a real defect)
    assert stats.kstest(m, tn.cdf).pvalue > 1e-3
    assert stats.kstest(f, stats.uniform(300, 180).cdf).pvalue > 1e-3
    assert stats.kstest(p, stats.norm(250, 10).cdf).pvalue > 1e-3
    counts = np.array([fb.count(v) for v in (1000.0, 1500.0, 2000.0)])
    assert counts.sum() == 4000 and counts.min() > 1200


def test_grid_with_distributions_uses_common_draws_at_each_point():
    s = spec(
        n_samples=5,
        parameters={
            "tapes.break_strength_N": {"values": [1000.0, 2000.0]},
            "pack.friction_N": {"dist": "normal", "mean": 390.0, "std": 20.0},
        },
    )
    cs = cases_of(s)
    assert len(cs) == 10
    first = [c.inputs["pack.friction_N"] for c in cs[:5]]
    assert first == [c.inputs["pack.friction_N"] for c in cs[5:]]
    assert {c.inputs["tapes.break_strength_N"] for c in cs[:5]} == {1000.0}
    with pytest.raises(ConfigError, match="n_samples"):
        spec(n_samples=5)  # a grid of values only has no draws


def test_case_key_depends_on_the_base_and_model():
    s = spec()
    raw, _ = base_mapping(s.base, HERE, {})
    raw2, _ = base_mapping(s.base, HERE, {"solver.t_end_s": 4.0})
    k1 = [c.key for c in build_cases(s, raw)]
    k2 = [c.key for c in build_cases(s, raw2)]
    assert set(k1).isdisjoint(k2)


def test_example_specs_are_valid():
    root = Path(__file__).resolve().parents[2] / "examples"
    files = sorted(root.glob("sweep_*.yaml"))
    assert files, "examples/sweep_*.yaml shipped"
    for f in files:
        s = load_spec(f)
        raw, _ = base_mapping(s.base, f.parent, s.overrides)
        assert build_cases(s, raw)
