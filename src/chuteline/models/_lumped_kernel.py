"""Compiled time loop of the lumped-mass line model (MODEL.md section 5).

Everything here works on plain arrays and floats; :mod:`chuteline.models.lumped` builds them
from a :class:`~chuteline.config.Config` and documents the physics. Notation (SI):

- nodes i = 0..n-1 (0 = payload attachment, n-1 = pilot chute), segments j = 0..n-2 between
  nodes j and j+1, rest lengths l0_j, k_j = EA / l0_j, c_j = BA / l0_j;
- the *body*: payload + pack + the line still in the pack, one rigid translating body (mass
  ``m_body``; its reference point is node 0, which is also the pack mouth M);
- ``mi``: the lowest free node, the node *in the mouth*. Nodes 0..mi-1 are stowed; for the
  forces and in the output they sit at the mouth M.

The *junction* is segment mi-1 (from M to node mi): the line being drawn through the mouth.
While its chord c is below l0 + F / k it is not elastic; the pack friction F acts along it on
node mi (a Coulomb element: at most F, it can stop the pay-out but never reverse it), and node
mi accretes the line it draws out, mass m_{mi-1} c / l0, arriving at the body's velocity (the
momentum flux of the reduced model, MODEL.md section 4; its energy loss is the pickup loss).
At c = l0 + F / k the drawn segment carries exactly F elastically; then node mi-1 is spawned
at M with the accreted mass and node mi's velocity (momentum, position and tension all
continuous), unless a tape holds it: then the junction is elastic until T >= F_break, and the
tape breaks. Node 0 never leaves: its junction turning elastic is line stretch. An elastic tape
(``hold_k`` = k_t > 0, N/m) is a massless spring in series with the junction segment: its
stretch d follows k_t d = k_j (c - l0 - d) + c_j (dc/dt - dd/dt) by backward Euler, the
junction's tension is k_t d, and at the break node mi-1 is released d from the mouth and
0.5 k_t d^2 is booked as lost (``TS_DTAPE``).

One step of symplectic (semi-implicit) Euler, kick then drift, dt fixed:

1. spawn / tape / stretch decision on the junction (at most one per step: causality);
2. elastic segments from x_n, v_{n-1/2}: T = max(0, k (l - l0) + c dl/dt) if l > l0, else 0;
   forces +T u on node j, -T u on node j+1 (to the body for a stowed end); gravity, drag of
   deployed segments (half to each end), pilot-chute drag on node n-1, payload drag;
3. kick v += dt F / m, the body likewise; then the friction impulse on node mi, reaction on
   the body;
4. drift x += dt v; then the accretion of the newly drawn line onto node mi.

Every force is applied with its reaction (or is external), and mass moves between the body and
node mi conserving momentum, so momentum changes only by the external impulse, to round-off.
The work of each force is accumulated with the step-mean velocity (v_{n-1/2} + v_{n+1/2}) / 2,
for which sum(work) = change of kinetic energy exactly (except the accretion, whose loss is
booked as it happens); the springs' work is compared with the elastic energy 0.5 k (l - l0)^2.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from chuteline.pack import friction_scalar_N
from chuteline.pilot_chute import drag_area_scalar_m2

# fast-math flags that keep NaN and inf semantics (the NaN / blow-up checks rely on them)
_FM = {"contract", "arcp", "reassoc", "nsz"}

# parameter vector
P_GX = 0  # gravity, m/s^2 (x, y)
P_GY = 1
P_RHO = 2  # air density, kg/m^3
P_EA = 3  # bundle axial stiffness, N
P_BA = 4  # bundle internal damping, N s
P_FT = 5  # tangential drag factor 0.5 rho Cd_t pi N d, kg/m^2
P_FN = 6  # cross-flow drag factor 0.5 rho Cd_n N d, kg/m^2
P_MBODY = 7  # payload + pack mass, kg (without the stowed line)
P_CDSPAY = 8  # payload drag area, m^2
P_CDS0 = 9  # pilot chute: steady drag area, m^2
P_CDSPK = 10  # peak drag area, m^2
P_RAMP = 11  # linear rise time, s
P_SIGMA = 12  # Gaussian width, s
P_TF = 13  # inflation time, s
P_FRIC = 14  # pack friction, N
P_FRICLAW = 15  # 0 constant, 1 proportional to the stowed length
P_L = 16  # line length, m
P_EX = 17  # unit vector of the initial flight direction (x, y)
P_EY = 18
P_DRIVE = 19  # 1: the body's velocity is prescribed (verification), 0: free
P_DRIVE_DVX = 20  # prescribed velocity change of the body, m/s
P_DRIVE_DVY = 21
P_DRIVE_T = 22  # its smoothstep ramp time, s (0: a step at t = 0)
P_TWIN = 23  # end of the inflation window, s
P_BLOWUP = 24  # energy blow-up factor
P_SNWIN = 25  # window after stretch for the first snatch peak, s
P_TAUT0 = 26  # 1: the whole line is out and elastic at t = 0 (verification runs)
P_STOP_AFTER = 27  # stop rule: end the run this long after line stretch, s (0: run to the end)
N_PAR = 28

# time-series columns
TS_T = 0
TS_BX = 1  # body (node 0) position and velocity, m, m/s
TS_BY = 2
TS_BVX = 3
TS_BVY = 4
TS_PX = 5  # pilot chute position and velocity
TS_PY = 6
TS_PVX = 7
TS_PVY = 8
TS_EXTR = 9  # extracted length, m
TS_TTOP = 10  # tension at the pilot-chute end, N
TS_TMOUTH = 11  # tension at the pack mouth, N
TS_CDS = 12  # pilot-chute drag area, m^2
TS_KE = 13  # kinetic energy, J
TS_EEL = 14  # elastic energy, J
TS_WG = 15  # work of gravity, J
TS_DDAMP = 16  # dissipated by the dampers (and the tension-only clip), J
TS_DDRAG = 17  # dissipated by drag (line, pilot chute, payload), J
TS_DFRIC = 18  # dissipated by pack friction, J
TS_WDRIVE = 19  # work of the prescribed motion, J
TS_PMX = 20  # momentum, kg m/s
TS_PMY = 21
TS_IMPX = 22  # external impulse (gravity, drag, drive), N s
TS_IMPY = 23
TS_WSPR = 24  # work of the springs on the nodes (for the integrator's energy error), J
TS_MI = 25  # index of the node in the mouth
TS_DPICK = 26  # dissipated by the pickup of line at the mouth (inelastic accretion), J
TS_DTAPE = 27  # lost at tape breaks: the elastic tapes' stored energy 0.5 k_t delta^2, J
N_TS = 28

# scalar results
R_STATUS = 0  # 0 ok, 1 NaN, 2 energy blow-up
R_TFAIL = 1
R_TSTRETCH = 2  # line stretch time, s (nan if none)
R_DV = 3  # payload minus pilot-chute speed along the line at stretch, m/s
R_SNATCH = 4  # largest tension after stretch, N
R_SNATCH_T = 5
R_SNATCH_J = 6  # its segment
R_SNATCH_PAY = 7  # largest tension of segment 0 after stretch
R_SNATCH_TOP = 8  # largest tension of segment n-2 after stretch
R_TMAX = 9  # largest tension anywhere, any time
R_TMAX_T = 10
R_TMAX_J = 11
R_PINF = 12  # largest pilot-end tension in the inflation window before the first tape is reached
R_PINF_T = 13
R_NSTEPS = 14
R_MI_END = 15
R_SNATCH1 = 16  # largest tension within P_SNWIN after stretch, N
R_SNATCH1_T = 17
N_RES = 18

# per-tape records
TP_REACH = 0
TP_BREAK = 1
TP_PEAK = 2  # the tape's largest load, N (at most its F_break)
TP_STOP = 3  # first time after reach that v_rel <= 0 while held
N_TP = 4


@njit(cache=True)
def cds_pc(t: float, p: np.ndarray) -> float:
    """Pilot-chute drag area CdS(t), m^2 (paper eq. 6, :func:`chuteline.pilot_chute.drag_area_scalar_m2`)."""
    return drag_area_scalar_m2(p[P_CDS0], p[P_CDSPK], p[P_RAMP], p[P_SIGMA], p[P_TF], t)


@njit(cache=True)
def friction_N(extracted_m: float, p: np.ndarray) -> float:
    """Pack friction, N (:func:`chuteline.pack.friction_scalar_N`)."""
    return friction_scalar_N(p[P_FRIC], p[P_FRICLAW], extracted_m, p[P_L])


@njit(cache=True)
def drive_velocity(t: float, p: np.ndarray, v0x: float, v0y: float) -> tuple[float, float]:
    """Prescribed body velocity: v0 + dv * smoothstep(t / t_ramp) (3 r^2 - 2 r^3), m/s."""
    if p[P_DRIVE_T] <= 0.0:
        r = 1.0 if t >= 0.0 else 0.0
    else:
        q = t / p[P_DRIVE_T]
        q = 0.0 if q < 0.0 else (1.0 if q > 1.0 else q)
        r = q * q * (3.0 - 2.0 * q)
    return v0x + p[P_DRIVE_DVX] * r, v0y + p[P_DRIVE_DVY] * r


@njit(cache=True, inline="always", error_model="numpy", fastmath=_FM)
def _tension(dx, dy, dvx, dvy, rest, ea, ba, inv_l0):
    """Tension-only spring-damper of one segment: (T, ux, uy, length, stretch), N and m.

    T = max(0, (EA (l - rest) + BA dl/dt) / l0) for l > rest, else 0 (MODEL.md section 2);
    rest is always the segment's rest length l0 (no rest length ever changes).
    """
    ln = math.sqrt(dx * dx + dy * dy)
    if ln > 0.0:
        il = 1.0 / ln
        ux = dx * il
        uy = dy * il
    else:
        ux = 0.0
        uy = 0.0
    stretch = ln - rest
    t = 0.0
    if stretch > 0.0:
        t = (ea * stretch + ba * (dvx * ux + dvy * uy)) * inv_l0
        if t < 0.0:
            t = 0.0
    return t, ux, uy, ln, stretch


@njit(cache=True, inline="always", error_model="numpy", fastmath=_FM)
def _spawn(j, xj, yj, t, bx, by, bvx, bvy, X, Y, VX, VY, M, IM, m_node, t_release):
    """Release node j (= mi - 1) at (xj, yj) with node mi's velocity and the mass it accreted.

    Node mi gives back what it drew above its own mass; the next stowed node j - 1 sits at the
    mouth with the body. Momentum, position and tension stay continuous. Returns the new mi (j).
    """
    mi = j + 1
    X[j] = xj
    Y[j] = yj
    VX[j] = VX[mi]
    VY[j] = VY[mi]
    M[j] = M[mi] - m_node[mi]
    M[mi] = m_node[mi]
    IM[j] = 1.0 / M[j]
    IM[mi] = 1.0 / M[mi]
    t_release[j] = t
    X[j - 1] = bx
    Y[j - 1] = by
    VX[j - 1] = bvx
    VY[j - 1] = bvy
    return j


@njit(cache=True, error_model="numpy", fastmath=_FM)
def integrate(
    p,
    m_node,
    l0,
    hold,
    hold_k,
    tape_of_node,
    X,
    Y,
    VX,
    VY,
    mi0,
    bvx0,
    bvy0,
    dt,
    n_steps,
    ts_every,
    fd_every,
    ts_out,
    f_x,
    f_y,
    f_vx,
    f_vy,
    f_T,
    f_Tmean,
    f_Tseg,
    f_el,
    f_alpha,
    t_release,
    alpha_ramp_s,
    tape_rec,
    res,
):
    """Run the lumped model for ``n_steps`` steps of ``dt``; write the outputs in place.

    With ``p[P_STOP_AFTER]`` > 0 the run ends earlier, at the first time-series sample at or
    after both t_stretch + P_STOP_AFTER and the end of the inflation window P_TWIN (a line
    that does not stretch runs all ``n_steps``); ``res[R_NSTEPS]`` is the last step done.

    ``m_node``: node masses, kg (node 0's and the stowed ones belong to the body until drawn
    out; they are written at the mouth, where they act); ``hold``: > 0 where a tape holds the
    node (its F_break, N); ``hold_k``: the stiffness k_t of that tape, N/m (0: a rigid tape,
    the junction is the line segment alone); X, Y, VX, VY: initial states of the free nodes (overwritten with
    the final ones). ``t_release`` gets each node's spawn time
    (nan while stowed, -1 if free at t = 0; node 0: line stretch). ``res[R_STATUS]`` is 0 on
    success, 1 on NaN, 2 on energy blow-up.
    """
    n = X.shape[0]
    nseg = n - 1
    TS = np.zeros(nseg)  # segment tension, N (the junction: the friction force applied)
    UX = np.zeros(nseg)
    UY = np.zeros(nseg)
    STR = np.zeros(nseg)  # stretch l - l0, m (elastic segments)
    EL = np.zeros(nseg, dtype=np.bool_)  # elastic this step
    SACC = np.zeros(nseg)  # sum of segment tension since the last field sample
    FX = np.zeros(n)  # gravity + tension on free nodes
    FY = np.zeros(n)
    DX = np.zeros(n)  # drag on free nodes
    DY = np.zeros(n)
    VXM = np.zeros(n)  # step-mean velocities
    VYM = np.zeros(n)
    M = m_node.copy()  # current node masses (node mi carries the line it has drawn)
    IM = 1.0 / M
    kk = p[P_EA] / l0
    inv_l0 = 1.0 / l0
    arc_above = np.zeros(n)  # rest length of line above node i
    for j in range(nseg - 1, -1, -1):
        arc_above[j] = arc_above[j + 1] + l0[j]
    ea = p[P_EA]
    ba = p[P_BA]
    gx = p[P_GX]
    gy = p[P_GY]
    ex = p[P_EX]
    ey = p[P_EY]
    ft = p[P_FT]
    fn = p[P_FN]
    rho = p[P_RHO]
    drive = p[P_DRIVE] != 0.0
    twin = p[P_TWIN]
    snwin = p[P_SNWIN]
    stop_after = p[P_STOP_AFTER]
    stop_rule = stop_after > 0.0 and p[P_TAUT0] == 0.0

    mi = mi0
    bx = X[0]
    by = Y[0]
    bvx = bvx0
    bvy = bvy0
    m_body = p[P_MBODY]
    for i in range(mi):
        m_body += m_node[i]
        X[i] = bx
        Y[i] = by
        VX[i] = bvx
        VY[i] = bvy
    for i in range(n):
        t_release[i] = math.nan if i < mi else -1.0
    ke0 = 0.5 * m_body * (bvx * bvx + bvy * bvy)
    eel0 = 0.0
    for i in range(mi, n):
        ke0 += 0.5 * M[i] * (VX[i] * VX[i] + VY[i] * VY[i])

    # junction state: elastic (held by a tape, or line stretched) or being drawn out
    held = False
    stretched = False
    cmax = 0.0  # longest chord drawn of the junction so far, m
    c_prev = 0.0
    d_tape = 0.0  # stretch of the holding elastic tape, m
    d_rate = 0.0  # its rate over the last step, m/s
    t_junc = 0.0  # the held junction's tension with an elastic tape, N
    k_tape = 0.0  # stiffness of the holding tape, N/m (0: rigid, or none holding)
    f_applied = 0.0  # friction force applied at the last step, N
    t_stretch = math.nan
    dv_stretch = math.nan
    if p[P_TAUT0] != 0.0:
        held = True
        stretched = True
        t_stretch = 0.0
        t_release[0] = 0.0
    snatch = 0.0
    snatch_t = math.nan
    snatch_j = 0.0
    snatch1 = 0.0
    snatch1_t = math.nan
    snatch_pay = 0.0
    snatch_top = 0.0
    tmax = 0.0
    tmax_t = 0.0
    tmax_j = 0.0
    pinf = 0.0
    pinf_t = 0.0
    reached_any = False  # a tape has been reached (the inflation peak is sought before that)
    wg = 0.0
    ddamp = 0.0
    ddrag = 0.0
    dfric = 0.0
    dpick = 0.0
    dtape = 0.0
    wdrive = 0.0
    wspr = 0.0
    impx = 0.0
    impy = 0.0
    n_acc = 0
    its = 0
    ifd = 0
    res[R_STATUS] = 0.0
    res[R_TFAIL] = math.nan
    k = 0
    extr = 0.0
    for k in range(n_steps + 1):
        t = k * dt
        j0 = mi - 1
        X[j0] = bx
        Y[j0] = by
        VX[j0] = bvx
        VY[j0] = bvy
        # ---- the junction: spawn, tape, stretch (at most one event per step)
        j = mi - 1
        dxj = X[mi] - bx
        dyj = Y[mi] - by
        c = math.sqrt(dxj * dxj + dyj * dyj)
        if not stretched:
            fr = friction_N(arc_above[mi] + (c if c < l0[j] else l0[j]), p)
            tp = tape_of_node[j]
            if not held:
                c_hold = l0[j] + fr / kk[j]
                if c >= c_hold:
                    # the drawn segment turns elastic at tension F: half the friction work
                    # over its last F / k was elastic storage, not dissipation
                    dfric -= 0.5 * fr * fr / kk[j]
                    if j > 0 and tp < 0:
                        # spawn node j on the junction, its segment to node mi at c_hold
                        q = (c - c_hold) / c
                        mi = _spawn(
                            j, bx + q * dxj, by + q * dyj, t, bx, by, bvx, bvy, X, Y, VX, VY, M, IM, m_node, t_release
                        )
                        cmax = 0.0
                        dxj = X[mi] - bx
                        dyj = Y[mi] - by
                        c = math.sqrt(dxj * dxj + dyj * dyj)
                    else:
                        # a tape holds node j, or j = 0 (line stretch): the junction turns
                        # elastic at exactly c_hold. Node mi overshot it within the step by
                        # c - c_hold <= v_rel dt; it is set back onto the junction at c_hold
                        # (an arrival delayed by < dt, velocity kept), so the segment starts
                        # at tension F with its true rest length l0
                        q = c_hold / c
                        X[mi] = bx + q * dxj
                        Y[mi] = by + q * dyj
                        dxj = X[mi] - bx
                        dyj = Y[mi] - by
                    if j == 0:
                        stretched = True
                        held = True
                        frac = 1.0
                        if c > c_prev and c_prev < c_hold:
                            frac = (c_hold - c_prev) / (c - c_prev)
                        t_stretch = t - dt + frac * dt
                        dxl = X[0] - X[n - 1]
                        dyl = Y[0] - Y[n - 1]
                        dl = math.sqrt(dxl * dxl + dyl * dyl)
                        dv_stretch = ((VX[0] - VX[n - 1]) * dxl + (VY[0] - VY[n - 1]) * dyl) / dl
                        t_release[0] = t_stretch
                    elif tp >= 0:
                        held = True
                        reached_any = True
                        tape_rec[tp, TP_REACH] = t
                        k_tape = hold_k[j]
                        d_tape = 0.0
                        d_rate = 0.0
            if held and tp >= 0:
                # the held junction (from the step of contact on: a tape weaker than the
                # contact load breaks on contact)
                if k_tape > 0.0:
                    # the line segment (Kelvin-Voigt) in series with the massless tape spring:
                    # k_t d = k_j (c - l0 - d) + c_j (dc/dt - dd/dt), d stepped backward Euler
                    # (tension-only: d >= 0; the chord is taken after a set-back onto c_hold)
                    cj = ba * inv_l0[j]
                    cn = math.sqrt(dxj * dxj + dyj * dyj)
                    e_j = cn - l0[j]
                    d_new = 0.0
                    if e_j > 0.0:
                        cdot = ((VX[mi] - bvx) * dxj + (VY[mi] - bvy) * dyj) / cn
                        d_new = (kk[j] * e_j + cj * cdot + cj * d_tape / dt) / (k_tape + kk[j] + cj / dt)
                        if d_new < 0.0:
                            d_new = 0.0
                    d_rate = (d_new - d_tape) / dt
                    d_tape = d_new
                    tj = k_tape * d_new
                    t_junc = tj
                else:
                    tj, _, _, _, _ = _tension(dxj, dyj, VX[mi] - bvx, VY[mi] - bvy, l0[j], ea, ba, inv_l0[j])
                # the tape's load: the junction's tension, up to F_break (there it breaks; the
                # step-level excess belongs to the line, which the tape no longer holds)
                tl = tj if tj < hold[j] else hold[j]
                if tl > tape_rec[tp, TP_PEAK]:
                    tape_rec[tp, TP_PEAK] = tl
                if tj >= hold[j]:
                    tape_rec[tp, TP_BREAK] = t
                    if k_tape > 0.0:
                        # the line's point where the tape held it is d from the mouth: node j is
                        # released there (the line segment keeps its stretch and tension); the
                        # tape's stored energy is lost with it
                        dtape += 0.5 * k_tape * d_tape * d_tape
                        q = d_tape / math.sqrt(dxj * dxj + dyj * dyj)
                        mi = _spawn(
                            j, bx + q * dxj, by + q * dyj, t, bx, by, bvx, bvy, X, Y, VX, VY, M, IM, m_node, t_release
                        )
                        k_tape = 0.0
                        d_tape = 0.0
                        d_rate = 0.0
                    else:
                        mi = _spawn(j, bx, by, t, bx, by, bvx, bvy, X, Y, VX, VY, M, IM, m_node, t_release)
                    cmax = 0.0
                    held = False
                    c = 0.0
                elif math.isnan(tape_rec[tp, TP_STOP]):
                    if (bvx - VX[n - 1]) * ex + (bvy - VY[n - 1]) * ey <= 0.0:
                        tape_rec[tp, TP_STOP] = t
        c_prev = c
        jlo = mi - 1
        # ---- pass A: segments -> tensions, forces, drag, elastic energy, peaks
        for i in range(mi, n):
            FX[i] = M[i] * gx
            FY[i] = M[i] * gy
            DX[i] = 0.0
            DY[i] = 0.0
        fbx = 0.0  # tension on the body
        fby = 0.0
        dbx = 0.0  # drag on the body
        dby = 0.0
        e_el = 0.0
        tstep = 0.0
        jstep = jlo
        for j in range(jlo, nseg):
            tj, ux, uy, ln, sj = _tension(
                X[j + 1] - X[j], Y[j + 1] - Y[j], VX[j + 1] - VX[j], VY[j + 1] - VY[j], l0[j], ea, ba, inv_l0[j]
            )
            UX[j] = ux
            UY[j] = uy
            free_lo = j >= mi
            if not free_lo and not held:
                # the junction being drawn out: only the friction acts (applied after the kick)
                EL[j] = False
                TS[j] = f_applied
                STR[j] = 0.0
                SACC[j] += f_applied
                if f_applied > tstep:
                    tstep = f_applied
                    jstep = j
                continue
            if k_tape > 0.0 and not free_lo:
                # the junction held by an elastic tape: the series tension; the line
                # segment's own stretch is the chord less the tape's stretch
                tj = t_junc
                sj = ln - l0[j] - d_tape
                e_el += 0.5 * k_tape * d_tape * d_tape
            EL[j] = True
            TS[j] = tj
            STR[j] = sj
            SACC[j] += tj
            if sj > 0.0:
                e_el += 0.5 * kk[j] * sj * sj
            if tj > tstep:
                tstep = tj
                jstep = j
            fx = tj * ux
            fy = tj * uy
            FX[j + 1] -= fx
            FY[j + 1] -= fy
            if free_lo:
                FX[j] += fx
                FY[j] += fy
            else:
                fbx += fx
                fby += fy
            if free_lo or stretched:
                vx = 0.5 * (VX[j] + VX[j + 1])
                vy = 0.5 * (VY[j] + VY[j + 1])
                vt = vx * ux + vy * uy
                vnx = vx - vt * ux
                vny = vy - vt * uy
                vn = math.sqrt(vnx * vnx + vny * vny)
                at = 0.5 * ln * ft * abs(vt) * vt
                an = 0.5 * ln * fn * vn
                hx = -(at * ux + an * vnx)
                hy = -(at * uy + an * vny)
                DX[j + 1] += hx
                DY[j + 1] += hy
                if free_lo:
                    DX[j] += hx
                    DY[j] += hy
                else:
                    dbx += hx
                    dby += hy
        n_acc += 1
        if tstep > tmax:
            tmax = tstep
            tmax_t = t
            tmax_j = jstep
        if t <= twin and not reached_any and TS[nseg - 1] > pinf:
            pinf = TS[nseg - 1]
            pinf_t = t
        if stretched:
            if tstep > snatch:
                snatch = tstep
                snatch_t = t
                snatch_j = jstep
            if t - t_stretch <= snwin and tstep > snatch1:
                snatch1 = tstep
                snatch1_t = t
            if TS[0] > snatch_pay:
                snatch_pay = TS[0]
            if TS[nseg - 1] > snatch_top:
                snatch_top = TS[nseg - 1]
            extr = arc_above[0]
        else:
            extr = arc_above[mi] + (c if c < l0[mi - 1] else l0[mi - 1])
        # ---- outputs at time t (positions x_k, velocities v_{k-1/2})
        if k % ts_every == 0 and its < ts_out.shape[0]:
            ke = 0.5 * m_body * (bvx * bvx + bvy * bvy)
            pmx = m_body * bvx
            pmy = m_body * bvy
            for i in range(mi, n):
                ke += 0.5 * M[i] * (VX[i] * VX[i] + VY[i] * VY[i])
                pmx += M[i] * VX[i]
                pmy += M[i] * VY[i]
            row = ts_out[its]
            row[TS_T] = t
            row[TS_BX] = bx
            row[TS_BY] = by
            row[TS_BVX] = bvx
            row[TS_BVY] = bvy
            row[TS_PX] = X[n - 1]
            row[TS_PY] = Y[n - 1]
            row[TS_PVX] = VX[n - 1]
            row[TS_PVY] = VY[n - 1]
            row[TS_EXTR] = extr
            row[TS_TTOP] = TS[nseg - 1]
            row[TS_TMOUTH] = TS[0] if stretched else TS[mi - 1]
            row[TS_CDS] = cds_pc(t, p)
            row[TS_KE] = ke
            row[TS_EEL] = e_el
            row[TS_WG] = wg
            row[TS_DDAMP] = ddamp
            row[TS_DDRAG] = ddrag
            row[TS_DFRIC] = dfric
            row[TS_DPICK] = dpick
            row[TS_DTAPE] = dtape
            row[TS_WDRIVE] = wdrive
            row[TS_PMX] = pmx
            row[TS_PMY] = pmy
            row[TS_IMPX] = impx
            row[TS_IMPY] = impy
            row[TS_WSPR] = wspr
            row[TS_MI] = mi
            its += 1
            if not (math.isfinite(ke) and math.isfinite(e_el)):
                res[R_STATUS] = 1.0
                res[R_TFAIL] = t
                break
            if its == 1:
                eel0 = e_el  # elastic energy at t = 0 (a pre-stretched verification line)
            allowed = ke0 + eel0 + wg + wdrive
            if allowed < ke0 + eel0:
                allowed = ke0 + eel0
            if ke + e_el > p[P_BLOWUP] * allowed + 1.0:
                res[R_STATUS] = 2.0
                res[R_TFAIL] = t
                break
        if k % fd_every == 0 and ifd < f_x.shape[0]:
            for i in range(n):
                if i < mi - 1:
                    f_x[ifd, i] = bx
                    f_y[ifd, i] = by
                    f_vx[ifd, i] = bvx
                    f_vy[ifd, i] = bvy
                else:
                    f_x[ifd, i] = X[i]
                    f_y[ifd, i] = Y[i]
                    f_vx[ifd, i] = VX[i]
                    f_vy[ifd, i] = VY[i]
                if i == 0:
                    f_T[ifd, i] = TS[0]
                    f_Tmean[ifd, i] = SACC[0] / n_acc
                elif i == n - 1:
                    f_T[ifd, i] = TS[nseg - 1]
                    f_Tmean[ifd, i] = SACC[nseg - 1] / n_acc
                else:
                    f_T[ifd, i] = 0.5 * (TS[i - 1] + TS[i])
                    f_Tmean[ifd, i] = 0.5 * (SACC[i - 1] + SACC[i]) / n_acc
                tr = t_release[i]
                if math.isnan(tr):
                    f_alpha[ifd, i] = 0.0
                elif alpha_ramp_s <= 0.0:
                    f_alpha[ifd, i] = 1.0
                else:
                    a = (t - tr) / alpha_ramp_s
                    f_alpha[ifd, i] = 1.0 if a > 1.0 else (0.0 if a < 0.0 else a)
            for j in range(nseg):
                f_Tseg[ifd, j] = TS[j]
                f_el[ifd, j] = 1.0 if (j >= jlo and EL[j]) else 0.0
                SACC[j] = 0.0
            n_acc = 0
            ifd += 1
        if k == n_steps:
            break
        # ---- stop rule: the snatch's ring-down window is over (and the inflation window);
        # only at a time-series sample, so the last sample is the window's end
        if stop_rule and stretched and k % ts_every == 0 and t >= t_stretch + stop_after and t >= twin:
            break
        # ---- pilot-chute drag on node n-1, payload drag on the body
        ip = n - 1
        sp = math.sqrt(VX[ip] * VX[ip] + VY[ip] * VY[ip])
        qd = 0.5 * rho * sp * cds_pc(t, p)
        DX[ip] -= qd * VX[ip]
        DY[ip] -= qd * VY[ip]
        sb = math.sqrt(bvx * bvx + bvy * bvy)
        qb = 0.5 * rho * sb * p[P_CDSPAY]
        dbx -= qb * bvx
        dby -= qb * bvy
        # ---- kick: the body, then the node in the mouth with the pack friction
        bvxo = bvx
        bvyo = bvy
        fbex = m_body * gx + dbx  # external force on the body
        fbey = m_body * gy + dby
        jx = 0.0
        jy = 0.0
        if drive:
            nvx, nvy = drive_velocity(t + 0.5 * dt, p, bvx0, bvy0)
            jx = m_body * (nvx - bvx) - dt * (fbex + fbx)
            jy = m_body * (nvy - bvy) - dt * (fbey + fby)
            bvx = nvx
            bvy = nvy
        else:
            bvx += dt * (fbex + fbx) / m_body
            bvy += dt * (fbey + fby) / m_body
        i = mi
        vmo_x = VX[i]
        vmo_y = VY[i]
        VX[i] += dt * (FX[i] + DX[i]) * IM[i]
        VY[i] += dt * (FY[i] + DY[i]) * IM[i]
        jfx = 0.0
        jfy = 0.0
        f_applied = 0.0
        if not held and p[P_FRIC] > 0.0:
            if c > 1e-9:
                ux = dxj / c
                uy = dyj / c
            else:
                ux = -ex
                uy = -ey
            crate = (VX[i] - bvx) * ux + (VY[i] - bvy) * uy
            if crate > 0.0:
                jmax = friction_N(extr, p) * dt
                mr = M[i] if drive else M[i] * m_body / (M[i] + m_body)
                jm = mr * crate
                if jm > jmax:
                    jm = jmax
                f_applied = jm / dt
                jfx = -jm * ux
                jfy = -jm * uy
                VX[i] += jfx * IM[i]
                VY[i] += jfy * IM[i]
                if drive:
                    jx += jfx
                    jy += jfy
                else:
                    bvx -= jfx / m_body
                    bvy -= jfy / m_body
        bmx = 0.5 * (bvx + bvxo)
        bmy = 0.5 * (bvy + bvyo)
        wg += dt * m_body * (gx * bmx + gy * bmy)
        ddrag -= dt * (dbx * bmx + dby * bmy)
        wdrive += jx * bmx + jy * bmy
        sdx = dbx
        sdy = dby
        # ---- pass B: kick, budgets with the step-mean velocity, drift
        for i in range(mi, n):
            if i == mi:
                vox = vmo_x
                voy = vmo_y
            else:
                vox = VX[i]
                voy = VY[i]
                VX[i] = vox + dt * (FX[i] + DX[i]) * IM[i]
                VY[i] = voy + dt * (FY[i] + DY[i]) * IM[i]
            vmx = 0.5 * (vox + VX[i])
            vmy = 0.5 * (voy + VY[i])
            VXM[i] = vmx
            VYM[i] = vmy
            wg += dt * M[i] * (gx * vmx + gy * vmy)
            ddrag -= dt * (DX[i] * vmx + DY[i] * vmy)
            sdx += DX[i] + M[i] * gx
            sdy += DY[i] + M[i] * gy
            X[i] += dt * VX[i]
            Y[i] += dt * VY[i]
        if jfx != 0.0 or jfy != 0.0:
            dfric -= jfx * (VXM[mi] - bmx) + jfy * (VYM[mi] - bmy)
        # ---- pass C: the dampers' dissipation with the step-mean stretch rate
        VXM[mi - 1] = bmx
        VYM[mi - 1] = bmy
        if stretched:
            VXM[0] = bmx
            VYM[0] = bmy
        for j in range(mi - 1, nseg):
            tj = TS[j]
            if EL[j] and tj > 0.0:
                rate_m = (VXM[j + 1] - VXM[j]) * UX[j] + (VYM[j + 1] - VYM[j]) * UY[j]
                tel = kk[j] * STR[j]
                if k_tape > 0.0 and j == mi - 1 and not stretched:
                    # elastic tape: the line segment's stretch rate is the chord's less the tape's
                    ddamp += dt * (tj - tel) * (rate_m - d_rate)
                    wspr -= dt * (tel * (rate_m - d_rate) + tj * d_rate)
                else:
                    ddamp += dt * (tj - tel) * rate_m
                    wspr -= dt * tel * rate_m
        impx += dt * (sdx + m_body * gx) + jx
        impy += dt * (sdy + m_body * gy) + jy
        bx += dt * bvx
        by += dt * bvy
        # ---- accretion: node mi takes up the line it has drawn, at the body's velocity
        if not held and mi >= 2:
            dxa = X[mi] - bx
            dya = Y[mi] - by
            ca = math.sqrt(dxa * dxa + dya * dya)
            lj = l0[mi - 1]
            if ca > lj:
                ca = lj
            if ca > cmax:
                dm = m_node[mi - 1] * (ca - cmax) / lj
                cmax = ca
                mo = M[mi]
                wx = VX[mi] - bvx
                wy = VY[mi] - bvy
                dpick += 0.5 * mo * dm / (mo + dm) * (wx * wx + wy * wy)
                VX[mi] = (mo * VX[mi] + dm * bvx) / (mo + dm)
                VY[mi] = (mo * VY[mi] + dm * bvy) / (mo + dm)
                M[mi] = mo + dm
                IM[mi] = 1.0 / M[mi]
                m_body -= dm
    res[R_TSTRETCH] = t_stretch
    res[R_DV] = dv_stretch
    res[R_SNATCH] = snatch if stretched else math.nan
    res[R_SNATCH_T] = snatch_t
    res[R_SNATCH_J] = snatch_j
    res[R_SNATCH_PAY] = snatch_pay if stretched else math.nan
    res[R_SNATCH_TOP] = snatch_top if stretched else math.nan
    res[R_TMAX] = tmax
    res[R_TMAX_T] = tmax_t
    res[R_TMAX_J] = tmax_j
    res[R_PINF] = pinf
    res[R_PINF_T] = pinf_t
    res[R_NSTEPS] = k
    res[R_MI_END] = mi
    res[R_SNATCH1] = snatch1 if stretched else math.nan
    res[R_SNATCH1_T] = snatch1_t
    for i in range(mi):
        X[i] = bx
        Y[i] = by
        VX[i] = bvx
        VY[i] = bvy
