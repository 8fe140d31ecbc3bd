"""Design search: tape positions (and strength) that minimise the snatch load, robustly.

Minimise the peak straightening tension (the snatch load, N) over the positions of N tapes
(and optionally their common break strength) subject to

- full extraction: every tape breaks and the line stretches (a stagnated design is infeasible);
- a minimum spacing between neighbouring tapes and to the line's ends (the paper: >= 2 m);
- robustness: full extraction with probability >= ``robust.probability`` under stated
  parameter tolerances, checked by a Monte Carlo of the winner on the solver;
- optionally the paper's design band: strength within a fraction of F_crit (50-80 %).

Method. Positions are parametrised so every candidate meets the spacing: with slack
S = (hi - lo) - (N - 1) d_min and sorted u in [0, 1]^N, p_k = lo + S u_(k) + (k - 1) d_min.
``scipy.optimize.differential_evolution`` searches the nominal design with the reduced model
(a few ms a run); infeasible designs get a penalty above any feasible load. The winner's
Monte Carlo uses the sweep's distributions (:mod:`chuteline.sweep.spec`); when it falls short
of the probability and the strength is a design variable, the strength's upper bound is cut
by ``robust.backoff`` and the search repeated. The winner and the paper's evenly spaced layout
(G1-like, k L / (N + 1)) are then verified with ``verify_model`` (the lumped solver by default).

Search model: the reduced model. The surrogate is not used for the search yet: a tape-model
surrogate answering the snatch load is not shipped, and the reduced model is already cheap.
"""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any

import numpy as np
import yaml
from pydantic import BaseModel, ConfigDict, Field, ValidationError, model_validator
from scipy.optimize import differential_evolution

from chuteline.config import Config, apply_overrides, config_from_dict, load_raw
from chuteline.errors import ConfigError
from chuteline.models import MODELS, simulate
from chuteline.models.reduced import simulate_reduced
from chuteline.tapes import evenly_spaced_positions_m

_PENALTY_N = 1e7  # objective of an infeasible (stagnated) design, above any feasible snatch load


class _Spec(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)


class Robust(_Spec):
    """The Monte Carlo robustness check of the winner."""

    n_samples: int = Field(200, ge=10, le=100_000, description="Monte Carlo draws")
    probability: float = Field(0.99, gt=0, le=1, description="required probability of full extraction")
    seed: int = Field(0, ge=0)
    tolerances: dict[str, Any] = Field(
        default_factory=dict, description="dotted.path: distribution (as in a sweep spec), absolute values"
    )
    strength_scatter: float = Field(
        0.1, ge=0, lt=1, description="each tape's strength times an independent uniform factor in [1-x, 1+x]"
    )
    backoff: float = Field(0.05, gt=0, lt=0.5, description="cut of the strength's upper bound after a failed check")
    max_rounds: int = Field(12, ge=1, le=50, description="searches at most (each after a strength cut)")


class OptimizeSpec(_Spec):
    """What to optimise (YAML)."""

    base: str = Field("paper-tapes6", description="preset or YAML file")
    overrides: list[str] = Field(default_factory=list, description="dotted.path=value strings")
    n_tapes: int = Field(6, ge=1, le=20)
    min_spacing_m: float = Field(2.0, gt=0, description="minimum spacing between tapes and to the ends, m")
    strength_N: list[float] | None = Field(
        None, min_length=2, max_length=2, description="[low, high]: optimise the common strength; None: the base's"
    )
    fcrit_band: list[float] | None = Field(
        None, min_length=2, max_length=2, description="[0.5, 0.8]: restrict the strength to this fraction of F_crit"
    )
    maxiter: int = Field(40, ge=1, le=10_000)
    popsize: int = Field(12, ge=4, le=200)
    seed: int = Field(0, ge=0)
    verify_model: str = Field("lumped", description="solver that verifies the winner")
    robust: Robust = Field(default_factory=Robust)

    @model_validator(mode="after")
    def _check(self) -> OptimizeSpec:
        if self.verify_model not in MODELS:
            raise ValueError(f"verify_model: unknown model {self.verify_model!r}; choose one of {', '.join(MODELS)}")
        for name in ("strength_N", "fcrit_band"):
            v = getattr(self, name)
            if v is not None and not 0 < v[0] < v[1]:
                raise ValueError(f"{name}: need 0 < low < high, got {v}")
        return self


