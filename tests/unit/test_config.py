"""Parameters: presets, overrides, validation messages, round trip through summary.json."""

from __future__ import annotations

import json

import pytest

from chuteline.config import apply_overrides, config_from_dict, load_config, load_raw, preset_names
from chuteline.errors import ConfigError


def test_presets_listed():
    assert {"paper-notape", "paper-tapes6"} <= set(preset_names())


def test_paper_tapes6_matches_table5_g1():
    c = load_config("paper-tapes6")
    assert c.tapes.positions_m == (3.4, 6.9, 10.3, 13.7, 17.1, 20.6)
    assert c.tapes.break_strength_N == (1500.0,) * 6
    assert c.lines.length_m == 24.0 and c.lines.n_lines == 10
    assert c.lumped.n_nodes == 122
    assert load_config("paper-notape").lumped.n_nodes == 100
    assert load_config("paper-notape").tapes.count == 0


def test_override_scalar_and_list():
    c = load_config("paper-tapes6", ["tapes.positions_m=[3, 8]", "tapes.break_strength_N=900"])
    assert c.tapes.positions_m == (3.0, 8.0)
    assert c.tapes.break_strength_N == (900.0, 900.0)


@pytest.mark.parametrize(
    ("override", "needle"),
    [
        ("lines.diameter_m=-1", "lines.diameter_m"),
        ("lines.unknown_key=3", "lines.unknown_key: unknown key"),
        ("nonsense=3", "nonsense: unknown key"),
        ("payload.mass_kg=heavy", "payload.mass_kg"),
        ("tapes.positions_m=[5, 3]", "strictly increasing"),
        ("tapes.positions_m=[3, 30]", "outside the line"),
        ("flight.flight_path_angle_deg=120", "flight.flight_path_angle_deg"),
        ("tapes.break_strength_N=[1, 2]", "break_strength_N"),
    ],
)
def test_bad_values_name_the_field(override, needle):
    with pytest.raises(ConfigError) as e:
        load_config("paper-tapes6", [override])
    msg = str(e.value)
    assert needle in msg
    assert "\n" not in msg


def test_range_is_stated():
    with pytest.raises(ConfigError, match="greater than 0"):
        load_config("paper-tapes6", ["payload.mass_kg=0"])


def test_unknown_preset_and_missing_file(tmp_path):
    with pytest.raises(ConfigError, match="unknown preset"):
        load_config("no-such-preset")
    with pytest.raises(ConfigError, match="no such file"):
        load_config(str(tmp_path / "missing.yaml"))


def test_bad_yaml(tmp_path):
    p = tmp_path / "bad.yaml"
    p.write_text("payload: {mass_kg: [1,\n")
    with pytest.raises(ConfigError, match="not valid YAML"):
        load_config(str(p))


def test_round_trip_through_dict(tapes6):
    again = config_from_dict(json.loads(json.dumps(tapes6.to_dict())))
    assert again == tapes6


def test_summary_json_is_a_source(tmp_path, tapes6):
    p = tmp_path / "summary.json"
    p.write_text(json.dumps({"config": tapes6.to_dict()}))
    assert load_config(str(p)) == tapes6
    assert load_raw(str(p)) == tapes6.to_dict()


def test_override_needs_equals():
    with pytest.raises(ConfigError, match="dotted.path=value"):
        apply_overrides({}, ["lines.length_m"])


def test_paper_diameter_from_node_mass():
    from chuteline.line_bundle import paper_diameter_m

    # node mass 1.345e-4 kg, 0.198 m segments, 704.8 kg/m^3 (paper Table 2) -> 1.11 mm (MODEL.md)
    assert abs(paper_diameter_m() - 1.107e-3) < 5e-6


def test_derive_equals_the_same_values_loaded_from_set_strings():
    from chuteline.config import derive

    base = load_config("paper-tapes6")
    d = derive(base, {"pack.friction_N": 400.0, "tapes.positions_m[2]": 11.0, "name": "x"})
    sets = ["pack.friction_N=400.0", "tapes.positions_m=[3.4, 6.9, 11.0, 13.7, 17.1, 20.6]", "name=x"]
    loaded = load_config("paper-tapes6", sets)
    assert d == loaded
    assert base.pack.friction_N != 400.0 and base.tapes.positions_m[2] == 10.3  # the base is left as it was
    # from a raw mapping the file's rules apply: one strength for every tape of a new layout
    raw = derive(load_raw("paper-tapes6"), {"tapes.positions_m": [3.0, 9.0], "tapes.break_strength_N": 900})
    assert raw.tapes.break_strength_N == (900.0, 900.0)
    import numpy as np

    assert derive(base, {"tapes.break_strength_N": np.full(6, 1200.0)}).tapes.break_strength_N == (1200.0,) * 6


@pytest.mark.parametrize(
    ("updates", "needle"),
    [
        ({"pack.friction_N": -1.0}, r"^pack.friction_N: Input should be greater than or equal to 0 \(got -1.0\)$"),
        ({"pack.bogus": 1.0}, r"^parameter 'pack.bogus': unknown parameter 'bogus' in pack \(one of: "),
        ({"tapes.positions_m[9]": 1.0}, r"^tapes.positions_m\[9\]: index 9 out of range \(6 values in the base"),
        ({"tapes.positions_m": [3.0, 8.0]}, r"^tapes: break_strength_N has 6 values for 2 positions"),
        ({"tapes.positions_m": [3.0, 30.0], "tapes.break_strength_N": 900.0}, r"positions_m\[1\] = 30.0 m is outside"),
    ],
)
def test_derive_validates_like_a_loaded_config(updates, needle):
    from chuteline.config import derive

    with pytest.raises(ConfigError, match=needle):
        derive(load_config("paper-tapes6"), updates)


def test_one_validation_message_for_configs_and_specs():
    from chuteline.optimize import load_optimize_spec  # noqa: F401 - the specs read through the same words
    from chuteline.sweep.spec import parse_spec

    with pytest.raises(ConfigError, match=r"^payload.mass_kg: Input should be a valid number.*\(got 'heavy'\)$"):
        config_from_dict({"payload": {"mass_kg": "heavy"}})
    with pytest.raises(
        ConfigError, match=r"^config: .*unknown key \(not a parameter of chuteline\)|^bogus: unknown key"
    ):
        config_from_dict({"bogus": 1})
    spec = {
        "base": "paper-tapes6",
        "n_samples": 0,
        "mode": "random",
        "parameters": {"pack.friction_N": {"values": [1.0]}},
    }
    with pytest.raises(
        ConfigError, match=r"^sweep spec: n_samples: Input should be greater than or equal to 1 \(got 0\)$"
    ):
        parse_spec(spec)
    spec["bogus"] = 1  # an unknown key is named first: a typo explains the rest
    with pytest.raises(ConfigError, match=r"^sweep spec: bogus: unknown key$"):
        parse_spec(spec)
