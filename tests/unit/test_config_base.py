"""Explicit bases of configuration files, and where every value came from."""

from __future__ import annotations

from pathlib import Path

import pytest

from chuteline.config import (
    BUILT_IN,
    Config,
    leaf_keys,
    load_config,
    load_config_sources,
    required_without_base,
)
from chuteline.errors import ConfigError
from chuteline.reference import config_yaml


def test_base_preset_then_file_values(tmp_path: Path) -> None:
    f = tmp_path / "mine.yaml"
    f.write_text("base: paper-tapes6\npayload:\n  mass_kg: 90.0\nflight: {v0_m_s: 60.0}\n")
    cfg, origins = load_config_sources(f, ["tapes.break_strength_N=1800"])
    ref = load_config("paper-tapes6")
    assert cfg.payload.mass_kg == 90.0 and cfg.flight.v0_m_s == 60.0
    assert cfg.lines == ref.lines  # inherited from the base
    assert cfg.tapes.break_strength_N == (1800.0,) * 6
    assert origins["payload.mass_kg"] == f"file {f}"
    assert origins["lines.length_m"] == "preset paper-tapes6"
    assert origins["tapes.break_strength_N"] == "--set"
    assert origins["lumped.dt_safety"] == BUILT_IN
    assert list(origins) == leaf_keys(cfg.to_dict())


def test_file_without_base_must_give_every_physical_parameter(tmp_path: Path) -> None:
    f = tmp_path / "partial.yaml"
    f.write_text("payload:\n  mass_kg: 90.0\n")
    msg = r"no base named and pilot_chute.mass_kg not given \(and \d+ more\).*base: paper-tapes6"
    with pytest.raises(ConfigError, match=msg):
        load_config(f)


def test_file_without_base_that_gives_every_physical_parameter_loads(tmp_path: Path) -> None:
    full = load_config("paper-notape").to_dict()
    text = config_yaml(Config.model_validate(full))
    # drop the numerical sections and the generic keys: still complete for the physics
    kept = [
        line for line in text.splitlines()
        if not line.startswith(("solver", "reduced", "lumped", "  t_end", "  rtol", "  atol", "  output", "  integ",
                                "  tape_contact", "  release", "  n_nodes", "  dt_", "  numerical",
                                "  ringdown", "  stop_after", "  g_m_s2"))
    ]
    f = tmp_path / "complete.yaml"
    f.write_text("\n".join(kept) + "\n")
    cfg, origins = load_config_sources(f)
    assert cfg.lines == load_config("paper-notape").lines
    assert origins["flight.g_m_s2"] == BUILT_IN and origins["solver.t_end_s"] == BUILT_IN
    assert all(origins[k] == f"file {f}" for k in required_without_base())


def test_base_defaults_is_the_built_in_defaults(tmp_path: Path) -> None:
    f = tmp_path / "d.yaml"
    f.write_text("base: defaults\nlines: {length_m: 9.0}\n")
    cfg, origins = load_config_sources(f)
    assert cfg.lines.length_m == 9.0 and cfg.payload == Config().payload
    assert origins["payload.mass_kg"] == BUILT_IN


def test_base_file_relative_to_the_file_and_chained(tmp_path: Path) -> None:
    (tmp_path / "sub").mkdir()
    (tmp_path / "sub" / "a.yaml").write_text("base: paper-notape\npayload: {mass_kg: 80.0}\n")
    b = tmp_path / "b.yaml"
    b.write_text("base: sub/a.yaml\nflight: {v0_m_s: 40.0}\n")
    cfg, origins = load_config_sources(b)
    assert cfg.payload.mass_kg == 80.0 and cfg.flight.v0_m_s == 40.0
    assert origins["payload.mass_kg"] == f"file {tmp_path / 'sub' / 'a.yaml'}"
    assert origins["lines.n_lines"] == "preset paper-notape"


@pytest.mark.parametrize(
    ("text", "match"),
    [
        ("base: nonesuch\n", "unknown preset 'nonesuch'"),
        ("base: missing.yaml\n", "missing.yaml: no such file"),
        ("base: 3\n", "base: expected a preset name or a file path"),
        ("base: self.yaml\n", "circular chain of bases"),
    ],
)
def test_bad_bases(tmp_path: Path, text: str, match: str) -> None:
    f = tmp_path / "self.yaml"
    f.write_text(text)
    with pytest.raises(ConfigError, match=match):
        load_config(f)


def test_presets_and_summaries_need_no_base(tmp_path: Path) -> None:
    import json

    cfg = load_config("paper-tapes6")
    s = tmp_path / "summary.json"
    s.write_text(json.dumps({"config": cfg.to_dict()}))
    again, origins = load_config_sources(s)
    assert again == cfg
    assert set(origins.values()) == {f"summary {s}"}
