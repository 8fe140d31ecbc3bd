"""Command-line entry points of the surrogate, as plain typer-annotated functions.

Registered on the main app (``chuteline.cli``) as::

    app.command("train")(train_cmd)
    app.command("query")(query_cmd)
    app.command("evaluate")(evaluate_cmd)

Each prints one line ``error: ...`` on stderr and exits with code 2 on a user error
(:class:`~chuteline.errors.ChutelineError`), like the rest of the CLI.
"""

from __future__ import annotations

import json
import sys
import warnings
from pathlib import Path
from typing import Annotated, Any

import typer

from chuteline.errors import ChutelineError, one_line
from chuteline.prints.console import say

# Arguments and options that several commands share.
ModelDirArg = Annotated[str, typer.Argument(help="model directory, or the name of a shipped model (cpu)")]
ConfigOpt = Annotated[str, typer.Option("--config", help="preset name, YAML file or summary.json")]
SetOpt = Annotated[list[str] | None, typer.Option("--set", help="override a parameter: dotted.path=value")]
ExtrapolationOpt = Annotated[bool, typer.Option(help="answer outside the trained range (with a warning)")]
CorrectionOpt = Annotated[
    bool, typer.Option(help="apply the paper's max() correction of eq. 18 (off: see docs/SURROGATE.md)")
]


def _fail(msg: str) -> None:
    print(f"error: {one_line(msg)}", file=sys.stderr)
    raise typer.Exit(2)


def _check_training_options(**opts: Any) -> None:
    """Every training option in range, before any data is generated (one-line errors)."""
    import math
    import os

    def bad(name: str, value: Any, allowed: str) -> None:
        raise ChutelineError(f"--{name.replace('_', '-')} = {value}: allowed {allowed}")

    for name in ("steps", "batch_size", "n_configs", "checkpoint_every", "points_per_config"):
        v = opts.get(name)
        if v is not None and not 1 <= v <= 10_000_000:
            bad(name, v, "1 to 10000000")
    lr = opts.get("lr")
    if lr is not None and not (math.isfinite(lr) and 0 < lr <= 1):
        bad("lr", lr, "0 < lr <= 1")
    w = opts.get("physics_weight")
    if w is not None and not (math.isfinite(w) and 0 <= w <= 1e6):
        bad("physics_weight", w, "0 to 1e6")
    n = opts.get("n_nodes")
    if n is not None and not 10 <= n <= 5000:
        bad("n_nodes", n, "10 to 5000")
    tm = opts.get("t_max_s")
    if tm is not None and not (math.isfinite(tm) and 0 < tm <= 100):
        bad("t_max_s", tm, "0 < s <= 100")
    wk = opts.get("workers")
    if wk is not None and not 1 <= wk <= 4 * (os.cpu_count() or 1):
        bad("workers", wk, f"1 to {4 * (os.cpu_count() or 1)} (4 x the CPU count)")
    th = opts.get("threads")
    n_cpu = os.cpu_count() or 1
    if th is not None and not 1 <= th <= 4 * n_cpu:
        bad("threads", th, f"1 to {4 * n_cpu} (4 x the CPU count)")
    if opts.get("seed") is not None and opts["seed"] < 0:
        bad("seed", opts["seed"], ">= 0")


def _finite_points(name: str, values: list[float]) -> None:
    import math

    for v in values:
        if not math.isfinite(v):
            raise ChutelineError(f"--{name} {v}: must be a finite number")


def _need_torch() -> None:
    try:
        import safetensors  # noqa: F401
        import torch  # noqa: F401
    except ImportError:
        _fail("the surrogate needs torch and safetensors: pip install 'chuteline[surrogate]'")


def _warnings_to_stderr(ask: Any) -> Any:
    """Call ``ask()`` and print each warning it raised (extrapolation) as one stderr line."""
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        answer = ask()
    for w in caught:
        print(f"warning: {w.message}", file=sys.stderr)
    return answer


def _starting(progress: bool) -> Any:
    """A bar on a terminal from the first second, while torch and the solvers load (seconds),
    gone when the data's bar takes over (transient: an error stays one line)."""
    from rich.progress import BarColumn, Progress, TextColumn, TimeElapsedColumn

    from chuteline.prints.console import progress_console, quiet

    bar = Progress(
        TextColumn("[bold]loading torch and the solvers"),
        BarColumn(),
        TimeElapsedColumn(),
        console=progress_console,
        transient=True,
        disable=quiet() or not progress or not progress_console.is_terminal,
    )
    bar.add_task("start", total=None)
    bar.start()
    return bar


