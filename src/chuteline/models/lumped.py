"""Lumped-mass line model: problem (nodes, masses, tapes, step), kernel call, outputs, summary (MODEL.md section 5).

The bundle (bundle totals, :mod:`chuteline.line_bundle`) is n nodes at normalised arc lengths
s_i joined by n - 1 tension-only spring-dampers, in 2-D (x along the ground track, y up). A
node lies exactly at every tape; between tapes the segments are uniform, of rest length
l0_j close to L / (n - 1) (:func:`node_grid`). Equations, SI units:

Masses
    m_i = mu (l0_{i-1} + l0_i) / 2 (one half-segment at the ends); node n-1 carries the
    pilot chute M_pc; node 0 is the payload attachment and belongs to the *body*: payload +
    pack + every node still stowed, one rigid translating body.
Segment j (nodes j, j+1), length l, unit vector u from j to j+1 (MODEL.md section 2)
    T_j = max(0, (EA / l0_j) (l - l0_j) + (BA / l0_j) dl/dt) for l > l0_j, else 0     [N]
    with BA the line's own damping (plus ``lumped.numerical_damping_ratio`` if set, default 0)
    and l0_j fixed for the whole run (no rest length ever changes)
    node j gets +T_j u, node j+1 gets -T_j u (Newton's third law, the paper's eq. 1-2
    corrected: both terms carry k and c, and a line never pushes).
Drag of a deployed segment (both ends out of the pack; MODEL.md section 2, erratum on eq. 4)
    D = -f_t l |v_t| v_t - f_n l |v_n| v_n,  f_t = 0.5 rho Cd_t pi N d,  f_n = 0.5 rho Cd_n N d
    with v the mean of its end velocities (still air), v_t = (v.u) u, v_n = v - v_t; half
    of D to each end node.
Pilot chute (MODEL.md section 3, paper eq. 5-6)
    D_pc = -0.5 rho CdS(t) |v| v on node n-1; payload drag -0.5 rho CdS_pay |v| v on the body.
Gravity
    m g on every node and on the body (g along -y).
Pack: the line still stowed, and the mouth (MODEL.md section 5; docs/LUMPED_MODEL.md)
    Stowed nodes ride with the body and sit at the mouth M (node 0's point), as the reduced
    model's pack does; no stowage geometry acts (docs/LUMPED_MODEL.md section 2). The lowest
    free node mi is *in the mouth*; the segment from M to it, the *junction*, is the line being drawn out:
    while its chord c is shorter than l0 + F / k it is not elastic, and
    - the pack friction F (``pack.friction_N``, ``pack.friction_law``) acts on node mi along
      the junction, against the pay-out, reaction on the body: Coulomb, so it holds the line
      still up to F (the reduced model's ``stick`` stage) and resists with F while the line
      slides (substage A); its work is F per metre paid out at any node count;
    - node mi takes up (accretes) the drawn line, mass m_{mi-1} dc / l0, which arrives at
      the body's velocity: the momentum flux mu v_rel^2 of the reduced model, with its energy
      loss (``pickup_J``).
Release (the node at the mouth against its holding force)
    At c = l0 + F / k the drawn segment carries exactly F elastically, the holding force of
    plain line: node mi-1 is spawned on the junction with the accreted mass and node mi's
    velocity (momentum, position and tension continuous, no impact), and the next segment is
    drawn. Where a tape holds node mi-1 the junction stays elastic instead, and the tape
    breaks when its tension reaches F_break (then the node is spawned at M). Node 0 never
    leaves: its junction turning elastic is line stretch. When the junction turns elastic
    (at a tape or at stretch) node mi has passed c_hold by at most v_rel dt within the step;
    it is set back onto the junction at c_hold (its velocity kept: an arrival delayed by less
    than one step), so the segment starts at exactly F with its rest length l0. No force is ever scaled without
    its reaction, so momentum is conserved to round-off.
Elastic tapes (``tapes.stretch_at_break_m`` = delta_break > 0; docs/LUMPED_MODEL.md section 2)
    The tape is a massless, tension-only spring k_t = F_break / delta_break [N/m] in series
    with the held junction (k_j = EA / l0, c_j = BA / l0); its stretch d [m] satisfies
    T = k_t d = k_j (c - l0 - d) + c_j (dc/dt - dd/dt), stepped by backward Euler
    (unconditionally stable; the series spring exactly when BA = 0), and T acts on node mi
    and the body. At T >= F_break node mi-1 is spawned d from M along the junction (the line
    keeps its stretch and tension) and the tape's energy 0.5 k_t d^2 is lost (``tape_break_J``).
    A series spring is softer than the segment alone, so the stability limit is unchanged.
Slip ties (``tapes.law = slip``; docs/LUMPED_MODEL.md section 2)
    A slip tie holds its node as a rigid tape until the tension reaches F_k; then the node is
    released at the mouth and the line pays out against a Coulomb element of F + F_k (gripping
    the stopped line up to F_k alone) until the extracted length reaches the tie's position plus
    its slip length. The tie's share of the friction's dissipation is ``tie_J``.

Integrator (:mod:`chuteline.models._lumped_kernel`): symplectic Euler (kick-drift, the
velocity-dependent forces from the previous half step, the friction implicit), fixed step.
The highest mode of the chain has omega_max = 2 sqrt(EA / mu) / l0 (segment period
P = pi l0 / sqrt(EA / mu)); the scheme is stable for dt < (2 / omega)(sqrt(1 + zeta^2) - zeta)
with zeta = BA / (l0 sqrt(EA mu)) that mode's damping ratio (von Neumann analysis of
x'' + 2 zeta omega x' + omega^2 x = 0 under kick-drift). :func:`stability_limit_s` evaluates
it node by node (Gershgorin bound omega_i^2 <= 2 (k_{i-1} + k_i) / m_i); the default step is
``lumped.dt_safety`` times the limit, and a ``lumped.dt_s`` above it is refused.
"""

