"""Fit the presets' unknown parameters to the paper's timings AND loads, on the lumped model.

Run: ``python docs/scripts/calibrate_presets.py [--samples 300] [--full 40] [--refine 120]
[--friction-law proportional_stowed|constant] [--floor] [--ba] [--paper-diameter] [--no-screen]
[--converge 0.01]
[--start JSON] [--log FILE]``.
Runtime on the idle 2-core machine: ~1.6 s per fully evaluated candidate (five lumped runs,
two processes), ~0.6 s per screened one; the defaults take about 10 min (3-4 x that under
load). docs/dev/calibration_0.1.0.md logs the searches run with it.

The lumped-mass line model (the reference) is run on paper-tapes6 (G1) at the Table 6
strengths 1500 / 2500 / 3000 / 3500 N and on paper-notape with the candidate values
(numerical damping 0). Fixed: every value of docs/CALIBRATION.md's "fixed" table, the pack
friction law (``--friction-law``), the strain limit (``--strain-limit``) and the rated
strength E A strain_limit. Fitted (log space, ranges in PARAMS): line diameter, Young's
modulus, tangential Cd_t (<= 0.1), drogue-side mass, pack friction (with the whole line
stowed), payload mass, and with the fading friction law the payload's drag area; with
``--floor`` the fading law's floor ``pack.friction_floor_fraction`` (0.05-1), with ``--ba`` the
line's internal damping BA (0.1-0.5 N s per line: a loss factor BA omega_1 / EA of ~1-5 % at
the 24 m line's fundamental, textile cords' range), and with ``--paper-diameter`` the
diameter stays the paper's node mass (1.107 mm, the bundle's 0.16 kg).

Cost (every term ~1 at its tolerance):
- extraction time at 1500 / 2500 N against Table 6 (scale 2 %), dv (scale 5 %);
- the G1 snatch against Table 5's 3860 N and the no-tape snatch against Fig. 9's 4095 N
  (scale 5 %); the six-tape reduction against 5.5 % (scale 2.5 %, i.e. the 3-8 % band);
- the two ends' snatch peaks against each other (scale 5 %);
- F_crit in 2500-3000 N (all tapes break at 2500 N, the run stagnates at 3000 N) and the
  stagnation at 3500 N with 2 of 6 tapes broken: 25 for each miss;
- the presets' largest line strain (G1 and no tapes) above 0.97 x the strain limit:
  ((strain - 0.97 limit) / 0.1 %)^2;
- a payload drag area above the one that balances its weight at v0 (scale 5 %).
``--weight W`` multiplies the timing and snatch-load terms by W (the loads and the Table 6
timings rank above the tapes' effects).

Method: a Latin-hypercube search (screened on the two snatch runs unless ``--no-screen``),
the best evaluated in full, then a shrinking random local search from the best.

Convergence screen (``--converge``, default 0.01): a candidate that would become the best is
first rerun on G1 (1500 N) and on paper-notape with the step halved (``lumped.dt_safety``
0.35) and with the node count doubled (244 and 200), at the t_end of the convergence test
(1.2 s); if t_extract, dv or the snatch moves by more than that fraction it is rejected.
The shipped set must pass at 0.002 (tests/unit/test_lumped.py); the script prints the
best set's moves at the end.
"""

from __future__ import annotations

import argparse
import json
import math
from multiprocessing import Pool

import numpy as np
from scipy.stats import qmc

from chuteline import load_config
from chuteline.errors import ChutelineError
from chuteline.line_bundle import paper_diameter_m
from chuteline.models.lumped import simulate_lumped

