"""Parameter files and overrides a careless or hostile user gives: refused in one line, exit 2."""

from __future__ import annotations

import os

import pytest

from chuteline.config import load_config
from chuteline.errors import ConfigError

from .conftest import refused

BAD_SETS = [
    ("tapes.break_strength_N=.nan", "finite"),
    ("payload.mass_kg=.inf", "finite"),
    ("payload.mass_kg=-.inf", "finite"),
    ("payload.mass_kg=true", "boolean"),
    ("lumped.n_nodes=true", "boolean"),
    ("tapes.positions_m=[3.4, true]", "boolean"),
    ("solver.t_end_s=1e400", "finite"),
    ("payload.mass_kg=[1, 2]", "payload.mass_kg"),
    ("payload.nonsense=1", "unknown key"),
]


@pytest.mark.parametrize(("override", "word"), BAD_SETS)
def test_non_numbers_and_unknown_keys_are_refused(override, word):
    with pytest.raises(ConfigError, match=word):
        load_config("paper-tapes6", [override])


FILES = {
    "empty.yaml": b"",
    "comments.yaml": b"# nothing but a comment\n\n# another\n",
    "duplicate.yaml": b"payload:\n  mass_kg: 1.0\n  mass_kg: 2.0\n",
    "binary.yaml": bytes(range(256)),
    "utf16.yaml": "payload:\n  mass_kg: 1.0\n".encode("utf-16"),
    "latin1.yaml": "name: caf\xe9\n".encode("latin-1"),
    "nul.yaml": b"name: a\x00b\n",
    "deep.yaml": b"a: " + b"[" * 5000 + b"]" * 5000 + b"\n",
    "bigint.yaml": b"lumped:\n  n_nodes: " + b"9" * 5000 + b"\n",
    "bomb.yaml": b'a: &a ["x","x","x","x","x","x","x","x","x"]\nb: &b [*a,*a,*a,*a,*a,*a,*a,*a,*a]\n'
    b"c: &c [*b,*b,*b,*b,*b,*b,*b,*b,*b]\nd: [*c,*c,*c,*c,*c,*c,*c,*c,*c]\n",
    "list.yaml": b"- 1\n- 2\n",
    "bad.yaml": b"payload: [\n",
}


def test_unreadable_and_hostile_files_are_one_line_refusals(work):
    """Every file class through the CLI: exit 2, one line, nothing written (no --out folder)."""
    for name, data in FILES.items():
        (work / name).write_bytes(data)
    for name in FILES:
        line = refused(work, "simulate", name, "--out", "run")
        assert name in line
    assert not (work / "run").exists()


def test_a_value_quoted_in_an_error_is_capped(work):
    big = "x" * 100_000
    line = refused(work, "simulate", "paper-tapes6", "--set", f"payload.mass_kg={big}", "--out", "run")
    assert len(line) < 300


@pytest.mark.skipif(os.geteuid() == 0, reason="root reads any file")
def test_an_unreadable_file_is_refused(work):
    p = work / "secret.yaml"
    p.write_text("payload:\n  mass_kg: 1.0\n")
    p.chmod(0)
    refused(work, "simulate", str(p), "--out", "run", match="cannot be read")


def test_an_alias_of_a_scalar_is_still_read(tmp_path):
    """Aliases that cannot expand (of a scalar) are plain YAML and stay allowed."""
    p = tmp_path / "c.yaml"
    p.write_text("base: paper-tapes6\nname: &n fine\npayload:\n  mass_kg: 100.0\n")
    assert load_config(p).payload.mass_kg == 100.0


def test_overflowing_and_tiny_inputs_are_one_line_refusals(work):
    refused(work, "simulate", "paper-tapes6", "--set", "pilot_chute.pflanz_n=1e300", "--out", "run")
    refused(work, "simulate", "paper-notape", "--model", "lumped", "--set", "lines.length_m=0.001", "--out", "run")


def test_names_too_long_for_the_file_system(work):
    refused(work, "simulate", "x" * 5000, "--out", "run", match="neither a preset")
    refused(work, "simulate", "x" * 300, "--out", "run", match="neither a preset")
    refused(work, "simulate", "paper-tapes6", "--out", "y" * 300, match="cannot write there")
