"""Compiled time loop of the lumped-mass line model: record layouts, step functions, monitors (MODEL.md section 5).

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
0.5 k_t d^2 is booked as lost (budget ``tape_break_J``).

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

Monitors, every step: the largest tensions (anywhere, at inflation, after stretch) and, per
tape, the largest tension of the line just above it (its *band*: the segments whose lower node
lies above the tape's by at most ``tape_band_s_norm`` of the line) from its reach to
``tape_band_after_s`` after its release, a load pulse shorter than the field's output step
included.

Layouts: every record the kernel reads or writes is declared once below as a text table of
``name  kind  meaning`` lines, read by :func:`layout_table` into (name, dtype or unit, meaning)
rows and turned into a numpy structured dtype (:data:`PAR_DTYPE`,
:data:`NODE_DTYPE`, :data:`TS_DTYPE`, :data:`RES_DTYPE`, :data:`TAPE_DTYPE`); the kernel's
own float vectors (the junction's state, the energy budgets, the field output's planes) are
tuples of names turned into index maps (:func:`index_map`). Code indexes by name only.
"""

from __future__ import annotations

import math
import re
from collections import namedtuple

import numpy as np
from numba import njit

from chuteline.models._common import B_FRIC, pack_friction_N, pilot_cds_m2
from chuteline.tapes import LAW_SLIP

# fast-math flags that keep NaN and inf semantics (the NaN / blow-up checks rely on them)
_FM = {"contract", "arcp", "reassoc", "nsz"}


def layout_table(text: str) -> tuple[tuple[str, str, str], ...]:
    """The (name, dtype or unit, meaning) rows of a layout table written as text.

    One row a line: ``name  kind  meaning``, the columns apart by two or more spaces (a single
    space may stand inside a kind, ``kg m/s``, or a meaning); blank lines are skipped.
    """
    rows = []
    for line in text.splitlines():
        if line.strip():
            name, kind, meaning = re.split(r"\s{2,}", line.strip(), maxsplit=2)
            rows.append((name, kind, meaning))
    return tuple(rows)


def record_dtype(table: tuple[tuple[str, str, str], ...]) -> np.dtype:
    """The numpy structured dtype of a layout table of (name, dtype, meaning) rows."""
    return np.dtype([(name, kind) for name, kind, _ in table])


def index_map(name: str, names: tuple[str, ...]):
    """A named tuple mapping each name to its index (compile-time constants in the kernel)."""
    return namedtuple(name, names)(*range(len(names)))


#: The physics of one run (what :func:`chuteline.models.lumped.with_changes` may change).
PHYSICS = layout_table("""
g_x_m_s2            f8  gravity, x
g_y_m_s2            f8  gravity, y (up)
rho_kg_m3           f8  air density
EA_N                f8  bundle axial stiffness
BA_Ns               f8  bundle internal damping
ft_kg_m2            f8  tangential drag factor 0.5 rho Cd_t pi N d
fn_kg_m2            f8  cross-flow drag factor 0.5 rho Cd_n N d
m_body_kg           f8  payload + pack mass, without the stowed line
cds_payload_m2      f8  payload drag area
e_x                 f8  unit vector of the initial flight direction, x
e_y                 f8  unit vector of the initial flight direction, y
drive               f8  1: the body's velocity is prescribed (verification), 0: free
drive_dvx_m_s       f8  prescribed velocity change of the body, x
drive_dvy_m_s       f8  prescribed velocity change of the body, y
drive_ramp_s        f8  its smoothstep ramp time (0: a step at t = 0)
inflation_window_s  f8  end of the inflation window
blowup_factor       f8  energy blow-up factor
snatch_window_s     f8  window after stretch for the first snatch peak
taut_at_start       f8  1: the whole line is out and elastic at t = 0 (verification runs)
stop_after_s        f8  stop rule: end the run this long after line stretch (0: run to the end)
""")
#: Run control, from the problem's step and initial state.
RUN_CONTROL = layout_table("""
dt_s               f8  time step
n_steps            i8  steps to run
ts_every           i8  steps between time-series samples
fd_every           i8  steps between field samples
mi0                i8  lowest free node at t = 0
body_vx0_m_s       f8  initial body velocity, x
body_vy0_m_s       f8  initial body velocity, y
alpha_ramp_s       f8  ramp of the output's deployment factor after a node's release
tape_band_s_norm   f8  width of each tape's recorded band above it (normalised arc length)
tape_band_after_s  f8  the band is recorded from the tape's reach to this long after its release
""")
#: Parameters and run control of one run: one record of :data:`PAR_DTYPE`.
PARAMS = PHYSICS + RUN_CONTROL
PAR_DTYPE = record_dtype(PARAMS)

#: Per node i (``l0_m``: segment i from node i to i + 1; unused at the last node).
NODE = layout_table("""
m_kg        f8  node mass (node 0's and the stowed ones belong to the body until drawn out)
l0_m        f8  rest length of segment i
hold_N      f8  F_break of a tape holding the node (0: plain line)
hold_k_N_m  f8  stiffness k_t of that tape (0: rigid tape)
tape        i8  index of the tape at the node, -1 if none
law         i8  its law (chuteline.tapes.LAW_BREAK or LAW_SLIP)
slip_m      f8  a slip tie's slip length
""")
NODE_DTYPE = record_dtype(NODE)

#: Time-series sample: (name in the output dataset, unit, meaning); one float64 record per sample.
TIMESERIES = layout_table("""
time_s                  s       time
extracted_length_m      m       extracted (paid-out, unstretched) line length
tension_pilot_end_N     N       bundle tension at the pilot-chute end (last segment)
tension_pack_mouth_N    N       bundle tension just outside the pack mouth (payload end after stretch)
cds_m2                  m^2     pilot-chute drag area
payload_x_m             m       payload (node 0) x, horizontal
payload_y_m             m       payload (node 0) y, up
payload_v_x_m_s         m/s     payload velocity, x
payload_v_y_m_s         m/s     payload velocity, y
pilot_chute_x_m         m       pilot-chute x, horizontal
pilot_chute_y_m         m       pilot-chute y, up
pilot_chute_v_x_m_s     m/s     pilot-chute velocity, x
pilot_chute_v_y_m_s     m/s     pilot-chute velocity, y
kinetic_J               J       kinetic energy of all masses
elastic_J               J       elastic energy of the segments
work_gravity_J          J       work of gravity since t = 0
damping_J               J       dissipated by the line's internal damping
drag_J                  J       dissipated by drag (line, pilot chute, payload)
friction_J              J       dissipated by pack friction
work_drive_J            J       work of a prescribed payload motion (verification runs)
momentum_x_kg_m_s       kg m/s  total momentum, x
momentum_y_kg_m_s       kg m/s  total momentum, y
external_impulse_x_N_s  N s     impulse of the external forces since t = 0, x
external_impulse_y_N_s  N s     impulse of the external forces since t = 0, y
work_springs_J          J       work of the springs on the nodes since t = 0
pickup_J                J       dissipated by the pickup of line at the mouth (inelastic accretion)
tape_break_J            J       lost at tape breaks: the elastic tapes' stored energy
tie_J                   J       dissipated by the slip ties the line slid through
mouth_node              1       index of the lowest free node (the node in the mouth)
""")
TS_DTYPE = np.dtype([(name, "f8") for name, _, _ in TIMESERIES])

