"""Speed of the surrogate: queries per second and single-query latency, against the solvers.

Usage::

    python benchmarks/bench_surrogate.py [--model MODEL_DIR] [--threads 2 1] [--compile] [--quick]

Measures, on this machine's CPU, with ``torch.inference_mode`` and float32 contiguous inputs:

- the network alone for the ``cpu`` model (MODEL_DIR, else the shipped model, else an
  untrained network of the same shape: speed does not depend on the weights) and for
  ``paper-a`` (untrained, same reason), at several batch sizes: the plain ``net(x, context)``
  and the exact fast path ``BoundNet`` that ``Surrogate.predict`` uses (the configuration
  folded into the first layer once), FP32; bf16 autocast; and (``--compile``)
  ``torch.compile`` of the fast path (inductor; the compile time is printed);
- the full Python API ``Surrogate.predict`` (range checks, features), batch 1 and batched,
  with the reduced-model events precomputed;
- scipy's ``RegularGridInterpolator`` (linear) over a stored lumped field (tension, alpha, v_y);
- a new solve with the lumped model and the reduced model (the surrogate's events), and so the
  time to the first answer for a new configuration.

Each time is the best of 7 (``--repeats``) repeated runs after a warm-up (other jobs on a
shared machine only add time); per-query time = batch time / batch. Prints a markdown table
(model, path, dtype, batch, threads, us/query, queries/s, x floor) and the load average.

The floor: the floating-point operations of one query of the ``cpu`` model's fast path,
counted from its weight matrices (2 per multiply-add; the sines, exponentials and layer norms
are left out, so the floor is low), over the CPU's FP32 peak at the threads used: FMA units x
SIMD lanes x 2 x clock. The units per core are assumed from /proc/cpuinfo (family, flags:
:func:`fp32_flops_per_cycle` says what it assumed); the clock is the one /proc/cpuinfo states.
"""

from __future__ import annotations

import argparse
import os
import platform
import time
from pathlib import Path

import numpy as np
import torch

#: repeats per timing (``--repeats``)
REPEATS = 7


def cpu_info() -> dict[str, str]:
    """The first processor's fields of /proc/cpuinfo (empty off Linux)."""
    info: dict[str, str] = {}
    try:
        with open("/proc/cpuinfo") as fh:
            for line in fh:
                if not line.strip():
                    break
                key, _, value = line.partition(":")
                info[key.strip()] = value.strip()
    except OSError:
        pass
    return info


def fp32_flops_per_cycle(info: dict[str, str]) -> tuple[int, str]:
    """FP32 operations per cycle and core at peak (FMA units x lanes x 2), and what was assumed.

    AMD family 23 models below 0x30 (Zen, Zen+) run 256-bit AVX2 as two 128-bit halves on
    two FMA pipes: 2 x 4 lanes x 2 = 16. Other AVX2 + FMA cores (Intel since Haswell, Zen 2
    and later): two 256-bit FMA units, 32. AVX-512: two 512-bit FMA units assumed, 64 (some
    Xeons have one: half). Without FMA: one add and one multiply per cycle at the widest width.
    """
    flags = set(info.get("flags", "").split())
    vendor, family = info.get("vendor_id", ""), int(info.get("cpu family", "0") or 0)
    model = int(info.get("model", "0") or 0)
    if "avx512f" in flags:
        return 64, "AVX-512, two 512-bit FMA units assumed (2 x 16 lanes x 2)"
    if {"avx2", "fma"} <= flags:
        if vendor == "AuthenticAMD" and family == 23 and model < 0x30:
            return 16, "AMD Zen/Zen+ (family 23, model < 0x30): two 128-bit FMA pipes (2 x 4 lanes x 2)"
        return 32, "AVX2 + FMA, two 256-bit FMA units assumed (2 x 8 lanes x 2)"
    if "avx" in flags:
        return 16, "AVX without FMA: one 256-bit add and one multiply per cycle (2 x 8)"
    return 8, "SSE: one 128-bit add and one multiply per cycle (2 x 4)"


