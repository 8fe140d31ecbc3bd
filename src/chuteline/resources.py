"""Resource limits checked before the work starts: memory, time steps, case counts, workers.

Every command estimates what it is about to allocate (arrays of the run, output samples,
field grids, sweep cases) before it allocates it, and refuses with a one-line
:class:`~chuteline.errors.ResourceError` that states the estimate and the limit when the
estimate exceeds :func:`memory_limit_bytes` (three quarters of this machine's memory) or a
work limit. The estimates count the large arrays only (8-byte floats); the limits are set so
that a refused input is far beyond any sensible one (docs/RELIABILITY.md).
"""

from __future__ import annotations

import math
import os

from chuteline.errors import ResourceError

GIB = 1024**3
FALLBACK_MEMORY_BYTES = 24 * GIB  # when the machine's memory cannot be read
MAX_NODE_STEPS = 2e10  # lumped model: nodes x time steps (the paper preset takes 8e6)
MAX_CASES = 1_000_000  # sweep / Monte Carlo cases in one spec
MAX_WORKERS = 256  # local Dask worker processes


def machine_memory_bytes() -> int:
    """Physical memory of this machine (``sysconf``), or :data:`FALLBACK_MEMORY_BYTES`."""
    try:
        return int(os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES"))
    except (ValueError, OSError, AttributeError):  # pragma: no cover - not POSIX
        return FALLBACK_MEMORY_BYTES


def memory_limit_bytes() -> int:
    """The most a single run may allocate: 3/4 of the machine's memory (or ``CHUTELINE_MEMORY_LIMIT_GIB``)."""
    env = os.environ.get("CHUTELINE_MEMORY_LIMIT_GIB")
    if env:
        try:
            return int(float(env) * GIB)
        except ValueError:
            pass
    return int(0.75 * machine_memory_bytes())


def _gib(n: float) -> str:
    return f"{n / GIB:.3g} GiB"


def check_memory(what: str, n_bytes: float, hint: str = "") -> None:
    """Refuse ``what`` if its estimate ``n_bytes`` exceeds :func:`memory_limit_bytes`."""
    limit = memory_limit_bytes()
    if not math.isfinite(n_bytes) or n_bytes > limit:
        est = "unbounded" if not math.isfinite(n_bytes) else _gib(n_bytes)
        raise ResourceError(f"{what} needs about {est} of memory, more than the {_gib(limit)} allowed here{hint}")


def check_count(what: str, n: float, limit: float, hint: str = "") -> None:
    """Refuse ``what`` if the count ``n`` exceeds ``limit``."""
    if not math.isfinite(n) or n > limit:
        est = "unbounded" if not math.isfinite(n) else f"{n:.3g}"
        raise ResourceError(f"{what}: {est} is more than the {limit:.3g} allowed{hint}")


def samples(t_end_s: float, dt_s: float) -> float:
    """Number of output samples of step ``dt_s`` over ``[0, t_end_s]``."""
    return math.floor(t_end_s / dt_s) + 1 if dt_s > 0 else math.inf


def check_run(config, model: str, record: bool = True) -> None:  # noqa: ANN001 - a Config (import cycle)
    """Estimate one run's memory (and, for the lumped model, its time steps) and refuse too much.

    Reduced model: its written time series, ~20 variables per ``solver.output_dt_s`` sample.
    Lumped model: n_nodes x n_steps at most :data:`MAX_NODE_STEPS`; its field, 8 arrays of
    (samples at ``lumped.output_dt_s``) x n_nodes, written twice (kernel and dataset), and
    its time series.
    """
    t_end = config.solver.t_end_s
    n_ts = samples(t_end, config.solver.output_dt_s)
    hint = " (raise solver.output_dt_s or shorten solver.t_end_s)"
    if model == "reduced":
        if not record:
            return
        check_memory(f"the reduced run's time series ({n_ts:.3g} samples)", n_ts * 20 * 8, hint)
        return
    if model != "lumped":
        return
    from chuteline.models.lumped import build_problem, default_n_nodes

    n = default_n_nodes(config)
    lum = config.lumped
    if lum.dt_s is not None:
        n_steps = math.ceil(t_end / lum.dt_s)
    else:
        n_steps = build_problem(config).n_steps  # its step comes from the stability limit
    check_count(
        f"lumped run: n_nodes x time steps = {n} x {n_steps:.3g}",
        float(n) * n_steps,
        MAX_NODE_STEPS,
        " (fewer lumped.n_nodes, a larger lumped.dt_s, or a shorter solver.t_end_s)",
    )
    n_fd = samples(t_end, lum.output_dt_s)
    check_memory(
        f"the lumped run's field ({n_fd:.3g} samples x {n} nodes) and time series",
        n_fd * n * 8 * 8 * 2 + n_ts * 40 * 8,
        " (raise lumped.output_dt_s and solver.output_dt_s, or fewer lumped.n_nodes)",
    )


def check_workers(n: int | None, option: str = "--workers") -> None:
    """A worker count must be >= 1 and at most :data:`MAX_WORKERS` (a bounded process count)."""
    if n is None:
        return
    if n < 1 or n > MAX_WORKERS:
        raise ResourceError(f"{option} {n}: allowed 1 to {MAX_WORKERS}")
