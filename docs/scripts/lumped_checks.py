"""Measured values behind docs/LUMPED_MODEL.md sections 3 and 4 (step, RK2, verification tests).

Usage: ``python docs/scripts/lumped_checks.py`` (about 30 s with a warm numba cache).

Prints, with the current defaults:

- the default step of paper-tapes6 at 122 nodes against the stability limit and the segment
  period P (section 3);
- the energy growth of explicit RK2 (Heun) on the line's linear chain, 3000 steps, with the
  line's own damping, at P / 20, P / 10, P / 9, P / 8 and the default step, using the unit
  test's own ``_rk2_chain``; and the production kernel's energy band at its default step,
  undamped, every mode excited (``test_symplectic_step_stable_where_rk2_blows_up``);
- the values the verification tests of ``tests/unit/test_lumped.py`` assert on (wave speed,
  plateau, momentum, energy, the snatch against the characteristics);
- the clean problem: a taut line between the payload and the pilot chute closing at the lumped
  dv of paper-tapes6, lumped (zeta_num = 0.1 and 0) against the exact undamped continuous line;
- the characteristics' check values of MODEL.md (m_line / M = 0.001, 0.01, 0.1).
"""

from __future__ import annotations

import dataclasses
import importlib.util
import math
import sys
import time
from pathlib import Path

import numpy as np

from chuteline.config import load_config
from chuteline.continuous_line import snatch_characteristics
from chuteline.models import lumped as LM

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "tests" / "unit"))  # the tests' helpers (lumped_lines.py)
_spec = importlib.util.spec_from_file_location("test_lumped", ROOT / "tests" / "unit" / "test_lumped.py")
TL = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(TL)

# the default line bundle, as the tests define it
CFG, EA, MU, L, C_WAVE, Z, TAU = TL.CFG, TL.EA, TL.MU, TL.L, TL.C_WAVE, TL.Z, TL.TAU


def step_and_rk2() -> None:
    n = 122
    l0 = L / (n - 1)
    ba = TL.default_ba(n)
    period = LM.segment_period_s(l0, EA, MU)
    m_node = np.full(n, MU * l0)
    lim = LM.stability_limit_s(m_node, np.full(n - 1, l0), EA, ba)
    prob = LM.build_problem(load_config("paper-tapes6"))
    dt = prob.dt_s
    zeta_line = CFG.lines.damping_BA_Ns * CFG.lines.n_lines / (l0 * Z)
    print("## Section 3: step (paper-tapes6, 122 nodes)\n")
    print(f"EA = {EA:.1f} N, mu = {MU:.5f} kg/m, c = {C_WAVE:.1f} m/s, Z = sqrt(EA mu) = {Z:.2f} N s/m")
    print(f"L / c = {TAU * 1e3:.2f} ms")
    print(f"m_line = mu L = {MU * L:.4f} kg, zeta of the line's own BA at the highest mode = {zeta_line:.4f}")
    print(f"BA_eff = {ba:.4f} N s, P = {period:.4e} s, limit (uniform line) = {lim:.4e} s = {lim / period:.4f} P")
    print(f"build_problem: dt_limit = {prob.dt_limit_s:.4e} s, dt = {dt:.4e} s = {dt / prob.dt_limit_s:.3f} limit")
    print(f"  = {dt / period:.4f} P = P / {period / dt:.2f}")
    c_line = CFG.lines.damping_BA_Ns * CFG.lines.n_lines / l0
    print("\n| dt | dt [s] | RK2 energy after 3000 steps / initial |\n|---|---|---|")
    dt_default = CFG.lumped.dt_safety * lim
    for label, h in (
        ("P / 20", period / 20),
        ("P / 10", period / 10),
        ("P / 9", period / 9),
        ("P / 8", period / 8),
        (f"default ({CFG.lumped.dt_safety} x limit)", dt_default),
    ):
        g = TL._rk2_chain(n, h, 3000, c_line, np.random.default_rng(1))
        print(f"| {label} | {h:.3e} | {g:.3g} |")
    # the kernel, undamped, at the default step (as in the unit test)
    rng = np.random.default_rng(1)
    tp = TL.taut_line_problem(
        EA_N=EA, mu_kg_m=MU, length_m=L, n=n, m_end_kg=1e9, m_body_kg=None, dv_m_s=0.0,
        t_end_s=4000 * dt_default, BA_Ns=0.0, field_dt_s=1.0,
    )  # fmt: skip
    tp = dataclasses.replace(
        tp, dt_s=dt_default, y0=tp.y0 * 1.01, vy0=0.05 * rng.standard_normal(n) * (np.arange(n) > 0)
    )
    ts = LM.timeseries_dataset(LM.run_problem(tp))
    e = (ts["kinetic_J"] + ts["elastic_J"]).values - ts["elastic_J"].values[0]
    dev = max(abs(e.min() / e[0] - 1), abs(e.max() / e[0] - 1))
    print(f"\nkernel, undamped, default step, 4000 steps, as the test: energy within {dev:.2e} of its start")
    ke_end = 0.5e9 * tp.vy0[-1] ** 2
    print(f"  (the far end's 1e9 kg moves at {tp.vy0[-1]:+.3f} m/s: its kinetic energy is {ke_end:.3g} J")
    print(f"  of the {e[0]:.3g} J measured)")
    # the same without the heavy end's velocity: the chain's own perturbation energy
    for steps in (4000, 40000):
        vy0 = tp.vy0.copy()
        vy0[-1] = 0.0
        tq = TL.taut_line_problem(
            EA_N=EA, mu_kg_m=MU, length_m=L, n=n, m_end_kg=1e9, m_body_kg=None, dv_m_s=0.0,
            t_end_s=steps * dt_default, BA_Ns=0.0, field_dt_s=1.0,
        )  # fmt: skip
        # the blow-up guard counts no initial elastic energy as supplied: switched off here
        tq = dataclasses.replace(LM.with_changes(tq, blowup_factor=1e30), dt_s=dt_default, y0=tq.y0 * 1.01, vy0=vy0)
        ts = LM.timeseries_dataset(LM.run_problem(tq))
        e = (ts["kinetic_J"] + ts["elastic_J"]).values - ts["elastic_J"].values[0]
        print(f"  far end at rest, {steps} steps: energy / start in [{e.min() / e[0]:.3f}, {e.max() / e[0]:.3f}]")
    print()


