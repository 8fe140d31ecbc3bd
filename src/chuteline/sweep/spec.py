"""Sweep specification (YAML) and the cases it defines.

A spec names a base configuration (preset or YAML file), fixed overrides, the model, and the
parameters to vary, each by dotted path::

    base: paper-tapes6
    model: reduced
    mode: random          # or grid
    n_samples: 500
    seed: 20240611
    overrides:
      solver.t_end_s: 3.5
    parameters:
      pilot_chute.mass_kg: {dist: truncnormal, mean: 2.0, std: 0.1, low: 1.7, high: 2.3}
      pack.friction_N:     {dist: uniform, low: 350, high: 430}
      tapes.break_strength_N: {values: [1000, 1500, 2000]}

``grid`` mode takes the Cartesian product of every parameter's ``values`` (the last parameter
varies fastest). A grid may also hold distributions if ``n_samples`` is given: each grid point
is then run with the same ``n_samples`` Monte Carlo draws (common random numbers, so grid
points compare without sampling noise between them). ``random`` mode draws ``n_samples``
cases; a ``values`` parameter is then drawn uniformly from its list.

Reproducibility: each parameter has its own random stream, seeded by ``seed`` and the path
(``numpy.random.SeedSequence(seed, spawn_key=(crc32(path),))``); every draw is the inverse CDF of
one uniform number. So the same spec gives the same cases on any machine, adding a parameter
leaves the others' draws unchanged, and raising ``n_samples`` keeps the first cases (a resumed
sweep only runs the new ones).
"""

from __future__ import annotations

import hashlib
import itertools
import json
import math
import zlib
from dataclasses import dataclass
from pathlib import Path
from typing import Annotated, Any, Literal

import numpy as np
import yaml
from pydantic import BaseModel, Discriminator, Field, Tag, model_validator

from chuteline._base import SpecBase, non_finite
from chuteline.config import Config, apply_overrides, config_from_dict, derive, load_raw, validated
from chuteline.errors import ConfigError, quote
from chuteline.resources import MAX_CASES
from chuteline.sweep.paths import ParamPath, check_model_and_paths, parse_path, set_paths


class Values(SpecBase):
    """A list of values: the grid points, or a uniform choice in random mode."""

    values: list[Any] = Field(min_length=1, description="the values (numbers, or lists for list parameters)")

    @model_validator(mode="after")
    def _finite(self) -> Values:
        for i, v in enumerate(self.values):
            if non_finite(v):
                raise ValueError(f"values[{i}] = {quote(v)} is not a finite number")
        return self


class _Bounded(SpecBase):
    """A distribution on [low, high] (absolute bounds, in the parameter's units)."""

    dist: str
    low: float
    high: float

    @model_validator(mode="after")
    def _order(self) -> _Bounded:
        if not self.high > self.low:
            raise ValueError(f"high ({self.high}) must be > low ({self.low})")
        return self


class Uniform(_Bounded):
    """Uniform on [low, high]."""

    dist: Literal["uniform"]

    def ppf(self, u: np.ndarray) -> np.ndarray:
        return self.low + (self.high - self.low) * u


class Normal(SpecBase):
    """Normal with mean and standard deviation (a tolerance: std = tolerance / k)."""

    dist: Literal["normal"]
    mean: float
    std: float = Field(gt=0)

    def ppf(self, u: np.ndarray) -> np.ndarray:
        from scipy import stats  # here, not at import: scipy.stats costs seconds to import

        return stats.norm.ppf(u, loc=self.mean, scale=self.std)


class TruncNormal(_Bounded):
    """Normal truncated to [low, high]."""

    dist: Literal["truncnormal"]
    mean: float
    std: float = Field(gt=0)

    def ppf(self, u: np.ndarray) -> np.ndarray:
        from scipy import stats

        a, b = (self.low - self.mean) / self.std, (self.high - self.mean) / self.std
        return stats.truncnorm.ppf(u, a, b, loc=self.mean, scale=self.std)


def _kind(v: Any) -> str | None:
    if isinstance(v, dict):
        if "dist" in v:
            return v["dist"] if v["dist"] in ("uniform", "normal", "truncnormal") else None
        return "values"
    if isinstance(v, BaseModel):
        return getattr(v, "dist", "values")
    return None


