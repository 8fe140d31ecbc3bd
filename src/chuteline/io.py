"""Writing results to disk (whole output folders replaced atomically, locked; single files), and reading them back.

Every command that writes a folder goes through :class:`OutputDir`:

* the target is checked before any work (an empty name, the current folder, a symbolic link,
  a file where the folder goes, a folder holding something other than chuteline output, an
  earlier output without ``overwrite``: each a one-line :class:`~chuteline.errors.OutputError`);
* a lock (``fcntl.flock`` on ``.<name>.lock`` beside the target) is held from the check to the
  end, so a second writer to the same folder refuses at once instead of mixing two results;
* temporaries left by a killed earlier writer (``.<name>.tmp-*``, ``.<name>.old-*``) are
  removed (an ``.old-*`` is first restored when the target itself is missing);
* everything is written into a fresh temporary folder beside the target, which then replaces
  the target whole: rename the old folder aside, rename the new one in, delete the old one.
  A run that fails leaves the target as it was; a reader sees the old folder or the new one,
  never a mix (docs/RELIABILITY.md).

A folder chuteline wrote holds a marker file :data:`MARKER`; ``overwrite`` replaces only such a
folder (or an empty one), never a folder of other files. Sweep folders and a report's docs
folder are worked in place (:class:`OutputFiles`: locked, files replaced one by one), because
a sweep resumes from its shards and a report shares its folder with other documents.
"""

from __future__ import annotations

import contextlib
import fcntl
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

from chuteline._version import __version__
from chuteline.errors import ChutelineError, OutputError
from chuteline.results import SimulationResult, Summary

log = logging.getLogger("chuteline.io")

MARKER = ".chuteline-output"  # a folder chuteline wrote holds this file (JSON: what wrote it)


def _why(err: OSError) -> str:
    return err.strerror or type(err).__name__


def check_target(target: str | Path, label: str = "--out", folder: bool = True) -> Path:
    """A target path, checked before any work; a one-line :class:`OutputError` otherwise.

    Refused: an empty name (or ``.``, the current folder), a symbolic link (dangling or not),
    for a folder a file in its place, for a file a folder in its place.
    """
    text = str(target)
    if not text.strip() or Path(text) in (Path("."), Path("/")) or Path(text).name in ("", ".", ".."):
        raise OutputError(f"{label} {text!r}: give a {'folder' if folder else 'file'} name (not the current folder)")
    path = Path(text)
    try:
        if path.is_symlink():
            raise OutputError(f"{label} {text}: is a symbolic link; give a real path")
        if folder and path.exists() and not path.is_dir():
            raise OutputError(f"{label} {text}: exists and is not a folder")
        if not folder and path.is_dir():
            raise OutputError(f"{label} {text}: is a folder; give a file name")
    except OSError as err:  # a name too long, a path through a file, ...
        raise OutputError(f"{label} {text[:80]}: cannot write there ({_why(err)})") from None
    return path


def _holds_output(path: Path) -> bool:
    try:
        return any(path.iterdir())
    except OSError:
        return True


@contextmanager
def folder_lock(target: Path, label: str = "--out") -> Iterator[None]:
    """Hold an exclusive lock on ``target`` (``.<name>.lock`` beside it) for the block.

    A second process asking for the same lock gets :class:`OutputError` at once. The lock file
    is removed on exit; a lock file whose inode changed under us (removed by the previous
    holder) is opened again, so two processes never hold locks on different inodes.
    """
    parent = target.absolute().parent
    try:
        parent.mkdir(parents=True, exist_ok=True)
    except OSError as err:
        raise OutputError(f"{label} {target}: cannot write there ({_why(err)})") from None
    lock = parent / f".{target.name}.lock"
    for _ in range(10):
        try:
            fd = os.open(lock, os.O_RDWR | os.O_CREAT, 0o644)
        except OSError as err:
            raise OutputError(f"{label} {target}: cannot write there ({_why(err)})") from None
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            os.close(fd)
            raise OutputError(
                f"{label} {target}: another chuteline process is writing it (lock {lock.name} held); "
                "wait for it or choose another folder"
            ) from None
        try:
            same = os.fstat(fd).st_ino == os.stat(lock).st_ino
        except FileNotFoundError:
            same = False
        if same:
            break
        os.close(fd)
    else:  # pragma: no cover - a lock file replaced ten times in a row
        raise OutputError(f"{label} {target}: its lock file keeps changing; is another process writing it?")
    try:
        yield
    finally:
        with contextlib.suppress(OSError):
            lock.unlink()
        os.close(fd)


