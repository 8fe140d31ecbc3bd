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

Every stage switch is an event located by root finding on the dense output of an adaptive
Dormand-Prince 5(4) integrator (compiled, :mod:`chuteline.models._dopri5`, on the dynamics of
:mod:`chuteline.models._reduced_kernel`), or of
``scipy.integrate.solve_ivp`` with ``solver.integrator = 'scipy'`` (the reference). The
integrated state carries the work of gravity and drag, each
dissipation, and the external impulse, so the energy and momentum budgets are exact checks.
"""

from __future__ import annotations

import math
import threading
from collections.abc import Callable
from dataclasses import dataclass, field, replace
from functools import cache, cached_property

import numpy as np
import xarray as xr

from chuteline.adequacy import advice, assess
from chuteline.config import Config
from chuteline.errors import SimulationError
from chuteline.flight import gravity_along_path_m_s2
from chuteline.line_bundle import BundleProperties
from chuteline.models import _common
from chuteline.models import _dopri5 as D
from chuteline.models import _reduced_kernel as K
from chuteline.models._reduced_kernel import Event, Stage
from chuteline.models._registry import Capabilities
from chuteline.pilot_chute import inflation_window_s
from chuteline.results import RunRecord, SimulationResult, SnatchLoads, TapeEvent, summarize, tape_outcome
from chuteline.snatch import reduced_mass_kg
from chuteline.tapes import LAW_BREAK, tape_breaks, tape_compliance_m_N, tape_law_arrays

STAGES = K.STAGES
_MAX_SEGMENTS = 20000
_MAX_DENSE = 200_000


def parameter_vector(config: Config) -> np.ndarray:
    """The plain float parameters of the compiled kernel (SI, bundle totals).

    Their order is :data:`~chuteline.models._reduced_kernel.PARAM_FIELDS`.
    """
    bundle = BundleProperties.from_config(config)
    p = np.zeros(K.N_PAR)
    p[K.P_G] = gravity_along_path_m_s2(config.flight)
    p[K.P_RHO] = config.flight.air_density_kg_m3
    p[K.P_MU] = bundle.mass_per_length_kg_m
    p[K.P_EA] = bundle.axial_stiffness_N
    p[K.P_BA] = bundle.internal_damping_Ns
    p[K.P_MPC] = config.pilot_chute.mass_kg
    p[K.P_MBODY] = config.payload.mass_kg + config.pack.mass_kg
    p[K.P_CDSPAY] = config.payload.cds_m2
    p[K.P_FT] = bundle.tangential_drag_factor_kg_m2
    _common.fill_block(p, K.P_BLOCK, config)
    return p


@dataclass(frozen=True)
class Mode:
    """A stage: its code, the extracted length held fixed (ignored in A), the tape, taut or not."""

    stage: int
    l: float
    tape: int | None = None
    taut: bool = True
    offset_N: float = 0.0  # 'wave' contact: tape load above the spring-damper's (F + sqrt(EA mu) v_rel at contact)
    pc_free: bool = False  # the line is slack at the pilot chute, which flies on its own
    c_tape: float = 0.0  # compliance 1 / k_t of the holding tape, m/N (0: rigid, or none)
    slip_N: float = 0.0  # substage A through slip tie ``tape``: the tie's resisting force, N (0: none)

    @property
    def name(self) -> str:
        return STAGES[self.stage]

    @property
    def slides(self) -> bool:
        """Substage A through slip tie ``tape`` (the line slides through the tie, resisted by ``slip_N``)."""
        return self.stage == K.A and self.tape is not None

    def __post_init__(self) -> None:
        vec = np.array(
            [float(self.stage), self.l, self.c_tape, float(self.taut), float(self.pc_free), 0.0, math.inf, self.slip_N]
        )
        object.__setattr__(self, "_vector", vec)

    def vector(self, stop: float | None = None, fb: float | None = None) -> np.ndarray:
        """The kernel's mode vector (:data:`~chuteline.models._reduced_kernel.MODE_FIELDS`), with
        substage A's stop (m) and the holding tape's break load (N) where given."""
        if stop is None and fb is None:
            return self._vector
        v = self._vector.copy()
        v[K.M_STOP] = 0.0 if stop is None else stop
        v[K.M_FB] = math.inf if fb is None else fb
        return v


@dataclass
class Segment:
    """One stage integrated from t0 to t1, with a sampler of its dense output."""

    mode: Mode
    t0: float
    t1: float
    sampler: Callable[[np.ndarray], np.ndarray]  # times -> (n, N_STATE)
    rows: tuple[int, int] | None = None  # its steps' rows in Run.dense (compiled integrator)


@dataclass
class Run:
    """Bookkeeping of one integration: segments, tape events, peaks, losses at jumps."""

    config: Config
    p: np.ndarray
    tapes: list[dict] = field(default_factory=list)
    segments: list[Segment] = field(default_factory=list)
    releases: list[tuple[float, float]] = field(default_factory=list)  # (t, J) lost at jumps
    recontacts: list[tuple[float, float]] = field(default_factory=list)  # (t, J): pilot chute meets the line again
    detachments: list[float] = field(default_factory=list)  # times the pilot chute left the line
    snatch_peaks: list[tuple[float, float]] = field(default_factory=list)
    t_stretch: float | None = None
    dv_stretch: float | None = None
    m_eff_stretch: float | None = None
    t_final: float = 0.0
    dense: np.ndarray | None = None  # the compiled integrator's steps (Segment.rows), or None

    @property
    def release_loss_J(self) -> float:
        """Energy lost at the jumps (released stretch and mass transfer at tape breaks, the pilot
        chute meeting its line again), J."""
        return sum(e for _, e in self.releases)

    def forces(self, mode: Mode, t: float, y: np.ndarray) -> np.ndarray:
        f = np.empty(K.N_FORCES)
        K.forces(t, np.ascontiguousarray(y, dtype=float), mode.vector(), self.p, f)
        return f

    @cached_property
    def tables(self) -> tuple[np.ndarray, np.ndarray, np.ndarray] | None:
        """The segments as arrays for the compiled samplers: spans (s), rows of ``dense``, mode
        vectors; None for a run of the scipy integrator."""
        if self.dense is None or not self.segments:
            return None
        seg_t = np.array([(s.t0, s.t1) for s in self.segments])
        seg_rows = np.array([s.rows for s in self.segments], dtype=np.int64)
        seg_m = np.stack([s.mode.vector() for s in self.segments])
        return seg_t, seg_rows, seg_m

    def sample_with_segments(self, times: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """State at sorted times (the later segment wins at a switch) and each time's segment (array)."""
        times = np.ascontiguousarray(times, dtype=float)
        tables = self.tables
        if tables is not None:
            out = np.empty((len(times), K.N_STATE))
            seg_of = np.empty(len(times), dtype=np.int64)
            D.sample_segments(self.dense, tables[0], tables[1], times, out, seg_of)
            return out, seg_of
        out, idx = self._sample_each(times)
        return out, np.asarray(idx, dtype=np.int64)

    def sample(self, times: np.ndarray) -> tuple[np.ndarray, list[int]]:
        """State at sorted times (the later segment wins at a switch) and each time's segment."""
        out, seg_of = self.sample_with_segments(times)
        return out, seg_of.tolist()

    def _sample_each(self, times: np.ndarray) -> tuple[np.ndarray, list[int]]:
        """:meth:`sample` through each segment's own sampler."""
        out = np.empty((len(times), K.N_STATE))
        starts = np.array([s.t0 for s in self.segments])
        idx = np.clip(np.searchsorted(starts, times, side="right") - 1, 0, len(self.segments) - 1)
        for j in np.unique(idx):
            sel = np.nonzero(idx == j)[0]
            seg = self.segments[j]
            out[sel] = seg.sampler(np.clip(times[sel], seg.t0, seg.t1))
        return out, list(idx)


