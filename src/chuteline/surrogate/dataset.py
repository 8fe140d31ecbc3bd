r"""Training data: tape configurations, solver fields (cached as .npz), point sampling, splits.

Configurations. A base configuration (a preset) is fixed; only the tapes vary. Each sampled
configuration draws (with a seeded generator):

- a tape count from ``tape_count`` (default 0 to 6), each count in turn so that every count is
  represented: configuration 0 has no tapes (the only one: copies of it would leak into the
  held-out set), configuration i >= 1 has ``1 + (i - 1) mod hi`` tapes;
- positions (m from the pilot-chute end) uniformly in ``positions_m`` with at least
  ``min_spacing_m`` between neighbours (default 2 m, the paper's advice, Sect. 3.3), by the
  gap trick: n sorted uniform draws on [0, span - (n - 1) d], plus k d;
- break strengths (bundle N) in ``strengths_N``: with probability 1/2 one value for all tapes
  (as in the paper's studies), else one per tape.

Configuration 0 has no tapes and is always trained on. With ``paper_g1_test`` the paper's G1
layout (6 tapes at k L / 7, 1500 N, Table 5) is added to the held-out test set.

A design space of one's own (:mod:`chuteline.surrogate.design_space`, ``train --vary``) adds
``scalars``: every configuration, configuration 0 included, draws each varied scalar uniformly
in its range, from a generator of its own (seeded by ``seed``), so that the tape draws are those
of a tape-only data set. With ``fixed_tapes`` no tape varies: every configuration keeps the
base's tapes (and there is no G1 layout).

Fields. Each configuration is run once with the lumped-mass model (its fields tension_N, alpha,
v_y on (time, s), MODEL.md section 5) up to ``t_max_s`` and once with the reduced model (its
tape events, the features of :mod:`chuteline.surrogate.features`). Results are cached per
configuration as ``cfg_<index>_<hash>.npz`` (float32 fields, JSON metadata; no pickles); the
hash covers the configuration and the solvers' source, so a changed solver is run again.

Splits. The tape models are split by configuration into train / validation / test, never by
point. A single-configuration data set (``paper-a``: one configuration, no tapes) is split by
grid point instead (``point_split`` fractions).

Points. Training points are grid points of the solver field (no interpolation error): a
fraction uniformly over the (t, s) grid and the rest near the known events (the lumped run's
tape reach and break times, line stretch, snatch and peak inflation times): t = t_event + N(0,
``event_width_s``^2) snapped to the grid, s uniform, or for tape events half of them within
+-0.05 of the tape, and for line events 30 % of them in s >= 0.9 (the pilot-chute end, where
the peak inflation tension is read) and 20 % on the end nodes s = 0 and s = 1 (where dv at
line stretch is read).
"""

from __future__ import annotations

import hashlib
import json
import math
from collections.abc import Callable
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from chuteline.config import Config, apply_overrides, config_from_dict, derive, load_raw
from chuteline.errors import ChutelineError
from chuteline.surrogate.design_space import Vary, draw_scalars, flatten, scalars_from_lists, with_scalars
from chuteline.surrogate.features import (
    FeatureSpec,
    TapeEvents,
    events_from_summary,
    state_features,
    tape_features,
)
from chuteline.tapes import evenly_spaced_positions_m, tape_s_norm

#: Variables taken from the solver field, in target-column order.
FIELD_VARS = ("alpha", "tension_N", "v_y_m_s")


