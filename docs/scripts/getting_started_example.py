"""The numbers of docs/GETTING_STARTED.md's worked example, regenerated.

Runs examples/my_system.yaml on the reduced and the lumped model, and the reduced model over
a few tie strengths and with one design parameter changed at a time, and prints every number
the page quotes (Markdown tables). Rerun it, and update the page, whenever the models or the
example change:

    python docs/scripts/getting_started_example.py
"""

from __future__ import annotations

import math
import sys
import time
from pathlib import Path

from chuteline import __version__, load_config
from chuteline.line_bundle import axial_stiffness_N, mass_per_length_kg_m, wave_speed_m_s
from chuteline.models import simulate
from chuteline.pilot_chute import inflation_time_s
from chuteline.snatch import reduced_mass_kg

ROOT = Path(__file__).resolve().parents[2]
EXAMPLE = ROOT / "examples" / "my_system.yaml"
TIE_STRENGTHS_N = (400.0, 1500.0, 3000.0, 4500.0, 6000.0)


def _f(x: float | None, fmt: str) -> str:
    return "-" if x is None else format(x, fmt)


def derived(cfg) -> None:
    """The system's derived properties: what the model makes of the inputs."""
    mu = mass_per_length_kg_m(cfg.lines)
    m_line = mu * cfg.lines.length_m
    M = reduced_mass_kg(cfg.payload.mass_kg + cfg.pack.mass_kg, cfg.pilot_chute.mass_kg + m_line)
    ea = axial_stiffness_N(cfg.lines)
    print("## Derived properties\n")
    print("| quantity | value |\n|---|---|")
    print(f"| bundle mass per length mu | {1000 * mu:.2f} g/m |")
    print(f"| bundle mass m_line = mu L | {m_line:.3f} kg |")
    print(f"| bundle stiffness EA | {ea / 1000:.0f} kN |")
    print(f"| whole-line stiffness EA / L | {ea / cfg.lines.length_m / 1000:.1f} kN/m |")
    print(f"| wave speed sqrt(EA / mu) | {wave_speed_m_s(cfg.lines):.0f} m/s |")
    print(f"| wave impedance sqrt(EA mu) | {math.sqrt(ea * mu):.0f} N s/m |")
    print(f"| reduced mass at line stretch M | {M:.2f} kg |")
    print(f"| m_line / M | {m_line / M:.3f} |")
    print(f"| pilot-chute inflation time t_f | {1000 * inflation_time_s(cfg.pilot_chute, cfg.flight.v0_m_s):.0f} ms |")
    print()


def both_models(cfg) -> None:
    """The summary of one run per model, side by side, and the tape events."""
    runs = {}
    print("peak inflation tension: sought in [0, t_f + 3 sigma] = [0, "
          f"{inflation_time_s(cfg.pilot_chute, cfg.flight.v0_m_s) + 3 * cfg.pilot_chute.sigma_s:.3f}] s\n")
    for model in ("reduced", "lumped"):
        t0 = time.perf_counter()
        runs[model] = simulate(cfg, model, record=False).summary
        print(f"{model}: {time.perf_counter() - t0:.1f} s wall (first call includes compilation)", file=sys.stderr)
    r, lu = runs["reduced"], runs["lumped"]
    rows = [
        ("extraction (line-stretch) time [s]", "extraction_time_s", ".3f"),
        ("dv at line stretch [m/s]", "straightening_dv_m_s", ".1f"),
        ("snatch load, bundle [N]", "snatch_load_N", ".0f"),
        ("  at the payload end [N]", "snatch_load_payload_end_N", ".0f"),
        ("  at the pilot-chute end [N]", "snatch_load_pilot_end_N", ".0f"),
        ("closed form, massless damped spring [N]", "snatch_closed_form_N", ".0f"),
        ("paper eq. 9, for comparison [N]", "snatch_paper_eq9_N", ".0f"),
        ("peak inflation tension [N]", "peak_inflation_tension_N", ".0f"),
        ("  at [s]", "peak_inflation_time_s", ".4f"),
        ("largest tension per line [N]", "max_line_tension_N", ".0f"),
        ("largest line strain [%]", "max_line_strain", ".2%"),
        ("line strength margin", "line_strength_margin", "+.2f"),
        ("tapes broken", "tapes_broken", "d"),
    ]
    print("## Both models\n")
    print("| quantity | reduced | lumped | lumped / reduced |\n|---|---|---|---|")
    for label, key, fmt in rows:
        a, b = getattr(r, key, None), getattr(lu, key, None)
        if fmt.endswith("%"):
            a_s, b_s = _f(a, ".2%").rstrip("%"), _f(b, ".2%").rstrip("%")
        else:
            a_s, b_s = _f(a, fmt), _f(b, fmt)
        ratio = f"{b / a:.3f}" if isinstance(a, float) and isinstance(b, float) and a else ""
        print(f"| {label} | {a_s} | {b_s} | {ratio} |")
    print()
    for name, s in runs.items():
        print(f"Tape events, {name} model:\n")
        print("| position [m] | reached [s] | broke [s] | held [ms] | peak load [N] |\n|---|---|---|---|---|")
        for t in s.tapes:
            print(
                f"| {t.position_m:.1f} | {_f(t.t_reach_s, '.4f')} | {_f(t.t_break_s, '.4f')} | "
                f"{_f(t.substage_b_ms, '.2f')} | {_f(t.peak_tension_N, '.0f')} |"
            )
        print()
        for w in s.warnings:
            print(f"warning ({name}): {w}\n")