@cache
def _event_spec(stage: int, taut: bool, has_tape: bool, line_out: bool) -> np.ndarray:
    """:func:`~chuteline.models._reduced_kernel.event_spec`, once per kind of stage (not to be written)."""
    return K.event_spec(stage, taut, has_tape, 1.0 if line_out else 0.0)


_SCRATCH = threading.local()


def _scratch_dense() -> np.ndarray:
    """This thread's buffer for the compiled integrator's steps (one per thread, reused by its runs)."""
    buf = getattr(_SCRATCH, "dense", None)
    if buf is None:
        buf = _SCRATCH.dense = np.empty((_MAX_DENSE, D.dense_columns(K.N_STATE)))
    return buf


class _Integrator:
    """Integrate one stage to t_end or its first terminal event (compiled DOPRI5 or scipy)."""

    def __init__(self, method: str, p: np.ndarray, rtol: float, atol: float, h_max: float):
        self.method, self.p, self.rtol, self.atol, self.h_max = method, p, rtol, atol, h_max
        if method == "dopri5":
            self.dense = _scratch_dense()  # the thread's buffer; :meth:`keep` copies the run's rows out
            self.n_dense = 0
            self.rows: tuple[int, int] | None = None  # the last segment's rows of dense
            self.hits = np.empty((K.MAX_NT, D.H_Y + K.N_STATE))

    def keep(self) -> np.ndarray | None:
        """At the end of a run: its steps copied out of the thread's buffer (None: scipy), which
        the segments' samplers then read."""
        if self.method != "dopri5":
            return None
        self.dense = self.dense[: self.n_dense].copy()
        return self.dense

    def __call__(self, mode: Mode, t0: float, t_end: float, y0: np.ndarray, stop: float, fb: float):
        """Returns (status, t_hit, y_hit, slot, nonterminal [(t, slot, y)], sampler)."""
        spec = _event_spec(mode.stage, mode.taut, mode.tape is not None, mode.l > 0.0)
        m = mode.vector(stop, fb)
        if self.method == "dopri5":
            return self._dopri5(m, t0, t_end, y0, spec)
        return self._scipy(m, t0, t_end, y0, spec)

    def _dopri5(self, m: np.ndarray, t0: float, t_end: float, y0: np.ndarray, spec: np.ndarray):
        n0 = self.n_dense
        y = np.array(y0, dtype=float)
        ctl = np.array([t0, t_end, self.rtol, self.atol, self.h_max])
        status, t_hit, slot, n1, n_hits = K.solve_stage(y, m, self.p, ctl, spec, self.dense, n0, self.hits)
        if status == D.FAILED:
            raise SimulationError(
                f"reduced model: step size underflow or too many steps at t = {t_hit:.6f} s "
                "(try solver.rtol larger, or solver.integrator = 'scipy')"
            )
        self.n_dense = n1
        self.rows = (n0, n1)

        def sampler(times: np.ndarray) -> np.ndarray:
            out = np.empty((len(times), K.N_STATE))
            D.sample_dense(self.dense[n0:n1], np.ascontiguousarray(times, dtype=float), out)
            return out

        hits = self.hits
        nts = [(float(hits[i, D.H_T]), int(hits[i, D.H_SLOT]), hits[i, D.H_Y :].copy()) for i in range(n_hits)]
        return int(status), float(t_hit), y, int(slot), nts, sampler

    def _scipy(self, m: np.ndarray, t0: float, t_end: float, y0: np.ndarray, spec: np.ndarray):
        from scipy.integrate import solve_ivp  # only this integrator needs it (~0.5 s to import)

        p = self.p
        dy = np.empty(K.N_STATE)
        g = np.empty(K.N_EV)

        def fun(t: float, y: np.ndarray) -> np.ndarray:
            K.rhs(t, np.ascontiguousarray(y), m, p, dy)
            return dy.copy()

        slots = [i for i in range(K.N_EV) if spec[D.E_ACTIVE, i]]
        terminal = spec[D.E_TERM] != 0.0
        evs = []
        for i in slots:

            def ev(t: float, y: np.ndarray, i: int = i, d: float = float(spec[D.E_DIR, i])) -> float:
                K.events(t, np.ascontiguousarray(y), m, p, g)
                # an exact zero counts on the side the event leaves from (+ for a falling event,
                # - for a rising one), as in the compiled integrator's crossing test (g1 != g0):
                # a segment that starts on its own event's zero (the pilot chute just met the line
                # and flies on) then does not stop at once, and a later true crossing is still found
                return float(g[i]) if g[i] != 0.0 else (-1e-300 if d > 0 else 1e-300)

            ev.terminal = bool(terminal[i])  # type: ignore[attr-defined]
            ev.direction = float(spec[D.E_DIR, i])  # type: ignore[attr-defined]
            evs.append(ev)
        sol = solve_ivp(
            fun,
            (t0, t_end),
            y0,
            method="DOP853",
            rtol=self.rtol,
            atol=self.atol,
            events=evs,
            dense_output=True,
            max_step=self.h_max,
        )
        if sol.status < 0:
            raise SimulationError(f"reduced model integration failed at t = {t0:.6f} s: {sol.message}")
        nts = []
        t_hit, y_hit, slot = float(sol.t[-1]), sol.y[:, -1], -1
        for j, i in enumerate(slots):
            if terminal[i] and len(sol.t_events[j]):
                t_hit, y_hit, slot = float(sol.t_events[j][-1]), sol.y_events[j][-1], i
        for j, i in enumerate(slots):
            if not terminal[i]:
                nts += [
                    (float(te), i, np.asarray(ye)) for te, ye in zip(sol.t_events[j], sol.y_events[j], strict=False)
                ]
        nts.sort(key=lambda e: e[0])
        dense = sol.sol

        def sampler(times: np.ndarray) -> np.ndarray:
            return np.asarray(dense(times)).T.reshape(len(times), K.N_STATE)

        return (1 if slot >= 0 else 0), t_hit, np.ascontiguousarray(y_hit, dtype=float), slot, nts, sampler


