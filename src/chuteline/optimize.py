"""Design search: tape positions (and strength) with the lowest straightening tension, robustly.

Minimise the peak straightening tension (the snatch load, N: the largest bundle tension on the
line at and after line stretch) over the positions of N tapes (and optionally their common break
strength) subject to

- full extraction: every tape breaks and the line stretches (a stagnated design is infeasible);
- a minimum spacing between neighbouring tapes and to the line's ends (the paper: >= 2 m);
- robustness: full extraction with probability >= ``robust.probability`` under stated
  parameter tolerances, a Monte Carlo of the winner on the solver;
- optionally the paper's design band: strength within a fraction of F_crit (50-80 %).

Parametrisation. With slack S = (hi - lo) - (N - 1) d_min and sorted u in [0, 1]^N,
p_k = lo + S u_(k) + (k - 1) d_min: every candidate meets the spacing and lies in [lo, hi].

Search (``search_model``). ``scipy.optimize.differential_evolution``, vectorised: each
generation is evaluated at once. Every candidate is first run on the reduced model (a few ms):
its stagnation verdict decides feasibility (infeasible: a penalty above any load) and its
exact event times (tape reach / break, line stretch t_x) are what the surrogate needs.

- ``surrogate`` (default): the objective is the surrogate's peak bundle tension over
  s in [0, 1] (``N_S`` points) and t in [t_x - window_s[0], t_x + window_s[1]] (``N_T``
  points; t_x the reduced model's line-stretch time; default 50 ms before to 100 ms after,
  where the lumped solver's snatch falls: 0-40 ms after the reduced t_x on the paper's line).
  One batched network call per generation for all feasible candidates. The surrogate is
  trained on the tape layouts of one base configuration: the search bounds are kept inside
  its trained range (tape count, positions, spacing, strengths: the model's JSON), and a spec
  that asks for more is refused with a one-line error.
- ``reduced``: the objective is the reduced model's snatch load.

The evenly spaced layout at the base's strength (G1, ``evenly_spaced_positions_m``) is in
the initial population, so the result is never worse than G1 on the search model.

Verification. The ``verify_top`` best distinct candidates of the search and G1 are run on
``verify_model`` (the lumped solver by default); the winner is the one with the lowest
verified snatch load among those that extract fully on the solver. Distinct means at least
``verify_min_distance_m`` RMS tape displacement (or 10 % in strength) from every candidate
already chosen, so that one surrogate minimum, where the search may exploit the surrogate's
error, does not fill the whole verification list.

Robustness. A Monte Carlo of the winner on ``robust.model`` (default: ``verify_model``):
``robust.tolerances`` drawn as in a sweep spec plus an independent +-``strength_scatter``
factor on each tape's strength; the same draws (seed) for every strength tried (common random
numbers, so the estimated probability is monotone in the strength). If the winner falls short
of ``robust.probability`` and the strength is a design variable, the strength is bisected
between the lowest allowed strength (which must pass) and the winner's (which failed), keeping
the winner's positions, down to ``robust.strength_tol_N``: the final design is the strength
closest to the winner's (the search's optimum) that passed. The probability is reported
with its binomial 95 % (Wilson score) interval and the number of samples; ``robust.criterion``
says what must reach the target: the estimate (default) or the interval's lower bound.

F_crit (``fcrit_band``): the reduced model's critical strength of the evenly spaced layout (all
tapes break below it), by bisection; the band is intersected with ``strength_N`` (or with the
surrogate's trained strengths). F_crit of the final layout is reported too.
"""

from __future__ import annotations

import json
import math
import time
from collections.abc import Callable
from dataclasses import dataclass, fields, is_dataclass
from pathlib import Path
from typing import Any

import numpy as np
import yaml
from pydantic import BaseModel, Field, ValidationError, model_validator
from scipy.optimize import differential_evolution

from chuteline._base import SpecBase
from chuteline.config import Config, apply_overrides, derive, load_raw, validated
from chuteline.errors import ChutelineError, ConfigError, validation_message
from chuteline.io import atomic_path, atomic_write
from chuteline.models import check_model_name
from chuteline.results import finite_json
from chuteline.tapes import evenly_spaced_positions_m

_PENALTY_N = 1e7  # objective of an infeasible (stagnated) design, above any feasible snatch load
SEARCH_MODELS = ("surrogate", "reduced")
#: Points of the surrogate's objective grid per candidate: times in the window, arc lengths in [0, 1].
N_T, N_S = 61, 33
#: Largest number of (t, s) points in one network call (memory bound; larger batches are split).
_MAX_BATCH = 262_144


