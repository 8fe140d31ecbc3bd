"""Consistency of the lumped-mass line model with the reduced model.

Usage: ``python benchmarks/compare_models.py [--nodes N]``

Cases: both presets, and paper-tapes6 at the Table 6 break strengths 500 / 1500 / 2500 /
3500 N. For each: extraction (line-stretch) time, dv at stretch, tapes broken and the
stagnation verdict of both models; then the snatch: the reduced model's massless-spring peak,
the lumped model's first peak after stretch, its ratio to the closed-form massless peak for
the lumped dv (``snatch_closed_form_N``), and the exact continuous-line prediction of that
ratio (method of characteristics, :mod:`chuteline.continuous_line`) for the same dv and masses
(payload + pack at one end, pilot chute at the other, the bundle's mass between), with the
pack friction as the line's tension at stretch (T0 = F: the lumped line carries it then) and
the rise of the pilot chute's drag as the line yanks it to the payload's speed (the lumped and
reduced models both have it); and the pure line-mass factor (T0 = 0, no drag) over the closed
form. Last, the energy the line dissipated up to stretch in each model (the
reduced model's release loss is where the tape cases part). Prints markdown tables.
"""

from __future__ import annotations

import argparse
import time

from chuteline.config import load_config
from chuteline.continuous_line import config_snatch_peak_N
from chuteline.models.lumped import simulate_lumped
from chuteline.models.reduced import energy_budget, integrate, result_from_run
from chuteline.pack import friction_force_N

CASES = [
    ("paper-notape", []),
    ("paper-tapes6", []),
    ("paper-tapes6", ["tapes.break_strength_N=500"]),
    ("paper-tapes6", ["tapes.break_strength_N=2500"]),
    ("paper-tapes6", ["tapes.break_strength_N=3000"]),
    ("paper-tapes6", ["tapes.break_strength_N=3500"]),
]


def _f(x: float | None, fmt: str) -> str:
    return "-" if x is None else format(x, fmt)


def _pct(a: float | None, b: float | None) -> str:
    if a is None or b is None:
        return "-"
    return f"{100.0 * (a / b - 1.0):+.1f} %"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--nodes", type=int, default=None, help="lumped.n_nodes (default: the preset's)")
    args = ap.parse_args()
    t0 = time.perf_counter()
    rows, snatch_rows, energy_rows = [], [], []
    for preset, ov in CASES:
        over = list(ov) + ([f"lumped.n_nodes={args.nodes}"] if args.nodes else [])
        cfg = load_config(preset, over)
        label = preset + (f" {ov[0].split('=')[1]} N" if ov else "")
        run = integrate(cfg)
        r = result_from_run(run).summary
        lres = simulate_lumped(cfg)
        m = lres.summary
        if m.extraction_time_s is not None and r.extraction_time_s is not None:
            # line dissipation up to stretch (the reduced model's are totals at t_end: friction,
            # pickup and release happen only before stretch)
            b = energy_budget(run, run.t_final)
            ts = lres.timeseries.sel(time=m.extraction_time_s, method="nearest")
            energy_rows.append(
                f"| {label} | {b['friction_J']:.0f} | "
                f"{b['pickup_J']:.0f} | {b['release_J']:.0f} | {float(ts['friction_J']):.0f} | "
                f"{float(ts['pickup_J']):.0f} | {float(ts['damping_J']):.0f} |"
            )
        rows.append(
            f"| {label} | {_f(r.extraction_time_s, '.4f')} | {_f(m.extraction_time_s, '.4f')} | "
            f"{_pct(m.extraction_time_s, r.extraction_time_s)} | {_f(r.straightening_dv_m_s, '.2f')} | "
            f"{_f(m.straightening_dv_m_s, '.2f')} | {_pct(m.straightening_dv_m_s, r.straightening_dv_m_s)} | "
            f"{r.tapes_broken}/{r.tapes_total} | {m.tapes_broken}/{m.tapes_total} | {r.stagnated} | {m.stagnated} |"
        )
        if m.straightening_dv_m_s is not None and m.snatch_closed_form_N:
            dv = m.straightening_dv_m_s
            first = m.extra["first_snatch_peak_N"]
            closed = m.snatch_closed_form_N
            F = friction_force_N(cfg.pack, cfg.lines.length_m, cfg.lines.length_m)
            v_pc = float(
                lres.timeseries["pilot_chute_v_along_path_m_s"].sel(time=m.extraction_time_s, method="nearest")
            )
            p_d = config_snatch_peak_N(cfg, dv, T0_N=F, drogue_airspeed_m_s=v_pc)
            p_0 = config_snatch_peak_N(cfg, dv)
            red = r.snatch_load_N
            snatch_rows.append(
                f"| {label} | {_f(red, '.0f')} | {first:.0f} | {first / red:.3f} | {p_d:.0f} | "
                f"{p_d / red:.3f} | {100 * (first / p_d - 1):+.1f} % | {closed:.0f} | {p_0 / closed:.3f} |"
            )
    n_txt = args.nodes or "preset (100 no tapes, 122 tapes)"
    print(f"# reduced vs lumped, lumped nodes: {n_txt}\n")
    print(
        "| case | t_extract reduced [s] | lumped [s] | diff | dv reduced [m/s] | lumped [m/s] | diff | "
        "broken reduced | lumped | stagnated reduced | lumped |"
    )
    print("|---|---|---|---|---|---|---|---|---|---|---|")
    print("\n".join(rows))
    print()
    print(
        "| case | snatch reduced (massless line) [N] | lumped first peak [N] | lumped / reduced | "
        "continuous line, T0 = F + drogue drag [N] | continuous / reduced | lumped vs continuous | "
        "closed form dv sqrt(K M) [N] | continuous (T0 = 0, no drag) / closed form |"
    )
    print("|---|---|---|---|---|---|---|---|---|")
    print("\n".join(snatch_rows))
    print()
    print(
        "| case | friction reduced [J] | pickup reduced [J] | release loss reduced [J] | "
        "friction lumped [J] | pickup lumped [J] | damping lumped [J] |"
    )
    print("|---|---|---|---|---|---|---|")
    print("\n".join(energy_rows))
    print(f"\n({time.perf_counter() - t0:.1f} s)")


if __name__ == "__main__":
    main()
