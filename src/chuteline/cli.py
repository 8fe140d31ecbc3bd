"""Command-line interface: a thin layer over the Python API.

Every user error prints one line on stderr and exits with code 2; nothing is written.
Each command imports what it needs when it runs, so ``chuteline --help`` loads neither numba,
pydantic, xarray, matplotlib, torch nor dask (tests/unit/test_import_laziness.py).
``chuteline --version``; every command takes ``-q/--quiet`` (no tables, no progress: only
warnings, errors and a command's data) and ``-v/--verbose`` (log messages; ``-vv`` debug),
before or after the command's name (:mod:`chuteline.prints.console`).
"""

from __future__ import annotations

import copy
import logging
import sys
import time
from pathlib import Path
from typing import Annotated, Any

import typer
from typer.core import TyperGroup

from chuteline._version import __version__
from chuteline.errors import ChutelineError, one_line
from chuteline.prints import console as out_
from chuteline.prints.console import print_table

log = logging.getLogger("chuteline.cli")

QUIET_HELP = "print only warnings, errors and the command's data (no tables, no progress)"
VERBOSE_HELP = "log what runs, with timings (-vv: debug)"


def _set_quiet(ctx: Any, param: Any, value: bool) -> None:
    if value:
        out_.set_verbosity(-1)


def _set_verbose(ctx: Any, param: Any, value: int) -> None:
    if value and not out_.quiet():
        out_.set_verbosity(value)


class _Commands(TyperGroup):
    """The command group: gives every command (also those added later) -q/--quiet and -v/--verbose."""

    def get_command(self, ctx: Any, cmd_name: str) -> Any:
        cmd = super().get_command(ctx, cmd_name)
        if cmd is not None and not any(p.name == "quiet" for p in cmd.params):
            setters = {"quiet": _set_quiet, "verbose": _set_verbose}
            for p in self.params:  # the group's own options, as typer built them
                if p.name in setters:
                    mine = copy.copy(p)
                    mine.callback, mine.expose_value = setters[p.name], False
                    cmd.params.append(mine)
        return cmd


app = typer.Typer(
    cls=_Commands,
    add_completion=False,
    pretty_exceptions_enable=False,
    no_args_is_help=True,
    help="chuteline: parachute suspension-line deployment with binding tapes.",
)
console = out_.out  # tables and "wrote ..." lines (stdout; silent with -q)
err_console = out_.progress_console  # progress bars and status lines (stderr; silent with -q)


def _show_version(value: bool) -> None:
    if value:
        print(f"chuteline {__version__}")
        raise typer.Exit()


@app.callback()
def _options(
    version: Annotated[
        bool, typer.Option("--version", callback=_show_version, is_eager=True, help="print the version and exit")
    ] = False,
    quiet: Annotated[bool, typer.Option("-q", "--quiet", help=QUIET_HELP)] = False,
    verbose: Annotated[int, typer.Option("-v", "--verbose", count=True, help=VERBOSE_HELP)] = 0,
) -> None:
    """chuteline: parachute suspension-line deployment with binding tapes."""
    out_.set_verbosity(-1 if quiet else verbose)


SetOpt = Annotated[
    list[str] | None,
    typer.Option("--set", help="override a parameter: dotted.path=value (YAML value); repeatable"),
]


OverwriteOpt = Annotated[bool, typer.Option("--overwrite", help="replace an earlier output in --out (as a whole)")]
WorkersOpt = Annotated[
    int | None, typer.Option("--workers", help="processes that run the model (default: every core; 1: this one)")
]


def _fail(msg: str) -> None:
    print(f"error: {one_line(msg)}", file=sys.stderr)
    raise typer.Exit(2)


@app.command()
def presets() -> None:
    """List the presets shipped with chuteline."""
    from chuteline.config import preset_names, preset_text

    for name in preset_names():
        first = preset_text(name).splitlines()[0].lstrip("# ").strip()
        console.print(f"[bold]{name}[/bold]  {first.split(':', 1)[-1].strip()}")


