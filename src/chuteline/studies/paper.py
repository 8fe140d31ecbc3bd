"""The paper's numbers, shipped as data (chuteline/data/paper_tables.json)."""

from __future__ import annotations

import json
from functools import cache
from importlib import resources
from typing import Any


@cache
def paper_tables() -> dict[str, Any]:
    """The numbers stated in the source paper (SI), as typed in for the reproduction report."""
    return json.loads(resources.files("chuteline.data").joinpath("paper_tables.json").read_text())