class Robust(SpecBase):
    """The Monte Carlo robustness check of the winner, and the strength bisection."""

    n_samples: int = Field(200, ge=10, le=100_000, description="Monte Carlo draws")
    probability: float = Field(0.99, gt=0, le=1, description="required probability of full extraction")
    seed: int = Field(0, ge=0)
    model: str | None = Field(None, description="model of the Monte Carlo; None: verify_model")
    tolerances: dict[str, Any] = Field(
        default_factory=dict, description="dotted.path: distribution (as in a sweep spec), absolute values"
    )
    strength_scatter: float = Field(
        0.1, ge=0, lt=1, description="each tape's strength times an independent uniform factor in [1-x, 1+x]"
    )
    strength_tol_N: float = Field(25.0, gt=0, description="bisection on the strength stops at this bracket, N")
    max_bisections: int = Field(10, ge=1, le=40, description="strength bisection steps at most")
    criterion: str = Field(
        "estimate", description="estimate: the estimated probability >= probability; ci_lower: its 95 % lower bound"
    )
    reference: bool = Field(True, description="also the Monte Carlo of the evenly spaced G1 layout")

    @model_validator(mode="after")
    def _check(self) -> Robust:
        if self.model is not None:
            try:
                check_model_name(self.model, "model", auto=False)
            except ConfigError as e:
                raise ValueError(str(e)) from None
        if self.criterion not in ("estimate", "ci_lower"):
            raise ValueError(f"criterion: unknown {self.criterion!r}; choose estimate or ci_lower")
        if self.tolerances:  # checked here, before any search runs
            self.tolerance_spec()
        return self

    def tolerance_spec(self, n_samples: int | None = None) -> Any:
        """The tolerances as a random-mode sweep spec of ``n_samples`` draws (default the Monte
        Carlo's), paths and distributions validated."""
        from chuteline.sweep.spec import SweepSpec

        try:
            return SweepSpec(
                base="-", mode="random", n_samples=n_samples or self.n_samples, seed=self.seed,
                parameters=self.tolerances,
            )  # fmt: skip
        except ValidationError as err:
            raise ValueError(validation_message(err, "tolerances")) from None


class OptimizeSpec(SpecBase):
    """What to optimise (YAML)."""

    base: str = Field("paper-tapes6", description="preset or YAML file")
    overrides: list[str] = Field(default_factory=list, description="dotted.path=value strings")
    n_tapes: int = Field(6, ge=1, le=20)
    min_spacing_m: float = Field(2.0, gt=0, description="minimum spacing between tapes and to the ends, m")
    positions_m: list[float] | None = Field(
        None, min_length=2, max_length=2, description="[low, high] of the tape positions, m; None: the line"
    )
    strength_N: list[float] | None = Field(
        None, min_length=2, max_length=2, description="[low, high]: optimise the common strength; None: the base's"
    )
    fcrit_band: list[float] | None = Field(
        None, min_length=2, max_length=2, description="[0.5, 0.8]: restrict the strength to this fraction of F_crit"
    )
    search_model: str = Field("surrogate", description="surrogate or reduced")
    surrogate_dir: str = Field("cpu", description="model directory, or the name of a shipped model")
    window_s: list[float] = Field(
        [0.05, 0.10], min_length=2, max_length=2, description="surrogate objective: s before, after line stretch"
    )
    maxiter: int = Field(40, ge=1, le=10_000)
    popsize: int = Field(12, ge=4, le=200)
    seed: int = Field(0, ge=0)
    verify_model: str = Field("lumped", description="solver that verifies the best candidates")
    verify_top: int = Field(3, ge=1, le=50, description="best distinct candidates verified on verify_model")
    verify_min_distance_m: float = Field(
        1.0,
        ge=0,
        le=10,
        description="verified candidates differ from each other by at least this RMS tape displacement, m, or "
        "by 10 % in strength (so the solver sees several regions, not one surrogate minimum)",
    )
    robust: Robust = Field(default_factory=Robust)

    @model_validator(mode="after")
    def _check(self) -> OptimizeSpec:
        try:
            check_model_name(self.verify_model, "verify_model", auto=False)
        except ConfigError as e:
            raise ValueError(str(e)) from None
        if self.search_model not in SEARCH_MODELS:
            raise ValueError(f"search_model: unknown {self.search_model!r}; choose one of {', '.join(SEARCH_MODELS)}")
        for name in ("strength_N", "fcrit_band", "positions_m"):
            v = getattr(self, name)
            if v is not None and not 0 < v[0] < v[1]:
                raise ValueError(f"{name}: need 0 < low < high, got {v}")
        if not (self.window_s[0] >= 0 and self.window_s[1] > 0):
            raise ValueError(f"window_s: need before >= 0 and after > 0 s, got {self.window_s}")
        return self

    @property
    def mc_model(self) -> str:
        return self.robust.model or self.verify_model


def load_optimize_spec(path: str | Path) -> OptimizeSpec:
    """Read and validate an optimisation spec, or raise a one-line :class:`ConfigError`."""
    from chuteline.sweep.spec import read_yaml

    return validated(OptimizeSpec, read_yaml(path, "optimize spec"), "optimize spec", "must be a mapping")


# ---------------------------------------------------------------------------------- the result


@dataclass(frozen=True)
class VerifiedLoads:
    """A design's loads on the verification model: bundle N, s (None where the run gives none)."""

    model: str
    full_extraction: bool
    snatch_N: float | None
    snatch_time_s: float | None
    snatch_payload_end_N: float | None
    max_tension_N: float | None
    extraction_time_s: float | None
    stagnated: bool
    tapes_broken: int


