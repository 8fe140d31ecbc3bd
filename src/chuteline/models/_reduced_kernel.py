"""Compiled physics of the reduced two-body model: its stages, forces, right-hand side and event functions.

The equations are those of :mod:`chuteline.models.reduced` (MODEL.md section 4), held once,
compiled with numba, for both integrators: the compiled Dormand-Prince 5(4) of
:mod:`chuteline.models._dopri5` (which takes :func:`rhs` and :func:`events` as arguments) and
``scipy.integrate.solve_ivp(method="DOP853")`` (the reference, used in the tests to check the
compiled integrator).

State y (12): x_p, v_p, x_d, v_d, then integrated budgets: work of gravity, work of drag,
friction, pickup and damper dissipation (J), and the external impulse (N s), then the pilot
chute's own position and velocity x_c, v_c (equal to x_d, v_d while it is attached to the
extracted line; docs/REDUCED_MODEL.md, "The pilot chute on a tension-only line").

A stage is described to the compiled functions by the mode vector ``m`` (:data:`MODE_FIELDS`)
and the physics by the parameter vector ``p`` (:data:`PARAM_FIELDS`); the event functions
fill one slot per :class:`Event`, and :data:`EVENT_TABLE` says which slots each stage watches.
"""

from __future__ import annotations

import math
from enum import IntEnum

import numpy as np
from numba import njit

from chuteline.models import _common as C
from chuteline.models._dopri5 import solve

XP, VP, XD, VD, WG, WD, DF, DP, DD, IE, XC, VC = range(12)
N_STATE = 12


class Stage(IntEnum):
    """The stages of the reduced model (docs/REDUCED_MODEL.md, "Stages")."""

    STICK = 0  # pack friction holds the line; the bodies move together
    A = 1  # the line pays out, slack, sep = l
    SLACK = 2  # the drogue side has caught up: sep < l, no force
    B = 3  # a tape holds the line at l_i: spring-damper
    S = 4  # the whole line is out: the snatch spring-damper


STICK, A, SLACK, B, S = (int(s) for s in Stage)
#: the stages' names, by code (the time series' ``stage`` flag meanings)
STAGES = tuple(s.name if s.name in ("A", "B", "S") else s.name.lower() for s in Stage)


class Event(IntEnum):
    """The event slots of :func:`events`, one per meaning; at one instant the lower slot wins."""

    REACH = 0  # A: sep = the next stop (a tape or L), up
    HALT = 1  # A: v_rel = 0, down
    SLIDE = 2  # stick: the pull T_c reaches the pack friction, up
    UNLOAD = 3  # stick: T_c = 0, down (only with line out)
    CONTACT = 4  # slack, or B / S slack: sep = l, up
    SLACKEN = 5  # B / S taut: sep = l, down
    BREAK = 6  # B taut: T = F_break, up
    PEAK = 7  # B / S taut: dT/dt = 0, down (a tension maximum, recorded)
    STOP = 8  # B: v_rel = 0, down (recorded)
    PILOT = 9  # every stage: T_top = 0 while attached, x_c - x_d = 0 while free, down


N_EV = len(Event)

#: Which slots each stage watches: (stage, taut or None for both, event, direction, terminal).
#: Further conditions: UNLOAD only with line out (l > 0), BREAK only with a tape holding.
EVENT_TABLE: tuple[tuple[int, bool | None, Event, float, bool], ...] = (
    (A, None, Event.REACH, 1.0, True),
    (A, None, Event.HALT, -1.0, True),
    (STICK, None, Event.SLIDE, 1.0, True),
    (STICK, None, Event.UNLOAD, -1.0, True),
    (SLACK, None, Event.CONTACT, 1.0, True),
    (B, False, Event.CONTACT, 1.0, True),
    (S, False, Event.CONTACT, 1.0, True),
    (B, True, Event.SLACKEN, -1.0, True),
    (S, True, Event.SLACKEN, -1.0, True),
    (B, True, Event.BREAK, 1.0, True),
    (B, True, Event.PEAK, -1.0, False),
    (S, True, Event.PEAK, -1.0, False),
    (B, None, Event.STOP, -1.0, False),
)

#: The mode vector m of the compiled functions: stage code, the held (or last) extracted length
#: l (m), the holding tape's compliance (m/N), taut (1/0), pilot chute free (1/0), the stop of
#: substage A (m), the load at which the holding tape breaks or its slip tie slides (N, inf:
#: none) and the force of a slip tie the line slides through in substage A (N, 0: none).
MODE_FIELDS = ("stage", "l_m", "c_tape_m_N", "taut", "pc_free", "stop_m", "break_N", "slip_N")
M_STAGE, M_L, M_CTAPE, M_TAUT, M_PCFREE, M_STOP, M_FB, M_SLIP = range(8)
N_MODE = 8

