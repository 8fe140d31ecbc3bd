"""Run a sweep on Dask distributed: cases in batches, one JSON shard per finished case, Parquet.

Layout of a sweep folder (``--out DIR``)::

    DIR/spec.yaml           the validated spec (as run)
    DIR/shards/<key>.json   one per finished case, written whole (chuteline.io.atomic_write)
    DIR/results.parquet     one row per case: inputs, status, error, every summary scalar
    DIR/percentiles.csv     P1, P5, P50, P95, P99, mean, std of the key results (stats.py)
    DIR/stats.json          counts, stagnation probability (with a 95 % interval), percentiles
    DIR/response.csv        P50 / P95 snatch load and P(stagnation) per value of each parameter
    DIR/sensitivity.csv     rank correlation and swing of the snatch load per Monte Carlo input
    DIR/hist_*.png          histograms of snatch load and extraction time
    DIR/response_*.png      the response to each parameter; tornado.png the sensitivity
    DIR/sweep.json          what ran: counts, workers, wall time, chuteline version

A case's key hashes the base mapping, the model and its inputs, so a rerun of the same
command finds the shards of finished cases and runs only the others; shards of another spec
are never mixed in. A case whose run raised is *finished* too (status ``error``, with the error
text; ``--retry-failed`` reruns them). A batch lost with its worker is resubmitted by Dask on
another worker; if Dask gives up (``KilledWorker``) its cases are recorded as ``lost`` without
a shard, so the next rerun retries them.

The cases run where the workers are: every worker needs chuteline installed. Results travel
back to this process, which alone writes the folder (no shared file system needed).
"""

from __future__ import annotations

import json
import logging
import math
import os
import socket
import sys
import time
import traceback
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from chuteline._version import __version__
from chuteline.errors import ChutelineError, ConfigError, quote
from chuteline.io import OutputFiles, atomic_write, check_target, clean_stale, folder_lock, write_marker
from chuteline.resources import check_workers
from chuteline.sweep.spec import Case, SweepSpec, Values, base_mapping, build_cases, case_config, load_spec, spec_text

SHARD_VERSION = 1
SCHEDULER_TIMEOUT_S = 20  # connecting to --scheduler, and waiting for its first worker
WORKERS_LOST_TIMEOUT_S = 60  # no worker left for this long: the pending cases are recorded lost
STATUS_OK, STATUS_ERROR, STATUS_LOST = "ok", "error", "lost"


# ---------------------------------------------------------------- on the workers


def summary_scalars(summary: dict[str, Any]) -> dict[str, Any]:
    """The scalar entries of a summary.json dict (``warnings`` joined by '; '), as plain Python."""
    out: dict[str, Any] = {}
    for k, v in summary.items():
        if k in ("config", "tapes"):
            continue
        if k == "warnings":
            out[k] = "; ".join(str(w) for w in v) if v else ""
        elif isinstance(v, (bool, np.bool_)):
            out[k] = bool(v)
        elif isinstance(v, (int, np.integer)):
            out[k] = int(v)
        elif isinstance(v, (float, np.floating)):
            out[k] = float(v) if math.isfinite(float(v)) else None
        elif isinstance(v, str) or v is None:
            out[k] = v
    return out


def _worker_name() -> str:
    """The Dask worker's address, or host/pid outside Dask (distributed is then not imported)."""
    if "distributed" in sys.modules:
        try:
            from distributed import get_worker

            return get_worker().address
        except (ImportError, ValueError):
            pass
    return f"{socket.gethostname()}/{os.getpid()}"


def run_model(config: Any, model: str) -> Any:
    """Run ``model`` on a config for its summary (the reduced model without its time series)."""
    from chuteline.models import simulate

    return simulate(config, model, record=False)


def _error_text(err: BaseException) -> str:
    """``Type: first line [file:line]`` (the place of the error, except for a config error)."""
    msg = str(err).splitlines()[0] if str(err) else ""
    where = traceback.extract_tb(err.__traceback__)[-1] if err.__traceback__ else None
    at = f" [{Path(where.filename).name}:{where.lineno}]" if where and not isinstance(err, ConfigError) else ""
    return f"{type(err).__name__}: {msg}{at}"


