"""Train the shipped ``cpu`` recipe with architecture overrides, and tabulate evaluations.

Usage::

    python docs/scripts/surrogate_variants.py train OUT '{"T_prior": true}' [--data-from DIR] [--seed 0] [--workers 1]
    chuteline evaluate OUT --no-figure
    python docs/scripts/surrogate_variants.py table DIR [DIR ...]

``train`` runs :func:`chuteline.surrogate.training.train` with the preset's optimisation
settings (``PRESET_TRAINING["cpu"]``: 6000 steps of 4096 points, one torch thread, as
``chuteline train --arch cpu``; the API's own default ``TrainSpec()`` is 4000 steps) and the
given ``ArchSpec`` overrides. ``--data-from DIR`` copies ``DIR/data`` (a model directory's
solver cache) into ``OUT`` first: the cache is keyed by configuration and solver source, so a
valid one is read instead of solved again (the progress log's "solver runs" then take about a
second). It prints the wall time, the optimisation time, the CPU time and the load average.

``table`` prints, one column per model directory, the Table 4 rows of its ``evaluation.json``
(mean and max over the held-out configurations, without and with the max() correction, which
changes only the two tension rows; the 1 ms output-step read-offs of the rows read off the
solver's record), the RMS of T (pooled N; mean and max % of each configuration's snatch), of
alpha and of v_y.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import os
import shutil
import sys
import time
from pathlib import Path

ROWS = (
    ("peak_inflation_tension_N", "peak inflation"),
    ("mean_tension_at_tape_fracture_N", "fracture"),
    ("peak_snatch_load_N", "snatch"),
    ("extraction_time_s", "t_extract"),
    ("straightening_dv_m_s", "dv"),
)
#: The rows the max() correction changes (the others read alpha, v or the snatch pulse).
CORRECTED_ROWS = ("peak_inflation_tension_N", "mean_tension_at_tape_fracture_N")
#: The rows read off the solver's record, with the name of their 1 ms output-step read-off.
OUTPUT_STEP = {
    "peak_inflation_tension_N": "inflation_output_step",
    "mean_tension_at_tape_fracture_N": "fracture_output_step",
}


def cmd_train(args: argparse.Namespace) -> None:
    from chuteline.surrogate.training import PRESET_TRAINING, train

    out = Path(args.out)
    if args.data_from and not (out / "data").exists():
        shutil.copytree(Path(args.data_from) / "data", out / "data")
    overrides = json.loads(args.overrides)
    tspec = dataclasses.replace(PRESET_TRAINING["cpu"], threads=1, seed=args.seed)
    print(f"load average before {os.getloadavg()[0]:.2f}", flush=True)
    t0, c0 = time.perf_counter(), os.times()
    res = train("cpu", out, arch_overrides=overrides, train_spec=tspec, progress=True, workers=args.workers)
    c1 = os.times()
    cpu = c1.user + c1.system + c1.children_user + c1.children_system - sum(c0[:4])
    print(
        f"trained cpu {overrides}: {res.steps} steps, wall {time.perf_counter() - t0:.0f} s "
        f"(optimisation {res.seconds:.0f} s), CPU {cpu:.0f} s, load average after {os.getloadavg()[0]:.2f}; "
        f"validation RMS T {res.val.rms_T_N:.1f} N, alpha {res.val.rms_alpha:.4f}, v_y {res.val.rms_v_y_m_s:.3f} m/s"
    )


def cmd_table(args: argparse.Namespace) -> None:
    evs = [json.loads((Path(d) / "evaluation.json").read_text()) for d in args.dirs]
    lines = [["metric", *[Path(d).name for d in args.dirs]]]

    def stat(e: dict | None) -> str:
        return "-" if e is None else f"{e['mean']:.2f} % ({e['max']:.1f})"

    for key, lab in ROWS:
        lines.append([lab] + [stat(ev["uncorrected"]["relative_error_pct"][key]) for ev in evs])
        if key in CORRECTED_ROWS:
            lines.append([lab + ", corrected"] + [stat(ev["corrected"]["relative_error_pct"][key]) for ev in evs])
        for corr in ("uncorrected", "corrected"):
            name = OUTPUT_STEP.get(key)
            if name and any(f"{name}_relative_error_pct" in ev[corr] for ev in evs):
                suffix = ", output step" + (", corrected" if corr == "corrected" else "")
                lines.append([lab + suffix] + [stat(ev[corr].get(f"{name}_relative_error_pct")) for ev in evs])
    rms = []
    for ev in evs:
        u = ev["uncorrected"]
        p = u["rms_T_pct_of_snatch"]
        rms.append(f"{u['rms_T_N_pooled']:.1f} N / {p['mean']:.2f} % ({p['max']:.2f})")
    lines.append(["RMS T (pooled; % of the snatch)", *rms])
    lines.append(["RMS alpha", *[f"{ev['uncorrected']['rms_alpha']['mean']:.4f}" for ev in evs]])
    lines.append(["RMS v_y, m/s", *[f"{ev['uncorrected']['rms_v_y_m_s']['mean']:.3f}" for ev in evs]])
    print("| " + " | ".join(lines[0]) + " |")
    print("|" + "---|" * len(lines[0]))
    for row in lines[1:]:
        print("| " + " | ".join(row) + " |")


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    sub = ap.add_subparsers(dest="cmd", required=True)
    t = sub.add_parser("train")
    t.add_argument("out")
    t.add_argument("overrides", help="ArchSpec fields as JSON, e.g. '{\"T_prior\": true}'")
    t.add_argument("--data-from", help="model directory whose data/ cache to copy first")
    t.add_argument("--seed", type=int, default=0, help="seed of the weights and batches (the data's stays 0)")
    t.add_argument("--workers", type=int, default=None, help="solver processes (default every core)")
    t.set_defaults(fn=cmd_train)
    tb = sub.add_parser("table")
    tb.add_argument("dirs", nargs="+")
    tb.set_defaults(fn=cmd_table)
    args = ap.parse_args(argv)
    args.fn(args)


if __name__ == "__main__":
    sys.exit(main())