def tie_strengths(path: Path) -> None:
    """The reduced model over tie strengths: where the ties start to hold, and where they stall."""
    print("## Tie strength (reduced model)\n")
    print(
        "| break strength [N] | tapes broken | held, longest [ms] | extraction time [s] | dv [m/s] | "
        "snatch [N] | stagnated |\n|---|---|---|---|---|---|---|"
    )
    for fb in TIE_STRENGTHS_N:
        s = simulate(load_config(path, [f"tapes.break_strength_N={fb}"]), "reduced", record=False).summary
        held = max((t.substage_b_ms or 0.0) for t in s.tapes)
        print(
            f"| {fb:.0f} | {s.tapes_broken} / {s.tapes_total} | {held:.2f} | {_f(s.extraction_time_s, '.3f')} | "
            f"{_f(s.straightening_dv_m_s, '.1f')} | {_f(s.snatch_load_N, '.0f')} | {'yes' if s.stagnated else 'no'} |"
        )
    print()


LEVERS = (
    ("as designed", []),
    ("smaller pilot chute (CdS 0.4 / 0.7 m^2)", ["pilot_chute.cds_steady_m2=0.4", "pilot_chute.cds_peak_m2=0.7"]),
    ("larger pilot chute (CdS 0.9 / 1.5 m^2)", ["pilot_chute.cds_steady_m2=0.9", "pilot_chute.cds_peak_m2=1.5"]),
    ("lighter drogue side (2.5 kg)", ["pilot_chute.mass_kg=2.5"]),
    ("heavier drogue side (5.0 kg)", ["pilot_chute.mass_kg=5.0"]),
    ("more store drag (CdS 0.6 m^2)", ["payload.cds_m2=0.6"]),
    ("16 lines", ["lines.n_lines=16"]),
    ("container friction 300 N", ["pack.friction_N=300"]),
)


def levers(path: Path) -> None:
    """The reduced model with one design parameter changed at a time."""
    print("## Design levers (reduced model)\n")
    print(
        "| change | extraction time [s] | dv [m/s] | snatch [N] | per line [N] | strain [%] |\n"
        "|---|---|---|---|---|---|"
    )
    for label, sets in LEVERS:
        s = simulate(load_config(path, sets), "reduced", record=False).summary
        print(
            f"| {label} | {_f(s.extraction_time_s, '.3f')} | {_f(s.straightening_dv_m_s, '.1f')} | "
            f"{s.snatch_load_N:.0f} | {s.max_line_tension_N:.0f} | {100 * s.max_line_strain:.2f} |"
        )
    print()


def main() -> None:
    cfg = load_config(EXAMPLE)
    print(f"# {EXAMPLE.relative_to(ROOT)}, chuteline {__version__}\n")
    derived(cfg)
    both_models(cfg)
    tie_strengths(EXAMPLE)
    levers(EXAMPLE)


if __name__ == "__main__":
    main()