def wave_and_plateau() -> tuple[float, float]:
    n, v = 200, 5.0
    prob = TL.taut_line_problem(
        EA_N=EA, mu_kg_m=MU, length_m=L, n=n, m_end_kg=1e9, m_body_kg=None, dv_m_s=v,
        t_end_s=1.8 * TAU, BA_Ns=TL.default_ba(n), onset_s=0.0, field_dt_s=TAU / 500,
    )  # fmt: skip
    f = LM.fields_dataset(LM.run_problem(prob))
    t, T = f["time"].values, f["tension_N"].values
    plateau = v * Z
    arr = []
    for s_at in (0.25, 0.75):
        i = int(round(s_at * (n - 1)))
        arr.append(t[int(np.argmax(T[:, i] >= 0.5 * plateau))])
    speed = 0.5 * L / (arr[1] - arr[0])
    i = int(round(0.25 * (n - 1)))
    w = (t > 0.5 * TAU) & (t < 1.6 * TAU)
    return speed / C_WAVE - 1, np.mean(T[w, i]) / plateau - 1


def momentum_drift() -> float:
    cfg = load_config(
        "paper-tapes6",
        ["flight.g_m_s2=0", "pack.friction_N=20", "tapes.break_strength_N=80", "solver.t_end_s=1.5"],
    )
    prob = LM.with_changes(LM.build_problem(cfg), rho_kg_m3=0.0, ft_kg_m2=0.0, fn_kg_m2=0.0)
    vy0 = prob.vy0.copy()
    vy0[-1] += 30.0
    res = LM.result_from_run(LM.run_problem(dataclasses.replace(prob, vy0=vy0)))
    ts = res.timeseries
    px, py = ts["momentum_x_kg_m_s"].values, ts["momentum_y_kg_m_s"].values
    assert res.summary.tapes_broken == cfg.tapes.count and res.summary.extraction_time_s is not None
    return float(np.max(np.hypot(px - px[0], py - py[0])) / math.hypot(px[0], py[0]))


def energy_residual() -> tuple[float, float, float, float]:
    ts = LM.simulate_lumped(load_config("paper-tapes6", ["solver.t_end_s=1.4"])).timeseries
    gained = (ts["kinetic_J"] + ts["elastic_J"] - ts["kinetic_J"][0] - ts["elastic_J"][0]).values
    lost = (ts["damping_J"] + ts["drag_J"] + ts["friction_J"] + ts["pickup_J"]).values
    wg = ts["work_gravity_J"].values
    resid = gained + lost - wg
    own = (ts["damping_J"] + ts["friction_J"] + ts["pickup_J"]).values
    return float(resid[-1]), float(resid[-1] / wg[-1]), float(np.max(np.abs(resid)) / own[-1]), float(wg[-1])


