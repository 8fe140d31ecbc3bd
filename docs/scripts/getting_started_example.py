"""The numbers of docs/GETTING_STARTED.md's worked example, regenerated.

Runs examples/my_system.yaml on the reduced and the lumped model, and the reduced model over
a few tie strengths and with one design parameter changed at a time, and prints every table
the page quotes (Markdown), with the notes its text draws on. With ``--write`` it also puts
each table into the page, between the markers ``<!-- example: NAME -->`` and
``<!-- /example -->``; the numbers in the page's prose are then checked by hand against the
printed notes. Rerun it whenever the models or the example change:

    python docs/scripts/getting_started_example.py --write
"""

from __future__ import annotations

import math
import re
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
PAGE = ROOT / "docs" / "GETTING_STARTED.md"
TIE_STRENGTHS_N = (400.0, 1500.0, 3000.0, 4500.0, 6000.0)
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
#: the page's tables, by marker name, filled by the functions below
BLOCK_NAMES = ("derived", "both-models", "tape-events", "tie-strength", "levers")


def _f(x: float | None, fmt: str) -> str:
    return "-" if x is None else format(x, fmt)


def derived(cfg) -> list[str]:
    """The system's derived properties: what the model makes of the inputs."""
    mu = mass_per_length_kg_m(cfg.lines)
    m_line = mu * cfg.lines.length_m
    M = reduced_mass_kg(cfg.payload.mass_kg + cfg.pack.mass_kg, cfg.pilot_chute.mass_kg + m_line)
    ea = axial_stiffness_N(cfg.lines)
    t_f = inflation_time_s(cfg.pilot_chute, cfg.flight.v0_m_s)
    return [
        "| quantity | value |",
        "|---|---|",
        f"| bundle mass per length mu | {1000 * mu:.2f} g/m |",
        f"| bundle mass m_line = mu L | {m_line:.3f} kg |",
        f"| bundle stiffness EA | {ea / 1000:.0f} kN |",
        f"| whole-line stiffness EA / L | {ea / cfg.lines.length_m / 1000:.1f} kN/m |",
        f"| wave speed sqrt(EA / mu) | {wave_speed_m_s(cfg.lines):.0f} m/s |",
        f"| wave impedance sqrt(EA mu) | {math.sqrt(ea * mu):.0f} N s/m |",
        f"| reduced mass at line stretch M | {M:.2f} kg |",
        f"| m_line / M | {m_line / M:.3f} |",
        f"| pilot-chute inflation time t_f | {1000 * t_f:.0f} ms |",
    ]


ROWS = (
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
    ("largest line strain [%]", "max_line_strain", "pct"),
    ("line strength margin", "line_strength_margin", "+.2f"),
    ("tapes broken", "tapes_broken", "d"),
)


def _tape_table(s) -> list[str]:
    out = ["| position [m] | reached [s] | broke [s] | held [ms] | peak load [N] |", "|---|---|---|---|---|"]
    for t in s.tapes:
        out.append(
            f"| {t.position_m:.1f} | {_f(t.t_reach_s, '.4f')} | {_f(t.t_break_s, '.4f')} | "
            f"{_f(t.substage_b_ms, '.2f')} | {_f(t.peak_tension_N, '.0f')} |"
        )
    return out


def both_models(cfg, notes: list[str]) -> dict[str, list[str]]:
    """The summary of one run per model, side by side, and the tape events."""
    t_f = inflation_time_s(cfg.pilot_chute, cfg.flight.v0_m_s)
    notes.append(f"inflation window [0, t_f + 3 sigma] = [0, {t_f + 3 * cfg.pilot_chute.sigma_s:.3f}] s")
    runs = {}
    for model in ("reduced", "lumped"):
        t0 = time.perf_counter()
        runs[model] = simulate(cfg, model, record=False).summary
        print(f"{model}: {time.perf_counter() - t0:.1f} s wall (first call includes compilation)", file=sys.stderr)
    r, lu = runs["reduced"], runs["lumped"]
    table = ["| quantity | reduced | lumped | lumped / reduced |", "|---|---|---|---|"]
    for label, key, fmt in ROWS:
        a, b = getattr(r, key, None), getattr(lu, key, None)
        if fmt == "pct":
            a_s = _f(None if a is None else 100 * a, ".2f")
            b_s = _f(None if b is None else 100 * b, ".2f")
        else:
            a_s, b_s = _f(a, fmt), _f(b, fmt)
        ratio = f"{b / a:.3f}" if isinstance(a, float) and isinstance(b, float) and a else ""
        table.append(f"| {label} | {a_s} | {b_s} | {ratio} |")
    notes.append("tape events, lumped model:")
    notes += _tape_table(lu)
    for name, s in runs.items():
        notes += [f"warning ({name}): {w}" for w in s.warnings]
    return {"both-models": table, "tape-events": _tape_table(r)}