def _failure_text(config: Any, model: str, failure: Any) -> str:
    """The error text of a run :func:`~chuteline.models.simulate_many` reported failed.

    simulate_many reports the error's class and message, not where it was raised: the failed
    configuration is run once more here, for the place (a run is deterministic). Should the
    second run not fail, the first failure's text is kept.
    """
    try:
        run_model(config, model)
    except Exception as err:  # noqa: BLE001 - the same failure, now with its traceback
        return _error_text(err)
    first = failure.message.splitlines()[0] if failure.message else ""
    return f"{failure.error}: {first}"


def run_batch(
    base_raw: dict[str, Any], model: str, cases: list[Case], workers: int = 1, chunksize: int | None = None
) -> list[dict[str, Any]]:
    """Run a batch of cases through :func:`~chuteline.models.simulate_many`; one row per case.

    A Dask task runs its batch with ``workers=1`` (in the worker's own process); the local
    executor gives its groups of cases ``workers`` processes (``chunksize`` cases per task sent
    to a process: the sweep's batch size). Never raises for a case's own
    failure: an invalid case or a failed run is a row with status 'error' and the error text.
    ``wall_s`` is the batch's wall time over its cases.
    """
    from chuteline.config import config_from_dict
    from chuteline.models import RunFailure, simulate_many

    t0 = time.perf_counter()
    resolved = config_from_dict(base_raw).to_dict()
    rows: list[dict[str, Any]] = [{"case_id": c.case_id, "case_key": c.key} for c in cases]
    configs, where = [], []
    for i, c in enumerate(cases):
        try:
            configs.append(case_config(base_raw, resolved, c.inputs))
        except Exception as err:  # noqa: BLE001 - a case's failure is data, recorded with its text
            rows[i].update(status=STATUS_ERROR, error=_error_text(err))
        else:
            where.append(i)
    results = simulate_many(configs, model, workers=workers, chunksize=chunksize, on_error="keep", progress=False)
    for i, cfg, res in zip(where, configs, results, strict=True):
        if isinstance(res, RunFailure):
            rows[i].update(status=STATUS_ERROR, error=_failure_text(cfg, model, res))
        else:
            rows[i].update(status=STATUS_OK, error=None)
            rows[i].update(summary_scalars(res.summary_dict()))
    wall = (time.perf_counter() - t0) / max(1, len(cases))
    worker = _worker_name() if workers == 1 else f"{socket.gethostname()}/{os.getpid()} ({workers} processes)"
    for row in rows:
        row["wall_s"] = wall
        row["worker"] = worker
    return rows


# ---------------------------------------------------------------- shards


def shard_path(out: Path, key: str) -> Path:
    return out / "shards" / f"{key}.json"


def write_shard(out: Path, case: Case, row: dict[str, Any]) -> None:
    """Write one finished case whole (:func:`chuteline.io.atomic_write`)."""
    data = {"version": SHARD_VERSION, "key": case.key, "inputs": case.inputs, "row": row}
    atomic_write(shard_path(out, case.key), json.dumps(data, allow_nan=False))


def read_shard(out: Path, case: Case) -> dict[str, Any] | None:
    """The stored row of a finished case, or None (missing, unreadable, or another case's)."""
    path = shard_path(out, case.key)
    try:
        data = json.loads(path.read_text())
    except (OSError, json.JSONDecodeError):
        return None
    if not isinstance(data, dict) or data.get("version") != SHARD_VERSION or data.get("key") != case.key:
        return None
    row = data.get("row")
    return row if isinstance(row, dict) else None


# ---------------------------------------------------------------- the table


def _column(values: list[Any]) -> pd.Series | list[Any]:
    present = [v for v in values if v is not None]
    if not present:
        return pd.Series(values, dtype="float64")
    if all(isinstance(v, bool) for v in present):
        return pd.array(values, dtype="boolean")
    if all(isinstance(v, int) and not isinstance(v, bool) for v in present):
        return pd.array(values, dtype="Int64")
    if all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in present):
        return pd.Series([np.nan if v is None else float(v) for v in values], dtype="float64")
    if all(isinstance(v, str) for v in present):
        return pd.array(values, dtype="string")
    if all(isinstance(v, list) for v in present):
        return values
    return pd.array([None if v is None else json.dumps(v) for v in values], dtype="string")


