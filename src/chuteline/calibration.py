"""Calibration: fit unknown parameters to scalar targets and/or a measured tension trace.

Least squares (``scipy.optimize.least_squares``, trust-region reflective, bounds) on
normalised residuals:

- a scalar target (any numeric summary.json key, or ``tapes[i].t_break_s``-style per-tape
  keys): ``r = sqrt(weight) (model - value) / sigma``;
- a trace (CSV of time and bundle tension at the pilot-chute end): one residual per measured
  sample, ``r = (T_model(t_i) - T_meas(t_i)) / sigma_N``, with ``T_model(t_i)`` the model's
  tension averaged over the sensor window ``[t_i - h/2, t_i + h/2]`` (default ``h`` = the
  median sample interval: what an integrating data logger records). The average is the exact
  integral of the model on a fine grid that holds every stage switch of the reduced model, so
  it is continuous in the parameters even though the reduced model's tension jumps at every
  tape break; without that the finite-difference Jacobian would be noise.

A tension trace with pulses a few ms wide has a narrow basin: a pilot-chute mass 25 % off
shifts the tape breaks by ~10 ms, and pointwise residuals then only see that the pulses
miss. So the fit runs a continuation: first on both traces box-averaged over 50, 15 and 5 ms
(wide basin), then on the raw samples with the sensor window. Only the last stage's residuals
give the uncertainties.

Uncertainties (1 sigma): from the Jacobian J of the normalised residuals at the solution,
``cov = (J^T J)^-1 s^2`` with ``s^2 = sum(r^2) / (m - n)`` the residual variance (m residuals, n
parameters); with s^2 ~ 1 the sigmas given were right. When m <= n there is no residual
variance and the sigmas are the ones implied by the targets' sigmas alone (flagged). The
pseudo-inverse drops directions J cannot see: such parameters are reported unidentified.
A parameter that ends on a bound has no trustworthy uncertainty (flagged).
"""

from __future__ import annotations

import dataclasses
import math
import re
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd
import yaml
from pydantic import Field, model_validator
from scipy.optimize import least_squares

from chuteline._base import SpecBase
from chuteline.config import Config, derive, validated
from chuteline.errors import ChutelineError, ConfigError
from chuteline.sweep.paths import ParamPath, check_model_and_paths, get_path, parse_path

MAX_TRACE_BYTES = 256 * 2**20  # a measured trace larger than this is not read
MIN_USABLE_FRACTION = 0.5  # a trace with fewer finite (time, tension) rows than this is refused
_MISSING_RESIDUAL = 100.0  # a target the model does not produce (e.g. no extraction time: stagnated)
_TAPE_KEY = re.compile(r"^tapes\[(\d+)\]\.(t_reach_s|t_break_s|peak_tension_N|substage_b_ms)$")


class FitParameter(SpecBase):
    """A parameter to fit: initial value (default the base config's), bounds, typical scale."""

    initial: float | None = None
    low: float = -math.inf
    high: float = math.inf
    scale: float | None = Field(None, gt=0, description="typical size (least_squares x_scale); default |initial|")

    @model_validator(mode="after")
    def _bounds(self) -> FitParameter:
        if not self.high > self.low:
            raise ValueError(f"high ({self.high}) must be > low ({self.low})")
        if self.initial is not None and not self.low <= self.initial <= self.high:
            raise ValueError(f"initial ({self.initial}) must lie in [low, high] = [{self.low}, {self.high}]")
        return self


class ScalarTarget(SpecBase):
    """A summary scalar to match: value, its 1-sigma uncertainty (same units), a weight."""

    value: float
    sigma: float = Field(gt=0)
    weight: float = Field(1.0, gt=0, description="multiplies the squared residual (sigma_eff = sigma / sqrt(w))")


class TraceTarget(SpecBase):
    """A measured bundle-tension trace at the pilot-chute end (CSV)."""

    file: str = Field(description="CSV file (relative to the spec file)")
    time_column: str = "t_s"
    tension_column: str = "tension_N"
    sigma_N: float | None = Field(None, gt=0, description="1-sigma noise of a sample, N")
    t_min_s: float | None = Field(None, description="fit samples from this model time on, s")
    t_max_s: float | None = Field(None, description="fit samples up to this model time, s")
    time_offset_s: float = Field(0.0, description="added to the CSV times to get model time (0 = pilot-chute release)")
    sensor_window_s: float | None = Field(
        None, ge=0, description="averaging window of a sample, s; default the median interval; 0: pointwise"
    )
    continuation_s: list[float] = Field(
        default_factory=lambda: [0.05, 0.015, 0.005],
        description="box-average widths of the coarse fits before the final one, s (wide to narrow)",
    )