Distribution = Uniform | Normal | TruncNormal
ParamSpec = Annotated[
    Annotated[Values, Tag("values")]
    | Annotated[Uniform, Tag("uniform")]
    | Annotated[Normal, Tag("normal")]
    | Annotated[TruncNormal, Tag("truncnormal")],
    Discriminator(
        _kind,
        custom_error_type="bad_parameter",
        custom_error_message="give {values: [...]} or {dist: uniform|normal|truncnormal, ...}",
    ),
]


class SweepSpec(SpecBase):
    """A sweep: base configuration, model, mode and the parameters to vary."""

    base: str = Field(description="preset name or YAML file (relative to the spec file)")
    overrides: dict[str, Any] = Field(default_factory=dict, description="dotted.path: value, fixed for all cases")
    model: str = Field("reduced", description="a registered model (chuteline.models.available_models())")
    mode: Literal["grid", "random"] = "grid"
    n_samples: int | None = Field(
        None, ge=1, le=MAX_CASES, description="random draws (per grid point in grid mode); cases in all <= 1e6"
    )
    seed: int = Field(0, ge=0, description="seed of the random draws")
    parameters: dict[str, ParamSpec] = Field(min_length=1)

    @model_validator(mode="after")
    def _check(self) -> SweepSpec:
        check_model_and_paths(self.model, self.parameters, self.overrides)
        if self.mode == "random" and self.n_samples is None:
            raise ValueError("n_samples: required in random mode")
        if self.mode == "grid":
            dists = [p for p, v in self.parameters.items() if not isinstance(v, Values)]
            if dists and self.n_samples is None:
                raise ValueError(
                    f"parameters.{dists[0]}: a distribution in grid mode needs n_samples "
                    "(the Monte Carlo draws at each grid point), or give values"
                )
            if not dists and self.n_samples is not None:
                raise ValueError(
                    "n_samples: a grid of values only has no random draws (drop n_samples or use mode: random)"
                )
        if self.n_cases > MAX_CASES:
            raise ValueError(
                f"the spec makes {self.n_cases:.3g} cases, more than the {MAX_CASES:,} one sweep may hold "
                "(split it into several sweeps)"
            )
        return self

    @property
    def n_cases(self) -> int:
        """Number of cases: grid points x draws per point (grid), or the draws (random)."""
        if self.mode == "random":
            return int(self.n_samples or 0)
        points = math.prod(len(v.values) for v in self.parameters.values() if isinstance(v, Values))
        return points * int(self.n_samples or 1)


def parse_spec(data: Any) -> SweepSpec:
    """Validate a mapping into a :class:`SweepSpec`; a one-line :class:`ConfigError` otherwise."""
    return validated(SweepSpec, data, "sweep spec", "must be a mapping (base:, parameters:, ...)")


def read_yaml(path: str | Path, what: str) -> Any:
    """Read a YAML file (with chuteline's float rules) or raise a one-line :class:`ConfigError`."""
    from chuteline.config import parse_yaml, read_text_file

    p = Path(path)
    data = parse_yaml(read_text_file(p, f"{what} {p}"), f"{what} {p}")
    if data is None:
        raise ConfigError(f"{what} {p}: the file is empty (or holds only comments)")
    if not isinstance(data, dict):
        raise ConfigError(f"{what} {p}: the file must hold a mapping of keys")
    return data


def load_spec(path: str | Path) -> SweepSpec:
    """Read and validate a sweep spec file."""
    return parse_spec(read_yaml(path, "sweep spec"))


def resolve_base(base: str, spec_dir: Path) -> str:
    """A base that names a file is taken relative to the spec's folder; a preset name as is."""
    cand = spec_dir / base
    if Path(base).suffix in (".yaml", ".yml", ".json") and not Path(base).is_absolute():
        return str(cand)
    return base


def base_mapping(
    base: str, spec_dir: Path, overrides: dict[str, Any], extra_sets: list[str] | tuple[str, ...] = ()
) -> tuple[dict[str, Any], Config]:
    """The raw base mapping with the spec's overrides and ``--set`` strings applied, validated.

    Returns
    -------
    (raw, config)
        ``raw`` is what each case's values are set on; ``config`` the validated base.
    """
    raw = apply_overrides(load_raw(resolve_base(base, spec_dir)), list(extra_sets))
    if overrides:
        raw = set_paths(raw, None, {parse_path(k, "overrides:"): v for k, v in overrides.items()})
    return raw, config_from_dict(raw)


