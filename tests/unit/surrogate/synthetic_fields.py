"""A cheap synthetic field model with the solvers' interface, for the surrogate tests.

The synthetic model is *not* physics: it makes an xarray Dataset of the lumped model's shape
(dims (time, s); tension_N, alpha, v_y, ...) with the same kind of structure (a release front
moving from s = 1 to s = 0, tension ramps while tapes hold, a snatch pulse at line stretch) so
the surrogate machinery can be tested in seconds without the real solvers.
"""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import xarray as xr

from chuteline.config import Config
from chuteline.results import TapeEvent
from chuteline.tapes import tape_s_norm


def synthetic_events(config: Config) -> SimpleNamespace:
    """Event times of the synthetic model: 25 m/s pay-out, each tape holds F / 100 kN s."""
    L = config.lines.length_m
    v = 25.0
    t = 0.02
    x = 0.0
    tapes = []
    for p, f in zip(config.tapes.positions_m, config.tapes.break_strength_N, strict=True):
        t += (p - x) / v
        hold = f / 1.0e5
        tapes.append(TapeEvent(p, f, t, t + hold, f))
        t += hold
        x = p
    t_ext = t + (L - x) / v
    return SimpleNamespace(
        tapes=tuple(tapes),
        extraction_time_s=t_ext,
        straightening_dv_m_s=25.0,
        snatch_load_N=4000.0,
        snatch_time_s=t_ext + 0.02,
        peak_inflation_tension_N=900.0,
        peak_inflation_time_s=0.084,
        stagnated=False,
    )


def synthetic_simulate(config: Config) -> SimpleNamespace:
    """A SimulationResult-like object with ``.summary`` and ``.fields`` (time, s)."""
    ev = synthetic_events(config)
    L = config.lines.length_m
    n = config.lumped.n_nodes or 40
    dt = config.lumped.output_dt_s
    t = np.arange(0.0, config.solver.t_end_s + 0.5 * dt, dt)
    s = np.linspace(0.0, 1.0, n)
    # extracted length: piecewise, held at each tape while it holds
    knots_t, knots_l = [0.0, 0.02], [0.0, 0.0]
    for e in ev.tapes:
        knots_t += [e.t_reach_s, e.t_break_s]
        knots_l += [e.position_m, e.position_m]
    knots_t.append(ev.extraction_time_s)
    knots_l.append(L)
    ext = np.interp(t, knots_t, knots_l)
    front = 1.0 - ext / L
    alpha = 1.0 / (1.0 + np.exp(-(s[None, :] - front[:, None]) / 0.01))
    T = 600.0 * np.exp(-0.5 * ((t - 0.084) / 0.02) ** 2)[:, None] * alpha + 300.0 * alpha
    for e in ev.tapes:
        ramp = np.clip((t - e.t_reach_s) / (e.t_break_s - e.t_reach_s), 0, 1)
        ramp = ramp * np.exp(-np.clip(t - e.t_break_s, 0, None) / 0.003)
        st = tape_s_norm(e.position_m, L)
        T = T + (e.break_strength_N * ramp)[:, None] / (1.0 + np.exp(-(s[None, :] - st) / 0.01))
    snatch = np.clip(t - ev.extraction_time_s, 0, None)
    T = T + (4000.0 * np.sin(np.pi * np.clip(snatch / 0.04, 0, 1)))[:, None] * np.ones_like(s)[None, :]
    v_y = -55.0 + 25.0 * alpha * s[None, :] - 5.0 * t[:, None]
    zeros = np.zeros_like(T)
    fields = xr.Dataset(
        {
            "tension_N": (("time", "s_norm"), T),
            "alpha": (("time", "s_norm"), alpha),
            "v_y_m_s": (("time", "s_norm"), v_y),
            "v_x_m_s": (("time", "s_norm"), zeros),
            "x_m": (("time", "s_norm"), zeros),
            "y_m": (("time", "s_norm"), zeros),
            "dT_dt_N_per_s": (("time", "s_norm"), np.gradient(T, dt, axis=0)),
        },
        coords={"time": t, "s_norm": s},
    )
    return SimpleNamespace(summary=ev, fields=fields, config=config)


def synthetic_reduced(config: Config) -> SimpleNamespace:
    return SimpleNamespace(summary=synthetic_events(config))


TINY_DATA = dict(
    base="default",
    n_configs=9,
    n_nodes=20,
    t_max_s=1.2,
    output_dt_s=4e-3,
    points_per_config=2000,
)