#: Scalar results of a run (one record).
RESULTS = layout_table("""
status                 i8  0 ok, 1 NaN, 2 energy blow-up
t_fail_s               f8  time of the failure
t_stretch_s            f8  line stretch time (nan if none)
dv_stretch_m_s         f8  payload minus pilot-chute speed along the line at stretch
snatch_N               f8  largest tension after stretch
snatch_time_s          f8  its time
snatch_segment         i8  its segment
snatch_payload_end_N   f8  largest tension of segment 0 after stretch
snatch_pilot_end_N     f8  largest tension of segment n-2 after stretch
max_tension_N          f8  largest tension anywhere, any time
max_tension_time_s     f8  its time
max_tension_segment    i8  its segment
inflation_peak_N       f8  largest pilot-end tension in the inflation window before the first tape is reached
inflation_peak_time_s  f8  its time
steps_done             i8  the last step done
mouth_node_end         i8  the node in the mouth at the end
first_snatch_N         f8  largest tension within snatch_window_s after stretch
first_snatch_time_s    f8  its time
""")
RES_DTYPE = record_dtype(RESULTS)

#: Per-tape record.
TAPE = layout_table("""
reach_s           f8  time the line's pay-out reaches the tape
break_s           f8  time it breaks
peak_N            f8  its largest load (at most its F_break)
stop_s            f8  first time after reach that v_rel <= 0 while held
release_s         f8  time the line is free of it (a slip tie: its slip length has slid through)
band_peak_N       f8  largest tension in its band (_tape_bands), from reach to tape_band_after_s after release
band_peak_time_s  f8  its time
reach_v_m_s       f8  pay-out speed at the reach: node mi relative to the body, along the junction
""")
TAPE_DTYPE = record_dtype(TAPE)

#: Planes of the field output (each n_fd x n; the segment planes use the first n - 1 columns).
FIELD = index_map("Field", ("x", "y", "vx", "vy", "T", "Tmean", "alpha", "Tseg", "elastic"))
#: The kernel's planes of per-node work (state, mass and its inverse, gravity m g, tension
#: force, drag), each 1 x n.
NODE_WORK = index_map("NodeWork", ("x", "y", "vx", "vy", "m", "inv_m", "mgx", "mgy", "fx", "fy", "dx", "dy"))
WN = NODE_WORK
#: Per-segment planes (n - 1): tension (the friction on the junction being drawn), unit vector,
#: stretch l - l0, tension summed since the last field sample; constants. Segments mi..n-2
#: are elastic; the junction mi - 1 is elastic while held.
SEGMENT = index_map("Segment", ("tension", "ux", "uy", "stretch", "tension_sum", "l0", "k", "inv_l0"))
SG = SEGMENT
#: Per-node constants: mass, rest length of line above the node, a tape's F_break and k_t, a
#: slip tie's slip length (-1: a break tape or none).
NODE_CONST = index_map("NodeConst", ("m", "arc_above", "hold", "hold_k", "slip"))
NC = NODE_CONST
#: The junction's state (a float vector in the kernel).
JUNCTION = index_map(
    "Junction",
    (
        "held",  # 1: the junction is elastic (a tape holds it, or the line is stretched)
        "stretched",  # 1: line stretch has happened
        "reached_any",  # 1: a tape has been reached (the inflation peak is sought before that)
        "cmax",  # longest chord drawn of the junction so far, m
        "c_prev",  # the chord at the last step, m
        "d_tape",  # stretch of the holding elastic tape, m
        "d_rate",  # its rate over the last step, m/s
        "t_junc",  # the held junction's tension with an elastic tape, N
        "k_tape",  # stiffness of the holding tape, N/m (0: rigid, or none holding)
        "f_applied",  # friction force applied at the last step, N
        "slip_N",  # the slip tie the line slides through: its resisting force, N (0: none)
        "slip_end_m",  # the extracted length at which it lets go, m
        "slip_tape",  # its index
        "gripped",  # 1: the line stopped in the slip tie, which holds it up to its strength alone
    ),
)
#: Energy and impulse budgets since t = 0 (a float vector in the kernel), J and N s.
BUDGET = index_map(
    "Budget", ("wg", "ddamp", "ddrag", "dfric", "dpick", "dtape", "dtie", "wdrive", "wspr", "impx", "impy")
)


@njit(cache=True)
def drive_velocity(t: float, p) -> tuple[float, float]:
    """Prescribed body velocity: v0 + dv * smoothstep(t / t_ramp) (3 r^2 - 2 r^3), m/s."""
    if p.drive_ramp_s <= 0.0:
        r = 1.0 if t >= 0.0 else 0.0
    else:
        q = t / p.drive_ramp_s
        q = 0.0 if q < 0.0 else (1.0 if q > 1.0 else q)
        r = q * q * (3.0 - 2.0 * q)
    return p.body_vx0_m_s + p.drive_dvx_m_s * r, p.body_vy0_m_s + p.drive_dvy_m_s * r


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


# ---------------------------------------------------------------- set-up


@njit(cache=True, error_model="numpy", fastmath=_FM)
def _line_constants(p, nodes):
    """The per-segment planes (:data:`SEGMENT`) and per-node constants (:data:`NODE_CONST`)."""
    n = nodes.shape[0]
    nseg = n - 1
    S = np.zeros((len(SEGMENT), nseg))
    C = np.zeros((len(NODE_CONST), n))
    for j in range(nseg):
        S[SG.l0, j] = nodes[j].l0_m
        S[SG.k, j] = p.EA_N / nodes[j].l0_m
        S[SG.inv_l0, j] = 1.0 / nodes[j].l0_m
    for i in range(n):
        C[NC.slip, i] = nodes[i].slip_m if nodes[i].law == LAW_SLIP else -1.0
        C[NC.m, i] = nodes[i].m_kg
        C[NC.hold, i] = nodes[i].hold_N
        C[NC.hold_k, i] = nodes[i].hold_k_N_m
    for j in range(nseg - 1, -1, -1):  # rest length of line above node j
        C[NC.arc_above, j] = C[NC.arc_above, j + 1] + S[SG.l0, j]
    return S, C, nodes.tape.copy()


@njit(cache=True, error_model="numpy", fastmath=_FM)
def _tape_bands(p, nodes, C, n_tapes):
    """Each tape's band: its first and last segment (last < first: none), (n_tapes,) each.

    The band above the tape at node j is the segments whose lower node i lies above it by
    0 < (s_i - s_j) <= ``tape_band_s_norm`` (to 1e-9) of the line: segments j + 1 .. hi, the
    line on the loaded side of the tape, without the junction it holds.
    """
    n = nodes.shape[0]
    first = np.zeros(n_tapes, np.int64)
    last = np.full(n_tapes, -1, np.int64)
    length = C[NC.arc_above, 0]
    for j in range(n):
        tp = nodes[j].tape
        if tp < 0 or tp >= n_tapes:
            continue
        first[tp] = j + 1
        last[tp] = j
        for i in range(j + 1, n - 1):
            if (C[NC.arc_above, j] - C[NC.arc_above, i]) / length > p.tape_band_s_norm + 1e-9:
                break
            last[tp] = i
    return first, last