def damping(n: int, kind: str | bool) -> float:
    """BA of the checks: none, the line's own (the default), or with zeta_num = 0.1 added."""
    if not kind:
        return 0.0
    ba = TL.default_ba(n)
    return ba + (ZETA_NUM * (L / (n - 1)) * Z if kind == "num" else 0.0)


ZETA_NUM = 0.1  # the optional numerical damping shown beside the default


def snatch_vs_characteristics() -> None:
    dv = 10.0
    print("| case | m_line / M | n = 50 | 100 | 200 | 400 |\n|---|---|---|---|---|---|")
    for label, onset_tr, damped in (
        ("smooth onset (3 transits), undamped", 3.0, False),
        ("sudden onset, undamped", 0.0, False),
        ("sudden onset, the line's BA (default)", 0.0, "line"),
        ("sudden onset, zeta_num = 0.1", 0.0, "num"),
    ):
        for ratio in (0.01, 0.1):
            m_end = MU * L / ratio
            t_end = 1.6 * 0.5 * math.pi * math.sqrt(m_end * L / EA)
            ex = snatch_characteristics(
                EA, MU, L, None, m_end, dv, t_end, onset_s=onset_tr * TAU, n_per_transit=800
            ).peak_N
            errs = [
                TL.peak_tension(n, m_end, dv, t_end, damping(n, damped), onset_tr * TAU) / ex - 1
                for n in (50, 100, 200, 400)
            ]
            print(f"| {label} | {ratio} | " + " | ".join(f"{100 * e:+.2g} %" for e in errs) + " |")


def clean_problem() -> None:
    cfg = load_config("paper-tapes6")
    s = LM.simulate_lumped(load_config("paper-tapes6", ["solver.t_end_s=1.2"])).summary
    dv = s.straightening_dv_m_s
    m0, m1 = cfg.payload.mass_kg + cfg.pack.mass_kg, cfg.pilot_chute.mass_kg
    t_end = 1.5 * 0.5 * math.pi * math.sqrt(m1 * L / EA) + 4 * TAU
    ex = snatch_characteristics(EA, MU, L, m0, m1, dv, t_end, n_per_transit=1000)
    print(f"\n## Clean problem: taut line, {m0:g} kg and {m1:g} kg closing at {dv:.3f} m/s (lumped dv, paper-tapes6)\n")
    print(f"exact undamped continuous line: {ex.peak_N:.1f} N", end="")
    print(f" (massless spring {ex.massless_peak_N:.1f} N, ratio {ex.ratio:.4f})")
    print("\n| n | lumped, zeta_num = 0.1 [N] | vs exact | lumped, line's BA only [N] | vs exact |")
    print("|---|---|---|---|---|")
    ba_line = CFG.lines.damping_BA_Ns * CFG.lines.n_lines
    for n in (122, 244, 488, 976):
        p1 = TL.peak_tension(n, m1, dv, t_end, damping(n, "num"), 0.0, m_body=m0)
        p0 = TL.peak_tension(n, m1, dv, t_end, ba_line, 0.0, m_body=m0)
        e1, e0 = 100 * (p1 / ex.peak_N - 1), 100 * (p0 / ex.peak_N - 1)
        print(f"| {n} | {p1:.0f} | {e1:+.1f} % | {p0:.0f} | {e0:+.1f} % |")


def main() -> None:
    t0 = time.perf_counter()
    step_and_rk2()
    print("## Section 4: verification tests (tests/unit/test_lumped.py)\n")
    sp, pl = wave_and_plateau()
    print(f"front speed vs sqrt(EA/mu) (n = 200, 5 m/s): {100 * sp:+.2f} %; plateau vs v sqrt(EA mu): {pl:+.1e}")
    print(f"momentum drift / total (no gravity/drag, 6 tapes broken, stretched): {momentum_drift():.1e}")
    r, r_wg, r_own, wg = energy_residual()
    print(f"energy residual (paper-tapes6, t_end 1.4 s): {r:.1f} J = {r_wg:.1e} of the work of gravity ({wg:.0f} J);")
    print(f"  max |residual| / the line's own dissipation = {100 * r_own:.3f} %\n")
    snatch_vs_characteristics()
    clean_problem()
    print("\ncharacteristics, one heavy end, peak / massless:", end="")
    for ratio in (0.001, 0.01, 0.1):
        m1 = MU * L / ratio
        t_end = 1.6 * 0.5 * math.pi * math.sqrt(m1 * L / EA)
        print(f" {snatch_characteristics(EA, MU, L, None, m1, 10.0, t_end, n_per_transit=800).ratio:.4f}", end="")
    print(f"\n\n({time.perf_counter() - t0:.0f} s)")


if __name__ == "__main__":
    main()