def query_flops(fast) -> int:
    """FLOPs of one query of a BoundNet from its matrices: 2 per multiply-add (elementwise work left out)."""
    macs = fast.B.numel() + fast.W_proj.numel() + sum(w[0].numel() for w in fast.blocks) + fast.W_head.numel()
    if fast.bottleneck is not None:
        macs += fast.bottleneck[0].numel()
    return 2 * macs


def _timeit(fn, min_time: float = 0.5, repeats: int | None = None) -> float:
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
    repeats = repeats or REPEATS
    inner = max(1, int(min_time / 7 / per))
    out = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        for _ in range(inner):
            fn()
        out.append((time.perf_counter() - t0) / inner)
    return min(out)


def _fmt_rate(per_query_s: float) -> str:
    return f"{1 / per_query_s:,.0f}"


#: the cpu model's floor in seconds per query at each thread count (set in main)
FLOOR_S: dict[tuple[str, int], float] = {}


def _row(rows, model, path, dtype, batch, threads, dt):
    floor = FLOOR_S.get((model, threads))
    vs = f"{dt / batch / floor:.1f}" if floor else ""
    rows.append((model, path, dtype, batch, threads, f"{dt / batch * 1e6:.3f}", _fmt_rate(dt / batch), vs))


def bench_network(name, net, context, batches, threads, compile_, rows, notes):
    from chuteline.surrogate.network import BoundNet

    gen = torch.Generator().manual_seed(0)
    fast = BoundNet(net, context)
    paths = [("plain forward", lambda x: net(x, context)), ("BoundNet (fast, exact)", fast)]
    if compile_:
        t0 = time.perf_counter()
        try:
            torch._dynamo.reset()  # a new BoundNet (configuration) recompiles; keep under the limit
            comp = torch.compile(fast._run, dynamic=False)
            with torch.inference_mode():
                comp(torch.rand(fast.chunk, 2 + net.spec.n_state, generator=gen))
            notes.append(f"torch.compile of {name}'s BoundNet: {time.perf_counter() - t0:.1f} s to compile (one shape)")

            def compiled(x, comp=comp, fast=fast):
                if x.shape[0] <= fast.chunk:
                    return comp(x)
                return torch.cat([comp(c) for c in x.split(fast.chunk)])

            paths.append(("BoundNet + torch.compile", compiled))
        except Exception as err:  # no C compiler, or inductor unavailable
            notes.append(f"torch.compile failed: {type(err).__name__}: {err}"[:200])
    for path, f in paths:
        for b in batches:
            x = torch.rand(b, 2 + net.spec.n_state, generator=gen)
            with torch.inference_mode():
                _row(rows, name, path, "fp32", b, threads, _timeit(lambda f=f, x=x: f(x)))
    big = max(batches)
    x = torch.rand(big, 2 + net.spec.n_state, generator=gen)

    def bf16(x=x):
        with torch.inference_mode(), torch.autocast("cpu", dtype=torch.bfloat16):
            return net(x, context)

    _row(rows, name, "plain forward", "bf16 autocast", big, threads, _timeit(bf16))


def _query_config(sur, cfg6):
    """The model's own base configuration with paper-tapes6's tapes (presets may be recalibrated);
    the base alone for a model without tapes."""
    from chuteline.config import config_from_dict

    if not sur.uses_tapes:
        return config_from_dict(sur.base)
    return config_from_dict({**sur.base, "name": "tapes6-on-model-base", "tapes": cfg6.to_dict()["tapes"]})