def train_cmd(
    arch: Annotated[str, typer.Option("--arch", help="architecture preset: cpu, cpu-fast, paper-a or paper-b")] = "cpu",
    out: Annotated[Path, typer.Option("--out", help="model directory (weights, model.json, checkpoints, data)")] = Path(
        "surrogate-model"
    ),
    steps: Annotated[int | None, typer.Option(help="optimiser steps (default: the preset's)")] = None,
    batch_size: Annotated[int | None, typer.Option(help="points per batch")] = None,
    lr: Annotated[float | None, typer.Option(help="peak learning rate")] = None,
    seed: Annotated[int, typer.Option(help="seed of weights, batches and data")] = 0,
    features: Annotated[
        str | None, typer.Option(help="tape features: design, events, events+stretch or events+state (paper-a: none)")
    ] = None,
    events_from: Annotated[
        str | None,
        typer.Option(
            "--events-from",
            help="event times of the features (events+state only for the last two): reduced (the reduced "
            "model's; default), event-model (the lumped model's, predicted from the reduced run) or lumped "
            "(the solver's own: the model can be evaluated, not queried on a new layout)",
        ),
    ] = None,
    physics: Annotated[str, typer.Option(help="physics residual: none, momentum or monotone")] = "none",
    physics_weight: Annotated[float, typer.Option(help="weight of the physics residual")] = 1.0,
    n_configs: Annotated[int | None, typer.Option(help="number of solver configurations (tape models)")] = None,
    threads: Annotated[
        int, typer.Option(help="torch CPU threads (1: on a shared machine 2 threads were 5x slower per step)")
    ] = 1,
    workers: Annotated[
        int | None, typer.Option(help="solver processes for the training data (default: every core)")
    ] = None,
    checkpoint_every: Annotated[int, typer.Option(help="steps between checkpoints")] = 500,
    resume: Annotated[bool, typer.Option(help="continue from OUT/checkpoint when present")] = True,
    progress: Annotated[bool, typer.Option(help="show a progress bar")] = True,
    base: Annotated[
        str | None,
        typer.Option("--base", help="preset or YAML file of the system to train for (default: the preset's data)"),
    ] = None,
    vary: Annotated[
        list[str] | None,
        typer.Option(
            "--vary",
            help="KEY=LO:HI, repeatable: a scalar of the base (payload.mass_kg=80:120) or the tapes "
            "(tapes.positions_m, tapes.break_strength_N, tapes.count); without tape ranges the base's tapes stay fixed",
        ),
    ] = None,
    n_nodes: Annotated[int | None, typer.Option("--n-nodes", help="lumped-model nodes of the training runs")] = None,
    t_max_s: Annotated[float | None, typer.Option("--t-max-s", help="end of the trained time range, s")] = None,
    points_per_config: Annotated[
        int | None, typer.Option("--points-per-config", help="training points drawn per configuration")
    ] = None,
) -> None:
    """Train a surrogate on lumped-model fields (seeded, checkpointed, resumable).

    With --base and --vary it is trained over a design space of your own: every query of it is
    checked against the varied ranges, and refused where a parameter it did not vary differs.
    """
    start = _starting(progress)  # torch and the solvers take seconds to load: show it at once
    try:
        _need_torch()
        from chuteline.surrogate.training import train  # noqa: F401 - loads torch under the bar
    finally:
        start.stop()
    import dataclasses

    from chuteline.io import check_target, folder_lock
    from chuteline.surrogate.loss import LossSpec
    from chuteline.surrogate.training import PRESET_TRAINING, default_data, design_data, train

    try:
        _check_training_options(
            steps=steps, batch_size=batch_size, lr=lr, n_configs=n_configs, threads=threads,
            checkpoint_every=checkpoint_every, physics_weight=physics_weight, seed=seed,
            n_nodes=n_nodes, t_max_s=t_max_s, points_per_config=points_per_config, workers=workers,
        )  # fmt: skip
        if physics not in ("none", "momentum", "monotone"):
            raise ChutelineError(f"--physics {physics!r}: choose one of none, momentum, monotone")
        out = check_target(out)
        if arch not in PRESET_TRAINING:
            raise ChutelineError(f"--arch {arch!r}: choose one of {', '.join(PRESET_TRAINING)}")
        tspec = PRESET_TRAINING[arch]
        upd: dict[str, Any] = {"seed": seed, "threads": threads, "checkpoint_every": checkpoint_every}
        for k, v in (("steps", steps), ("batch_size", batch_size), ("lr", lr)):
            if v is not None:
                upd[k] = v
        tspec = dataclasses.replace(tspec, **upd)
        data = default_data(arch)
        data = dataclasses.replace(data, seed=seed)
        if n_configs:
            data = dataclasses.replace(data, n_configs=n_configs)
        for k, v in (("n_nodes", n_nodes), ("t_max_s", t_max_s), ("points_per_config", points_per_config)):
            if v is not None:
                data = dataclasses.replace(data, **{k: v})
        if base is not None or vary:
            data = design_data(data, base, vary or [], arch)
        with folder_lock(out):
            res = train(
                arch,
                out,
                data=data,
                features=features,
                events_from=events_from,
                train_spec=tspec,
                loss=LossSpec(physics=physics, w_physics=physics_weight),
                resume=resume,
                progress=progress,
                workers=workers,
            )
    except ChutelineError as e:
        _fail(str(e))
    v = res.val
    assert v is not None  # a run to the end (no stop_after here)
    say(
        f"trained {arch} ({res.n_parameters:,} parameters, {res.steps} steps, "
        f"{res.seconds:.0f} s in this run): validation RMS T {v.rms_T_N:.1f} N, "
        f"alpha {v.rms_alpha:.4f}, v_y {v.rms_v_y_m_s:.3f} m/s"
    )
    say(f"wrote {out}/")


