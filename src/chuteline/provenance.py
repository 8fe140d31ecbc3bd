"""Provenance of a written result: which chuteline, which libraries, which command, when.

:func:`provenance` gives one mapping that summary.json stores under ``provenance`` and
:func:`netcdf_attributes` turns into the global attributes of every .nc file (CF-1.10:
``Conventions``, ``title``, ``history``, ``source``, plus chuteline's own keys).

The git commit is recorded where chuteline runs from a git checkout (or was installed by pip
from one, which records it in ``direct_url.json``); otherwise the key is absent. Library
versions are read from the installed distributions' metadata (``importlib.metadata``), so
that recording torch's version does not import torch.
"""

from __future__ import annotations

import functools
import json
import os
import shlex
import subprocess
import sys
from datetime import UTC, datetime
from importlib import metadata
from pathlib import Path
from typing import Any

from chuteline._version import __version__

#: The CF conventions the .nc files follow.
CF_CONVENTIONS = "CF-1.10"

#: Distributions whose versions are recorded (when installed).
LIBRARIES = ("numpy", "scipy", "numba", "xarray", "h5netcdf", "pandas", "torch")


def _dist_version(name: str) -> str | None:
    try:
        return metadata.version(name)
    except metadata.PackageNotFoundError:
        return None


@functools.cache
def library_versions() -> dict[str, str]:
    """Versions of python and of the installed libraries of :data:`LIBRARIES` (absent ones left out)."""
    out = {"python": sys.version.split()[0]}
    for name in LIBRARIES:
        v = _dist_version(name)
        if v is not None:
            out[name] = v
    return out


def _checkout_commit(root: Path) -> tuple[str, bool] | None:
    """(commit, dirty) of a git checkout at ``root``, or None (no checkout, no git)."""
    if not (root / ".git").exists():
        return None
    env = {**os.environ, "GIT_OPTIONAL_LOCKS": "0"}
    try:
        head = subprocess.run(
            ["git", "-C", str(root), "rev-parse", "HEAD"], capture_output=True, text=True, timeout=5, env=env
        )
        if head.returncode != 0:
            return None
        status = subprocess.run(
            ["git", "-C", str(root), "status", "--porcelain", "--untracked-files=no"],
            capture_output=True,
            text=True,
            timeout=5,
            env=env,
        )
    except (OSError, subprocess.SubprocessError):
        return None
    return head.stdout.strip(), bool(status.stdout.strip()) if status.returncode == 0 else False


def _installed_commit() -> str | None:
    """The commit pip recorded when chuteline was installed from a git URL, or None."""
    try:
        text = metadata.distribution("chuteline").read_text("direct_url.json")
    except metadata.PackageNotFoundError:
        return None
    if not text:
        return None
    try:
        return json.loads(text).get("vcs_info", {}).get("commit_id")
    except (ValueError, AttributeError):
        return None


@functools.cache
def git_info() -> dict[str, Any]:
    """``{"git_commit": ..., "git_dirty": ...}`` of the code that runs; empty when there is none."""
    root = Path(__file__).resolve().parents[2]  # src/chuteline/provenance.py -> the checkout
    found = _checkout_commit(root)
    if found is not None:
        return {"git_commit": found[0], "git_dirty": found[1]}
    commit = _installed_commit()
    return {"git_commit": commit} if commit else {}


def command_line(argv: list[str] | None = None) -> str:
    """The command that runs, shell-quoted (the program by its name, not its path)."""
    args = list(sys.argv if argv is None else argv)
    if args:
        args[0] = Path(args[0]).name
    return shlex.join(args)


def utc_now() -> str:
    """The time now, UTC, ISO 8601 to the second (``2026-12-15T20:43:15Z``)."""
    return datetime.now(UTC).strftime("%Y-%m-%dT%H:%M:%SZ")


def provenance(model: str, config: dict[str, Any] | None = None, argv: list[str] | None = None) -> dict[str, Any]:
    """What produced a result: chuteline version, git commit (if any), command, UTC time, libraries.

    Parameters
    ----------
    model
        The model that ran (``reduced``, ``lumped``, ...).
    config
        The resolved configuration (``Config.to_dict()``); stored in full when given.
    argv
        The command line; default ``sys.argv``.

    Returns
    -------
    dict
        JSON-able: ``chuteline_version``, ``git_commit`` / ``git_dirty`` (only from a git
        checkout), ``command``, ``created_utc``, ``libraries`` (name -> version), ``model``
        and ``config``.
    """
    out: dict[str, Any] = {"chuteline_version": __version__, **git_info()}
    out["command"] = command_line(argv)
    out["created_utc"] = utc_now()
    out["libraries"] = dict(library_versions())
    out["model"] = model
    if config is not None:
        out["config"] = config
    return out


#: The global attributes :func:`netcdf_attributes` writes (a reader strips them).
NETCDF_PROVENANCE_ATTRS = (
    "Conventions",
    "source",
    "history",
    "chuteline_version",
    "command",
    "date_created",
    "libraries",
    "git_commit",
    "git_dirty",
    "config",
)


def netcdf_attributes(prov: dict[str, Any], title: str, config: dict[str, Any] | None = None) -> dict[str, str | int]:
    """Global attributes of a .nc file (CF-1.10) from a :func:`provenance` mapping.

    ``Conventions``, ``title``, ``source`` (chuteline and its version), ``history`` (``<UTC
    time>: <command>``, CF's audit line), and chuteline's keys: ``chuteline_version``,
    ``git_commit`` (where known), ``command``, ``date_created``, ``model``, ``libraries``
    (``name=version`` joined by ``, ``) and ``config`` (the resolved configuration as JSON;
    ``config`` or else the provenance's own).
    """
    attrs: dict[str, str | int] = {
        "Conventions": CF_CONVENTIONS,
        "title": title,
        "source": f"chuteline {prov['chuteline_version']} ({prov['model']} model)",
        "history": f"{prov['created_utc']}: {prov['command']}",
        "chuteline_version": prov["chuteline_version"],
        "command": prov["command"],
        "date_created": prov["created_utc"],
        "model": prov["model"],
        "libraries": ", ".join(f"{k}={v}" for k, v in prov["libraries"].items()),
    }
    if "git_commit" in prov:
        attrs["git_commit"] = prov["git_commit"]
        attrs["git_dirty"] = int(bool(prov.get("git_dirty", False)))
    cfg = config if config is not None else prov.get("config")
    if cfg is not None:
        attrs["config"] = json.dumps(cfg, sort_keys=True)
    return attrs


__all__ = [
    "CF_CONVENTIONS",
    "NETCDF_PROVENANCE_ATTRS",
    "command_line",
    "git_info",
    "library_versions",
    "netcdf_attributes",
    "provenance",
    "utc_now",
]