@njit(cache=True, error_model="numpy", fastmath=_FM)
def _initial_state(p, state, W, C, t_release, jn, res):
    """Stow nodes 0..mi0-1 at the mouth; the body's mass and the initial kinetic energy."""
    n = W.shape[1]
    for q in range(4):
        for i in range(n):
            W[q, i] = state[q, i]
    mi = p.mi0
    bx = W[WN.x, 0]
    by = W[WN.y, 0]
    bvx = p.body_vx0_m_s
    bvy = p.body_vy0_m_s
    m_body = p.m_body_kg
    for i in range(mi):
        m_body += C[NC.m, i]
        W[WN.x, i] = bx
        W[WN.y, i] = by
        W[WN.vx, i] = bvx
        W[WN.vy, i] = bvy
    for i in range(n):
        t_release[i] = math.nan if i < mi else -1.0
        _set_mass(W, i, C[NC.m, i], p)  # current node masses (node mi carries the line it has drawn)
    ke0 = 0.5 * m_body * (bvx * bvx + bvy * bvy)
    for i in range(mi, n):
        ke0 += 0.5 * W[WN.m, i] * (W[WN.vx, i] * W[WN.vx, i] + W[WN.vy, i] * W[WN.vy, i])
    res.status = 0
    res.t_fail_s = math.nan
    res.t_stretch_s = math.nan
    res.dv_stretch_m_s = math.nan
    res.snatch_time_s = math.nan
    res.first_snatch_time_s = math.nan
    if p.taut_at_start != 0.0:
        jn[JUNCTION.held] = 1.0
        jn[JUNCTION.stretched] = 1.0
        res.t_stretch_s = 0.0
        t_release[0] = 0.0
    return mi, bx, by, bvx, bvy, m_body, ke0


# ---------------------------------------------------------------- the junction


@njit(cache=True, inline="always", error_model="numpy", fastmath=_FM)
def _set_mass(W, i, m, p):
    """Node i's mass, its inverse and its weight m g."""
    W[WN.m, i] = m
    W[WN.inv_m, i] = 1.0 / m
    W[WN.mgx, i] = m * p.g_x_m_s2
    W[WN.mgy, i] = m * p.g_y_m_s2


@njit(cache=True, inline="always", error_model="numpy", fastmath=_FM)
def _spawn(j, xj, yj, t, bx, by, bvx, bvy, W, C, p, t_release):
    """Release node j (= mi - 1) at (xj, yj) with node mi's velocity and the mass it accreted.

    Node mi gives back what it drew above its own mass; the next stowed node j - 1 sits at the
    mouth with the body. Momentum, position and tension stay continuous. Returns the new mi (j).
    """
    mi = j + 1
    W[WN.x, j] = xj
    W[WN.y, j] = yj
    W[WN.vx, j] = W[WN.vx, mi]
    W[WN.vy, j] = W[WN.vy, mi]
    _set_mass(W, j, W[WN.m, mi] - C[NC.m, mi], p)
    _set_mass(W, mi, C[NC.m, mi], p)
    t_release[j] = t
    W[WN.x, j - 1] = bx
    W[WN.y, j - 1] = by
    W[WN.vx, j - 1] = bvx
    W[WN.vy, j - 1] = bvy
    return j


@njit(cache=True, inline="always", error_model="numpy", fastmath=_FM)
def _arrive(t, dt, mi, c, dxj, dyj, c_hold, body, W, S, C, tape_of_node, p, t_release, tape_rec, jn, res):
    """The drawn segment turns elastic at c_hold: spawn the next node, or a tape / stretch holds.

    Returns (mi, c, dxj, dyj) after the event.
    """
    bx, by, bvx, bvy = body
    j = mi - 1
    tp = tape_of_node[j]
    n = W.shape[1]
    if j > 0 and tp < 0:
        # spawn node j on the junction, its segment to node mi at c_hold
        q = (c - c_hold) / c
        mi = _spawn(j, bx + q * dxj, by + q * dyj, t, bx, by, bvx, bvy, W, C, p, t_release)
        jn[JUNCTION.cmax] = 0.0
        dxj = W[WN.x, mi] - bx
        dyj = W[WN.y, mi] - by
        c = math.sqrt(dxj * dxj + dyj * dyj)
    else:
        # a tape holds node j, or j = 0 (line stretch): the junction turns elastic at exactly
        # c_hold. Node mi overshot it within the step by c - c_hold <= v_rel dt; it is set back
        # onto the junction at c_hold (an arrival delayed by < dt, velocity kept), so the
        # segment starts at tension F with its true rest length l0
        q = c_hold / c
        W[WN.x, mi] = bx + q * dxj
        W[WN.y, mi] = by + q * dyj
        dxj = W[WN.x, mi] - bx
        dyj = W[WN.y, mi] - by
    if j == 0:
        jn[JUNCTION.stretched] = 1.0
        jn[JUNCTION.held] = 1.0
        frac = 1.0
        c_prev = jn[JUNCTION.c_prev]
        if c > c_prev and c_prev < c_hold:
            frac = (c_hold - c_prev) / (c - c_prev)
        t_stretch = t - dt + frac * dt
        dxl = W[WN.x, 0] - W[WN.x, n - 1]
        dyl = W[WN.y, 0] - W[WN.y, n - 1]
        dl = math.sqrt(dxl * dxl + dyl * dyl)
        res.t_stretch_s = t_stretch
        res.dv_stretch_m_s = ((W[WN.vx, 0] - W[WN.vx, n - 1]) * dxl + (W[WN.vy, 0] - W[WN.vy, n - 1]) * dyl) / dl
        t_release[0] = t_stretch
    elif tp >= 0:
        jn[JUNCTION.held] = 1.0
        jn[JUNCTION.reached_any] = 1.0
        tape_rec[tp].reach_s = t
        cn = math.sqrt(dxj * dxj + dyj * dyj)
        tape_rec[tp].reach_v_m_s = ((W[WN.vx, mi] - bvx) * dxj + (W[WN.vy, mi] - bvy) * dyj) / cn
        jn[JUNCTION.k_tape] = C[NC.hold_k, j]
        jn[JUNCTION.d_tape] = 0.0
        jn[JUNCTION.d_rate] = 0.0
    return mi, c, dxj, dyj


@njit(cache=True, inline="always", error_model="numpy", fastmath=_FM)
def _held_tension(dt, mi, dxj, dyj, bvx, bvy, W, S, C, p, jn):
    """Tension of the junction held by a tape, N (elastic tape: the series spring's, stepped)."""
    j = mi - 1
    k_tape = jn[JUNCTION.k_tape]
    if k_tape > 0.0:
        # the line segment (Kelvin-Voigt) in series with the massless tape spring:
        # k_t d = k_j (c - l0 - d) + c_j (dc/dt - dd/dt), d stepped backward Euler
        # (tension-only: d >= 0; the chord is taken after a set-back onto c_hold)
        d_tape = jn[JUNCTION.d_tape]
        cj = p.BA_Ns * S[SG.inv_l0, j]
        cn = math.sqrt(dxj * dxj + dyj * dyj)
        e_j = cn - S[SG.l0, j]
        d_new = 0.0
        if e_j > 0.0:
            cdot = ((W[WN.vx, mi] - bvx) * dxj + (W[WN.vy, mi] - bvy) * dyj) / cn
            d_new = (S[SG.k, j] * e_j + cj * cdot + cj * d_tape / dt) / (k_tape + S[SG.k, j] + cj / dt)
            if d_new < 0.0:
                d_new = 0.0
        jn[JUNCTION.d_rate] = (d_new - d_tape) / dt
        jn[JUNCTION.d_tape] = d_new
        tj = k_tape * d_new
        jn[JUNCTION.t_junc] = tj
        return tj
    tj, _, _, _, _ = _tension(
        dxj, dyj, W[WN.vx, mi] - bvx, W[WN.vy, mi] - bvy, S[SG.l0, j], p.EA_N, p.BA_Ns, S[SG.inv_l0, j]
    )
    return tj


