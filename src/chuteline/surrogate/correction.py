r"""The inference-time max() correction of the paper's eq. 18, for bundle tension.

A smooth network rounds off the millisecond tension ramps at the tapes. At inference the paper
raises the prediction to an analytical lower bound inside each tape's loading window:

.. math::

    T(t, s) &= \max\big(T_{net}(t, s),\; \max_k T_{an,k}(t, s)\big) \\
    T_{an,k}(t, s) &= F_{break,k}\, l_k(t)\, d_k(t)\, a_k(s)

with (paper eq. 18; MODEL.md section 6, erratum: ``F_break`` for *bundle* tension, the paper's
``F_break / N_ropes`` is its per-line form, used here when ``per_line=True``):

- :math:`l_k(t)`: loading progress, 0 before :math:`t_{reach,k}`, rising linearly to 1 at
  :math:`t_{break,k}`, 1 after;
- :math:`d_k(t)`: 1 up to :math:`t_{break,k}`, then :math:`\exp(-(t - t_{break,k}) / \tau)`,
  :math:`\tau` = 1.5 ms;
- :math:`a_k(s) = \mathrm{sigmoid}((s - s_{tape,k}) / 0.005)`: the spatial mask, "activated only
  above the binding tape", i.e. on the extracted side s > s_tape (s = 1 is the pilot chute),
  which is the part of the line between the tape and the pilot chute that the tape loads.

A tape that is never reached or never breaks (stagnation) gets no term: no break time, no
known ramp. The correction never lowers T (a max). Because d and a have tails it acts a little
outside the loading windows; :class:`CorrectionReport` says where and by how much.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

#: Decay time constant after a break, s (paper eq. 18).
TAU_S = 1.5e-3
#: Width of the spatial mask, normalised s (paper eq. 18).
MASK_WIDTH = 0.005
#: A raise below this (N) is not counted as the correction acting (the tails of d and a).
ACT_THRESHOLD_N = 1e-3


@dataclass(frozen=True)
class CorrectionReport:
    """Where and how much the correction raised T.

    Attributes
    ----------
    acted : bool array, True where the correction raised T by more than
        :data:`ACT_THRESHOLD_N`.
    raise_N : the increase T - T_net, N (0 where it did not act).
    n_points, n_acted : counts.
    max_raise_N : largest increase, N.
    """

    acted: np.ndarray
    raise_N: np.ndarray

    @property
    def n_points(self) -> int:
        return int(self.acted.size)

    @property
    def n_acted(self) -> int:
        return int(self.acted.sum())

    @property
    def max_raise_N(self) -> float:
        return float(self.raise_N.max()) if self.raise_N.size else 0.0

    def to_dict(self) -> dict[str, Any]:
        return {
            "n_points": self.n_points,
            "n_acted": self.n_acted,
            "fraction_acted": self.n_acted / max(self.n_points, 1),
            "max_raise_N": self.max_raise_N,
            "mean_raise_where_acted_N": float(self.raise_N[self.acted].mean()) if self.n_acted else 0.0,
        }


def _sigmoid(x: np.ndarray) -> np.ndarray:
    return 0.5 * (1.0 + np.tanh(0.5 * x))  # overflow-free logistic


def analytic_lower_bound(
    t_s: np.ndarray,
    s: np.ndarray,
    s_tape: np.ndarray,
    break_strength_N: np.ndarray,
    t_reach_s: list[float | None] | np.ndarray,
    t_break_s: list[float | None] | np.ndarray,
    *,
    tau_s: float = TAU_S,
    mask_width: float = MASK_WIDTH,
    per_line_divisor: float = 1.0,
) -> np.ndarray:
    r"""The bound :math:`\max_k F_{break,k} l_k(t) d_k(t) a_k(s)` (N) at points (t, s).

    ``per_line_divisor`` = n_lines gives the paper's per-line form; 1 (default) the bundle.
    """
    t = np.asarray(t_s, dtype=float)
    s = np.asarray(s, dtype=float)
    out = np.zeros(np.broadcast(t, s).shape)
    for k in range(len(s_tape)):
        tr, tb = t_reach_s[k], t_break_s[k]
        if tr is None or tb is None or not np.isfinite(tr) or not np.isfinite(tb):
            continue
        span = max(float(tb) - float(tr), 1e-12)
        load = np.clip((t - tr) / span, 0.0, 1.0)
        decay = np.exp(-np.clip(t - tb, 0.0, None) / tau_s)
        mask = _sigmoid((s - s_tape[k]) / mask_width)
        out = np.maximum(out, break_strength_N[k] / per_line_divisor * load * decay * mask)
    return out


def apply_correction(
    T_net_N: np.ndarray,
    t_s: np.ndarray,
    s: np.ndarray,
    s_tape: np.ndarray,
    break_strength_N: np.ndarray,
    t_reach_s: list[float | None] | np.ndarray,
    t_break_s: list[float | None] | np.ndarray,
    **kwargs: Any,
) -> tuple[np.ndarray, CorrectionReport]:
    """``max(T_net, T_an)`` and the report of where it acted. Never lowers T.

    Parameters
    ----------
    T_net_N : the network's tension, N (bundle unless ``per_line_divisor`` is given).
    t_s, s : query points (broadcastable to T_net_N's shape).
    s_tape, break_strength_N, t_reach_s, t_break_s : per tape (reach order).
    **kwargs : passed to :func:`analytic_lower_bound`.
    """
    T_net = np.asarray(T_net_N, dtype=float)
    T_an = np.broadcast_to(
        analytic_lower_bound(t_s, s, s_tape, break_strength_N, t_reach_s, t_break_s, **kwargs),
        T_net.shape,
    )
    T = np.maximum(T_net, T_an)
    raise_N = T - T_net
    return T, CorrectionReport(acted=raise_N > ACT_THRESHOLD_N, raise_N=raise_N)