class FitOptions(SpecBase):
    """Options of ``least_squares``."""

    max_nfev: int = Field(200, ge=1, description="model evaluations per stage, at most")
    diff_step: float = Field(1e-4, gt=0, description="relative finite-difference step")
    xtol: float = Field(1e-8, gt=0)
    ftol: float = Field(1e-8, gt=0)
    gtol: float = Field(1e-8, gt=0)


class CalibrationSpec(SpecBase):
    """A calibration: base configuration, parameters to fit, targets."""

    base: str = Field(description="preset name or YAML file (relative to the spec file)")
    overrides: dict[str, Any] = Field(default_factory=dict)
    model: str = "reduced"
    parameters: dict[str, FitParameter] = Field(min_length=1)
    targets: dict[str, ScalarTarget] = Field(default_factory=dict)
    trace: TraceTarget | None = None
    fit: FitOptions = Field(default_factory=FitOptions)

    @model_validator(mode="after")
    def _check(self) -> CalibrationSpec:
        check_model_and_paths(self.model, self.parameters, self.overrides)
        if not self.targets and self.trace is None:
            raise ValueError("targets: give scalar targets, a trace, or both")
        if self.targets and self.trace is not None and self.trace.sigma_N is None:
            raise ValueError("trace.sigma_N: required with scalar targets (it weighs the trace against them)")
        return self


def parse_calibration_spec(data: Any) -> CalibrationSpec:
    """Validate a mapping into a :class:`CalibrationSpec` (one-line :class:`ConfigError` otherwise)."""
    return validated(
        CalibrationSpec, data, "calibration spec", "must be a mapping (base:, parameters:, targets:, trace:)"
    )


# ---------------------------------------------------------------- the model's trace


def _box_average(t: np.ndarray, y: np.ndarray, centres: np.ndarray, width: float) -> np.ndarray:
    """Average of the piecewise-linear y(t) over [c - w/2, c + w/2] clipped to [t0, t_end]."""
    cum = np.concatenate([[0.0], np.cumsum(0.5 * (y[1:] + y[:-1]) * np.diff(t))])
    a = np.clip(centres - 0.5 * width, t[0], t[-1])
    b = np.clip(centres + 0.5 * width, t[0], t[-1])
    span = b - a
    with np.errstate(invalid="ignore", divide="ignore"):
        avg = (np.interp(b, t, cum) - np.interp(a, t, cum)) / span
    return np.where(span > 0, avg, np.interp(centres, t, y))


def _dense_trace(solution: Any, t_hi: float, dt: float) -> tuple[np.ndarray, np.ndarray]:
    """Pilot-end tension of a continuous solution on a fine grid holding both sides of every switch."""
    grid = np.arange(0.0, t_hi + dt, dt)
    grid = grid[grid <= solution.t_final_s]
    sw = solution.switch_times_s
    switches = sw[(sw > 0.0) & (sw < grid[-1])]
    grid = np.unique(np.concatenate([grid, switches, switches - 1e-9]))
    return grid, solution(grid)["tension_pilot_end_N"]


@dataclasses.dataclass
class Evaluation:
    """One model run: its summary dict and its pilot-end tension on a fine time grid."""

    summary: dict[str, Any]
    t: np.ndarray | None = None
    tension_N: np.ndarray | None = None

    def trace_at(self, centres: np.ndarray, width: float) -> np.ndarray:
        """Tension averaged over ``width`` around each time (pointwise for width 0), N."""
        if self.t is None or self.tension_N is None:
            raise ChutelineError("no trace was computed")
        if width <= 0:
            return np.interp(centres, self.t, self.tension_N)
        return _box_average(self.t, self.tension_N, centres, width)