@njit(cache=True, inline="always", error_model="numpy", fastmath=_FM)
def _held(t, dt, mi, c, dxj, dyj, body, W, S, C, tape_of_node, p, t_release, tape_rec, jn, bud):
    """The junction held by a tape: its load, the break at F_break, the stop record.

    From the step of contact on (a tape weaker than the contact load breaks on contact).
    Returns (mi, c) after a break.
    """
    bx, by, bvx, bvy = body
    j = mi - 1
    tp = tape_of_node[j]
    n = W.shape[1]
    tj = _held_tension(dt, mi, dxj, dyj, bvx, bvy, W, S, C, p, jn)
    # the tape's load: the junction's tension, up to F_break (there it breaks; the step-level
    # excess belongs to the line, which the tape no longer holds)
    rec = tape_rec[tp]
    tl = tj if tj < C[NC.hold, j] else C[NC.hold, j]
    if tl > rec.peak_N:
        rec.peak_N = tl
    if tj >= C[NC.hold, j]:
        rec.break_s = t
        if C[NC.slip, j] > 0.0:
            # a slip tie: the line slides through it, resisted by its strength, up to its release
            jn[JUNCTION.slip_N] = C[NC.hold, j]
            jn[JUNCTION.slip_end_m] = C[NC.arc_above, j] + C[NC.slip, j]
            jn[JUNCTION.slip_tape] = tp
        else:
            rec.release_s = t  # a tape (or a slip tie of no slip length) frees the line at once
        k_tape = jn[JUNCTION.k_tape]
        if k_tape > 0.0:
            # the line's point where the tape held it is d from the mouth: node j is released
            # there (the line segment keeps its stretch and tension); the tape's stored energy
            # is lost with it
            d_tape = jn[JUNCTION.d_tape]
            bud[BUDGET.dtape] += 0.5 * k_tape * d_tape * d_tape
            q = d_tape / math.sqrt(dxj * dxj + dyj * dyj)
            mi = _spawn(j, bx + q * dxj, by + q * dyj, t, bx, by, bvx, bvy, W, C, p, t_release)
            jn[JUNCTION.k_tape] = 0.0
            jn[JUNCTION.d_tape] = 0.0
            jn[JUNCTION.d_rate] = 0.0
        else:
            mi = _spawn(j, bx, by, t, bx, by, bvx, bvy, W, C, p, t_release)
        jn[JUNCTION.cmax] = 0.0
        jn[JUNCTION.held] = 0.0
        c = 0.0
    elif math.isnan(rec.stop_s):
        if (bvx - W[WN.vx, n - 1]) * p.e_x + (bvy - W[WN.vy, n - 1]) * p.e_y <= 0.0:
            rec.stop_s = t
    return mi, c


@njit(cache=True, inline="always", error_model="numpy", fastmath=_FM)
def _junction(t, dt, mi, body, W, S, C, tape_of_node, p, common, t_release, tape_rec, jn, bud, res):
    """Step 1: the junction's spawn / tape / stretch decision (at most one event per step).

    Returns (mi, c, dxj, dyj): the node in the mouth and the junction's chord, m.
    """
    bx, by, bvx, bvy = body
    j = mi - 1
    W[WN.x, j] = bx
    W[WN.y, j] = by
    W[WN.vx, j] = bvx
    W[WN.vy, j] = bvy
    dxj = W[WN.x, mi] - bx
    dyj = W[WN.y, mi] - by
    c = math.sqrt(dxj * dxj + dyj * dyj)
    if jn[JUNCTION.stretched] == 0.0:
        fr = pack_friction_N(C[NC.arc_above, mi] + (c if c < S[SG.l0, j] else S[SG.l0, j]), common, 0)
        tp = tape_of_node[j]
        if jn[JUNCTION.held] == 0.0:
            c_hold = S[SG.l0, j] + fr / S[SG.k, j]
            if c >= c_hold:
                # the drawn segment turns elastic at tension F: half the friction work over
                # its last F / k was elastic storage, not dissipation
                bud[BUDGET.dfric] -= 0.5 * fr * fr / S[SG.k, j]
                mi, c, dxj, dyj = _arrive(
                    t, dt, mi, c, dxj, dyj, c_hold, body, W, S, C, tape_of_node, p, t_release, tape_rec, jn, res
                )
        if jn[JUNCTION.held] != 0.0 and tp >= 0:
            mi, c = _held(t, dt, mi, c, dxj, dyj, body, W, S, C, tape_of_node, p, t_release, tape_rec, jn, bud)
    jn[JUNCTION.c_prev] = c
    return mi, c, dxj, dyj


# ---------------------------------------------------------------- forces


@njit(cache=True, inline="always", error_model="numpy", fastmath=_FM)
def _segment_drag(j, ln, ux, uy, W, ft, fn):
    """Drag of deployed segment j, half to each end node: (hx, hy), N."""
    vx = 0.5 * (W[WN.vx, j] + W[WN.vx, j + 1])
    vy = 0.5 * (W[WN.vy, j] + W[WN.vy, j + 1])
    vt = vx * ux + vy * uy
    vnx = vx - vt * ux
    vny = vy - vt * uy
    vn = math.sqrt(vnx * vnx + vny * vny)
    at = 0.5 * ln * ft * abs(vt) * vt
    an = 0.5 * ln * fn * vn
    return -(at * ux + an * vnx), -(at * uy + an * vny)


@njit(cache=True, inline="always", error_model="numpy", fastmath=_FM)
def _junction_segment(mi, W, S, C, p, jn):
    """Segment mi - 1 (from the mouth): friction only while drawn, else elastic on node mi.

    Returns (tension, elastic energy, force on the body x, y, drag on the body x, y, node mi's
    force x, y and drag x, y so far); node mi's start from its gravity.
    """
    j = mi - 1
    tj, ux, uy, ln, sj = _tension(
        W[WN.x, mi] - W[WN.x, j],
        W[WN.y, mi] - W[WN.y, j],
        W[WN.vx, mi] - W[WN.vx, j],
        W[WN.vy, mi] - W[WN.vy, j],
        S[SG.l0, j],
        p.EA_N,
        p.BA_Ns,
        S[SG.inv_l0, j],
    )
    S[SG.ux, j] = ux
    S[SG.uy, j] = uy
    if jn[JUNCTION.held] == 0.0:
        # the junction being drawn out: only the friction acts (applied after the kick)
        f_applied = jn[JUNCTION.f_applied]
        S[SG.tension, j] = f_applied
        S[SG.stretch, j] = 0.0
        S[SG.tension_sum, j] += f_applied
        return f_applied, 0.0, 0.0, 0.0, 0.0, 0.0, W[WN.mgx, mi], W[WN.mgy, mi], 0.0, 0.0
    e_el = 0.0
    k_tape = jn[JUNCTION.k_tape]
    if k_tape > 0.0:
        # the junction held by an elastic tape: the series tension; the line segment's own
        # stretch is the chord less the tape's stretch
        d_tape = jn[JUNCTION.d_tape]
        tj = jn[JUNCTION.t_junc]
        sj = ln - S[SG.l0, j] - d_tape
        e_el += 0.5 * k_tape * d_tape * d_tape
    S[SG.tension, j] = tj
    S[SG.stretch, j] = sj
    S[SG.tension_sum, j] += tj
    if sj > 0.0:
        e_el += 0.5 * S[SG.k, j] * sj * sj
    fx = tj * ux
    fy = tj * uy
    ax = W[WN.mgx, mi] - fx
    ay = W[WN.mgy, mi] - fy
    hx = 0.0
    hy = 0.0
    if jn[JUNCTION.stretched] != 0.0:
        hx, hy = _segment_drag(j, ln, ux, uy, W, p.ft_kg_m2, p.fn_kg_m2)
    return tj, e_el, fx, fy, hx, hy, ax, ay, hx, hy