def results_frame(cases: list[Case], rows: dict[str, dict[str, Any]]) -> pd.DataFrame:
    """One row per case: case_id, case_key, status, error, the inputs, the summary scalars."""
    records = []
    for c in cases:
        r = rows.get(c.key) or {"status": STATUS_LOST, "error": "not run (interrupted)"}
        rec = {"case_id": c.case_id, "case_key": c.key, "status": r["status"], "error": r.get("error")}
        rec.update(c.inputs)
        rec.update({k: v for k, v in r.items() if k not in rec and k not in ("case_id", "case_key")})
        records.append(rec)
    cols: list[str] = []
    for rec in records:
        cols.extend(k for k in rec if k not in cols)
    tail: list[str] = [k for k in ("wall_s", "worker") if k in cols]
    cols = [k for k in cols if k not in tail] + tail
    text = ("case_key", "status", "error", "warnings", "worker", "model")
    return pd.DataFrame(
        {
            k: pd.array([rec.get(k) for rec in records], dtype="string")
            if k in text
            else _column([rec.get(k) for rec in records])
            for k in cols
        }
    )


# ---------------------------------------------------------------- running


@dataclass
class SweepOutcome:
    """What a sweep did. Counts are over every case of the spec."""

    out: Path
    n_cases: int
    n_reused: int
    n_run: int
    n_ok: int
    n_error: int
    n_lost: int
    n_workers: int
    batch_size: int
    wall_s: float
    run_s: float = 0.0
    n_workers_ran: int = 0  # distinct workers that finished a case in this run
    stats: dict[str, Any] = field(default_factory=dict)
    errors: list[str] = field(default_factory=list)

    @property
    def complete(self) -> bool:
        """Every case has an outcome (ok or error); none was lost."""
        return self.n_lost == 0


def _batches(cases: list[Case], size: int) -> list[list[Case]]:
    return [cases[i : i + size] for i in range(0, len(cases), size)]


def auto_batch_size(n_pending: int, n_workers: int) -> int:
    """Batches small enough to balance and to lose little with a worker, large enough to amortise
    Dask's per-task cost: about 16 batches per worker, 1 to 100 cases each."""
    return int(min(100, max(1, math.ceil(n_pending / (16 * max(1, n_workers))))))


def _probe_scheduler(address: str, timeout_s: float) -> None:
    """A tcp:// scheduler must accept a connection and speak first (Dask's handshake) within ``timeout_s``.

    A port where nothing listens, or a server that accepts and stays silent (not Dask), is a
    one-line :class:`ChutelineError` after at most ``timeout_s`` instead of a hang.
    """
    if not address.startswith("tcp://"):
        return
    host, _, port = address[len("tcp://") :].rpartition(":")
    try:
        with socket.create_connection((host.strip("[]"), int(port)), timeout=timeout_s) as sock:
            sock.settimeout(timeout_s)
            first = sock.recv(1)
    except (OSError, ValueError) as err:
        raise ChutelineError(
            f"--scheduler {address}: cannot connect: no Dask scheduler answered within {timeout_s:g} s "
            f"({type(err).__name__})"
        ) from None
    if not first:
        raise ChutelineError(f"--scheduler {address}: the server closed the connection (not a Dask scheduler)")


def _connect(scheduler: str | None, n_workers: int | None, processes: bool) -> tuple[Any, Any, int]:
    try:
        from distributed import Client, LocalCluster
    except ImportError:  # pragma: no cover - dask is in the sweep extra
        raise ChutelineError("sweeps need dask[distributed]: pip install 'chuteline[sweep]'") from None
    if scheduler:
        _probe_scheduler(scheduler, SCHEDULER_TIMEOUT_S)
        try:
            client = Client(scheduler, timeout=f"{SCHEDULER_TIMEOUT_S}s")
        except Exception as err:  # noqa: BLE001 - OSError, TimeoutError, a handshake with a non-Dask server
            raise ChutelineError(
                f"--scheduler {scheduler}: cannot connect: no Dask scheduler answered within {SCHEDULER_TIMEOUT_S} s "
                f"({type(err).__name__})"
            ) from None
        try:
            client.wait_for_workers(1, timeout=SCHEDULER_TIMEOUT_S)
        except Exception:  # noqa: BLE001 - TimeoutError (its type moved between versions)
            client.close()
            raise ChutelineError(
                f"--scheduler {scheduler}: the scheduler has no workers (waited {SCHEDULER_TIMEOUT_S} s)"
            ) from None
        n = len(client.scheduler_info().get("workers", {}))
        return client, None, max(1, n)
    n = n_workers or os.cpu_count() or 1
    if n < 1:
        raise ChutelineError(f"--workers {n}: must be >= 1")
    cluster = LocalCluster(
        n_workers=n,
        threads_per_worker=1,
        processes=processes,
        dashboard_address=None,
        silence_logs=logging.ERROR,
    )
    return Client(cluster), cluster, n


