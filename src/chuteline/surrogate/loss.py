r"""Training loss: the paper's weighted MSE (eq. 11) and optional physics residuals.

Data loss (paper eq. 11), on the network's normalised outputs:

.. math::

    L_{data} = 10\,\mathrm{MSE}(\alpha) + 20\,\mathrm{MSE}(T / T_{scale})
             + 2\,\mathrm{MSE}(v_y / v_{scale})

with :math:`T_{scale}` and :math:`v_{scale}` the head scales of the architecture
(:mod:`chuteline.surrogate.network`; the paper's 5000 N per line is 5000 N x n_lines on the
bundle, its 50 m/s unchanged).

Optional physics residuals (``physics=``), evaluated with autograd on the network itself:

``momentum``
    Momentum balance of a deployed, straight line element along the flight path, in
    Lagrangian (unstretched) arc length :math:`\sigma = s L`, with air at rest and the
    tangential drag law of MODEL.md section 2 (``f = 0.5 rho Cd_t pi N d``, kg/m^2):

    .. math::

        r = \mu\,\partial_t v_y - \partial_\sigma T + \mu g \sin\gamma + f |v_y| v_y = 0

    (y up, the pilot chute above the payload so that tension pulls an element up on its
    upper side). It holds only where the line is deployed and straight; it is applied at
    training points with :math:`\alpha_{ref} \geq 0.99` and 0.02 <= s <= 0.98 (the end nodes
    carry the payload and the pilot chute), normalised by :math:`T_{scale} / L`.

``monotone``
    Deployment never reverses: :math:`r = \mathrm{relu}(-\partial_{t} \alpha)` (alpha rises
    0 -> 1 at release and stays 1).

:math:`L = L_{data} + w_{phys}\,\mathrm{mean}(r^2)`.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass
from typing import Any

import torch

from chuteline.config import Config
from chuteline.errors import ChutelineError
from chuteline.surrogate.network import SurrogateNet

PHYSICS = ("none", "momentum", "monotone")


@dataclass(frozen=True)
class LossSpec:
    """Loss weights (paper eq. 11 by default) and the physics term (stored in model.json)."""

    w_alpha: float = 10.0
    w_T: float = 20.0
    w_v: float = 2.0
    physics: str = "none"
    w_physics: float = 1.0
    physics_fraction: float = 0.25

    def __post_init__(self) -> None:
        if self.physics not in PHYSICS:
            raise ChutelineError(f"--physics {self.physics!r}: choose one of {', '.join(PHYSICS)}")

    def to_dict(self) -> dict[str, Any]:
        return asdict(self)


@dataclass(frozen=True)
class PhysicsConstants:
    """Constants of the momentum residual, SI (from the base configuration)."""

    mu_kg_m: float
    length_m: float
    g_path_m_s2: float
    drag_f_kg_m2: float
    t_max_s: float

    @classmethod
    def from_config(cls, config: Config, t_max_s: float) -> PhysicsConstants:
        from chuteline.flight import gravity_along_path_m_s2
        from chuteline.line_bundle import mass_per_length_kg_m, tangential_drag_factor_kg_m2

        return cls(
            mu_kg_m=mass_per_length_kg_m(config.lines),
            length_m=config.lines.length_m,
            g_path_m_s2=gravity_along_path_m_s2(config.flight),
            drag_f_kg_m2=tangential_drag_factor_kg_m2(config.lines, config.flight.air_density_kg_m3),
            t_max_s=t_max_s,
        )

    def to_dict(self) -> dict[str, Any]:
        return asdict(self)


def data_loss(pred: torch.Tensor, ref: torch.Tensor, spec: LossSpec) -> tuple[torch.Tensor, dict]:
    """Paper eq. 11 on normalised (alpha, T / T_scale, v_y / v_scale) columns, shape (B, 3)."""
    se = ((pred - ref) ** 2).mean(dim=0)
    w = pred.new_tensor([spec.w_alpha, spec.w_T, spec.w_v])
    total = (w * se).sum()
    return total, {"mse_alpha": se[0].detach(), "mse_T": se[1].detach(), "mse_v": se[2].detach()}


def physics_residual(
    net: SurrogateNet,
    x: torch.Tensor,
    context: torch.Tensor | None,
    alpha_ref: torch.Tensor,
    kind: str,
    const: PhysicsConstants | None,
) -> torch.Tensor:
    """Mean squared physics residual (see the module docstring) at points ``x`` = (t_norm, s).

    Returns a scalar tensor (0 when no point qualifies).
    """
    x = x.detach().clone().requires_grad_(True)
    out = net(x, context)
    if kind == "monotone":
        (g,) = torch.autograd.grad(out[:, 0].sum(), x, create_graph=True)
        r = torch.relu(-g[:, 0])
        return (r**2).mean()
    if kind != "momentum":
        raise ChutelineError(f"physics residual {kind!r}: choose momentum or monotone")
    if const is None:
        raise ValueError("the momentum residual needs PhysicsConstants")
    spec = net.spec
    (gT,) = torch.autograd.grad(out[:, 1].sum(), x, create_graph=True)
    (gv,) = torch.autograd.grad(out[:, 2].sum(), x, create_graph=True)
    v = out[:, 2] * spec.v_scale_m_s
    dv_dt = gv[:, 0] * spec.v_scale_m_s / const.t_max_s
    dT_dsigma = gT[:, 1] * spec.T_scale_N / const.length_m
    r = const.mu_kg_m * dv_dt - dT_dsigma + const.mu_kg_m * const.g_path_m_s2 + const.drag_f_kg_m2 * v.abs() * v
    r = r / (spec.T_scale_N / const.length_m)
    keep = (alpha_ref >= 0.99) & (x[:, 1] >= 0.02) & (x[:, 1] <= 0.98)
    if not bool(keep.any()):
        return r.sum() * 0.0
    return (r[keep] ** 2).mean()
