"""Compiled core of the reduced two-body model: forces, right-hand side, events, integrator.

The equations are those of :mod:`chuteline.models.reduced` (MODEL.md section 4); this module
holds them once, compiled with numba, for both integrators:

- ``dopri5``: the Dormand-Prince 5(4) pair with Hairer's 4th-order dense output (Hairer,
  Norsett & Wanner, *Solving ODEs I*, sect. II.5 and II.6), adaptive steps, and event location
  by Illinois regula falsi on the dense output to 1e-13 s -- the same method as
  ``scipy.integrate.solve_ivp`` events, without the Python overhead per step;
- ``scipy``: ``solve_ivp(method="DOP853")`` calling the same compiled functions (the
  reference, used in the tests to check the compiled integrator).

State y (12): x_p, v_p, x_d, v_d, then integrated budgets: work of gravity, work of drag,
friction, pickup and damper dissipation (J), and the external impulse (N s), then the pilot
chute's own position and velocity x_c, v_c (equal to x_d, v_d while it is attached to the
extracted line; docs/REDUCED_MODEL.md, "The pilot chute on a tension-only line").
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from chuteline.pack import friction_scalar_N
from chuteline.pilot_chute import drag_area_scalar_m2

XP, VP, XD, VD, WG, WD, DF, DP, DD, IE, XC, VC = range(12)
N_STATE = 12

# stage codes
STICK, A, SLACK, B, S = 0, 1, 2, 3, 4

# parameter vector layout
(
    P_G,
    P_RHO,
    P_MU,
    P_EA,
    P_BA,
    P_L,
    P_MPC,
    P_MBODY,
    P_CDSPAY,
    P_CDS0,
    P_CDSPK,
    P_RAMP,
    P_SIGMA,
    P_TF,
    P_FT,
    P_FRIC,
    P_FRICLAW,
) = range(17)
N_PAR = 17

# forces output layout (F_DPC on are reused by the right-hand side)
F_AP, F_AD, F_TB, F_TMOUTH, F_TTOP, F_FRIC, F_TC, F_DPC, F_DLINE, F_DPAY, F_MD, F_MP, F_AC = range(13)
N_FORCES = 13

N_EV = 5

# The pilot chute leaves its line only once the extracted line has at least this fraction of the
# pilot chute's mass (0.5 mm of the presets' bundle). Shorter, the free line's equations are
# singular (mass and pull both -> 0); its compressive T_top is then below f_t l v^2 (~0.02 N).
MIN_FREE_LINE_MASS_FRACTION = 1e-6
MAX_NT = 4096


@njit(cache=True)
def cds(t: float, p: np.ndarray) -> float:
    """Pilot-chute drag area CdS(t), m^2 (paper eq. 6, :func:`chuteline.pilot_chute.drag_area_scalar_m2`)."""
    return drag_area_scalar_m2(p[P_CDS0], p[P_CDSPK], p[P_RAMP], p[P_SIGMA], p[P_TF], t)


@njit(cache=True)
def friction(l: float, p: np.ndarray) -> float:
    """Pack friction on the paying-out bundle, N (:func:`chuteline.pack.friction_scalar_N`)."""
    return friction_scalar_N(p[P_FRIC], p[P_FRICLAW], l, p[P_L])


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


@njit(cache=True)
def forces(
    t: float,
    y: np.ndarray,
    stage: int,
    l_held: float,
    c_tape: float,
    taut: bool,
    pc_free: bool,
    p: np.ndarray,
    f: np.ndarray,
) -> None:
    """Accelerations and line forces of the two bodies in one stage (MODEL.md section 4).

    Drogue side (pilot chute + extracted line, m_d = M_pc + mu l) and payload side
    (payload + pack + stowed line, m_p = M_body + mu (L - l)). With ``pc_free`` the line has
    gone slack at the pilot chute (T_top would be compressive): the drogue side is the
    extracted line alone (m_d = mu l, drag D_line) and the pilot chute flies free,
    M_pc a_c = M_pc g' - D_pc(v_c), T_top = 0.

    - A:     m_d a_d = m_d g' - D_pc - D_line + F_fric + mu v_rel^2,  m_p a_p = m_p g' - D_pay - F_fric
    - stick: common acceleration; T_c = m_d a - (m_d g' - D_pc - D_line) is the pull needed
    - slack: no line force
    - B, S:  T = max(0, K (sep - l) + c v_rel) for sep > l (K = EA / l, c = BA / l; in B with
      an elastic tape of compliance ``c_tape`` = 1 / k_t, m/N, 1 / K = l / EA + 1 / k_t)

    with D_pc = 0.5 rho |v_d| v_d CdS(t) (eq. 6), D_line = f_t l |v_d| v_d (tangential law,
    MODEL.md section 2), D_pay = 0.5 rho |v_p| v_p CdS_pay. The pilot-chute-end tension is
    T_top = D_pc - M_pc (g' - a_d) (MODEL.md section 1) while attached. Forces in N,
    accelerations in m/s^2.
    """
    v_p = y[VP]
    v_d = y[VD]
    sep = y[XP] - y[XD]
    v_rel = v_p - v_d
    l = sep if stage == A else l_held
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
    tb = 0.0
    tm = 0.0
    ff = 0.0
    tc = math.nan
    if stage == A:
        ff = friction(l, p)
        flux = p[P_MU] * v_rel * v_rel
        a_d = (free_d + ff + flux) / m_d
        a_p = (free_p - ff) / m_p
        tm = ff + flux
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
        if taut and sep >= l:  # at contact (sep = l) the damper term jumps to c v_rel
            tb = spring_N_m(l, c_tape, p) * (sep - l) + p[P_BA] / l * v_rel
            if tb < 0.0:
                tb = 0.0
        a_d = (free_d + tb) / m_d
        a_p = (free_p - tb) / m_p
        tm = tb
    f[F_AP] = a_p
    f[F_AD] = a_d
    f[F_TB] = tb
    f[F_TMOUTH] = tm
    if pc_free:
        f[F_TTOP] = 0.0
        f[F_AC] = g - d_pc / p[P_MPC]
    else:
        f[F_TTOP] = d_pc - p[P_MPC] * (g - a_d)
        f[F_AC] = a_d
    f[F_FRIC] = ff
    f[F_TC] = tc
    f[F_DPC] = d_pc
    f[F_DLINE] = d_line
    f[F_DPAY] = d_pay
    f[F_MD] = m_d
    f[F_MP] = m_p


@njit(cache=True)
def rhs(
    t: float,
    y: np.ndarray,
    stage: int,
    l_held: float,
    c_tape: float,
    taut: bool,
    pc_free: bool,
    p: np.ndarray,
    dy: np.ndarray,
) -> None:
    """dy/dt of the state, including the energy and impulse budgets (J/s, N)."""
    f = np.empty(N_FORCES)
    forces(t, y, stage, l_held, c_tape, taut, pc_free, p, f)
    v_p = y[VP]
    v_d = y[VD]
    sep = y[XP] - y[XD]
    v_rel = v_p - v_d
    l = sep if stage == A else l_held
    m_d, m_p = f[F_MD], f[F_MP]
    d_pc, d_line, d_pay = f[F_DPC], f[F_DLINE], f[F_DPAY]
    dy[XP] = v_p
    dy[VP] = f[F_AP]
    dy[XD] = v_d
    dy[VD] = f[F_AD]
    dy[XC] = y[VC]
    dy[VC] = f[F_AC]
    if pc_free:  # the pilot chute's own mass and drag, at its own velocity
        dy[WG] = p[P_G] * (m_p * v_p + m_d * v_d + p[P_MPC] * y[VC])
        dy[WD] = -d_pc * y[VC] - d_line * v_d - d_pay * v_p
        m_c = p[P_MPC]
    else:
        dy[WG] = p[P_G] * (m_p * v_p + m_d * v_d)
        dy[WD] = -(d_pc + d_line) * v_d - d_pay * v_p
        m_c = 0.0
    dy[DF] = f[F_FRIC] * v_rel
    dy[DP] = 0.5 * p[P_MU] * v_rel * v_rel * v_rel if stage == A else 0.0
    if (stage == B or stage == S) and taut and sep > l:
        # damper dissipation = power into the line - d/dt(elastic energy); >= 0 also when clamped
        dy[DD] = f[F_TB] * v_rel - spring_N_m(l, c_tape, p) * (sep - l) * v_rel
    else:
        dy[DD] = 0.0
    dy[IE] = (m_p + m_d + m_c) * p[P_G] - d_pc - d_line - d_pay


@njit(cache=True)
def events(
    t: float,
    y: np.ndarray,
    stage: int,
    l_held: float,
    c_tape: float,
    taut: bool,
    pc_free: bool,
    stop: float,
    fb: float,
    p: np.ndarray,
    g: np.ndarray,
) -> None:
    """Event functions of a stage, in fixed slots (see :func:`event_spec`)."""
    f = np.empty(N_FORCES)
    forces(t, y, stage, l_held, c_tape, taut, pc_free, p, f)
    sep = y[XP] - y[XD]
    v_rel = y[VP] - y[VD]
    for i in range(N_EV):
        g[i] = 1.0
    if stage == A:
        g[0] = sep - stop
        g[1] = v_rel
    elif stage == STICK:
        g[0] = f[F_TC] - friction(l_held, p)
        g[1] = f[F_TC]
    elif stage == SLACK:
        g[0] = sep - l_held
    else:
        g[0] = sep - l_held
        if taut:
            g[1] = f[F_TB] - fb
            g[2] = spring_N_m(l_held, c_tape, p) * v_rel + p[P_BA] / l_held * (f[F_AP] - f[F_AD])
        g[3] = v_rel
    # slot 4: the pilot-chute end goes slack (T_top = 0) or the slack there closes (x_c = x_d)
    # (inactive, +1, while the line is too short to fly on its own)
    if pc_free:
        g[4] = y[XC] - y[XD]
    elif p[P_MU] * (sep if stage == A else l_held) >= MIN_FREE_LINE_MASS_FRACTION * p[P_MPC]:
        g[4] = f[F_TTOP]


def event_spec(stage: int, taut: bool, has_tape: bool, l_held: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Direction, terminal flag and activity of each event slot of a stage.

    - A:     0 sep = next stop (up, terminal); 1 v_rel = 0 (down, terminal)
    - stick: 0 T_c = F_fric (up, terminal);    1 T_c = 0 (down, terminal, only when l > 0)
    - slack: 0 sep = l (up, terminal)
    - B, S taut:  0 sep = l (down, terminal: slack); 1 T = F_break (up, terminal, B only);
                  2 dT/dt = 0 (down: tension maxima, recorded); 3 v_rel = 0 (down, recorded, B only)
    - B, S slack: 0 sep = l (up, terminal: contact); 3 as above
    - every stage: 4 T_top = 0 (down, terminal: the pilot chute leaves the line) while attached,
      x_c - x_d = 0 (down, terminal: the slack at the pilot chute closes) while free
    """
    direction = np.zeros(N_EV)
    terminal = np.zeros(N_EV, dtype=np.bool_)
    active = np.zeros(N_EV, dtype=np.bool_)
    if stage == A:
        direction[:2] = (1.0, -1.0)
        terminal[:2] = True
        active[:2] = True
    elif stage == STICK:
        direction[:2] = (1.0, -1.0)
        terminal[:2] = True
        active[0] = True
        active[1] = l_held > 0.0
    elif stage == SLACK:
        direction[0] = 1.0
        terminal[0] = True
        active[0] = True
    else:
        if taut:
            direction[:3] = (-1.0, 1.0, -1.0)
            terminal[:2] = True
            active[0] = True
            active[1] = stage == B and has_tape
            active[2] = True
        else:
            direction[0] = 1.0
            terminal[0] = True
            active[0] = True
        direction[3] = -1.0
        active[3] = stage == B
    direction[4] = -1.0
    terminal[4] = True
    active[4] = True
    return direction, terminal, active


# ------------------------------------------------------------------ Dormand-Prince 5(4)

_C = np.array([0.0, 1 / 5, 3 / 10, 4 / 5, 8 / 9, 1.0, 1.0])
_A = np.zeros((7, 7))
_A[1, 0] = 1 / 5
_A[2, :2] = (3 / 40, 9 / 40)
_A[3, :3] = (44 / 45, -56 / 15, 32 / 9)
_A[4, :4] = (19372 / 6561, -25360 / 2187, 64448 / 6561, -212 / 729)
_A[5, :5] = (9017 / 3168, -355 / 33, 46732 / 5247, 49 / 176, -5103 / 18656)
_A[6, :6] = (35 / 384, 0.0, 500 / 1113, 125 / 192, -2187 / 6784, 11 / 84)
_E = np.array([71 / 57600, 0.0, -71 / 16695, 71 / 1920, -17253 / 339200, 22 / 525, -1 / 40])
_D = np.array(
    [
        -12715105075 / 11282082432,
        0.0,
        87487479700 / 32700410799,
        -10690763975 / 1880347072,
        701980252875 / 199316789632,
        -1453857185 / 822651844,
        69997945 / 29380423,
    ]
)


@njit(cache=True)
def dense_eval(rc: np.ndarray, t_old: float, h: float, t: float, out: np.ndarray) -> None:
    """Hairer's dense output of one DOPRI5 step (4th order) at time t."""
    th = (t - t_old) / h
    th1 = 1.0 - th
    for i in range(N_STATE):
        out[i] = rc[0, i] + th * (rc[1, i] + th1 * (rc[2, i] + th * (rc[3, i] + th1 * rc[4, i])))


#: Sub-intervals of each accepted step on which the event functions are checked for a sign change.
N_SUB = 4


@njit(cache=True)
def integrate_segment(
    t0: float,
    t_end: float,
    y0: np.ndarray,
    stage: int,
    l_held: float,
    c_tape: float,
    taut: bool,
    pc_free: bool,
    stop: float,
    fb: float,
    p: np.ndarray,
    rtol: float,
    atol: float,
    h_max: float,
    ev_dir: np.ndarray,
    ev_term: np.ndarray,
    ev_active: np.ndarray,
    dense_t: np.ndarray,
    dense_h: np.ndarray,
    dense_te: np.ndarray,
    dense_rc: np.ndarray,
    n_dense0: int,
    nt_t: np.ndarray,
    nt_i: np.ndarray,
    nt_y: np.ndarray,
):
    """Integrate one stage from t0 until t_end or the first terminal event.

    Accepted steps are stored (t_old, h, end of validity, dense coefficients) from index
    ``n_dense0`` on;
    non-terminal events (t, slot, y) are appended to ``nt_*``. Returns
    (status, t_hit, y_hit, slot, n_dense, n_nt): status 0 reached t_end, 1 terminal event,
    -1 too many steps / step underflow.
    """
    y = y0.copy()
    t = t0
    k = np.zeros((7, N_STATE))
    ytmp = np.empty(N_STATE)
    ynew = np.empty(N_STATE)
    g_old = np.empty(N_EV)
    g_new = np.empty(N_EV)
    g_mid = np.empty(N_EV)
    ymid = np.empty(N_STATE)
    rc = np.empty((5, N_STATE))
    # event functions at the step's ends and N_SUB - 1 interior points of its dense output, so
    # that a function that dips through zero and back within one step is still bracketed
    g_sub = np.empty((N_SUB + 1, N_EV))
    events(t, y, stage, l_held, c_tape, taut, pc_free, stop, fb, p, g_old)
    rhs(t, y, stage, l_held, c_tape, taut, pc_free, p, ytmp)
    k[0, :] = ytmp
    # initial step (Hairer's simple estimate)
    sc0 = 0.0
    sc1 = 0.0
    for i in range(N_STATE):
        sc = atol + rtol * abs(y[i])
        sc0 += (y[i] / sc) ** 2
        sc1 += (k[0, i] / sc) ** 2
    d0 = math.sqrt(sc0 / N_STATE)
    d1 = math.sqrt(sc1 / N_STATE)
    h = 0.01 * d0 / d1 if (d0 > 1e-5 and d1 > 1e-5) else 1e-6
    h = min(h, h_max, t_end - t)
    n_dense = n_dense0
    n_nt = 0
    max_dense = dense_t.shape[0]
    while True:
        if t_end - t <= 1e-15 * max(1.0, abs(t_end)):
            return 0, t, y, -1, n_dense, n_nt
        if h > t_end - t:
            h = t_end - t
        if h < 1e-14:
            return -1, t, y, -1, n_dense, n_nt
        for s in range(1, 7):
            for i in range(N_STATE):
                acc = y[i]
                for j in range(s):
                    acc += h * _A[s, j] * k[j, i]
                ytmp[i] = acc
            rhs(t + _C[s] * h, ytmp, stage, l_held, c_tape, taut, pc_free, p, k[s])
        for i in range(N_STATE):
            ynew[i] = ytmp[i]  # stage 7 argument is the 5th-order solution (FSAL)
        err = 0.0
        for i in range(N_STATE):
            e = 0.0
            for j in range(7):
                e += _E[j] * k[j, i]
            sc = atol + rtol * max(abs(y[i]), abs(ynew[i]))
            err += (h * e / sc) ** 2
        err = math.sqrt(err / N_STATE)
        if err > 1.0:
            h *= max(0.2, 0.9 * err**-0.2)
            continue
        # accepted: dense output coefficients
        for i in range(N_STATE):
            dy = ynew[i] - y[i]
            bspl = h * k[0, i] - dy
            rc[0, i] = y[i]
            rc[1, i] = dy
            rc[2, i] = bspl
            rc[3, i] = dy - h * k[6, i] - bspl
            acc = 0.0
            for j in range(7):
                acc += _D[j] * k[j, i]
            rc[4, i] = h * acc
        t_new = t + h
        events(t_new, ynew, stage, l_held, c_tape, taut, pc_free, stop, fb, p, g_new)
        g_sub[0, :] = g_old
        g_sub[N_SUB, :] = g_new
        for j in range(1, N_SUB):
            dense_eval(rc, t, h, t + h * j / N_SUB, ymid)
            events(t + h * j / N_SUB, ymid, stage, l_held, c_tape, taut, pc_free, stop, fb, p, g_mid)
            g_sub[j, :] = g_mid
        # events in this step, earliest terminal first
        t_hit = math.inf
        slot = -1
        for e in range(N_EV):
            if not ev_active[e]:
                continue
            # the first sub-interval of the step across which g changes sign in the event's direction
            j_hit = -1
            for j in range(N_SUB):
                g0, g1 = g_sub[j, e], g_sub[j + 1, e]
                up = g0 <= 0.0 and g1 >= 0.0 and g1 != g0
                down = g0 >= 0.0 and g1 <= 0.0 and g1 != g0
                if (ev_dir[e] > 0 and up) or (ev_dir[e] < 0 and down) or (ev_dir[e] == 0 and (up or down)):
                    j_hit = j
                    break
            if j_hit < 0:
                continue
            # Illinois regula falsi on the dense output
            a_t, b_t = t + h * j_hit / N_SUB, (t + h * (j_hit + 1) / N_SUB if j_hit + 1 < N_SUB else t_new)
            ga, gb = g_sub[j_hit, e], g_sub[j_hit + 1, e]
            side = 0
            tr = b_t
            for _it in range(100):
                if gb == ga:
                    tr = 0.5 * (a_t + b_t)
                else:
                    tr = (a_t * gb - b_t * ga) / (gb - ga)
                # bisection once Illinois stalls (a bracket whose g dips before it crosses, as
                # when a light line leaves contact just as drag brings it back)
                if _it >= 20 or not (a_t < tr < b_t):
                    tr = 0.5 * (a_t + b_t)
                dense_eval(rc, t, h, tr, ymid)
                events(tr, ymid, stage, l_held, c_tape, taut, pc_free, stop, fb, p, g_mid)
                gm = g_mid[e]
                if gm == 0.0 or b_t - a_t < 1e-13:
                    break
                if (gm > 0.0) == (gb > 0.0):
                    b_t, gb = tr, gm
                    if side == -1:
                        ga *= 0.5
                    side = -1
                else:
                    a_t, ga = tr, gm
                    if side == 1:
                        gb *= 0.5
                    side = 1
            if ev_term[e]:
                if tr < t_hit:
                    t_hit = tr
                    slot = e
            else:
                if n_nt < nt_t.shape[0]:
                    nt_t[n_nt] = tr
                    nt_i[n_nt] = e
                    dense_eval(rc, t, h, tr, ymid)
                    nt_y[n_nt, :] = ymid
                    n_nt += 1
        if n_dense < max_dense:
            dense_t[n_dense] = t
            dense_h[n_dense] = h
            dense_te[n_dense] = t_new
            dense_rc[n_dense] = rc
            n_dense += 1
        else:
            return -1, t, y, -1, n_dense, n_nt
        if slot >= 0:
            # drop recorded non-terminal events after the terminal one
            while n_nt > 0 and nt_t[n_nt - 1] > t_hit:
                n_nt -= 1
            dense_te[n_dense - 1] = t_hit  # the interpolant is valid up to the event only
            yh = np.empty(N_STATE)
            dense_eval(rc, t, h, t_hit, yh)
            return 1, t_hit, yh, slot, n_dense, n_nt
        # next step
        fac = 0.9 * err**-0.2 if err > 0 else 5.0
        h = h * min(5.0, max(0.2, fac))
        h = min(h, h_max)
        t = t_new
        y[:] = ynew
        k[0, :] = k[6, :]
        g_old[:] = g_new


@njit(cache=True)
def sample_dense(
    dense_t: np.ndarray,
    dense_h: np.ndarray,
    dense_te: np.ndarray,
    dense_rc: np.ndarray,
    n: int,
    times: np.ndarray,
    out: np.ndarray,
) -> None:
    """Evaluate stored dense output (steps 0..n-1 of one segment) at sorted times."""
    j = 0
    y = np.empty(N_STATE)
    for q in range(times.shape[0]):
        tq = times[q]
        while j < n - 1 and tq > dense_te[j]:
            j += 1
        dense_eval(dense_rc[j], dense_t[j], dense_h[j], tq, y)
        out[q, :] = y


@njit(cache=True)
def forces_batch(
    times: np.ndarray,
    ys: np.ndarray,
    stage: int,
    l_held: float,
    c_tape: float,
    taut: bool,
    pc_free: bool,
    p: np.ndarray,
    out: np.ndarray,
) -> None:
    """:func:`forces` at many (t, y) of one stage; out[q] holds the forces layout plus CdS and l."""
    f = np.empty(N_FORCES)
    for q in range(times.shape[0]):
        forces(times[q], ys[q], stage, l_held, c_tape, taut, pc_free, p, f)
        out[q, :N_FORCES] = f
        out[q, N_FORCES] = cds(times[q], p)
        out[q, N_FORCES + 1] = extracted(ys[q], stage, l_held)