@dataclass(frozen=True)
class MonteCarlo:
    """The probability of full extraction of one design under the tolerances (Wilson 95 % interval)."""

    model: str
    n: int
    full_extractions: int
    probability: float
    probability_95ci: tuple[float, float]
    ci_method: str
    snatch_p50_N: float | None
    snatch_p99_N: float | None


@dataclass(frozen=True)
class BisectionStep(MonteCarlo):
    """One Monte Carlo of the strength bisection: its :class:`MonteCarlo`, the strength (N), the verdict."""

    strength_N: float
    passes: bool


@dataclass(frozen=True)
class Design:
    """A tape layout: positions from the pilot-chute end (m), the common strength (N), its verified loads."""

    positions_m: tuple[float, ...]
    strength_N: float
    verified: VerifiedLoads


@dataclass(frozen=True)
class Candidate(Design):
    """A search candidate verified on the solver, with its search objective (N)."""

    search_objective_N: float


@dataclass(frozen=True)
class FinalDesign(Design):
    """The design the search ends with: the winner's positions at the strength that passed."""

    monte_carlo: BisectionStep
    robust: bool
    F_crit_reduced_N: float
    strength_over_F_crit: float


@dataclass(frozen=True)
class ReferenceDesign(Design):
    """G1, the evenly spaced layout at the base's strength, for comparison."""

    monte_carlo: MonteCarlo | None
    search_objective_N: float


@dataclass(frozen=True)
class SearchSummary:
    """What the search did: its model and objective, its ranges, counts and history (N)."""

    model: str
    surrogate: str | None
    objective: str
    feasibility: str
    positions_range_m: tuple[float, float]
    strength_range_N: tuple[float, float]
    evaluations: int
    infeasible: int
    outside_time_range: int
    generations: int
    best_objective_N: float
    evenly_spaced_objective_N: float
    history_objective_N: tuple[tuple[float | None, ...], ...]


@dataclass(frozen=True)
class WallTimes:
    """Wall time of each phase, s."""

    search: float
    verification: float
    robustness_and_reference: float
    total: float


@dataclass(frozen=True)
class OptimizeResult:
    """What :func:`optimize` found. :meth:`to_dict` is optimize.json (strict JSON, the same names)."""

    spec: OptimizeSpec
    search: SearchSummary
    F_crit_N: float | None
    F_crit_model: str | None
    candidates: tuple[Candidate, ...]
    winner: Candidate
    bisection: tuple[BisectionStep, ...]
    best: FinalDesign
    evenly_spaced: ReferenceDesign
    improvement_over_evenly_spaced_pct: float | None
    improvement_max_tension_pct: float | None
    robust: bool
    warnings: tuple[str, ...]
    wall_s: WallTimes
    best_config: Config

    def to_dict(self) -> dict[str, Any]:
        """The result as plain JSON data (non-finite numbers as None): optimize.json."""
        return finite_json(_plain(self))


def _plain(obj: Any) -> Any:
    """Dataclasses as mappings of their fields, tuples as lists, pydantic models as their JSON."""
    if is_dataclass(obj) and not isinstance(obj, type):
        return {f.name: _plain(getattr(obj, f.name)) for f in fields(obj)}
    if isinstance(obj, (list, tuple)):
        return [_plain(v) for v in obj]
    if isinstance(obj, BaseModel):
        return json.loads(obj.model_dump_json())
    return obj


def positions_from_unit(u: np.ndarray, lo: float, hi: float, d_min: float) -> list[float]:
    """Sorted positions with spacing >= d_min in [lo, hi] from u in [0, 1]^N (module docstring)."""
    n = len(u)
    slack = (hi - lo) - (n - 1) * d_min
    return [float(lo + slack * x + k * d_min) for k, x in enumerate(np.sort(u))]


def unit_from_positions(pos: list[float], lo: float, hi: float, d_min: float) -> list[float]:
    """Inverse of :func:`positions_from_unit` for sorted positions that meet the spacing."""
    slack = (hi - lo) - (len(pos) - 1) * d_min
    return [min(1.0, max(0.0, (p - lo - k * d_min) / slack)) if slack > 0 else 0.0 for k, p in enumerate(pos)]


def _config(base_raw: dict, positions: list[float], strength: float) -> Config:
    """The base with a tape layout (positions to the micrometre) at one common strength."""
    return derive(base_raw, {"tapes.positions_m": [round(p, 6) for p in positions], "tapes.break_strength_N": strength})


def _full(s: Any) -> bool:
    """Full extraction: not stagnated, every tape broken, a line stretch and a snatch load."""
    return bool(
        not s.stagnated
        and s.snatch_load_N is not None
        and s.extraction_time_s is not None
        and s.tapes_broken == s.tapes_total
    )


def _num(v: float | None) -> float:
    if v is None:  # pragma: no cover - callers check _full first
        raise ChutelineError("optimize: a fully extracting run without a snatch load or stretch time")
    return float(v)


