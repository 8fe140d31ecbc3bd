"""The demo (the README's main job): the paper presets through every model, with a summary."""

from __future__ import annotations

from pathlib import Path

from rich.console import Console
from rich.table import Table

from chuteline.config import load_config
from chuteline.io import OutputDir, write_result_files
from chuteline.models import available_models, simulate
from chuteline.prints.console import print_table
from chuteline.results import SimulationResult

DEMO_PRESETS = ("paper-notape", "paper-tapes6")


def _fmt(v: float | None, d: int) -> str:
    return "-" if v is None else f"{v:.{d}f}"


def run_demo(out: str | Path, console: Console | None = None, overwrite: bool = False) -> list[SimulationResult]:
    """Run each demo preset with each model; write ``out/<preset>-<model>/`` and ``out/summary.md``.

    ``out`` is written whole (:class:`~chuteline.io.OutputDir`); an earlier demo there needs
    ``overwrite``.
    """
    console = console or Console()
    results: list[SimulationResult] = []
    table = Table(title="chuteline demo")
    cols = [
        "preset",
        "model",
        "t_extract [s]",
        "dv [m/s]",
        "snatch [N]",
        "peak inflation [N]",
        "tapes",
        "stagnated",
    ]
    for c in cols:
        table.add_column(c)
    lines = ["# chuteline demo", "", "| " + " | ".join(cols) + " |", "|" + "---|" * len(cols)]
    with OutputDir(out, overwrite=overwrite, what="demo") as tmp:
        for preset in DEMO_PRESETS:
            cfg = load_config(preset)
            for model in available_models():
                with console.status(f"{preset}: {model} model"):
                    r = simulate(cfg, model)
                folder = tmp / f"{preset}-{model}"
                folder.mkdir()
                write_result_files(r, folder)
                s = r.summary
                row = [
                    preset,
                    model,
                    _fmt(s.extraction_time_s, 4),
                    _fmt(s.straightening_dv_m_s, 2),
                    _fmt(s.snatch_load_N, 0),
                    _fmt(s.peak_inflation_tension_N, 0),
                    f"{s.tapes_broken}/{s.tapes_total}",
                    "yes" if s.stagnated else "no",
                ]
                table.add_row(*row)
                lines.append("| " + " | ".join(row) + " |")
                results.append(r)
        lines += ["", "Each folder holds summary.json, timeseries.nc (fields.nc) and figures (PNG)."]
        (tmp / "summary.md").write_text("\n".join(lines) + "\n")
    print_table(table, console)
    console.print(f"wrote {out}/")
    return results