#: The stage machine: (stage, terminal event) -> (the handler of :class:`_Deployment`, the stages it leads to).
TRANSITIONS: dict[tuple[Stage, Event], tuple[str, str]] = {
    (Stage.A, Event.REACH): (
        "_reach", "B (a tape), S (full length); a tape overloaded at contact gives way; A (a slip tie lets go)",
    ),
    (Stage.A, Event.HALT): ("_halt", "stick or slack; B (a slip tie the line slides through grips again)"),
    (Stage.STICK, Event.SLIDE): ("_pay_out", "A"),
    (Stage.STICK, Event.UNLOAD): ("_go_slack", "slack"),
    (Stage.SLACK, Event.CONTACT): ("_pay_out", "A"),
    (Stage.B, Event.SLACKEN): ("_slacken", "B slack"),
    (Stage.S, Event.SLACKEN): ("_slacken", "S slack"),
    (Stage.B, Event.CONTACT): ("_recontact", "B taut (or its tape breaks at contact)"),
    (Stage.S, Event.CONTACT): ("_recontact", "S taut"),
    (Stage.B, Event.BREAK): ("_break", "A, stick, slack, the next B, or S; A through a slip tie"),
    **{(st, Event.PILOT): ("_pilot", "the same stage, the pilot chute free or riding again") for st in Stage},
}