#: The parameter vector p (SI, bundle totals); entries 9-16 are the shared pilot-chute and pack
#: block of :mod:`chuteline.models._common`.
PARAM_FIELDS = ("g_m_s2", "rho_kg_m3", "mu_kg_m", "EA_N", "BA_Ns", "M_pc_kg", "M_body_kg", "CdS_payload_m2",
                "f_t_kg_m2", *C.BLOCK_FIELDS)  # fmt: skip
P_G, P_RHO, P_MU, P_EA, P_BA, P_MPC, P_MBODY, P_CDSPAY, P_FT = range(9)
P_BLOCK = 9
P_CDS0, P_CDSPK, P_RAMP, P_SIGMA, P_TF, P_FRIC, P_FRICLAW, P_L = range(P_BLOCK, P_BLOCK + C.N_BLOCK)
N_PAR = P_BLOCK + C.N_BLOCK

# forces output layout
F_AP, F_AD, F_TB, F_TMOUTH, F_TTOP, F_FRIC, F_TC, F_DPC, F_DLINE, F_DPAY, F_MD, F_MP, F_AC = range(13)
N_FORCES = 13

# The pilot chute leaves its line only once the extracted line has at least this fraction of the
# pilot chute's mass (0.5 mm of the presets' bundle). Shorter, the free line's equations are
# singular (mass and pull both -> 0); its compressive T_top is then below f_t l v^2 (~0.02 N).
MIN_FREE_LINE_MASS_FRACTION = 1e-6
#: recorded non-terminal events per segment
MAX_NT = 4096


def event_spec(stage: int, taut: bool, has_tape: bool, l_held: float) -> np.ndarray:
    """Direction, terminal flag and activity of every event slot of a stage, from :data:`EVENT_TABLE`.

    Returns the (3, N_EV) ``ev_spec`` of :func:`chuteline.models._dopri5.solve`.
    """
    spec = np.zeros((3, N_EV))
    for st, tt, ev, direction, terminal in EVENT_TABLE:
        if st != stage or (tt is not None and tt != taut):
            continue
        if (ev == Event.UNLOAD and not l_held > 0.0) or (ev == Event.BREAK and not has_tape):
            continue
        spec[:, ev] = (direction, float(terminal), 1.0)
    spec[:, Event.PILOT] = (-1.0, 1.0, 1.0)
    return spec


@njit(cache=True)
def cds(t: float, p: np.ndarray) -> float:
    """Pilot-chute drag area CdS(t), m^2 (paper eq. 6)."""
    return C.pilot_cds_m2(t, p, P_BLOCK)


@njit(cache=True)
def friction(l: float, p: np.ndarray) -> float:
    """Pack friction on the paying-out bundle, N (:func:`chuteline.pack.friction_scalar_N`)."""
    return C.pack_friction_N(l, p, P_BLOCK)


@njit(cache=True)
def extracted(y: np.ndarray, stage: int, l: float) -> float:
    """Extracted length, m: the separation in substage A, else the held value."""
    if stage == A:
        return y[XP] - y[XD]
    return l


@njit(cache=True)
def spring_N_m(l: float, c_tape: float, p: np.ndarray) -> float:
    """Stiffness of the held line, N/m: K = EA / l, or with an elastic tape 1 / (l / EA + c_tape).

    ``c_tape`` is the holding tape's compliance 1 / k_t = stretch_at_break / F_break, m/N
    (0: a rigid tape, or none); the line of length l and the tape are springs in series.
    """
    if c_tape > 0.0:
        return 1.0 / (l / p[P_EA] + c_tape)
    return p[P_EA] / l


@njit(cache=True, inline="always")
def _line_force(stage: int, sep: float, v_rel: float, l: float, m: np.ndarray, p: np.ndarray, free_d: float,
                free_p: float, m_d: float, m_p: float) -> tuple[float, float, float, float, float, float]:  # fmt: skip
    """(a_p, a_d, T_b, T_mouth, F_fric, T_c) of one stage (the equations of :func:`forces`)."""
    tb = 0.0
    tm = 0.0
    ff = 0.0
    tc = math.nan
    if stage == A:
        ff = friction(l, p)
        tie = m[M_SLIP]  # a slip tie the line slides through resists it at the pack mouth
        flux = p[P_MU] * v_rel * v_rel
        a_d = (free_d + ff + tie + flux) / m_d
        a_p = (free_p - ff - tie) / m_p
        tm = ff + tie + flux
    elif stage == STICK:
        a = (free_d + free_p) / (m_d + m_p)
        a_d = a
        a_p = a
        tc = m_d * a - free_d
        tb = tc
        tm = tc if tc > 0.0 else 0.0
    elif stage == SLACK:
        a_d = free_d / m_d
        a_p = free_p / m_p
    else:
        if m[M_TAUT] != 0.0 and sep >= l:  # at contact (sep = l) the damper term jumps to c v_rel
            tb = spring_N_m(l, m[M_CTAPE], p) * (sep - l) + p[P_BA] / l * v_rel
            if tb < 0.0:
                tb = 0.0
        a_d = (free_d + tb) / m_d
        a_p = (free_p - tb) / m_p
        tm = tb
    return a_p, a_d, tb, tm, ff, tc


