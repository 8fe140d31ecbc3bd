"""Speed of the surrogate: queries per second and single-query latency, against the solvers.

Usage::

    python benchmarks/bench_surrogate.py [--model MODEL_DIR] [--threads 2] [--compile] [--quick]

Measures, on this machine's CPU, with ``torch.inference_mode``:

- the network forward alone (``net(x, context)``, the configuration's tape features folded into
  the projection bias once per batch) for the ``cpu`` model (MODEL_DIR, else the shipped model,
  else an untrained network of the same shape: speed does not depend on the weights) and for
  ``paper-a`` (untrained, same reason), at several batch sizes, FP32 and bf16 autocast, eager
  and (``--compile``) ``torch.compile``;
- the full Python API ``Surrogate.predict`` (range checks, features, correction), batch 1 and
  batched, with the reduced-model events precomputed;
- scipy's ``RegularGridInterpolator`` (linear) over a stored lumped field (tension, alpha, v_y);
- a new solve with the lumped model and the reduced model (the surrogate's events), and so the
  time to the first answer for a new configuration.

Each time is the best of 7 repeated runs after a warm-up (other jobs on a shared machine only
add time); per-query time = batch time / batch. The load average is printed beside the table.
"""

from __future__ import annotations

import argparse
import os
import platform
import time
from pathlib import Path

import numpy as np
import torch


def _timeit(fn, min_time: float = 0.5, repeats: int = 7) -> float:
    """Best (minimum) seconds per call of ``fn`` over repeats of about min_time / repeats each.

    The minimum, not the median: on a shared machine the other jobs only ever add time.
    """
    fn()
    fn()
    t0 = time.perf_counter()
    n = 0
    while time.perf_counter() - t0 < 0.05:
        fn()
        n += 1
    per = (time.perf_counter() - t0) / n
    inner = max(1, int(min_time / repeats / per))
    out = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        for _ in range(inner):
            fn()
        out.append((time.perf_counter() - t0) / inner)
    return min(out)


def _fmt_rate(per_query_s: float) -> str:
    return f"{1 / per_query_s:,.0f}"


def bench_network(name, net, context, batches, threads, compile_, rows):
    gen = torch.Generator().manual_seed(0)
    for dtype in ("fp32", "bf16-autocast"):
        modes = [("eager", net)]
        if compile_ and dtype == "fp32":
            modes.append(("compile", torch.compile(net, dynamic=False)))
        for mode, f in modes:
            for b in batches:
                x = torch.rand(b, 2, generator=gen)

                def call(f=f, x=x, dtype=dtype):
                    with torch.inference_mode():
                        if dtype == "fp32":
                            return f(x, context)
                        with torch.autocast("cpu", dtype=torch.bfloat16):
                            return f(x, context)

                try:
                    dt = _timeit(call)
                except Exception as err:  # torch.compile may be unavailable
                    rows.append((name, "forward", mode, dtype, b, threads, f"failed: {type(err).__name__}", ""))
                    break
                rows.append((name, "forward", mode, dtype, b, threads, f"{dt / b * 1e6:.3f}", _fmt_rate(dt / b)))


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--model", default=None, help="cpu model directory (default: shipped, else untrained)")
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--compile", action="store_true", help="also time torch.compile (slow to compile)")
    ap.add_argument("--quick", action="store_true", help="fewer batch sizes")
    a = ap.parse_args()
    torch.set_num_threads(a.threads)

    from chuteline.config import load_config
    from chuteline.surrogate.features import reduced_events
    from chuteline.surrogate.network import arch_preset, build
    from chuteline.surrogate.query import Surrogate, pretrained_dir

    rows: list[tuple] = []
    batches = [1, 1024, 16384] if a.quick else [1, 64, 1024, 16384, 65536]
    cfg = load_config("paper-tapes6")
    ev = reduced_events(cfg)

    sur = None
    src = a.model or (str(pretrained_dir("cpu")) if (pretrained_dir("cpu") / "model.json").is_file() else None)
    if src:
        sur = Surrogate.load(src)
        cpu_net = sur.net
        ctx = torch.as_tensor(sur.context(cfg, ev)[0], dtype=torch.float32)
        cpu_label = f"cpu ({Path(src).name}, trained)"
    else:
        cpu_net = build(arch_preset("cpu")).eval()
        ctx = torch.zeros(cpu_net.spec.n_context)
        cpu_label = "cpu (untrained)"
    pa = build(arch_preset("paper-a")).eval()
    bench_network(cpu_label, cpu_net, ctx, batches, a.threads, a.compile, rows)
    bench_network("paper-a (untrained)", pa, None, batches, a.threads, a.compile, rows)

    if sur is not None:
        for b in (1, 16384):
            t = np.random.default_rng(0).uniform(0, sur.t_max_s, b)
            s = np.random.default_rng(1).uniform(0, 1, b)
            dt = _timeit(lambda t=t, s=s: sur.predict(cfg, t, s, events=ev))
            rows.append(
                (
                    cpu_label,
                    "Surrogate.predict",
                    "eager",
                    "fp32",
                    b,
                    a.threads,
                    f"{dt / b * 1e6:.3f}",
                    _fmt_rate(dt / b),
                )
            )

    # the solvers
    from scipy.interpolate import RegularGridInterpolator

    from chuteline.models.lumped import simulate_lumped
    from chuteline.models.reduced import simulate_reduced

    t0 = time.perf_counter()
    res = simulate_lumped(cfg)
    t_lumped = time.perf_counter() - t0
    t_red = _timeit(lambda: simulate_reduced(cfg), min_time=1.0)
    f = res.fields
    grid = (f["time"].values, f["s"].values)
    vals = np.stack([f["tension_N"].values, f["alpha"].values, f["v_y"].values], axis=-1)
    rgi = RegularGridInterpolator(grid, vals, method="linear")
    for b in (1, 1024, 65536):
        pts = np.column_stack([np.random.default_rng(2).uniform(0, grid[0][-1], b), np.random.default_rng(3).random(b)])
        dt = _timeit(lambda pts=pts: rgi(pts))
        rows.append(
            ("RegularGridInterpolator", "stored field", "-", "fp64", b, 1, f"{dt / b * 1e6:.3f}", _fmt_rate(dt / b))
        )

    print(
        f"machine: {platform.processor() or platform.machine()}, {os.cpu_count()} cores, torch "
        f"{torch.__version__}, {a.threads} torch threads (RegularGridInterpolator: numpy, 1 thread); "
        f"load average {os.getloadavg()[0]:.2f} (other jobs on the machine)"
    )
    head = ("model", "what", "mode", "dtype", "batch", "threads", "us/query", "queries/s")
    w = [max(len(str(r[i])) for r in [head, *rows]) for i in range(len(head))]
    print("  ".join(h.ljust(w[i]) for i, h in enumerate(head)))
    for r in rows:
        print("  ".join(str(c).ljust(w[i]) for i, c in enumerate(r)))
    print()
    print(
        f"new solve, lumped model (paper-tapes6, t_end {cfg.solver.t_end_s} s, first call includes JIT "
        f"if not cached): {t_lumped:.2f} s"
    )
    print(f"reduced model (the surrogate's event features): {t_red * 1e3:.1f} ms per run")
    if sur is not None:
        t0 = time.perf_counter()
        sur.predict(cfg, 0.5, 0.3)
        first = time.perf_counter() - t0
        print(
            f"time to the first answer for a new configuration: surrogate {first * 1e3:.1f} ms "
            f"(reduced-model events + one query) vs lumped solve {t_lumped:.2f} s"
        )


if __name__ == "__main__":
    main()
