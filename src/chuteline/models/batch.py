"""Many runs at once, on every core: :func:`simulate_many`.

Each configuration is one independent run of :func:`chuteline.models.simulate`; the runs are
shared among worker processes in chunks (several runs per task, so the cost of sending a task
and its results is spread over them). The compiled kernels live in each process: a worker
loads them from numba's on-disk cache when it starts (or inherits them from the parent where
processes are forked), and that start-up is paid once per worker, not per run
(docs/PERFORMANCE.md measures it).
"""

from __future__ import annotations

import multiprocessing
import os
import sys
from collections.abc import Iterable, Sequence
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
from dataclasses import dataclass
from functools import cache
from typing import Literal

from chuteline.config import Config
from chuteline.errors import ChutelineError, ConfigError
from chuteline.results import SimulationResult

#: Chunks per worker when ``chunksize`` is not given: small enough that the workers finish
#: together (and the progress bar moves), large enough that sending a task costs little.
CHUNKS_PER_WORKER = 8


@dataclass(frozen=True)
class RunFailure:
    """A configuration of :func:`simulate_many` that did not give a result.

    ``index`` is its position in the input, ``name`` its ``config.name``, ``error`` the
    exception's class name (``ConfigError``, ``SimulationError``, ...), ``message`` its text.
    """

    index: int
    name: str
    error: str
    message: str

    def __str__(self) -> str:
        first = self.message.splitlines()[0] if self.message else ""
        return f"configuration {self.index} ({self.name!r}): {self.error}: {first}"


class BatchError(ChutelineError):
    """Some configurations of :func:`simulate_many` failed; ``failures`` lists them in order."""

    def __init__(self, failures: Sequence[RunFailure], total: int) -> None:
        self.failures = tuple(failures)
        lines = "\n".join(f"  {f}" for f in self.failures)
        super().__init__(f"{len(self.failures)} of {total} configurations failed:\n{lines}")


def available_cores() -> int:
    """Cores this process may run on (its CPU affinity where the platform tells it)."""
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # pragma: no cover - not Linux
        return os.cpu_count() or 1


def _run_one(index: int, config: Config, model: str, record: bool) -> SimulationResult | RunFailure:
    from chuteline.models import simulate

    try:
        res = simulate(config, model, record=record)
    except Exception as err:  # noqa: BLE001 - every failure is reported with its configuration
        return RunFailure(index, str(getattr(config, "name", "?")), type(err).__name__, str(err))
    if not record:
        # summary only: the lumped model needs its series for the summary and the reduced model
        # keeps its continuous solution, but a batch's results need neither (a few hundred kB to
        # megabytes per run), whichever process ran them
        res = SimulationResult(config=res.config, summary=res.summary, timeseries=_empty_series())
    return res


def _run_chunk(
    chunk: list[tuple[int, Config]], model: str, record: bool
) -> list[tuple[int, SimulationResult | RunFailure]]:
    return [(i, _run_one(i, cfg, model, record)) for i, cfg in chunk]


def _run_chunk_compact(chunk: list[tuple[int, Config]], model: str, record: bool) -> list[tuple[int, object]]:
    """:func:`_run_chunk` in a worker: a summary-only result that ran on the configuration it was
    given travels back as its summary alone (the caller holds that configuration), which halves
    what is pickled per run; any other result travels whole."""
    out = _run_chunk(chunk, model, record)
    if record:
        return out  # type: ignore[return-value]
    given = dict(chunk)

    def bare(i: int, r: SimulationResult | RunFailure) -> bool:
        return (
            isinstance(r, SimulationResult) and r.config is given[i] and not r.has_fields
            and len(r.timeseries.variables) == 0
        )  # fmt: skip

    return [(i, r.summary if bare(i, r) else r) for i, r in out]


def _expand(done: list[tuple[int, object]], configs: list[Config]) -> list[tuple[int, SimulationResult | RunFailure]]:
    """The results of :func:`_run_chunk_compact`, with the caller's configurations put back."""
    out: list[tuple[int, SimulationResult | RunFailure]] = []
    for i, r in done:
        if isinstance(r, (SimulationResult, RunFailure)):
            out.append((i, r))
        else:
            out.append((i, SimulationResult(config=configs[i], summary=r, timeseries=_empty_series())))
    return out


@cache
def _empty_template():
    import xarray as xr

    return xr.Dataset()


def _empty_series():
    """An empty time series (a copy of one template: ~10 times cheaper than a new Dataset)."""
    return _empty_template().copy()


def _warm(model: str) -> None:
    """Worker start-up: import the model so its compiled kernels are loaded before the first task."""
    from chuteline.models import AUTO, get_model

    if model != AUTO:
        get_model(model, "model")


def _progress(show: bool | None):
    """The shared progress bar (:func:`chuteline.prints.console.progress_bar`: silent with -q),
    or None when not shown (default: only when stderr is a terminal)."""
    if show is None:
        show = sys.stderr.isatty()
    if not show:
        return None
    from rich.progress import TextColumn

    from chuteline.prints.console import progress_bar, quiet

    if quiet():
        return None
    bar = progress_bar()
    bar.columns = (*bar.columns, TextColumn("{task.fields[failed]} failed"))
    return bar