def evaluate(config: Config, model: str, trace_until_s: float | None = None, dt_s: float = 1e-4) -> Evaluation:
    """Run ``model``; with ``trace_until_s``, also return the pilot-end tension up to that time.

    A model with dense output (the reduced model, :class:`chuteline.models.Capabilities`) is
    sampled on a grid of step ``dt_s`` plus both sides of each stage switch; other models give
    their own time series (``record``), at their output step.
    """
    from chuteline.models import get_model

    m = get_model(model, "model")
    if m.capabilities.dense_output:
        from chuteline.results import review, snatch_peak_reached

        result = review(m.simulate(config, record=False))
        if not snatch_peak_reached(result.summary, config.solver.t_end_s):
            raise ChutelineError(
                f"solver.t_end_s = {config.solver.t_end_s:g} s ends before the snatch peak of a model run "
                "(line stretch at {:.4g} s): give the base a longer solver.t_end_s".format(
                    result.summary.extraction_time_s
                )
            )
        summary = result.summary_dict()
        if trace_until_s is None:
            return Evaluation(summary)
        t, T = _dense_trace(result.solution, trace_until_s, dt_s)
        return Evaluation(summary, t, T)
    from chuteline.models import simulate

    return _from_series(simulate(config, model), model, trace_until_s)


def _from_series(result: Any, model: str, trace_until_s: float | None) -> Evaluation:
    """The :class:`Evaluation` of a model without dense output: its summary and recorded series."""
    ev = Evaluation(result.summary_dict())
    if trace_until_s is not None:
        ts = result.timeseries
        if "tension_pilot_end_N" not in ts:
            raise ChutelineError(f"model {model!r} gives no tension_pilot_end_N time series")
        ev.t = np.asarray(ts["time"].values, dtype=float)
        ev.tension_N = np.asarray(ts["tension_pilot_end_N"].values, dtype=float)
    return ev


def model_trace(config: Config, times_s: np.ndarray, window_s: float, model: str = "reduced") -> np.ndarray:
    """The model's pilot-end tension at ``times_s`` as a sensor with ``window_s`` would record it, N.

    Useful to make a synthetic trace (add noise) or to compare a fit with a measurement.
    """
    times_s = np.asarray(times_s, dtype=float)
    dt = float(np.clip(window_s / 10, 2e-5, 1e-4)) if window_s > 0 else 1e-4
    ev = evaluate(config, model, float(times_s.max() + window_s), dt)
    return ev.trace_at(times_s, window_s)


# ---------------------------------------------------------------- summary targets


def target_value(summary: dict[str, Any], key: str) -> float | None:
    """A target's model value from a summary dict (None if the model gives none)."""
    m = _TAPE_KEY.match(key)
    if m:
        i = int(m[1])
        tapes = summary.get("tapes", [])
        if i >= len(tapes):
            raise ConfigError(f"targets.{key}: the config has {len(tapes)} tapes")
        v = tapes[i].get(m[2])
    else:
        if key not in summary or key in ("config", "tapes", "warnings", "model", "chuteline_version"):
            skip = ("config", "tapes", "warnings", "model", "chuteline_version")
            names = sorted(k for k in summary if k not in skip)
            raise ConfigError(f"targets.{key}: not a summary scalar (one of: {', '.join(names)}, tapes[i].t_break_s)")
        v = summary[key]
    if isinstance(v, bool):
        return float(v)
    return None if v is None else float(v)


# ---------------------------------------------------------------- the fit


@dataclasses.dataclass
class Trace:
    """A measured trace: model times (s) and tensions (N), its sample window and sigma."""

    t_s: np.ndarray
    tension_N: np.ndarray
    window_s: float
    sigma_N: float
    sigma_given: bool
    file: str