@njit(cache=True, inline="always")
def _forces(t: float, y: np.ndarray, m: np.ndarray, p: np.ndarray) -> tuple:
    """The forces layout (F_AP ... F_AC) of :func:`forces`, as a tuple."""
    stage = int(m[M_STAGE])
    pc_free = m[M_PCFREE] != 0.0
    v_p = y[VP]
    v_d = y[VD]
    sep = y[XP] - y[XD]
    l = sep if stage == A else m[M_L]
    # free: the line alone (1e-30 kg keeps a line of zero length finite: 0/0 -> g)
    m_d = max(p[P_MU] * l, 1e-30) if pc_free else p[P_MPC] + p[P_MU] * l
    m_p = p[P_MBODY] + p[P_MU] * (p[P_L] - l)
    g = p[P_G]
    v_c = y[VC] if pc_free else v_d
    d_pc = 0.5 * p[P_RHO] * abs(v_c) * v_c * cds(t, p)
    d_line = p[P_FT] * l * abs(v_d) * v_d
    d_pay = 0.5 * p[P_RHO] * abs(v_p) * v_p * p[P_CDSPAY]
    free_d = m_d * g - d_line if pc_free else m_d * g - d_pc - d_line
    free_p = m_p * g - d_pay
    a_p, a_d, tb, tm, ff, tc = _line_force(stage, sep, v_p - v_d, l, m, p, free_d, free_p, m_d, m_p)
    if pc_free:
        t_top = 0.0
        a_c = g - d_pc / p[P_MPC]
    else:
        t_top = d_pc - p[P_MPC] * (g - a_d)
        a_c = a_d
    return a_p, a_d, tb, tm, t_top, ff, tc, d_pc, d_line, d_pay, m_d, m_p, a_c


@njit(cache=True)
def forces(t: float, y: np.ndarray, m: np.ndarray, p: np.ndarray, f: np.ndarray) -> None:
    """Accelerations and line forces of the two bodies in one stage (MODEL.md section 4), into f.

    Drogue side (pilot chute + extracted line, m_d = M_pc + mu l) and payload side
    (payload + pack + stowed line, m_p = M_body + mu (L - l)). With the pilot chute free the line
    has gone slack at the pilot chute (T_top would be compressive): the drogue side is the
    extracted line alone (m_d = mu l, drag D_line) and the pilot chute flies free,
    M_pc a_c = M_pc g' - D_pc(v_c), T_top = 0.

    - A:     m_d a_d = m_d g' - D_pc - D_line + F_fric + F_tie + mu v_rel^2,
             m_p a_p = m_p g' - D_pay - F_fric - F_tie (F_tie: a slip tie the line slides through, else 0)
    - stick: common acceleration; T_c = m_d a - (m_d g' - D_pc - D_line) is the pull needed
    - slack: no line force
    - B, S:  T = max(0, K (sep - l) + c v_rel) for sep > l (K = EA / l, c = BA / l; in B with
      an elastic tape of compliance c_tape = 1 / k_t, m/N, 1 / K = l / EA + 1 / k_t)

    with D_pc = 0.5 rho |v_d| v_d CdS(t) (eq. 6), D_line = f_t l |v_d| v_d (tangential law,
    MODEL.md section 2), D_pay = 0.5 rho |v_p| v_p CdS_pay. The pilot-chute-end tension is
    T_top = D_pc - M_pc (g' - a_d) (MODEL.md section 1) while attached. Forces in N,
    accelerations in m/s^2.
    """
    r = _forces(t, y, m, p)
    for i in range(N_FORCES):
        f[i] = r[i]


