"""CLI functions of ``chuteline sweep`` and ``chuteline calibrate`` (registered by chuteline.cli).

They are plain typer-annotated functions; this module also has its own small ``app`` so that
``python -m chuteline.sweep.cli sweep ...`` works on its own. User errors print one line on
stderr and exit with code 2; a sweep that lost cases (workers gone) exits with code 1.
"""

from __future__ import annotations

import sys
from pathlib import Path
from typing import Annotated

import typer
from rich.markup import escape
from rich.table import Table

from chuteline.errors import ChutelineError, one_line
from chuteline.prints.console import err as err_console
from chuteline.prints.console import out as console
from chuteline.prints.console import print_table, progress_console


def _fail(msg: str) -> None:
    print(f"error: {one_line(msg)}", file=sys.stderr)
    raise typer.Exit(2)


def _percentile_table(stats: dict) -> Table:
    grid = " (grid points, not a probability)" if stats.get("mode") == "grid" else ""
    table = Table(title=f"percentiles over the extracted cases{grid}")
    keys = ("P1", "P5", "P50", "P95", "P99", "mean", "std")
    for col in ("quantity", "n", *keys):
        table.add_column(col, justify="left" if col == "quantity" else "right")
    for row in stats.get("percentiles", {}).values():
        vals = ["-" if row[k] is None else f"{row[k]:.4g}" for k in keys]
        table.add_row(escape(f"{row['label']} [{row['unit']}]"), str(row["n"]), *vals)
    return table


def _grid_table(rows: list[dict]) -> Table:
    table = Table(title="per grid point (Monte Carlo draws at each)")
    grid = [k for k in rows[0] if k not in _GRID_STATS]
    cols = [*grid, "n ok", "stagnated", "P(stagnation) [95 % interval]", "snatch P50 [N]", "snatch P99 [N]",
            "t_extract P50 [s]"]  # fmt: skip
    for col in cols:
        table.add_column(escape(col), justify="right")

    def num(v: float | None, fmt: str) -> str:
        return "-" if v is None or v != v else format(v, fmt)

    for r in rows:
        p = "-" if r["p_stagnation"] is None else (
            f"{100 * r['p_stagnation']:.1f} % [{100 * r['p_stagnation_ci95_low']:.1f}, "
            f"{100 * r['p_stagnation_ci95_high']:.1f}]"
        )  # fmt: skip
        table.add_row(
            *[escape(str(r[g])) for g in grid], str(r["n_ok"]), str(r["n_stagnated"]), escape(p),
            num(r["snatch_load_N_P50"], ".0f"), num(r["snatch_load_N_P99"], ".0f"),
            num(r["extraction_time_s_P50"], ".4f"),
        )  # fmt: skip
    return table


_GRID_STATS = {
    "n", "n_ok", "n_stagnated", "p_stagnation", "p_stagnation_ci95_low", "p_stagnation_ci95_high",
    "snatch_load_N_P50", "snatch_load_N_P95", "snatch_load_N_P99", "extraction_time_s_P50", "extraction_time_s_P95",
}  # fmt: skip


def sweep_cmd(
    spec: Annotated[Path, typer.Argument(help="sweep spec (YAML)")],
    out: Annotated[Path, typer.Option("--out", help="sweep folder (a rerun resumes it)")],
    scheduler: Annotated[
        str | None, typer.Option("--scheduler", help="address of a running Dask scheduler, tcp://host:port")
    ] = None,
    workers: Annotated[
        int | None, typer.Option("--workers", help="local cluster: worker processes (default: CPU count)")
    ] = None,
    batch_size: Annotated[int | None, typer.Option("--batch-size", help="cases per Dask task (default: auto)")] = None,
    retry_failed: Annotated[
        bool, typer.Option("--retry-failed", help="rerun cases that finished with an error")
    ] = False,
    set_: Annotated[
        list[str] | None,
        typer.Option("--set", help="override a base parameter: dotted.path=value (YAML value); repeatable"),
    ] = None,
    overwrite: Annotated[
        bool, typer.Option("--overwrite", help="discard the folder's earlier sweep (another spec) and start afresh")
    ] = False,
    case_timeout: Annotated[
        float, typer.Option("--case-timeout", help="per-case time limit, s: a slower case is recorded as an error")
    ] = 600.0,
    executor: Annotated[
        str,
        typer.Option(
            "--executor",
            help="dask: Dask tasks (local cluster or --scheduler); local: a process pool on this machine, "
            "no Dask (starts faster; no per-case time limit)",
        ),
    ] = "dask",
) -> None:
    """Grid or Monte Carlo sweep on Dask: results.parquet, percentiles, histograms (resumable)."""
    from chuteline.sweep.runner import run_sweep

    try:
        o = run_sweep(
            spec,
            out,
            scheduler=scheduler,
            n_workers=workers,
            batch_size=batch_size,
            retry_failed=retry_failed,
            sets=set_ or [],
            console=progress_console,
            overwrite=overwrite,
            case_timeout_s=case_timeout,
            executor=executor,
        )
    except ChutelineError as e:
        _fail(str(e))
    st = o.stats.get("stagnation", {})
    console.print(
        f"{o.n_cases} cases: {o.n_ok} ok, {o.n_error} error, {o.n_lost} lost; "
        f"{o.n_reused} reused from earlier runs, {o.n_run} run"
        + (f" on {o.n_workers_ran} of {o.n_workers} workers, batch {o.batch_size}" if o.n_run else "")
        + f", {o.wall_s:.1f} s"
    )
    if st.get("n_ok"):
        lo, hi = st["ci95"]
        console.print(
            f"stagnation: {st['n_stagnated']} of {st['n_ok']} = {100 * st['probability']:.2f} % "
            f"(95 % interval {100 * lo:.2f} to {100 * hi:.2f} %)"
        )
    if o.stats.get("percentiles"):
        print_table(_percentile_table(o.stats))
    if o.stats.get("by_grid_point"):
        print_table(_grid_table(o.stats["by_grid_point"]))
    from chuteline.prints.sweep import sensitivity_table

    sens = sensitivity_table(o.stats)
    if sens is not None:
        print_table(sens)
    for line in o.errors[:10]:
        err_console.print(f"[red]{escape(line)}[/red]", highlight=False)
    if len(o.errors) > 10:
        err_console.print(f"... and {len(o.errors) - 10} more (results.parquet, column error)")
    console.print(f"wrote {out}/results.parquet, percentiles.csv, stats.json, response.csv, figures (*.png)")
    if not o.complete:
        err_console.print(f"{o.n_lost} cases lost with their workers: rerun the same command to run them")
        raise typer.Exit(1)


