"""Neural surrogate of the lumped-mass field: alpha, T and v_y at any (t, s) of a tape layout.

The paper's PINN (MODEL.md section 6): a Fourier-feature residual MLP trained on solver fields,
with tape features as extra inputs and an inference-time ``max()`` correction (eq. 18).
One concept per module:

- :mod:`~chuteline.surrogate.network`: architectures (presets ``paper-a``, ``paper-b``, ``cpu``)
- :mod:`~chuteline.surrogate.features`: 3 features per tape for up to 6 tapes
- :mod:`~chuteline.surrogate.loss`: the paper's weighted MSE and optional physics residuals
- :mod:`~chuteline.surrogate.correction`: the max() correction of eq. 18
- :mod:`~chuteline.surrogate.dataset`: configurations, solver runs, point sampling, splits
- :mod:`~chuteline.surrogate.training`: the seeded, resumable training loop
- :mod:`~chuteline.surrogate.model_io`: safetensors weights + model.json
- :mod:`~chuteline.surrogate.query`: the Python API :class:`Surrogate`
- :mod:`~chuteline.surrogate.evaluate`: Table 4 metrics and field errors on held-out data

torch is an optional dependency (``pip install chuteline[surrogate]``); importing this package
does not import it.
"""

from __future__ import annotations

__all__ = ["Surrogate"]


def __getattr__(name: str):  # lazy: keep ``import chuteline.surrogate`` free of torch
    if name == "Surrogate":
        from chuteline.surrogate.query import Surrogate

        return Surrogate
    raise AttributeError(name)