PARAMS = [  # dotted path, low, high (log space)
    ("lines.diameter_m", 0.7e-3, 1.6e-3),
    ("lines.elastic_modulus_Pa", 1.4e9, 35e9),
    ("lines.cd_tangential", 0.008, 0.1),
    ("pilot_chute.mass_kg", 2.0, 6.0),
    ("pack.friction_N", 150.0, 1500.0),
    ("payload.mass_kg", 70.0, 250.0),
    ("payload.cds_m2", 0.02, 1.0),
]
OPTIONAL = {  # added to PARAMS by --floor / --ba
    "floor": ("pack.friction_floor_fraction", 0.05, 1.0),
    "ba": ("lines.damping_BA_Ns", 0.1, 0.5),
}
FIXED = ["lumped.numerical_damping_ratio=0"]
FRICTION_LAW = ["pack.friction_law=proportional_stowed"]  # set by --friction-law
STRAIN_LIMIT = 0.04
LIMIT = [STRAIN_LIMIT]  # lines.strain_limit of the fit (--strain-limit)
WEIGHT = [1.0]  # weight of the Table 6 timings and the two snatch loads (--weight)

T1500, DV1500, T2500, DV2500 = 1.048, 25.60, 1.249, 22.12  # paper Table 6 (Table 5 G1)
SNATCH_G1_N, SNATCH_NOTAPE_N = 3860.0, 4095.0  # paper Table 5 G1, Fig. 9


def terminal_cds_m2(cfg) -> float:
    """Payload drag area at which its drag balances its weight at v0, 2 M g / (rho v0^2), m^2."""
    f = cfg.flight
    return 2 * cfg.payload.mass_kg * f.g_m_s2 / (f.air_density_kg_m3 * f.v0_m_s**2)


def overrides(values) -> list[str]:
    """The candidate's dotted overrides, with the rated strength E A strain_limit per line."""
    named = {p: v for (p, _, _), v in zip(PARAMS, values, strict=True)}
    d, e = named.get("lines.diameter_m", paper_diameter_m()), named["lines.elastic_modulus_Pa"]
    rated = e * math.pi * d * d / 4 * LIMIT[0]
    sets = [f"{p}={v:.6g}" for (p, _, _), v in zip(PARAMS, values, strict=True)]
    return sets + FIXED + FRICTION_LAW + [f"lines.strain_limit={LIMIT[0]}", f"lines.rated_strength_N={rated:.6g}"]


def _run(preset: str, sets: list[str], t_end: float):
    s = simulate_lumped(load_config(preset, sets + [f"solver.t_end_s={t_end}"]), record=False).summary
    return {
        "t": s.extraction_time_s,
        "dv": s.straightening_dv_m_s,
        "snatch": s.snatch_load_N,
        "pay": s.snatch_load_payload_end_N,
        "pilot": s.snatch_load_pilot_end_N,
        "strain": s.max_line_strain,
        "broken": s.tapes_broken,
        "stag": s.stagnated,
    }


CONV_CHECKS = (  # label, preset, overrides of the convergence test (tests/unit/test_lumped.py)
    ("g1 step halved", "paper-tapes6", ["tapes.break_strength_N=1500", "lumped.dt_safety=0.35"]),
    ("g1 nodes doubled", "paper-tapes6", ["tapes.break_strength_N=1500", "lumped.n_nodes=244"]),
    ("notape step halved", "paper-notape", ["lumped.dt_safety=0.35"]),
    ("notape nodes doubled", "paper-notape", ["lumped.n_nodes=200"]),
)
CONV_T_END = 1.2  # the convergence test's t_end


def convergence(values) -> dict:
    """Largest relative move of t_extract, dv, snatch of G1 and paper-notape under each check."""
    sets = overrides(values)
    out = {}
    try:
        ref = {
            "paper-tapes6": _run("paper-tapes6", sets + ["tapes.break_strength_N=1500"], CONV_T_END),
            "paper-notape": _run("paper-notape", sets, CONV_T_END),
        }
        for label, preset, ex in CONV_CHECKS:
            r, b = _run(preset, sets + ex, CONV_T_END), ref[preset]
            if any(r[k] is None or b[k] is None for k in ("t", "dv", "snatch")):
                out[label] = 1.0
            else:
                out[label] = max(abs(_rel(r[k], b[k])) for k in ("t", "dv", "snatch"))
    except ChutelineError:
        out["error"] = 1.0
    return out