@dataclass(frozen=True)
class DataSpec:
    """How the training data are made (stored in model.json so they can be remade).

    Attributes
    ----------
    base : preset name or file of the base configuration (everything but the tapes);
        ``default`` takes the package defaults.
    n_configs : number of sampled configurations (including configuration 0, no tapes).
    tape_count, positions_m, min_spacing_m, strengths_N : the sampled design range.
    n_nodes : lumped-model node count for every configuration (None: the base's).
    t_max_s : end of the trained time range, s (T_max of t_norm).
    output_dt_s : time step of the stored field, s.
    points_per_config : training points drawn per configuration.
    event_fraction : fraction of points drawn near events.
    event_width_s : standard deviation of the time offset of event points, s.
    val_fraction, test_fraction : configuration split (tape data).
    point_split : (val, test) fractions of grid points for a single-configuration data set.
    paper_g1_test : add the paper's G1 layout at 1500 N to the test set.
    seed : seed of every random draw.
    overrides : ``--set``-style overrides applied to the base.
    scalars : varied scalars of the design space, ``(key, lo, hi)`` each (key's units).
    fixed_tapes : keep the base's tapes in every configuration (no tape is drawn).
    """

    base: str = "paper-notape"
    n_configs: int = 640
    tape_count: tuple[int, int] = (0, 6)
    positions_m: tuple[float, float] = (2.0, 22.0)
    min_spacing_m: float = 2.0
    strengths_N: tuple[float, float] = (1000.0, 2000.0)
    n_nodes: int | None = 122
    t_max_s: float = 1.5
    output_dt_s: float = 1e-3
    points_per_config: int = 30000
    event_fraction: float = 0.5
    event_width_s: float = 0.01
    val_fraction: float = 0.1
    test_fraction: float = 0.15
    point_split: tuple[float, float] = (0.1, 0.1)
    paper_g1_test: bool = True
    seed: int = 0
    overrides: tuple[str, ...] = field(default_factory=tuple)
    scalars: tuple[tuple[str, float, float], ...] = ()
    fixed_tapes: bool = False

    def to_dict(self) -> dict[str, Any]:
        d = asdict(self)
        for k, v in d.items():
            if isinstance(v, tuple):
                d[k] = [list(x) if isinstance(x, tuple) else x for x in v]
        return d

    @classmethod
    def from_dict(cls, d: dict[str, Any]) -> DataSpec:
        d = dict(d)
        for k in ("tape_count", "positions_m", "strengths_N", "point_split", "overrides"):
            if k in d and d[k] is not None:
                d[k] = tuple(d[k])
        d["scalars"] = tuple((str(k), float(lo), float(hi)) for k, lo, hi in d.get("scalars") or ())
        return cls(**d)

    @property
    def varied(self) -> tuple[Vary, ...]:
        """The varied scalars as :class:`~chuteline.surrogate.design_space.Vary`."""
        return scalars_from_lists(self.scalars)

    @property
    def single_config(self) -> bool:
        return self.n_configs == 1


@dataclass
class ConfigRecord:
    """One configuration's solver field and events.

    ``T``, ``alpha``, ``v_y`` have shape (len(t), len(s)); ``events`` are the lumped run's
    (reference, used for sampling and metrics), ``reduced`` the reduced model's (features).
    """

    index: int
    config: Config
    t: np.ndarray
    s: np.ndarray
    alpha: np.ndarray
    T: np.ndarray
    v_y: np.ndarray
    events: TapeEvents
    reduced: TapeEvents | None
    summary: dict[str, Any]


# ---------------------------------------------------------------- configurations


def base_config(spec: DataSpec) -> Config:
    """The base configuration with ``spec.overrides``, then the data's settings (node count, end
    time) and no tapes (its own with ``fixed_tapes``), applied to its mapping as a file's values."""
    raw = apply_overrides({} if spec.base == "default" else load_raw(spec.base), spec.overrides)
    updates: dict[str, Any] = {} if spec.fixed_tapes else {"tapes.positions_m": [], "tapes.break_strength_N": []}
    if spec.n_nodes is not None:
        updates["lumped.n_nodes"] = spec.n_nodes
    updates["lumped.output_dt_s"] = spec.output_dt_s
    updates["solver.t_end_s"] = spec.t_max_s
    return derive(raw, updates)


def with_tapes(base: Config, positions_m: list[float], strengths_N: list[float], name: str) -> Config:
    """``base`` with the given tapes (validated); the base's other per-tape values (the tapes'
    stretch at break) are kept when the positions are the base's own, else left out (rigid)."""
    d = base.to_dict()
    old = d.get("tapes") or {}
    tapes: dict[str, Any] = {"positions_m": list(positions_m), "break_strength_N": list(strengths_N)}
    if list(old.get("positions_m") or []) == list(positions_m) and old.get("stretch_at_break_m") is not None:
        tapes["stretch_at_break_m"] = old["stretch_at_break_m"]
    d["tapes"] = tapes
    d["name"] = name
    return config_from_dict(d)


def sample_positions(rng: np.random.Generator, n: int, lo: float, hi: float, spacing: float) -> list[float]:
    """n sorted positions in [lo, hi] at least ``spacing`` apart (uniform on that set), m."""
    if n == 0:
        return []
    free = (hi - lo) - (n - 1) * spacing
    if free < 0:
        raise ChutelineError(f"{n} tapes at {spacing} m spacing do not fit in positions [{lo}, {hi}] m")
    u = np.sort(rng.uniform(0.0, free, size=n))
    return [round(float(lo + u[k] + k * spacing), 3) for k in range(n)]