def _bench_predict(label, sur, cfg, ev, threads, rows, bound=False):
    """Surrogate.predict at batch 1 and 16384 (and the BoundNet alone with ``bound``)."""
    fast = sur.bound(sur.context(cfg, ev)[0]) if bound else None
    for b in (1, 16384):
        t = np.random.default_rng(0).uniform(0, sur.t_max_s, b)
        s = np.random.default_rng(1).uniform(0, 1, b)
        if fast is not None:
            x = torch.from_numpy(sur.inputs(cfg, t, s).astype(np.float32))
            with torch.inference_mode():
                _row(rows, label, "BoundNet (fast, exact)", "fp32", b, threads, _timeit(lambda x=x: fast(x)))
        dt = _timeit(lambda t=t, s=s: sur.predict(cfg, t, s, events=ev))
        _row(rows, label, "Surrogate.predict (checks, features, BoundNet)", "fp32", b, threads, dt)


def _print_table(info, per_cycle, assumed, clock_hz, flops, cpu_label, thread_counts, rows, notes) -> None:
    load = os.getloadavg()
    print(
        f"machine: {info.get('model name') or platform.processor() or platform.machine()}, {os.cpu_count()} cores, "
        f"torch {torch.__version__}, best of {REPEATS} repeats; load average (1, 5, 15 min) "
        f"{load[0]:.2f} {load[1]:.2f} {load[2]:.2f} (other jobs on the machine only add time)"
    )
    print(
        f"floor of the {cpu_label} fast path: {flops:,} FLOP per query (matrices only) at the FP32 peak, "
        f"{per_cycle} FLOP/cycle/core ({assumed}) x {clock_hz / 1e9:.2f} GHz (/proc/cpuinfo) = "
        f"{per_cycle * clock_hz / 1e9:.1f} GFLOP/s per core: "
        + ", ".join(f"{FLOOR_S[(cpu_label, t)] * 1e6:.2f} us/query on {t} thread(s)" for t in thread_counts if FLOOR_S)
    )
    print()
    head = ("model", "path", "dtype", "batch", "threads", "us/query", "queries/s", "x floor")
    print("| " + " | ".join(head) + " |")
    print("|" + "---|" * len(head))
    for r in rows:
        print("| " + " | ".join(str(c) for c in r) + " |")
    print()
    for n in notes:
        print(n)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--model", default=None, help="cpu model directory (default: shipped, else untrained)")
    ap.add_argument("--threads", type=int, nargs="+", default=[2], help="torch thread counts to time")
    ap.add_argument("--compile", action="store_true", help="also time torch.compile (slow to compile)")
    ap.add_argument("--quick", action="store_true", help="fewer batch sizes")
    ap.add_argument("--cpu-only", action="store_true", help="the cpu model's paths only (no paper-a, no solvers)")
    ap.add_argument("--repeats", type=int, default=7, help="repeats per timing; the best is reported")
    ap.add_argument(
        "--also", nargs="+", default=[], help="more trained model directories to time (BoundNet and predict)"
    )
    a = ap.parse_args()
    global REPEATS
    REPEATS = a.repeats

    from chuteline.config import config_from_dict, load_config
    from chuteline.surrogate.features import reduced_events
    from chuteline.surrogate.network import arch_preset, build
    from chuteline.surrogate.query import Surrogate, pretrained_dir

    rows: list[tuple] = []
    notes: list[str] = []
    batches = [1, 16384] if a.quick else [1, 1024, 4096, 16384, 65536]
    cfg6 = load_config("paper-tapes6")

    sur = None
    src = a.model or (str(pretrained_dir("cpu")) if (pretrained_dir("cpu") / "model.json").is_file() else None)
    if src:
        sur = Surrogate.load(src)
        cfg = _query_config(sur, cfg6)
        ev = reduced_events(cfg)
        cpu_net = sur.net
        ctx = torch.as_tensor(sur.context(cfg, ev)[0], dtype=torch.float32)
        cpu_label = f"cpu ({Path(src).name}, trained)"
    else:
        cfg = cfg6
        ev = reduced_events(cfg)
        cpu_net = build(arch_preset("cpu")).eval()
        ctx = torch.zeros(cpu_net.spec.n_context)
        cpu_label = "cpu (untrained)"
    pa = build(arch_preset("paper-a")).eval()
    from chuteline.surrogate.network import BoundNet

    info = cpu_info()
    per_cycle, assumed = fp32_flops_per_cycle(info)
    clock_hz = float(info.get("cpu MHz", "0") or 0) * 1e6
    flops = query_flops(BoundNet(cpu_net, ctx))
    for threads in a.threads:
        if clock_hz:
            FLOOR_S[(cpu_label, threads)] = flops / (per_cycle * clock_hz * threads)
    for threads in a.threads:
        torch.set_num_threads(threads)
        bench_network(cpu_label, cpu_net, ctx, batches, threads, a.compile, rows, notes)
        if not a.cpu_only:
            bench_network("paper-a (untrained)", pa, None, batches, threads, a.compile, rows, notes)
        if sur is not None:
            _bench_predict(cpu_label, sur, cfg, ev, threads, rows)
        for other in a.also:
            o = Surrogate.load(other)
            o_cfg = _query_config(o, cfg6)
            label = f"{o.meta['arch']['name']} ({Path(other).name}, trained, {o.meta.get('n_parameters'):,} parameters)"
            _bench_predict(label, o, o_cfg, reduced_events(o_cfg), threads, rows, bound=True)
    torch.set_num_threads(a.threads[0])
    if a.cpu_only:
        _print_table(info, per_cycle, assumed, clock_hz, flops, cpu_label, a.threads, rows, notes)
        return

    # the solvers
    from scipy.interpolate import RegularGridInterpolator

    from chuteline.models.lumped import simulate_lumped
    from chuteline.models.reduced import simulate_reduced

    simulate_lumped(cfg)  # compile / warm the kernel
    t_lumped = min(_timeit_once(lambda: simulate_lumped(cfg)) for _ in range(3))
    res = simulate_lumped(cfg)
    t_red = _timeit(lambda: simulate_reduced(cfg, record=False), min_time=1.0)
    f = res.fields
    grid = (f["time"].values, f["s_norm"].values)
    vals = np.stack([f["tension_N"].values, f["alpha"].values, f["v_y_m_s"].values], axis=-1)
    rgi = RegularGridInterpolator(grid, vals, method="linear")
    for b in (1, 1024, 65536):
        pts = np.column_stack([np.random.default_rng(2).uniform(0, grid[0][-1], b), np.random.default_rng(3).random(b)])
        dt = _timeit(lambda pts=pts: rgi(pts))
        _row(rows, "RegularGridInterpolator (linear)", "stored lumped field", "fp64", b, 1, dt)

    _print_table(info, per_cycle, assumed, clock_hz, flops, cpu_label, a.threads, rows, notes)
    print(f"new solve, lumped model ({cfg.name}, t_end {cfg.solver.t_end_s} s, kernel warm): {t_lumped:.2f} s")
    print(f"reduced model (the surrogate's event features), summary only: {t_red * 1e3:.1f} ms per run")
    if sur is not None and sur.features.n_state:
        from chuteline.surrogate.features import reduced_state

        t_st = _timeit(lambda: reduced_state(cfg, sur.t_max_s), min_time=1.0)
        print(f"reduced model tabulated for the state inputs (events+state): {t_st * 1e3:.1f} ms per run")
    if sur is not None:
        firsts = []
        for k in range(3):  # a new configuration each time: events, features, BoundNet, one query
            d = cfg.to_dict()
            d["tapes"]["break_strength_N"] = [f + 10.0 * (k + 1) for f in d["tapes"]["break_strength_N"]]
            new = config_from_dict(d)
            t0 = time.perf_counter()
            sur.predict(new, 0.5, 0.3)
            firsts.append(time.perf_counter() - t0)
        print(
            f"time to the first answer for a new configuration: surrogate {min(firsts) * 1e3:.1f} ms "
            f"(reduced-model events + features + BoundNet + one query) vs a new lumped solve {t_lumped:.2f} s"
        )


def _timeit_once(fn) -> float:
    t0 = time.perf_counter()
    fn()
    return time.perf_counter() - t0


if __name__ == "__main__":
    main()