@app.command()
def show(
    source: Annotated[
        str, typer.Argument(help="preset name, YAML file, a run's summary.json or folder, a study's cases/<id>.json")
    ],
    set_: SetOpt = None,
    sources: Annotated[
        bool,
        typer.Option("--sources", help="say beside each value where it came from: preset, file, --set, built-in"),
    ] = False,
) -> None:
    """Print a configuration as YAML with every key, and the note written beside each value."""
    from chuteline.config import load_config_sources
    from chuteline.reference import config_yaml, value_notes

    try:
        cfg, origins = load_config_sources(source, set_ or [])
    except ChutelineError as e:
        _fail(str(e))
    header = f"{source}, resolved: every parameter (chuteline params {source} describes each one)"
    if sources:
        header += "\nbeside each value: where it came from, and the note written there"
    print(config_yaml(cfg, origins if sources else None, value_notes(origins), header=header), end="")


@app.command()
def params(
    source: Annotated[
        str | None, typer.Argument(help="preset name, YAML file or summary.json whose values to show")
    ] = None,
    set_: SetOpt = None,
    markdown: Annotated[
        bool, typer.Option("--markdown", help="print Markdown (without SOURCE: docs/PARAMETERS.md)")
    ] = False,
) -> None:
    """The parameter reference: every key, unit, allowed range, default and its source."""
    from chuteline.config import load_config_sources
    from chuteline.prints.params import params_table, params_text
    from chuteline.reference import flat_values, parameters_markdown

    values = origins = None
    if source is not None:
        try:
            cfg, origins = load_config_sources(source, set_ or [])
        except ChutelineError as e:
            _fail(str(e))
        values = flat_values(cfg)
    elif set_:
        _fail("--set: name the preset or file to apply it to (chuteline params PRESET_OR_FILE --set ...)")
    title = f"Parameters of {source}" if source else "Parameters"
    if markdown:
        print(parameters_markdown(values, origins, title=title), end="")
    elif console.is_terminal and console.width >= 120:
        console.print(params_table(values, origins, title=title))
    else:  # piped, or too narrow for the table
        print(params_text(values, origins), end="")


@app.command()
def simulate(
    source: Annotated[str, typer.Argument(help="preset name, YAML file, or a run's summary.json")],
    out: Annotated[Path, typer.Option("--out", help="output folder")],
    model: Annotated[
        str | None,
        typer.Option(
            "--model",
            help="reduced, lumped, or auto (the lumped model where the reduced one is outside its domain, "
            "docs/REDUCED_MODEL.md; default: the model a summary.json or cases/<id>.json names, else reduced)",
        ),
    ] = None,
    set_: SetOpt = None,
    plots: Annotated[bool, typer.Option(help="write figures")] = True,
    overwrite: OverwriteOpt = False,
) -> None:
    """Simulate one configuration; write summary.json, timeseries.nc (fields.nc) and figures.

    A run's summary.json (or a study's cases/<id>.json) replays that run: same configuration,
    same model, unless --model or --set say otherwise.
    """
    from chuteline.config import check_source_name, load_config
    from chuteline.io import OutputDir, recorded_model, write_result_files
    from chuteline.models import check_model_name
    from chuteline.models import simulate as run_model
    from chuteline.prints import summary_table
    from chuteline.results import warn

    try:
        source = check_source_name(source)
        if Path(source).is_dir() and (Path(source) / "summary.json").is_file():
            source = str(Path(source) / "summary.json")  # a run folder replays its run
        model = model or recorded_model(source) or "reduced"
        check_model_name(model)
        cfg = load_config(source, set_ or [])
        with OutputDir(out, overwrite=overwrite, what="simulate") as tmp:
            with err_console.status(f"{cfg.name}: {model} model"):
                t0 = time.perf_counter()
                result = run_model(cfg, model)
                log.info("%s model: %.2f s", model, time.perf_counter() - t0)
            with err_console.status(f"writing {out}/"):
                write_result_files(result, tmp, plots=plots)
    except ChutelineError as e:
        _fail(str(e))
    warn(result.summary.warnings)
    chosen = ", chosen by --model auto" if model == "auto" else ""
    print_table(summary_table(result.summary, title=f"{cfg.name} ({result.summary.model} model{chosen})"))
    console.print(f"wrote {out}/")