def sample_configs(spec: DataSpec) -> tuple[list[Config], dict[str, list[int]]]:
    """The configurations and the split {"train", "val", "test"} (lists of indices)."""
    base = base_config(spec)
    rng = np.random.default_rng(spec.seed)
    if spec.fixed_tapes:
        configs = _fixed_tape_configs(base, spec)
    else:
        configs = _tape_configs(base, spec, rng)
    if spec.single_config:
        return configs, {"train": [0], "val": [0], "test": [0]}
    rest = rng.permutation(np.arange(1, spec.n_configs)).tolist()
    n_test = max(1, round(spec.test_fraction * spec.n_configs))
    n_val = max(1, round(spec.val_fraction * spec.n_configs))
    split = {
        "test": sorted(rest[:n_test]),
        "val": sorted(rest[n_test : n_test + n_val]),
        "train": sorted([0, *rest[n_test + n_val :]]),
    }
    if spec.paper_g1_test and spec.tape_count[1] >= 6 and not spec.fixed_tapes:
        L = base.lines.length_m
        g1 = [round(p, 3) for p in evenly_spaced_positions_m(6, L)]
        if min(g1) >= spec.positions_m[0] and max(g1) <= spec.positions_m[1]:
            fb_g1 = min(max(1500.0, spec.strengths_N[0]), spec.strengths_N[1])
            g1_base = with_scalars(base, {v.key: _clip(_flat_value(base, v.key), v) for v in spec.varied})
            configs.append(with_tapes(g1_base, g1, [fb_g1] * 6, "paper-G1"))
            split["test"].append(len(configs) - 1)
    return configs, split


def _flat_value(config: Config, key: str) -> float:
    return float(flatten(config.to_dict())[key])


def _clip(x: float, v: Vary) -> float:
    return min(max(x, v.lo), v.hi)


def _scalar_draws(spec: DataSpec) -> list[dict[str, float]]:
    """One draw of the varied scalars per configuration (empty dicts without any)."""
    rng = np.random.default_rng([spec.seed, 7])  # apart from the tapes' generator
    return [draw_scalars(rng, spec.varied) for _ in range(spec.n_configs)]


def _fixed_tape_configs(base: Config, spec: DataSpec) -> list[Config]:
    """The base's tapes in every configuration, the varied scalars drawn."""
    draws = _scalar_draws(spec)
    tp = base.tapes
    return [
        with_tapes(with_scalars(base, draws[i]), tp.positions_m, tp.break_strength_N, f"cfg{i:03d}")
        for i in range(spec.n_configs)
    ]


def _tape_configs(base: Config, spec: DataSpec, rng: np.random.Generator) -> list[Config]:
    """Configuration 0 without tapes, then drawn tape layouts (module docstring); scalars drawn."""
    draws = _scalar_draws(spec)
    configs = [with_tapes(with_scalars(base, draws[0]), [], [], "cfg000-notape")]
    lo_n, hi_n = spec.tape_count
    lo_c = max(lo_n, 1) if hi_n > 0 else 0  # configuration 0 is the one without tapes
    for i in range(1, spec.n_configs):
        n = lo_c + (i - 1) % (hi_n - lo_c + 1)  # every count in turn: all are covered
        pos = sample_positions(rng, n, *spec.positions_m, spec.min_spacing_m)
        if rng.random() < 0.5:
            fb = [round(float(rng.uniform(*spec.strengths_N)), -1)] * n
        else:
            fb = [round(float(x), -1) for x in rng.uniform(*spec.strengths_N, size=n)]
        configs.append(with_tapes(with_scalars(base, draws[i]), pos, fb, f"cfg{i:03d}-{n}tapes"))
    return configs


def solver_fingerprint() -> str:
    """Hash of the source the solvers run (:func:`chuteline.models.source_fingerprint`), so that a
    changed solver or any physics module it imports invalidates the cache."""
    from chuteline.models import source_fingerprint

    return source_fingerprint(("lumped", "reduced"))