def read_trace(spec: TraceTarget, spec_dir: Path) -> Trace:
    """Read and window a trace CSV; times shifted by ``time_offset_s``, sorted."""
    path = Path(spec.file) if Path(spec.file).is_absolute() else spec_dir / spec.file
    if not path.is_file():
        raise ConfigError(f"trace.file {path}: no such file")
    if path.stat().st_size > MAX_TRACE_BYTES:
        raise ConfigError(
            f"trace.file {path}: larger than {MAX_TRACE_BYTES // 2**20} MiB (a trace is a CSV of samples)"
        )
    try:
        df = pd.read_csv(path)
    except (pd.errors.ParserError, UnicodeDecodeError, pd.errors.EmptyDataError, OSError, ValueError) as err:
        raise ConfigError(f"trace.file {path}: not a readable CSV ({type(err).__name__})") from None
    for col in (spec.time_column, spec.tension_column):
        if col not in df:
            raise ConfigError(
                f"trace.file {path}: no column {col!r} (columns: {', '.join(map(str, df.columns))}); "
                "set trace.time_column / trace.tension_column"
            )
    t = pd.to_numeric(df[spec.time_column], errors="coerce").to_numpy(float) + spec.time_offset_s
    y = pd.to_numeric(df[spec.tension_column], errors="coerce").to_numpy(float)
    ok = np.isfinite(t) & np.isfinite(y)
    if t.size and ok.sum() < MIN_USABLE_FRACTION * t.size:
        raise ConfigError(
            f"trace.file {path}: only {int(ok.sum())} of {t.size} rows hold finite numbers in both columns "
            f"(fewer than {MIN_USABLE_FRACTION:.0%}): is it the right file and column?"
        )
    if spec.t_min_s is not None:
        ok &= t >= spec.t_min_s
    if spec.t_max_s is not None:
        ok &= t <= spec.t_max_s
    t, y = t[ok], y[ok]
    order = np.argsort(t, kind="stable")
    t, y = t[order], y[order]
    if t.size < 3:
        raise ConfigError(f"trace.file {path}: fewer than 3 usable samples in the time window")
    if t[0] < 0:
        raise ConfigError(f"trace.file {path}: model times start at 0 (pilot-chute release); set trace.time_offset_s")
    if np.any(np.diff(t) <= 0):
        raise ConfigError(f"trace.file {path}: repeated sample times")
    window = float(np.median(np.diff(t))) if spec.sensor_window_s is None else spec.sensor_window_s
    return Trace(t, y, window, spec.sigma_N or 1.0, spec.sigma_N is not None, str(path))


@dataclasses.dataclass
class CalibrationResult:
    """The fit: values, 1-sigma uncertainties, correlations, residuals, the calibrated config."""

    names: list[str]
    initial: np.ndarray
    values: np.ndarray
    sigmas: np.ndarray
    correlation: np.ndarray
    at_bound: list[bool]
    identified: list[bool]
    residual_variance: float | None
    scalar_residuals: list[dict[str, Any]]
    trace_stats: dict[str, Any] | None
    cost: float
    n_residuals: int
    nfev: int
    stages: list[dict[str, Any]]
    message: str
    success: bool
    config: Config
    wall_s: float
    trace: Trace | None = None
    fitted_trace_N: np.ndarray | None = None
    initial_trace_N: np.ndarray | None = None

    def to_dict(self) -> dict[str, Any]:
        """JSON-able report (no arrays of the trace)."""

        def f(x: float) -> float | None:
            return float(x) if math.isfinite(float(x)) else None

        return {
            "parameters": {
                n: {
                    "initial": f(self.initial[i]),
                    "value": f(self.values[i]),
                    "sigma": f(self.sigmas[i]),
                    "at_bound": self.at_bound[i],
                    "identified": self.identified[i],
                }
                for i, n in enumerate(self.names)
            },
            "correlation": [[f(v) for v in row] for row in self.correlation],
            "residual_variance": self.residual_variance,
            "uncertainty_scaled_by_residual_variance": self.residual_variance is not None,
            "scalar_targets": self.scalar_residuals,
            "trace": self.trace_stats,
            "cost": self.cost,
            "n_residuals": self.n_residuals,
            "nfev": self.nfev,
            "stages": self.stages,
            "message": self.message,
            "success": self.success,
            "wall_s": self.wall_s,
        }