@app.command()
def compare(
    runs: Annotated[list[Path], typer.Argument(help="two or more run folders (from 'chuteline simulate')")],
    out: Annotated[Path, typer.Option("--out", help="output folder")],
    label: Annotated[
        list[str] | None,
        typer.Option("--label", help="a run's name in the table, once per run in order (default: the folder names)"),
    ] = None,
    overwrite: OverwriteOpt = False,
) -> None:
    """Runs side by side (any models): compare.csv, compare.md and the tensions overlaid."""
    from chuteline.compare import compare_runs, write_comparison
    from chuteline.io import check_target
    from chuteline.prints.compare import compare_table

    try:
        check_target(out)
        comp = compare_runs(runs, labels=label)
        write_comparison(comp, out, overwrite=overwrite)
    except ChutelineError as e:
        _fail(str(e))
    print_table(compare_table(comp))
    console.print(f"wrote {out}/compare.csv, compare.md, compare_tension.png")


@app.command()
def demo(
    out: Annotated[Path, typer.Option("--out", help="output folder")] = Path("demo-out"),
    overwrite: OverwriteOpt = False,
) -> None:
    """The main job: simulate the paper presets, write summaries, plots and a summary table."""
    from chuteline.demo import run_demo

    try:
        run_demo(out, console, overwrite=overwrite)
    except ChutelineError as e:
        _fail(str(e))


@app.command()
def study(
    name: Annotated[str, typer.Argument(help="tape-count, tape-position, tape-strength or particles")],
    out: Annotated[Path, typer.Option("--out", help="output folder")],
    model: Annotated[str, typer.Option("--model", help="reduced or lumped")] = "reduced",
    base: Annotated[str, typer.Option("--base", help="preset or file the cases start from")] = "paper-tapes6",
    set_: SetOpt = None,
    overwrite: OverwriteOpt = False,
    workers: WorkersOpt = None,
) -> None:
    """Run one of the paper's studies; write table.csv/.parquet, findings.json, cases/ and figures."""
    from chuteline.io import OutputDir
    from chuteline.models import check_model_name
    from chuteline.prints.study import study_table
    from chuteline.resources import check_workers
    from chuteline.studies import STUDIES, write_study

    if name not in STUDIES:
        _fail(f"study: unknown study {name!r}; choose one of {', '.join(STUDIES)}")
    try:
        check_model_name(model, auto=False)
        check_workers(workers)
        with OutputDir(out, overwrite=overwrite, what=f"study {name}") as tmp:
            res = STUDIES[name](base=base, model=model, overrides=set_ or [], console=err_console, workers=workers)
            write_study(res, tmp)
    except ChutelineError as e:
        _fail(str(e))
    print_table(study_table(res))
    console.print(f"wrote {out}/")


@app.command()
def report(
    out: Annotated[Path, typer.Option("--out", help="output folder (docs/)")] = Path("docs"),
    model: Annotated[list[str] | None, typer.Option("--model", help="models to include (default: all)")] = None,
) -> None:
    """Write REPRODUCTION.md: the paper's tables and figures beside ours, with figures."""
    from chuteline.models import check_model_name
    from chuteline.report import build_report

    try:
        for m in model or []:
            check_model_name(m, auto=False)
        path = build_report(out, err_console, models=model or None)
    except ChutelineError as e:
        _fail(str(e))
    console.print(f"wrote {path}")


# the surrogate's commands (torch is imported only when one runs)
from chuteline.surrogate.cli import evaluate_cmd, field_cmd, query_cmd, train_cmd  # noqa: E402

app.command("train", help="Train the surrogate on solver fields (resumable, seeded).")(train_cmd)
app.command("query", help="Ask a trained surrogate for alpha, tension_N and v_y at (t, s).")(query_cmd)
app.command("evaluate", help="Held-out accuracy of a surrogate (the paper's Table 4 metrics).")(evaluate_cmd)
app.command("field", help="Write a surrogate's field T(t, s), alpha, v_y to netCDF.")(field_cmd)