def run_sweep(
    spec_path: str | Path,
    out: str | Path,
    *,
    scheduler: str | None = None,
    n_workers: int | None = None,
    batch_size: int | None = None,
    retry_failed: bool = False,
    sets: list[str] | tuple[str, ...] = (),
    processes: bool = True,
    console: Any = None,
    on_batch: Callable[[int, int], None] | None = None,
    overwrite: bool = False,
    case_timeout_s: float = 600.0,
    executor: str = "dask",
) -> SweepOutcome:
    """Run (or resume) the sweep of a spec file into ``out``.

    Parameters
    ----------
    spec_path
        The sweep spec (YAML, :mod:`chuteline.sweep.spec`).
    out
        The sweep folder; shards of finished cases found there are reused.
    scheduler
        Address of a running Dask scheduler (``tcp://host:port``); None starts a local cluster.
    n_workers
        Local cluster: worker processes (one thread each); default the CPU count.
    batch_size
        Cases per Dask task; default :func:`auto_batch_size`.
    retry_failed
        Rerun the cases that finished with an error.
    sets
        Extra ``dotted.path=value`` overrides of the base config (the CLI's ``--set``).
    processes
        Local cluster: worker processes (True) or threads in this process (False, for tests).
    console
        A rich Console for the progress bar (None: no progress shown).
    on_batch
        Called as ``on_batch(done, total)`` after each finished batch (cases counted).
    overwrite
        ``out`` holds a sweep of another spec: discard it and start afresh (without it, such
        a folder is refused; a folder of the same spec is resumed).
    case_timeout_s
        Per-case time limit: a batch running longer than this times its case count is
        cancelled and its cases recorded as errors (``TimeoutError``); ``--retry-failed``
        reruns them (Dask only).
    executor
        ``"dask"``: the batches are Dask tasks, on ``scheduler`` or a local cluster.
        ``"local"``: no Dask; groups of batches run on a process pool of ``n_workers``
        (:func:`~chuteline.models.simulate_many`), which starts in a fraction of a second
        instead of a cluster's seconds. It has no per-case time limit; a worker process that
        dies loses its group, whose cases are recorded as lost (a rerun runs them).

    Every input (spec, overrides, worker count, batch size, scheduler address, the output
    folder) is checked before anything is written; the folder is locked for the whole run.

    Returns
    -------
    SweepOutcome
    """
    t_start = time.perf_counter()
    check_workers(n_workers)
    if not (math.isfinite(case_timeout_s) and 0 < case_timeout_s <= 86_400):
        raise ChutelineError(f"--case-timeout {case_timeout_s}: allowed 0 < seconds <= 86400")
    if batch_size is not None and batch_size < 1:
        raise ChutelineError(f"--batch-size {batch_size}: must be >= 1")
    if executor not in EXECUTORS:
        raise ChutelineError(f"--executor {quote(executor)}: allowed {' or '.join(EXECUTORS)}")
    if scheduler is not None:
        if executor != "dask":
            raise ChutelineError("--scheduler: needs --executor dask (the local executor runs on this machine)")
        check_scheduler_address(scheduler)
    out = check_target(out)
    spec_path = Path(spec_path)
    spec: SweepSpec = load_spec(spec_path)
    base_raw, base_cfg = base_mapping(spec.base, spec_path.resolve().parent, spec.overrides, sets)
    cases = build_cases(spec, base_raw)
    check_case_paths(spec, base_raw, base_cfg, cases)
    with folder_lock(out):
        return _run_locked(
            spec, spec_path, out, base_raw, base_cfg, cases, t_start,
            scheduler=scheduler, n_workers=n_workers, batch_size=batch_size, retry_failed=retry_failed,
            processes=processes, console=console, on_batch=on_batch, overwrite=overwrite,
            case_timeout_s=case_timeout_s, executor=executor,
        )  # fmt: skip


