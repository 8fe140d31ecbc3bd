"""Fixtures for the surrogate tests (helpers in synthetic_fields.py)."""

from __future__ import annotations

from types import SimpleNamespace

import pytest
from synthetic_fields import TINY_DATA, synthetic_reduced, synthetic_simulate


@pytest.fixture(scope="session")
def tiny_model(tmp_path_factory):
    """A tiny ``cpu``-shaped model trained for a few seconds on synthetic data (session-wide)."""
    from chuteline.surrogate.dataset import DataSpec
    from chuteline.surrogate.training import TrainSpec, train

    out = tmp_path_factory.mktemp("tiny_model")
    res = train(
        "cpu",
        out,
        data=DataSpec(**TINY_DATA),
        arch_overrides={"width": 32, "n_blocks": 2, "n_frequencies": 16},
        train_spec=TrainSpec(
            steps=300,
            batch_size=256,
            eval_every=100,
            checkpoint_every=300,
            threads=1,
            val_points_per_config=500,
        ),
        simulate=synthetic_simulate,
        simulate_reduced=synthetic_reduced,
        progress=False,
    )
    return SimpleNamespace(dir=out, result=res)
