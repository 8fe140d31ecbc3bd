"""Regression oracle: the cases, what is stored of each run, and the comparison rule.

The oracle holds, for a fixed list of configurations run through :func:`chuteline.simulate`,
every scalar of the run's summary and a decimated copy of its key time series (and, for the
lumped model, of its tension field). It pins the numbers the models produce so that a change of
structure (a refactor) can be checked to leave every number where it was: the comparison is
1e-9 relative, with an absolute floor of 1e-9 for scalars (SI units) and 1e-9 times the largest
magnitude of each series.

Each case stores its full resolved configuration (not a preset name): the oracle does not move
when a preset is refitted. The files are written by ``make_oracle.py`` beside this module and
read by ``test_oracle.py``.
"""

from __future__ import annotations

import json
import math
import platform
from pathlib import Path
from typing import Any

import numpy as np

HERE = Path(__file__).parent
CASES_JSON = HERE / "oracle_cases.json"
SERIES_NPZ = HERE / "oracle_series.npz"

#: every n-th sample of a time series is stored
TS_STEP = 25
#: every n-th frame and every n-th node of the lumped tension field is stored
FIELD_T_STEP = 10
FIELD_S_STEP = 7
#: relative tolerance of every comparison
RTOL = 1e-9
#: absolute floor of a scalar comparison (SI units: N, s, m, J)
ATOL_SCALAR = 1e-9

#: time series stored (those present in the run's time series)
TS_VARS = (
    "payload_v_along_path_m_s",
    "pilot_chute_v_along_path_m_s",
    "extracted_length_m",
    "tension_pilot_end_N",
    "tension_pack_mouth_N",
    "cds_m2",
    "stage",
    "kinetic_J",
    "elastic_J",
    "friction_J",
    "pickup_J",
    "mouth_node",
)

_TAPES6 = "paper-tapes6"
_NOTAPE = "paper-notape"
_MINE = "examples/my_system.yaml"
_ONE_TAPE = ("tapes.positions_m=[12.0]", "tapes.break_strength_N=1500")
_SLIP = ("tapes.law=slip", "tapes.break_strength_N=500", "tapes.slip_length_m=0.5")
_MIXED = ("tapes.positions_m=[3.0,8.0,14.0]", "tapes.break_strength_N=[1200,1800,1400]")

#: (case id, model, source, overrides, record). Sources are read when the oracle is made;
#: the oracle keeps the resolved configuration.
CASES: tuple[tuple[str, str, str, tuple[str, ...], bool], ...] = (
    # the paper's presets and the worked example, both models
    ("tapes6-reduced", "reduced", _TAPES6, (), True),
    ("tapes6-lumped", "lumped", _TAPES6, (), True),
    ("notape-reduced", "reduced", _NOTAPE, (), True),
    ("notape-lumped", "lumped", _NOTAPE, (), True),
    ("mysystem-reduced", "reduced", _MINE, (), True),
    ("mysystem-lumped", "lumped", _MINE, (), True),
    # stagnation: a tape far stronger than its load
    ("stagnate-reduced", "reduced", _TAPES6, ("tapes.break_strength_N=3500",), True),
    ("stagnate-lumped", "lumped", _TAPES6, ("tapes.break_strength_N=3500",), True),
    ("stagnate1-reduced", "reduced", _TAPES6, ("tapes.positions_m=[12.0]", "tapes.break_strength_N=6000"), True),
    # one tape, and one that breaks on contact
    ("onetape-reduced", "reduced", _TAPES6, _ONE_TAPE, True),
    ("onetape-lumped", "lumped", _TAPES6, _ONE_TAPE, True),
    ("contactbreak-reduced", "reduced", _TAPES6, ("tapes.positions_m=[12.0]", "tapes.break_strength_N=300"), True),
    ("contactbreak-lumped", "lumped", _TAPES6, ("tapes.positions_m=[12.0]", "tapes.break_strength_N=300"), True),
    # three tapes of different strengths
    ("mixed-reduced", "reduced", _TAPES6, _MIXED, True),
    ("mixed-lumped", "lumped", _TAPES6, _MIXED, True),
    # flight-path angles
    ("gamma30-reduced", "reduced", _TAPES6, ("flight.flight_path_angle_deg=30",), True),
    ("gamma30-lumped", "lumped", _TAPES6, ("flight.flight_path_angle_deg=30",), True),
    ("gamma0-notape-reduced", "reduced", _NOTAPE, ("flight.flight_path_angle_deg=0",), True),
    ("gamma0-notape-lumped", "lumped", _NOTAPE, ("flight.flight_path_angle_deg=0",), True),
    # both friction laws
    ("propfric-reduced", "reduced", _TAPES6, ("pack.friction_law=proportional_stowed",), True),
    ("propfric-lumped", "lumped", _TAPES6, ("pack.friction_law=proportional_stowed",), True),
    # the reduced model's tape-contact and release options, its reference integrator
    ("damper-reduced", "reduced", _TAPES6, ("reduced.tape_contact=damper",), True),
    ("wave-reduced", "reduced", _TAPES6, ("reduced.tape_contact=wave",), True),
    ("absorb-reduced", "reduced", _TAPES6, ("reduced.release=absorb",), True),
    ("scipy-notape-reduced", "reduced", _NOTAPE, ("solver.integrator=scipy", "solver.rtol=1e-6"), True),
    ("summaryonly-reduced", "reduced", _TAPES6, (), False),
    # a line partly out at the start, payload drag, a pack mass
    (
        "started-reduced",
        "reduced",
        _TAPES6,
        ("flight.initial_extracted_length_m=2.0", "payload.cds_m2=0.3", "pack.mass_kg=2.0"),
        True,
    ),
    (
        "started-lumped",
        "lumped",
        _TAPES6,
        ("flight.initial_extracted_length_m=2.0", "payload.cds_m2=0.3", "pack.mass_kg=2.0"),
        True,
    ),
    # the lumped model's numerical options
    ("nodes41-lumped", "lumped", _TAPES6, ("lumped.n_nodes=41",), True),
    ("numdamp-lumped", "lumped", _NOTAPE, ("lumped.numerical_damping_ratio=0.3", "lumped.n_nodes=61"), True),
    (
        "nostop-lumped",
        "lumped",
        _TAPES6,
        ("lumped.stop_after_ringdown=false", "lumped.n_nodes=41", "solver.t_end_s=2.0"),
        True,
    ),
    ("mysystem-fric-reduced", "reduced", _MINE, ("pack.friction_law=proportional_stowed",), True),
    # slip ties (tapes.law = slip), both models
    ("slip-reduced", "reduced", _TAPES6, _SLIP, True),
    ("slip-lumped", "lumped", _TAPES6, _SLIP, True),
    ("mysystem-slip-reduced", "reduced", _MINE, ("tapes.law=slip", "tapes.slip_length_m=0.3"), True),
    ("mysystem-slip-lumped", "lumped", _MINE, ("tapes.law=slip", "tapes.slip_length_m=0.3"), True),
)


