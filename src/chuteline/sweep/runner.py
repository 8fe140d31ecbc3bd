"""Run a sweep on Dask distributed: cases in batches, one JSON shard per finished case, Parquet.

Layout of a sweep folder (``--out DIR``)::

    DIR/spec.yaml           the validated spec (as run)
    DIR/shards/<key>.json   one per finished case, written atomically (temp file + os.replace)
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
import time
import traceback
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from chuteline._version import __version__
from chuteline.errors import ChutelineError, ConfigError
from chuteline.io import OutputDir
from chuteline.sweep.spec import Case, SweepSpec, Values, base_mapping, build_cases, case_config, load_spec, spec_text

SHARD_VERSION = 1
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
    try:
        from distributed import get_worker

        return get_worker().address
    except (ImportError, ValueError):
        return f"{socket.gethostname()}/{os.getpid()}"


def run_model(config: Any, model: str) -> Any:
    """Run ``model`` on a config for its summary (the reduced model without its time series)."""
    from chuteline.models import simulate

    return simulate(config, model, record=False)


def run_case(base_raw: dict[str, Any], base_resolved: dict[str, Any], model: str, case: Case) -> dict[str, Any]:
    """Run one case; never raises for the case's own failure (it is returned as status 'error')."""
    t0 = time.perf_counter()
    row: dict[str, Any] = {"case_id": case.case_id, "case_key": case.key}
    try:
        cfg = case_config(base_raw, base_resolved, case.inputs)
        result = run_model(cfg, model)
        row.update(status=STATUS_OK, error=None)
        row.update(summary_scalars(result.summary_dict()))
    except Exception as err:  # noqa: BLE001 - a case's failure is data, recorded with its text
        msg = str(err).splitlines()[0] if str(err) else ""
        where = traceback.extract_tb(err.__traceback__)[-1] if err.__traceback__ else None
        at = f" [{Path(where.filename).name}:{where.lineno}]" if where and not isinstance(err, ConfigError) else ""
        row.update(status=STATUS_ERROR, error=f"{type(err).__name__}: {msg}{at}")
    row["wall_s"] = time.perf_counter() - t0
    row["worker"] = _worker_name()
    return row


def run_batch(base_raw: dict[str, Any], model: str, cases: list[Case]) -> list[dict[str, Any]]:
    """Run a batch of cases on a worker (the task that is sent to Dask)."""
    from chuteline.config import config_from_dict

    resolved = config_from_dict(base_raw).to_dict()
    return [run_case(base_raw, resolved, model, c) for c in cases]


# ---------------------------------------------------------------- shards


def shard_path(out: Path, key: str) -> Path:
    return out / "shards" / f"{key}.json"


def write_shard(out: Path, case: Case, row: dict[str, Any]) -> None:
    """Write one finished case atomically."""
    path = shard_path(out, case.key)
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    data = {"version": SHARD_VERSION, "key": case.key, "inputs": case.inputs, "row": row}
    tmp.write_text(json.dumps(data, allow_nan=False))
    os.replace(tmp, path)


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


def _connect(scheduler: str | None, n_workers: int | None, processes: bool) -> tuple[Any, Any, int]:
    try:
        from distributed import Client, LocalCluster
    except ImportError:  # pragma: no cover - dask is in the sweep extra
        raise ChutelineError("sweeps need dask[distributed]: pip install 'chuteline[sweep]'") from None
    if scheduler:
        try:
            import dask

            client = Client(scheduler, timeout=dask.config.get("distributed.comm.timeouts.connect"))
        except (OSError, TimeoutError) as err:
            raise ChutelineError(f"--scheduler {scheduler}: cannot connect ({type(err).__name__})") from None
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

    Returns
    -------
    SweepOutcome
    """
    t_start = time.perf_counter()
    spec_path = Path(spec_path)
    spec: SweepSpec = load_spec(spec_path)
    base_raw, base_cfg = base_mapping(spec.base, spec_path.resolve().parent, spec.overrides, sets)
    cases = build_cases(spec, base_raw)
    out = Path(out)
    if out.exists() and not out.is_dir():
        raise ChutelineError(f"--out {out}: exists and is not a folder")
    try:
        (out / "shards").mkdir(parents=True, exist_ok=True)
    except OSError as err:
        raise ChutelineError(f"--out {out}: cannot write there ({err.strerror})") from None
    with OutputDir(out) as tmp:
        (tmp / "spec.yaml").write_text(spec_text(spec))

    rows: dict[str, dict[str, Any]] = {}
    pending: list[Case] = []
    for c in cases:
        r = read_shard(out, c)
        if r is not None and (r.get("status") == STATUS_OK or (r.get("status") == STATUS_ERROR and not retry_failed)):
            rows[c.key] = r
        else:
            pending.append(c)
    n_reused = len(rows)

    n_w, bs, run_s = 0, 0, 0.0
    if pending:
        client, cluster, n_w = _connect(scheduler, n_workers, processes)
        try:
            bs = batch_size if batch_size is not None else auto_batch_size(len(pending), n_w)
            if bs < 1:
                raise ChutelineError(f"--batch-size {bs}: must be >= 1")
            t_run = time.perf_counter()
            _execute(
                client, base_raw, spec.model, _batches(pending, bs), out, rows, len(cases), n_reused, console, on_batch
            )
            run_s = time.perf_counter() - t_run
        finally:
            client.close()
            if cluster is not None:
                cluster.close()

    frame = results_frame(cases, rows)
    from chuteline.plots.sweep import plot_sweep
    from chuteline.sweep.stats import write_stats

    with OutputDir(out) as tmp:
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
            **{k: v for k, v in outcome.__dict__.items() if k not in ("out", "stats", "errors")},
        }
        (tmp / "sweep.json").write_text(json.dumps(meta, indent=2))
    return outcome


def _execute(
    client: Any,
    base_raw: dict[str, Any],
    model: str,
    batches: list[list[Case]],
    out: Path,
    rows: dict[str, dict[str, Any]],
    total: int,
    done0: int,
    console: Any,
    on_batch: Callable[[int, int], None] | None,
) -> None:
    from distributed import as_completed

    futures = {client.submit(run_batch, base_raw, model, b, pure=False): b for b in batches}
    progress = None
    if console is not None:
        from rich.progress import (
            BarColumn,
            MofNCompleteColumn,
            Progress,
            TextColumn,
            TimeElapsedColumn,
            TimeRemainingColumn,
        )

        progress = Progress(
            TextColumn("sweep"),
            BarColumn(),
            MofNCompleteColumn(),
            TextColumn("{task.fields[failed]} failed"),
            TimeElapsedColumn(),
            TimeRemainingColumn(),
            console=console,
            transient=False,
        )
        progress.start()
        task = progress.add_task("sweep", total=total, completed=done0, failed=0)
    done, failed = done0, 0
    try:
        for fut in as_completed(list(futures)):
            batch = futures[fut]
            try:
                result = fut.result()
            except Exception as err:  # noqa: BLE001 - a lost batch (KilledWorker, ...) is recorded
                msg = f"{type(err).__name__}: {str(err).splitlines()[0] if str(err) else ''}"
                for c in batch:
                    rows[c.key] = {"status": STATUS_LOST, "error": msg}
                failed += len(batch)
            else:
                for c, r in zip(batch, result, strict=True):
                    write_shard(out, c, r)
                    rows[c.key] = r
                    failed += r["status"] != STATUS_OK
            done += len(batch)
            fut.release()
            if progress is not None:
                progress.update(task, completed=done, failed=failed)
            if on_batch is not None:
                on_batch(done, total)
    finally:
        if progress is not None:
            progress.stop()