def covariance(jac: np.ndarray, residuals: np.ndarray) -> tuple[np.ndarray, float | None, list[bool]]:
    """Parameter covariance from the Jacobian of normalised residuals.

    Returns
    -------
    (cov, s2, identified)
        ``cov = pinv(J^T J) s2`` with ``s2 = sum(r^2) / (m - n)`` (None and unscaled when
        m <= n); ``identified[i]`` is False for a parameter in a direction J does not see
        (its variance is then inf).
    """
    m, n = jac.shape
    _, sv, vt = np.linalg.svd(jac, full_matrices=True)
    sv = np.concatenate([sv, np.zeros(n - sv.size)])  # m < n: the missing directions are unseen
    tol = np.finfo(float).eps * max(m, n) * (sv[0] if sv.size else 0.0)
    keep = sv > tol
    inv = (vt[keep].T / sv[keep] ** 2) @ vt[keep]
    s2 = float(residuals @ residuals / (m - n)) if m > n else None
    cov = inv * (s2 if s2 is not None else 1.0)
    identified = [True] * n
    for k in np.nonzero(~keep)[0]:
        for idx in np.nonzero(np.abs(vt[k]) > 1e-6)[0]:
            identified[int(idx)] = False
    for j in range(n):
        if not identified[j]:
            cov[j, :] = cov[:, j] = math.nan
            cov[j, j] = math.inf
    return cov, s2, identified


