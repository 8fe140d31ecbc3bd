"""Writing results to disk atomically (summary.json, netCDF time series and fields, figures), and reading them back.

Everything is written into a temporary folder beside the target, then moved into place file
by file with ``os.replace``; a run that fails before that leaves the target as it was.
"""

from __future__ import annotations

import json
import logging
import os
import shutil
import tempfile
import time
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from pathlib import Path

import xarray as xr

from chuteline.errors import ChutelineError
from chuteline.results import SimulationResult, Summary

log = logging.getLogger("chuteline.io")


@contextmanager
def atomic_path(target: str | Path) -> Iterator[Path]:
    """A temporary file beside ``target`` that replaces it (``os.replace``) when the block succeeds.

    The parent folder is made if missing; on an error the temporary file is removed and
    ``target`` is left as it was.
    """
    target = Path(target)
    try:
        target.resolve().parent.mkdir(parents=True, exist_ok=True)
        fd, name = tempfile.mkstemp(prefix=f".{target.name}.", suffix=".tmp", dir=target.resolve().parent)
        os.close(fd)
    except OSError as err:
        raise ChutelineError(f"--out {target}: cannot write there ({err.strerror})") from None
    tmp = Path(name)
    try:
        yield tmp
        os.replace(tmp, target)
    finally:
        tmp.unlink(missing_ok=True)


class OutputDir:
    """Context manager giving a temporary folder whose files land in ``target`` on success."""

    def __init__(self, target: str | Path):
        self.target = Path(target)

    def __enter__(self) -> Path:
        parent = self.target.resolve().parent
        if self.target.exists() and not self.target.is_dir():
            raise ChutelineError(f"--out {self.target}: exists and is not a folder")
        try:
            parent.mkdir(parents=True, exist_ok=True)
            self.tmp = Path(tempfile.mkdtemp(prefix=f".{self.target.name}.tmp-", dir=parent))
        except OSError as err:
            raise ChutelineError(f"--out {self.target}: cannot write there ({err.strerror})") from None
        return self.tmp

    def __exit__(self, exc_type, exc, tb) -> None:
        try:
            if exc_type is None:
                self.target.mkdir(parents=True, exist_ok=True)
                for root, _dirs, files in os.walk(self.tmp):
                    rel = Path(root).relative_to(self.tmp)
                    (self.target / rel).mkdir(parents=True, exist_ok=True)
                    for f in files:
                        os.replace(Path(root) / f, self.target / rel / f)
        finally:
            shutil.rmtree(self.tmp, ignore_errors=True)


def write_result(
    result: SimulationResult,
    out_dir: str | Path,
    plots: bool = True,
    extra: Callable[[Path], None] | None = None,
) -> Path:
    """Write summary.json, timeseries.nc, fields.nc (field models) and figures to ``out_dir``, atomically."""
    t0 = time.perf_counter()
    with OutputDir(out_dir) as tmp:
        write_result_files(result, tmp, plots=plots)
        if extra is not None:
            extra(tmp)
        names = sorted(p.name for p in tmp.iterdir())
    log.info("wrote %s/: %s (%.2f s)", out_dir, ", ".join(names), time.perf_counter() - t0)
    return Path(out_dir)


def write_result_files(result: SimulationResult, folder: Path, plots: bool = True) -> None:
    """Write a result's files into an existing (temporary) folder.

    The provenance (:func:`chuteline.provenance.provenance`) goes into summary.json and every
    .nc file: the result's own when it was read back from a run folder, else recorded now.
    """
    from chuteline.plots import plot_result
    from chuteline.provenance import provenance

    now = provenance(result.summary.model)
    prov = result.provenance or now
    history = None
    if result.provenance is not None and "created_utc" in prov and "command" in prov:
        # CF history: the run's own line, then this writing
        history = f"{prov['created_utc']}: {prov['command']}\n{now['created_utc']}: {now['command']}"
    config = result.config.to_dict()
    (folder / "summary.json").write_text(result.summary_json(prov))
    write_netcdf(result.timeseries, folder / "timeseries.nc", prov, config, history)
    if result.has_fields:
        write_netcdf(result.fields, folder / "fields.nc", prov, config, history)
    if plots:
        plot_result(result, folder)