def check_scheduler_address(address: str) -> None:
    """A Dask scheduler address: ``tcp://host:port`` (or tls://, inproc://, ucx://)."""
    import re

    if not re.fullmatch(r"(tcp|tls|ucx)://[^\s/:]+:\d{1,5}|inproc://\S+", address.strip()):
        raise ChutelineError(f"--scheduler {quote(address)}: not a Dask scheduler address (expected tcp://host:port)")


def check_case_paths(spec: SweepSpec, base_raw: dict[str, Any], base_cfg: Any, cases: list[Case]) -> None:
    """A parameter path's list index must lie inside the base config's list (a spec error)."""
    from chuteline.sweep.paths import get_path, parse_path

    resolved = base_cfg.to_dict()
    for p in spec.parameters:
        path = parse_path(p)
        if path.index is not None:
            try:
                get_path(resolved, path)
            except ConfigError as err:
                raise ConfigError(f"sweep spec: parameters.{err}") from None


def sweep_identity(spec: SweepSpec, base_raw: dict[str, Any]) -> dict[str, Any]:
    """What makes a folder's sweep the same sweep: base (resolved), model, mode, seed, parameter paths.

    The values of a parameter (and ``n_samples``) may grow between runs: the new cases run
    and the finished ones are reused. Anything else is another spec.
    """
    return json.loads(
        json.dumps(
            {"base": base_raw, "overrides": spec.overrides, "model": spec.model, "mode": spec.mode,
             "seed": spec.seed, "parameters": sorted(spec.parameters)},
            sort_keys=True, default=repr,
        )
    )  # fmt: skip


def _prepare_folder(out: Path, spec: SweepSpec, base_raw: dict[str, Any], overwrite: bool) -> None:
    """Resume a folder of the same sweep, start an empty one, refuse (or with overwrite clear) others."""
    import shutil

    from chuteline.io import MARKER

    clean_stale(out)
    ident = sweep_identity(spec, base_raw)
    if out.exists() and any(out.iterdir()):
        try:
            marker = json.loads((out / MARKER).read_text())
        except (OSError, ValueError):
            marker = None
        legacy = marker is None and (out / "shards").is_dir() and (out / "spec.yaml").is_file()
        if marker is None and not legacy:
            raise ChutelineError(
                f"--out {out}: the folder holds files that are not a sweep; choose a new or empty folder"
            )
        same = legacy or (isinstance(marker, dict) and marker.get("sweep") == ident)
        if not same:
            if not overwrite:
                raise ChutelineError(
                    f"--out {out}: holds a sweep of another spec (base, model, mode, seed or parameters "
                    "differ); choose another folder, or give --overwrite to discard it"
                )
            for child in list(out.iterdir()):
                shutil.rmtree(child) if child.is_dir() and not child.is_symlink() else child.unlink()
    (out / "shards").mkdir(parents=True, exist_ok=True)
    for stale in (out / "shards").glob(".*.tmp"):  # a shard half-written by a killed sweep
        stale.unlink(missing_ok=True)
    with OutputFiles(out, lock=False) as tmp:
        (tmp / "spec.yaml").write_text(spec_text(spec))
        write_marker(tmp, "sweep", sweep=ident)