class _Deployment:
    """One integration of the reduced model: the stage machine of :data:`TRANSITIONS` and its bookkeeping."""

    def __init__(self, config: Config):
        self.config = config
        self.tapes = tapes = config.tapes
        self.p = p = parameter_vector(config)
        self.run = Run(
            config=config,
            p=p,
            tapes=[
                {"t_reach": None, "t_break": None, "peak": None, "t_stop": None, "t_release": None}
                for _ in tapes.positions_m
            ],
        )
        self.L, self.mu, self.EA = p[K.P_L], p[K.P_MU], p[K.P_EA]
        h_max = min(p[K.P_SIGMA] / 4.0, 0.02)
        self.integ = _Integrator(config.solver.integrator, p, config.solver.rtol, config.solver.atol, h_max)
        self.tape_next = 0
        self.free = False  # the pilot chute has left the line (slack at the pilot-chute end)
        self.law, self.slip_m = tape_law_arrays(tapes)
        # a slip tie is rigid while it holds (the stretch at break belongs to the break law)
        self.compliance = [
            tape_compliance_m_N(tapes.break_strength_N[i], tapes.stretch_m(i)) if self.law[i] == LAW_BREAK else 0.0
            for i in range(tapes.count)
        ]
        contact = config.reduced.tape_contact
        self.z_wave = math.sqrt(self.EA * self.mu) if contact in ("impedance", "wave") else 0.0
        self.wave_contact = contact == "wave"
        self.elastic_release = config.reduced.release == "elastic"
        self.returned = config.reduced.release_energy_returned
        self._f = np.empty(K.N_FORCES)

    # ------------------------------------------------------------ helpers

    def mode(self, stage: int, l: float, tape: int | None = None, taut: bool = True, slip_N: float = 0.0) -> Mode:
        """A stage with the pilot chute as it is now and the holding tape's compliance."""
        c_tape = self.compliance[tape] if (stage == K.B and tape is not None) else 0.0
        return Mode(stage, l, tape, taut, pc_free=self.free, c_tape=c_tape, slip_N=slip_N)

    def stop_of(self, mode: Mode) -> float:
        """Where substage A stops: the next tape or L, or the release point of the slip tie the line
        slides through; other stages: their held length, m."""
        if mode.stage != K.A:
            return mode.l
        if mode.slides:
            return self.release_at(mode.tape)
        return self.next_stop()

    def release_at(self, i: int) -> float:
        """The extracted length at which slip tie i lets go, p_i + slip length, m."""
        return self.tapes.positions_m[i] + float(self.slip_m[i])

    def m_d(self, l: float) -> float:
        """Mass of the drogue side: the extracted line, with the pilot chute while attached, kg."""
        return (0.0 if self.free else self.p[K.P_MPC]) + self.mu * l

    def m_p(self, l: float) -> float:
        """Mass of the payload side: payload, pack and the stowed line, kg."""
        return self.p[K.P_MBODY] + self.mu * (self.L - l)

    def next_stop(self) -> float:
        """The next tape's position, or the line length, m."""
        tapes = self.tapes
        return tapes.positions_m[self.tape_next] if self.tape_next < tapes.count else self.L

    def forces(self, mode: Mode, t: float, y: np.ndarray) -> np.ndarray:
        """The forces layout of ``mode`` at (t, y), in a buffer the next call overwrites."""
        K.forces(t, y if y.flags.c_contiguous else np.ascontiguousarray(y), mode.vector(), self.p, self._f)
        return self._f

    def zero_vrel_mode(self, l: float, t: float, y: np.ndarray, allow_slide: bool) -> Mode:
        """No relative motion at sep = l, no tape holding: slide (A), slack or stick, by T_c."""
        tc = self.forces(self.mode(K.STICK, l), t, y)[K.F_TC]
        if allow_slide and tc >= K.friction(l, self.p):
            return self.mode(K.A, l)
        if tc < 0 and l > 0:
            return self.mode(K.SLACK, l)
        return self.mode(K.STICK, l)

    def transfer(self, y: np.ndarray, l_old: float, l_new: float, t: float) -> np.ndarray:
        """Line l_new - l_old joins the drogue side, inelastically (momentum conserved)."""
        dm = self.mu * (l_new - l_old)
        if dm <= 0:
            return y
        y = y.copy()
        md = self.m_d(l_old)
        v_rel = y[K.VP] - y[K.VD]
        self.run.releases.append((t, 0.5 * dm * md / (md + dm) * v_rel * v_rel))
        y[K.VD] = (md * y[K.VD] + dm * y[K.VP]) / (md + dm)
        return y

    def enter_held(self, l_new: float, t: float, y: np.ndarray) -> Mode:
        """Enter B (the next tape at l_new) or S (l_new = L), taut."""
        run, tapes = self.run, self.tapes
        if self.tape_next < tapes.count and l_new == tapes.positions_m[self.tape_next]:
            m = self.mode(K.B, l_new, tape=self.tape_next)
            run.tapes[self.tape_next]["t_reach"] = t
            run.tapes[self.tape_next]["peak"] = self.forces(m, t, y)[K.F_TB]
            return m
        run.t_stretch = t
        run.dv_stretch = float(y[K.VP] - y[K.VD])
        run.m_eff_stretch = reduced_mass_kg(self.m_p(self.L), self.p[K.P_MPC] + self.mu * self.L)
        m = self.mode(K.S, self.L)
        run.snatch_peaks.append((t, float(self.forces(m, t, y)[K.F_TB])))
        return m

    # ------------------------------------------------------------ tape breaks

    def give_way(self, i: int, l_held: float, t: float, y: np.ndarray, offset: float = 0.0) -> tuple[Mode, np.ndarray]:
        """The load on tape i, holding the line at l_held, reached its strength at t.

        A break tape breaks (:meth:`after_break`). A slip tie lets the line slide: its stored
        stretch pays out at once as at a break, and the line slides on through the tie, which
        resists with its strength, until the extracted length reaches its release point
        p_i + slip length (:meth:`release_tie`); a stretch that reaches the release point already
        releases it at once, exactly as a break does (slip length 0: a break).
        """
        if self.law[i] == LAW_BREAK:
            return self.after_break(i, t, y, offset)
        rec = self.run.tapes[i]
        t_slide = rec["t_break"]
        rec["t_stop"] = None  # a stagnation at this tie begins after its last grip
        if y[K.XP] - y[K.XD] >= self.release_at(i):
            m, y = self.after_break(i, t, y, offset, l_held=l_held)
            rec["t_release"] = t
        else:
            m, y = self.after_break(i, t, y, offset, l_held=l_held, slide_to=self.release_at(i))
        if t_slide is not None:  # the record keeps the first slide start
            rec["t_break"] = t_slide
        return m, y

    def after_break(
        self, i: int, t: float, y: np.ndarray, offset: float = 0.0, l_held: float | None = None,
        slide_to: float | None = None,
    ) -> tuple[Mode, np.ndarray]:  # fmt: skip
        """Tape i breaks at t (or slip tie i, holding at l_held, slides up to ``slide_to``); release
        of the stored stretch (``reduced.release``); the next stage."""
        run, p = self.run, self.p
        l_i = self.tapes.positions_m[i] if l_held is None else l_held
        sep = y[K.XP] - y[K.XD]
        run.tapes[i]["t_break"] = t
        t_now = self.forces(self.mode(K.B, l_i, i), t, y)[K.F_TB] + offset
        run.tapes[i]["peak"] = max(run.tapes[i]["peak"] or 0.0, float(t_now))
        # elastic energy of the line (l_i) and of the tape in series: 0.5 K (sep - l_i)^2; the
        # tape's share T^2 / (2 k_t) is lost with it, only the line's is released
        k_held = K.spring_N_m(l_i, self.compliance[i], p)
        e_el = 0.5 * k_held * max(0.0, sep - l_i) ** 2
        e_tape = e_el * k_held * self.compliance[i]
        e_el -= e_tape
        self.tape_next = i + 1
        stop = self.next_stop() if slide_to is None else slide_to
        l_new = min(max(sep, l_i), stop)
        y = self.transfer(y, l_i, l_new, t)
        c_next = self.compliance[self.tape_next] if self.tape_next < self.tapes.count else 0.0
        e_el_new = 0.5 * K.spring_N_m(l_new, c_next, p) * max(0.0, sep - l_new) ** 2 if l_new >= stop else 0.0
        e_out = e_el - e_el_new
        if self.elastic_release and e_out > 0:
            y, e_keep = self.return_stretch(y, e_out, l_i, l_new)
            e_out -= e_keep
        run.releases.append((t, e_out + e_tape))
        if slide_to is not None:  # sep < slide_to: the line slides through the tie, or it grips again
            if y[K.VP] - y[K.VD] > 0:
                return self.mode(K.A, l_new, tape=i, slip_N=self.tapes.break_strength_N[i]), y
            return self.mode(K.B, l_new, tape=i), y
        if l_new >= stop:
            return self.enter_held(stop, t, y), y
        if y[K.VP] - y[K.VD] > 0:
            return self.mode(K.A, l_new), y
        return self.zero_vrel_mode(l_new, t, y, allow_slide=False), y

    def release_tie(self, mode: Mode, t: float, y: np.ndarray) -> tuple[Mode, np.ndarray]:
        """The line sliding through slip tie ``mode.tape`` reached its release point: the tie lets go."""
        assert mode.tape is not None
        at = self.release_at(mode.tape)
        self.run.tapes[mode.tape]["t_release"] = t
        y = y.copy()
        y[K.XP] = y[K.XD] + at  # remove the root-finding residual
        if at >= self.next_stop():  # the release point is the next tape's position
            return self.settle(self.enter_held(self.next_stop(), t, y), t, y)
        return self.mode(K.A, at), y

    def return_stretch(self, y: np.ndarray, e_out: float, l_i: float, l_new: float) -> tuple[np.ndarray, float]:
        """``reduced.release = 'elastic'``: the stored energy less the friction work of paying the
        stretch out returns to the relative motion: an internal impulse J pushes the bodies apart
        (momentum conserved). Returns the new state and the energy returned, J."""
        e_keep = self.returned * max(0.0, e_out - K.friction(l_i, self.p) * (l_new - l_i))
        mp, md = self.m_p(l_new), self.m_d(l_new)
        mr = reduced_mass_kg(mp, md)
        v_rel = float(y[K.VP] - y[K.VD])
        jimp = mr * (math.sqrt(v_rel * v_rel + 2.0 * e_keep / mr) - v_rel)
        y = y.copy()
        y[K.VP] += jimp / mp
        y[K.VD] -= jimp / md
        return y, e_keep

    def contact_extra(self, m: Mode, y: np.ndarray, sliding: bool) -> float:
        """Load on a tape at contact beyond the spring-damper's own jump c v_rel, N.

        'damper': none. 'impedance' and 'wave': the impact of a line with mass stopped at the
        tape, sqrt(EA mu) v_rel (textbook wave impedance), plus the pack friction when the line
        was sliding out of the mouth.
        """
        if self.z_wave == 0.0:
            return 0.0
        v_rel = max(0.0, float(y[K.VP] - y[K.VD]))
        return self.z_wave * v_rel + (K.friction(m.l, self.p) if sliding else 0.0)

    def settle(self, m: Mode, t: float, y: np.ndarray, sliding: bool = True) -> tuple[Mode, np.ndarray]:
        """A tape overloaded at contact (the contact load >= F_break) breaks at once, maybe in a cascade."""
        tapes = self.tapes
        for _ in range(2 * tapes.count + 4):
            if m.stage == K.B and m.taut and m.tape is not None:
                extra = self.contact_extra(m, y, sliding)
                load = float(self.forces(m, t, y)[K.F_TB]) + extra
                self.run.tapes[m.tape]["peak"] = max(self.run.tapes[m.tape]["peak"] or 0.0, load)
                if tape_breaks(load, tapes.break_strength_N[m.tape]):
                    m, y = self.give_way(m.tape, m.l, t, y)
                    sliding = True
                    continue
                if self.wave_contact:
                    m = replace(m, offset_N=extra)
            return m, y
        raise SimulationError("tape breaks did not settle at one instant (check tapes.break_strength_N)")

    # ------------------------------------------------------------ transitions (TRANSITIONS)

    def switch(self, mode: Mode, event: int, t: float, y: np.ndarray) -> tuple[Mode, np.ndarray]:
        """The stage after terminal ``event`` of ``mode``, by :data:`TRANSITIONS`."""
        handler, _ = TRANSITIONS[(mode.stage, event)]  # IntEnum keys: a plain int finds its member
        return getattr(self, handler)(mode, t, y)

    def _reach(self, mode: Mode, t: float, y: np.ndarray) -> tuple[Mode, np.ndarray]:
        """A reached the next tape or the full length (or the release point of the slip tie it slides through)."""
        if mode.slides:
            return self.release_tie(mode, t, y)
        y = y.copy()
        y[K.XP] = y[K.XD] + self.next_stop()  # remove the root-finding residual
        return self.settle(self.enter_held(self.next_stop(), t, y), t, y)

    def _halt(self, mode: Mode, t: float, y: np.ndarray) -> tuple[Mode, np.ndarray]:
        """The payout stopped (v_rel = 0) between tapes; through a slip tie: the tie grips again (B)."""
        if mode.slides:
            return self.mode(K.B, y[K.XP] - y[K.XD], tape=mode.tape), y
        return self.zero_vrel_mode(y[K.XP] - y[K.XD], t, y, allow_slide=False), y

    def _pay_out(self, mode: Mode, t: float, y: np.ndarray) -> tuple[Mode, np.ndarray]:
        """The pull overcomes the pack friction, or the slack line is taut again: payout (A)."""
        return self.mode(K.A, mode.l), y

    def _go_slack(self, mode: Mode, t: float, y: np.ndarray) -> tuple[Mode, np.ndarray]:
        """The pull needed to keep the bodies together is compressive: slack."""
        return self.mode(K.SLACK, mode.l), y

    def _slacken(self, mode: Mode, t: float, y: np.ndarray) -> tuple[Mode, np.ndarray]:
        """The held line went slack (sep = l from above)."""
        return self.mode(mode.stage, mode.l, mode.tape, taut=False), y

    def _break(self, mode: Mode, t: float, y: np.ndarray) -> tuple[Mode, np.ndarray]:
        """The holding tape reached its break strength."""
        assert mode.tape is not None
        m2, y2 = self.give_way(mode.tape, mode.l, t, y, mode.offset_N)
        return self.settle(m2, t, y2)

    def _recontact(self, mode: Mode, t: float, y: np.ndarray) -> tuple[Mode, np.ndarray]:
        """The slack held line is taut again (sep = l from below)."""
        m = self.mode(mode.stage, mode.l, mode.tape, taut=True)
        if m.stage == K.S:
            self.run.snatch_peaks.append((t, float(self.forces(m, t, y)[K.F_TB])))
        return self.settle(m, t, y, sliding=False)

    def _pilot(self, mode: Mode, t: float, y: np.ndarray) -> tuple[Mode, np.ndarray]:
        """The pilot-chute end of the line goes slack, or its slack closes.

        Going slack: T_top reached 0 from above; the pilot chute flies on alone. Closing: the
        pilot chute meets the taut line again (x_c = x_d); the tension-only, inextensible link
        makes it a perfectly inelastic impact (momentum kept, 0.5 M_r (v_c - v_d)^2 lost), after
        which the pilot chute rides with the line again unless the line's pull would be
        compressive at once.
        """
        run = self.run
        if not self.free:
            self.free = True
            run.detachments.append(t)
            return replace(mode, pc_free=True), y
        y = y.copy()
        ml, mc = self.mu * K.extracted(y, mode.stage, mode.l), self.p[K.P_MPC]
        dv = y[K.VC] - y[K.VD]
        loss = 0.5 * mc * ml / (mc + ml) * dv * dv
        run.releases.append((t, loss))
        run.recontacts.append((t, loss))
        y[K.VD] = y[K.VC] = (mc * y[K.VC] + ml * y[K.VD]) / (mc + ml)
        y[K.XC] = y[K.XD]
        attached = replace(mode, pc_free=False)
        if self.forces(attached, t, y)[K.F_TTOP] >= 0.0:
            self.free = False
            return attached, y
        return mode, y

    def check_pilot(self, mode: Mode, t: float, y: np.ndarray) -> tuple[Mode, np.ndarray]:
        """At the start of a stage: an attached pilot chute whose line would push it (T_top < 0,
        after a jump of the line force) leaves the line; an attached one rides with the line."""
        if not mode.pc_free:
            y = y.copy()
            y[K.XC], y[K.VC] = y[K.XD], y[K.VD]
            line_kg = self.mu * K.extracted(y, mode.stage, mode.l)
            long_enough = line_kg >= K.MIN_FREE_LINE_MASS_FRACTION * self.p[K.P_MPC]
            if long_enough and self.forces(mode, t, y)[K.F_TTOP] < 0.0:
                self.free = True
                self.run.detachments.append(t)
                return replace(mode, pc_free=True), y
        return mode, y

    # ------------------------------------------------------------ the loop

    def record(self, mode: Mode, hits: list[tuple[float, int, np.ndarray]]) -> None:
        """Book a segment's non-terminal events: tension maxima (PEAK) and a held line's stop (STOP)."""
        run = self.run
        for te, i, ye in hits:
            if i == Event.PEAK:
                tm = float(self.forces(mode, te, ye)[K.F_TB])
                if mode.stage == K.S:
                    run.snatch_peaks.append((te, tm))
                elif mode.tape is not None:
                    run.tapes[mode.tape]["peak"] = max(run.tapes[mode.tape]["peak"] or 0.0, tm + mode.offset_N)
            elif i == Event.STOP and mode.tape is not None and run.tapes[mode.tape]["t_stop"] is None:
                run.tapes[mode.tape]["t_stop"] = te

    def integrate(self) -> Run:
        """Integrate through all stages to ``solver.t_end_s``."""
        cfg, run = self.config, self.run
        l0 = cfg.flight.initial_extracted_length_m
        y = np.zeros(K.N_STATE)
        y[K.XP], y[K.VP], y[K.XD], y[K.VD] = l0, cfg.flight.v0_m_s, 0.0, cfg.flight.v0_m_s
        y[K.XC], y[K.VC] = y[K.XD], y[K.VD]
        t, t_end = 0.0, cfg.solver.t_end_s
        mode = self.zero_vrel_mode(l0, t, y, allow_slide=True)
        for _ in range(_MAX_SEGMENTS):
            if t >= t_end:
                break
            mode, y = self.check_pilot(mode, t, y)
            fb = self.tapes.break_strength_N[mode.tape] - mode.offset_N if mode.tape is not None else math.inf
            stop = self.stop_of(mode)
            status, t1, y1, slot, hits, sampler = self.integ(mode, t, t_end, y, stop, fb)
            run.segments.append(Segment(mode, t, t1, sampler, getattr(self.integ, "rows", None)))
            self.record(mode, hits)
            t, y = t1, y1
            if status == 0:
                break
            mode, y = self.switch(mode, slot, t, y)
        else:
            raise SimulationError(
                f"more than {_MAX_SEGMENTS} stage switches before solver.t_end_s: the run chatters "
                "(check pack.friction_N and the tapes)"
            )
        run.t_final = t
        run.dense = self.integ.keep()
        return run