from __future__ import annotations

import dataclasses
import math
import time as _time
from dataclasses import dataclass

import numpy as np
import xarray as xr

from chuteline.config import Config
from chuteline.errors import ConfigError, SimulationError
from chuteline.line_bundle import BundleProperties
from chuteline.models import _common
from chuteline.models import _lumped_kernel as K
from chuteline.models._registry import Capabilities
from chuteline.naming import ARC_LONG_NAME
from chuteline.pilot_chute import inflation_time_s, inflation_window_s
from chuteline.results import RunRecord, SimulationResult, SnatchLoads, Summary, TapeEvent, summarize
from chuteline.snatch import reduced_mass_kg
from chuteline.tapes import (
    LAW_SLIP,
    LOAD_BAND_S_NORM,
    LOAD_WINDOW_AFTER_S,
    tape_law_arrays,
    tape_s_norm,
    tape_stiffness_N_m,
)

#: Ramp of the deployment factor alpha after a node's release, s (output only; no force
#: depends on alpha).
ALPHA_RAMP_S = 0.002
#: A run whose kinetic + elastic energy exceeds this factor times (initial kinetic energy +
#: work of gravity + work of a prescribed motion) has blown up: every other force dissipates.
BLOWUP_FACTOR = 1.05
#: Node counts used when ``lumped.n_nodes`` is not set (paper Table 2 / Sect. 2.1).
DEFAULT_NODES_TAPES = 122
DEFAULT_NODES_NO_TAPES = 100


@dataclass(frozen=True)
class LumpedProblem:
    """Plain-data description of one lumped run (SI). Built by :func:`build_problem`.

    Tests may alter it with :func:`dataclasses.replace` (e.g. switch drag off); the config it
    came from is kept for the summary.
    """

    config: Config
    p: np.ndarray  # kernel parameters: one record of _lumped_kernel.PAR_DTYPE (0-d), by name
    common: np.ndarray  # the pilot-chute and pack block of models._common (BLOCK_FIELDS)
    s: np.ndarray  # normalised arc length of the nodes
    m_node: np.ndarray  # node masses, kg (node 0's is part of the body)
    l0: np.ndarray  # segment rest lengths, m
    hold: np.ndarray  # F_break of a tape at the node, N (0: plain line, held by the friction)
    hold_k: np.ndarray  # stiffness k_t = F_break / stretch of that tape, N/m (0: rigid tape)
    tape_of_node: np.ndarray  # tape index at each node, -1 if none
    x0: np.ndarray  # initial node states, m and m/s
    y0: np.ndarray
    vx0: np.ndarray
    vy0: np.ndarray
    body_v0: tuple[float, float]
    mi0: int  # lowest free node at t = 0
    dt_s: float
    dt_limit_s: float
    t_end_s: float
    ts_dt_s: float
    field_dt_s: float
    ringdown_s: float = math.inf  # the snatch's ring-down window after stretch, s
    alpha_ramp_s: float = ALPHA_RAMP_S
    tape_band_s_norm: float = LOAD_BAND_S_NORM  # each tape's recorded band above it (normalised arc length)
    tape_band_after_s: float = LOAD_WINDOW_AFTER_S  # ... from its reach to this after its release, s

    @property
    def n(self) -> int:
        return len(self.s)

    @property
    def n_steps(self) -> int:
        return int(round(self.t_end_s / self.dt_s))


def default_n_nodes(config: Config) -> int:
    """``lumped.n_nodes``, or 122 with tapes and 100 without (paper Table 2)."""
    if config.lumped.n_nodes is not None:
        return config.lumped.n_nodes
    return DEFAULT_NODES_TAPES if config.tapes.count else DEFAULT_NODES_NO_TAPES


def ringdown_window_s(config: Config) -> float:
    """The snatch's ring-down window after line stretch, s: ``lumped.ringdown_periods`` x T_bulk.

    T_bulk = 2 pi sqrt(m_red / (EA / L)) is the period of the bulk mode, the payload body
    (payload + pack) against the pilot chute plus the line, m_red = M_p (M_pc + mu L) /
    (M_p + M_pc + mu L), joined by the line's spring EA / L (MODEL.md section 2). The snatch of
    a line with mass is this mode driven by the straightening velocity difference: its first
    peak comes within half a period (the wave transits L / c ~ 10 ms add ripples on it), and
    by two periods the rebound and its re-tensioning are over while drag and damping ring the
    mode down (docs/LUMPED_MODEL.md section 6). The stop rule ends the run at the end of this
    window; the summary's energy budget is stated there, with or without the rule.
    """
    bundle = BundleProperties.from_lines(config.lines)
    t_bulk = 2.0 * math.pi * math.sqrt(bulk_mass_kg(config) / bundle.stiffness_N_m)
    return config.lumped.ringdown_periods * t_bulk


def bulk_mass_kg(config: Config) -> float:
    """The bulk mode's reduced mass, kg: the payload body (payload + pack) against the pilot
    chute plus the whole line, M_p (M_pc + mu L) / (M_p + M_pc + mu L) (MODEL.md section 2); also
    the two bodies' reduced mass at line stretch that the snatch's closed forms take."""
    mu_L = BundleProperties.from_lines(config.lines).line_mass_kg
    return reduced_mass_kg(config.payload.mass_kg + config.pack.mass_kg, config.pilot_chute.mass_kg + mu_L)


