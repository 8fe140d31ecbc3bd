"""The worked example of docs/GETTING_STARTED.md: its file loads without a base and runs."""

from __future__ import annotations

from pathlib import Path

from chuteline.config import BUILT_IN, GENERIC_KEYS, load_config_sources
from chuteline.models import simulate

ROOT = Path(__file__).resolve().parents[2]
EXAMPLE = ROOT / "examples" / "my_system.yaml"


def test_example_loads_from_the_file_alone():
    cfg, origins = load_config_sources(EXAMPLE)
    assert (cfg.lines.length_m, cfg.lines.n_lines, cfg.tapes.count) == (9.0, 12, 4)
    assert cfg.tapes.break_strength_N == (400.0,) * 4
    assert (cfg.payload.mass_kg, cfg.flight.v0_m_s, cfg.flight.flight_path_angle_deg) == (90.0, 60.0, 45.0)
    # nothing is inherited from a preset: each value is the file's or a built-in numerical default
    assert {o for o in origins.values()} == {f"file {EXAMPLE}", BUILT_IN}
    physical = ("payload", "pilot_chute", "lines", "pack", "tapes")
    from_file = [k for k in origins if k.split(".")[0] in physical and k not in GENERIC_KEYS]
    assert from_file and all(origins[k] == f"file {EXAMPLE}" for k in from_file)
    # the keys such a file may leave out are the built-in neutral values where it does
    assert all(origins[k] in (f"file {EXAMPLE}", BUILT_IN) for k in GENERIC_KEYS if k in origins)


def test_example_runs_on_the_reduced_model():
    cfg, _ = load_config_sources(EXAMPLE)
    s = simulate(cfg, "reduced", record=False).summary
    assert s.tapes_total == 4 and not s.stagnated
    assert s.extraction_time_s is not None and 0 < s.extraction_time_s < cfg.solver.t_end_s
    assert s.straightening_dv_m_s is not None and 0 < s.straightening_dv_m_s < cfg.flight.v0_m_s
    assert s.snatch_load_N > 0
    assert all(t.t_reach_s is not None for t in s.tapes)


def test_example_sweep_starts_from_the_example_file():
    from chuteline.sweep.spec import base_mapping, load_spec

    path = ROOT / "examples" / "sweep_my_system.yaml"
    spec = load_spec(path)
    _, cfg = base_mapping(spec.base, path.parent, spec.overrides)
    assert cfg == load_config_sources(EXAMPLE)[0]
    assert set(spec.parameters) == {"pilot_chute.mass_kg", "pack.friction_N", "tapes.break_strength_N", "flight.v0_m_s"}


def test_the_page_marks_every_table_its_script_writes(tmp_path):
    import importlib.util

    script = ROOT / "docs" / "scripts" / "getting_started_example.py"
    spec = importlib.util.spec_from_file_location("gs_example", script)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    page = (ROOT / "docs" / "GETTING_STARTED.md").read_text()
    for name in mod.BLOCK_NAMES:
        assert mod.marker(name).search(page), f"docs/GETTING_STARTED.md has no table marked {name!r}"
    copy = tmp_path / "page.md"
    copy.write_text(page)
    mod.write_page({name: [f"| {name} |"] for name in mod.BLOCK_NAMES}, copy)
    written = copy.read_text()
    for name in mod.BLOCK_NAMES:
        assert f"<!-- example: {name} -->\n| {name} |\n<!-- /example -->" in written