def integrate(config: Config) -> Run:
    """Integrate the reduced model through all its stages to ``solver.t_end_s``."""
    return _Deployment(config).integrate()


# ---------------------------------------------------------------------- outputs

_UNITS = _common.timeseries_units()
_STAGE_ATTRS = {
    "units": "1",
    "long_name": "stage of the reduced model",
    "flag_values": list(range(len(STAGES))),
    "flag_meanings": " ".join(STAGES),
}


def sample_run(run: Run, times: np.ndarray) -> dict[str, np.ndarray]:
    """The time-series variables of :data:`_UNITS` (and ``stage``) at sorted times."""
    times = np.ascontiguousarray(times, dtype=float)
    ys, seg_of = run.sample_with_segments(times)
    aux = np.empty((len(times), K.N_FORCES + 2))
    seg_m = run.tables[2] if run.tables is not None else np.stack([s.mode.vector() for s in run.segments])
    K.forces_segments(times, ys, seg_of, seg_m, run.p, aux)
    stage = seg_m[seg_of, K.M_STAGE].astype(np.int8)
    # with no line out the pilot chute rests on the pack: a compressive force between them (a
    # payload braked harder than the pilot chute pushes it) is contact, not line tension
    out_m = aux[:, K.N_FORCES + 1]
    for col in (K.F_TTOP, K.F_TMOUTH):
        aux[:, col] = np.where((out_m <= 0.0) & (aux[:, col] < 0.0), 0.0, aux[:, col])
    return {
        "payload_along_path_m": ys[:, K.XP],
        "payload_v_along_path_m_s": ys[:, K.VP],
        "pilot_chute_along_path_m": ys[:, K.XC],
        "pilot_chute_v_along_path_m_s": ys[:, K.VC],
        "extracted_length_m": aux[:, K.N_FORCES + 1],
        "tension_pilot_end_N": aux[:, K.F_TTOP],
        "tension_pack_mouth_N": aux[:, K.F_TMOUTH],
        "cds_m2": aux[:, K.N_FORCES],
        "stage": stage,
    }