def effective_damping_Ns(config: Config, l_seg_m: float) -> float:
    """Bundle damping used by the segments, BA + zeta_num l_seg sqrt(EA mu), N s.

    BA is the line's internal damping (:class:`chuteline.line_bundle.BundleProperties`);
    zeta_num = ``lumped.numerical_damping_ratio`` adds that damping ratio to the chain's
    highest mode (whose ratio from BA is BA / (l_seg sqrt(EA mu))), l_seg the nominal segment
    L / (n - 1). The addition vanishes as l_seg -> 0, so the continuum limit is unchanged. The
    default zeta_num is 0: the line's own damping only; numerical damping is an explicit option
    (docs/LUMPED_MODEL.md section 4 shows what it changes).
    """
    bundle = BundleProperties.from_lines(config.lines)
    return bundle.internal_damping_Ns + config.lumped.numerical_damping_ratio * l_seg_m * bundle.impedance_N_s_m


def stability_limit_s(m_node: np.ndarray, l0: np.ndarray, EA_N: float, BA_Ns: float) -> float:
    """Largest stable step of kick-drift symplectic Euler for the chain, s.

    For node i (1..n-1; node 0 is the heavy body) omega_i^2 = 2 (k_{i-1} + k_i) / m_i bounds
    the local highest frequency (Gershgorin), 2 zeta_i omega_i = 2 (c_{i-1} + c_i) / m_i, and
    dt_i = (2 / omega_i)(sqrt(1 + zeta_i^2) - zeta_i). For a uniform line this is
    (l0 / sqrt(EA / mu))(sqrt(1 + zeta^2) - zeta) = (P / pi)(...), P = pi l0 / sqrt(EA / mu)
    the segment period of MODEL.md section 5.
    """
    k = EA_N / l0
    c = BA_Ns / l0
    ks = np.zeros(len(m_node))
    cs = np.zeros(len(m_node))
    ks[:-1] += k
    ks[1:] += k
    cs[:-1] += c
    cs[1:] += c
    w = np.sqrt(2.0 * ks[1:] / m_node[1:])
    z = cs[1:] / (m_node[1:] * w)
    dt = (2.0 / w) * (np.sqrt(1.0 + z * z) - z)
    return float(np.min(dt))


def segment_period_s(l_seg_m: float, EA_N: float, mu_kg_m: float) -> float:
    """Period of a segment's highest mode, pi l_seg / sqrt(EA / mu), s (MODEL.md section 5)."""
    return math.pi * l_seg_m / math.sqrt(EA_N / mu_kg_m)


def node_grid(config: Config, n: int) -> tuple[np.ndarray, list[int]]:
    """Normalised arc lengths of the n nodes, with a node exactly at every tape; tape nodes.

    The tapes (s_tape from :func:`chuteline.tapes.tape_s_norm`) cut [0, 1] into intervals; the
    n - 1 segments are shared among them in proportion to their lengths (largest remainder,
    at least one each) and are uniform inside each interval. Every segment is therefore within
    a factor (1 +- (tapes + 1) / (n - 1)) of the nominal L / (n - 1), and each tape lies on a
    node at any n, so results change smoothly with n. Without tapes the grid is uniform.

    Raises ConfigError (naming ``tapes.positions_m``) when a tape lies within half a nominal
    segment of either end of the line or of another tape (raise ``lumped.n_nodes``).
    """
    L = config.lines.length_m
    h = 1.0 / (n - 1)
    pos = config.tapes.positions_m
    st = [float(tape_s_norm(x, L)) for x in pos]
    order = sorted(range(len(st)), key=lambda i: st[i])
    for a, b in zip(order, order[1:], strict=False):
        if st[b] - st[a] < 0.5 * h:
            raise ConfigError(
                f"tapes.positions_m[{a}] = {pos[a]} m and tapes.positions_m[{b}] = {pos[b]} m "
                f"lie within half a segment of each other on the lumped line (segment "
                f"{L * h:.3g} m), the same node: move them more than {0.5 * L * h:.3g} m apart or "
                "raise lumped.n_nodes"
            )
    for i in order:
        if st[i] < 0.5 * h:
            raise ConfigError(
                f"tapes.positions_m[{i}] = {pos[i]} m falls on the payload node (node 0) of the "
                f"lumped line (segment {L * h:.3g} m): allowed position < {L * (1 - 0.5 * h):.4g} m"
            )
        if st[i] > 1.0 - 0.5 * h:
            raise ConfigError(
                f"tapes.positions_m[{i}] = {pos[i]} m falls on the pilot-chute node of the lumped "
                f"line (segment {L * h:.3g} m): allowed position > {0.5 * L * h:.4g} m"
            )
    cuts = np.array([0.0] + [st[i] for i in order] + [1.0])
    width = np.diff(cuts)
    share = width * (n - 1)
    k = np.maximum(1, np.floor(share).astype(int))
    while k.sum() < n - 1:  # largest remainder first
        k[int(np.argmax(share - k))] += 1
    while k.sum() > n - 1:  # a short interval took its one segment: the longest gives one up
        k[int(np.argmax(np.where(k > 1, k - share, -np.inf)))] -= 1
    parts = [np.linspace(cuts[q], cuts[q + 1], k[q] + 1)[:-1] for q in range(len(k))]
    s = np.concatenate([*parts, [1.0]])
    nodes_sorted = np.cumsum(k)[:-1]
    nodes = [0] * len(st)
    for rank, i in enumerate(order):
        nodes[i] = int(nodes_sorted[rank])
    return s, nodes