def evaluate(values, full: bool = True) -> dict:
    """Lumped metrics of one candidate: the snatch runs, and with ``full`` the strength runs."""
    sets = overrides(values)
    cfg = load_config("paper-tapes6", sets)
    out: dict = {"cds": cfg.payload.cds_m2, "cds_terminal": terminal_cds_m2(cfg)}
    try:
        out["g1"] = _run("paper-tapes6", sets + ["tapes.break_strength_N=1500"], 2.0)
        out["notape"] = _run("paper-notape", sets, 2.0)
        if full:
            out["f2500"] = _run("paper-tapes6", sets + ["tapes.break_strength_N=2500"], 2.5)
            out["f3000"] = _run("paper-tapes6", sets + ["tapes.break_strength_N=3000"], 3.5)
            out["f3500"] = _run("paper-tapes6", sets + ["tapes.break_strength_N=3500"], 3.5)
    except ChutelineError as exc:
        out["error"] = str(exc)
    return out


def _rel(a, b):
    return (a - b) / b


def cost(m: dict) -> float:
    if "error" in m or "g1" not in m:
        return 1e6
    g1, nt = m["g1"], m["notape"]
    if g1["stag"] or g1["t"] is None or nt["t"] is None or g1["snatch"] is None:
        return 1e4
    c = (_rel(g1["t"], T1500) / 0.02) ** 2 + (_rel(g1["dv"], DV1500) / 0.05) ** 2
    c += (_rel(g1["snatch"], SNATCH_G1_N) / 0.05) ** 2 + (_rel(nt["snatch"], SNATCH_NOTAPE_N) / 0.05) ** 2
    c *= WEIGHT[0]  # the loads and the 1500 N timing come before the tapes' effects (--weight)
    red = 1 - g1["snatch"] / nt["snatch"]
    c += ((red - 0.055) / 0.025) ** 2
    for r in (g1, nt):
        c += ((r["pay"] - r["pilot"]) / max(r["pay"], r["pilot"]) / 0.05) ** 2
    strain = max(g1["strain"], nt["strain"])  # the presets' (a 3000-3500 N tape may load the line more)
    if "f2500" in m:
        a, b, d = m["f2500"], m["f3000"], m["f3500"]
        if a["stag"] or a["t"] is None:
            c += 25 + 2 * 25
        else:
            c += WEIGHT[0] * ((_rel(a["t"], T2500) / 0.02) ** 2 + (_rel(a["dv"], DV2500) / 0.05) ** 2)
        c += 25 * (not b["stag"]) + 25 * (not d["stag"]) + 25 * (d["broken"] != 2)
    c += (max(0.0, strain - 0.97 * LIMIT[0]) / 0.001) ** 2
    c += (max(0.0, m["cds"] / m["cds_terminal"] - 1.0) / 0.05) ** 2
    return float(c)


def _eval_full(v):
    return evaluate(v, True)