def calibrate(
    spec: CalibrationSpec,
    spec_dir: str | Path = ".",
    log: Callable[[str], None] | None = None,
    workers: int | None = 1,
) -> CalibrationResult:
    """Fit the spec's parameters to its targets by least squares; see the module docstring.

    Parameters
    ----------
    spec
        The validated calibration spec.
    spec_dir
        Folder that relative paths in the spec (base file, trace CSV) are taken from.
    log
        Called with one line per stage (progress), or None.
    workers
        Processes for the runs of a finite-difference Jacobian (one per parameter), through
        :func:`~chuteline.models.simulate_many` (1: this one, None: every core), for a model
        without dense output (the lumped model); the reduced model's trace comes from its
        dense output, one run at a time. The fit does not depend on it.

    Returns
    -------
    CalibrationResult
    """
    from chuteline.sweep.spec import base_mapping

    t_start = time.perf_counter()
    spec_dir = Path(spec_dir)
    base_raw, base_cfg = base_mapping(spec.base, spec_dir, spec.overrides)
    resolved = base_cfg.to_dict()
    paths = [parse_path(p) for p in spec.parameters]
    names = [p.text for p in paths]
    x0 = np.empty(len(paths))
    for i, (p, fp) in enumerate(zip(paths, spec.parameters.values(), strict=True)):
        base_v = get_path(resolved, p)
        if fp.initial is None and not isinstance(base_v, (int, float)):
            raise ConfigError(f"parameters.{p.text}: the base value {base_v!r} is not a number; give initial")
        x0[i] = float(fp.initial if fp.initial is not None else base_v)
        if not fp.low <= x0[i] <= fp.high:
            raise ConfigError(f"parameters.{p.text}: initial {x0[i]} outside [{fp.low}, {fp.high}]")
    lo = np.array([fp.low for fp in spec.parameters.values()])
    hi = np.array([fp.high for fp in spec.parameters.values()])
    x_scale = np.array(
        [fp.scale or (abs(x) if x != 0 else 1.0) for fp, x in zip(spec.parameters.values(), x0, strict=True)]
    )
    trace = read_trace(spec.trace, spec_dir) if spec.trace is not None else None
    widths: list[float] = []
    if trace is not None:
        widths = [w for w in (spec.trace.continuation_s if spec.trace else []) if w > trace.window_s] + [trace.window_s]
        need = float(trace.t_s[-1] + 0.5 * max(widths))
        if base_cfg.solver.t_end_s < need:
            raise ConfigError(
                f"solver.t_end_s = {base_cfg.solver.t_end_s} s ends before the trace (needs >= {need:.3f} s): "
                "set it in overrides"
            )
        dt_fine = float(np.clip(trace.window_s / 10, 2e-5, 1e-4)) if trace.window_s > 0 else 1e-4
    targets = list(spec.targets.items())

    def config_at(x: np.ndarray) -> Config:
        return derive(base_raw, {p.text: float(v) for p, v in zip(paths, x, strict=True)}, resolved=resolved)

    trace_until = float(trace.t_s[-1] + 0.5 * max(widths)) if trace else None
    ran: dict[bytes, Evaluation] = {}  # runs made ahead, together, for a Jacobian's points

    def run(x: np.ndarray) -> Evaluation:
        ahead = ran.pop(np.asarray(x, dtype=float).tobytes(), None)
        if ahead is not None:
            return ahead
        try:
            cfg = config_at(x)
        except ConfigError as err:
            raise ChutelineError(f"at {dict(zip(names, x.tolist(), strict=True))}: {err}") from None
        return evaluate(cfg, spec.model, trace_until, dt_fine if trace else 1e-4)

    def jacobian_map(f: Callable[[np.ndarray], Any], points: Any) -> list[Any]:
        """least_squares' map over a Jacobian's points: their runs first, all at once, then ``f``."""
        from chuteline.studies._common import simulate_all

        xs = [np.asarray(x, dtype=float) for x in points]
        ok: list[tuple[np.ndarray, Config]] = []
        for x in xs:
            try:
                ok.append((x, config_at(x)))
            except ConfigError:  # left to run(), which says where
                pass
        results = simulate_all([c for _, c in ok], spec.model, workers=workers, record=True)
        for (x, _), r in zip(ok, results, strict=True):
            ran[x.tobytes()] = _from_series(r, spec.model, trace_until)
        return [f(x) for x in xs]

    from chuteline.models import get_model

    ahead = workers != 1 and not get_model(spec.model, "model").capabilities.dense_output

    def scalar_res(ev: Evaluation) -> np.ndarray:
        out = np.empty(len(targets))
        for j, (key, tg) in enumerate(targets):
            v = target_value(ev.summary, key)
            out[j] = _MISSING_RESIDUAL if v is None else math.sqrt(tg.weight) * (v - tg.value) / tg.sigma
        return out

    def stage_data(width: float, final: bool) -> tuple[np.ndarray, np.ndarray]:
        assert trace is not None
        if final:
            return trace.t_s, trace.tension_N
        sel = (trace.t_s - 0.5 * width >= trace.t_s[0]) & (trace.t_s + 0.5 * width <= trace.t_s[-1])
        return trace.t_s[sel], _box_average(trace.t_s, trace.tension_N, trace.t_s[sel], width)

    nfev = 0
    stages: list[dict[str, Any]] = []
    x = x0.copy()
    plan = [(w, k == len(widths) - 1) for k, w in enumerate(widths)] or [(0.0, True)]
    res = None
    for width, final in plan:
        tc, yc = stage_data(width, final) if trace is not None else (np.empty(0), np.empty(0))

        def fun(xv: np.ndarray, width: float = width, tc: np.ndarray = tc, yc: np.ndarray = yc) -> np.ndarray:
            nonlocal nfev
            nfev += 1
            ev = run(xv)
            parts = [scalar_res(ev)]
            if trace is not None:
                parts.append((ev.trace_at(tc, width) - yc) / trace.sigma_N)
            return np.concatenate(parts)

        res = least_squares(
            fun,
            x,
            bounds=(lo, hi),
            x_scale=x_scale,
            diff_step=spec.fit.diff_step,
            max_nfev=spec.fit.max_nfev,
            xtol=spec.fit.xtol,
            ftol=spec.fit.ftol,
            gtol=spec.fit.gtol,
            method="trf",
            workers=jacobian_map if ahead else None,
        )
        x = res.x
        stage = {"window_s": width if trace is not None else None, "x": x.tolist(), "cost": float(res.cost),
                 "nfev": int(res.nfev), "status": int(res.status)}  # fmt: skip
        stages.append(stage)
        if log is not None:
            vals = ", ".join(f"{n} = {v:.6g}" for n, v in zip(names, x, strict=True))
            what = f"window {1e3 * width:g} ms" if trace is not None else "scalars"
            log(f"stage {len(stages)} ({what}): {vals}; cost {res.cost:.4g}, {res.nfev} evaluations")
    assert res is not None
    cov, s2, identified = covariance(res.jac, res.fun)
    sig = np.sqrt(np.clip(np.diag(cov), 0, None))
    with np.errstate(invalid="ignore", divide="ignore"):
        corr = cov / np.outer(sig, sig)
    at_bound = [bool(a != 0) for a in res.active_mask]

    ev = run(x)
    scal = []
    for key, tg in targets:
        v = target_value(ev.summary, key)
        scal.append({
            "target": key, "value": tg.value, "sigma": tg.sigma, "weight": tg.weight, "model": v,
            "residual": None if v is None else v - tg.value,
            "normalised": None if v is None else math.sqrt(tg.weight) * (v - tg.value) / tg.sigma,
        })  # fmt: skip
    trace_stats = fitted = initial_tr = None
    if trace is not None:
        fitted = ev.trace_at(trace.t_s, trace.window_s)
        initial_tr = run(x0).trace_at(trace.t_s, trace.window_s)
        r = fitted - trace.tension_N
        trace_stats = {
            "file": trace.file,
            "n_samples": int(trace.t_s.size),
            "window_s": trace.window_s,
            "sigma_N": trace.sigma_N if trace.sigma_given else None,
            "rms_residual_N": float(np.sqrt(np.mean(r**2))),
            "mean_residual_N": float(np.mean(r)),
            "max_abs_residual_N": float(np.max(np.abs(r))),
            "initial_rms_residual_N": float(np.sqrt(np.mean((initial_tr - trace.tension_N) ** 2))),
        }
    cfg = config_at(x)
    return CalibrationResult(
        names=names, initial=x0, values=x, sigmas=sig, correlation=corr, at_bound=at_bound,
        identified=identified, residual_variance=s2, scalar_residuals=scal, trace_stats=trace_stats,
        cost=float(res.cost), n_residuals=int(res.fun.size), nfev=nfev, stages=stages,
        message=str(res.message), success=bool(res.success), config=cfg,
        wall_s=time.perf_counter() - t_start, trace=trace, fitted_trace_N=fitted, initial_trace_N=initial_tr,
    )  # fmt: skip


