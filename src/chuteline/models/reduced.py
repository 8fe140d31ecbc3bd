"""Reduced two-body, variable-mass deployment model with binding tapes (MODEL.md section 4).

Two bodies move along the flight path (x positive in the direction of motion, gravity
component g' = g sin(gamma)):

- the payload side: payload + pack + stowed line, mass m_p = M_payload + M_pack + mu (L - l),
  position x_p, velocity v_p;
- the drogue side: pilot chute + extracted line, mass m_d = M_pc + mu l, position x_d,
  velocity v_d.

l is the extracted length (``extracted_length_m``), sep = x_p - x_d the separation and
v_rel = v_p - v_d. Stages (the paper's Sect. 2.3 with MODEL.md's errata):

``stick``
    Pack friction holds the line (static friction = the kinetic value F_fric): the bodies
    move together while the pull needed to keep them together, T_c = M_r a_rel,free with
    M_r = m_p m_d / (m_p + m_d), stays below F_fric. This is the start of every run: the
    pilot chute's drag must first exceed the pack friction.
``A`` (substage A, slack extraction, v_rel > 0, sep = l)
    m_d dv_d/dt = m_d g' - D_pc(t) - D_line(l) + F_fric + mu v_rel^2    (paper eq. 12, corrected)
    m_p dv_p/dt = m_p g' - D_payload - F_fric                          (eq. 13 + friction reaction)
    Pack friction resists extraction; mu v_rel^2 is the momentum flux of the line picked up
    at v_p. The pack-mouth tension is F_fric + mu v_rel^2.
``slack``
    The drogue side has caught up (sep < l): no force between the bodies.
``B`` (substage B, a tape at l_i holds)
    The bodies are coupled by the tension-only spring-damper
    T = max(0, K_i (sep - l_i) + c_i dsep/dt) for sep > l_i, else 0, K_i = EA / l_i,
    c_i = BA / l_i (paper eq. 16-17 with damping). The tape breaks when T >= F_break
    (:func:`chuteline.tapes.tape_breaks`); on contact T jumps to c_i v_rel, so an overloaded
    tape breaks at the instant it is reached.
``S`` (snatch, l = L)
    The whole bundle is the spring-damper K_L = EA / L, c_L = BA / L, integrated to t_end.

Release of the stored stretch after a break (``reduced.release = 'absorb'``): the stretched
length sep - l_i is counted as extracted line at once (l jumps to sep, or to the next tape or
to L if sep reaches it), the mass mu (sep - l_i) joins the drogue side in a perfectly inelastic
transfer (momentum conserved), and the spring's elastic energy 0.5 K_i (sep - l_i)^2 is
dissipated; both losses enter the energy budget as ``release_loss_J``. It is the instantaneous
limit of the release wave that the lumped model resolves (transit time l_i / sqrt(EA / mu)).

Every stage switch is an event located by root finding (``scipy.integrate.solve_ivp`` events
on the dense output). The integrated state carries the work of gravity and drag, each
dissipation, and the external impulse, so the energy and momentum budgets are exact checks.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np
import xarray as xr
from scipy.integrate import solve_ivp
from scipy.optimize import minimize_scalar

from chuteline.config import Config
from chuteline.errors import SimulationError
from chuteline.flight import gravity_along_path_m_s2
from chuteline.line_bundle import (
    axial_stiffness_N,
    internal_damping_Ns,
    mass_per_length_kg_m,
    tangential_drag_factor_kg_m2,
)
from chuteline.pack import friction_force_N
from chuteline.pilot_chute import drag_area_scalar_m2, inflation_time_s, inflation_window_s
from chuteline.results import SimulationResult, Summary, TapeEvent, strength_checks
from chuteline.snatch import (
    damping_ratio,
    paper_eq9_snatch_N,
    peak_total_force_N,
    reduced_mass_kg,
)
from chuteline.tapes import tape_breaks

# state vector indices
XP, VP, XD, VD, WG, WD, DF, DP, DD, IE = range(10)
N_STATE = 10

STAGES = ("stick", "A", "slack", "B", "S")
STAGE_CODE = {name: i for i, name in enumerate(STAGES)}

_MAX_SEGMENTS = 20000
_REL_EPS = 1e-12


@dataclass(frozen=True)
class _Consts:
    """Plain floats of a run, precomputed once (all SI, bundle totals)."""

    g: float
    rho: float
    mu: float
    EA: float
    BA: float
    L: float
    m_pc: float
    m_body: float  # payload + pack
    cds_pay: float
    cds_steady: float
    cds_peak: float
    ramp: float
    sigma: float
    t_f: float
    f_t: float  # tangential drag factor: D_line = f_t l |v| v
    config: Config

    def m_d(self, l: float) -> float:
        return self.m_pc + self.mu * l

    def m_p(self, l: float) -> float:
        return self.m_body + self.mu * (self.L - l)

    def fric(self, l: float) -> float:
        return friction_force_N(self.config.pack, l, self.L)

    def cds(self, t: float) -> float:
        return drag_area_scalar_m2(self.cds_steady, self.cds_peak, self.ramp, self.sigma, self.t_f, t)


def _consts(config: Config) -> _Consts:
    lines, pc = config.lines, config.pilot_chute
    return _Consts(
        g=gravity_along_path_m_s2(config.flight),
        rho=config.flight.air_density_kg_m3,
        mu=mass_per_length_kg_m(lines),
        EA=axial_stiffness_N(lines),
        BA=internal_damping_Ns(lines),
        L=lines.length_m,
        m_pc=pc.mass_kg,
        m_body=config.payload.mass_kg + config.pack.mass_kg,
        cds_pay=config.payload.cds_m2,
        cds_steady=pc.cds_steady_m2,
        cds_peak=pc.cds_peak_m2,
        ramp=pc.ramp_s,
        sigma=pc.sigma_s,
        t_f=inflation_time_s(pc, config.flight.v0_m_s),
        f_t=tangential_drag_factor_kg_m2(lines, config.flight.air_density_kg_m3),
        config=config,
    )


@dataclass(frozen=True)
class _Mode:
    """A stage: its name, the extracted length held fixed (None in A), and the tape index."""

    stage: str
    l: float  # extracted length (fixed unless stage == "A", where l = sep)
    tape: int | None = None  # index of the holding tape in B
    taut: bool = True  # for B and S: spring engaged (sep > l)


@dataclass
class _Forces:
    a_p: float
    a_d: float
    t_between: float  # force of the line between the bodies (tension), N
    t_mouth: float  # tension at the pack mouth, N
    t_top: float  # tension at the pilot-chute end, N
    f_fric: float  # friction acting (N), 0 unless sliding
    stiffness: float  # K of the engaged spring, 0 otherwise
    t_c: float  # stick: coupling force needed; else nan


def _forces(c: _Consts, mode: _Mode, t: float, y: np.ndarray) -> _Forces:
    """Accelerations and internal forces of both bodies in a given stage (MODEL.md section 4)."""
    x_p, v_p, x_d, v_d = y[XP], y[VP], y[XD], y[VD]
    sep = x_p - x_d
    v_rel = v_p - v_d
    l = sep if mode.stage == "A" else mode.l
    m_d, m_p = c.m_d(l), c.m_p(l)
    d_pc = 0.5 * c.rho * abs(v_d) * v_d * c.cds(t)
    d_line = c.f_t * l * abs(v_d) * v_d
    d_pay = 0.5 * c.rho * abs(v_p) * v_p * c.cds_pay
    free_d = m_d * c.g - d_pc - d_line  # force on drogue side without the line
    free_p = m_p * c.g - d_pay
    t_between = 0.0
    t_mouth = 0.0
    f_fric = 0.0
    k = 0.0
    t_c = math.nan
    if mode.stage == "A":
        f_fric = c.fric(l)
        flux = c.mu * v_rel * v_rel
        a_d = (free_d + f_fric + flux) / m_d
        a_p = (free_p - f_fric) / m_p
        t_mouth = f_fric + flux
    elif mode.stage == "stick":
        a = (free_d + free_p) / (m_d + m_p)
        a_d = a_p = a
        t_c = m_d * a - free_d
        t_mouth = max(0.0, t_c)
        t_between = t_c
    elif mode.stage == "slack":
        a_d = free_d / m_d
        a_p = free_p / m_p
    else:  # B or S: tension-only spring-damper
        if mode.taut and sep > l:
            k = c.EA / l
            t_between = max(0.0, k * (sep - l) + c.BA / l * v_rel)
        a_d = (free_d + t_between) / m_d
        a_p = (free_p - t_between) / m_p
        t_mouth = t_between
    t_top = d_pc - c.m_pc * (c.g - a_d)
    return _Forces(a_p, a_d, t_between, t_mouth, t_top, f_fric, k, t_c)


def _rhs_factory(c: _Consts, mode: _Mode) -> Callable[[float, np.ndarray], np.ndarray]:
    def rhs(t: float, y: np.ndarray) -> np.ndarray:
        f = _forces(c, mode, t, y)
        v_p, v_d = y[VP], y[VD]
        sep = y[XP] - y[XD]
        v_rel = v_p - v_d
        l = sep if mode.stage == "A" else mode.l
        m_d, m_p = c.m_d(l), c.m_p(l)
        d_pc = 0.5 * c.rho * abs(v_d) * v_d * c.cds(t)
        d_line = c.f_t * l * abs(v_d) * v_d
        d_pay = 0.5 * c.rho * abs(v_p) * v_p * c.cds_pay
        out = np.empty(N_STATE)
        out[XP] = v_p
        out[VP] = f.a_p
        out[XD] = v_d
        out[VD] = f.a_d
        out[WG] = c.g * (m_p * v_p + m_d * v_d)
        out[WD] = -(d_pc + d_line) * v_d - d_pay * v_p
        out[DF] = f.f_fric * v_rel
        out[DP] = 0.5 * c.mu * v_rel**3 if mode.stage == "A" else 0.0
        # damper dissipation: power into the line minus the rate of change of elastic energy
        if mode.stage in ("B", "S") and mode.taut and sep > l:
            out[DD] = f.t_between * v_rel - (c.EA / l) * (sep - l) * v_rel
        else:
            out[DD] = 0.0
        out[IE] = (m_p + m_d) * c.g - d_pc - d_line - d_pay
        return out

    return rhs


def _event(fn: Callable[[float, np.ndarray], float], terminal: bool, direction: float) -> Callable:
    fn.terminal = terminal  # type: ignore[attr-defined]
    fn.direction = direction  # type: ignore[attr-defined]
    return fn


@dataclass
class _Segment:
    mode: _Mode
    t0: float
    t1: float
    sol: object  # OdeSolution


@dataclass
class _Run:
    """Mutable bookkeeping of one integration (events, peaks, energy of jumps)."""

    tapes: list[dict] = field(default_factory=list)
    segments: list[_Segment] = field(default_factory=list)
    release_loss_J: float = 0.0
    snatch_peaks: list[tuple[float, float]] = field(default_factory=list)
    t_stretch: float | None = None
    dv_stretch: float | None = None
    m_eff_stretch: float | None = None


def _next_stop(c: _Consts, l: float, tape_next: int) -> float:
    pos = c.config.tapes.positions_m
    return pos[tape_next] if tape_next < len(pos) else c.L


def _events_for(c: _Consts, mode: _Mode, tape_next: int) -> list[Callable]:
    evs: list[Callable] = []
    if mode.stage == "A":
        stop = _next_stop(c, mode.l, tape_next)
        evs.append(_event(lambda t, y: (y[XP] - y[XD]) - stop, True, 1.0))
        evs.append(_event(lambda t, y: y[VP] - y[VD], True, -1.0))
    elif mode.stage == "stick":
        evs.append(_event(lambda t, y: _forces(c, mode, t, y).t_c - c.fric(mode.l), True, 1.0))
        if mode.l > 0:
            evs.append(_event(lambda t, y: _forces(c, mode, t, y).t_c, True, -1.0))
    elif mode.stage == "slack":
        evs.append(_event(lambda t, y: (y[XP] - y[XD]) - mode.l, True, 1.0))
    else:
        l = mode.l
        if mode.taut:
            evs.append(_event(lambda t, y: (y[XP] - y[XD]) - l, True, -1.0))
            if mode.stage == "B" and mode.tape is not None:
                fb = c.config.tapes.break_strength_N[mode.tape]
                evs.append(_event(lambda t, y: _forces(c, mode, t, y).t_between - fb, True, 1.0))

            def dT(t: float, y: np.ndarray) -> float:
                f = _forces(c, mode, t, y)
                return (c.EA / l) * (y[VP] - y[VD]) + (c.BA / l) * (f.a_p - f.a_d)

            evs.append(_event(dT, False, -1.0))  # tension maxima
        else:
            evs.append(_event(lambda t, y: (y[XP] - y[XD]) - l, True, 1.0))
        if mode.stage == "B":
            evs.append(_event(lambda t, y: y[VP] - y[VD], False, -1.0))  # relative motion stops
    return evs


def _transfer(c: _Consts, y: np.ndarray, l_old: float, l_new: float, run: _Run) -> np.ndarray:
    """Move the line length l_new - l_old from the payload side to the drogue side, inelastically.

    Momentum is conserved; the kinetic energy lost, 0.5 dm m_d / (m_d + dm) v_rel^2, is booked
    as release loss.
    """
    dm = c.mu * (l_new - l_old)
    if dm <= 0:
        return y
    y = y.copy()
    m_d = c.m_d(l_old)
    v_rel = y[VP] - y[VD]
    run.release_loss_J += 0.5 * dm * m_d / (m_d + dm) * v_rel * v_rel
    y[VD] = (m_d * y[VD] + dm * y[VP]) / (m_d + dm)
    return y


def _zero_vrel_mode(c: _Consts, l: float, t: float, y: np.ndarray, allow_slide: bool = True) -> _Mode:
    """Stage when the relative motion is zero at sep = l with no tape holding: stick, slack or A.

    The needed coupling force T_c decides: T_c >= F_fric slides (A), T_c < 0 goes slack, else
    the line sticks. ``allow_slide=False`` when the relative motion has just stopped.
    """
    probe = _forces(c, _Mode("stick", l), t, y)
    if allow_slide and probe.t_c >= c.fric(l):
        return _Mode("A", l)
    if probe.t_c < 0 and l > 0:
        return _Mode("slack", l)
    return _Mode("stick", l)


def _simulate(c: _Consts, rtol: float, atol: float) -> _Run:
    cfg = c.config
    tapes = cfg.tapes
    run = _Run(
        tapes=[
            {"t_reach": None, "t_break": None, "peak": None, "t_stop": None}
            for _ in tapes.positions_m
        ]
    )
    l0 = cfg.flight.initial_extracted_length_m
    y = np.zeros(N_STATE)
    y[XP], y[VP], y[XD], y[VD] = l0, cfg.flight.v0_m_s, 0.0, cfg.flight.v0_m_s
    t, t_end = 0.0, cfg.solver.t_end_s
    tape_next = 0
    mode = _zero_vrel_mode(c, l0, t, y)
    max_step = min(c.sigma / 4.0, 0.02)

    def enter_held(l_new: float, t: float, y: np.ndarray) -> _Mode:
        """Enter B (tape at l_new) or S (l_new = L), taut, checking a break at contact."""
        nonlocal tape_next
        if tape_next < tapes.count and abs(l_new - tapes.positions_m[tape_next]) <= 1e-12 * c.L:
            i = tape_next
            run.tapes[i]["t_reach"] = t
            m = _Mode("B", l_new, tape=i, taut=True)
            f = _forces(c, m, t, y)
            run.tapes[i]["peak"] = f.t_between
            return m
        run.t_stretch = t
        run.dv_stretch = y[VP] - y[VD]
        run.m_eff_stretch = reduced_mass_kg(c.m_p(c.L), c.m_d(c.L))
        m = _Mode("S", c.L, taut=True)
        run.snatch_peaks.append((t, _forces(c, m, t, y).t_between))
        return m

    def after_break(i: int, t: float, y: np.ndarray) -> tuple[_Mode, np.ndarray]:
        """Tape i breaks at t: release of the stored stretch ('absorb'), then the next stage."""
        nonlocal tape_next
        l_i = tapes.positions_m[i]
        sep = y[XP] - y[XD]
        run.tapes[i]["t_break"] = t
        f_now = _forces(c, _Mode("B", l_i, i, True), t, y).t_between
        run.tapes[i]["peak"] = max(run.tapes[i]["peak"] or 0.0, f_now)
        e_el = 0.5 * (c.EA / l_i) * max(0.0, sep - l_i) ** 2
        tape_next = i + 1
        stop = _next_stop(c, l_i, tape_next)
        l_new = min(max(sep, l_i), stop)
        y = _transfer(c, y, l_i, l_new, run)
        e_el_new = 0.5 * (c.EA / l_new) * max(0.0, sep - l_new) ** 2 if l_new >= stop else 0.0
        run.release_loss_J += e_el - e_el_new
        if l_new >= stop:
            return enter_held(stop, t, y), y
        if y[VP] - y[VD] > 0:
            return _Mode("A", l_new), y
        return _zero_vrel_mode(c, l_new, t, y, allow_slide=False), y

    def settle(m: _Mode, t: float, y: np.ndarray) -> tuple[_Mode, np.ndarray]:
        """Resolve instantaneous transitions: a tape overloaded at contact breaks at once."""
        for _ in range(4 * (tapes.count + 2)):
            if m.stage == "B" and m.taut and m.tape is not None:
                f = _forces(c, m, t, y)
                if tape_breaks(f.t_between, tapes.break_strength_N[m.tape]):
                    m, y = after_break(m.tape, t, y)
                    continue
            return m, y
        raise SimulationError("tape breaks did not settle at one instant (check tapes.break_strength_N)")

    def switch(mode: _Mode, ev: int, t: float, y: np.ndarray) -> tuple[_Mode, np.ndarray]:
        """The stage after terminal event number ``ev`` of ``mode`` (see :func:`_events_for`)."""
        if mode.stage == "A":
            if ev == 0:  # reached the next tape or the full length
                stop = _next_stop(c, mode.l, tape_next)
                y[XP] = y[XD] + stop  # remove the root-finding residual
                return settle(enter_held(stop, t, y), t, y)
            return _zero_vrel_mode(c, y[XP] - y[XD], t, y, allow_slide=False), y
        if mode.stage == "stick":
            return (_Mode("A", mode.l), y) if ev == 0 else (_Mode("slack", mode.l), y)
        if mode.stage == "slack":
            return _Mode("A", mode.l), y
        # B or S
        if mode.taut:
            if ev == 0:  # went slack
                return _Mode(mode.stage, mode.l, mode.tape, taut=False), y
            assert mode.stage == "B" and mode.tape is not None  # ev == 1: break strength reached
            return after_break_settled(mode.tape, t, y)
        m = _Mode(mode.stage, mode.l, mode.tape, taut=True)  # contact again
        if m.stage == "S":
            run.snatch_peaks.append((t, _forces(c, m, t, y).t_between))
        return settle(m, t, y)

    def after_break_settled(i: int, t: float, y: np.ndarray) -> tuple[_Mode, np.ndarray]:
        m, y = after_break(i, t, y)
        return settle(m, t, y)

    for _n in range(_MAX_SEGMENTS):
        if t >= t_end * (1 - 1e-14):
            break
        events = _events_for(c, mode, tape_next)
        sol = solve_ivp(
            _rhs_factory(c, mode),
            (t, t_end),
            y,
            method="DOP853",
            rtol=rtol,
            atol=atol,
            events=events,
            dense_output=True,
            max_step=max_step,
        )
        if sol.status < 0:
            raise SimulationError(f"reduced model integration failed at t = {t:.6f} s: {sol.message}")
        t1 = float(sol.t[-1])
        run.segments.append(_Segment(mode, t, t1, sol.sol))
        # non-terminal events: tension maxima and the first stop of the relative motion
        if mode.stage in ("B", "S") and mode.taut:
            idx = 2 if mode.stage == "B" else 1
            for te, ye in zip(sol.t_events[idx], sol.y_events[idx], strict=False):
                tm = _forces(c, mode, te, ye).t_between
                if mode.stage == "S":
                    run.snatch_peaks.append((float(te), tm))
                elif mode.tape is not None:
                    run.tapes[mode.tape]["peak"] = max(run.tapes[mode.tape]["peak"] or 0.0, tm)
        if mode.stage == "B" and mode.tape is not None:
            stops = sol.t_events[-1]
            if len(stops) and run.tapes[mode.tape]["t_stop"] is None:
                run.tapes[mode.tape]["t_stop"] = float(stops[0])
        if sol.status == 0:  # reached t_end
            t, y = t1, sol.y[:, -1]
            break
        hit = [i for i, ev in enumerate(events) if getattr(ev, "terminal", False) and len(sol.t_events[i])]
        ev = hit[0]
        t = float(sol.t_events[ev][-1])
        y = np.array(sol.y_events[ev][-1], dtype=float)
        mode, y = switch(mode, ev, t, y)
    else:
        raise SimulationError(
            f"more than {_MAX_SEGMENTS} stage switches before solver.t_end_s: the run chatters "
            "(check pack.friction_N and the tapes)"
        )
    run.segments[-1].t1 = t
    return run


# ---------------------------------------------------------------------- outputs


def _sample(c: _Consts, run: _Run, times: np.ndarray) -> dict[str, np.ndarray]:
    """Evaluate the dense output and the derived forces on a time grid."""
    n = len(times)
    out = {
        k: np.full(n, np.nan)
        for k in (
            "x_payload_m",
            "v_payload_m_s",
            "x_pilot_chute_m",
            "v_pilot_chute_m_s",
            "extracted_length_m",
            "tension_pilot_end_N",
            "tension_pack_mouth_N",
            "cds_m2",
        )
    }
    out["stage"] = np.zeros(n, dtype=np.int8)
    starts = np.array([s.t0 for s in run.segments])
    idx = np.clip(np.searchsorted(starts, times, side="right") - 1, 0, len(run.segments) - 1)
    for j, seg in enumerate(run.segments):
        sel = np.nonzero(idx == j)[0]
        if not len(sel):
            continue
        ys = seg.sol(np.clip(times[sel], seg.t0, seg.t1))  # type: ignore[operator]
        for col, i in enumerate(sel):
            y = ys[:, col]
            f = _forces(c, seg.mode, times[i], y)
            out["x_payload_m"][i] = y[XP]
            out["v_payload_m_s"][i] = y[VP]
            out["x_pilot_chute_m"][i] = y[XD]
            out["v_pilot_chute_m_s"][i] = y[VD]
            out["extracted_length_m"][i] = y[XP] - y[XD] if seg.mode.stage == "A" else seg.mode.l
            out["tension_pilot_end_N"][i] = f.t_top
            out["tension_pack_mouth_N"][i] = f.t_mouth
            out["cds_m2"][i] = c.cds(times[i])
            out["stage"][i] = STAGE_CODE[seg.mode.stage]
    return out


_UNITS = {
    "x_payload_m": ("m", "payload position along the flight path"),
    "v_payload_m_s": ("m/s", "payload velocity along the flight path"),
    "x_pilot_chute_m": ("m", "pilot-chute position along the flight path"),
    "v_pilot_chute_m_s": ("m/s", "pilot-chute velocity along the flight path"),
    "extracted_length_m": ("m", "extracted line length"),
    "tension_pilot_end_N": ("N", "bundle tension at the pilot-chute end"),
    "tension_pack_mouth_N": ("N", "bundle tension at the pack mouth"),
    "cds_m2": ("m^2", "pilot-chute drag area"),
}


def _timeseries(c: _Consts, run: _Run, model: str) -> xr.Dataset:
    t_end = c.config.solver.t_end_s
    dt = c.config.solver.output_dt_s
    times = np.arange(0.0, t_end + 0.5 * dt, dt)
    times[-1] = min(times[-1], t_end)
    data = _sample(c, run, times)
    ds = xr.Dataset(coords={"time": ("time", times, {"units": "s", "long_name": "time"})})
    for k, (unit, name) in _UNITS.items():
        ds[k] = ("time", data[k], {"units": unit, "long_name": name})
    ds["stage"] = (
        "time",
        data["stage"],
        {
            "units": "1",
            "long_name": "stage of the reduced model",
            "flag_values": list(range(len(STAGES))),
            "flag_meanings": " ".join(STAGES),
        },
    )
    ds.attrs.update({"model": model, "title": "chuteline reduced two-body model"})
    return ds


def _peak_inflation(c: _Consts, run: _Run) -> tuple[float, float]:
    """Largest pilot-chute-end tension in the inflation window [0, t_f + 3 sigma], refined."""
    _, w1 = inflation_window_s(c.config.pilot_chute, c.t_f)
    w1 = min(w1, c.config.solver.t_end_s)
    grid = np.linspace(0.0, w1, 801)
    tt = _sample(c, run, grid)["tension_pilot_end_N"]
    i = int(np.nanargmax(tt))
    lo, hi = grid[max(i - 1, 0)], grid[min(i + 1, len(grid) - 1)]

    def neg(t: float) -> float:
        return -float(_sample(c, run, np.array([t]))["tension_pilot_end_N"][0])

    if hi > lo:
        r = minimize_scalar(neg, bounds=(lo, hi), method="bounded", options={"xatol": 1e-7})
        if -r.fun >= tt[i]:
            return float(-r.fun), float(r.x)
    return float(tt[i]), float(grid[i])


def energy_budget(c: _Consts, run: _Run, t: float) -> dict[str, float]:
    """Energy terms at time t, J: kinetic, elastic, each dissipation, work of gravity and drag."""
    seg = next(s for s in reversed(run.segments) if s.t0 <= t)
    y = seg.sol(t)  # type: ignore[operator]
    mode = seg.mode
    sep = y[XP] - y[XD]
    l = sep if mode.stage == "A" else mode.l
    ke = 0.5 * c.m_p(l) * y[VP] ** 2 + 0.5 * c.m_d(l) * y[VD] ** 2
    el = 0.5 * (c.EA / l) * (sep - l) ** 2 if mode.stage in ("B", "S") and mode.taut and sep > l else 0.0
    rel = sum(0.0 for _ in ())  # release losses are booked at the jumps
    return {
        "kinetic_J": float(ke),
        "elastic_J": float(el),
        "friction_J": float(y[DF]),
        "pickup_J": float(y[DP]),
        "damping_J": float(y[DD]),
        "release_J": float(run.release_loss_J + rel),
        "work_gravity_J": float(y[WG]),
        "work_drag_J": float(y[WD]),
        "momentum_kg_m_s": float(c.m_p(l) * y[VP] + c.m_d(l) * y[VD]),
        "external_impulse_N_s": float(y[IE]),
    }


@dataclass(frozen=True)
class ReducedRun:
    """Internals of a reduced run, for checks (energy budget, momentum) and studies."""

    consts: _Consts
    run: _Run

    def budget(self, t: float) -> dict[str, float]:
        return energy_budget(self.consts, self.run, t)


def simulate_reduced(config: Config, *, record: bool = True) -> SimulationResult:
    """Run the reduced two-body model of MODEL.md section 4.

    Parameters
    ----------
    config
        The resolved parameters.
    record
        If False, skip the output time series (faster; the summary is still exact).

    Returns
    -------
    SimulationResult
        Summary (events, snatch, strength checks) and the time series (dim ``time``).
    """
    c = _consts(config)
    run = _simulate(c, config.solver.rtol, config.solver.atol)
    return _result(c, run, record)


def run_reduced(config: Config) -> ReducedRun:
    """Integrate and return the internals (for the energy/momentum checks)."""
    c = _consts(config)
    return ReducedRun(c, _simulate(c, config.solver.rtol, config.solver.atol))


def _result(c: _Consts, run: _Run, record: bool) -> SimulationResult:
    cfg = c.config
    tapes = cfg.tapes
    events = tuple(
        TapeEvent(
            position_m=tapes.positions_m[i],
            break_strength_N=tapes.break_strength_N[i],
            t_reach_s=d["t_reach"],
            t_break_s=d["t_break"],
            peak_tension_N=d["peak"],
        )
        for i, d in enumerate(run.tapes)
    )
    broken = sum(1 for e in events if e.t_break_s is not None)
    held = [i for i, e in enumerate(events) if e.t_reach_s is not None and e.t_break_s is None]
    stagnated = bool(held)
    stag_time = None
    if stagnated:
        d = run.tapes[held[0]]
        stag_time = d["t_stop"] if d["t_stop"] is not None else d["t_reach"]
    snatch = snatch_t = closed = eq9 = None
    if run.t_stretch is not None and not stagnated:
        snatch_t, snatch = max(run.snatch_peaks, key=lambda p: p[1])
        K = c.EA / c.L
        cL = c.BA / c.L
        m_eff = run.m_eff_stretch or 0.0
        dv = run.dv_stretch or 0.0
        closed = peak_total_force_N(dv, K, cL, m_eff)
        zeta = damping_ratio(K, cL, m_eff)
        eq9 = paper_eq9_snatch_N(dv, cfg.lines.n_lines, K / cfg.lines.n_lines, m_eff, zeta)
    peak_inf, peak_inf_t = _peak_inflation(c, run)
    ts = _timeseries(c, run, "reduced") if record else xr.Dataset()
    tmax_candidates = [peak_inf] + [e.peak_tension_N or 0.0 for e in events]
    if snatch is not None:
        tmax_candidates.append(snatch)
    if record:
        tmax_candidates.append(float(np.nanmax(ts["tension_pilot_end_N"].values)))
        tmax_candidates.append(float(np.nanmax(ts["tension_pack_mouth_N"].values)))
    t_max = max(tmax_candidates)
    t_line, strain, margin, warns = strength_checks(cfg, t_max)
    summary = Summary(
        model="reduced",
        extraction_time_s=None if stagnated else run.t_stretch,
        straightening_dv_m_s=None if stagnated else run.dv_stretch,
        snatch_load_N=snatch,
        snatch_time_s=snatch_t,
        snatch_load_payload_end_N=snatch,
        snatch_load_pilot_end_N=snatch,
        snatch_closed_form_N=closed,
        snatch_paper_eq9_N=eq9,
        peak_inflation_tension_N=peak_inf,
        peak_inflation_time_s=peak_inf_t,
        stagnated=stagnated,
        stagnation_time_s=stag_time,
        tapes_total=tapes.count,
        tapes_broken=broken,
        tapes=events,
        max_tension_N=t_max,
        max_line_tension_N=t_line,
        max_line_strain=strain,
        line_strength_margin=margin,
        warnings=tuple(warns),
        extra={"release_loss_J": run.release_loss_J},
    )
    return SimulationResult(config=cfg, summary=summary, timeseries=ts)