def config_hash(config: Config, salt: str = "") -> str:
    """Short hash of a configuration's resolved parameters and ``salt`` (cache key)."""
    d = config.to_dict()
    d.pop("name", None)
    return hashlib.sha1((json.dumps(d, sort_keys=True) + salt).encode()).hexdigest()[:10]


# ---------------------------------------------------------------- solver runs and cache

Simulator = Callable[[Config], Any]


def _default_lumped(config: Config) -> Any:
    from chuteline.models.lumped import simulate_lumped

    return simulate_lumped(config)


def _default_reduced(config: Config) -> Any:
    from chuteline.models.reduced import simulate_reduced

    return simulate_reduced(config, record=False)  # the events only: no time series


def run_config(
    index: int,
    config: Config,
    t_max_s: float,
    simulate: Simulator | None = None,
    simulate_reduced: Simulator | None = None,
    field_result: Any = None,
) -> ConfigRecord:
    """Run the field model (and the reduced model for events) for one configuration.

    ``field_result`` is the field model's result when it was run elsewhere (a worker of
    :func:`chuteline.simulate_many`); then only the reduced model runs here.
    """
    res = field_result if field_result is not None else (simulate or _default_lumped)(config)
    if res.fields is None:
        raise ChutelineError("the field model returned no fields (time, s_norm)")
    ds = res.fields.sel(time=res.fields["time"] <= t_max_s + 1e-12)
    t = np.asarray(ds["time"].values, dtype=np.float64)
    s = np.asarray(ds["s_norm"].values, dtype=np.float64)
    arrays = {v: np.asarray(ds[v].transpose("time", "s_norm").values, dtype=np.float32) for v in FIELD_VARS}
    red = (simulate_reduced or _default_reduced)(config)
    summary = _summary_dict(res.summary)
    return ConfigRecord(
        index=index,
        config=config,
        t=t,
        s=s,
        alpha=arrays["alpha"],
        T=arrays["tension_N"],
        v_y=arrays["v_y_m_s"],
        events=events_from_summary(res.summary),
        reduced=events_from_summary(red.summary),
        summary=summary,
    )


def _summary_dict(summary: Any) -> dict[str, Any]:
    keys = (
        "extraction_time_s",
        "straightening_dv_m_s",
        "snatch_load_N",
        "snatch_time_s",
        "peak_inflation_tension_N",
        "peak_inflation_time_s",
        "stagnated",
    )
    out = {k: getattr(summary, k, None) for k in keys}
    out["tapes"] = [
        {
            "position_m": e.position_m,
            "break_strength_N": e.break_strength_N,
            "t_reach_s": e.t_reach_s,
            "t_break_s": e.t_break_s,
            "peak_tension_N": e.peak_tension_N,
            "t_release_s": e.t_release_s,
            "peak_tension_above_N": e.peak_tension_above_N,
            "peak_tension_above_time_s": e.peak_tension_above_time_s,
        }
        for e in summary.tapes
    ]
    return out


def save_record(path: Path, rec: ConfigRecord) -> None:
    """Write a record as .npz: float32 fields and a JSON metadata string (no pickles)."""
    meta = {
        "index": rec.index,
        "config": rec.config.to_dict(),
        "events": rec.events.to_dict(),
        "reduced": rec.reduced.to_dict() if rec.reduced is not None else None,
        "summary": rec.summary,
    }
    tmp = path.with_suffix(".tmp.npz")
    np.savez_compressed(tmp, t=rec.t, s=rec.s, alpha=rec.alpha, T=rec.T, v_y=rec.v_y, meta=np.array(json.dumps(meta)))
    tmp.replace(path)


def _events(d: dict[str, Any]) -> TapeEvents:
    return TapeEvents(tuple(d["t_reach_s"]), tuple(d["t_break_s"]), d["extraction_time_s"])


def _events_or_none(d: dict[str, Any] | None) -> TapeEvents | None:
    return None if d is None else _events(d)


def load_record(path: Path) -> ConfigRecord:
    """Read a record written by :func:`save_record`."""
    with np.load(path, allow_pickle=False) as z:
        meta = json.loads(str(z["meta"]))
        return ConfigRecord(
            index=meta["index"],
            config=config_from_dict(meta["config"]),
            t=z["t"],
            s=z["s"],
            alpha=z["alpha"],
            T=z["T"],
            v_y=z["v_y"],
            events=_events(meta["events"]),
            reduced=_events_or_none(meta["reduced"]),
            summary=meta["summary"],
        )