@dataclass(frozen=True)
class Case:
    """One case of a sweep: its index, a key over everything that defines it, and its inputs."""

    case_id: int
    key: str
    inputs: dict[str, Any]


def _uniforms(seed: int, path: str, n: int) -> np.ndarray:
    ss = np.random.SeedSequence(entropy=seed, spawn_key=(zlib.crc32(path.encode()),))
    u = np.random.default_rng(ss).random(n)
    return np.where(u > 0.0, u, 2.0**-54)  # keep the inverse CDF finite


def _plain(v: Any) -> Any:
    if isinstance(v, np.generic):
        return v.item()
    return v


def draw(spec_param: Values | Distribution, path: str, seed: int, n: int) -> list[Any]:
    """``n`` draws of one parameter from its own stream (see the module docstring)."""
    u = _uniforms(seed, path, n)
    if isinstance(spec_param, Values):
        idx = np.minimum((u * len(spec_param.values)).astype(int), len(spec_param.values) - 1)
        return [copy_value(spec_param.values[i]) for i in idx]
    return [float(x) for x in spec_param.ppf(u)]


def copy_value(v: Any) -> Any:
    """A plain copy of a YAML value (lists copied)."""
    return [copy_value(x) for x in v] if isinstance(v, list) else _plain(v)


def case_key(base_raw: dict[str, Any], model: str, inputs: dict[str, Any]) -> str:
    """A hash of the base mapping, the model and a case's inputs: equal keys, equal runs."""
    text = json.dumps({"base": base_raw, "model": model, "inputs": inputs}, sort_keys=True, default=repr)
    return hashlib.sha256(text.encode()).hexdigest()[:24]


def build_cases(spec: SweepSpec, base_raw: dict[str, Any]) -> list[Case]:
    """Every case of a spec, in order (grid points major, Monte Carlo draws minor)."""
    grid_paths = [p for p, v in spec.parameters.items() if isinstance(v, Values)]
    dist_paths = [p for p, v in spec.parameters.items() if not isinstance(v, Values)]
    rows: list[dict[str, Any]] = []
    if spec.mode == "random":
        n = int(spec.n_samples or 0)
        cols = {p: draw(v, p, spec.seed, n) for p, v in spec.parameters.items()}
        rows = [{p: cols[p][i] for p in spec.parameters} for i in range(n)]
    else:
        lists = [[copy_value(x) for x in spec.parameters[p].values] for p in grid_paths]  # type: ignore[union-attr]
        points = list(itertools.product(*lists))
        if dist_paths:
            n = int(spec.n_samples or 0)
            cols = {p: draw(spec.parameters[p], p, spec.seed, n) for p in dist_paths}
            for point in points:
                for i in range(n):
                    row = dict(zip(grid_paths, point, strict=True))
                    row.update({p: cols[p][i] for p in dist_paths})
                    rows.append({p: row[p] for p in spec.parameters})
        else:
            rows = [dict(zip(grid_paths, point, strict=True)) for point in points]
    for r in rows:
        for v in r.values():
            if isinstance(v, float) and not math.isfinite(v):
                raise ConfigError("sweep spec: a draw is not finite (check the distribution)")
    return [Case(i, case_key(base_raw, spec.model, r), r) for i, r in enumerate(rows)]


def case_config(base_raw: dict[str, Any], base_resolved: dict[str, Any], inputs: dict[str, Any]) -> Config:
    """The validated config of one case (raises :class:`ConfigError` for an invalid value)."""
    return derive(base_raw, inputs, resolved=base_resolved)


def spec_text(spec: SweepSpec) -> str:
    """The spec as YAML (what a sweep folder keeps beside its results)."""
    return yaml.safe_dump(spec.model_dump(mode="json", exclude_none=True), sort_keys=False)


__all__ = [
    "Case",
    "Normal",
    "ParamPath",
    "SweepSpec",
    "TruncNormal",
    "Uniform",
    "Values",
    "base_mapping",
    "build_cases",
    "case_config",
    "case_key",
    "draw",
    "load_spec",
    "parse_spec",
]