# sweeps, Monte Carlo and calibration (dask is imported only when a sweep runs)
from chuteline.sweep.cli import calibrate_cmd, sweep_cmd  # noqa: E402

app.command("sweep", help="Grid or Monte Carlo sweep on Dask; Parquet table, percentiles, histograms.")(sweep_cmd)
app.command("calibrate", help="Fit unknown parameters to scalar targets or a tension trace.")(calibrate_cmd)


@app.command()
def optimize(
    spec: Annotated[Path, typer.Argument(help="optimisation spec (YAML)")],
    out: Annotated[Path, typer.Option("--out", help="output folder")] = Path("optimize-out"),
    overwrite: OverwriteOpt = False,
    workers: WorkersOpt = None,
) -> None:
    """Tape layout (and strength): lowest straightening tension, full extraction, robust; verified."""
    from rich.table import Table

    from chuteline.io import OutputDir
    from chuteline.optimize import load_optimize_spec, result_rows, write_optimize
    from chuteline.optimize import optimize as run_optimize
    from chuteline.resources import check_workers

    try:
        check_workers(workers)
        sp = load_optimize_spec(spec)
        with OutputDir(out, overwrite=overwrite, what="optimize") as tmp:
            res = run_optimize(sp, console=err_console, workers=workers)
            write_optimize(res, tmp)
    except ChutelineError as e:
        _fail(str(e))
    s = res.search
    head, rows = result_rows(res)  # one row per design; printed transposed to fit a terminal
    table = Table(title=f"design search ({s.model} search, {sp.verify_model} verification)")
    table.add_column(head[0])
    for r in rows:
        table.add_column(r[0])
    for i, h in enumerate(head[1:], start=1):
        table.add_row(h, *(r[i] for r in rows))
    print_table(table)
    gain, gain_max = res.improvement_over_evenly_spaced_pct, res.improvement_max_tension_pct
    console.print(
        f"search: {s.evaluations} evaluations ({s.infeasible} not fully extracting on the reduced model), "
        f"{len(res.candidates)} verified; improvement over G1: snatch {gain:+.1f} %, max tension {gain_max:+.1f} %"
        if gain is not None and gain_max is not None
        else f"search: {s.evaluations} evaluations; improvement over G1: not available"
    )
    for w in res.warnings:
        print(f"warning: {w}", file=sys.stderr)
    console.print(f"wrote {out}/")


@app.command()
def export(
    run_dir: Annotated[Path, typer.Argument(help="a run folder (from 'chuteline simulate')")],
    fmt: Annotated[str, typer.Option("--format", help="csv or parquet")] = "csv",
    out: Annotated[Path | None, typer.Option("--out", help="output folder (default: the run folder)")] = None,
) -> None:
    """Time series and field as CSV or Parquet tables (units in the names and in units.json)."""
    from chuteline.export import export_run

    try:
        with err_console.status(f"exporting {run_dir} as {fmt}"):
            files = export_run(run_dir, fmt, out)
    except ChutelineError as e:
        _fail(str(e))
    console.print(f"wrote {', '.join(str(f) for f in files)}", markup=False, highlight=False)


#: Commands that never use dask. The ``chuteline`` command runs them as if dask were not
#: installed (the core install, without the ``sweep`` extra): xarray otherwise imports
#: dask.array when it builds a Dataset and distributed when it writes netCDF, only to ask
#: whether the data are dask arrays, which is about a second of start-up (docs/PERFORMANCE.md).
NO_DASK_COMMANDS = frozenset({"simulate"})


def _command_name(argv: list[str]) -> str | None:
    """The command's name in ``argv`` (the group's own options take no values)."""
    return next((a for a in argv if not a.startswith("-")), None)


def main() -> None:
    """Entry point of the ``chuteline`` command."""
    if _command_name(sys.argv[1:]) in NO_DASK_COMMANDS and "dask" not in sys.modules:
        sys.modules["dask"] = None  # type: ignore[assignment]  # `import dask` raises ImportError
    app()


if __name__ == "__main__":  # pragma: no cover
    main()
