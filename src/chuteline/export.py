"""A run's time series and field as tables: CSV or Parquet (``chuteline export``).

``timeseries.<ext>``: one row per output time, a column ``time_s`` and one per variable;
``fields.<ext>`` (field models): one row per (time, node), columns ``time_s``, ``s_norm`` and
one per variable; variables on another grid (per segment) in ``fields_<dim>.<ext>``.

Column names end in their unit (docs/NAMING.md). ``units.json`` beside the tables gives every
column's unit and long name, per file (an export in the other format adds its own), and a
Parquet file holds the same in each column's metadata (``units``, ``long_name``). Written
atomically: all files appear, or none.
"""

from __future__ import annotations

import json
from pathlib import Path

import pandas as pd
import xarray as xr

from chuteline.errors import ChutelineError
from chuteline.io import OutputFiles, read_netcdf

FORMATS = ("csv", "parquet")

#: Exported name of each coordinate (the unit in the name, as every other column).
COORD_COLUMNS = {"time": "time_s", "s_norm": "s_norm"}


def dataset_tables(ds: xr.Dataset, stem: str) -> list[tuple[str, pd.DataFrame, dict[str, dict[str, str]]]]:
    """A dataset as long tables, one per set of dimensions: (file stem, table, column -> units/long name).

    The variables on the dataset's main grid (the most common dimensions, e.g. (time, s_norm))
    go to ``stem``; others (e.g. per segment, (time, segment)) to ``<stem>_<last dim>``. A
    table has one row per point of its grid: the dimension columns first (``time_s``,
    ``s_norm``, or a plain index such as ``segment``), then coordinates along them, then the
    variables.
    """
    groups: dict[tuple, list[str]] = {}
    for name in ds.data_vars:
        groups.setdefault(tuple(ds[name].dims), []).append(str(name))
    main = max(groups, key=lambda d: (len(groups[d]), -len(str(d))))
    out = []
    for dims, names in groups.items():
        sub = ds[names]
        frame = sub.to_dataframe().reset_index()
        coords = [str(c) for c in sub.coords if c not in dims and set(sub[c].dims) <= set(dims)]
        frame = frame[[*dims, *coords, *names]]
        meta: dict[str, dict[str, str]] = {}
        for col in [*dims, *coords, *names]:
            a = ds[col].attrs if col in ds.variables else {}
            meta[COORD_COLUMNS.get(str(col), str(col))] = {
                "units": str(a.get("units", "1")),
                "long_name": str(a.get("long_name", col if col in ds.variables else f"index along {col}")),
            }
        frame = frame.rename(columns={k: v for k, v in COORD_COLUMNS.items() if k in frame.columns})
        out.append((stem if dims == main else f"{stem}_{dims[-1]}", frame, meta))
    return out


def _write_parquet(frame: pd.DataFrame, meta: dict[str, dict[str, str]], path: Path) -> None:
    import pyarrow as pa
    import pyarrow.parquet as pq

    table = pa.Table.from_pandas(frame, preserve_index=False)
    fields = [
        f.with_metadata({b"units": meta[f.name]["units"].encode(), b"long_name": meta[f.name]["long_name"].encode()})
        for f in table.schema
    ]
    pq.write_table(table.cast(pa.schema(fields, metadata=table.schema.metadata)), path)


def _existing_units(folder: Path) -> dict:
    """units.json already in ``folder`` (an export in the other format), or {}."""
    try:
        data = json.loads((folder / "units.json").read_text())
    except (OSError, ValueError):
        return {}
    return data if isinstance(data, dict) else {}


def export_run(run_dir: str | Path, fmt: str = "csv", out: str | Path | None = None) -> list[Path]:
    """Export a run folder's timeseries.nc (and fields.nc) as CSV or Parquet tables.

    Parameters
    ----------
    run_dir
        A folder written by ``chuteline simulate`` (or :meth:`SimulationResult.save`).
    fmt
        ``csv`` or ``parquet``.
    out
        Folder for the tables and units.json; default ``run_dir`` itself.

    Returns
    -------
    list of Path
        The files written.
    """
    if fmt not in FORMATS:
        raise ChutelineError(f"--format {fmt!r}: choose one of {', '.join(FORMATS)}")
    src = Path(run_dir)
    ts_path = src / "timeseries.nc"
    if not ts_path.is_file():
        raise ChutelineError(f"{run_dir}: no timeseries.nc there (not a run folder)")
    sources = {"timeseries": ts_path}
    if (src / "fields.nc").is_file():
        sources["fields"] = src / "fields.nc"
    target = Path(out) if out is not None else src
    units: dict[str, dict[str, dict[str, str]]] = {}
    names = []
    with OutputFiles(target) as tmp:  # beside the run's own files: added, each replaced whole
        for stem, path in sources.items():
            try:
                ds = read_netcdf(path)
            except (OSError, ValueError) as e:
                raise ChutelineError(f"{path}: cannot be read ({e})") from None
            for table_stem, frame, meta in dataset_tables(ds, stem):
                name = f"{table_stem}.{fmt}"
                if fmt == "csv":
                    frame.to_csv(tmp / name, index=False)
                else:
                    _write_parquet(frame, meta, tmp / name)
                units[name] = meta
                names.append(name)
        (tmp / "units.json").write_text(json.dumps({**_existing_units(target), **units}, indent=1) + "\n")
    return [target / n for n in [*names, "units.json"]]


__all__ = ["FORMATS", "dataset_tables", "export_run"]
