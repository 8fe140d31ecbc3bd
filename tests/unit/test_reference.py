"""The parameter reference (chuteline.reference): complete, current, and YAML that loads back."""

from __future__ import annotations

from pathlib import Path

import pytest
import yaml

from chuteline.config import Config, config_from_dict, leaf_keys, load_config, load_config_sources, preset_names
from chuteline.reference import (
    MARKDOWN_COMMAND,
    config_yaml,
    flat_values,
    format_value,
    parameter_table,
    parameters_markdown,
    unit_of,
    yaml_comments,
)

ROOT = Path(__file__).resolve().parents[2]


def test_parameters_md_is_current() -> None:
    doc = ROOT / "docs" / "PARAMETERS.md"
    assert doc.is_file(), f"docs/PARAMETERS.md is missing: run `{MARKDOWN_COMMAND}`"
    assert doc.read_text() == parameters_markdown(), (
        f"docs/PARAMETERS.md is out of date with the parameter schema: regenerate it with `{MARKDOWN_COMMAND}`"
    )


def test_every_key_of_the_schema_is_in_the_table_once() -> None:
    keys = [r.key for r in parameter_table()]
    assert len(keys) == len(set(keys))
    assert keys == leaf_keys(Config().to_dict())
    md = parameters_markdown()
    for k in keys:
        assert f"`{k}`" in md


def test_units_from_suffixes() -> None:
    assert unit_of("lines.length_m") == "m"
    assert unit_of("flight.v0_m_s") == "m/s"
    assert unit_of("flight.g_m_s2") == "m/s^2"
    assert unit_of("lines.density_kg_m3") == "kg/m^3"
    assert unit_of("lines.damping_BA_Ns") == "N s"
    assert unit_of("pilot_chute.sigma_s") == "s"
    assert unit_of("lumped.numerical_damping_ratio") == "-"  # a ratio
    assert unit_of("lines.n_lines") == "-"


def test_ranges_and_choices_come_from_the_schema() -> None:
    rows = {r.key: r for r in parameter_table()}
    assert rows["lines.length_m"].allowed == "0 < x <= 1000"
    assert rows["payload.cds_m2"].allowed == "0 <= x"
    assert rows["solver.integrator"].allowed == "dopri5 | scipy"
    assert rows["lines.n_lines"].type == "int"
    assert rows["tapes.positions_m"].type == "list of float"
    assert rows["lumped.n_nodes"].default is None


def test_values_table_has_each_value_and_origin() -> None:
    cfg, origins = load_config_sources("paper-tapes6", ["flight.v0_m_s=61.5"])
    md = parameters_markdown(flat_values(cfg), origins)
    row = next(line for line in md.splitlines() if line.startswith("| `flight.v0_m_s`"))
    assert "`61.5`" in row and "--set" in row
    row = next(line for line in md.splitlines() if line.startswith("| `lumped.dt_safety`"))
    assert "built-in default" in row


@pytest.mark.parametrize("name", preset_names())
def test_show_yaml_lists_every_key_and_loads_back(name: str) -> None:
    cfg, origins = load_config_sources(name)
    text = config_yaml(cfg, origins, header="x")
    data = yaml.safe_load(text)  # plain YAML 1.1 reads it too
    assert leaf_keys(data) == leaf_keys(cfg.to_dict())
    assert config_from_dict(data) == cfg


def test_show_yaml_round_trips_through_a_file(tmp_path: Path) -> None:
    cfg, origins = load_config_sources("paper-tapes6", ["lines.elastic_modulus_Pa=1.25e10", "solver.atol=3e-10"])
    f = tmp_path / "full.yaml"
    f.write_text(config_yaml(cfg, origins))
    assert load_config(f) == cfg  # complete: loads without a base


def test_format_value() -> None:
    assert format_value(4.0e9) == "4.0e+9"
    assert format_value(2e-4) == "2.0e-4"
    assert format_value(0.001107) == "0.001107"
    assert format_value([1.5, 2.0]) == "[1.5, 2.0]"
    assert format_value(None) == "null"
    assert format_value("x") == '"x"'


def test_yaml_comments_by_dotted_key() -> None:
    text = "a:\n  b: 1   # one\n  c:\n    d: 'x # y'  # two\ne: 3\n# alone\nf: [1, 2] # three\n"
    assert yaml_comments(text) == {"a.b": "one", "a.c.d": "two", "f": "three"}