@njit(cache=True, inline="always", error_model="numpy", fastmath=_FM)
def _free_segments(mi, W, S, p, e_el, tstep, jstep, acc):
    """Step 2 on the deployed segments mi..n-2: tension, forces on both ends, drag, energy.

    Each node's force and drag is written once: ``acc`` carries node j's sums from segment
    j - 1 (gravity less its tension; its drag) to segment j. Returns the elastic energy and the
    step's largest tension and its segment, carried on from the junction's.
    """
    ax, ay, adx, ady = acc
    ea = p.EA_N
    ba = p.BA_Ns
    ft = p.ft_kg_m2
    fn = p.fn_kg_m2
    for j in range(mi, W.shape[1] - 1):
        tj, ux, uy, ln, sj = _tension(
            W[WN.x, j + 1] - W[WN.x, j],
            W[WN.y, j + 1] - W[WN.y, j],
            W[WN.vx, j + 1] - W[WN.vx, j],
            W[WN.vy, j + 1] - W[WN.vy, j],
            S[SG.l0, j],
            ea,
            ba,
            S[SG.inv_l0, j],
        )
        S[SG.ux, j] = ux
        S[SG.uy, j] = uy
        S[SG.tension, j] = tj
        S[SG.stretch, j] = sj
        S[SG.tension_sum, j] += tj
        if sj > 0.0:
            e_el += 0.5 * S[SG.k, j] * sj * sj
        if tj > tstep:
            tstep = tj
            jstep = j
        fx = tj * ux
        fy = tj * uy
        hx, hy = _segment_drag(j, ln, ux, uy, W, ft, fn)
        W[WN.fx, j] = ax + fx
        W[WN.fy, j] = ay + fy
        W[WN.dx, j] = adx + hx
        W[WN.dy, j] = ady + hy
        ax = W[WN.mgx, j + 1] - fx
        ay = W[WN.mgy, j + 1] - fy
        adx = hx
        ady = hy
    ip = W.shape[1] - 1
    W[WN.fx, ip] = ax
    W[WN.fy, ip] = ay
    W[WN.dx, ip] = adx
    W[WN.dy, ip] = ady
    return e_el, tstep, jstep


@njit(cache=True, inline="always", error_model="numpy", fastmath=_FM)
def _forces(mi, W, S, C, p, jn):
    """Step 2: gravity, every segment's tension and drag. Returns the body's share and peaks.

    (e_el, tension on the body x, y, drag on the body x, y, largest tension, its segment).
    """
    tj, e_el, fbx, fby, dbx, dby, ax, ay, adx, ady = _junction_segment(mi, W, S, C, p, jn)
    tstep = tj if tj > 0.0 else 0.0
    e_el, tstep, jstep = _free_segments(mi, W, S, p, e_el, tstep, mi - 1, (ax, ay, adx, ady))
    return e_el, fbx, fby, dbx, dby, tstep, jstep


# ---------------------------------------------------------------- kick, drift, accretion


@njit(cache=True, inline="always", error_model="numpy", fastmath=_FM)
def _slip_release(t, extr, jn, tape_rec):
    """The slip tie the line slides through lets go once its slip length is out (at t, s)."""
    if jn[JUNCTION.slip_N] > 0.0 and extr >= jn[JUNCTION.slip_end_m]:
        tape_rec[int(jn[JUNCTION.slip_tape])].release_s = t
        jn[JUNCTION.slip_N] = 0.0


@njit(cache=True, inline="always", error_model="numpy", fastmath=_FM)
def _kick_body(t, dt, body, m_body, fbx, fby, dbx, dby, p):
    """Kick the body with its forces (or prescribe its velocity). Returns (bvx, bvy, jx, jy).

    (jx, jy): the impulse the prescribed motion added, N s.
    """
    bx, by, bvx, bvy = body
    fbex = m_body * p.g_x_m_s2 + dbx  # external force on the body
    fbey = m_body * p.g_y_m_s2 + dby
    if p.drive != 0.0:
        nvx, nvy = drive_velocity(t + 0.5 * dt, p)
        return nvx, nvy, m_body * (nvx - bvx) - dt * (fbex + fbx), m_body * (nvy - bvy) - dt * (fbey + fby)
    return bvx + dt * (fbex + fbx) / m_body, bvy + dt * (fbey + fby) / m_body, 0.0, 0.0


@njit(cache=True, inline="always", error_model="numpy", fastmath=_FM)
def _kick_mouth(dt, mi, c, dxj, dyj, kicked, m_body, extr, W, p, common, jn):
    """Kick node mi, then the pack friction's implicit impulse on it (Coulomb, at most F dt)
    with its reaction on the body (or on the prescribed motion's impulse).

    ``kicked``: the body's velocity after its kick and the drive's impulse (bvx, bvy, jx, jy).
    Returns node mi's old velocity, the friction impulse, the slip tie's share of it and
    ``kicked`` after the reaction.
    """
    bvx, bvy, jx, jy = kicked
    drive = p.drive != 0.0
    i = mi
    vmo_x = W[WN.vx, i]
    vmo_y = W[WN.vy, i]
    W[WN.vx, i] += dt * (W[WN.fx, i] + W[WN.dx, i]) * W[WN.inv_m, i]
    W[WN.vy, i] += dt * (W[WN.fy, i] + W[WN.dy, i]) * W[WN.inv_m, i]
    jfx = 0.0
    jfy = 0.0
    f_applied = 0.0
    slip_N = jn[JUNCTION.slip_N]
    tie_share = 0.0
    if jn[JUNCTION.held] == 0.0 and (common[B_FRIC] > 0.0 or slip_N > 0.0):
        if c > 1e-9:
            ux = dxj / c
            uy = dyj / c
        else:
            ux = -p.e_x
            uy = -p.e_y
        crate = (W[WN.vx, i] - bvx) * ux + (W[WN.vy, i] - bvy) * uy
        if crate > 0.0:
            fr = pack_friction_N(extr, common, 0)
            if slip_N > 0.0:
                # the slip tie: gripping the stopped line up to its strength, or resisting the
                # sliding line with it on top of the pack's friction
                fr = slip_N if jn[JUNCTION.gripped] != 0.0 else fr + slip_N
                tie_share = slip_N / fr
            jmax = fr * dt
            mr = W[WN.m, i] if drive else W[WN.m, i] * m_body / (W[WN.m, i] + m_body)
            jm = mr * crate
            if slip_N > 0.0:
                jn[JUNCTION.gripped] = 1.0 if jm < jmax else 0.0
            if jm > jmax:
                jm = jmax
            f_applied = jm / dt
            jfx = -jm * ux
            jfy = -jm * uy
            W[WN.vx, i] += jfx * W[WN.inv_m, i]
            W[WN.vy, i] += jfy * W[WN.inv_m, i]
            if drive:
                jx += jfx
                jy += jfy
            else:
                bvx -= jfx / m_body
                bvy -= jfy / m_body
    jn[JUNCTION.f_applied] = f_applied
    return vmo_x, vmo_y, jfx, jfy, tie_share, (bvx, bvy, jx, jy)