def calibrate_cmd(
    spec: Annotated[Path, typer.Argument(help="calibration spec (YAML)")],
    out: Annotated[Path, typer.Option("--out", help="output folder")] = Path("calibration-out"),
    overwrite: Annotated[bool, typer.Option("--overwrite", help="replace an earlier output in --out (whole)")] = False,
    workers: Annotated[
        int | None,
        typer.Option(
            "--workers", help="processes for a Jacobian's runs on a model without dense output (default: every core)"
        ),
    ] = None,
) -> None:
    """Fit unknown parameters to scalar targets and/or a tension trace; write the calibrated config."""
    from chuteline.calibration import calibrate, calibrated_yaml, load_calibration_spec, plot_trace_fit
    from chuteline.io import OutputDir
    from chuteline.resources import check_workers

    try:
        check_workers(workers)
        s = load_calibration_spec(spec)
        import json

        with OutputDir(out, overwrite=overwrite, what="calibrate") as tmp:
            r = calibrate(s, spec.resolve().parent, log=lambda m: progress_console.print(escape(m), highlight=False),
                          workers=workers)  # fmt: skip
            (tmp / "calibrated.yaml").write_text(calibrated_yaml(r, str(spec)))
            (tmp / "calibration.json").write_text(json.dumps(r.to_dict(), indent=2))
            plot_trace_fit(r, tmp / "trace_fit.png")
    except ChutelineError as e:
        _fail(str(e))
    t = Table(title=f"fitted parameters ({r.nfev} model runs, {r.wall_s:.1f} s)")
    for col in ("parameter", "initial", "fitted", "1 sigma", "note"):
        t.add_column(col, justify="left" if col in ("parameter", "note") else "right")
    for i, n in enumerate(r.names):
        note = []
        if r.at_bound[i]:
            note.append("at a bound: sigma not reliable")
        if not r.identified[i]:
            note.append("not identified by the targets")
        t.add_row(escape(n), f"{r.initial[i]:.6g}", f"{r.values[i]:.6g}", f"{r.sigmas[i]:.2g}", "; ".join(note))
    print_table(t)
    if r.residual_variance is None:
        console.print("uncertainties from the targets' sigmas only (as many residuals as parameters)")
    else:
        console.print(f"residual variance s^2 = {r.residual_variance:.3g} (uncertainties scaled by it)")
    if len(r.names) > 1:
        pairs = [
            f"{r.names[i]} / {r.names[j]}: {r.correlation[i, j]:+.2f}"
            for i in range(len(r.names))
            for j in range(i + 1, len(r.names))
        ]
        console.print(escape("correlations: " + ", ".join(pairs)))
    if r.scalar_residuals:
        rt = Table(title="scalar targets")
        for col in ("target", "value", "sigma", "model", "residual", "residual / sigma"):
            rt.add_column(col, justify="left" if col == "target" else "right")
        for row in r.scalar_residuals:
            m = "-" if row["model"] is None else f"{row['model']:.5g}"
            d = "-" if row["residual"] is None else f"{row['residual']:+.4g}"
            z = "-" if row["normalised"] is None else f"{row['normalised']:+.2f}"
            rt.add_row(escape(row["target"]), f"{row['value']:.5g}", f"{row['sigma']:.3g}", m, d, z)
        print_table(rt)
    if r.trace_stats:
        ts = r.trace_stats
        console.print(
            f"trace: {ts['n_samples']} samples, rms residual {ts['rms_residual_N']:.1f} N "
            f"(initial {ts['initial_rms_residual_N']:.1f} N), mean {ts['mean_residual_N']:+.1f} N, "
            f"largest {ts['max_abs_residual_N']:.1f} N"
        )
    if not r.success:
        err_console.print(f"[yellow]least_squares: {escape(r.message)}[/yellow]")
    console.print(f"wrote {out}/calibrated.yaml, calibration.json" + (", trace_fit.png" if r.trace else ""))


app = typer.Typer(add_completion=False, pretty_exceptions_enable=False, no_args_is_help=True)
app.command("sweep")(sweep_cmd)
app.command("calibrate")(calibrate_cmd)

if __name__ == "__main__":  # pragma: no cover
    app()
