"""Start-up of the ``chuteline`` command: wall and CPU seconds of whole processes, warm.

Run: ``python benchmarks/bench_cli.py [--repeats 5]``. Each command is run once to warm up
(Python's bytecode caches, numba's disk cache of the kernels), then ``--repeats`` times; the
table gives the median wall time, the median CPU time of the process (user + system, from
``getrusage(RUSAGE_CHILDREN)``) and the target. The floor lines are the interpreter alone and
the command-line libraries alone (typer and rich), which any command of this kind pays.

On a machine shared with other jobs the wall time is the CPU time stretched by the load (the
load average is printed before and after); the CPU time is the steadier figure of the two.
"""

from __future__ import annotations

import argparse
import os
import platform
import resource
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from _machine import cpu_model


def chuteline_command() -> list[str]:
    """The ``chuteline`` console script beside this interpreter, else ``python -m chuteline``."""
    script = Path(sys.executable).parent / "chuteline"
    return [str(script)] if script.is_file() else [sys.executable, "-m", "chuteline"]


def run_once(argv: list[str]) -> tuple[float, float]:
    """(wall s, CPU s) of one process; its output is discarded, a failure raises."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.perf_counter()
    proc = subprocess.run(argv, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    wall = time.perf_counter() - t0
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    if proc.returncode != 0:
        raise SystemExit(f"{' '.join(argv)} failed ({proc.returncode}): {proc.stderr.strip()[-500:]}")
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    return wall, cpu


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=5, help="timed runs per command (after one warm-up)")
    args = ap.parse_args()
    exe = chuteline_command()
    out = Path(tempfile.mkdtemp(prefix="bench-cli-"))
    sim = [*exe, "simulate", "paper-tapes6", "--model", "reduced", "--out", str(out / "run"), "--overwrite"]
    cases = [
        ("python -c pass (interpreter)", [sys.executable, "-c", "pass"], None),
        ("python -c 'import typer, rich.console'", [sys.executable, "-c", "import typer, rich.console"], None),
        ("chuteline --help", [*exe, "--help"], 0.5),
        ("chuteline simulate paper-tapes6 --model reduced --out DIR", sim, 1.0),
        ("  the same, --no-plots", [*sim, "--no-plots"], 1.0),
    ]
    load0 = os.getloadavg()
    rows = []
    try:
        for label, argv, target in cases:
            run_once(argv)  # warm-up
            walls, cpus = zip(*(run_once(argv) for _ in range(args.repeats)), strict=True)
            rows.append((label, statistics.median(walls), statistics.median(cpus), target))
    finally:
        shutil.rmtree(out, ignore_errors=True)
    load1 = os.getloadavg()

    print(f"machine: {cpu_model()}, {os.cpu_count()} CPUs; python {platform.python_version()}")
    print(
        f"load average (1, 5, 15 min): before {load0[0]:.2f} {load0[1]:.2f} {load0[2]:.2f}, "
        f"after {load1[0]:.2f} {load1[1]:.2f} {load1[2]:.2f}"
    )
    print(f"median of {args.repeats} runs after one warm-up\n")
    print("| command | wall s | CPU s | target wall s | met |")
    print("|---|---|---|---|---|")
    for label, wall, cpu, target in rows:
        met = "" if target is None else ("yes" if wall <= target else "no")
        print(f"| {label} | {wall:.2f} | {cpu:.2f} | {'' if target is None else f'{target:.1f}'} | {met} |")


if __name__ == "__main__":
    main()