@njit(cache=True, inline="always", error_model="numpy", fastmath=_FM)
def _damper(dt, tj, j, vax, vay, vbx, vby, S, d_rate, series_tape, ddamp, wspr):
    """One segment's damper dissipation and spring work over the step, with the step-mean
    stretch rate from its ends' step-mean velocities (a at node j, b at node j + 1), J."""
    rate_m = (vbx - vax) * S[SG.ux, j] + (vby - vay) * S[SG.uy, j]
    tel = S[SG.k, j] * S[SG.stretch, j]
    if series_tape:
        # elastic tape: the line segment's stretch rate is the chord's less the tape's
        ddamp += dt * (tj - tel) * (rate_m - d_rate)
        wspr -= dt * (tel * (rate_m - d_rate) + tj * d_rate)
    else:
        ddamp += dt * (tj - tel) * rate_m
        wspr -= dt * tel * rate_m
    return ddamp, wspr


@njit(cache=True, inline="always", error_model="numpy", fastmath=_FM)
def _drift_node(dt, i, vmx, vmy, gx, gy, W, wg, ddrag, sdx, sdy):
    """Free node i over the step, its velocity kicked already: gravity's work and the drag's
    dissipation at its step-mean velocity (vmx, vmy), its external force (drag and gravity)
    added to the sums, then the drift. Returns the updated (wg, ddrag, sdx, sdy)."""
    wg += dt * W[WN.m, i] * (gx * vmx + gy * vmy)
    ddrag -= dt * (W[WN.dx, i] * vmx + W[WN.dy, i] * vmy)
    sdx += W[WN.dx, i] + W[WN.m, i] * gx
    sdy += W[WN.dy, i] + W[WN.m, i] * gy
    W[WN.x, i] += dt * W[WN.vx, i]
    W[WN.y, i] += dt * W[WN.vy, i]
    return wg, ddrag, sdx, sdy


@njit(cache=True, inline="always", error_model="numpy", fastmath=_FM)
def _drift(dt, mi, vmo_x, vmo_y, bmx, bmy, sdx, sdy, W, S, p, jn, bud):
    """Steps 3-4 on the free nodes: kick (node mi is kicked already), drift, and the budgets
    with the step-mean velocity: gravity's work, drag, the dampers, the springs' work.

    Returns node mi's step-mean velocity and the external force summed over the nodes, N.
    """
    gx = p.g_x_m_s2
    gy = p.g_y_m_s2
    wg = bud[BUDGET.wg]
    ddrag = bud[BUDGET.ddrag]
    ddamp = bud[BUDGET.ddamp]
    wspr = bud[BUDGET.wspr]
    series_tape = jn[JUNCTION.k_tape] > 0.0 and jn[JUNCTION.stretched] == 0.0
    d_rate = jn[JUNCTION.d_rate]
    # node mi (kicked with the friction) and the junction behind it, from the body's velocity
    i = mi
    vmx = 0.5 * (vmo_x + W[WN.vx, i])
    vmy = 0.5 * (vmo_y + W[WN.vy, i])
    vm_mouth_x = vmx
    vm_mouth_y = vmy
    wg, ddrag, sdx, sdy = _drift_node(dt, i, vmx, vmy, gx, gy, W, wg, ddrag, sdx, sdy)
    tj = S[SG.tension, i - 1]
    if jn[JUNCTION.held] != 0.0 and tj > 0.0:
        ddamp, wspr = _damper(dt, tj, i - 1, bmx, bmy, vmx, vmy, S, d_rate, series_tape, ddamp, wspr)
    for i in range(mi + 1, W.shape[1]):
        pvx = vmx
        pvy = vmy
        vox = W[WN.vx, i]
        voy = W[WN.vy, i]
        W[WN.vx, i] = vox + dt * (W[WN.fx, i] + W[WN.dx, i]) * W[WN.inv_m, i]
        W[WN.vy, i] = voy + dt * (W[WN.fy, i] + W[WN.dy, i]) * W[WN.inv_m, i]
        vmx = 0.5 * (vox + W[WN.vx, i])
        vmy = 0.5 * (voy + W[WN.vy, i])
        wg, ddrag, sdx, sdy = _drift_node(dt, i, vmx, vmy, gx, gy, W, wg, ddrag, sdx, sdy)
        tj = S[SG.tension, i - 1]
        if tj > 0.0:
            ddamp, wspr = _damper(dt, tj, i - 1, pvx, pvy, vmx, vmy, S, d_rate, False, ddamp, wspr)
    bud[BUDGET.wg] = wg
    bud[BUDGET.ddrag] = ddrag
    bud[BUDGET.ddamp] = ddamp
    bud[BUDGET.wspr] = wspr
    return vm_mouth_x, vm_mouth_y, sdx, sdy


@njit(cache=True, inline="always", error_model="numpy", fastmath=_FM)
def _accrete(mi, bx, by, bvx, bvy, m_body, W, S, C, p, jn, bud):
    """Node mi takes up the line it has drawn, at the body's velocity (momentum conserved).

    Returns the body's mass after it; the pickup loss goes to the budget.
    """
    if jn[JUNCTION.held] != 0.0 or mi < 2:
        return m_body
    dxa = W[WN.x, mi] - bx
    dya = W[WN.y, mi] - by
    ca = math.sqrt(dxa * dxa + dya * dya)
    lj = S[SG.l0, mi - 1]
    if ca > lj:
        ca = lj
    cmax = jn[JUNCTION.cmax]
    if ca > cmax:
        dm = C[NC.m, mi - 1] * (ca - cmax) / lj
        jn[JUNCTION.cmax] = ca
        mo = W[WN.m, mi]
        wx = W[WN.vx, mi] - bvx
        wy = W[WN.vy, mi] - bvy
        bud[BUDGET.dpick] += 0.5 * mo * dm / (mo + dm) * (wx * wx + wy * wy)
        W[WN.vx, mi] = (mo * W[WN.vx, mi] + dm * bvx) / (mo + dm)
        W[WN.vy, mi] = (mo * W[WN.vy, mi] + dm * bvy) / (mo + dm)
        _set_mass(W, mi, mo + dm, p)
        m_body -= dm
    return m_body


# ---------------------------------------------------------------- monitors and output


