"""Quantities the paper uses without defining them, defined here once (docs/STUDIES.md).

All read the bundle tension at the pilot-chute end, ``tension_pilot_end_N`` of a result's time
series (both models write it), over the extraction window [0, t_x], t_x = the line-stretch
time (or t_end for a stagnated run).

- **pulse**: a local maximum of that tension inside the window whose prominence (height above
  the higher of the two troughs that separate it from higher peaks, scipy.signal.peak_prominences)
  is at least ``PULSE_MIN_PROMINENCE_N``; the **pulse amplitude** is that prominence
  (peak-to-trough). Tape loadings and the inflation overshoot are pulses.
- **mean tension during extraction**: the time mean of the tension over the window.
- **straightening tension**: the snatch load, the largest bundle tension after line stretch.
- **largest loading rate**: the largest dT/dt > 0 of the tension (finite differences on the
  output grid), with its time; unloading jumps (a tape breaking) are not loading.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.signal import find_peaks

from chuteline.results import SimulationResult

#: Smallest prominence counted as a pulse, N (a tape loading is ~1 kN; solver noise is << 1 N).
PULSE_MIN_PROMINENCE_N = 100.0


@dataclass(frozen=True)
class ExtractionMetrics:
    """Pulse and mean-tension metrics of one run (N, s, N/s)."""

    n_pulses: int
    mean_pulse_amplitude_N: float | None
    min_pulse_amplitude_N: float | None
    max_pulse_amplitude_N: float | None
    pulse_times_s: tuple[float, ...]
    mean_tension_N: float
    max_loading_rate_N_per_s: float
    max_loading_rate_time_s: float


def extraction_window_end_s(result: SimulationResult) -> float:
    """End of the extraction window: the line-stretch time, or t_end when stagnated."""
    s = result.summary
    return s.extraction_time_s if s.extraction_time_s is not None else result.config.solver.t_end_s


def extraction_metrics(result: SimulationResult) -> ExtractionMetrics:
    """The metrics above for one run with a recorded time series."""
    ts = result.timeseries
    t = ts["time"].values
    tension = ts["tension_pilot_end_N"].values
    t_x = extraction_window_end_s(result)
    w = t <= t_x
    tw, Tw = t[w], tension[w]
    peaks, props = find_peaks(Tw, prominence=PULSE_MIN_PROMINENCE_N)
    amps = props["prominences"]
    mean_t = float(np.trapezoid(Tw, tw) / (tw[-1] - tw[0])) if len(tw) > 1 else float(Tw.mean())
    rate = np.diff(Tw) / np.diff(tw)
    k = int(np.argmax(rate)) if len(rate) else 0
    return ExtractionMetrics(
        n_pulses=len(peaks),
        mean_pulse_amplitude_N=float(amps.mean()) if len(amps) else None,
        min_pulse_amplitude_N=float(amps.min()) if len(amps) else None,
        max_pulse_amplitude_N=float(amps.max()) if len(amps) else None,
        pulse_times_s=tuple(float(x) for x in tw[peaks]),
        mean_tension_N=mean_t,
        max_loading_rate_N_per_s=float(rate[k]) if len(rate) else 0.0,
        max_loading_rate_time_s=float(0.5 * (tw[k] + tw[k + 1])) if len(rate) else 0.0,
    )