def _run_locked(
    spec: SweepSpec,
    spec_path: Path,
    out: Path,
    base_raw: dict[str, Any],
    base_cfg: Any,
    cases: list[Case],
    t_start: float,
    *,
    scheduler: str | None,
    n_workers: int | None,
    batch_size: int | None,
    retry_failed: bool,
    processes: bool,
    console: Any,
    on_batch: Callable[[int, int], None] | None,
    overwrite: bool,
    case_timeout_s: float,
    executor: str = "dask",
) -> SweepOutcome:
    try:
        _prepare_folder(out, spec, base_raw, overwrite)
    except OSError as err:
        raise ChutelineError(f"--out {out}: cannot write there ({err.strerror})") from None

    rows: dict[str, dict[str, Any]] = {}
    pending: list[Case] = []
    for c in cases:
        r = read_shard(out, c)
        if r is not None and (r.get("status") == STATUS_OK or (r.get("status") == STATUS_ERROR and not retry_failed)):
            rows[c.key] = r
        else:
            pending.append(c)
    n_reused = len(rows)
    run_keys = {c.key for c in pending}

    n_w, bs, run_s = 0, 0, 0.0
    if pending and executor == "local":
        from chuteline.models.batch import available_cores

        n_w = n_workers or available_cores()
        bs = batch_size if batch_size is not None else auto_batch_size(len(pending), n_w)
        t_run = time.perf_counter()
        tally = _Tally(out, rows, len(cases), n_reused, console, on_batch)
        try:
            _execute_local(base_raw, spec.model, _batches(pending, bs), n_w, tally)
        finally:
            tally.stop()
        run_s = time.perf_counter() - t_run
    elif pending:
        client, cluster, n_w = _connect(scheduler, n_workers, processes)
        try:
            bs = batch_size if batch_size is not None else auto_batch_size(len(pending), n_w)
            t_run = time.perf_counter()
            tally = _Tally(out, rows, len(cases), n_reused, console, on_batch)
            try:
                _execute(client, base_raw, spec.model, _batches(pending, bs), tally, case_timeout_s=case_timeout_s)
            finally:
                tally.stop()
            run_s = time.perf_counter() - t_run
        finally:
            client.close()
            if cluster is not None:
                cluster.close()

    frame = results_frame(cases, rows)
    from chuteline.plots.sweep import plot_sweep
    from chuteline.sweep.stats import write_stats

    with OutputFiles(out, lock=False) as tmp:
        frame.to_parquet(tmp / "results.parquet", index=False)
        grid_cols = None
        if spec.mode == "grid" and spec.n_samples is not None:
            grid_cols = [k for k, v in spec.parameters.items() if isinstance(v, Values)]
        kinds = {k: "values" if isinstance(v, Values) else "distribution" for k, v in spec.parameters.items()}
        stats = write_stats(frame, tmp, mode=spec.mode, grid_columns=grid_cols, parameters=kinds)
        plot_sweep(frame, stats, tmp)
        counts = frame["status"].value_counts().to_dict()
        outcome = SweepOutcome(
            out=out,
            n_cases=len(cases),
            n_reused=n_reused,
            n_run=len(cases) - n_reused,
            n_ok=int(counts.get(STATUS_OK, 0)),
            n_error=int(counts.get(STATUS_ERROR, 0)),
            n_lost=int(counts.get(STATUS_LOST, 0)),
            n_workers=n_w,
            n_workers_ran=n_w
            if executor == "local" and pending
            else len({r.get("worker") for k, r in rows.items() if k in run_keys and r.get("worker")}),
            batch_size=bs,
            wall_s=time.perf_counter() - t_start,
            run_s=run_s,
            stats=stats,
            errors=[f"case {int(r.case_id)}: {r.error}" for r in frame.itertuples() if r.status != STATUS_OK],
        )
        meta = {
            "chuteline_version": __version__,
            "spec": str(spec_path),
            "base": spec.base,
            "base_config_name": base_cfg.name,
            "model": spec.model,
            "mode": spec.mode,
            "seed": spec.seed,
            "executor": executor,
            **{k: v for k, v in outcome.__dict__.items() if k not in ("out", "stats", "errors")},
        }
        (tmp / "sweep.json").write_text(json.dumps(meta, indent=2))
    return outcome


EXECUTORS = ("dask", "local")
#: Local executor: batches per worker process in one pool (the shards are written, and the
#: progress bar moves, after each such group).
GROUP_BATCHES_PER_WORKER = 4


