"""The lumped-mass line model against references not written here (docs/LUMPED_MODEL.md section 9).

- MoorDyn (an independent lumped-mass cable code, ``moordyn`` dev dependency): a taut-line
  snatch and a line towing the pilot chute through air under gravity; tension traces at three
  points, RMS difference as % of the plateau.
- The exact pay-out tension mu u^2 of an inextensible line drawn from a frictionless pack.
- The impact tension v sqrt(EA mu) and its arrival time L / c.
- The spring-mass snatch with pre-tension, T0 + dv sqrt(k M), in the light-line limit.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from lumped_lines import line_constants, pulled_line_field, taut_line_problem
from moordyn_reference import LineCase, run_moordyn

from chuteline.config import load_config
from chuteline.line_bundle import (
    internal_damping_Ns,
    mass_per_length_kg_m,
)
from chuteline.models import lumped as LM

PRESET = load_config("paper-tapes6")
EA, MU, L, C, Z, TAU = line_constants(PRESET.lines)
BA = internal_damping_Ns(PRESET.lines)
# the paper's line damping for the textbook wave fronts (undamped); the preset's BA spreads a
# front over ~BA / sqrt(EA mu), a segment's length
BA_PAPER = internal_damping_Ns(PRESET.lines.model_copy(update={"damping_BA_Ns": 0.0099}))
RHO = PRESET.flight.air_density_kg_m3
G = PRESET.flight.g_m_s2
N_LINES, D_LINE = PRESET.lines.n_lines, PRESET.lines.diameter_m


def lumped_traces(case: LineCase, t_end_s: float, out_dt_s: float, nodes: list[int], x0, y0, dt_safety: float = 0.1):
    """The same case in the lumped kernel from the node positions x0, y0 (m, y up): times and
    node tensions at the given nodes, N."""
    prob = taut_line_problem(
        EA_N=case.EA_N, mu_kg_m=case.mu_kg_m, length_m=case.length_m, n=case.n_seg + 1,
        m_end_kg=case.m_end_kg, m_body_kg=None, dv_m_s=case.v_pull_m_s, t_end_s=t_end_s,
        BA_Ns=case.BA_Ns, onset_s=case.onset_s, dt_safety=dt_safety, field_dt_s=out_dt_s,
    )  # fmt: skip
    # the line in the x-y plane as MoorDyn laid it in x-z (end A at the origin), pulled along -x
    prob = dataclasses.replace(prob, x0=np.asarray(x0, dtype=float), y0=np.asarray(y0, dtype=float))
    prob = LM.with_changes(
        prob, drive_dvx_m_s=-case.v_pull_m_s, drive_dvy_m_s=0.0, g_y_m_s2=-case.g_m_s2, rho_kg_m3=case.rho_kg_m3,
        ft_kg_m2=0.5 * case.rho_kg_m3 * math.pi * case.cd_d_tangential_m,
        fn_kg_m2=0.5 * case.rho_kg_m3 * case.cd_d_normal_m,
        cds_steady_m2=case.cds_end_m2, cds_peak_m2=case.cds_end_m2, ramp_s=1e-12,
    )  # fmt: skip
    f = LM.fields_dataset(LM.run_problem(prob))
    return f["time"].values, f["tension_N"].values[:, nodes]


def compare(case: LineCase, t_end_s: float, plateau_N: float | None, dt_safety: float = 0.1) -> list[float]:
    """RMS difference lumped - MoorDyn at s = 1/4, 1/2, 3/4, % of the plateau (None: of each
    point's largest MoorDyn tension)."""
    nodes = [case.n_seg // 4, case.n_seg // 2, 3 * case.n_seg // 4]
    out_dt = t_end_s / 2000
    md = run_moordyn(case, t_end_s, out_dt / 4, nodes)
    t_lm, T_lm = lumped_traces(case, t_end_s, out_dt, nodes, md.x0_m, md.z0_m, dt_safety)
    keep = t_lm >= md.t_s[0]
    rms = []
    for q in range(len(nodes)):
        ref = np.interp(t_lm[keep], md.t_s, md.tension_N[:, q])
        scale = plateau_N if plateau_N is not None else float(np.max(md.tension_N[:, q]))
        rms.append(100 * float(np.sqrt(np.mean((T_lm[keep, q] - ref) ** 2))) / scale)
    return rms


SNATCH = LineCase(EA_N=EA, mu_kg_m=MU, length_m=L, n_seg=40, m_end_kg=PRESET.pilot_chute.mass_kg, BA_Ns=BA,
                  v_pull_m_s=26.0, onset_s=0.0)  # fmt: skip
TOW = LineCase(
    EA_N=EA, mu_kg_m=MU, length_m=L, n_seg=40, m_end_kg=PRESET.pilot_chute.mass_kg, BA_Ns=BA, g_m_s2=G,
    rho_kg_m3=RHO, cd_d_normal_m=PRESET.lines.cd_normal * N_LINES * D_LINE,
    cd_d_tangential_m=PRESET.lines.cd_tangential * N_LINES * D_LINE, cds_end_m2=PRESET.pilot_chute.cds_steady_m2,
    v_pull_m_s=30.0, onset_s=0.05,
)  # fmt: skip


@pytest.mark.slow
def test_taut_line_snatch_matches_moordyn():
    """Line between a sudden pull (26 m/s) and the 3.4 kg pilot chute, 4 transits, 40 segments."""
    pytest.importorskip("moordyn")
    rms = compare(SNATCH, 4 * TAU, SNATCH.v_pull_m_s * Z)
    assert max(rms) < 0.5, rms


@pytest.mark.slow
def test_towed_line_with_drag_and_gravity_matches_moordyn():
    """The line towing the pilot chute at 30 m/s through air, sagging under gravity, 0.4 s."""
    pytest.importorskip("moordyn")
    rms = compare(TOW, 0.4, None)
    assert max(rms) < 1.0, rms


# ---------------------------------------------------------------- analytical references


def payout_errors(u0: float = 40.0, n: int = 200) -> dict[str, float]:
    """A frictionless pack, no gravity or drag: the pilot chute, thrown back at u0, draws line.

    Inextensible line (the bundle is 10^4 times stiffer than the tension here): the momentum of
    pilot chute + line out is conserved, (M + mu l) u = M u0, so l(t) solves
    M l + mu l^2 / 2 = M u0 t; the tension where the line leaves the pack is mu u^2, and at the
    pilot chute M mu u^2 / (M + mu l). Returns the largest relative errors of l(t), and of the
    two tensions averaged over 5 ms windows (the lumped line draws one node at a time).
    """
    cfg = load_config(
        "paper-notape",
        ["pack.friction_N=0", "flight.g_m_s2=0", "solver.t_end_s=0.25", f"lumped.n_nodes={n}",
         "solver.output_dt_s=1e-4", "lumped.output_dt_s=1e-5"],
    )  # fmt: skip
    mu = mass_per_length_kg_m(cfg.lines)
    # an inertial pack
    prob = LM.with_changes(LM.build_problem(cfg), rho_kg_m3=0.0, ft_kg_m2=0.0, fn_kg_m2=0.0, m_body_kg=1e9)
    M = cfg.pilot_chute.mass_kg
    vx, vy = prob.vx0.copy(), prob.vy0.copy()
    vx[-1] -= u0 * prob.p["e_x"]  # the pilot chute leaves the mouth backwards at u0
    vy[-1] -= u0 * prob.p["e_y"]
    res = LM.result_from_run(LM.run_problem(dataclasses.replace(prob, vx0=vx, vy0=vy)))
    ts, f = res.timeseries, res.fields

    def exact(t):
        l_ex = (-M + np.sqrt(M * M + 2 * mu * M * u0 * t)) / mu
        u = M * u0 / (M + mu * l_ex)
        return l_ex, mu * u**2, M * mu * u**2 / (M + mu * l_ex)

    t = ts["time"].values
    l_ex, _, top_ex = exact(t)
    sel = (t > 0.02) & (l_ex < 0.9 * cfg.lines.length_m)
    err_l = float(np.max(np.abs(ts["extracted_length_m"].values[sel] / l_ex[sel] - 1)))
    # pilot-chute end, and the lowest elastic segment (the line just out of the mouth)
    tf = f["time"].values
    el = f["segment_elastic"].values.astype(bool)
    Tseg = f["segment_tension_N"].values
    low = np.array([Tseg[k, int(np.argmax(el[k]))] for k in range(len(tf))])
    lf, mouth_ex, _ = exact(tf)
    top = ts["tension_pilot_end_N"].values
    err_top = err_mouth = 0.0
    w_ts, w_f = 50, int(round(5e-3 / res.summary.extra["dt_s"]))
    idx = np.nonzero(sel)[0]
    for k in range(0, len(idx) - w_ts, w_ts):
        q = idx[k : k + w_ts]
        err_top = max(err_top, abs(np.mean(top[q]) / np.mean(top_ex[q]) - 1))
    idf = np.nonzero((tf > 0.02) & (lf < 0.9 * cfg.lines.length_m))[0]
    for k in range(0, len(idf) - w_f, w_f):
        q = idf[k : k + w_f]
        err_mouth = max(err_mouth, abs(np.mean(low[q]) / np.mean(mouth_ex[q]) - 1))
    return {"length": err_l, "pilot_end": float(err_top), "mouth": float(err_mouth)}


def test_payout_tension_is_mu_u_squared_without_friction():
    e = payout_errors()
    assert e["length"] < 0.002, e
    assert e["mouth"] < 0.02, e
    assert e["pilot_end"] < 0.02, e


def impact_errors(v: float = 5.0, n: int = 241) -> dict[str, float]:
    """Taut line, far end held, near end pulled suddenly at v: T = v sqrt(EA mu) behind a front
    that moves at c = sqrt(EA / mu) and reaches the far end at L / c, where it doubles.

    Returns the largest errors: arrival (half-plateau crossing) at s = 1/4, 1/2, 3/4 and at the
    far end, in units of L / c; plateau behind the front and the doubled tension at the far
    end, relative.
    """
    f = pulled_line_field(
        EA_N=EA, mu_kg_m=MU, length_m=L, n=n, v_m_s=v, BA_Ns=BA_PAPER, t_end_s=1.5 * TAU, field_dt_s=TAU / 1000
    )
    t = f["time"].values
    T = f["segment_tension_N"].values
    mid = f["segment_mid_s_norm"].values
    plateau = v * Z
    e_arr = e_pl = 0.0
    for s in (0.25, 0.5, 0.75, 1.0):
        j = int(np.argmin(np.abs(mid - s)))
        arrive = t[int(np.argmax(T[:, j] >= 0.5 * plateau))]
        e_arr = max(e_arr, abs(arrive - mid[j] * TAU) / TAU)
        if s < 1.0:
            behind = (t > mid[j] * TAU + 0.1 * TAU) & (t < (2 - mid[j]) * TAU - 0.1 * TAU)
            e_pl = max(e_pl, abs(np.mean(T[behind, j]) / plateau - 1))
    e_double = abs(np.mean(T[t > 1.2 * TAU, -1]) / (2 * plateau) - 1)
    return {"arrival": float(e_arr), "plateau": float(e_pl), "doubled": float(e_double)}


def test_impact_tension_and_arrival_time():
    e = impact_errors()
    assert e["arrival"] < 0.01, e
    assert e["plateau"] < 0.01, e
    assert e["doubled"] < 0.02, e


def spring_mass_peak(ratio: float = 1e-3, dv: float = 2.0, n: int = 41) -> tuple[float, float, float]:
    """A light line (m_line / M = ratio) hangs the mass M at its static stretch (T0 = M g); its
    top is then pulled up at dv, ramped over 3 transits. Returns the lumped peak, the
    spring-mass value T0 + dv sqrt(k M) (k = EA / L) and T0, N."""
    M = MU * L / ratio
    k = EA / L
    t_end = 0.6 * math.pi * math.sqrt(M / k) + 3 * TAU
    prob = taut_line_problem(
        EA_N=EA, mu_kg_m=MU, length_m=L, n=n, m_end_kg=M, m_body_kg=None, dv_m_s=dv,
        t_end_s=t_end, BA_Ns=0.0, onset_s=3 * TAU, field_dt_s=t_end,
    )  # fmt: skip
    # hang the line down from the body (node 0 at y = 0), each segment at its static stretch
    below = np.cumsum(prob.m_node[::-1])[::-1]  # mass at and below each node
    T_seg = G * below[1:]  # segment j carries nodes j+1 .. n-1
    y = -np.concatenate([[0.0], np.cumsum(prob.l0 * (1 + T_seg / EA))])
    prob = LM.with_changes(dataclasses.replace(prob, y0=y), g_y_m_s2=-G, drive_dvy_m_s=dv)  # up, away from M
    peak = float(LM.run_problem(prob).res["snatch_N"])
    T0 = G * M
    return peak, T0 + dv * math.sqrt(k * M), T0


def test_spring_mass_snatch_with_pretension():
    peak, expected, T0 = spring_mass_peak()
    assert peak == pytest.approx(expected, rel=0.01)
    assert abs(peak - (expected - T0)) > 0.5 * T0  # the pre-tension term matters here
