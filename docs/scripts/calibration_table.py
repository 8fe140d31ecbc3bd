"""Print the targets-vs-ours tables of docs/CALIBRATION.md and the energy budget of docs/REDUCED_MODEL.md.

Run: ``python docs/scripts/calibration_table.py`` (presets as shipped; the lumped model is the
reference, the reduced model beside it; with the convergence table (step halved, nodes
doubled) about 2 min on the idle machine).
"""

from __future__ import annotations

import json
import math
from importlib.resources import files

from chuteline import load_config
from chuteline.config import load_raw
from chuteline.line_bundle import area_per_line_m2
from chuteline.models import simulate
from chuteline.models.reduced import energy_budget, integrate
from chuteline.studies.tape_strength import critical_strength

PAPER = json.loads(files("chuteline").joinpath("data/paper_tables.json").read_text())
TABLE5 = PAPER["table5_tape_position"]
TABLE6 = PAPER["table6_tape_strength"]
MODELS = ("lumped", "reduced")
SNATCH_G1_N, SNATCH_NOTAPE_N = 3860.0, 4095.0  # paper Table 5 G1, Fig. 9


def _f(v, d):
    return "-" if v is None else f"{v:.{d}f}"


def _rel(a, b):
    return "-" if a is None or b is None else f"{100 * (a - b) / b:+.1f} %"


def _summary(preset: str, model: str, over: list[str] | None = None):
    return simulate(load_config(preset, over or []), model, record=False).summary


def _ends(s) -> float:
    """Relative difference of the two ends' snatch peaks, |payload - pilot| / max."""
    a, b = s.snatch_load_payload_end_N, s.snatch_load_pilot_end_N
    return abs(a - b) / max(a, b)


def table6() -> None:
    print(
        "| F_break [N] | t_extract paper [s] | lumped [s] | diff | reduced [s] | dv paper [m/s] | lumped [m/s] |"
        " diff | reduced [m/s] | broken paper | lumped | reduced | stagnation time lumped / reduced [s] |"
    )
    print("|---|---|---|---|---|---|---|---|---|---|---|---|---|")
    for row in TABLE6:
        fb = row["F_break_N"]
        stag = bool(row.get("stagnated"))
        te, dv = (None, None) if stag else (row["t_extract_s"], row["dv_m_s"])
        lum, red = (_summary("paper-tapes6", m, [f"tapes.break_strength_N={fb}"]) for m in MODELS)
        te_paper = f"{row['t_extract_s']:.3f}" + (" (stagnation)" if stag else "")
        dv_paper = f"{row['dv_m_s']:.2f}" + (" (stagnation)" if stag else "")
        print(
            f"| {fb:.0f} | {te_paper} | {_f(lum.extraction_time_s, 3)} | {_rel(lum.extraction_time_s, te)} | "
            f"{_f(red.extraction_time_s, 3)} | {dv_paper} | {_f(lum.straightening_dv_m_s, 2)} | "
            f"{_rel(lum.straightening_dv_m_s, dv)} | {_f(red.straightening_dv_m_s, 2)} | {row['broken']}/6 | "
            f"{lum.tapes_broken}/6 | {red.tapes_broken}/6 | {_f(lum.stagnation_time_s, 3)} / "
            f"{_f(red.stagnation_time_s, 3)} |"
        )
    crit = [critical_strength(load_raw("paper-tapes6"), m, 2000.0, 4000.0, tol=25.0)[0] for m in MODELS]
    print(f"\nF_crit (bisection to 25 N; paper 2500-3000 N): lumped {crit[0]:.0f} N, reduced {crit[1]:.0f} N")