def _load(s: Any) -> tuple[float, bool]:
    """The snatch load of a summary and whether it extracted fully (inf, False when not)."""
    if not _full(s):
        return math.inf, False
    return _num(s.snatch_load_N), True


def _loads_of(s: Any, model: str) -> VerifiedLoads:
    """Solver-verified loads of one design (bundle N, s) from its summary."""
    return VerifiedLoads(
        model=model,
        full_extraction=_full(s),
        snatch_N=s.snatch_load_N,
        snatch_time_s=s.snatch_time_s,
        snatch_payload_end_N=s.snatch_load_payload_end_N,
        max_tension_N=s.max_tension_N,
        extraction_time_s=s.extraction_time_s,
        stagnated=s.stagnated,
        tapes_broken=s.tapes_broken,
    )


def _verify(cfgs: list[Config], model: str, workers: int | None) -> list[VerifiedLoads]:
    """Solver-verified loads of several designs, run together (:func:`simulate_all`)."""
    from chuteline.studies._common import simulate_all

    return [_loads_of(r.summary, model) for r in simulate_all(cfgs, model, workers=workers, record=True)]


def _with_strengths(c: Config, strengths: np.ndarray) -> Config:
    return derive(c, {"tapes.break_strength_N": [float(x) for x in strengths]})


def extraction_probability(cfg: Config, robust: Robust, model: str = "reduced", workers: int | None = 1) -> MonteCarlo:
    """Monte Carlo of one design under the tolerances: probability of full extraction on ``model``.

    The draws depend on ``robust.seed`` only (not on the design), so two designs see the same
    parameter samples and strength factors. The runs go to ``workers`` processes
    (:func:`~chuteline.models.simulate_many`; 1: this one, None: every core).
    """
    from chuteline.studies._common import simulate_all
    from chuteline.sweep.spec import build_cases, case_config
    from chuteline.sweep.stats import wilson_interval

    raw = cfg.to_dict()
    rng = np.random.default_rng(robust.seed)
    if robust.tolerances:
        inputs = [c.inputs for c in build_cases(robust.tolerance_spec(), raw)]
    else:
        inputs = [{} for _ in range(robust.n_samples)]
    configs = []
    for inp in inputs:
        c = case_config(raw, raw, inp) if inp else cfg
        if robust.strength_scatter > 0 and c.tapes.count:
            f = rng.uniform(1 - robust.strength_scatter, 1 + robust.strength_scatter, c.tapes.count)
            c = _with_strengths(c, np.asarray(c.tapes.break_strength_N) * f)
        configs.append(c)
    n_ok, loads = 0, []
    for r in simulate_all(configs, model, workers=workers):
        load, full = _load(r.summary)
        n_ok += full
        if full:
            loads.append(load)
    lo, hi = wilson_interval(n_ok, len(inputs))
    return MonteCarlo(
        model=model,
        n=len(inputs),
        full_extractions=n_ok,
        probability=n_ok / len(inputs),
        probability_95ci=(lo, hi),
        ci_method="Wilson score",
        snatch_p50_N=float(np.percentile(loads, 50)) if loads else None,
        snatch_p99_N=float(np.percentile(loads, 99)) if loads else None,
    )


# ---------------------------------------------------------------------------------- search model


def _load_surrogate(spec: OptimizeSpec) -> Any:
    try:
        from chuteline.surrogate import Surrogate

        return Surrogate.load(spec.surrogate_dir)
    except ImportError as err:
        raise ConfigError(
            f"search_model: surrogate needs torch ({err}); pip install chuteline[surrogate], or search_model: reduced"
        ) from None
    except ChutelineError as err:
        raise ConfigError(f"surrogate_dir: {err}") from None


def _in(v: list[float], r: list[float]) -> bool:
    return r[0] - 1e-9 <= v[0] and v[1] <= r[1] + 1e-9


