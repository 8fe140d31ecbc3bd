"""Numbers behind docs/LUMPED_MODEL.md section 5 that compare_models.py does not print.

Usage: ``python docs/scripts/lumped_consistency.py`` (about 30 s).

- the reduced model's extraction time and dv at ``reduced.release_energy_returned`` = 0, 0.2
  (the preset's fitted value) and 0.4, against the lumped model, paper-tapes6 at 1500 and
  2500 N (lumped vs reduced, as in compare_models.py);
- tape reach and break times of both models at 1500 and 2500 N;
- the state of the lumped line 2 ms before stretch (mean tension of the deployed line and the
  spread of its nodes' speeds: how much the tape-break waves still ring);
- the largest dT/dt, where and when (paper-notape; paper-tapes6 at 1500 and 2500 N);
- stagnation at 3000 and 3500 N: which tape holds, and when;
- the critical tape strength of both models (bisection in 2000-4000 N to 10 N).
"""

from __future__ import annotations

import numpy as np

from chuteline.config import load_config, load_raw
from chuteline.models import simulate
from chuteline.studies.tape_strength import critical_strength


def pct(a: float, b: float) -> str:
    return f"{100.0 * (a / b - 1.0):+.1f} %"


def main() -> None:
    print("| tapes | r | t_extract reduced [s] | lumped vs it | dv reduced [m/s] | lumped vs it |")
    print("|---|---|---|---|---|---|")
    lumped = {}
    for fb in (1500, 2500):
        ov = [f"tapes.break_strength_N={fb}"]
        lum = simulate(load_config("paper-tapes6", ov), "lumped")
        lumped[fb] = lum
        s = lum.summary
        for r in (0.0, 0.2, 0.4):
            red = simulate(load_config("paper-tapes6", [*ov, f"reduced.release_energy_returned={r}"]), "reduced")
            q = red.summary
            print(
                f"| {fb} N | {r:g} | {q.extraction_time_s:.4f} | {pct(s.extraction_time_s, q.extraction_time_s)} | "
                f"{q.straightening_dv_m_s:.2f} | {pct(s.straightening_dv_m_s, q.straightening_dv_m_s)} |"
            )
    print()
    for fb, lum in lumped.items():
        red = simulate(load_config("paper-tapes6", [f"tapes.break_strength_N={fb}"]), "reduced").summary
        s = lum.summary
        print(f"{fb} N, tape: reach lumped / reduced [s], break - reach lumped / reduced [ms]")
        for i, (a, b) in enumerate(zip(s.tapes, red.tapes, strict=True)):
            print(
                f"  {i + 1}: {a.t_reach_s:.4f} / {b.t_reach_s:.4f}, "
                f"{1e3 * (a.t_break_s - a.t_reach_s):.1f} / {1e3 * (b.t_break_s - b.t_reach_s):.1f}"
            )
        fr = lum.fields.sel(time=s.extraction_time_s - 0.002, method="nearest")
        dep = fr["alpha"].values > 0
        sp = np.hypot(fr["v_x_m_s"].values, fr["v_y_m_s"].values)[dep]
        print(
            f"  2 ms before stretch: mean tension of the deployed line {fr['tension_N'].values[dep].mean():.0f} N, "
            f"node speeds spread over {sp.max() - sp.min():.1f} m/s; last break {s.tapes[-1].t_break_s:.3f} s, "
            f"stretch {s.extraction_time_s:.3f} s"
        )
    print()
    runs = [("paper-notape", simulate(load_config("paper-notape"), "lumped"))]
    runs += [(f"paper-tapes6 {fb} N", lum) for fb, lum in lumped.items()]
    for label, lum in runs:
        ex = lum.summary.extra
        print(
            f"{label}: largest dT/dt {ex['max_dT_dt_N_per_s'] / 1e6:.2f} MN/s at s = {ex['max_dT_dt_s_norm']:.2f}, "
            f"t = {ex['max_dT_dt_time_s']:.3f} s (stretch {lum.summary.extraction_time_s:.3f} s)"
        )
    print()
    for fb in (3000, 3500):
        cfg = load_config("paper-tapes6", [f"tapes.break_strength_N={fb}"])
        for model in ("reduced", "lumped"):
            s = simulate(cfg, model).summary
            held = [i + 1 for i, e in enumerate(s.tapes) if e.t_reach_s is not None and e.t_break_s is None]
            print(
                f"{fb} N {model}: broken {s.tapes_broken}/{s.tapes_total}, tape {held} holds (peak "
                f"{max(e.peak_tension_N or 0 for e in s.tapes if e.t_break_s is None):.0f} N), "
                f"stagnation {s.stagnation_time_s:.3f} s"
            )
    print()
    for model in ("reduced", "lumped"):
        f_crit, hist = critical_strength(load_raw("paper-tapes6"), model, 2000.0, 4000.0, tol=10.0)
        ok = max(f for f, extracted in hist if extracted)
        print(f"critical strength {model}: {f_crit:.0f} N (last extracting {ok:.0f} N)")


if __name__ == "__main__":
    main()