def tie_strengths(path: Path) -> list[str]:
    """The reduced model over tie strengths: where the ties start to hold, and where they stall."""
    out = [
        "| break strength [N] | tapes broken | held, longest [ms] | extraction time [s] | dv [m/s] | "
        "snatch [N] | stagnated |",
        "|---|---|---|---|---|---|---|",
    ]
    for fb in TIE_STRENGTHS_N:
        s = simulate(load_config(path, [f"tapes.break_strength_N={fb}"]), "reduced", record=False).summary
        held = max((t.substage_b_ms or 0.0) for t in s.tapes)
        out.append(
            f"| {fb:.0f} | {s.tapes_broken} / {s.tapes_total} | {held:.2f} | {_f(s.extraction_time_s, '.3f')} | "
            f"{_f(s.straightening_dv_m_s, '.1f')} | {_f(s.snatch_load_N, '.0f')} | {'yes' if s.stagnated else 'no'} |"
        )
    return out


def levers(path: Path) -> list[str]:
    """The reduced model with one design parameter changed at a time."""
    out = [
        "| change | extraction time [s] | dv [m/s] | snatch [N] | per line [N] | strain [%] |",
        "|---|---|---|---|---|---|",
    ]
    for label, sets in LEVERS:
        s = simulate(load_config(path, sets), "reduced", record=False).summary
        out.append(
            f"| {label} | {_f(s.extraction_time_s, '.3f')} | {_f(s.straightening_dv_m_s, '.1f')} | "
            f"{s.snatch_load_N:.0f} | {s.max_line_tension_N:.0f} | {100 * s.max_line_strain:.2f} |"
        )
    return out


def blocks() -> tuple[dict[str, list[str]], list[str]]:
    """Every table of the page by marker name, and the notes its prose draws on."""
    cfg = load_config(EXAMPLE)
    notes: list[str] = []
    out = {"derived": derived(cfg), **both_models(cfg, notes)}
    out["tie-strength"] = tie_strengths(EXAMPLE)
    out["levers"] = levers(EXAMPLE)
    return out, notes


def marker(name: str) -> re.Pattern[str]:
    """The page's region for a table: from its opening marker to the closing one."""
    return re.compile(rf"(<!-- example: {re.escape(name)} -->\n)(.*?)(<!-- /example -->)", re.S)


def write_page(tables: dict[str, list[str]], page: Path = PAGE) -> None:
    """Replace each marked table of the page with its regenerated text."""
    text = page.read_text()
    for name, lines in tables.items():
        pattern = marker(name)
        if not pattern.search(text):
            raise SystemExit(f"{page}: no marker '<!-- example: {name} -->'")
        body = "\n".join(lines)
        text = pattern.sub(lambda m, body=body: m[1] + body + "\n" + m[3], text)
    page.write_text(text)


def main() -> None:
    tables, notes = blocks()
    print(f"# {EXAMPLE.relative_to(ROOT)}, chuteline {__version__}\n")
    for name in BLOCK_NAMES:
        print(f"## {name}\n")
        print("\n".join(tables[name]) + "\n")
    print("## notes\n")
    print("\n".join(notes))
    if "--write" in sys.argv[1:]:
        write_page(tables)
        print(f"\nwrote the tables into {PAGE.relative_to(ROOT)}", file=sys.stderr)


if __name__ == "__main__":
    main()