def query_cmd(
    model_dir: ModelDirArg,
    config: ConfigOpt,
    t: Annotated[list[float], typer.Option("--t", help="time, s (repeatable; paired with --s)")],
    s: Annotated[list[float], typer.Option("--s", help="arc length, 0 payload .. 1 pilot chute (repeatable)")],
    set_: SetOpt = None,
    allow_extrapolation: ExtrapolationOpt = False,
    correction: CorrectionOpt = False,
) -> None:
    """Print the surrogate's JSON {alpha, tension_N, v_y_m_s} at (t, s) for a configuration."""
    _need_torch()
    from chuteline.config import load_config
    from chuteline.surrogate.query import Surrogate

    try:
        if len(t) != len(s) and len(t) != 1 and len(s) != 1:
            raise ChutelineError(f"--t and --s: {len(t)} times for {len(s)} positions (give as many, or one)")
        _finite_points("t", t)
        _finite_points("s", s)
        cfg = load_config(config, set_ or [])
        sur = Surrogate.load(model_dir)
        p = _warnings_to_stderr(
            lambda: sur.predict(cfg, t, s, correction=correction, allow_extrapolation=allow_extrapolation)
        )
        _finite_answer(p)
    except ChutelineError as e:
        _fail(str(e))
    keys = ("alpha", "tension_N", "v_y_m_s")
    out: dict[str, float | list[float]]
    if p["alpha"].size == 1:
        out = {k: float(p[k].ravel()[0]) for k in keys}
    else:
        out = {k: [float(x) for x in p[k].ravel()] for k in keys}
    print(json.dumps(out))


def _finite_answer(p: Any) -> None:
    """The surrogate's answer must be finite numbers (never print NaN or invalid JSON)."""
    import numpy as np

    for k in ("alpha", "tension_N", "v_y_m_s"):
        v = p[k] if isinstance(p, dict) else p[k].values
        if not np.all(np.isfinite(np.asarray(v, dtype=float))):
            raise ChutelineError(f"the surrogate answered a non-finite {k}: refusing to report it (damaged model?)")


BYTES_PER_FIELD_POINT = 400  # inputs, features, network activations in chunks, 3 outputs