def _timeseries(run: Run) -> xr.Dataset:
    cfg = run.config
    dt = cfg.solver.output_dt_s
    times = np.arange(0.0, cfg.solver.t_end_s + 0.5 * dt, dt)
    times = times[times <= cfg.solver.t_end_s]
    data = sample_run(run, times)
    variables = {k: ("time", data[k], {"units": unit, "long_name": name}) for k, (unit, name) in _UNITS.items()}
    variables["stage"] = ("time", data["stage"], _STAGE_ATTRS)
    # one construction (one alignment of all variables), not one per variable
    return xr.Dataset(
        variables,
        coords={"time": ("time", times, {"units": "s", "long_name": "time"})},
        attrs={"model": "reduced", "title": "chuteline reduced two-body model"},
    )


@cache
def _empty_template() -> xr.Dataset:
    return xr.Dataset()


def _empty_dataset() -> xr.Dataset:
    """An empty time series (a summary-only run): a copy of one template, ~10 times cheaper than a new Dataset."""
    return _empty_template().copy()


def _peak_inflation(run: Run) -> tuple[float, float]:
    """The pilot chute's own inflation peak: the largest pilot-chute-end tension, N, and its time.

    Sought in the inflation window [0, t_f + 3 sigma] up to the first tape's reach: from then on
    the tension at the pilot-chute end is the tape's load (its peak is in its TapeEvent), as in
    the lumped model. On a 0.2 ms grid plus the left limit of every stage switch in the window,
    then refined on a grid 100 times finer around the best point.
    """
    cfg = run.config
    _, w1 = inflation_window_s(cfg.pilot_chute, run.p[K.P_TF])
    reach = [d["t_reach"] for d in run.tapes if d["t_reach"] is not None]
    w1 = min([w1, run.t_final, *reach])
    grid = np.linspace(0.0, w1, max(int(w1 / 2e-4), 2) + 1)
    switches = np.array([sg.t1 - 1e-12 for sg in run.segments if 0.0 < sg.t1 <= w1])
    cand = np.unique(np.concatenate([grid, switches]))
    tt = sample_run(run, cand)["tension_pilot_end_N"]
    i = int(np.argmax(tt))
    lo, hi = cand[max(i - 1, 0)], cand[min(i + 1, len(cand) - 1)]
    fine = np.linspace(lo, hi, 201)
    tf = sample_run(run, fine)["tension_pilot_end_N"]
    j = int(np.argmax(tf))
    if tf[j] > tt[i]:
        return float(tf[j]), float(fine[j])
    return float(tt[i]), float(cand[i])


