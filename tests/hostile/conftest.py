"""Helpers of the hostile-input suite: a CLI call in process, and the refusal contract.

A refusal is exit code 2 with exactly one short ``error: ...`` line on stderr, no
traceback, and nothing written (the folder the test works in holds what it held before).
"""

from __future__ import annotations

from pathlib import Path

import pytest
from typer.testing import CliRunner

from chuteline.cli import app

MAX_ERROR_CHARS = 500


def snapshot(folder: Path) -> dict[str, int]:
    """Every path under ``folder`` (hidden ones included) with its size; folders as -1."""
    return {str(p.relative_to(folder)): (p.stat().st_size if p.is_file() else -1) for p in sorted(folder.rglob("*"))}


def cli(*args: str):
    """Run ``chuteline ARGS`` in process (typer's CliRunner; stderr kept apart)."""
    return CliRunner().invoke(app, [str(a) for a in args], catch_exceptions=True)


def refused(workdir: Path, *args: str, match: str | None = None) -> str:
    """Assert ``chuteline ARGS`` is refused cleanly and writes nothing under ``workdir``; the error line."""
    before = snapshot(workdir)
    r = cli(*args)
    assert r.exception is None or isinstance(r.exception, SystemExit), f"raised {r.exception!r}"
    assert r.exit_code == 2, f"exit {r.exit_code}: {r.stdout} {r.stderr}"
    lines = [ln for ln in r.stderr.splitlines() if ln.strip()]
    assert len(lines) == 1, r.stderr
    assert lines[0].startswith("error: ") and len(lines[0]) <= MAX_ERROR_CHARS, lines[0][:1000]
    assert "Traceback" not in r.stderr
    assert snapshot(workdir) == before, "something was written"
    if match is not None:
        assert match in lines[0], lines[0]
    return lines[0]


@pytest.fixture
def work(tmp_path, monkeypatch) -> Path:
    """An empty working folder that is also the current folder."""
    monkeypatch.chdir(tmp_path)
    return tmp_path
