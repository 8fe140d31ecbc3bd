"""Measured values of docs/LUMPED_MODEL.md section 9 (validation against independent references).

Usage: ``python docs/scripts/lumped_validation.py`` (about 30 s; needs the dev dependency
``moordyn`` for the first table).

Uses the measurement functions of ``tests/unit/test_lumped_validation.py``, so the numbers are
those the tests assert on:

- the lumped model against MoorDyn (taut-line snatch, towed line with drag and gravity): RMS
  difference of the tension at s = 1/4, 1/2, 3/4, % of the plateau, at three steps;
- the pay-out of a frictionless pack against the exact inextensible solution (mu u^2);
- the impact tension v sqrt(EA mu) and its arrival at L / c;
- the spring-mass snatch with pre-tension T0 + dv sqrt(k M).
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "tests" / "unit"))
import test_lumped_validation as V  # noqa: E402  (the tests' measurement functions)


def main() -> None:
    t0 = time.perf_counter()
    print("| case | lumped step / stability limit | s = 1/4 | s = 1/2 | s = 3/4 |\n|---|---|---|---|---|")
    for name, case, t_end, plateau in (
        ("taut-line snatch (26 m/s sudden pull, 3.4 kg end, 4 L / c), % of v sqrt(EA mu)", V.SNATCH, 4 * V.TAU,
         V.SNATCH.v_pull_m_s * V.Z),
        ("towed line (30 m/s over 50 ms, drag, gravity, 0.4 s), % of the largest tension", V.TOW, 0.4, None),
    ):  # fmt: skip
        for sf in (0.7, 0.35, 0.1):
            rms = V.compare(case, t_end, plateau, sf)
            print(f"| {name} | {sf} | " + " | ".join(f"{r:.2f} %" for r in rms) + " |")
    print("\nPay-out from a frictionless pack (u0 = 40 m/s), largest relative error")
    print("| n | extracted length l(t) | mu u^2 at the mouth (5 ms means) | M mu u^2 / (M + mu l) at the pilot chute |")
    print("|---|---|---|---|")
    for n in (100, 200, 400):
        e = V.payout_errors(n=n)
        print(f"| {n} | {100 * e['length']:.3f} % | {100 * e['mouth']:.2f} % | {100 * e['pilot_end']:.2f} % |")
    e = V.impact_errors()
    print(f"\nImpact (n = 241, 5 m/s): arrival error {100 * e['arrival']:.2f} % of L / c; plateau {e['plateau']:.1e}; "
          f"doubled at the held end {e['doubled']:.1e}")  # fmt: skip
    print("\nSpring-mass snatch with pre-tension (dv = 2 m/s, n = 41)")
    print("| m_line / M | lumped peak [N] | T0 + dv sqrt(k M) [N] | T0 [N] | difference |\n|---|---|---|---|---|")
    for r in (1e-3, 1e-2):
        peak, ex, T0 = V.spring_mass_peak(ratio=r)
        print(f"| {r:g} | {peak:.1f} | {ex:.1f} | {T0:.1f} | {100 * (peak / ex - 1):+.2f} % |")
    print(f"\n({time.perf_counter() - t0:.0f} s)")


if __name__ == "__main__":
    main()