def tape_nodes(config: Config, n: int) -> list[int]:
    """Node index of each tape on the grid of :func:`node_grid` (the tape lies exactly on it)."""
    return node_grid(config, n)[1]


def _initial_line(config: Config, s: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, int]:
    """The line extracted at t = 0, straight behind the mouth (node 0's point): (free, x0, y0, mi0)."""
    fl, L = config.flight, config.lines.length_m
    gam = math.radians(fl.flight_path_angle_deg)
    ax, ay = -math.cos(gam), math.sin(gam)  # out of the mouth, against the flight path
    l_init = fl.initial_extracted_length_m
    dist_pc = (1.0 - s) * L
    free0 = dist_pc < l_init - 1e-12
    free0[-1] = True
    free0[0] = False
    a_free = np.where(free0, l_init - dist_pc, 0.0)
    mi0 = int(np.argmax(free0))
    if not free0[mi0:].all():
        raise ConfigError("flight.initial_extracted_length_m: the extracted line must be one piece")
    if mi0 < 1:
        raise ConfigError(f"flight.initial_extracted_length_m = {l_init} m leaves no line in the pack: allowed < {L} m")
    return free0, a_free * ax, a_free * ay, mi0


def _tape_holds(config: Config, tape_node: list[int], free0: np.ndarray) -> tuple[np.ndarray, ...]:
    """Per node: a tape's F_break (hold), its stiffness k_t (hold_k), its index (-1: none)."""
    n = len(free0)
    hold, hold_k = np.zeros(n), np.zeros(n)
    tape_of_node = np.full(n, -1, dtype=np.int64)
    law, _ = tape_law_arrays(config.tapes)
    for i, j in enumerate(tape_node):
        if free0[j]:
            raise ConfigError(
                f"tapes.positions_m[{i}] = {config.tapes.positions_m[i]} m lies on the line already "
                "extracted at t = 0 (flight.initial_extracted_length_m)"
            )
        hold[j] = config.tapes.break_strength_N[i]
        if law[i] != LAW_SLIP:  # a slip tie is rigid while it holds
            hold_k[j] = tape_stiffness_N_m(config.tapes.break_strength_N[i], config.tapes.stretch_m(i))
        tape_of_node[j] = i
    return hold, hold_k, tape_of_node


def _time_step(config: Config, m_node: np.ndarray, l0: np.ndarray, EA: float, BA: float, mu: float):
    """(dt, stability limit, steps): ``lumped.dt_s`` checked against the limit, or the safety times it."""
    dt_lim = stability_limit_s(m_node, l0, EA, BA)
    if config.lumped.dt_s is not None:
        if config.lumped.dt_s > dt_lim:
            raise ConfigError(
                f"lumped.dt_s = {config.lumped.dt_s:.4g} s is above the stability limit "
                f"{dt_lim:.4g} s of the stiffest segment (l0 = {l0.min():.4g} m, segment period "
                f"pi l0 / sqrt(EA/mu) = {segment_period_s(float(l0.min()), EA, mu):.4g} s): allowed <= "
                f"{dt_lim:.4g} s, or leave lumped.dt_s unset"
            )
        dt_req = config.lumped.dt_s
    else:
        dt_req = config.lumped.dt_safety * dt_lim
    t_end = config.solver.t_end_s
    n_steps = max(1, math.ceil(t_end / dt_req - 1e-9))
    return t_end / n_steps, dt_lim


def kernel_parameters(config: Config, bundle: BundleProperties, BA: float) -> np.ndarray:
    """The kernel's physics record (:data:`chuteline.models._lumped_kernel.PHYSICS`, by name)."""
    lines, pc, fl, pack = config.lines, config.pilot_chute, config.flight, config.pack
    L, EA = lines.length_m, bundle.axial_stiffness_N
    gam = math.radians(fl.flight_path_angle_deg)
    t_f = inflation_time_s(pc, fl.v0_m_s)
    m_p = config.payload.mass_kg + pack.mass_kg
    values = {
        "g_x_m_s2": 0.0,
        "g_y_m_s2": -fl.g_m_s2,
        "rho_kg_m3": fl.air_density_kg_m3,
        "EA_N": EA,
        "BA_Ns": BA,
        "ft_kg_m2": bundle.tangential_drag_factor_kg_m2,
        "fn_kg_m2": bundle.normal_drag_factor_kg_m2,
        "m_body_kg": m_p,
        "cds_payload_m2": config.payload.cds_m2,
        "e_x": math.cos(gam),
        "e_y": -math.sin(gam),
        "inflation_window_s": inflation_window_s(pc, t_f)[1],
        "blowup_factor": BLOWUP_FACTOR,
        "snatch_window_s": math.pi * math.sqrt(bulk_mass_kg(config) / (EA / L)),
        "stop_after_s": ringdown_window_s(config) if config.lumped.stop_after_ringdown else 0.0,
    }
    p = np.zeros((), K.PAR_DTYPE)
    for name, v in values.items():
        p[name] = v
    return p