class _Objective:
    """The search objective of a whole generation (vectorised), with a record of every candidate."""

    def __init__(
        self, spec: OptimizeSpec, base_raw: dict, sur: Any, geo: tuple, strength: tuple, workers: int | None = 1
    ) -> None:
        self.spec, self.base_raw, self.sur, self.workers = spec, base_raw, sur, workers
        self.n, self.lo, self.hi, self.d = geo
        self.vary, self.s_fixed = strength
        self.records: list[tuple[float, list[float], float]] = []
        self.history: list[list[float | None]] = []  # per search call (generation): objectives, None infeasible
        self.n_eval = self.n_infeasible = self.n_outside_time = 0

    def decode(self, x: np.ndarray) -> tuple[list[float], float]:
        strength = float(x[self.n]) if self.vary else self.s_fixed
        return positions_from_unit(np.asarray(x[: self.n]), self.lo, self.hi, self.d), strength

    def evaluate(self, designs: list[tuple[list[float], float]]) -> np.ndarray:
        """Search-model objective of each (positions, strength), N; infeasible: the penalty."""
        from chuteline.surrogate.features import events_from_summary, reduced_state  # no torch

        f = np.full(len(designs), _PENALTY_N)
        blocks: list[tuple[int, np.ndarray, np.ndarray]] = []
        cfgs = [_config(self.base_raw, pos, strength) for pos, strength in designs]
        with_state = self.sur is not None and self.sur.features.n_state
        if not with_state:  # the reduced runs of the whole generation at once
            from chuteline.studies._common import simulate_all

            summaries = [r.summary for r in simulate_all(cfgs, "reduced", workers=self.workers)]
        for j, cfg in enumerate(cfgs):
            state = None
            if with_state:
                state = reduced_state(cfg, self.sur.t_max_s)  # one run: summary and state inputs
                s = state.summary
            else:
                s = summaries[j]
            self.n_eval += 1
            if not _full(s):
                self.n_infeasible += 1
                continue
            if self.sur is None:
                f[j] = _num(s.snatch_load_N)
                continue
            t_x = _num(s.extraction_time_s)
            b, a = self.spec.window_s
            if t_x + a > self.sur.t_max_s:
                self.n_outside_time += 1
                continue
            t = np.linspace(max(0.0, t_x - b), t_x + a, N_T)
            self.sur.check(cfg, t)  # the bounds keep it inside; a failure here is a bug
            ctx, _ = self.sur.context(cfg, events_from_summary(s), state)
            tt, ss = np.meshgrid(t, np.linspace(0.0, 1.0, N_S), indexing="ij")
            X = self.sur.inputs(cfg, tt, ss, state)
            blocks.append((j, X, ctx))
        if blocks:
            X = np.concatenate([x for _, x, _ in blocks])
            C = np.concatenate([np.broadcast_to(c, (len(x), len(c))) for _, x, c in blocks])
            T = np.concatenate(
                [self.sur.raw(X[i : i + _MAX_BATCH], C[i : i + _MAX_BATCH])[:, 1] for i in range(0, len(X), _MAX_BATCH)]
            )
            for k, (j, _, _) in enumerate(blocks):
                f[j] = float(T[k * N_T * N_S : (k + 1) * N_T * N_S].max())
        for (pos, strength), v in zip(designs, f, strict=True):
            if v < _PENALTY_N:
                self.records.append((float(v), pos, strength))
        return f

    def __call__(self, X: np.ndarray) -> np.ndarray:
        X = np.asarray(X)
        designs = [self.decode(X)] if X.ndim == 1 else [self.decode(X[:, j]) for j in range(X.shape[1])]
        f = self.evaluate(designs)
        self.history.append([float(v) if v < _PENALTY_N else None for v in f])
        return f[0] if X.ndim == 1 else f

    def top(self, k: int, min_distance_m: float = 0.0) -> list[tuple[float, list[float], float]]:
        """The k best distinct feasible candidates, greedily in objective order.

        A candidate is skipped when one already chosen lies within ``min_distance_m`` RMS tape
        displacement and within 10 % in strength (positions compared to 1 cm, strength to 1 N
        when ``min_distance_m`` is 0).
        """
        d_tol = max(min_distance_m, 0.005)
        f_frac = 0.1 if min_distance_m > 0 else 0.0

        def near(a: tuple[list[float], float], b: tuple[list[float], float]) -> bool:
            d = float(np.sqrt(np.mean((np.asarray(a[0]) - np.asarray(b[0])) ** 2)))
            return d < d_tol and abs(a[1] - b[1]) < max(f_frac * b[1], 0.5)

        out: list[tuple[float, list[float], float]] = []
        for v, pos, strength in sorted(self.records, key=lambda r: r[0]):
            if any(near((pos, strength), (q, sq)) for _, q, sq in out):
                continue
            out.append((v, pos, strength))
            if len(out) == k:
                break
        return out


def _bounds(spec: OptimizeSpec, base: Config, sur: Any) -> tuple[float, float, float, float, float]:
    """Position range (lo, hi) and strength range (s_lo, s_hi), checked against the surrogate's range."""
    L, n, d = base.lines.length_m, spec.n_tapes, spec.min_spacing_m
    lo, hi = spec.positions_m or [d, L - d]
    if lo < d - 1e-9 or hi > L - d + 1e-9:
        raise ConfigError(
            f"positions_m: {[lo, hi]} m leaves less than min_spacing_m = {d} m to the ends of the {L} m line"
        )
    f_base = base.tapes.break_strength_N[0] if base.tapes.count else 1500.0
    s_lo, s_hi = spec.strength_N or [f_base, f_base]
    if sur is not None:
        rng = sur.range
        c_lo, c_hi = rng["tape_count"]
        if not c_lo <= n <= c_hi:
            raise ConfigError(f"n_tapes: {n} is outside the surrogate's trained tape count [{c_lo}, {c_hi}]")
        sp = rng.get("min_spacing_m")
        if sp is not None and d < sp - 1e-9:
            raise ConfigError(f"min_spacing_m: {d} m is below the surrogate's trained minimum spacing {sp} m")
        if rng.get("positions_m"):
            p_r = rng["positions_m"]
            if spec.positions_m is not None and not _in([lo, hi], p_r):
                raise ConfigError(
                    f"positions_m: {[lo, hi]} m is outside the surrogate's trained range {p_r} m "
                    "(narrow it, or search_model: reduced)"
                )
            lo, hi = max(lo, p_r[0]), min(hi, p_r[1])
        if rng.get("strengths_N"):
            f_r = rng["strengths_N"]
            if not _in([s_lo, s_hi], f_r):
                what = "strength_N" if spec.strength_N else "the base's tape strength"
                raise ConfigError(
                    f"{what}: {[s_lo, s_hi]} N is outside the surrogate's trained range {f_r} N "
                    "(narrow it, or search_model: reduced)"
                )
        probs = [p for p in sur.range_problems(base, np.zeros(0)) if not p.startswith("tapes.")]
        if probs:
            raise ConfigError(f"base: {probs[0]} (search_model: surrogate)")
    if (hi - lo) < (n - 1) * d - 1e-9:
        raise ConfigError(f"n_tapes: {n} tapes {d} m apart do not fit in [{lo:g}, {hi:g}] m on the {L} m line")
    return lo, hi, s_lo, s_hi, f_base


