"""A taut, unstressed lumped line built directly (no pack, no tapes), for the textbook checks.

Imported by tests/unit/test_lumped.py, tests/unit/test_lumped_validation.py and
docs/scripts/lumped_*.py (which put this folder on sys.path).
"""

from __future__ import annotations

import math

import numpy as np

from chuteline.config import Config, Lumped
from chuteline.models import _common
from chuteline.models import _lumped_kernel as K
from chuteline.models import lumped as LM


def taut_line_problem(
    *,
    EA_N: float,
    mu_kg_m: float,
    length_m: float,
    n: int,
    m_end_kg: float,
    m_body_kg: float | None,
    dv_m_s: float,
    t_end_s: float,
    BA_Ns: float = 0.0,
    onset_s: float = 0.0,
    dt_safety: float = Lumped.model_fields["dt_safety"].default,
    field_dt_s: float | None = None,
) -> LM.LumpedProblem:
    """A straight, taut, unstressed line for the textbook checks (docs/LUMPED_MODEL.md).

    The line lies along +y from node 0 (the body) to node n-1, all of it out of the pack and
    elastic, at rest; node n-1 carries ``m_end_kg`` (plus half a segment). The body (node 0)
    either is a free mass ``m_body_kg`` starting at -dv along the line (a sudden onset), or,
    with ``m_body_kg=None``, is driven at -dv S(t / onset_s) (S the smoothstep; a step if
    onset_s = 0). No gravity, no drag, no friction. The step is ``dt_safety`` times the
    stability limit of :func:`stability_limit_s` for damping ``BA_Ns``.
    """
    cfg = Config()
    s = np.linspace(0.0, 1.0, n)
    l0 = np.full(n - 1, length_m / (n - 1))
    m_node = np.zeros(n)
    m_node[:-1] += 0.5 * mu_kg_m * l0
    m_node[1:] += 0.5 * mu_kg_m * l0
    m_node[-1] += m_end_kg
    y = np.concatenate([[0.0], np.cumsum(l0)])
    drive = m_body_kg is None
    p = np.zeros((), K.PAR_DTYPE)
    p["EA_N"] = EA_N
    p["BA_Ns"] = BA_Ns
    p["m_body_kg"] = 1.0 if drive else m_body_kg
    p["e_x"] = 0.0
    p["e_y"] = -1.0
    p["inflation_window_s"] = -1.0
    p["blowup_factor"] = LM.BLOWUP_FACTOR
    p["snatch_window_s"] = t_end_s
    p["taut_at_start"] = 1.0
    if drive:
        p["drive"] = 1.0
        p["drive_dvy_m_s"] = -dv_m_s
        p["drive_ramp_s"] = onset_s
    common = np.zeros(_common.N_BLOCK)  # no pilot-chute drag, no pack friction
    for name, v in (("ramp_s", 1.0), ("sigma_s", 1.0), ("t_f_s", 1.0), ("length_m", length_m)):
        common[_common.BLOCK_FIELDS.index(name)] = v
    lim = LM.stability_limit_s(m_node, l0, EA_N, BA_Ns)
    n_steps = max(1, math.ceil(t_end_s / (dt_safety * lim)))
    dt = t_end_s / n_steps
    vy0 = np.zeros(n)
    return LM.LumpedProblem(
        config=cfg,
        p=p,
        common=common,
        s=s,
        m_node=m_node,
        l0=l0,
        hold=np.zeros(n),
        hold_k=np.zeros(n),
        tape_of_node=np.full(n, -1, dtype=np.int64),
        x0=np.zeros(n),
        y0=y,
        vx0=np.zeros(n),
        vy0=vy0,
        body_v0=(0.0, 0.0 if drive else -dv_m_s),
        mi0=1,
        dt_s=dt,
        dt_limit_s=lim,
        t_end_s=t_end_s,
        ts_dt_s=dt,
        field_dt_s=field_dt_s if field_dt_s is not None else dt,
    )


def line_constants(lines) -> tuple[float, float, float, float, float, float]:
    """EA [N], mu [kg/m], L [m], c = sqrt(EA / mu) [m/s], Z = sqrt(EA mu) [N s/m], L / c [s]."""
    from chuteline.line_bundle import axial_stiffness_N, mass_per_length_kg_m

    EA, mu, L = axial_stiffness_N(lines), mass_per_length_kg_m(lines), lines.length_m
    return EA, mu, L, math.sqrt(EA / mu), math.sqrt(EA * mu), L / math.sqrt(EA / mu)


def pulled_line_field(
    *,
    EA_N: float,
    mu_kg_m: float,
    length_m: float,
    n: int,
    v_m_s: float,
    BA_Ns: float,
    t_end_s: float,
    field_dt_s: float,
):
    """The field of a taut line whose far end is held (1e9 kg) and whose near end is pulled
    suddenly at v: the classic wave problem (plateau v sqrt(EA mu) behind a front at c)."""
    prob = taut_line_problem(
        EA_N=EA_N, mu_kg_m=mu_kg_m, length_m=length_m, n=n, m_end_kg=1e9, m_body_kg=None, dv_m_s=v_m_s,
        t_end_s=t_end_s, BA_Ns=BA_Ns, onset_s=0.0, field_dt_s=field_dt_s,
    )  # fmt: skip
    return LM.fields_dataset(LM.run_problem(prob))