@njit(cache=True)
def rhs(t: float, y: np.ndarray, m: np.ndarray, p: np.ndarray, dy: np.ndarray) -> None:
    """dy/dt of the state, including the energy and impulse budgets (J/s, N)."""
    a_p, a_d, tb, _tm, _tt, ff, _tc, d_pc, d_line, d_pay, m_d, m_p, a_c = _forces(t, y, m, p)
    stage = int(m[M_STAGE])
    v_p = y[VP]
    v_d = y[VD]
    sep = y[XP] - y[XD]
    v_rel = v_p - v_d
    l = sep if stage == A else m[M_L]
    dy[XP] = v_p
    dy[VP] = a_p
    dy[XD] = v_d
    dy[VD] = a_d
    dy[XC] = y[VC]
    dy[VC] = a_c
    if m[M_PCFREE] != 0.0:  # the pilot chute's own mass and drag, at its own velocity
        dy[WG] = p[P_G] * (m_p * v_p + m_d * v_d + p[P_MPC] * y[VC])
        dy[WD] = -d_pc * y[VC] - d_line * v_d - d_pay * v_p
        m_c = p[P_MPC]
    else:
        dy[WG] = p[P_G] * (m_p * v_p + m_d * v_d)
        dy[WD] = -(d_pc + d_line) * v_d - d_pay * v_p
        m_c = 0.0
    dy[DF] = ff * v_rel
    dy[DP] = 0.5 * p[P_MU] * v_rel * v_rel * v_rel if stage == A else 0.0
    if (stage == B or stage == S) and m[M_TAUT] != 0.0 and sep > l:
        # damper dissipation = power into the line - d/dt(elastic energy); >= 0 also when clamped
        dy[DD] = tb * v_rel - spring_N_m(l, m[M_CTAPE], p) * (sep - l) * v_rel
    else:
        dy[DD] = 0.0
    dy[IE] = (m_p + m_d + m_c) * p[P_G] - d_pc - d_line - d_pay


@njit(cache=True)
def events(t: float, y: np.ndarray, m: np.ndarray, p: np.ndarray, g: np.ndarray) -> None:
    """Event functions of a stage, one per :class:`Event` slot (+1 where the stage has none)."""
    a_p, a_d, tb, _tm, t_top, _ff, tc, _dpc, _dl, _dpay, _md, _mp, _ac = _forces(t, y, m, p)
    stage = int(m[M_STAGE])
    l_held = m[M_L]
    sep = y[XP] - y[XD]
    v_rel = y[VP] - y[VD]
    for i in range(N_EV):
        g[i] = 1.0
    if stage == A:
        g[Event.REACH] = sep - m[M_STOP]
        g[Event.HALT] = v_rel
    elif stage == STICK:
        g[Event.SLIDE] = tc - friction(l_held, p)
        g[Event.UNLOAD] = tc
    elif stage == SLACK:
        g[Event.CONTACT] = sep - l_held
    else:
        g[Event.CONTACT] = sep - l_held
        g[Event.SLACKEN] = sep - l_held
        if m[M_TAUT] != 0.0:
            g[Event.BREAK] = tb - m[M_FB]
            g[Event.PEAK] = spring_N_m(l_held, m[M_CTAPE], p) * v_rel + p[P_BA] / l_held * (a_p - a_d)
        g[Event.STOP] = v_rel
    # the pilot-chute end goes slack (T_top = 0) or the slack there closes (x_c = x_d)
    # (inactive, +1, while the line is too short to fly on its own)
    if m[M_PCFREE] != 0.0:
        g[Event.PILOT] = y[XC] - y[XD]
    elif p[P_MU] * (sep if stage == A else l_held) >= MIN_FREE_LINE_MASS_FRACTION * p[P_MPC]:
        g[Event.PILOT] = t_top


@njit(cache=True)
def solve_stage(y, m, p, ctl, ev_spec, dense, n_dense, hits):
    """:func:`chuteline.models._dopri5.solve` on this model's :func:`rhs` and :func:`events` (same arguments)."""
    return solve(rhs, events, y, m, p, ctl, ev_spec, dense, n_dense, hits)


@njit(cache=True)
def forces_segments(times: np.ndarray, ys: np.ndarray, seg_of: np.ndarray, seg_m: np.ndarray, p: np.ndarray,
                    out: np.ndarray) -> None:  # fmt: skip
    """:func:`forces` at many (t, y), each in its own stage (the mode vector seg_m[seg_of[q]]);
    out[q] holds the forces layout plus CdS and the extracted length l."""
    n = times.shape[0]
    yq = np.empty(ys.shape[1])
    q = 0
    while q < n:
        j = seg_of[q]
        m = seg_m[j]
        stage = int(m[M_STAGE])
        while q < n and seg_of[q] == j:  # the run of samples in segment j
            for i in range(yq.shape[0]):
                yq[i] = ys[q, i]
            r = _forces(times[q], yq, m, p)
            for i in range(N_FORCES):
                out[q, i] = r[i]
            out[q, N_FORCES] = cds(times[q], p)
            out[q, N_FORCES + 1] = extracted(yq, stage, m[M_L])
            q += 1