#: Lumped runs per call of :func:`chuteline.simulate_many` and worker: each call's results (about
#: 13 MB each with the field) are saved before the next call, so memory stays bounded.
RUNS_PER_WORKER_CALL = 16


def generate(
    spec: DataSpec,
    cache_dir: Path | str,
    indices: list[int] | None = None,
    simulate: Simulator | None = None,
    simulate_reduced: Simulator | None = None,
    progress: bool = True,
    workers: int | None = None,
) -> tuple[list[ConfigRecord], dict[str, list[int]]]:
    """Records of the configurations (from the cache when present) and the split.

    ``indices`` restricts the runs to some configurations (e.g. the test set for evaluation).
    The lumped runs not in the cache go through :func:`chuteline.simulate_many` on ``workers``
    processes (default every core; 1: this process), :data:`RUNS_PER_WORKER_CALL` per worker at
    a time, after a first run in this process (whose compiled kernels forked workers inherit);
    custom ``simulate`` callables (tests) run in this process. Each record is the same
    whatever ``workers`` is (``simulate_many`` gives ``simulate``'s result bit for bit). The
    progress bar (runs done / total, time left) is up before the configurations are drawn.
    """
    from chuteline.prints.console import progress_bar, progress_console

    # on a terminal a rich bar; otherwise a line every 10 % (silent with -q or progress=False)
    with progress_bar(enabled=progress and progress_console.is_terminal) as bar:
        task = bar.add_task("solver runs (training data)", total=None)
        cache = Path(cache_dir)
        cache.mkdir(parents=True, exist_ok=True)
        configs, split = sample_configs(spec)
        want = list(range(len(configs))) if indices is None else list(indices)
        bar.update(task, total=len(want))
        log = LineProgress("solver runs (training data)", len(want), progress and not progress_console.is_terminal)
        custom = simulate is not None or simulate_reduced is not None
        salt = "custom" if custom else solver_fingerprint()
        records: list[ConfigRecord] = []
        todo: list[tuple[int, Path]] = []
        for i in want:
            path = cache / f"cfg_{i:03d}_{config_hash(configs[i], salt)}.npz"
            if path.is_file():
                records.append(load_record(path))
                bar.advance(task)
                log.advance()
            else:
                todo.append((i, path))

        def keep(rec: ConfigRecord, path: Path) -> None:
            save_record(path, rec)
            records.append(rec)
            bar.advance(task)
            log.advance()

        if custom:
            for i, path in todo:
                keep(run_config(i, configs[i], spec.t_max_s, simulate, simulate_reduced), path)
        elif todo:
            from chuteline.models import simulate_many
            from chuteline.models.batch import available_cores

            n_work = max(1, min(workers or available_cores(), len(todo)))
            if n_work > 1:  # the first run here: forked workers inherit its compiled kernels
                i, path = todo.pop(0)
                keep(run_config(i, configs[i], spec.t_max_s), path)
            per_call = RUNS_PER_WORKER_CALL * n_work
            for a in range(0, len(todo), per_call):
                part = todo[a : a + per_call]
                results = simulate_many(
                    [configs[i] for i, _ in part], "lumped", workers=n_work, record=True, progress=False
                )
                for (i, path), res in zip(part, results, strict=True):
                    rec = run_config(i, configs[i], spec.t_max_s, field_result=res)
                    keep(rec, path)
                del results
    records.sort(key=lambda r: r.index)
    return records, split


class LineProgress:
    """Progress as plain lines (done / total, elapsed, left) every 10 %, for a log file."""

    def __init__(self, what: str, total: int, enabled: bool, done: int = 0) -> None:
        import time

        self.what, self.total, self.enabled = what, total, enabled and total > 0
        self.start = self.done = done
        self.t0, self.tenth = time.perf_counter(), 1  # the next line at tenth / 10 of the total
        while 10 * done >= self.tenth * self.total:
            self.tenth += 1
        if self.enabled:
            self._say()

    def _say(self) -> None:
        import time

        from chuteline.prints.console import err, quiet

        if quiet():
            return
        el = time.perf_counter() - self.t0
        ran = self.done - self.start
        left = el / ran * (self.total - self.done) if ran else float("nan")
        tail = f", {left:.0f} s left" if ran else ""
        err.print(f"{self.what}: {self.done}/{self.total}, {el:.0f} s{tail}", markup=False, highlight=False)

    def advance(self, n: int = 1) -> None:
        self.done += n
        if self.enabled and 10 * self.done >= self.tenth * self.total:
            while 10 * self.done >= self.tenth * self.total:
                self.tenth += 1
            self._say()