def flatten(obj: Any, prefix: str = "") -> dict[str, Any]:
    """Leaves of nested dicts and lists under dotted / indexed keys."""
    out: dict[str, Any] = {}
    if isinstance(obj, dict):
        for k, v in obj.items():
            out.update(flatten(v, f"{prefix}.{k}" if prefix else str(k)))
    elif isinstance(obj, (list, tuple)):
        out[f"{prefix}.len"] = len(obj)
        for i, v in enumerate(obj):
            out.update(flatten(v, f"{prefix}[{i}]"))
    else:
        out[prefix] = obj
    return out


def summary_scalars(result: Any) -> dict[str, Any]:
    """Every leaf of the run's summary.json, less its config and version."""
    d = result.summary.to_dict(result.config)
    for k in ("config", "chuteline_version", "provenance"):
        d.pop(k, None)
    return flatten(d)


def series_of(result: Any) -> dict[str, np.ndarray]:
    """The decimated key time series (and lumped tension field) of a run."""
    out: dict[str, np.ndarray] = {}
    ts = result.timeseries
    if "time" in ts.coords:
        out["time"] = np.asarray(ts["time"].values[::TS_STEP], dtype=float)
        for v in TS_VARS:
            if v in ts:
                out[v] = np.asarray(ts[v].values[::TS_STEP], dtype=float)
    fields = getattr(result, "fields", None)
    if fields is not None:
        out["field_tension_N"] = np.asarray(fields["tension_N"].values[::FIELD_T_STEP, ::FIELD_S_STEP], dtype=float)
    return out


def cpu_tag() -> str:
    """The CPU the numbers were made on (numba compiles the kernels for the host CPU)."""
    try:
        import llvmlite.binding as llvm

        return f"{platform.machine()}:{llvm.get_host_cpu_name()}"
    except Exception:  # pragma: no cover - llvmlite ships with numba
        return platform.machine()


def load(folder: Path | None = None) -> tuple[dict[str, Any], dict[str, np.ndarray]]:
    """(the cases file, the series arrays keyed ``<case>/<name>``), stored here or in ``folder``."""
    cases_json, series_npz = (
        (CASES_JSON, SERIES_NPZ) if folder is None else (folder / CASES_JSON.name, folder / SERIES_NPZ.name)
    )
    cases = json.loads(cases_json.read_text())
    with np.load(series_npz) as z:
        series = {k: z[k] for k in z.files}
    return cases, series


def compare_scalars(got: dict[str, Any], want: dict[str, Any]) -> list[str]:
    """Differences between two flattened summaries, one line each (empty: they agree)."""
    bad = []
    for k in sorted(set(got) | set(want)):
        if k not in got or k not in want:
            bad.append(f"{k}: {'missing' if k not in got else 'new'}")
            continue
        a, b = got[k], want[k]
        numeric = isinstance(a, (int, float)) and isinstance(b, (int, float))
        if numeric and not isinstance(a, bool) and not isinstance(b, bool):
            if math.isnan(b) and math.isnan(a):
                continue
            if not abs(a - b) <= RTOL * abs(b) + ATOL_SCALAR:
                bad.append(f"{k}: {a!r} != {b!r} (rel {abs(a - b) / max(abs(b), 1e-300):.2e})")
        elif a != b:
            bad.append(f"{k}: {a!r} != {b!r}")
    return bad


def compare_series(got: dict[str, np.ndarray], want: dict[str, np.ndarray]) -> list[str]:
    """Differences between two sets of series, one line each (empty: they agree)."""
    bad = []
    for k in sorted(set(got) | set(want)):
        if k not in got or k not in want:
            bad.append(f"series {k}: {'missing' if k not in got else 'new'}")
            continue
        a, b = got[k], want[k]
        if a.shape != b.shape:
            bad.append(f"series {k}: shape {a.shape} != {b.shape}")
            continue
        finite = np.isfinite(b)
        if not np.array_equal(np.isfinite(a), finite):
            bad.append(f"series {k}: NaNs moved")
            continue
        if not finite.any():
            continue
        floor = RTOL * float(np.max(np.abs(b[finite])))
        err = np.abs(a[finite] - b[finite])
        tol = RTOL * np.abs(b[finite]) + floor
        if np.any(err > tol):
            i = int(np.argmax(err - tol))
            bad.append(f"series {k}: worst {a[finite][i]!r} != {b[finite][i]!r} ({int(np.sum(err > tol))} samples)")
    return bad