def write_netcdf(
    ds: xr.Dataset, path: Path, prov: dict | None = None, config: dict | None = None, history: str | None = None
) -> None:
    """netCDF4 through h5netcdf, every variable gzip-compressed (level 4; lossless), CF-1.10.

    The global attributes carry the provenance (:func:`chuteline.provenance.netcdf_attributes`;
    recorded now when ``prov`` is None) and ``config`` (the resolved configuration) where
    given, and ``history`` (CF's audit lines) when given instead of the provenance's one line;
    the time coordinate gets ``standard_name = time`` and ``axis = T``.
    """
    from chuteline.provenance import netcdf_attributes, provenance

    if prov is None:
        prov = provenance(str(ds.attrs.get("model", "unknown")))
    out = ds.copy(deep=False)
    out.attrs = {**ds.attrs, **netcdf_attributes(prov, str(ds.attrs.get("title", "chuteline output")), config)}
    if history is not None:
        out.attrs["history"] = history
    if "time" in out.coords:
        out["time"].attrs = {**out["time"].attrs, "standard_name": "time", "axis": "T"}
    enc = {v: {"zlib": True, "complevel": 4} for v in out.data_vars if out[v].ndim > 0}
    out.to_netcdf(path, engine="h5netcdf", encoding=enc)


def read_summary(path: str | Path) -> dict:
    """Read a summary.json."""
    return json.loads(Path(path).read_text())


def recorded_model(source: str | Path) -> str | None:
    """The model a summary.json or a study's cases/<id>.json records, or None (a preset, a YAML file, none recorded)."""
    path = Path(str(source))
    if path.suffix != ".json" or not path.is_file():
        return None
    try:
        data = json.loads(path.read_text())
    except (OSError, ValueError):
        return None  # the config loader reports a bad file
    model = data.get("model") if isinstance(data, dict) else None
    return model if isinstance(model, str) else None


def read_netcdf(path: Path) -> xr.Dataset:
    """A .nc file written by :func:`write_netcdf`, in memory, with today's names, without the provenance attributes."""
    from chuteline.naming import upgrade_dataset
    from chuteline.provenance import NETCDF_PROVENANCE_ATTRS

    with xr.open_dataset(path, engine="h5netcdf", decode_times=False, decode_timedelta=False) as ds:
        out = ds.load()
    out.attrs = {k: v for k, v in out.attrs.items() if k not in NETCDF_PROVENANCE_ATTRS}
    if "time" in out.coords:
        out["time"].attrs = {k: v for k, v in out["time"].attrs.items() if k not in ("standard_name", "axis")}
    return upgrade_dataset(out)


def load_result(run_dir: str | Path) -> SimulationResult:
    """The result of a run folder written by ``chuteline simulate`` or :meth:`SimulationResult.save`.

    Parameters
    ----------
    run_dir
        The folder (or its summary.json). Folders written by chuteline 0.1.0 read too: their
        old names are mapped (docs/NAMING.md).

    Returns
    -------
    SimulationResult
        The same object :func:`chuteline.simulate` returns: config, summary, time series,
        fields (field models only) and, read back, the run's ``provenance``.

    Raises
    ------
    ChutelineError
        No summary.json or timeseries.nc there, or a file that cannot be read.
    """
    from chuteline.config import config_from_dict
    from chuteline.naming import upgrade_summary

    d = Path(run_dir)
    if d.name == "summary.json":
        d = d.parent
    if not d.is_dir():
        raise ChutelineError(f"run folder {d}: no such folder")
    sj, tsn, fdn = d / "summary.json", d / "timeseries.nc", d / "fields.nc"
    if not sj.is_file():
        raise ChutelineError(f"run folder {d}: no summary.json (not a run folder)")
    if not tsn.is_file():
        raise ChutelineError(f"run folder {d}: no timeseries.nc (a run written by 'chuteline simulate' has one)")
    try:
        data = read_summary(sj)
    except (OSError, UnicodeDecodeError, ValueError) as err:
        raise ChutelineError(f"run folder {d}: summary.json is not valid JSON ({type(err).__name__})") from None
    if not isinstance(data, dict) or not isinstance(data.get("config"), dict) or "model" not in data:
        raise ChutelineError(f"run folder {d}: summary.json has no 'config' mapping or no 'model'")
    data = upgrade_summary(data)  # folders of older versions: today's names
    try:
        config = config_from_dict(data["config"])
        summary = Summary.from_dict(data)
    except ChutelineError as err:
        raise ChutelineError(f"run folder {d}: {err}") from None
    except TypeError as err:
        raise ChutelineError(f"run folder {d}: summary.json: {err}") from None
    try:
        ts = read_netcdf(tsn)
        fields = read_netcdf(fdn) if fdn.is_file() else None
    except (OSError, ValueError) as err:
        raise ChutelineError(f"run folder {d}: cannot read its netCDF files ({type(err).__name__})") from None
    return SimulationResult(
        config=config, summary=summary, timeseries=ts, fields=fields, provenance=data.get("provenance")
    )