# ---------------------------------------------------------------- points


@dataclass
class PointSet:
    """Sampled points: inputs (t_norm, s[, state]), configuration index, normalised targets.

    ``Y`` columns: alpha, T / T_scale, v_y / v_scale. ``context[cfg]`` is the feature vector of
    configuration ``cfg`` (row of the context table).
    """

    X: np.ndarray
    cfg: np.ndarray
    Y: np.ndarray
    context: np.ndarray

    def __len__(self) -> int:
        return len(self.X)


def event_times(rec: ConfigRecord) -> tuple[list[float], list[float | None]]:
    """Event times of a record (s) and, per event, the tape's s (None for whole-line events)."""
    times: list[float] = []
    where: list[float | None] = []
    L = rec.config.lines.length_m
    order = np.argsort(rec.config.tapes.positions_m)
    for k, j in enumerate(order):
        st = float(tape_s_norm(rec.config.tapes.positions_m[j], L))
        for tt in (rec.events.t_reach_s[k], rec.events.t_break_s[k]):
            if tt is not None:
                times.append(float(tt))
                where.append(st)
    for key in ("extraction_time_s", "snatch_time_s", "peak_inflation_time_s"):
        v = rec.summary.get(key)
        if v is not None:
            times.append(float(v))
            where.append(None)
    return times, where


def grid_split_masks(rec: ConfigRecord, fractions: tuple[float, float], seed: int) -> dict[str, np.ndarray]:
    """Random train / val / test masks over the (t, s) grid (single-configuration data)."""
    rng = np.random.default_rng(seed + 7919)
    u = rng.random(rec.T.shape)
    fv, ft = fractions
    return {"test": u < ft, "val": (u >= ft) & (u < ft + fv), "train": u >= ft + fv}


def sample_points(
    rec: ConfigRecord,
    n: int,
    spec: DataSpec,
    rng: np.random.Generator,
    allowed: np.ndarray | None = None,
) -> tuple[np.ndarray, np.ndarray]:
    """Grid indices (it, js) of n points: uniform plus near-event (see module docstring)."""
    nt, ns = rec.T.shape
    n_ev = int(round(n * spec.event_fraction))
    times, where = event_times(rec)
    if not times:
        n_ev = 0
    it = rng.integers(0, nt, size=n - n_ev)
    js = rng.integers(0, ns, size=n - n_ev)
    if n_ev:
        k = rng.integers(0, len(times), size=n_ev)
        te = np.asarray(times)[k] + rng.normal(0.0, spec.event_width_s, size=n_ev)
        it_e = np.clip(np.searchsorted(rec.t, te), 0, nt - 1)
        s_e = rng.random(n_ev)
        tape_s_arr = np.array([np.nan if w is None else w for w in where])[k]
        u = rng.random(n_ev)
        line = np.isnan(tape_s_arr)  # line events (stretch, snatch, peak inflation), else tape events
        near = ~line & (u < 0.5)
        s_e[near] = np.clip(tape_s_arr[near] + rng.uniform(-0.05, 0.05, size=near.sum()), 0.0, 1.0)
        top = line & (u < 0.3)  # line events: the pilot-chute end, where peaks are read
        s_e[top] = rng.uniform(0.9, 1.0, size=top.sum())
        ends = line & (u >= 0.3) & (u < 0.5)  # and the two end nodes, where dv is read
        s_e[ends] = np.where(rng.random(ends.sum()) < 0.5, 0.0, 1.0)
        js_e = np.clip(np.searchsorted(rec.s, s_e), 0, ns - 1)
        it = np.concatenate([it, it_e])
        js = np.concatenate([js, js_e])
    if allowed is not None:
        keep = allowed[it, js]
        it, js = it[keep], js[keep]
    return it, js


def targets(rec: ConfigRecord, it: np.ndarray, js: np.ndarray, T_scale: float, v_scale: float) -> np.ndarray:
    """Normalised targets (alpha, T / T_scale, v_y / v_scale) at grid indices, float32."""
    return np.stack([rec.alpha[it, js], rec.T[it, js] / T_scale, rec.v_y[it, js] / v_scale], axis=1).astype(np.float32)