@njit(cache=True, inline="always", error_model="numpy", fastmath=_FM)
def _watch_peaks(t, tstep, jstep, t_mouth_seg, t_top, p, jn, res):
    """The largest tensions: anywhere, at inflation (before a tape), after stretch (snatch)."""
    if tstep > res.max_tension_N:
        res.max_tension_N = tstep
        res.max_tension_time_s = t
        res.max_tension_segment = jstep
    if t <= p.inflation_window_s and jn[JUNCTION.reached_any] == 0.0 and t_top > res.inflation_peak_N:
        res.inflation_peak_N = t_top
        res.inflation_peak_time_s = t
    if jn[JUNCTION.stretched] != 0.0:
        if tstep > res.snatch_N:
            res.snatch_N = tstep
            res.snatch_time_s = t
            res.snatch_segment = jstep
        if t - res.t_stretch_s <= p.snatch_window_s and tstep > res.first_snatch_N:
            res.first_snatch_N = tstep
            res.first_snatch_time_s = t
        if t_mouth_seg > res.snatch_payload_end_N:
            res.snatch_payload_end_N = t_mouth_seg
        if t_top > res.snatch_pilot_end_N:
            res.snatch_pilot_end_N = t_top


@njit(cache=True, inline="always", error_model="numpy", fastmath=_FM)
def _watch_bands(t, S, band_first, band_last, p, tape_rec):
    """Each tape's band peak: the largest tension of the segments of its band (:func:`_tape_bands`)
    at every step from its reach to ``tape_band_after_s`` after its release, with its time."""
    after = p.tape_band_after_s
    for tp in range(tape_rec.shape[0]):
        rec = tape_rec[tp]
        if not t >= rec.reach_s or t > rec.release_s + after:  # not reached (nan), or the window is over
            continue
        peak = rec.band_peak_N
        for j in range(band_first[tp], band_last[tp] + 1):
            if S[SG.tension, j] > peak:
                peak = S[SG.tension, j]
        if peak > rec.band_peak_N:
            rec.band_peak_N = peak
            rec.band_peak_time_s = t


@njit(cache=True, inline="always", error_model="numpy", fastmath=_FM)
def _record_ts(row, t, extr, e_el, mi, body, m_body, W, S, p, common, jn, bud):
    """Write one time-series sample; returns the kinetic energy, J."""
    bx, by, bvx, bvy = body
    n = W.shape[1]
    ke = 0.5 * m_body * (bvx * bvx + bvy * bvy)
    pmx = m_body * bvx
    pmy = m_body * bvy
    for i in range(mi, n):
        ke += 0.5 * W[WN.m, i] * (W[WN.vx, i] * W[WN.vx, i] + W[WN.vy, i] * W[WN.vy, i])
        pmx += W[WN.m, i] * W[WN.vx, i]
        pmy += W[WN.m, i] * W[WN.vy, i]
    row.time_s = t
    row.payload_x_m = bx
    row.payload_y_m = by
    row.payload_v_x_m_s = bvx
    row.payload_v_y_m_s = bvy
    row.pilot_chute_x_m = W[WN.x, n - 1]
    row.pilot_chute_y_m = W[WN.y, n - 1]
    row.pilot_chute_v_x_m_s = W[WN.vx, n - 1]
    row.pilot_chute_v_y_m_s = W[WN.vy, n - 1]
    row.extracted_length_m = extr
    row.tension_pilot_end_N = S[SG.tension, n - 2]
    row.tension_pack_mouth_N = S[SG.tension, 0] if jn[JUNCTION.stretched] != 0.0 else S[SG.tension, mi - 1]
    row.cds_m2 = pilot_cds_m2(t, common, 0)
    row.kinetic_J = ke
    row.elastic_J = e_el
    row.work_gravity_J = bud[BUDGET.wg]
    row.damping_J = bud[BUDGET.ddamp]
    row.drag_J = bud[BUDGET.ddrag]
    row.friction_J = bud[BUDGET.dfric]
    row.pickup_J = bud[BUDGET.dpick]
    row.tape_break_J = bud[BUDGET.dtape]
    row.tie_J = bud[BUDGET.dtie]
    row.work_drive_J = bud[BUDGET.wdrive]
    row.momentum_x_kg_m_s = pmx
    row.momentum_y_kg_m_s = pmy
    row.external_impulse_x_N_s = bud[BUDGET.impx]
    row.external_impulse_y_N_s = bud[BUDGET.impy]
    row.work_springs_J = bud[BUDGET.wspr]
    row.mouth_node = mi
    return ke


@njit(cache=True, inline="always", error_model="numpy", fastmath=_FM)
def _blown_up(ke, e_el, e0, p, bud):
    """Status of the run after a sample: 0 ok, 1 NaN, 2 kinetic + elastic above the supply."""
    if not (math.isfinite(ke) and math.isfinite(e_el)):
        return 1
    allowed = e0 + bud[BUDGET.wg] + bud[BUDGET.wdrive]
    if allowed < e0:
        allowed = e0
    if ke + e_el > p.blowup_factor * allowed + 1.0:
        return 2
    return 0


@njit(cache=True, inline="always", error_model="numpy", fastmath=_FM)
def _record_fields(f, ifd, t, n_acc, mi, body, W, S, t_release, p, jn):
    """Write one field sample (the node and segment planes of :data:`FIELD`)."""
    bx, by, bvx, bvy = body
    n = W.shape[1]
    nseg = n - 1
    ramp = p.alpha_ramp_s
    for i in range(n):
        stowed = i < mi - 1
        f[FIELD.x, ifd, i] = bx if stowed else W[WN.x, i]
        f[FIELD.y, ifd, i] = by if stowed else W[WN.y, i]
        f[FIELD.vx, ifd, i] = bvx if stowed else W[WN.vx, i]
        f[FIELD.vy, ifd, i] = bvy if stowed else W[WN.vy, i]
        if i == 0:
            f[FIELD.T, ifd, i] = S[SG.tension, 0]
            f[FIELD.Tmean, ifd, i] = S[SG.tension_sum, 0] / n_acc
        elif i == n - 1:
            f[FIELD.T, ifd, i] = S[SG.tension, nseg - 1]
            f[FIELD.Tmean, ifd, i] = S[SG.tension_sum, nseg - 1] / n_acc
        else:
            f[FIELD.T, ifd, i] = 0.5 * (S[SG.tension, i - 1] + S[SG.tension, i])
            f[FIELD.Tmean, ifd, i] = 0.5 * (S[SG.tension_sum, i - 1] + S[SG.tension_sum, i]) / n_acc
        tr = t_release[i]
        if math.isnan(tr):
            f[FIELD.alpha, ifd, i] = 0.0
        elif ramp <= 0.0:
            f[FIELD.alpha, ifd, i] = 1.0
        else:
            a = (t - tr) / ramp
            f[FIELD.alpha, ifd, i] = 1.0 if a > 1.0 else (0.0 if a < 0.0 else a)
    for j in range(nseg):
        f[FIELD.Tseg, ifd, j] = S[SG.tension, j]
        f[FIELD.elastic, ifd, j] = 1.0 if (j >= mi or (j == mi - 1 and jn[JUNCTION.held] != 0.0)) else 0.0
        S[SG.tension_sum, j] = 0.0


@njit(cache=True, inline="always", error_model="numpy", fastmath=_FM)
def _finish(k, mi, body, W, jn, res):
    """The scalar results at the end; the stowed nodes written at the mouth."""
    bx, by, bvx, bvy = body
    if jn[JUNCTION.stretched] == 0.0:
        res.snatch_N = math.nan
        res.snatch_payload_end_N = math.nan
        res.snatch_pilot_end_N = math.nan
        res.first_snatch_N = math.nan
    res.steps_done = k
    res.mouth_node_end = mi
    for i in range(mi):
        W[WN.x, i] = bx
        W[WN.y, i] = by
        W[WN.vx, i] = bvx
        W[WN.vy, i] = bvy