class _Tally:
    """The finished cases of a running sweep: their rows and shards, the counts, the progress bar."""

    def __init__(
        self,
        out: Path,
        rows: dict[str, dict[str, Any]],
        total: int,
        done0: int,
        console: Any,
        on_batch: Callable[[int, int], None] | None,
    ) -> None:
        self.out, self.rows, self.total, self.on_batch = out, rows, total, on_batch
        self.done, self.failed = done0, 0
        self.progress = self.task = None
        if console is not None:
            from rich.progress import (
                BarColumn,
                MofNCompleteColumn,
                Progress,
                TextColumn,
                TimeElapsedColumn,
                TimeRemainingColumn,
            )

            self.progress = Progress(
                TextColumn("sweep"),
                BarColumn(),
                MofNCompleteColumn(),
                TextColumn("{task.fields[failed]} failed"),
                TimeElapsedColumn(),
                TimeRemainingColumn(),
                console=console,
                transient=False,
            )
            self.progress.start()
            self.task = self.progress.add_task("sweep", total=total, completed=done0, failed=0)

    def ran(self, cases: list[Case], result: list[dict[str, Any]]) -> None:
        """Cases that ran (ok or error): a shard each."""
        for c, r in zip(cases, result, strict=True):
            write_shard(self.out, c, r)
            self.rows[c.key] = r
            self.failed += r["status"] != STATUS_OK
        self.done += len(cases)

    def lost(self, cases: list[Case], status: str, msg: str) -> None:
        """Cases without a result (lost, timed out): no shard, so a rerun runs them."""
        for c in cases:
            self.rows[c.key] = {"status": status, "error": msg}
        self.failed += len(cases)
        self.done += len(cases)

    def show(self) -> None:
        if self.progress is not None:
            self.progress.update(self.task, completed=self.done, failed=self.failed)
        if self.on_batch is not None:
            self.on_batch(self.done, self.total)

    def stop(self) -> None:
        if self.progress is not None:
            self.progress.stop()


def _why(err: BaseException) -> str:
    return f"{type(err).__name__}: {str(err).splitlines()[0] if str(err) else ''}"


def _execute_local(
    base_raw: dict[str, Any],
    model: str,
    batches: list[list[Case]],
    n_workers: int,
    tally: _Tally,
) -> None:
    """Run the batches without Dask: groups of them on a process pool (:func:`run_batch`)."""
    per_group = GROUP_BATCHES_PER_WORKER * n_workers
    for g in range(0, len(batches), per_group):
        group = [c for b in batches[g : g + per_group] for c in b]
        try:
            result = run_batch(base_raw, model, group, workers=n_workers, chunksize=len(batches[g]))
        except Exception as err:  # noqa: BLE001 - a worker process died (BrokenProcessPool, ...)
            tally.lost(group, STATUS_LOST, _why(err))
        else:
            tally.ran(group, result)
        tally.show()


POLL_S = 2.0  # how often a waiting sweep checks its workers and the per-case time limit


def _wait_some(futures: set[Any], timeout_s: float) -> set[Any]:
    """The futures of ``futures`` finished within ``timeout_s`` (at least one, or none on time-out)."""
    from distributed import wait

    try:
        return set(wait(list(futures), timeout=timeout_s, return_when="FIRST_COMPLETED").done)
    except TimeoutError:
        return set()
    except Exception as err:  # noqa: BLE001 - dask's own TimeoutError on older versions
        if "Timeout" in type(err).__name__:
            return set()
        raise


def _execute(
    client: Any,
    base_raw: dict[str, Any],
    model: str,
    batches: list[list[Case]],
    tally: _Tally,
    case_timeout_s: float = 600.0,
) -> None:
    futures = {client.submit(run_batch, base_raw, model, b, pure=False): b for b in batches}
    remaining = set(futures)
    started: dict[str, float] = {}  # task key -> when it was first seen running
    last_worker = time.monotonic()
    while remaining:
        finished = _wait_some(remaining, POLL_S)
        now = time.monotonic()
        if not finished:
            workers = client.scheduler_info().get("workers", {})
            if workers:
                last_worker = now
            elif now - last_worker > WORKERS_LOST_TIMEOUT_S:
                msg = f"no worker left for {WORKERS_LOST_TIMEOUT_S} s (all workers lost)"
                for fut in remaining:
                    tally.lost(futures[fut], STATUS_LOST, msg)
                remaining.clear()
                break
            running = {k for keys in client.processing().values() for k in keys}
            for fut in list(remaining):
                if fut.key in running:
                    t0 = started.setdefault(fut.key, now)
                    if now - t0 > case_timeout_s * len(futures[fut]):
                        fut.cancel()
                        remaining.discard(fut)
                        msg = f"TimeoutError: ran past the per-case time limit ({case_timeout_s:g} s a case)"
                        tally.lost(futures[fut], STATUS_ERROR, msg)
            continue
        for fut in finished:
            remaining.discard(fut)
            try:
                result = fut.result()
            except Exception as err:  # noqa: BLE001 - a lost batch (KilledWorker, ...) is recorded
                tally.lost(futures[fut], STATUS_LOST, _why(err))
            else:
                tally.ran(futures[fut], result)
            fut.release()
            tally.show()
