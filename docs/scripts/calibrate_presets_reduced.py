"""Fit the presets' unknown parameters to the paper's Table 5/6 timings (reduced model): the shipped set.

Run: ``python docs/scripts/calibrate_presets_reduced.py [--samples 300] [--seed 0]`` (about 7 min). The
fit with the loads among the targets, on the lumped model, is ``calibrate_presets.py``.

The reduced model as shipped (tape contact 'impedance', release 'elastic' with the preset's
``reduced.release_energy_returned``) is run at the Table 6 strengths on paper-tapes6 with the
candidate values. Fixed: the line diameter (the paper's node mass, ``paper_diameter_m()``) and
every value of docs/CALIBRATION.md's "fixed" table. Fitted: pilot-chute mass, pack friction,
Young's modulus (the bundle's stiffness), tangential Cd_t and payload mass. Cost: squared
misfits of extraction time (scale 0.02 s) and dv (scale 1 m/s) at 500 / 1500 / 2500 N (1500 N
weighted 3x), plus 50 for a wrong stagnation verdict or a wrong broken count (6/6, 6/6, 6/6,
2/6 at 3500 N). Method: a Latin-hypercube random search in log space, then Nelder-Mead from the
five best. Prints the best values and their cost; the presets carry the rounded result.
"""

from __future__ import annotations

import argparse

import numpy as np
from scipy.optimize import minimize
from scipy.stats import qmc

from chuteline import load_config
from chuteline.config import apply_overrides, load_raw
from chuteline.errors import ChutelineError
from chuteline.line_bundle import paper_diameter_m
from chuteline.models.reduced import simulate_reduced
from chuteline.studies.tape_strength import all_break, critical_strength

# Paper Table 6 (Table 5 G1 at 1500 N): break strength, t_extract [s], dv [m/s], broken, weight.
TARGETS = [
    (500, 1.000, 26.87, 6, 1.0),
    (1500, 1.048, 25.60, 6, 3.0),
    (2500, 1.249, 22.12, 6, 1.0),
    (3500, None, None, 2, 1.0),
]
PARAMS = [  # dotted path, low, high (searched in log space)
    ("pilot_chute.mass_kg", 0.5, 6.0),
    ("pack.friction_N", 50.0, 800.0),
    ("lines.elastic_modulus_Pa", 1.4e9, 2.0e10),
    ("lines.cd_tangential", 0.005, 0.5),
    ("payload.mass_kg", 50.0, 400.0),
]


F_CRIT_TARGET_N = 2800.0  # inside the paper's 2500-3000 N, off the cliff at 2500 N
F_CRIT_SCALE_N = 100.0


def critical_strength_N(sets: list[str], lo: float = 1500.0, hi: float = 4500.0, tol: float = 25.0) -> float:
    """F_crit by the tape-strength study's bisection, N (lo if lo already stagnates, hi if hi does not)."""
    raw = apply_overrides(load_raw("paper-tapes6"), sets)
    if not all_break(raw, lo, "reduced"):
        return lo
    if all_break(raw, hi, "reduced"):
        return hi
    return critical_strength(raw, "reduced", lo, hi, tol)[0]


def cost(values: np.ndarray, extra: list[str], verbose: bool = False) -> float:
    sets = [f"{p}={v:.6g}" for (p, _, _), v in zip(PARAMS, values, strict=True)]
    sets += [f"lines.diameter_m={paper_diameter_m()}"] + extra
    total = 0.0
    try:
        fcrit = critical_strength_N(sets)
    except ChutelineError:
        return 1e6
    total += ((fcrit - F_CRIT_TARGET_N) / F_CRIT_SCALE_N) ** 2
    if verbose:
        print("F_crit", fcrit)
    for fb, te, dv, nb, w in TARGETS:
        try:
            s = simulate_reduced(
                load_config("paper-tapes6", sets + [f"tapes.break_strength_N={fb}"]), record=False
            ).summary
        except ChutelineError:
            return 1e6
        if verbose:
            print(fb, s.extraction_time_s, s.straightening_dv_m_s, s.tapes_broken, s.stagnated)
        if te is None:
            total += 50.0 * (not s.stagnated) + 50.0 * (s.tapes_broken != nb)
            continue
        if s.stagnated or s.extraction_time_s is None:
            total += 50.0 + 50.0 * (s.tapes_broken != nb)
            continue
        total += 50.0 * (s.tapes_broken != nb)
        total += w * (((s.extraction_time_s - te) / 0.02) ** 2 + ((s.straightening_dv_m_s - dv) / 1.0) ** 2)
    return total


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--samples", type=int, default=300)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--set", action="append", default=[], help="extra dotted.path=value for every run")
    args = ap.parse_args()
    lo = np.log([p[1] for p in PARAMS])
    hi = np.log([p[2] for p in PARAMS])
    u = qmc.LatinHypercube(d=len(PARAMS), seed=args.seed).random(args.samples)
    cand = np.exp(lo + u * (hi - lo))
    costs = np.array([cost(c, args.set) for c in cand])
    best = None
    for i in np.argsort(costs)[:5]:
        f = lambda z: cost(np.exp(np.clip(z, lo, hi)), args.set)  # noqa: E731
        r = minimize(f, np.log(cand[i]), method="Nelder-Mead", options={"maxfev": 400, "xatol": 1e-3, "fatol": 1e-3})
        if best is None or r.fun < best.fun:
            best = r
    assert best is not None
    vals = np.exp(np.clip(best.x, lo, hi))
    print(f"best cost {best.fun:.3f}")
    for (p, _, _), v in zip(PARAMS, vals, strict=True):
        print(f"  {p} = {v:.5g}")
    cost(vals, args.set, verbose=True)


if __name__ == "__main__":
    main()