def build_points(
    records: list[ConfigRecord],
    split: dict[str, list[int]],
    which: str,
    spec: DataSpec,
    features: FeatureSpec,
    T_scale: float,
    v_scale: float,
    n_per_config: int | None = None,
    all_points: bool = False,
    event_model: Any = None,
    tick: Callable[[], None] | None = None,
) -> PointSet:
    """The point set of one split.

    ``all_points`` takes every allowed grid point (validation, test, and the single-config
    case); otherwise ``n_per_config`` (default ``spec.points_per_config``) sampled points.
    ``event_model`` (an :class:`~chuteline.surrogate.events.EventModel`) gives the event times
    when ``features.events_from`` is ``event-model``, as in a query. ``tick`` is called after
    each configuration (a progress bar).
    """
    from chuteline.surrogate.events import source_state

    by_index = {r.index: r for r in records}
    idx = split[which]
    rng = np.random.default_rng(spec.seed + {"train": 1, "val": 2, "test": 3}[which])
    X, C, Y = [], [], []
    ctx_rows = []
    for row, i in enumerate(idx):
        rec = by_index[i]
        # with per-point state inputs the context's events come from the same reduced run, as in a query
        state = (
            source_state(rec.config, features.t_max_s, features.events_from, event_model, rec.events)
            if features.n_state
            else None
        )
        f, _ = tape_features(rec.config, features, state.events if state is not None else rec.reduced)
        ctx_rows.append(f)
        allowed = grid_split_masks(rec, spec.point_split, spec.seed)[which] if spec.single_config else None
        if all_points:
            mask = allowed if allowed is not None else np.ones(rec.T.shape, dtype=bool)
            it, js = np.nonzero(mask)
        else:
            it, js = sample_points(rec, n_per_config or spec.points_per_config, spec, rng, allowed)
        x = np.stack([rec.t[it] / features.t_max_s, rec.s[js]], axis=1).astype(np.float32)
        if state is not None:
            x = np.concatenate([x, state_features(state, rec.t[it], rec.s[js], T_scale, v_scale)], axis=1)
        X.append(x)
        C.append(np.full(len(it), row, dtype=np.int64))
        Y.append(targets(rec, it, js, T_scale, v_scale))
        if tick is not None:
            tick()
    context = np.asarray(ctx_rows, dtype=np.float32).reshape(len(idx), features.n_context)
    return PointSet(X=np.concatenate(X), cfg=np.concatenate(C), Y=np.concatenate(Y), context=context)


def describe_range(spec: DataSpec, records: list[ConfigRecord], split: dict[str, list[int]]) -> dict:
    """The trained range written to model.json (what the query refuses outside)."""
    train = [r for r in records if r.index in split["train"]]
    counts = [r.config.tapes.count for r in train]
    pos = [p for r in train for p in r.config.tapes.positions_m]
    fb = [f for r in train for f in r.config.tapes.break_strength_N]
    own: dict[str, Any] = {}  # a design space of one's own: what query.py checks beside the tapes
    if spec.scalars or spec.fixed_tapes:
        own = {"varied": [list(v) for v in spec.scalars], "tapes_fixed": spec.fixed_tapes}
    if spec.fixed_tapes:
        return {
            "t_range_s": [0.0, spec.t_max_s],
            "tape_count": [min(counts), max(counts)],
            "positions_m": [],
            "min_spacing_m": None,
            "strengths_N": [],
            "n_train_configs": len(train),
            **own,
            "_note": "the tapes are the base configuration's; queries are checked against the varied ranges",
        }
    return {
        **own,
        "t_range_s": [0.0, spec.t_max_s],
        "tape_count": [min(counts), max(counts)],
        "positions_m": list(spec.positions_m) if pos else [],
        "min_spacing_m": spec.min_spacing_m if pos else None,
        "strengths_N": list(spec.strengths_N) if fb else [],
        "n_train_configs": len(train),
        "sampled_positions_m": [min(pos), max(pos)] if pos else [],
        "sampled_strengths_N": [min(fb), max(fb)] if fb else [],
        "_note": "queries are checked against the design range (positions_m, strengths_N, "
        "min_spacing_m, tape_count) from which the training configurations were drawn",
    }


def max_abs_tension(records: list[ConfigRecord]) -> float:
    """Largest bundle tension in the records, N."""
    return max(float(np.max(r.T)) for r in records) if records else math.nan
