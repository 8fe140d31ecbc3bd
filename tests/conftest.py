"""Shared test helpers."""

from __future__ import annotations

import pytest

from chuteline.config import Config, load_config
from chuteline.models import simulate


def cfg(source: str = "paper-tapes6", *overrides: str) -> Config:
    """A preset with overrides."""
    return load_config(source, list(overrides))


@pytest.fixture
def tapes6() -> Config:
    return cfg("paper-tapes6")


@pytest.fixture
def notape() -> Config:
    return cfg("paper-notape")


#: A short paper-tapes6 run (to 1.3 s, past the snatch; the lumped one on 41 nodes): enough for
#: tests of results, names, provenance and export, cheap enough to share across the session.
SHORT_RUN = ("solver.t_end_s=1.3",)


@pytest.fixture(scope="session")
def short_lumped_run():
    return simulate(cfg("paper-tapes6", *SHORT_RUN, "lumped.n_nodes=41"), "lumped")


@pytest.fixture(scope="session")
def short_reduced_run():
    return simulate(cfg("paper-tapes6", *SHORT_RUN), "reduced")