# ---------------------------------------------------------------- writing


def calibrated_yaml(result: CalibrationResult, spec_file: str = "") -> str:
    """The calibrated config as YAML, headed by the fitted values and their uncertainties."""
    lines = [f"# calibrated by chuteline calibrate {spec_file}".rstrip()]
    for n, v, s in zip(result.names, result.values, result.sigmas, strict=True):
        lines.append(f"#   {n} = {v:.6g} +- {s:.2g} (1 sigma)")
    data = result.config.to_dict()
    if not data["name"].endswith("-calibrated"):
        data["name"] = f"{data['name']}-calibrated"
    return "\n".join(lines) + "\n" + yaml.safe_dump(data, sort_keys=False)


def plot_trace_fit(result: CalibrationResult, path: Path) -> Path | None:
    """Measured vs initial and fitted model trace, and the residuals (PNG)."""
    if result.trace is None or result.fitted_trace_N is None:
        return None
    from chuteline.plots._figure import new_figure

    tr = result.trace
    fig = new_figure(7.5, 5.5, dpi=120)
    ax, axr = fig.subplots(2, 1, sharex=True, gridspec_kw={"height_ratios": [3, 1]})
    ax.plot(tr.t_s, tr.tension_N, ".", ms=2, color="0.5", label="measured")
    if result.initial_trace_N is not None:
        ax.plot(tr.t_s, result.initial_trace_N, "--", lw=0.8, color="#c44e52", label="initial")
    ax.plot(tr.t_s, result.fitted_trace_N, "-", lw=1.0, color="#3b6ea8", label="fitted")
    ax.set_ylabel("tension at pilot-chute end [N]")
    ax.legend(loc="upper left", fontsize=8)
    axr.plot(tr.t_s, result.fitted_trace_N - tr.tension_N, ".", ms=2, color="#3b6ea8")
    axr.axhline(0, color="k", lw=0.5)
    axr.set_xlabel("time [s]")
    axr.set_ylabel("residual [N]")
    fig.savefig(path)
    return path


def load_calibration_spec(path: str | Path) -> CalibrationSpec:
    """Read and validate a calibration spec file."""
    from chuteline.sweep.spec import read_yaml

    return parse_calibration_spec(read_yaml(path, "calibration spec"))


__all__ = [
    "CalibrationResult",
    "CalibrationSpec",
    "ParamPath",
    "calibrate",
    "calibrated_yaml",
    "covariance",
    "evaluate",
    "load_calibration_spec",
    "model_trace",
    "parse_calibration_spec",
    "plot_trace_fit",
    "read_trace",
]