def load_optimize_spec(path: str | Path) -> OptimizeSpec:
    """Read and validate an optimisation spec, or raise a one-line :class:`ConfigError`."""
    from chuteline.sweep.spec import read_yaml

    data = read_yaml(path, "optimize spec")
    try:
        return OptimizeSpec.model_validate(data or {})
    except ValidationError as err:
        e = err.errors()[0]
        loc = ".".join(str(x) for x in e["loc"]) or "spec"
        msg = "unknown key" if e["type"] == "extra_forbidden" else e["msg"].removeprefix("Value error, ")
        raise ConfigError(f"optimize spec: {loc}: {msg}") from None


def positions_from_unit(u: np.ndarray, lo: float, hi: float, d_min: float) -> list[float]:
    """Sorted positions with spacing >= d_min in [lo, hi] from u in [0, 1]^N (module docstring)."""
    n = len(u)
    slack = (hi - lo) - (n - 1) * d_min
    return [float(lo + slack * x + k * d_min) for k, x in enumerate(np.sort(u))]


def _config(base_raw: dict, positions: list[float], strength: float) -> Config:
    return config_from_dict(
        apply_overrides(
            base_raw,
            [
                f"tapes.positions_m={[round(p, 6) for p in positions]}",
                f"tapes.break_strength_N={strength}",
            ],
        )
    )


def _load(cfg: Config) -> tuple[float, bool]:
    s = simulate_reduced(cfg, record=False).summary
    if s.stagnated or s.snatch_load_N is None or s.tapes_broken != s.tapes_total:
        return math.inf, False
    return float(s.snatch_load_N), True


def extraction_probability(cfg: Config, robust: Robust) -> dict[str, Any]:
    """Monte Carlo of one design under the tolerances: probability of full extraction (reduced model)."""
    from chuteline.sweep.spec import SweepSpec, build_cases, case_config
    from chuteline.sweep.stats import wilson_interval

    raw = cfg.to_dict()
    rng = np.random.default_rng(robust.seed)
    if robust.tolerances:
        spec = SweepSpec(
            base="-", mode="random", n_samples=robust.n_samples, seed=robust.seed, parameters=robust.tolerances
        )
        inputs = [c.inputs for c in build_cases(spec, raw)]
    else:
        inputs = [{} for _ in range(robust.n_samples)]
    n_ok, loads = 0, []
    for inp in inputs:
        c = case_config(raw, raw, inp) if inp else cfg
        if robust.strength_scatter > 0 and c.tapes.count:
            f = rng.uniform(1 - robust.strength_scatter, 1 + robust.strength_scatter, c.tapes.count)
            c = c.model_copy(
                update={
                    "tapes": c.tapes.model_copy(
                        update={"break_strength_N": tuple(float(x) for x in np.asarray(c.tapes.break_strength_N) * f)}
                    )
                }
            )
        load, full = _load(c)
        n_ok += full
        if full:
            loads.append(load)
    lo, hi = wilson_interval(n_ok, len(inputs))
    return {
        "n": len(inputs),
        "full_extractions": n_ok,
        "probability": n_ok / len(inputs),
        "probability_95ci": [lo, hi],
        "snatch_p50_N": float(np.percentile(loads, 50)) if loads else None,
        "snatch_p99_N": float(np.percentile(loads, 99)) if loads else None,
    }


