"""Result objects shared by the models: tape events, the run summary, the simulation result.

The summary's keys and definitions follow MODEL.md section 1 (bundle forces, SI). Both models
fill the same :class:`Summary`; the lumped model adds the dT/dt keys.
"""

from __future__ import annotations

import dataclasses
import json
import math
import sys
from dataclasses import dataclass, field
from typing import Any

import xarray as xr

from chuteline._version import __version__
from chuteline.config import Config


@dataclass(frozen=True)
class TapeEvent:
    """What happened at one tape. Times in s, tension in N (bundle); None where not reached."""

    position_m: float
    break_strength_N: float
    t_reach_s: float | None = None
    t_break_s: float | None = None
    peak_tension_N: float | None = None

    @property
    def substage_b_ms(self) -> float | None:
        """Duration of substage B (tape reached to tape broken), ms; None unless it broke."""
        if self.t_reach_s is None or self.t_break_s is None:
            return None
        return 1e3 * (self.t_break_s - self.t_reach_s)

    def to_dict(self) -> dict[str, Any]:
        return {
            "position_m": self.position_m,
            "break_strength_N": self.break_strength_N,
            "t_reach_s": self.t_reach_s,
            "t_break_s": self.t_break_s,
            "peak_tension_N": self.peak_tension_N,
            "substage_b_ms": self.substage_b_ms,
        }


@dataclass(frozen=True)
class Summary:
    """Scalar results of one run (summary.json). SI units, bundle forces."""

    model: str
    extraction_time_s: float | None
    straightening_dv_m_s: float | None
    snatch_load_N: float | None
    snatch_time_s: float | None
    snatch_load_payload_end_N: float | None
    snatch_load_pilot_end_N: float | None
    snatch_closed_form_N: float | None
    snatch_paper_eq9_N: float | None
    #: the pilot chute's own inflation peak: the largest bundle tension at the pilot-chute end in
    #: the inflation window [0, t_f + 3 sigma] before the first tape is reached (after that the
    #: tension there is the tape's load: each tape's peak is its TapeEvent.peak_tension_N)
    peak_inflation_tension_N: float
    peak_inflation_time_s: float
    stagnated: bool
    stagnation_time_s: float | None
    tapes_total: int
    tapes_broken: int
    tapes: tuple[TapeEvent, ...]
    max_tension_N: float
    max_line_tension_N: float
    max_line_strain: float
    line_strength_margin: float
    warnings: tuple[str, ...] = ()
    extra: dict[str, Any] = field(default_factory=dict)

    def to_dict(self, config: Config) -> dict[str, Any]:
        """JSON-able summary, with the resolved config so the run can be repeated from it."""
        out: dict[str, Any] = {}
        for f in dataclasses.fields(self):
            if f.name in ("tapes", "extra"):
                continue
            v = getattr(self, f.name)
            out[f.name] = list(v) if isinstance(v, tuple) else v
        out["tapes"] = [t.to_dict() for t in self.tapes]
        out.update(self.extra)
        out["chuteline_version"] = __version__
        out["config"] = config.to_dict()
        return finite_json(out)


def finite_json(obj: Any) -> Any:
    """Replace non-finite floats by None (recursively through dicts and lists) so the JSON is strict."""
    if isinstance(obj, float):
        return obj if math.isfinite(obj) else None
    if isinstance(obj, dict):
        return {k: finite_json(v) for k, v in obj.items()}
    if isinstance(obj, list):
        return [finite_json(v) for v in obj]
    return obj


def strength_checks(config: Config, max_tension_N: float) -> tuple[float, float, float, list[str]]:
    """Largest per-line tension, strain and strength margin, with warnings when exceeded.

    strain = T_line / (E A_line) (linear elastic); margin = rated strength / T_line_max - 1.
    """
    from chuteline.line_bundle import area_per_line_m2

    lines = config.lines
    t_line = max_tension_N / lines.n_lines
    strain = t_line / (lines.elastic_modulus_Pa * area_per_line_m2(lines))
    margin = lines.rated_strength_N / t_line - 1.0 if t_line > 0 else math.inf
    warns = []
    if margin < 0:
        warns.append(
            f"line tension {t_line:.0f} N per line exceeds the rated strength "
            f"{lines.rated_strength_N:.0f} N (margin {margin:+.2f})"
        )
    if strain > lines.strain_limit:
        warns.append(f"largest line strain {strain:.3f} exceeds lines.strain_limit = {lines.strain_limit}")
    return t_line, strain, margin, warns


def warn(messages: tuple[str, ...] | list[str]) -> None:
    """Print run warnings on stderr, one line each."""
    for m in messages:
        print(f"warning: {m}", file=sys.stderr)


@dataclass(frozen=True)
class SimulationResult:
    """One run: its summary, its time series (dim time) and, for field models, fields (time, s)."""

    config: Config
    summary: Summary
    timeseries: xr.Dataset
    fields: xr.Dataset | None = None

    def summary_dict(self) -> dict[str, Any]:
        return self.summary.to_dict(self.config)

    def summary_json(self) -> str:
        return json.dumps(self.summary_dict(), indent=2, allow_nan=False)