def tie_work_J(run: Run, t: float) -> float:
    """Work of the slip ties on the line sliding through them up to time t, J (>= 0).

    While the line slides through slip tie k (substage A, :attr:`Mode.slides`) the tie resists
    with its strength F_k, so each such stage dissipates F_k (l(t1) - l(t0)) with l = sep the
    extracted length; summed over the stages that began before t, the last one up to t.
    """
    work = 0.0
    for seg in run.segments:
        if not seg.mode.slides or seg.t0 >= t:
            continue
        ys = seg.sampler(np.array([seg.t0, min(t, seg.t1)]))
        sep = ys[:, K.XP] - ys[:, K.XD]
        work += seg.mode.slip_N * float(sep[1] - sep[0])
    return work


def energy_budget(run: Run, t: float) -> dict[str, float]:
    """Energy (J) and momentum (kg m/s) terms at time t.

    kinetic + elastic + friction + pickup + damping + release + tie = initial kinetic + work of
    gravity + work of drag (negative); momentum = initial momentum + external impulse. ``tie_J``
    is the slip ties' dissipation (:func:`tie_work_J`; 0 without slip ties).
    """
    (y,), (j,) = run.sample(np.array([t]))
    mode = run.segments[j].mode
    p = run.p
    sep = y[K.XP] - y[K.XD]
    l = K.extracted(y, mode.stage, mode.l)
    ml, mc = p[K.P_MU] * l, p[K.P_MPC]
    mp = p[K.P_MBODY] + p[K.P_MU] * (p[K.P_L] - l)
    taut = mode.stage in (K.B, K.S) and mode.taut and sep > l
    release = sum(e for te, e in run.releases if te <= t)
    return {
        "kinetic_J": float(0.5 * mp * y[K.VP] ** 2 + 0.5 * ml * y[K.VD] ** 2 + 0.5 * mc * y[K.VC] ** 2),
        "elastic_J": float(0.5 * K.spring_N_m(l, mode.c_tape, p) * (sep - l) ** 2) if taut else 0.0,
        "friction_J": float(y[K.DF]),
        "pickup_J": float(y[K.DP]),
        "damping_J": float(y[K.DD]),
        "release_J": float(release),
        "tie_J": tie_work_J(run, t),
        "work_gravity_J": float(y[K.WG]),
        "work_drag_J": float(y[K.WD]),
        "momentum_kg_m_s": float(mp * y[K.VP] + ml * y[K.VD] + mc * y[K.VC]),
        "external_impulse_N_s": float(y[K.IE]),
    }