def optimize(spec: OptimizeSpec, console: Any = None) -> dict[str, Any]:
    """Run the design search; returns the result mapping (also written by the CLI)."""
    from chuteline.studies.tape_strength import critical_strength

    base_raw = apply_overrides(load_raw(spec.base), spec.overrides)
    base = config_from_dict(base_raw)
    L, n, d = base.lines.length_m, spec.n_tapes, spec.min_spacing_m
    lo, hi = d, L - d
    if (hi - lo) < (n - 1) * d:
        raise ConfigError(f"n_tapes: {n} tapes {d} m apart do not fit on a {L} m line with {d} m to each end")
    g1 = [round(p, 6) for p in evenly_spaced_positions_m(n, L)]
    f_base = base.tapes.break_strength_N[0] if base.tapes.count else 1500.0
    s_lo, s_hi = spec.strength_N or [f_base, f_base]
    f_crit = None
    if spec.fcrit_band is not None:
        raw_g1 = apply_overrides(base_raw, [f"tapes.positions_m={g1}", f"tapes.break_strength_N={f_base}"])
        f_crit, _ = critical_strength(raw_g1, "reduced", 100.0, 20000.0)
        band = (spec.fcrit_band[0] * f_crit, spec.fcrit_band[1] * f_crit)
        s_lo, s_hi = (max(s_lo, band[0]), min(s_hi, band[1])) if spec.strength_N else band
        if not s_lo <= s_hi:
            raise ConfigError(f"strength_N and fcrit_band leave no strength (F_crit = {f_crit:.0f} N)")
    vary_strength = s_hi > s_lo
    rounds = []
    best: dict[str, Any] | None = None
    for _ in range(spec.robust.max_rounds):
        bounds = [(0.0, 1.0)] * n + ([(s_lo, s_hi)] if vary_strength else [])

        def decode(x: np.ndarray, s_hi: float = s_hi) -> tuple[list[float], float]:
            strength = float(x[n]) if vary_strength else s_hi
            return positions_from_unit(x[:n], lo, hi, d), strength

        def objective(x: np.ndarray, decode=decode) -> float:
            pos, strength = decode(x)
            load, full = _load(_config(base_raw, pos, strength))
            return load if full else _PENALTY_N

        slack = (hi - lo) - (n - 1) * d
        x0 = [min(1.0, max(0.0, (p - lo - k * d) / slack)) if slack > 0 else 0.0 for k, p in enumerate(g1)]
        if vary_strength:
            x0.append(s_lo + 0.5 * (s_hi - s_lo))
        res = differential_evolution(
            objective,
            bounds,
            maxiter=spec.maxiter,
            popsize=spec.popsize,
            seed=spec.seed,
            x0=np.array(x0),
            polish=False,
            tol=1e-6,
            updating="immediate",
        )
        pos, strength = decode(res.x)
        cfg = _config(base_raw, pos, strength)
        load, full = _load(cfg)
        mc = extraction_probability(cfg, spec.robust) if full else None
        ok = bool(full and mc and mc["probability"] >= spec.robust.probability)
        rounds.append(
            {
                "strength_upper_N": s_hi,
                "positions_m": pos,
                "strength_N": strength,
                "snatch_N": load,
                "full_extraction": full,
                "monte_carlo": mc,
                "robust": ok,
                "evaluations": int(res.nfev),
            }
        )
        best = rounds[-1]
        if ok or not vary_strength:
            break
        s_hi = max(s_lo, s_hi * (1 - spec.robust.backoff))
    assert best is not None
    # verify the winner and the evenly spaced layout on the verifying solver
    verify: dict[str, dict[str, Any]] = {}
    for name, pos, strength in (("best", best["positions_m"], best["strength_N"]), ("evenly_spaced", g1, f_base)):
        cfg = _config(base_raw, pos, strength)
        s = simulate(cfg, spec.verify_model).summary
        r = simulate_reduced(cfg, record=False).summary
        verify[name] = {
            "positions_m": pos,
            "strength_N": strength,
            f"snatch_{spec.verify_model}_N": s.snatch_load_N,
            "snatch_reduced_N": r.snatch_load_N,
            f"stagnated_{spec.verify_model}": s.stagnated,
            f"tapes_broken_{spec.verify_model}": s.tapes_broken,
            f"extraction_time_{spec.verify_model}_s": s.extraction_time_s,
        }
    key = f"snatch_{spec.verify_model}_N"
    gain = None
    best_load, even_load = verify["best"][key], verify["evenly_spaced"][key]
    if best_load is not None and even_load is not None:
        gain = 100 * (float(even_load) - float(best_load)) / float(even_load)
    return {
        "spec": json.loads(spec.model_dump_json()),
        "F_crit_N": f_crit,
        "rounds": rounds,
        "best": best,
        "verification": verify,
        "improvement_over_evenly_spaced_pct": gain,
        "best_config": _config(base_raw, best["positions_m"], best["strength_N"]).to_dict(),
    }


def write_optimize(result: dict[str, Any], folder: Path) -> None:
    """optimize.json and best.yaml (a config that `chuteline simulate` accepts)."""
    (folder / "optimize.json").write_text(json.dumps(result, indent=2, default=float))
    (folder / "best.yaml").write_text(yaml.safe_dump(result["best_config"], sort_keys=False))