def clean_stale(target: Path) -> list[Path]:
    """Remove what a killed writer of ``target`` left beside it; call with the lock held.

    ``.<name>.tmp-*`` folders are half-written outputs; an ``.<name>.old-*`` folder is the
    previous output set aside during a swap: restored if ``target`` is missing, else removed.
    Returns the removed paths.
    """
    parent = target.absolute().parent
    removed = []
    olds = sorted(parent.glob(f".{target.name}.old-*"))
    if olds and not target.exists():
        os.rename(olds[-1], target)
        olds = olds[:-1]
    for p in [*parent.glob(f".{target.name}.tmp-*"), *olds]:
        shutil.rmtree(p, ignore_errors=True) if p.is_dir() else p.unlink(missing_ok=True)
        removed.append(p)
    return removed


def write_marker(folder: Path, what: str, **info: object) -> None:
    """The marker file saying chuteline wrote ``folder`` (with what, and ``info``)."""
    data = {"written_by": f"chuteline {what}", "chuteline_version": __version__, **info}
    (folder / MARKER).write_text(json.dumps(data, default=repr))


@contextmanager
def atomic_path(target: str | Path, label: str = "--out", overwrite: bool = True) -> Iterator[Path]:
    """A temporary file beside ``target`` that replaces it (``os.replace``) when the block succeeds.

    The parent folder is made if missing; on an error the temporary file is removed and
    ``target`` is left as it was. ``overwrite=False`` refuses an existing ``target``.
    """
    target = check_target(target, label, folder=False)
    if not overwrite and target.exists():
        raise OutputError(f"{label} {target}: exists; give --overwrite to replace it")
    try:
        target.absolute().parent.mkdir(parents=True, exist_ok=True)
        fd, name = tempfile.mkstemp(prefix=f".{target.name}.", suffix=".tmp", dir=target.absolute().parent)
        os.close(fd)
    except OSError as err:
        raise OutputError(f"{label} {target}: cannot write there ({_why(err)})") from None
    tmp = Path(name)
    try:
        yield tmp
        try:
            os.replace(tmp, target)
        except OSError as err:
            raise OutputError(f"{label} {target}: cannot write there ({_why(err)})") from None
    finally:
        tmp.unlink(missing_ok=True)


def atomic_write(target: str | Path, data: str | bytes, label: str = "--out") -> Path:
    """Write ``data`` (text as UTF-8, or bytes) to the file ``target`` whole (:func:`atomic_path`).

    A reader sees the earlier file or the new one, never a part; every file chuteline writes
    on its own (outside an :class:`OutputDir` being filled) goes through here.
    """
    with atomic_path(target, label) as tmp:
        if isinstance(data, bytes):
            tmp.write_bytes(data)
        else:
            tmp.write_text(data, encoding="utf-8")
    return Path(target)