def _eval_screen(v):
    return evaluate(v, False)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--samples", type=int, default=400, help="Latin-hypercube points (screened)")
    ap.add_argument("--full", type=int, default=40, help="screened points evaluated in full")
    ap.add_argument(
        "--screen",
        action=argparse.BooleanOptionalAction,
        default=True,
        help="screen the search on the two snatch runs (--no-screen: evaluate every point in full)",
    )
    ap.add_argument("--refine", type=int, default=120, help="local-search candidates")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--procs", type=int, default=2)
    ap.add_argument("--start", type=str, default=None, help="JSON list of values to refine from (skips the LHS)")
    ap.add_argument("--strain-limit", type=float, default=STRAIN_LIMIT, help="lines.strain_limit (material)")
    ap.add_argument("--e-max", type=float, default=None, help="upper bound of E, Pa")
    ap.add_argument("--friction-law", choices=["constant", "proportional_stowed"], default="proportional_stowed")
    ap.add_argument("--log", type=str, default=None, help="append every evaluation as a JSON line")
    ap.add_argument("--floor", action="store_true", help="search pack.friction_floor_fraction (fading law)")
    ap.add_argument("--ba", action="store_true", help="search lines.damping_BA_Ns")
    ap.add_argument("--weight", type=float, default=1.0, help="weight of the timings and the snatch loads")
    ap.add_argument("--paper-diameter", action="store_true", help="keep lines.diameter_m at the paper's node mass")
    ap.add_argument("--converge", type=float, default=0.01, help="convergence screen: largest move (0: off)")
    args = ap.parse_args()
    if args.paper_diameter:
        PARAMS[:] = [p for p in PARAMS if p[0] != "lines.diameter_m"]
    for flag in ("floor", "ba"):
        if getattr(args, flag):
            PARAMS.append(OPTIONAL[flag])
    FRICTION_LAW[0] = f"pack.friction_law={args.friction_law}"
    LIMIT[0] = args.strain_limit
    WEIGHT[0] = args.weight
    if args.e_max:
        PARAMS[1] = (PARAMS[1][0], PARAMS[1][1], args.e_max)
    if args.friction_law == "constant":  # the payload's drag stays the paper's (eq. 13: none)
        PARAMS[:] = [p for p in PARAMS if p[0] != "payload.cds_m2"]
    lo = np.log([p[1] for p in PARAMS])
    hi = np.log([p[2] for p in PARAMS])
    rng = np.random.default_rng(args.seed)
    log = open(args.log, "a") if args.log else None  # noqa: SIM115

    def converged(v) -> bool:
        if not args.converge:
            return True
        conv = convergence(v)
        worst = max(conv.values())
        print(f"    convergence screen: largest move {worst:.4f}", flush=True)
        if log:
            log.write(json.dumps({"values": list(map(float, v)), "convergence": conv}) + "\n")
            log.flush()
        return worst <= args.converge

    def record(vals, ms, costs):
        if log:
            for v, m, c in zip(vals, ms, costs, strict=True):
                log.write(json.dumps({"values": list(map(float, v)), "cost": c, "metrics": m}) + "\n")
            log.flush()

    with Pool(args.procs) as pool:
        if args.start:
            best_v = np.array(json.loads(args.start), dtype=float)
            best_m = pool.map(_eval_full, [best_v])[0]
            best_c = cost(best_m)
        else:
            u = qmc.LatinHypercube(d=len(PARAMS), seed=args.seed).random(args.samples)
            cand = np.exp(lo + u * (hi - lo))
            if args.screen:
                ms = pool.map(_eval_screen, list(cand), chunksize=4)
                cs = [cost(m) for m in ms]
                record(cand, ms, cs)
                top = [cand[i] for i in np.argsort(cs)[: args.full]]
            else:
                top = list(cand)
            ms = pool.map(_eval_full, top, chunksize=2)
            cs = [cost(m) for m in ms]
            record(top, ms, cs)
            best_v, best_m, best_c = None, None, 1e9
            for i in np.argsort(cs)[:8]:  # the best candidate that passes the convergence screen
                if converged(top[i]):
                    best_v, best_m, best_c = top[i], ms[i], cs[i]
                    break
            if best_v is None:
                i = int(np.argmin(cs))
                best_v, best_m, best_c = top[i], ms[i], cs[i]
                print("no candidate of the eight best passes the convergence screen; refining from the best")
            print(f"after the search: cost {best_c:.3f}", flush=True)
        step = 0.15
        n_batch = args.procs
        for it in range(0, args.refine, n_batch):
            z = np.log(best_v)
            trial = [np.exp(np.clip(z + step * rng.standard_normal(len(PARAMS)), lo, hi)) for _ in range(n_batch)]
            ms = pool.map(_eval_full, trial)
            cs = [cost(m) for m in ms]
            record(trial, ms, cs)
            j = int(np.argmin(cs))
            if cs[j] < best_c and converged(trial[j]):
                best_v, best_m, best_c = trial[j], ms[j], cs[j]
                print(f"  {it}: cost {best_c:.3f} {json.dumps(list(map(float, best_v)))}", flush=True)
            elif it and it % 20 == 0:
                step = max(0.02, 0.7 * step)
    print(f"best cost {best_c:.3f}")
    for (p, _, _), v in zip(PARAMS, best_v, strict=True):
        print(f"  {p} = {v:.5g}")
    print(json.dumps(best_m, indent=1))
    print("convergence of the best set (largest relative move of t_extract, dv, snatch; 0.002 to ship):")
    for label, move in convergence(best_v).items():
        print(f"  {label}: {move:.5f}")


if __name__ == "__main__":
    main()
