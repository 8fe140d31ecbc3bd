"""chuteline show and chuteline params through the CLI."""

from __future__ import annotations

from pathlib import Path

import yaml
from typer.testing import CliRunner

from chuteline.cli import app
from chuteline.config import Config, leaf_keys, load_config

ROOT = Path(__file__).resolve().parents[2]


def run(*args: str):
    return CliRunner().invoke(app, list(args))


def test_show_preset_lists_every_key_with_its_note():
    r = run("show", "paper-tapes6")
    assert r.exit_code == 0, r.output
    data = yaml.safe_load(r.stdout)
    assert leaf_keys(data) == leaf_keys(Config().to_dict())  # every key, numerical settings included
    assert "lumped:\n  n_nodes: 122  # paper Table 2" in r.stdout


def test_show_file_with_sources(tmp_path):
    f = tmp_path / "mine.yaml"
    f.write_text("base: paper-notape\npayload:\n  mass_kg: 90.0   # our capsule, weighed\n")
    r = run("show", str(f), "--sources", "--set", "flight.v0_m_s=60")
    assert r.exit_code == 0, r.output
    assert f"  mass_kg: 90.0  # file {f}: our capsule, weighed" in r.stdout
    assert "  v0_m_s: 60.0  # --set" in r.stdout
    assert "  length_m: 24.0  # preset paper-notape: paper Table 2" in r.stdout
    assert "  dt_safety: 0.7  # built-in default" in r.stdout
    # what show prints is a complete configuration: it loads back as is
    full = tmp_path / "full.yaml"
    full.write_text(r.stdout)
    assert load_config(full) == load_config(f, ["flight.v0_m_s=60"])


def test_show_partial_file_without_base_is_a_one_line_error(tmp_path):
    f = tmp_path / "partial.yaml"
    f.write_text("payload: {mass_kg: 90.0}\n")
    r = run("show", str(f))
    assert r.exit_code == 2
    assert r.stderr.count("\n") == 1 and "no base named" in r.stderr and "base: paper-tapes6" in r.stderr


def test_params_markdown_is_the_docs_page():
    r = run("params", "--markdown")
    assert r.exit_code == 0, r.output
    assert r.stdout == (ROOT / "docs" / "PARAMETERS.md").read_text()


def test_params_of_a_preset_shows_values_and_origins():
    r = run("params", "paper-tapes6", "--markdown", "--set", "tapes.break_strength_N=2500")
    assert r.exit_code == 0, r.output
    row = next(line for line in r.stdout.splitlines() if line.startswith("| `tapes.break_strength_N`"))
    assert "2500.0" in row and "--set" in row
    row = next(line for line in r.stdout.splitlines() if line.startswith("| `lines.length_m`"))
    assert "`24.0`" in row and "preset paper-tapes6" in row


def test_params_as_plain_text_when_piped():
    r = run("params", "paper-notape")
    assert r.exit_code == 0, r.output
    lines = r.stdout.splitlines()
    i = lines.index(next(line for line in lines if line.startswith("lines.elastic_modulus_Pa ")))
    assert "[Pa]" in lines[i] and "(preset paper-notape)" in lines[i]
    from chuteline.line_bundle import LineBundle

    shown = float(lines[i].split("default: ", 1)[1].split()[0])
    assert shown == LineBundle().elastic_modulus_Pa
    assert lines[i + 1].startswith("    Young's modulus")


def test_params_table_fits_a_wide_terminal():
    from rich.console import Console

    from chuteline.prints.params import params_table

    console = Console(width=200, record=True)
    console.print(params_table())
    text = console.export_text()
    assert "lines.elastic_modulus_Pa" in text and max(len(line) for line in text.splitlines()) <= 200


def test_params_errors():
    r = run("params", "nonesuch")
    assert r.exit_code == 2 and "unknown preset 'nonesuch'" in r.stderr
    r = run("params", "--set", "lines.length_m=3")
    assert r.exit_code == 2 and "--set" in r.stderr