def build_problem(config: Config) -> LumpedProblem:
    """Nodes, masses, stowed geometry, holding forces, the step and the kernel parameters."""
    n = default_n_nodes(config)
    if n < 10:
        raise ConfigError(f"lumped.n_nodes = {n}: allowed >= 10")
    L = config.lines.length_m
    bundle = BundleProperties.from_config(config)
    mu, EA = bundle.mass_per_length_kg_m, bundle.axial_stiffness_N
    s, tape_node = node_grid(config, n)
    l0 = np.diff(s) * L
    BA = effective_damping_Ns(config, L / (n - 1))
    m_node = np.zeros(n)
    m_node[:-1] += 0.5 * mu * l0
    m_node[1:] += 0.5 * mu * l0
    m_node[-1] += config.pilot_chute.mass_kg
    free0, x0, y0, mi0 = _initial_line(config, s)
    hold, hold_k, tape_of_node = _tape_holds(config, tape_node, free0)
    p = kernel_parameters(config, bundle, BA)
    common = np.zeros(_common.N_BLOCK)
    _common.fill_block(common, 0, config)
    v0, ex, ey = config.flight.v0_m_s, float(p["e_x"]), float(p["e_y"])
    dt, dt_lim = _time_step(config, m_node, l0, EA, BA, mu)
    return LumpedProblem(
        config=config,
        p=p,
        common=common,
        s=s,
        m_node=m_node,
        l0=l0,
        hold=hold,
        hold_k=hold_k,
        tape_of_node=tape_of_node,
        x0=x0,
        y0=y0,
        vx0=np.full(n, v0 * ex),
        vy0=np.full(n, v0 * ey),
        body_v0=(v0 * ex, v0 * ey),
        mi0=mi0,
        dt_s=dt,
        dt_limit_s=dt_lim,
        t_end_s=config.solver.t_end_s,
        ts_dt_s=config.solver.output_dt_s,
        field_dt_s=config.lumped.output_dt_s,
        ringdown_s=ringdown_window_s(config),
    )


@dataclass
class LumpedRun:
    """Raw outputs of the kernel for one problem."""

    problem: LumpedProblem
    ts: np.ndarray  # time-series records (n_ts) of _lumped_kernel.TS_DTYPE; nan after the last sample
    fields: dict[str, np.ndarray]  # (n_f, n) each
    t_field: np.ndarray
    t_release: np.ndarray
    tape_rec: np.ndarray  # per-tape records of _lumped_kernel.TAPE_DTYPE
    res: np.void  # the scalar results: one record of _lumped_kernel.RES_DTYPE
    x_end: np.ndarray
    y_end: np.ndarray
    vx_end: np.ndarray
    vy_end: np.ndarray
    wall_s: float

    @property
    def steps_done(self) -> int:
        """Steps the kernel took (fewer than the problem's when the stop rule ended the run)."""
        return int(self.res["steps_done"])


def kernel_inputs(prob: LumpedProblem) -> tuple[np.ndarray, np.ndarray]:
    """The kernel's parameter record (with the run control) and node table of a problem."""
    dt = prob.dt_s
    par = np.zeros(1, K.PAR_DTYPE)
    par[0] = prob.p
    par["dt_s"] = dt
    par["n_steps"] = prob.n_steps
    par["ts_every"] = max(1, int(round(prob.ts_dt_s / dt)))
    par["fd_every"] = max(1, int(round(prob.field_dt_s / dt)))
    par["mi0"] = prob.mi0
    par["body_vx0_m_s"], par["body_vy0_m_s"] = prob.body_v0
    par["alpha_ramp_s"] = prob.alpha_ramp_s
    par["tape_band_s_norm"] = prob.tape_band_s_norm
    par["tape_band_after_s"] = prob.tape_band_after_s
    nodes = np.zeros(prob.n, K.NODE_DTYPE)
    nodes["m_kg"] = prob.m_node
    nodes["l0_m"][:-1] = prob.l0
    nodes["hold_N"] = prob.hold
    nodes["hold_k_N_m"] = prob.hold_k
    nodes["tape"] = prob.tape_of_node
    law, slip = tape_law_arrays(prob.config.tapes)
    held = prob.tape_of_node >= 0
    nodes["law"][held] = law[prob.tape_of_node[held]]
    nodes["slip_m"][held] = slip[prob.tape_of_node[held]]
    return par, nodes


def _nan_records(count: int, dtype: np.dtype) -> np.ndarray:
    """``count`` records of ``dtype`` with every field nan."""
    out = np.empty(count, dtype)
    for name in dtype.names:
        out[name] = np.nan
    return out


