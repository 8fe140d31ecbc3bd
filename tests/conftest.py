"""Shared test helpers."""

from __future__ import annotations

import pytest

from chuteline.config import Config, load_config


def cfg(source: str = "paper-tapes6", *overrides: str) -> Config:
    """A preset with overrides."""
    return load_config(source, list(overrides))


@pytest.fixture
def tapes6() -> Config:
    return cfg("paper-tapes6")


@pytest.fixture
def notape() -> Config:
    return cfg("paper-notape")