class OutputDir:
    """An output folder written whole: checked and locked on entry, swapped in on success.

    Use around the whole command, work included, so that the target is checked before the
    work starts and no second writer runs meanwhile::

        with OutputDir(out, overwrite=overwrite, what="simulate") as tmp:
            ... run, write files into tmp ...

    Parameters
    ----------
    target
        The output folder.
    overwrite
        Replace a folder that holds an earlier chuteline output; without it such a folder is
        refused. A non-empty folder without the :data:`MARKER` is always refused.
    label
        The option named in errors.
    what
        The command, recorded in the marker file.
    """

    def __init__(self, target: str | Path, overwrite: bool = False, label: str = "--out", what: str = "output"):
        self.target = check_target(target, label)
        self.overwrite = overwrite
        self.label = label
        self.what = what
        self._lock: contextlib.ExitStack | None = None

    def _check_existing(self) -> None:
        t = self.target
        if not t.exists() or not _holds_output(t):
            return
        if not (t / MARKER).is_file():
            raise OutputError(
                f"{self.label} {t}: the folder holds files chuteline did not write; "
                "choose a new or empty folder (it is never replaced)"
            )
        if not self.overwrite:
            raise OutputError(f"{self.label} {t}: holds an earlier output; give --overwrite to replace it whole")

    def __enter__(self) -> Path:
        stack = contextlib.ExitStack()
        stack.enter_context(folder_lock(self.target, self.label))
        try:
            clean_stale(self.target)
            self._check_existing()
            parent = self.target.absolute().parent
            self.tmp = Path(tempfile.mkdtemp(prefix=f".{self.target.name}.tmp-", dir=parent))
        except OSError as err:
            stack.close()
            raise OutputError(f"{self.label} {self.target}: cannot write there ({_why(err)})") from None
        except BaseException:
            stack.close()
            raise
        self._lock = stack
        return self.tmp

    def __exit__(self, exc_type, exc, tb) -> None:
        try:
            if exc_type is None:
                self._swap_in()
        finally:
            shutil.rmtree(self.tmp, ignore_errors=True)
            if self._lock is not None:
                self._lock.close()

    def _swap_in(self) -> None:
        t = self.target
        try:
            write_marker(self.tmp, self.what)
            os.chmod(self.tmp, 0o777 & ~_umask())  # mkdtemp made it 0700
            if t.exists():
                old = Path(tempfile.mkdtemp(prefix=f".{t.name}.old-", dir=t.absolute().parent))
                os.rmdir(old)
                os.rename(t, old)
                try:
                    os.rename(self.tmp, t)
                except OSError:
                    os.rename(old, t)  # put the earlier output back
                    raise
                shutil.rmtree(old, ignore_errors=True)
            else:
                os.rename(self.tmp, t)
        except OSError as err:
            raise OutputError(f"{self.label} {t}: cannot write there ({_why(err)})") from None


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


class OutputFiles:
    """A folder worked in place (a sweep's, a report's docs/): locked, files replaced one by one.

    The block writes into a temporary folder; on success each file is moved into ``target``
    with ``os.replace`` (each file whole; files of the target not written are kept).
    """

    def __init__(self, target: str | Path, label: str = "--out", lock: bool = True):
        self.target = check_target(target, label)
        self.label = label
        self.lock = lock

    def __enter__(self) -> Path:
        self._stack = contextlib.ExitStack()
        if self.lock:
            self._stack.enter_context(folder_lock(self.target, self.label))
        try:
            parent = self.target.absolute().parent
            self.tmp = Path(tempfile.mkdtemp(prefix=f".{self.target.name}.tmp-", dir=parent))
        except OSError as err:
            self._stack.close()
            raise OutputError(f"{self.label} {self.target}: cannot write there ({_why(err)})") from None
        return self.tmp

    def __exit__(self, exc_type, exc, tb) -> None:
        try:
            if exc_type is None:
                try:
                    merge_into(self.tmp, self.target)
                except OSError as err:
                    raise OutputError(f"{self.label} {self.target}: cannot write there ({_why(err)})") from None
        finally:
            shutil.rmtree(self.tmp, ignore_errors=True)
            self._stack.close()


def merge_into(src: Path, target: Path) -> None:
    """Move every file under ``src`` to the same place under ``target`` (``os.replace`` each)."""
    target.mkdir(parents=True, exist_ok=True)
    for root, _dirs, files in os.walk(src):
        rel = Path(root).relative_to(src)
        (target / rel).mkdir(parents=True, exist_ok=True)
        for f in files:
            os.replace(Path(root) / f, target / rel / f)


def write_result(
    result: SimulationResult,
    out_dir: str | Path,
    plots: bool = True,
    extra: Callable[[Path], None] | None = None,
    overwrite: bool = False,
) -> Path:
    """Write summary.json, timeseries.nc, fields.nc (field models) and figures to ``out_dir``, whole.

    ``out_dir`` is replaced as a whole (:class:`OutputDir`); an earlier output there needs
    ``overwrite``.
    """
    t0 = time.perf_counter()
    with OutputDir(out_dir, overwrite=overwrite, what="simulate") as tmp:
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
        from chuteline.plots import plot_result  # matplotlib: only when figures are written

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