def run_problem(prob: LumpedProblem) -> LumpedRun:
    """Integrate a problem; raise :class:`SimulationError` if it went unstable."""
    n = prob.n
    dt = prob.dt_s
    par, nodes = kernel_inputs(prob)
    n_steps, fd_every = int(par["n_steps"][0]), int(par["fd_every"][0])
    n_ts = n_steps // int(par["ts_every"][0]) + 1
    n_fd = n_steps // fd_every + 1
    ts = _nan_records(n_ts, K.TS_DTYPE)
    planes = np.full((len(K.FIELD), n_fd, n), np.nan)
    n_tapes = max(1, int(prob.tape_of_node.max()) + 1)
    tape_rec = _nan_records(n_tapes, K.TAPE_DTYPE)
    tape_rec["peak_N"] = 0.0
    tape_rec["band_peak_N"] = 0.0
    res = np.zeros(1, K.RES_DTYPE)
    t_release = np.empty(n)
    state = np.array([prob.x0, prob.y0, prob.vx0, prob.vy0], dtype=float)
    t0 = _time.perf_counter()
    K.integrate(par, prob.common, nodes, state, ts, planes, t_release, tape_rec, res)
    wall = _time.perf_counter() - t0
    res = res[0]
    status = int(res["status"])
    if status != 0:
        why = "NaN in the state" if status == 1 else "kinetic + elastic energy grew beyond the energy supplied"
        raise SimulationError(
            f"lumped model went unstable at t = {res['t_fail_s']:.5f} s ({why}) with dt = {dt:.4g} s "
            f"(stability limit {prob.dt_limit_s:.4g} s): set a smaller lumped.dt_safety (now "
            f"{prob.config.lumped.dt_safety}) or lumped.dt_s, or check the line and pilot-chute "
            "parameters; no result was written"
        )
    n_fd_done = min(n_fd, int(res["steps_done"]) // fd_every + 1)  # fewer when the stop rule ended it
    segment_planes = ("Tseg", "elastic")
    fields = {
        name: planes[i, :n_fd_done, : n - 1 if name in segment_planes else n] for name, i in K.FIELD._asdict().items()
    }
    t_field = np.arange(n_fd_done) * fd_every * dt
    return LumpedRun(
        problem=prob, ts=ts, fields=fields, t_field=t_field, t_release=t_release,
        tape_rec=tape_rec[: max(0, int(prob.tape_of_node.max()) + 1)], res=res,
        x_end=state[0], y_end=state[1], vx_end=state[2], vy_end=state[3], wall_s=wall,
    )  # fmt: skip


# ---------------------------------------------------------------------- outputs

#: the models' common time-series variables (:func:`chuteline.models._common.timeseries_units`)
#: with the lumped model's readings of those it writes directly
_UNITS = _common.timeseries_units("the initial flight path", **{name: text for name, _, text in K.TIMESERIES[1:5]})


def samples(run: LumpedRun) -> np.ndarray:
    """The time-series records the run wrote (those up to its last sample)."""
    return run.ts[~np.isnan(run.ts["time_s"])]


def nan_to_none(v: float) -> float | None:
    """A float, or None where it is nan."""
    return None if v is None or not math.isfinite(v) else float(v)


def timeseries_dataset(run: LumpedRun) -> xr.Dataset:
    """Time series (dim time): the reduced model's variables plus 2-D states and budgets.

    Every field of :data:`chuteline.models._lumped_kernel.TIMESERIES` (its unit and meaning
    from there), after the along-path coordinates measured from the pilot chute's start.
    """
    prob = run.problem
    ts = samples(run)
    ex, ey = float(prob.p["e_x"]), float(prob.p["e_y"])
    x_pc0 = prob.x0[-1] * ex + prob.y0[-1] * ey
    along = {
        "payload_along_path_m": ts["payload_x_m"] * ex + ts["payload_y_m"] * ey - x_pc0,
        "payload_v_along_path_m_s": ts["payload_v_x_m_s"] * ex + ts["payload_v_y_m_s"] * ey,
        "pilot_chute_along_path_m": ts["pilot_chute_x_m"] * ex + ts["pilot_chute_y_m"] * ey - x_pc0,
        "pilot_chute_v_along_path_m_s": ts["pilot_chute_v_x_m_s"] * ex + ts["pilot_chute_v_y_m_s"] * ey,
    }
    dv = {k: ("time", v, {"units": _UNITS[k][0], "long_name": _UNITS[k][1]}) for k, v in along.items()}
    for name, unit, long_name in K.TIMESERIES[1:]:
        dv[name] = ("time", np.ascontiguousarray(ts[name]), {"units": unit, "long_name": long_name})
    return xr.Dataset(
        dv,
        coords={"time": ("time", np.ascontiguousarray(ts["time_s"]), {"units": "s", "long_name": "time"})},
        attrs={"model": "lumped", "title": "chuteline lumped-mass line model"},
    )


def fields_dataset(run: LumpedRun) -> xr.Dataset:
    """The field (dims time, s_norm; and time, segment): node and segment variables.

    Node variables: tension_N, alpha, v_x_m_s, v_y_m_s, x_m, y_m, dT_dt_N_per_s. Segment
    variables: segment_tension_N and segment_elastic, with the coordinates segment_mid_s_norm
    and rest_length_m; the attributes ``axial_stiffness_N`` (EA) and ``damping_BA_N_s`` (BA
    used) give, with the written x_m, y_m, v_x_m_s, v_y_m_s, every elastic segment's tension
    by the law of MODEL.md section 2,
    T = max(0, (EA (l - l0) + BA dl/dt) / l0) for l > l0 (the velocities written are those
    the step used, v at t - dt / 2).
    Node tension = mean of the two adjacent segments' tensions (the end segment's at the ends).
    dT_dt at t_k is (Tbar(t_k, t_k+1) - Tbar(t_k-1, t_k)) / dt_out, Tbar the mean of the node
    tension over the interval (every step): the rate smoothed by a triangle of half-width
    dt_out = lumped.output_dt_s. The step-level rate has no converged value (the damper jumps
    by c dv when a segment turns taut).
    """
    f = run.fields
    nt = len(run.t_field)
    tm = f["Tmean"][:nt]
    dtf = run.t_field[1] - run.t_field[0] if nt > 1 else 1.0
    rate = np.full_like(tm, np.nan)
    if nt > 2:
        rate[1:-1] = (tm[2:] - tm[1:-1]) / dtf
    spec = {
        "tension_N": ("T", "N", "bundle tension at the node (mean of the adjacent segments)"),
        "alpha": ("alpha", "1", f"deployment: 0 stowed, ramps to 1 over {ALPHA_RAMP_S * 1e3:g} ms after release"),
        "v_x_m_s": ("vx", "m/s", "velocity, x (horizontal)"),
        "v_y_m_s": ("vy", "m/s", "velocity, y (up)"),
        "x_m": ("x", "m", "position, x (horizontal, from the payload's start)"),
        "y_m": ("y", "m", "position, y (up, from the payload's start)"),
    }
    dims = ("time", "s_norm")
    dv = {k: (dims, f[src][:nt], {"units": unit, "long_name": name}) for k, (src, unit, name) in spec.items()}
    dv["dT_dt_N_per_s"] = (
        dims,
        rate,
        {"units": "N/s", "long_name": f"tension rate, smoothed over {dtf * 1e3:.3g} ms (see docs/LUMPED_MODEL.md)"},
    )
    dv["segment_tension_N"] = (
        ("time", "segment"),
        f["Tseg"][:nt],
        {"units": "N", "long_name": "bundle tension of each segment (the pack friction on the one being drawn out)"},
    )
    dv["segment_elastic"] = (
        ("time", "segment"),
        f["elastic"][:nt].astype(np.int8),
        {"units": "1", "long_name": "1 where the segment obeys the spring-damper law, 0 stowed or being drawn out"},
    )
    sg = run.problem.s
    coords = {
        "time": ("time", run.t_field, {"units": "s", "long_name": "time"}),
        "s_norm": ("s_norm", sg, {"units": "1", "long_name": ARC_LONG_NAME}),
        "segment_mid_s_norm": (
            "segment",
            0.5 * (sg[1:] + sg[:-1]),
            {"units": "1", "long_name": "normalised arc length of the segment's middle"},
        ),
        "rest_length_m": ("segment", run.problem.l0, {"units": "m", "long_name": "rest length of the segment"}),
    }
    attrs = {
        "model": "lumped",
        "title": "chuteline lumped-mass line field",
        "axial_stiffness_N": float(run.problem.p["EA_N"]),
        "damping_BA_N_s": float(run.problem.p["BA_Ns"]),
    }
    return xr.Dataset(dv, coords=coords, attrs=attrs)


def _segment_mid_s_norm(prob: LumpedProblem, j: int) -> float:
    """Normalised arc length of the middle of segment j."""
    return float(0.5 * (prob.s[j] + prob.s[j + 1]))


def budget_row(run: LumpedRun) -> np.ndarray:
    """The time-series row at which the summary states the energy budget.

    The first sample at or after t_stretch + the ring-down window and the inflation window's
    end (where the stop rule ends a run, :func:`ringdown_window_s`), else the last sample: the
    same row whether or not the run was stopped there.
    """
    ts = samples(run)
    t_st = float(run.res["t_stretch_s"])
    if math.isfinite(t_st):
        t = ts["time_s"]
        after = np.flatnonzero((t >= t_st + run.problem.ringdown_s) & (t >= float(run.problem.p["inflation_window_s"])))
        if after.size:
            return ts[after[0]]
    return ts[-1]


def _tape_events(run: LumpedRun) -> tuple[tuple[TapeEvent, ...], tuple[float | None, ...]]:
    """Each tie's record as a :class:`TapeEvent`, and the time the line stopped while it held it."""
    tapes = run.problem.config.tapes
    events, stops = [], []
    for i in range(tapes.count):
        r = run.tape_rec[i]
        reached = math.isfinite(r["reach_s"])
        events.append(
            TapeEvent(
                position_m=tapes.positions_m[i],
                break_strength_N=tapes.break_strength_N[i],
                t_reach_s=nan_to_none(r["reach_s"]),
                t_break_s=nan_to_none(r["break_s"]),
                peak_tension_N=float(r["peak_N"]) if reached else None,
                law=tapes.law_of(i),
                t_release_s=nan_to_none(r["release_s"]),
                peak_tension_above_N=float(r["band_peak_N"]) if reached else None,
                peak_tension_above_time_s=nan_to_none(r["band_peak_time_s"]),
                reach_speed_m_s=nan_to_none(r["reach_v_m_s"]),
            )
        )
        stops.append(nan_to_none(r["stop_s"]))
    return tuple(events), tuple(stops)


def _snatch(run: LumpedRun) -> SnatchLoads:
    """The largest tension after line stretch, its time, and the largest at each end."""
    res = run.res
    return SnatchLoads(
        load_N=float(res["snatch_N"]),
        time_s=float(res["snatch_time_s"]),
        payload_end_N=float(res["snatch_payload_end_N"]),
        pilot_end_N=float(res["snatch_pilot_end_N"]),
    )


def _first_snatch(run: LumpedRun, closed_N: float | None) -> dict:
    """The first snatch peak (within the snatch window after stretch), against the closed form; its place."""
    res = run.res
    first = float(res["first_snatch_N"])
    return {
        "first_snatch_peak_N": first,
        "first_snatch_peak_time_s": float(res["first_snatch_time_s"]),
        "snatch_over_closed_form": first / closed_N if closed_N else None,
        "snatch_location_s_norm": _segment_mid_s_norm(run.problem, int(res["snatch_segment"])),
    }


def _largest_rate(fields: xr.Dataset, s: np.ndarray) -> dict:
    """The largest loading rate in the field, with its s and time."""
    rate = fields["dT_dt_N_per_s"].values
    if not np.isfinite(rate).any():
        return {}
    it, js = np.unravel_index(int(np.nanargmax(rate)), rate.shape)
    return {
        "max_dT_dt_N_per_s": float(rate[it, js]),
        "max_dT_dt_s_norm": float(s[js]),
        "max_dT_dt_time_s": float(fields["time"].values[it]),
    }


def _energy_budget(run: LumpedRun) -> dict:
    """The energy budget at :func:`budget_row`: its residual, time and what was dissipated, J."""
    last = budget_row(run)
    first = samples(run)[0]
    e_in = first["kinetic_J"] + first["elastic_J"] + last["work_gravity_J"] + last["work_drive_J"]
    e_out = last["kinetic_J"] + last["elastic_J"] + last["damping_J"] + last["drag_J"] + last["friction_J"]
    e_out += last["pickup_J"]
    e_out += last["tape_break_J"]
    e_out += last["tie_J"]
    out = {
        "energy_residual_J": float(e_out - e_in),
        "budget_time_s": float(last["time_s"]),
        "dissipated_J": {
            "damping": float(last["damping_J"]),
            "drag": float(last["drag_J"]),
            "friction": float(last["friction_J"]),
            "pickup": float(last["pickup_J"]),
        },
    }
    if run.problem.hold_k.any():  # elastic tapes: their stored energy, lost at the breaks
        out["dissipated_J"]["tape_break"] = float(last["tape_break_J"])
    if run.problem.config.tapes.has_slip:  # the slip ties' work on the line sliding through them
        out["dissipated_J"]["tie"] = float(last["tie_J"])
        out["tie_loss_J"] = float(last["tie_J"])
    return out


def _summary(run: LumpedRun, fields: xr.Dataset) -> Summary:
    """The run's :class:`RunRecord` through :func:`chuteline.results.summarize`, with the first snatch peak."""
    prob, res = run.problem, run.res
    events, stops = _tape_events(run)
    extra: dict = _largest_rate(fields, prob.s)
    extra.update(
        {
            "n_nodes": prob.n,
            "dt_s": prob.dt_s,
            "dt_limit_s": prob.dt_limit_s,
            "max_tension_time_s": float(res["max_tension_time_s"]),
            "max_tension_s_norm": _segment_mid_s_norm(prob, int(res["max_tension_segment"])),
        }
    )
    extra.update(_energy_budget(run))
    t_st = nan_to_none(res["t_stretch_s"])
    record = RunRecord(
        model="lumped",
        tapes=events,
        tape_stop_s=stops,
        t_stretch_s=t_st,
        dv_stretch_m_s=nan_to_none(res["dv_stretch_m_s"]),
        m_eff_stretch_kg=bulk_mass_kg(prob.config),
        snatch=_snatch(run) if t_st is not None else None,
        peak_inflation_N=float(res["inflation_peak_N"]),
        peak_inflation_time_s=float(res["inflation_peak_time_s"]),
        max_tension_N=float(res["max_tension_N"]),
        extra=extra,
    )
    summary = summarize(prob.config, record)
    if summary.extraction_time_s is None:
        return summary
    return dataclasses.replace(summary, extra={**_first_snatch(run, summary.snatch_closed_form_N), **summary.extra})


def result_from_run(run: LumpedRun) -> SimulationResult:
    """Summary, time series and field of a finished run."""
    fields = fields_dataset(run)
    summary = _summary(run, fields)
    return SimulationResult(
        config=run.problem.config, summary=summary, timeseries=timeseries_dataset(run), fields=fields
    )


def simulate_lumped(config: Config, *, record: bool = True) -> SimulationResult:
    """Run the lumped-mass line model of MODEL.md section 5.

    Parameters
    ----------
    config
        The resolved parameters (``lumped.*`` for the node count, step and field output).
    record
        Accepted for the models' common signature (:func:`chuteline.models.simulate`); the
        lumped model always keeps its time series and field, because its summary is read
        from them.

    Returns
    -------
    SimulationResult
        Summary (the reduced model's keys, events from the field, plus ``extra``: the largest
        dT/dt with its s and time, the first snatch peak, step, budgets), the time series
        (dim time) and the field (dims time, s_norm).

    Raises
    ------
    ConfigError
        Bad node count, tapes off the line or two on one node, a step above the stability limit.
    SimulationError
        The run went unstable (NaN or energy blow-up); nothing is returned.
    """
    return result_from_run(run_problem(build_problem(config)))


def with_changes(prob: LumpedProblem, **params: float) -> LumpedProblem:
    """A copy of a problem with kernel parameters changed by name (e.g. ``rho_kg_m3=0.0``).

    The names are the fields of :data:`chuteline.models._lumped_kernel.PHYSICS` and of the
    pilot-chute and pack block, :data:`chuteline.models._common.BLOCK_FIELDS`; run control (the
    step, the node states) is set from the problem's own fields, not here.
    """
    physics = {name for name, _, _ in K.PHYSICS}
    p, common = prob.p.copy(), prob.common.copy()
    for k, v in params.items():
        if k in physics:
            p[k] = v
        elif k in _common.BLOCK_FIELDS:
            common[_common.BLOCK_FIELDS.index(k)] = v
        else:
            allowed = ", ".join(sorted(physics | set(_common.BLOCK_FIELDS)))
            raise KeyError(f"with_changes: unknown kernel parameter {k!r}: allowed {allowed}")
    return dataclasses.replace(prob, p=p, common=common)


class LumpedModel:
    """The lumped-mass line model as a :class:`chuteline.models.Model` (registered as ``"lumped"``)."""

    name = "lumped"
    capabilities = Capabilities(has_field=True, summary_only=False, tape_laws=("break", "slip"))

    def simulate(self, config: Config, *, record: bool = True) -> SimulationResult:
        """:func:`simulate_lumped`."""
        return simulate_lumped(config, record=record)
