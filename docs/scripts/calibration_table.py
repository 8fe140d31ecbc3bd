"""Print the paper-vs-ours tables of docs/CALIBRATION.md and the energy budget of docs/REDUCED_MODEL.md.

Run: ``python docs/scripts/calibration_table.py`` (reduced model, presets as shipped; Table 5 also lumped).
"""

from __future__ import annotations

import json
from importlib.resources import files

from chuteline import load_config
from chuteline.models.lumped import simulate_lumped
from chuteline.models.reduced import energy_budget, integrate, result_from_run

TABLE5 = json.loads(files("chuteline").joinpath("data/paper_tables.json").read_text())["table5_tape_position"]

# Paper numbers (Table 5 G1, Table 6), typed in from the source paper.
TABLE6 = [
    (500, 1.000, 26.87, 6, 0.82),
    (1500, 1.048, 25.60, 6, 13.27),
    (2500, 1.249, 22.12, 6, 37.03),
    (3500, None, 17.01, 2, None),
]


def _f(v, d):
    return "-" if v is None else f"{v:.{d}f}"


def _rel(a, b):
    return "-" if a is None or b is None else f"{100 * (a - b) / b:+.1f} %"


def main() -> None:
    print(
        "| F_break [N] | t_extract paper [s] | ours [s] | diff | dv paper [m/s] | ours [m/s] | diff |"
        " broken paper | ours | substage B tape 6 paper [ms] | ours [ms] | stagnation time ours [s] |"
    )
    print("|---|---|---|---|---|---|---|---|---|---|---|---|")
    for fb, te, dv, nb, b6 in TABLE6:
        s = result_from_run(
            integrate(load_config("paper-tapes6", [f"tapes.break_strength_N={fb}"])), record=False
        ).summary
        te_paper = "0.981 (stagnation)" if te is None else f"{te:.3f}"
        dv_paper = f"{dv:.2f}" + (" (stagnation)" if te is None else "")
        print(
            f"| {fb} | {te_paper} | {_f(s.extraction_time_s, 3)} | {_rel(s.extraction_time_s, te)} | "
            f"{dv_paper} | {_f(s.straightening_dv_m_s, 2)} | "
            f"{_rel(s.straightening_dv_m_s, None if te is None else dv)} | "
            f"{nb}/6 | {s.tapes_broken}/6 | {_f(b6, 2)} | {_f(s.tapes[5].substage_b_ms, 2)} | "
            f"{_f(s.stagnation_time_s, 3)} |"
        )
    print()
    print("| preset | energy term | J |")
    print("|---|---|---|")
    for preset in ("paper-notape", "paper-tapes6"):
        run = integrate(load_config(preset))
        b0, b = energy_budget(run, 0.0), energy_budget(run, run.t_final)
        rows = [
            ("initial kinetic", b0["kinetic_J"]),
            ("work of gravity", b["work_gravity_J"]),
            ("work of drag", b["work_drag_J"]),
            ("final kinetic", b["kinetic_J"]),
            ("elastic (final)", b["elastic_J"]),
            ("pack friction", b["friction_J"]),
            ("pickup (momentum flux)", b["pickup_J"]),
            ("line damping", b["damping_J"]),
            ("release at tape breaks", b["release_J"]),
        ]
        lhs = sum(b[k] for k in ("kinetic_J", "elastic_J", "friction_J", "pickup_J", "damping_J", "release_J"))
        rhs = b0["kinetic_J"] + b["work_gravity_J"] + b["work_drag_J"]
        for name, v in rows:
            print(f"| {preset} | {name} | {v:.1f} |")
        print(f"| {preset} | **balance (in - out) / in** | {(rhs - lhs) / rhs:.2e} |")
    print()
    print(
        "| layout | t_extract paper [s] | ours [s] | snatch paper [N] | ours reduced [N] | ours lumped [N] | broken |"
    )
    print("|---|---|---|---|---|---|---|")
    for g in TABLE5:
        over = [f"tapes.positions_m={g['positions_m']}"]
        s = result_from_run(integrate(load_config("paper-tapes6", over)), record=False).summary
        lum = simulate_lumped(load_config("paper-tapes6", over)).summary
        print(
            f"| {g['group']} | {g['t_extract_s']:.3f} | {_f(s.extraction_time_s, 3)} | {g['F_snatch_N']} | "
            f"{_f(s.snatch_load_N, 0)} | {_f(lum.snatch_load_N, 0)} | {s.tapes_broken}/{s.tapes_total} |"
        )
    s0 = result_from_run(integrate(load_config("paper-notape")), record=False).summary
    l0 = simulate_lumped(load_config("paper-notape")).summary
    print(
        f"\nno tapes: snatch reduced {s0.snatch_load_N:.0f} N, lumped {l0.snatch_load_N:.0f} N (paper Fig. 9: 4095 N)"
    )


if __name__ == "__main__":
    main()