def loads() -> None:
    print("\n| load | target | lumped | diff | reduced | diff |")
    print("|---|---|---|---|---|---|")
    g1 = {m: _summary("paper-tapes6", m) for m in MODELS}
    nt = {m: _summary("paper-notape", m) for m in MODELS}
    red = {m: 1 - g1[m].snatch_load_N / nt[m].snatch_load_N for m in MODELS}
    print(f"| snatch G1, 1500 N [N] | 3860 +- 5 % (Table 5) | {g1['lumped'].snatch_load_N:.0f} | "
          f"{_rel(g1['lumped'].snatch_load_N, SNATCH_G1_N)} | {g1['reduced'].snatch_load_N:.0f} | "
          f"{_rel(g1['reduced'].snatch_load_N, SNATCH_G1_N)} |")  # fmt: skip
    print(f"| snatch, no tapes [N] | 4095 +- 5 % (Fig. 9) | {nt['lumped'].snatch_load_N:.0f} | "
          f"{_rel(nt['lumped'].snatch_load_N, SNATCH_NOTAPE_N)} | {nt['reduced'].snatch_load_N:.0f} | "
          f"{_rel(nt['reduced'].snatch_load_N, SNATCH_NOTAPE_N)} |")  # fmt: skip
    print(f"| six tapes lower the snatch by | 3-8 % (Fig. 6: 5.73 %) | {100 * red['lumped']:.1f} % | | "
          f"{100 * red['reduced']:.1f} % | |")  # fmt: skip
    for preset, s in (("paper-tapes6", g1), ("paper-notape", nt)):
        print(f"| ends' snatch peaks differ by, {preset} | < 5 % (Fig. 9) | {100 * _ends(s['lumped']):.1f} % "
              f"({s['lumped'].snatch_load_payload_end_N:.0f} / {s['lumped'].snatch_load_pilot_end_N:.0f} N) | | "
              f"{100 * _ends(s['reduced']):.1f} % | |")  # fmt: skip
    run = simulate(load_config("paper-tapes6"), "lumped")
    ts = run.timeseries
    during = ts["tension_pilot_end_N"].where(ts["time"] <= run.summary.extraction_time_s, drop=True)
    print(f"| mean pilot-chute-end tension during extraction, G1 [N] | ~900-1000 (Sect. 3.2; not fitted) | "
          f"{float(during.mean()):.0f} | | | |")  # fmt: skip
    for preset, s in (("paper-tapes6", g1), ("paper-notape", nt)):
        lim = load_config(preset).lines.strain_limit
        print(f"| largest line strain, {preset} | <= {lim:.3f} (strain limit) | {s['lumped'].max_line_strain:.4f} | | "
              f"{s['reduced'].max_line_strain:.4f} | |")  # fmt: skip
        w = [w for m in MODELS for w in s[m].warnings]
        print(f"| warnings, {preset} | none | {len(s['lumped'].warnings)} | | {len(s['reduced'].warnings)} | |")
        if w:
            print("\n".join(f"|   {x} | | | | | |" for x in w))


def parameters() -> None:
    lines = load_config("paper-tapes6").lines
    ea_line = lines.elastic_modulus_Pa * area_per_line_m2(lines)
    mu = lines.n_lines * lines.density_kg_m3 * area_per_line_m2(lines)
    print("\n| check | value |")
    print("|---|---|")
    print(f"| tangential drag coefficient Cd_t (<= 0.1) | {lines.cd_tangential} |")
    ratio = lines.rated_strength_N / (ea_line * lines.strain_limit)
    print(f"| rated strength per line / (E A strain_limit) | {ratio:.3f} |")
    print(f"| bundle mass mu L [kg] | {mu * lines.length_m:.3f} |")
    c = math.sqrt(lines.elastic_modulus_Pa / lines.density_kg_m3)
    print(f"| bundle wave speed sqrt(E / rho) [m/s] | {c:.0f} |")
    print(f"| bundle impedance sqrt(EA mu) [N s/m] | {math.sqrt(lines.n_lines * ea_line * mu):.1f} |")


def convergence() -> None:
    """The presets' lumped runs with the step halved and the node count doubled (t_end 1.2 s)."""
    print("\n| preset | run | t_extract [s] | dv [m/s] | snatch [N] | moves t / dv / snatch |")
    print("|---|---|---|---|---|---|")
    for preset in ("paper-tapes6", "paper-notape"):
        cfg = load_config(preset)
        n = cfg.lumped.n_nodes
        runs = [("preset", []), ("step halved", [f"lumped.dt_safety={cfg.lumped.dt_safety / 2}"]),
                ("nodes doubled", [f"lumped.n_nodes={2 * n}"])]  # fmt: skip
        base = None
        for label, over in runs:
            s = _summary(preset, "lumped", ["solver.t_end_s=1.2", *over])
            row = (s.extraction_time_s, s.straightening_dv_m_s, s.snatch_load_N)
            base = base or row
            moves = " / ".join(f"{100 * (a / b - 1):+.3f} %" for a, b in zip(row, base, strict=True))
            print(f"| {preset} ({n} nodes) | {label} | {row[0]:.4f} | {row[1]:.3f} | {row[2]:.0f} | {moves} |")


def table5() -> None:
    print(
        "\n| layout | t_extract paper [s] | lumped [s] | reduced [s] | snatch paper [N] | lumped [N] | diff |"
        " reduced [N] | broken lumped / reduced |"
    )
    print("|---|---|---|---|---|---|---|---|---|")
    for g in TABLE5:
        over = [f"tapes.positions_m={g['positions_m']}"]
        lum, red = (_summary("paper-tapes6", m, over) for m in MODELS)
        print(
            f"| {g['group']} | {g['t_extract_s']:.3f} | {_f(lum.extraction_time_s, 3)} | "
            f"{_f(red.extraction_time_s, 3)} | {g['F_snatch_N']} | {_f(lum.snatch_load_N, 0)} | "
            f"{_rel(lum.snatch_load_N, g['F_snatch_N'])} | {_f(red.snatch_load_N, 0)} | "
            f"{lum.tapes_broken}/{lum.tapes_total} / {red.tapes_broken}/{red.tapes_total} |"
        )


def energy() -> None:
    print("\n| preset | energy term (reduced model) | J |")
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


def main() -> None:
    table6()
    loads()
    parameters()
    convergence()
    table5()
    energy()


if __name__ == "__main__":
    main()
