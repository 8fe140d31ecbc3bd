"""The adequacy rule (chuteline.adequacy) against measured reduced/lumped differences.

Draws N random configurations (seeded) over a wide range of systems, runs both models on each,
and prints a Markdown table: the rule's impact ratio iota = Z dv / F_snatch (its expected
snatch excess of the lumped model), the measured excess, the extraction-time and dv
differences, the release-recoil flag, and the verdict; then the rule's residuals.

Run: ``python docs/scripts/model_adequacy.py [N] [SEED]`` (default 60 configurations, seed 12;
~1 s per configuration).
"""

from __future__ import annotations

import math
import sys

import numpy as np

from chuteline.adequacy import assess
from chuteline.config import Config, load_config
from chuteline.models import simulate


def random_config(rng: np.random.Generator) -> Config:
    """One system: line 6-30 m, 4-16 lines of 0.8-2 mm, E 2-25 GPa, Cd_t 0.01-0.5 (log-uniform),
    pilot chute 1-6 kg with CdS 0.2-1.5 m^2 (overshoot x1-6), pack friction 50-600 N (constant
    or fading as the pack empties), 0-6 evenly spaced tapes of 300-3000 N, payload 50-200 kg,
    30-70 m/s on a 30-90 deg path. Strength and strain limits are lifted (no warnings)."""
    length = rng.uniform(6, 30)
    n_tapes = int(rng.integers(0, 7))
    cds = rng.uniform(0.2, 1.5)
    ov = [
        f"lines.length_m={length:.4f}",
        f"lines.n_lines={int(rng.integers(4, 17))}",
        f"lines.diameter_m={rng.uniform(0.0008, 0.002):.6f}",
        f"lines.elastic_modulus_Pa={rng.uniform(2e9, 25e9):.4g}",
        f"lines.cd_tangential={math.exp(rng.uniform(math.log(0.01), math.log(0.5))):.4f}",
        f"pilot_chute.mass_kg={rng.uniform(1, 6):.3f}",
        f"pilot_chute.cds_steady_m2={cds:.3f}",
        f"pilot_chute.cds_peak_m2={cds * rng.uniform(1, 6):.3f}",
        f"pack.friction_N={rng.uniform(50, 600):.1f}",
        f"pack.friction_law={'constant' if rng.random() < 0.6 else 'proportional_stowed'}",
        f"tapes.positions_m={[round(length * (j + 1) / (n_tapes + 1), 4) for j in range(n_tapes)]}",
        f"tapes.break_strength_N={rng.uniform(300, 3000):.0f}",
        f"payload.mass_kg={rng.uniform(50, 200):.1f}",
        f"flight.v0_m_s={rng.uniform(30, 70):.2f}",
        f"flight.flight_path_angle_deg={rng.uniform(30, 90):.1f}",
        "lines.rated_strength_N=1e5",
        "lines.strain_limit=1",
    ]
    return load_config("paper-notape", ov)


def _rel(a: float | None, b: float | None) -> float | None:
    return None if a is None or b is None else a / b - 1.0


def _f(x: float | None, pct: bool = True) -> str:
    if x is None:
        return "-"
    return f"{100 * x:+.1f}" if pct else f"{x:.3f}"


def main(n: int = 60, seed: int = 12) -> None:
    rng = np.random.default_rng(seed)
    print(
        "| # | L m | tapes | F_b N | friction | iota (rule) % | snatch lumped/reduced - 1 % | "
        "t_ext red/lum - 1 % | dv red/lum - 1 % | recoil flag | tapes broken red / lum | verdict |"
    )
    print("|---|---|---|---|---|---|---|---|---|---|---|---|")
    res, dt_flag, dt_ok = [], [], []
    for k in range(n):
        c = random_config(rng)
        red = simulate(c, "reduced", record=False).summary
        lum = simulate(c, "lumped", record=False).summary
        a = assess(c, red)
        dsn = _rel(lum.snatch_load_N, red.snatch_load_N)
        dt = _rel(red.extraction_time_s, lum.extraction_time_s)
        ddv = _rel(red.straightening_dv_m_s, lum.straightening_dv_m_s)
        if dsn is not None and a.impact_ratio is not None:
            res.append(dsn - a.impact_ratio)
        if dt is not None:
            (dt_flag if a.recoil_tapes else dt_ok).append((abs(dt), abs(ddv)))
        verdict = "lumped" if a.use_lumped else "reduced"
        fb = c.tapes.break_strength_N[0] if c.tapes.count else 0.0
        print(
            f"| {k} | {c.lines.length_m:.1f} | {c.tapes.count} | {fb:.0f} | "
            f"{'fading' if c.pack.friction_law != 'constant' else 'constant'} | {_f(a.impact_ratio)} | {_f(dsn)} | "
            f"{_f(dt)} | {_f(ddv)} | {'yes' if a.recoil_tapes else 'no'} | {red.tapes_broken} / {lum.tapes_broken} | "
            f"{verdict}{' (stagnated)' if red.stagnated else ''} |"
        )
    r = np.array(res)
    print()
    print(
        f"snatch rule, {len(r)} runs with a snatch in both models: measured - predicted excess: "
        f"mean {100 * r.mean():+.1f} %, RMS {100 * math.sqrt(np.mean(r**2)):.1f} %, "
        f"max |.| {100 * np.abs(r).max():.1f} %"
    )
    for label, rows in (("recoil flag set", dt_flag), ("recoil flag not set", dt_ok)):
        if rows:
            m = np.array(rows)
            print(
                f"{label}: {len(m)} runs, largest |extraction-time difference| {100 * m[:, 0].max():.1f} %, "
                f"largest |dv difference| {100 * m[:, 1].max():.1f} %"
            )


if __name__ == "__main__":
    main(*(int(a) for a in sys.argv[1:3]))
