"""The paper's studies, one function each, in a table by name (``chuteline study NAME``)."""

from __future__ import annotations

from collections.abc import Callable

from chuteline.studies import particles, tape_count, tape_position, tape_strength
from chuteline.studies._common import StudyResult, write_study

STUDIES: dict[str, Callable[..., StudyResult]] = {
    "tape-count": tape_count.run,
    "tape-position": tape_position.run,
    "tape-strength": tape_strength.run,
    "particles": particles.run,
}

__all__ = ["STUDIES", "StudyResult", "write_study"]
