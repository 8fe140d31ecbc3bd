"""How much the release option's fitted energy fraction r matters, against the lumped model.

Prints a Markdown table: extraction time, dv and snatch of the reduced model with
``reduced.release`` = absorb (r = 0) and elastic with r = 0.1, 0.2 (the shipped value), 0.4,
and of the lumped model, on paper-tapes6 at 1500 / 2500 N with the shipped constant friction
and with friction that fades as the stowed length shrinks (``pack.friction_law:
proportional_stowed``). Differences are relative to the lumped model.

Run: ``python docs/scripts/release_fraction.py`` (4 lumped runs, 16 reduced).
"""

from __future__ import annotations

from chuteline.config import load_config
from chuteline.models import simulate

CASES = {
    "1500 N": ["tapes.break_strength_N=1500"],
    "2500 N": ["tapes.break_strength_N=2500"],
    "1500 N, fading friction": ["tapes.break_strength_N=1500", "pack.friction_law=proportional_stowed"],
    "2500 N, fading friction": ["tapes.break_strength_N=2500", "pack.friction_law=proportional_stowed"],
}
RELEASES = {
    "absorb (r = 0)": ["reduced.release=absorb"],
    **{
        f"elastic r = {r:g}": ["reduced.release=elastic", f"reduced.release_energy_returned={r}"]
        for r in (0.1, 0.2, 0.4)
    },
}


def _pct(a: float | None, b: float | None) -> str:
    if a is None or b is None:
        return "-"
    return f"{100.0 * (a / b - 1.0):+.1f} %"


def main() -> None:
    print("| case | release | t_extract s | dv m/s | snatch N | d t | d dv | d snatch | tapes broken |")
    print("|---|---|---|---|---|---|---|---|---|")
    for case, ov in CASES.items():
        lum = simulate(load_config("paper-tapes6", ov), "lumped", record=False).summary
        rows = [("lumped", lum)]
        for name, rov in RELEASES.items():
            rows.append((name, simulate(load_config("paper-tapes6", [*ov, *rov]), "reduced", record=False).summary))
        for name, s in rows:
            t, dv, sn = s.extraction_time_s, s.straightening_dv_m_s, s.snatch_load_N
            print(
                f"| {case} | {name} | {t or float('nan'):.4f} | {dv or float('nan'):.2f} | {sn or float('nan'):.0f} | "
                f"{_pct(t, lum.extraction_time_s)} | {_pct(dv, lum.straightening_dv_m_s)} | "
                f"{_pct(sn, lum.snatch_load_N)} | {s.tapes_broken}/{s.tapes_total} |"
            )


if __name__ == "__main__":
    main()
