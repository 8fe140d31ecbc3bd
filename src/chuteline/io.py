"""Writing results to disk atomically: summary.json, netCDF time series and fields, figures.

Everything is written into a temporary folder beside the target, then moved into place file
by file with ``os.replace``; a run that fails before that leaves the target as it was.
"""

from __future__ import annotations

import json
import os
import shutil
import tempfile
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from pathlib import Path

import xarray as xr

from chuteline.errors import ChutelineError
from chuteline.results import SimulationResult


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
    with OutputDir(out_dir) as tmp:
        write_result_files(result, tmp, plots=plots)
        if extra is not None:
            extra(tmp)
    return Path(out_dir)


def write_result_files(result: SimulationResult, folder: Path, plots: bool = True) -> None:
    """Write a result's files into an existing (temporary) folder."""
    from chuteline.plots import plot_result

    (folder / "summary.json").write_text(result.summary_json())
    write_netcdf(result.timeseries, folder / "timeseries.nc")
    if result.fields is not None:
        write_netcdf(result.fields, folder / "fields.nc")
    if plots:
        plot_result(result, folder)


def write_netcdf(ds: xr.Dataset, path: Path) -> None:
    """netCDF4 through h5netcdf, every variable gzip-compressed (level 4; lossless)."""
    enc = {v: {"zlib": True, "complevel": 4} for v in ds.data_vars if ds[v].ndim > 0}
    ds.to_netcdf(path, engine="h5netcdf", encoding=enc)


def read_summary(path: str | Path) -> dict:
    """Read a summary.json."""
    return json.loads(Path(path).read_text())