# ---------------------------------------------------------------- the time loop


@njit(cache=True, error_model="numpy", fastmath=_FM)
def integrate(par, common, nodes, state, ts_out, fields_out, t_release, tape_rec, result):
    """Run the lumped model for ``par.n_steps`` steps of ``par.dt_s``; write the outputs in place.

    ``par``: one :data:`PAR_DTYPE` record (an array of length 1); ``common``: the pilot-chute
    and pack block of :mod:`chuteline.models._common` (``BLOCK_FIELDS``); ``nodes``: a
    :data:`NODE_DTYPE` array (n); ``state``: (4, n) x, y, vx, vy of the free nodes at t = 0,
    overwritten with the final ones; ``ts_out``: :data:`TS_DTYPE` array; ``fields_out``: (planes
    of :data:`FIELD`, n_fd, n); ``t_release``: each node's spawn time (nan while stowed, -1 if
    free at t = 0; node 0: line stretch); ``tape_rec``: :data:`TAPE_DTYPE` array (nan, ``peak_N``
    and ``band_peak_N`` 0); ``result``:
    one :data:`RES_DTYPE` record, an array of length 1 (``status`` 0 on success, 1 on NaN, 2 on
    energy blow-up). With ``stop_after_s`` > 0 the run ends at the first time-series sample at
    or after both t_stretch + stop_after_s and the end of the inflation window (a line that
    does not stretch runs all ``n_steps``).
    """
    p = par[0]
    res = result[0]
    n = state.shape[1]
    nseg = n - 1
    S, C, tape_of_node = _line_constants(p, nodes)
    band_first, band_last = _tape_bands(p, nodes, C, tape_rec.shape[0])
    W = np.zeros((len(NODE_WORK), n))
    jn = np.zeros(len(JUNCTION))
    bud = np.zeros(len(BUDGET))
    mi, bx, by, bvx, bvy, m_body, ke0 = _initial_state(p, state, W, C, t_release, jn, res)
    dt = p.dt_s
    n_steps = p.n_steps
    stop_rule = p.stop_after_s > 0.0 and p.taut_at_start == 0.0
    e0 = ke0  # kinetic + elastic energy at t = 0 (the elastic part from the first sample)
    n_acc = 0
    its = 0
    ifd = 0
    k = 0
    for k in range(n_steps + 1):
        t = k * dt
        body = (bx, by, bvx, bvy)
        mi, c, dxj, dyj = _junction(
            t, dt, mi, body, W, S, C, tape_of_node, p, common, t_release, tape_rec, jn, bud, res
        )
        e_el, fbx, fby, dbx, dby, tstep, jstep = _forces(mi, W, S, C, p, jn)
        n_acc += 1
        _watch_peaks(t, tstep, jstep, S[SG.tension, 0], S[SG.tension, nseg - 1], p, jn, res)
        if jn[JUNCTION.reached_any] != 0.0:
            _watch_bands(t, S, band_first, band_last, p, tape_rec)
        stretched = jn[JUNCTION.stretched] != 0.0
        extr = (
            C[NC.arc_above, 0] if stretched else C[NC.arc_above, mi] + (c if c < S[SG.l0, mi - 1] else S[SG.l0, mi - 1])
        )
        sample = k % p.ts_every == 0
        if sample and its < ts_out.shape[0]:
            ke = _record_ts(ts_out[its], t, extr, e_el, mi, body, m_body, W, S, p, common, jn, bud)
            its += 1
            if its == 1:
                e0 = ke0 + e_el  # a pre-stretched verification line stores energy at t = 0
            status = _blown_up(ke, e_el, e0, p, bud)
            if status != 0:
                res.status = status
                res.t_fail_s = t
                break
        if k % p.fd_every == 0 and ifd < fields_out.shape[1]:
            _record_fields(fields_out, ifd, t, n_acc, mi, body, W, S, t_release, p, jn)
            n_acc = 0
            ifd += 1
        if k == n_steps:
            break
        # the stop rule: the snatch's ring-down window is over (and the inflation window);
        # only at a time-series sample, so the last sample is the window's end
        if stop_rule and stretched and sample and t >= res.t_stretch_s + p.stop_after_s and t >= p.inflation_window_s:
            break
        bx, by, bvx, bvy, m_body = _step(
            t, dt, mi, c, dxj, dyj, body, m_body, extr, fbx, fby, dbx, dby, W, S, C, p, common, tape_rec, jn, bud
        )
    _finish(k, mi, (bx, by, bvx, bvy), W, jn, res)
    for q in range(4):
        for i in range(n):
            state[q, i] = W[q, i]


@njit(cache=True, inline="always", error_model="numpy", fastmath=_FM)
def _step(t, dt, mi, c, dxj, dyj, body, m_body, extr, fbx, fby, dbx, dby, W, S, C, p, common, tape_rec, jn, bud):
    """Steps 3-4: end drags, kick, friction, budgets, drift, accretion. Returns the body."""
    bx, by, bvxo, bvyo = body
    rho = p.rho_kg_m3
    gx = p.g_x_m_s2
    gy = p.g_y_m_s2
    # pilot-chute drag on node n-1, payload drag on the body
    ip = W.shape[1] - 1
    sp = math.sqrt(W[WN.vx, ip] * W[WN.vx, ip] + W[WN.vy, ip] * W[WN.vy, ip])
    qd = 0.5 * rho * sp * pilot_cds_m2(t, common, 0)
    W[WN.dx, ip] -= qd * W[WN.vx, ip]
    W[WN.dy, ip] -= qd * W[WN.vy, ip]
    sb = math.sqrt(bvxo * bvxo + bvyo * bvyo)
    qb = 0.5 * rho * sb * p.cds_payload_m2
    dbx -= qb * bvxo
    dby -= qb * bvyo
    _slip_release(t, extr, jn, tape_rec)
    kicked = _kick_body(t, dt, body, m_body, fbx, fby, dbx, dby, p)
    vmo_x, vmo_y, jfx, jfy, tie_share, kicked = _kick_mouth(dt, mi, c, dxj, dyj, kicked, m_body, extr, W, p, common, jn)
    bvx, bvy, jx, jy = kicked
    bmx = 0.5 * (bvx + bvxo)
    bmy = 0.5 * (bvy + bvyo)
    bud[BUDGET.wg] += dt * m_body * (gx * bmx + gy * bmy)
    bud[BUDGET.ddrag] -= dt * (dbx * bmx + dby * bmy)
    bud[BUDGET.wdrive] += jx * bmx + jy * bmy
    vmx, vmy, sdx, sdy = _drift(dt, mi, vmo_x, vmo_y, bmx, bmy, dbx, dby, W, S, p, jn, bud)
    if jfx != 0.0 or jfy != 0.0:
        work = jfx * (vmx - bmx) + jfy * (vmy - bmy)
        if tie_share > 0.0:  # the slip tie's share of the friction's dissipation
            bud[BUDGET.dtie] -= tie_share * work
            work -= tie_share * work
        bud[BUDGET.dfric] -= work
    bud[BUDGET.impx] += dt * (sdx + m_body * gx) + jx
    bud[BUDGET.impy] += dt * (sdy + m_body * gy) + jy
    bx += dt * bvx
    by += dt * bvy
    m_body = _accrete(mi, bx, by, bvx, bvy, m_body, W, S, C, p, jn, bud)
    return bx, by, bvx, bvy, m_body