def _fcrit(base_raw: dict, positions: list[float]) -> float:
    """The reduced model's F_crit of a layout (bisection, studies.tape_strength)."""
    from chuteline.studies.tape_strength import critical_strength

    lo, hi = 100.0, 20000.0
    layout = derive(base_raw, {"tapes.positions_m": [round(p, 6) for p in positions], "tapes.break_strength_N": lo})
    f, _ = critical_strength(layout, "reduced", lo, hi)
    return float(f)


def robust_strength(
    check: Callable[[float], Any], s_top: float, s_lo: float, tol: float, max_steps: int
) -> tuple[float, Any, bool, str | None]:
    """Strength closest to ``s_top`` in [s_lo, s_top] whose check passes (``check(f).passes``).

    ``s_top`` (the winner's) is tried first; if it fails, ``s_lo`` must pass, then bisection
    keeps [passing, failing] brackets until they are ``tol`` apart or ``max_steps`` midpoints
    were tried. Returns (strength, its check, whether it passes, a warning or None). The
    probability estimate is monotone in the strength when the draws are shared (common random
    numbers), so the bracket is meaningful.
    """
    top = check(s_top)
    if top.passes:
        return s_top, top, True, None
    if s_top - s_lo <= tol:
        return s_top, top, False, "the required probability is missed and the strength cannot be lowered"
    bottom = check(s_lo)
    if not bottom.passes:
        return s_lo, bottom, False, f"even the lowest strength {s_lo:.0f} N misses the required probability"
    a, b, best = s_lo, s_top, bottom
    for _ in range(max_steps):
        if b - a <= tol:
            break
        mid = 0.5 * (a + b)
        m = check(mid)
        if m.passes:
            a, best = mid, m
        else:
            b = mid
    return a, best, True, None


def _say(console: Any, msg: str) -> None:
    if console is not None:
        console.print(msg)


def check_tolerances(robust: Robust, base: Config) -> None:
    """Each tolerance applies to ``base`` (list indices in range, values valid): one draw tried."""
    if not robust.tolerances:
        return
    from chuteline.sweep.spec import build_cases, case_config

    raw = base.to_dict()
    spec = robust.tolerance_spec(n_samples=1)
    for c in build_cases(spec, raw):
        try:
            case_config(raw, raw, c.inputs)
        except ConfigError as err:
            raise ConfigError(f"optimize spec: robust.tolerances: {err}") from None


