"""Many runs through the public paths: ``simulate_many`` and a sweep on the local executor.

Run: ``python benchmarks/bench_many.py [--reduced 10000] [--lumped 1000] [--workers 1 2]``.
Prints a Markdown table, the machine's CPU and the load average before and after each line.

Each line is one measurement in a fresh Python process, after a warm-up run in it (imports,
numba's disk cache):

- ``simulate_many``: ``chuteline.simulate_many(configs, model, workers=N)`` on the configurations
  of the spec's cases (built beforehand, not timed).
- ``sweep, local executor``: ``run_sweep(spec, out, executor="local", n_workers=N)`` (what
  ``chuteline sweep SPEC --out DIR --executor local --workers N`` runs): the cases, their
  configurations, the runs on a process pool, one JSON shard per case, results.parquet, the
  statistics and the figures. "run s" is the runs and shards, "total s" the whole sweep.

"CPU s" is the process's CPU time (user + system) plus that of its worker processes
(``RUSAGE_CHILDREN``, counted once they have ended), over the timed part; under load the wall
time stretches, the CPU time much less. "scaling" is the 1-worker line's wall time over this
line's, for the same path and model. The reduced model runs examples/sweep_tolerances.yaml
(paper-tapes6 under tolerances); the lumped model the same spec with ``model: lumped``
(122 nodes, the stop rule on).
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from _machine import cpu_model

os.environ.setdefault("NUMBA_NUM_THREADS", "1")

ROOT = Path(__file__).resolve().parents[1]
SPEC = ROOT / "examples" / "sweep_tolerances.yaml"


def _spec(folder: Path, n: int, model: str) -> Path:
    lines = []
    for ln in SPEC.read_text().splitlines():
        if ln.startswith("n_samples:"):
            ln = f"n_samples: {n}"
        elif ln.startswith("model:"):
            ln = f"model: {model}"
        lines.append(ln)
    p = folder / f"spec-{model}-{n}.yaml"
    p.write_text("\n".join(lines) + "\n")
    return p


def _cpu_s() -> float:
    a, b = resource.getrusage(resource.RUSAGE_SELF), resource.getrusage(resource.RUSAGE_CHILDREN)
    return a.ru_utime + a.ru_stime + b.ru_utime + b.ru_stime


def one(path: str, model: str, n: int, workers: int, folder: Path) -> dict:
    """One measurement in this process."""
    import chuteline
    from chuteline.sweep.runner import run_sweep
    from chuteline.sweep.spec import base_mapping, build_cases, case_config, load_spec

    spec = _spec(folder, n, model)
    s = load_spec(spec)
    raw, base = base_mapping(s.base, spec.parent, s.overrides)
    chuteline.simulate(base, model, record=False)  # warm-up: imports and the compiled kernels
    if path == "simulate_many":
        resolved = base.to_dict()
        configs = [case_config(raw, resolved, c.inputs) for c in build_cases(s, raw)]
        t0, c0 = time.perf_counter(), _cpu_s()
        res = chuteline.simulate_many(configs, model, workers=workers, on_error="keep", progress=False)
        wall, cpu = time.perf_counter() - t0, _cpu_s() - c0
        from chuteline.models import RunFailure

        ok = sum(not isinstance(r, RunFailure) for r in res)
        return {"run_s": wall, "total_s": wall, "cpu_s": cpu, "ok": ok}
    t0, c0 = time.perf_counter(), _cpu_s()
    o = run_sweep(spec, folder / "out", executor="local", n_workers=workers)
    wall, cpu = time.perf_counter() - t0, _cpu_s() - c0
    assert o.complete and o.n_run == n, o
    return {"run_s": o.run_s, "total_s": wall, "cpu_s": cpu, "ok": o.n_ok}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--reduced", type=int, default=10_000, help="reduced runs (0: none)")
    ap.add_argument("--lumped", type=int, default=1000, help="lumped runs (0: none)")
    ap.add_argument("--workers", type=int, nargs="+", default=[1, 2])
    ap.add_argument("--paths", nargs="+", default=["sweep", "simulate_many"], choices=["sweep", "simulate_many"])
    ap.add_argument("--one", nargs=5, metavar=("PATH", "MODEL", "N", "WORKERS", "FOLDER"), help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.one:
        path, model, n, w, folder = args.one
        print(json.dumps(one(path, model, int(n), int(w), Path(folder))))
        return
    print(f"machine: {cpu_model()}, {os.cpu_count()} CPUs; python {platform.python_version()}")
    print(f"load average (1, 5, 15 min) at the start: {' '.join(f'{x:.2f}' for x in os.getloadavg())}\n")
    print("| path | model | runs | workers | run s | total s | runs/s | CPU s | CPU ms/run | scaling | ok "
          "| load before | load after |")  # fmt: skip
    print("|" + "---|" * 13)
    with tempfile.TemporaryDirectory(prefix="bench-many-") as tmp:
        for model, n in (("reduced", args.reduced), ("lumped", args.lumped)):
            if n <= 0:
                continue
            for path in args.paths:
                base_wall = None
                for w in args.workers:
                    sub = Path(tmp) / f"{path}-{model}-{w}"
                    sub.mkdir()
                    load0 = os.getloadavg()[0]
                    proc = subprocess.run([sys.executable, __file__, "--one", path, model, str(n), str(w), str(sub)],
                                          capture_output=True, text=True)  # fmt: skip
                    if proc.returncode != 0:
                        raise SystemExit(f"{path} {model} {w} workers failed:\n{proc.stderr[-3000:]}")
                    r = json.loads(proc.stdout.strip().splitlines()[-1])
                    load1 = os.getloadavg()[0]
                    if w == args.workers[0]:
                        base_wall = r["total_s"]
                    scale = f"{base_wall / r['total_s']:.2f} x" if base_wall and w != args.workers[0] else "baseline"
                    name = "sweep, local executor" if path == "sweep" else "simulate_many"
                    print(f"| {name} | {model} | {n} | {w} | {r['run_s']:.2f} | {r['total_s']:.2f} "
                          f"| {n / r['total_s']:.0f} | {r['cpu_s']:.1f} | {1e3 * r['cpu_s'] / n:.2f} | {scale} "
                          f"| {r['ok']} | {load0:.2f} | {load1:.2f} |", flush=True)  # fmt: skip


if __name__ == "__main__":
    main()
