"""Reduced-model throughput on one core: simulations per second (target >= 200/s on paper-tapes6).

Run: ``python benchmarks/bench_reduced.py``. Prints a table; the paper quotes 154.7 s for its
ODE solution. Each case is timed after a warm-up run (numba JIT compiled and cached).
"""

from __future__ import annotations

import os
import platform
import time

os.environ.setdefault("NUMBA_NUM_THREADS", "1")

from rich.console import Console  # noqa: E402
from rich.table import Table  # noqa: E402

from chuteline import load_config  # noqa: E402
from chuteline.models.reduced import simulate_reduced  # noqa: E402

CASES = [
    ("paper-notape", [], False),
    ("paper-tapes6", [], False),
    ("paper-tapes6", [], True),
    ("paper-tapes6", ["tapes.break_strength_N=3500"], False),
    ("paper-tapes6", ["solver.integrator=scipy"], False),
]


def bench(preset: str, overrides: list[str], record: bool, min_time_s: float = 2.0) -> tuple[float, int]:
    cfg = load_config(preset, overrides)
    simulate_reduced(cfg, record=record)  # warm-up (JIT)
    n, t0 = 0, time.perf_counter()
    while time.perf_counter() - t0 < min_time_s or n < 3:
        simulate_reduced(cfg, record=record)
        n += 1
    return (time.perf_counter() - t0) / n, n


def main() -> None:
    table = Table(title=f"reduced model, one core ({platform.processor() or platform.machine()})")
    for col in ("preset", "overrides", "time series", "ms / run", "runs / s", "vs paper 154.7 s"):
        table.add_column(col)
    for preset, ov, rec in CASES:
        dt, _ = bench(preset, ov, rec)
        table.add_row(
            preset,
            " ".join(ov) or "-",
            "yes" if rec else "no",
            f"{1e3 * dt:.2f}",
            f"{1 / dt:.0f}",
            f"{154.7 / dt:.0f} x",
        )
    Console().print(table)


if __name__ == "__main__":
    main()