def optimize(spec: OptimizeSpec, console: Any = None, workers: int | None = 1) -> OptimizeResult:
    """Run the design search (module docstring); :func:`write_optimize` writes its result.

    The model runs of a generation, of the verification and of each Monte Carlo go to
    ``workers`` processes (:func:`~chuteline.models.simulate_many`; 1: this one, None: every
    core); the result does not depend on it.
    """
    t0 = time.perf_counter()
    base_raw = apply_overrides(load_raw(spec.base), spec.overrides)
    base = derive(base_raw, {})
    check_tolerances(spec.robust, base)  # before the search: a bad tolerance fails in seconds
    n, d = spec.n_tapes, spec.min_spacing_m
    sur = _load_surrogate(spec) if spec.search_model == "surrogate" else None
    lo, hi, s_lo, s_hi, f_base = _bounds(spec, base, sur)
    g1 = [round(p, 6) for p in evenly_spaced_positions_m(n, base.lines.length_m)]
    f_crit = None
    if spec.fcrit_band is not None:
        f_crit = _fcrit(base_raw, g1)
        band = (spec.fcrit_band[0] * f_crit, spec.fcrit_band[1] * f_crit)
        if spec.strength_N is None and sur is not None and sur.range.get("strengths_N"):
            s_lo, s_hi = sur.range["strengths_N"]
        elif spec.strength_N is None:
            s_lo, s_hi = band
        s_lo, s_hi = max(s_lo, band[0]), min(s_hi, band[1])
        if not s_lo <= s_hi:
            raise ConfigError(f"strength_N and fcrit_band leave no strength (F_crit = {f_crit:.0f} N, reduced model)")
    vary = s_hi > s_lo
    obj = _Objective(spec, base_raw, sur, (n, lo, hi, d), (vary, s_hi), workers)

    # G1 as the first member of the initial population (at the base's strength, kept in range)
    g1_x = unit_from_positions(g1, lo, hi, d) if lo <= g1[0] and g1[-1] <= hi else [0.5] * n
    x0 = np.array(g1_x + ([min(s_hi, max(s_lo, f_base))] if vary else []))
    bounds = [(0.0, 1.0)] * n + ([(s_lo, s_hi)] if vary else [])
    _say(console, f"searching ({spec.search_model} model): {len(bounds)} variables, {spec.maxiter} generations")
    from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn

    with Progress(
        TextColumn("[bold]search"),
        BarColumn(),
        MofNCompleteColumn(),
        TextColumn("generations, {task.fields[evals]} evaluations"),
        TimeElapsedColumn(),
        console=console,
        disable=console is None,
    ) as bar:
        task = bar.add_task("search", total=spec.maxiter, evals=0)

        def generation_done(*_args: Any, **_kw: Any) -> None:
            bar.update(task, advance=1, evals=obj.n_eval)

        res = differential_evolution(
            obj,
            bounds,
            maxiter=spec.maxiter,
            popsize=spec.popsize,
            seed=spec.seed,
            x0=x0,
            polish=False,
            tol=1e-6,
            updating="deferred",
            vectorized=True,
            callback=generation_done,
        )
    t_search = time.perf_counter()
    g1_search = float(obj.evaluate([(g1, f_base)])[0])
    obj.n_eval -= 1  # the reference is not part of the search
    cands = obj.top(spec.verify_top, spec.verify_min_distance_m)
    if not cands:
        raise ChutelineError(
            f"optimize: no candidate extracts fully on the reduced model ({obj.n_eval} evaluated); "
            "widen strength_N downwards"
        )

    # verify the best candidates and G1 on the solver; the winner by the verified load
    _say(console, f"verifying the best {len(cands)} candidates and G1 on the {spec.verify_model} model")
    designs = [_config(base_raw, pos, strength) for _, pos, strength in cands] + [_config(base_raw, g1, f_base)]
    *cand_loads, g1_loads = _verify(designs, spec.verify_model, workers)
    verified = [
        Candidate(tuple(pos), strength, loads, search_objective_N=v)
        for (v, pos, strength), loads in zip(cands, cand_loads, strict=True)
    ]
    ok = [c for c in verified if c.verified.full_extraction]
    warnings: list[str] = []
    if not ok:
        warnings.append(f"no verified candidate extracts fully on {spec.verify_model}; the search's best is reported")
        ok = verified[:1]
    winner = min(ok, key=lambda c: c.verified.snatch_N if c.verified.snatch_N is not None else math.inf)

    t_verify = time.perf_counter()
    # robustness: Monte Carlo, bisection on the strength if the winner falls short
    rb, pos = spec.robust, list(winner.positions_m)
    steps: list[BisectionStep] = []

    def check(strength: float) -> BisectionStep:
        _say(console, f"Monte Carlo ({rb.n_samples} x {spec.mc_model}) at {strength:.0f} N")
        mc = extraction_probability(_config(base_raw, pos, strength), rb, spec.mc_model, workers)
        p = mc.probability if rb.criterion == "estimate" else mc.probability_95ci[0]
        steps.append(BisectionStep(**_plain_fields(mc), strength_N=strength, passes=p >= rb.probability))
        return steps[-1]

    s_final, mc_final, robust, why = robust_strength(
        check, winner.strength_N, s_lo if vary else winner.strength_N, rb.strength_tol_N, rb.max_bisections
    )
    if why:
        warnings.append(f"{why} at the winner's positions; that design is reported")
    final_loads = (
        winner.verified
        if s_final == winner.strength_N
        else _verify([_config(base_raw, pos, s_final)], spec.verify_model, workers)[0]
    )
    g1_mc = None
    if rb.reference:
        _say(console, f"Monte Carlo ({rb.n_samples} x {spec.mc_model}) of G1")
        g1_mc = extraction_probability(_config(base_raw, g1, f_base), rb, spec.mc_model, workers)
    f_crit_best = _fcrit(base_raw, pos)

    def gain(key: str) -> float | None:
        a, b = getattr(final_loads, key), getattr(g1_loads, key)
        return None if a is None or b is None else 100 * (float(b) - float(a)) / float(b)

    objective = (
        f"max surrogate bundle tension over s in [0, 1] ({N_S} points) and "
        f"t in [t_x - {spec.window_s[0]:g}, t_x + {spec.window_s[1]:g}] s ({N_T} points), "
        "t_x the reduced model's line-stretch time"
        if sur is not None
        else "reduced model snatch load"
    )
    return OptimizeResult(
        spec=spec,
        search=SearchSummary(
            model=spec.search_model,
            surrogate=str(sur.model_dir) if sur is not None else None,
            objective=objective,
            feasibility="full extraction on the reduced model",
            positions_range_m=(lo, hi),
            strength_range_N=(s_lo, s_hi),
            evaluations=obj.n_eval,
            infeasible=obj.n_infeasible,
            outside_time_range=obj.n_outside_time,
            generations=int(res.nit),
            best_objective_N=cands[0][0],
            evenly_spaced_objective_N=g1_search,
            history_objective_N=tuple(tuple(g) for g in obj.history),
        ),
        F_crit_N=f_crit,
        F_crit_model="reduced" if f_crit is not None else None,
        candidates=tuple(verified),
        winner=winner,
        bisection=tuple(steps),
        best=FinalDesign(
            positions_m=tuple(pos),
            strength_N=s_final,
            verified=final_loads,
            monte_carlo=mc_final,
            robust=bool(robust),
            F_crit_reduced_N=f_crit_best,
            strength_over_F_crit=s_final / f_crit_best,
        ),
        evenly_spaced=ReferenceDesign(
            positions_m=tuple(g1), strength_N=f_base, verified=g1_loads, monte_carlo=g1_mc, search_objective_N=g1_search
        ),
        improvement_over_evenly_spaced_pct=gain("snatch_N"),
        improvement_max_tension_pct=gain("max_tension_N"),
        robust=bool(robust),
        warnings=tuple(warnings),
        wall_s=WallTimes(
            search=t_search - t0,
            verification=t_verify - t_search,
            robustness_and_reference=time.perf_counter() - t_verify,
            total=time.perf_counter() - t0,
        ),
        best_config=_config(base_raw, pos, s_final),
    )