def simulate_reduced(config: Config, *, record: bool = True) -> SimulationResult:
    """Run the reduced two-body model of MODEL.md section 4.

    Parameters
    ----------
    config
        The resolved parameters.
    record
        If False, skip the output time series (faster; the summary is the same, except that
        ``max_tension_N`` then comes from the events and peaks alone).

    Returns
    -------
    SimulationResult
        Summary (events, snatch, strength checks) and the time series (dim ``time``).
    """
    return result_from_run(integrate(config), record=record)


def _tape_events(run: Run) -> tuple[TapeEvent, ...]:
    """The tie records of a run: reach, give way (a break, or a slip tie's first slide), release, peak."""
    items = run.config.tapes.items
    return tuple(
        TapeEvent(
            position_m=item.position_m,
            break_strength_N=item.strength_N,
            t_reach_s=d["t_reach"],
            t_break_s=d["t_break"],
            peak_tension_N=None if d["peak"] is None else float(d["peak"]),
            law=item.law,
            t_release_s=d["t_release"],
        )
        for item, d in zip(items, run.tapes, strict=True)
    )


def _snatch(run: Run) -> SnatchLoads:
    """The snatch peak after line stretch: the largest bundle tension, its time, and each end's."""
    snatch_t, snatch = max(run.snatch_peaks, key=lambda q: q[1])
    # the pilot-chute end feels the spring minus the force that accelerates the extracted line
    # (sought over twice the rise time of the spring's peak, on 2001 points)
    t_after = np.linspace(run.t_stretch, min(run.t_final, snatch_t + (snatch_t - run.t_stretch) + 1e-3), 2001)
    snatch_pilot = float(np.max(sample_run(run, t_after)["tension_pilot_end_N"]))
    return SnatchLoads(load_N=snatch, time_s=snatch_t, payload_end_N=snatch, pilot_end_N=snatch_pilot)


def _extra(run: Run) -> dict:
    """The summary's model-specific values: the energy lost at jumps, the stage count, and with
    slip ties the energy they dissipated (J)."""
    extra = {"release_loss_J": run.release_loss_J, "stages": len(run.segments)}
    if any(rec.law == "slip" for rec in run.config.tapes.items):
        extra["tie_loss_J"] = tie_work_J(run, run.t_final)
    return extra


def result_from_run(run: Run, record: bool = True) -> SimulationResult:
    """Summary (:func:`chuteline.results.summarize` of the run's record, with the adequacy
    assessment) and time series of an integrated run."""
    cfg = run.config
    events = _tape_events(run)
    snatch = _snatch(run) if run.t_stretch is not None and tape_outcome(events)[1] is None else None
    peak_inf, peak_inf_t = _peak_inflation(run)
    ts = _timeseries(run) if record else _empty_dataset()
    candidates = [peak_inf] + [e.peak_tension_N or 0.0 for e in events]
    if snatch is not None:
        candidates.append(snatch.load_N)
    if record:
        candidates.append(float(np.nanmax(ts["tension_pilot_end_N"].values)))
        candidates.append(float(np.nanmax(ts["tension_pack_mouth_N"].values)))
    record_ = RunRecord(
        model="reduced",
        tapes=events,
        tape_stop_s=tuple(d["t_stop"] for d in run.tapes),
        t_stretch_s=run.t_stretch,
        dv_stretch_m_s=run.dv_stretch,
        m_eff_stretch_kg=run.m_eff_stretch,
        snatch=snatch,
        peak_inflation_N=peak_inf,
        peak_inflation_time_s=peak_inf_t,
        max_tension_N=max(candidates),
        extra=_extra(run),
    )
    summary = summarize(cfg, record_)
    adequacy = assess(cfg, summary)
    summary = replace(
        summary,
        warnings=summary.warnings + tuple(advice(adequacy)),
        extra={**summary.extra, "adequacy": adequacy.to_dict()},
    )
    return SimulationResult(config=cfg, summary=summary, timeseries=ts, solution=ReducedSolution(run))


class ReducedSolution:
    """The reduced model's continuous solution (its dense output through every stage), as
    :attr:`chuteline.results.SimulationResult.solution` gives it.

    ``solution(times)`` returns the time series of :func:`sample_run` at sorted times (s), exact
    between output steps; ``switch_times_s`` are the ends of the stages (where the state may
    jump; a time on a switch takes the later stage), ``t_final_s`` where the integration ended.
    """

    exact = True

    def __init__(self, run: Run) -> None:
        self.run = run
        self.t_final_s = run.t_final
        self.switch_times_s = np.array([s.t1 for s in run.segments])

    def __call__(self, times_s: np.ndarray) -> dict[str, np.ndarray]:
        return sample_run(self.run, np.asarray(times_s, dtype=float))


class ReducedModel:
    """The reduced two-body model as a :class:`chuteline.models.Model` (registered as ``"reduced"``)."""

    name = "reduced"
    capabilities = Capabilities(has_field=False, summary_only=True, dense_output=True, tape_laws=("break", "slip"))

    def simulate(self, config: Config, *, record: bool = True) -> SimulationResult:
        """:func:`simulate_reduced`."""
        return simulate_reduced(config, record=record)