def field_cmd(
    model_dir: ModelDirArg,
    config: ConfigOpt,
    out: Annotated[Path, typer.Option("--out", help="netCDF file to write (dims time, s)")],
    set_: SetOpt = None,
    dt_ms: Annotated[float, typer.Option("--dt-ms", help="time step of the grid, ms (0.01 to 100)")] = 1.0,
    n_s: Annotated[
        int | None, typer.Option("--n-s", help="points along the line, 2 to 10000 (default: the training nodes)")
    ] = None,
    allow_extrapolation: ExtrapolationOpt = False,
    correction: CorrectionOpt = False,
) -> None:
    """Write the surrogate's field T, alpha, v_y on a (t, s) grid to netCDF, laid out as a solver's fields.nc."""
    _need_torch()
    import numpy as np

    from chuteline.config import load_config
    from chuteline.io import atomic_path, check_target, write_netcdf
    from chuteline.resources import check_memory
    from chuteline.surrogate.query import Surrogate

    try:
        check_target(out, folder=False)
        if out.suffix != ".nc":
            raise ChutelineError(f"--out {out}: give a .nc file name")
        if not 0.01 <= dt_ms <= 100.0:
            raise ChutelineError(f"--dt-ms = {dt_ms:g}: must be in [0.01, 100] ms")
        if n_s is not None and not 2 <= n_s <= 10000:
            raise ChutelineError(f"--n-s = {n_s}: must be in [2, 10000]")
        cfg = load_config(config, set_ or [])
        sur = Surrogate.load(model_dir)
        t = np.arange(0.0, sur.t_max_s + 1e-9, dt_ms * 1e-3)
        s = None if n_s is None else np.linspace(0.0, 1.0, n_s)
        n_pts = len(t) * (n_s or int(sur.meta.get("data", {}).get("n_nodes", 0) or 200))
        check_memory(
            f"the field grid ({len(t)} times x {n_s or 'the training'} points)",
            n_pts * BYTES_PER_FIELD_POINT,
            " (a larger --dt-ms or a smaller --n-s)",
        )
        ds = _warnings_to_stderr(
            lambda: sur.field(cfg, t, s, correction=correction, allow_extrapolation=allow_extrapolation)
        )
        _finite_answer(ds)
        with atomic_path(out) as tmp:
            write_netcdf(ds, tmp, config=cfg.to_dict())
    except ChutelineError as e:
        _fail(str(e))
    T = ds["tension_N"].values
    it, js = np.unravel_index(int(np.argmax(T)), T.shape)
    say(
        f"wrote {out}: {T.shape[0]} times x {T.shape[1]} points; largest tension {T[it, js]:.0f} N "
        f"at t = {float(ds['time'][it]):.3f} s, s = {float(ds['s_norm'][js]):.3f}"
    )


def evaluate_cmd(
    model_dir: ModelDirArg,
    out: Annotated[
        Path | None,
        typer.Option(
            "--out",
            help="where evaluation.json goes (default: the model directory; ./evaluation-NAME for a shipped model)",
        ),
    ] = None,
    figure: Annotated[bool, typer.Option(help="write the tension figure")] = True,
    max_configs: Annotated[
        int | None,
        typer.Option(
            "--max-configs",
            help="evaluate a subset: the G1 layout and the first N-1 other held-out configurations",
        ),
    ] = None,
    threads: Annotated[int, typer.Option(help="torch CPU threads of the network's passes")] = 1,
) -> None:
    """Evaluate on the held-out data: Table 4 metrics, RMS field errors, a tension figure."""
    _need_torch()
    from chuteline.io import check_target, folder_lock
    from chuteline.surrogate.evaluate import evaluate
    from chuteline.surrogate.query import pretrained_dir, resolve_model_dir

    try:
        _check_training_options(threads=threads)
        d = resolve_model_dir(model_dir)
        if out is None and (not _writable(d) or d.resolve().parent == pretrained_dir("x").resolve().parent):
            out = Path("evaluation-" + d.name)  # never write into the installed package
        target = check_target(out if out is not None else d)
        with folder_lock(target):
            res = evaluate(d, out, figure=figure, max_configs=max_configs, threads=threads)
    except ChutelineError as e:
        _fail(str(e))
    say(f"held-out configurations evaluated: {res.n_held_out_evaluated} of {res.n_held_out}")
    for key, agg in (("uncorrected", res.uncorrected), ("corrected", res.corrected)):
        say(
            f"{key}: RMS T {agg.rms_T_N_pooled:.1f} N "
            f"({agg.rms_T_pct_of_snatch.mean:.2f} % of snatch), "
            f"alpha {agg.rms_alpha.mean:.4f}, v_y {agg.rms_v_y_m_s.mean:.3f} m/s"
        )
        for m, rel in agg.table4.rows():
            say(f"  {m:34s} " + ("n/a" if rel is None else f"mean {rel.mean:.2f} %  max {rel.max:.2f} %  (n={rel.n})"))
    say(f"wrote {(out or d) / 'evaluation.json'}")


def _writable(p: Path) -> bool:
    import os

    return os.access(p, os.W_OK)