def _plain_fields(obj: Any) -> dict[str, Any]:
    """A dataclass's fields by name (not converted)."""
    return {f.name: getattr(obj, f.name) for f in fields(obj)}


# ---------------------------------------------------------------------------------- report


def _fmt(v: Any, digits: int = 0) -> str:
    return "-" if v is None else f"{float(v):.{digits}f}"


def _prob(mc: MonteCarlo | None) -> str:
    if not mc:
        return "-"
    lo, hi = mc.probability_95ci
    return f"{100 * mc.probability:.1f} % [{100 * lo:.1f}, {100 * hi:.1f}] (n={mc.n})"


def result_rows(result: OptimizeResult) -> tuple[list[str], list[list[str]]]:
    """Header and rows of the result table (G1, the search winner, the final robust design)."""
    m = result.spec.verify_model
    head = [
        "design",
        "positions [m]",
        "strength [N]",
        f"snatch ({m}) [N]",
        f"snatch payload end ({m}) [N]",
        f"max tension ({m}) [N]",
        f"P(full extraction, {result.spec.robust.model or m}) [95 % CI]",
        "snatch vs G1",
    ]
    g1_snatch = result.evenly_spaced.verified.snatch_N

    def row(
        name: str, d: Candidate | FinalDesign | ReferenceDesign, mc: MonteCarlo | BisectionStep | None
    ) -> list[str]:
        v = d.verified
        rel = "-"
        if v.snatch_N is not None and g1_snatch:
            rel = f"{100 * (float(v.snatch_N) - float(g1_snatch)) / float(g1_snatch):+.1f} %"
        return [
            name,
            ", ".join(f"{p:.2f}" for p in d.positions_m),
            _fmt(d.strength_N),
            _fmt(v.snatch_N),
            _fmt(v.snatch_payload_end_N),
            _fmt(v.max_tension_N),
            _prob(mc),
            rel,
        ]

    rows = [
        row("G1 (evenly spaced)", result.evenly_spaced, result.evenly_spaced.monte_carlo),
        row("search winner", result.winner, result.bisection[0] if result.bisection else None),
        row("final (robust)" if result.robust else "final (NOT robust)", result.best, result.best.monte_carlo),
    ]
    return head, rows


def markdown_table(result: OptimizeResult) -> str:
    """The result table in Markdown."""
    head, rows = result_rows(result)
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    lines += ["| " + " | ".join(r) + " |" for r in rows]
    return "\n".join(lines) + "\n"


def write_optimize(result: OptimizeResult, folder: Path) -> None:
    """optimize.json, table.md, best.yaml (a config `chuteline simulate` accepts) and the figures
    search_history.png and layout.png (:mod:`chuteline.plots.optimize`) into ``folder``.

    Each file is written to a temporary name and moved into place; the CLI writes into an
    :class:`chuteline.io.OutputDir` so the whole output lands at once.
    """
    folder = Path(folder)
    atomic_write(folder / "optimize.json", json.dumps(result.to_dict(), indent=2, allow_nan=False) + "\n")
    atomic_write(folder / "table.md", markdown_table(result))
    atomic_write(folder / "best.yaml", yaml.safe_dump(result.best_config.to_dict(), sort_keys=False))
    from chuteline.plots.optimize import layout_figure, search_history_figure

    for name, figure in (("search_history.png", search_history_figure), ("layout.png", layout_figure)):
        with atomic_path(folder / name) as tmp:
            figure(result).savefig(tmp, format="png")