def simulate_many(
    configs: Iterable[Config],
    model: str = "reduced",
    *,
    workers: int | None = None,
    record: bool = False,
    chunksize: int | None = None,
    progress: bool | None = None,
    on_error: Literal["raise", "keep"] = "raise",
    mp_context: str | None = None,
) -> list[SimulationResult | RunFailure]:
    """Run ``model`` on every configuration, on ``workers`` processes; results in input order.

    Parameters
    ----------
    configs
        The configurations (:class:`~chuteline.config.Config`), each one independent run.
    model
        A registered model's name (:func:`chuteline.models.available_models`), or ``"auto"`` (as in ``simulate``).
    workers
        Worker processes; default every core this process may use. 1 runs in this process
        (no pool): the same results, the baseline for the scaling.
    record
        As in :func:`chuteline.models.simulate`. False (the default) gives summaries only,
        also for the lumped model, whose series and field stay in the worker, and without the
        reduced model's continuous solution (``result.solution`` is None; run
        :func:`~chuteline.models.simulate` for it).
    chunksize
        Runs per task sent to a worker; default n / (8 workers), at least 1.
    progress
        A progress bar on stderr; default: only when stderr is a terminal.
    on_error
        ``"raise"``: run every configuration, then raise :class:`BatchError` listing each
        failed one (index, name, error, message). ``"keep"``: return a :class:`RunFailure` in
        the failed configurations' places.
    mp_context
        The multiprocessing start method (``"fork"``, ``"forkserver"``, ``"spawn"``); default
        the platform's.

    Returns
    -------
    list
        One :class:`~chuteline.results.SimulationResult` (or :class:`RunFailure`) per
        configuration, in the input order; each result is the one ``simulate`` gives in one
        process, bit for bit. With the fork start method (Linux's default) the first
        configuration runs in this process before the pool starts, so the workers inherit its
        compiled kernels; with ``"spawn"`` or ``"forkserver"`` they load them from numba's disk
        cache, which may differ at round-off from a kernel compiled in this process.
    """
    from chuteline.models import check_model_name

    check_model_name(model, "model")
    if on_error not in ("raise", "keep"):
        raise ConfigError(f"on_error: {on_error!r}; allowed 'raise' or 'keep'")
    items = list(enumerate(configs))
    n = len(items)
    workers, chunksize = _pool_shape(n, workers, chunksize)
    chunks = [items[a : a + chunksize] for a in range(0, n, chunksize)]
    out: list[SimulationResult | RunFailure | None] = [None] * n
    bar = _progress(progress)
    task = bar.add_task(f"{model} runs", total=n, failed=0) if bar is not None else None
    failed = 0

    def take(done: list[tuple[int, SimulationResult | RunFailure]]) -> None:
        nonlocal failed
        for i, r in done:
            out[i] = r
            failed += isinstance(r, RunFailure)
        if bar is not None:
            bar.update(task, advance=len(done), failed=failed)

    if bar is not None:
        bar.start()
    try:
        _run_chunks(chunks, model, record, workers, mp_context, take, [cfg for _, cfg in items])
    finally:
        if bar is not None:
            bar.stop()
    failures = [r for r in out if isinstance(r, RunFailure)]
    if failures and on_error == "raise":
        raise BatchError(failures, n)
    return out  # type: ignore[return-value]


def _pool_shape(n: int, workers: int | None, chunksize: int | None) -> tuple[int, int]:
    """Workers (default every core, at most one per run) and runs per chunk (default n / (8 workers))."""
    if workers is None:
        workers = available_cores()
    if workers < 1:
        raise ConfigError(f"workers = {workers}: allowed >= 1")
    workers = min(workers, max(1, n))
    if chunksize is None:
        chunksize = max(1, n // (CHUNKS_PER_WORKER * workers))
    if chunksize < 1:
        raise ConfigError(f"chunksize = {chunksize}: allowed >= 1")
    return workers, chunksize


def _run_chunks(chunks, model: str, record: bool, workers: int, mp_context: str | None, take, configs) -> None:
    """Run every chunk, in this process (1 worker) or on a pool; ``take`` receives each chunk's results."""
    if workers == 1:
        for chunk in chunks:
            take(_run_chunk(chunk, model, record))
        return
    ctx = multiprocessing.get_context(mp_context)
    if ctx.get_start_method() == "fork" and chunks and chunks[0]:
        # the first run in this process, so that the forked workers inherit its compiled kernels:
        # a kernel compiled here and one a worker compiles or loads from numba's disk cache can
        # differ at round-off (fast-math), which the snatch dynamics amplify
        take(_run_chunk(chunks[0][:1], model, record))
        chunks = [chunks[0][1:], *chunks[1:]] if len(chunks[0]) > 1 else chunks[1:]
        if not chunks:
            return
    with ProcessPoolExecutor(workers, mp_context=ctx, initializer=_warm, initargs=(model,)) as pool:
        pending = {pool.submit(_run_chunk_compact, c, model, record) for c in chunks}
        while pending:
            finished, pending = wait(pending, return_when=FIRST_COMPLETED)
            for fut in finished:
                take(_expand(fut.result(), configs))
