r"""Fourier-feature residual MLP: the paper's PINN architectures and a small CPU preset.

Architecture (paper Sect. 2.3, Fig. 3; MODEL.md section 6). Inputs are the normalised time and
arc length :math:`\nu = (t_{norm}, s_{norm}) = (t / T_{max}, s)` and, for the tape models, a
per-configuration feature vector :math:`f` (:mod:`chuteline.surrogate.features`, 18 values).

.. math::

    \nu' &= a \odot \nu + b                 && \text{(optional learned input affine, 4 parameters)}\\
    \gamma(\nu') &= [\sin(2\pi \nu' B), \cos(2\pi \nu' B)],\; B \in R^{2 \times m}
        && \text{(fixed, } B_{ij} \sim N(0, \sigma_i^2)\text{, paper eq. 10)}\\
    h_0 &= \mathrm{SiLU}(W_p [\gamma, (\nu'), f] + b_p)   && \text{(projection to the width)}\\
    h_{k+1} &= h_k + \mathrm{LN}(\mathrm{SiLU}(W_k h_k + c_k))  && \text{(residual block, one Linear)}\\
    z &= \mathrm{SiLU}(W_b h_K + b_b)              && \text{(bottleneck)}\\
    \alpha &= \sigma(w_\alpha z + b_\alpha),\quad
    T = T_{scale}\,\mathrm{softplus}(w_T z + b_T),\quad
    v_y = v_{scale}(w_v z + b_v)

Head scales. The paper's 5000 N is a *per-line* tension (its Table 1 T is per line), its 50 m/s a
velocity (the same for every line). We predict the *bundle* tension ``tension_N``, so the paper
presets use ``T_scale_N = 5000 N x n_lines`` (50 kN for 10 lines), which keeps the paper's loss
term ``MSE(T_line / 5000)`` unchanged; ``v_scale_m_s = 50``. The ``cpu`` preset uses 5000 N on the
bundle, the size of our bundle's snatch load, so that T / T_scale is O(1) (a stated choice).

Parameter counts (trainable; the Fourier matrix B is a fixed buffer):

- ``paper-a`` (one Linear per block): 323,331 + 4 (learned input affine a, b on (t, s)) =
  **323,335**, the paper's stated count. The paper does not say where its last 4 parameters are:
  the per-axis input scale and shift is our guess, chosen because it is the only natural place
  where exactly 4 trainable values fit a 2-input network (output scales would give 2 or 3).
  With two Linears per block (the paper's text) the net has 586,499 (+4).
- ``paper-b`` (18 tape features concatenated to the 96 Fourier features, 6 blocks of width 512,
  one Linear each, bottleneck 128): **1,707,015** (1,707,011 without the affine); the paper's
  "about 2.05 M" fits neither one (1.71 M) nor two (3.28 M) Linears per block.
- ``cpu`` (``events+state`` features: 19 context values and 6 reduced-state inputs per point;
  32 frequencies plus raw (t, s) plus 27 event-relative features plus the 6 state inputs; 3
  blocks of width 128, no bottleneck; the velocity head adds the reduced model's velocity of the
  point, held exactly at both ends): **65,927** (65,159 with ``events+stretch``, no state).
- ``cpu-fast``: ``cpu`` at width 64 (faster per query, less accurate; docs/SURROGATE.md): 20,679.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field
from typing import Any

import torch
from torch import nn

from chuteline.errors import ChutelineError

#: The paper's per-line tension scale (eq. 11), N, and velocity scale, m/s.
PAPER_T_SCALE_PER_LINE_N = 5000.0
PAPER_V_SCALE_M_S = 50.0


@dataclass(frozen=True)
class ArchSpec:
    """Everything that defines a network's shape; JSON-able (stored in model.json).

    Attributes
    ----------
    name : preset name.
    n_frequencies : m, number of random Fourier frequencies (features = 2 m, sin and cos).
    fourier_sigma : standard deviation of B for (t_norm, s_norm), cycles per unit.
    fourier_seed : seed of the generator that draws B.
    n_context : number of per-configuration inputs (tape features), 0 for ``paper-a``.
    raw_inputs : also feed (t_norm, s_norm) linearly to the projection, so that the first layer
        can form ``t - t_break`` and ``s - s_tape`` exactly.
    input_affine : learned per-axis scale and shift of (t_norm, s_norm) (4 parameters).
    event_basis : add event-relative point features computed from (t, s) and the tape event
        times in the context (``events`` feature kinds only; see :func:`event_features`).
    event_tau_s, stretch_tau_s : decay times of those features, s.
    n_state : number of per-point inputs appended to (t_norm, s_norm) as columns 2.. of x (the
        reduced-model state of the ``events+state`` feature kind,
        :func:`chuteline.surrogate.features.state_features`), fed to the projection as they are.
    v_prior : add the reduced model's velocity of the point (state column 2, v_y / v_scale) to
        the velocity head, so that the network learns the lumped field's departure from the
        reduced model's picture (the stowed line moves with the payload, the deployed line
        with the pilot chute) instead of the whole velocity field.
    v_payload_bc_width : with ``v_prior``, scale the learned velocity by
        :math:`1 - e^{-s / w}` (w this width, normalised s; 0: off), so that the payload end
        (s = 0, the payload's own node) moves exactly with the reduced model's payload.
    v_pilot_bc_width : the same at the pilot-chute end, ``1 - exp(-(1 - s) / w)``: the node at
        s = 1 carries the pilot chute's mass and moves with the reduced model's pilot chute.
    T_prior : add the reduced model's tension at the point (state column 3, T / T_scale) inside
        the tension head, ``T / T_scale = softplus(beta (T_prior + z)) / beta`` with beta
        :data:`T_PRIOR_BETA` (T >= 0 still; about ``T_prior + z`` where that is positive).
    T_pilot_bc_width : an end condition on the tension at the pilot-chute end before the first
        tape's reach, through the gate ``g = exp(-(1 - s) / w) sigmoid((t_reach1 - t) / tau + 4)``
        (w this width, normalised s; tau ``T_pilot_bc_tau_s``; t_reach,1 the first tape slot's
        reach time of the context, or line stretch if that is earlier (a layout without tapes);
        g is 0.98 at the reach and ~0 eight tau
        after it; 0: off). With P = max(0, T_prior) / max(chi, 0.01) (the reduced model's
        tension at the point, state column 3, with the deployed-side indicator chi, state column
        0, divided out: at s = 1 the pilot-end tension itself, also while the line is still in the
        pack), the tension is (1 - g) softplus(z) + g P without ``T_prior``; with it the learned
        departure becomes (1 - g) z + g (P - T_prior). Either way T(t, 1) is the reduced model's pilot-end
        tension while the pilot chute inflates on an unloaded line (there the two models agree
        to ~0.1 %, docs/SURROGATE.md section 6), and the network is free below the end and after
        the first reach.
    T_pilot_bc_tau_s : the time constant of that gate's switch-off at the first reach, s.
    T_ic_tau_s : the initial condition T(t = 0, s) = 0 (the line is unloaded when the pilot
        chute is released; every solver field starts so): the tension is multiplied by
        ``1 - exp(-t / tau)`` with tau this time constant, s (0: off). Without it the smooth
        fit reads a few hundred newtons at t = 0, where the inflation peak is sought.
    wave_delay_s : L / c, the time an elastic wave takes along the whole line (line length over
        sqrt(EA / mu), s; 0: off). When set, each tape slot gets two more event features read at
        the retarded time of the point above the tape (see :func:`event_features`).
    t_max_s : the time normalisation T_max, s (to express the decay times in t_norm).
    width, n_blocks, linears_per_block : the residual trunk.
    bottleneck : width of the bottleneck before the heads (0: none, heads read the trunk).
    T_scale_N : tension head scale (bundle), N.
    v_scale_m_s : velocity head scale, m/s.
    """

    name: str
    n_frequencies: int = 48
    fourier_sigma: tuple[float, float] = (10.0, 10.0)
    fourier_seed: int = 0
    n_context: int = 0
    raw_inputs: bool = False
    input_affine: bool = True
    event_basis: bool = False
    event_tau_s: tuple[float, float] = (0.003, 0.015)
    stretch_tau_s: tuple[float, float] = (0.015, 0.06)
    n_state: int = 0
    v_prior: bool = False
    v_payload_bc_width: float = 0.0
    v_pilot_bc_width: float = 0.0
    T_prior: bool = False
    T_pilot_bc_width: float = 0.0
    T_pilot_bc_tau_s: float = 0.0005
    T_ic_tau_s: float = 0.0
    wave_delay_s: float = 0.0
    t_max_s: float = 1.5
    width: int = 256
    n_blocks: int = 4
    linears_per_block: int = 1
    bottleneck: int = 128
    T_scale_N: float = PAPER_T_SCALE_PER_LINE_N * 10
    v_scale_m_s: float = PAPER_V_SCALE_M_S
    extra: dict[str, Any] = field(default_factory=dict)

    def to_dict(self) -> dict[str, Any]:
        d = dataclasses.asdict(self)
        for k in ("fourier_sigma", "event_tau_s", "stretch_tau_s"):
            d[k] = list(d[k])
        return d

    @classmethod
    def from_dict(cls, d: dict[str, Any]) -> ArchSpec:
        names = {f.name for f in dataclasses.fields(cls)}
        unknown = set(d) - names
        if unknown:
            raise ChutelineError(f"model.json architecture: unknown keys {sorted(unknown)}")
        d = dict(d)
        for k in ("fourier_sigma", "event_tau_s", "stretch_tau_s"):
            if k in d:
                d[k] = tuple(float(x) for x in d[k])
        return cls(**d)


def _paper_a(n_lines: int) -> ArchSpec:
    return ArchSpec(
        name="paper-a",
        n_frequencies=48,
        fourier_sigma=(12.0, 6.0),
        n_context=0,
        width=256,
        n_blocks=4,
        bottleneck=128,
        T_scale_N=PAPER_T_SCALE_PER_LINE_N * n_lines,
    )


def _paper_b(n_lines: int) -> ArchSpec:
    return ArchSpec(
        name="paper-b",
        n_frequencies=48,
        fourier_sigma=(12.0, 6.0),
        n_context=18,
        width=512,
        n_blocks=6,
        bottleneck=128,
        T_scale_N=PAPER_T_SCALE_PER_LINE_N * n_lines,
    )


def _cpu(n_lines: int) -> ArchSpec:  # noqa: ARG001 - same signature as the others
    return ArchSpec(
        name="cpu",
        n_frequencies=32,
        fourier_sigma=(12.0, 6.0),
        n_context=19,
        raw_inputs=True,
        event_basis=True,
        n_state=6,
        v_prior=True,
        v_payload_bc_width=0.01,
        v_pilot_bc_width=0.01,
        T_pilot_bc_width=0.01,
        width=128,
        n_blocks=3,
        bottleneck=0,
        T_scale_N=5000.0,
    )


def _cpu_fast(n_lines: int) -> ArchSpec:
    return dataclasses.replace(_cpu(n_lines), name="cpu-fast", width=64)


#: Architecture presets by name; each takes the number of lines (for the per-line head scale).
PRESETS = {"paper-a": _paper_a, "paper-b": _paper_b, "cpu": _cpu, "cpu-fast": _cpu_fast}


def arch_preset(name: str, n_lines: int = 10, **overrides: Any) -> ArchSpec:
    """The :class:`ArchSpec` of a preset, with optional field overrides.

    Raises
    ------
    ChutelineError
        For an unknown preset name or override key.
    """
    if name not in PRESETS:
        raise ChutelineError(f"--arch {name!r}: unknown architecture; choose one of {', '.join(PRESETS)}")
    spec = PRESETS[name](n_lines)
    if overrides:
        names = {f.name for f in dataclasses.fields(ArchSpec)}
        bad = set(overrides) - names
        if bad:
            raise ChutelineError(f"architecture override: unknown keys {sorted(bad)}")
        spec = dataclasses.replace(spec, **overrides)
    return spec


class FourierFeatures(nn.Module):
    r"""Fixed random Fourier features :math:`[\sin(2\pi x B), \cos(2\pi x B)]` (paper eq. 10).

    B (shape (2, m)) is drawn once from N(0, sigma_i^2) per input axis with a seeded generator
    and stored as a buffer (saved with the weights, not trained).
    """

    B: torch.Tensor  # buffer, registered in __init__ (nn.Module's attribute typing is a union)

    def __init__(self, n_frequencies: int, sigma: tuple[float, float], seed: int) -> None:
        super().__init__()
        g = torch.Generator().manual_seed(seed)
        B = torch.randn(2, n_frequencies, generator=g, dtype=torch.float64)
        B = B * torch.tensor(sigma, dtype=torch.float64)[:, None]
        self.register_buffer("B", (2.0 * math.pi * B).float())

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        p = x @ self.B
        return torch.cat([torch.sin(p), torch.cos(p)], dim=-1)


#: Column of x holding the reduced model's velocity of the point, v_y / v_scale (``v_prior``).
V_PRIOR_COLUMN = 4

#: Column of x holding the reduced model's tension at the point, T / T_scale (``T_prior``).
T_PRIOR_COLUMN = 5
#: Column of x holding the deployed-side indicator chi of the state inputs (its first column).
CHI_COLUMN = 2
#: chi is at least sigmoid(-4) = 0.018 at s = 1 (the point is never below the bag mouth there);
#: the end condition divides by chi clamped to this.
CHI_FLOOR = 0.01

#: Sharpness of the softplus that keeps ``T_prior + z`` non-negative (1 / T_scale units).
T_PRIOR_BETA = 50.0


#: Normalised reach time given to the first tape slot of a layout without tapes (never reached).
NO_REACH = 10.0


def first_reach(context: torch.Tensor | None) -> torch.Tensor | None:
    """Where the pilot-chute end stops being the inflating pilot chute's alone, normalised time:
    the first tape slot's reach time from the context, or line stretch (the context's 19th
    value, when it has one) if that comes first, :data:`NO_REACH` with neither; (B, 1), or (1,)
    for one configuration; None without a context."""
    if context is None or context.shape[-1] < 3:
        return None
    ctx = context if context.ndim > 1 else context.reshape(1, -1)
    t1 = torch.where(ctx[:, 0:1] > 0.0, ctx[:, 1:2], torch.full_like(ctx[:, 1:2], NO_REACH))
    if ctx.shape[-1] >= 19:
        t1 = torch.minimum(t1, ctx[:, 18:19])
    return t1 if context.ndim > 1 else t1.reshape(1)


#: The pilot-end gate is still 1 - 1.8e-2 at the first reach and opens over the next ~8 tau.
PILOT_GATE_SHIFT = 4.0


def _pilot_gate(x: torch.Tensor, t_first: torch.Tensor, spec: ArchSpec) -> torch.Tensor:
    """``T_pilot_bc_width``'s gate: ~1 at s = 1 before the first reach, ~0 below the end or after it."""
    sc = torch.clamp(x[:, 1:2], 0.0, 1.0)
    g_s = torch.exp((sc - 1.0) / spec.T_pilot_bc_width)
    g_t = torch.sigmoid((t_first - x[:, :1]) * (spec.t_max_s / spec.T_pilot_bc_tau_s) + PILOT_GATE_SHIFT)
    return g_s * g_t


def _heads_T_v(
    zT: torch.Tensor, zv: torch.Tensor, x: torch.Tensor, spec: ArchSpec, t_first: torch.Tensor | None = None
) -> list[torch.Tensor]:
    """Normalised T and v_y from the head outputs, with the reduced-model priors when enabled."""
    prior = x[:, T_PRIOR_COLUMN : T_PRIOR_COLUMN + 1] if spec.n_state else None
    gate = _pilot_gate(x, t_first, spec) if spec.T_pilot_bc_width > 0.0 and t_first is not None else None
    if gate is not None:  # the reduced model's tension along the deployed line, the pack indicator divided out
        pinned = torch.relu(prior) / torch.clamp(x[:, CHI_COLUMN : CHI_COLUMN + 1], min=CHI_FLOOR)
    if spec.T_prior:
        if gate is not None:
            zT = zT * (1.0 - gate) + gate * (pinned - prior)
        T = nn.functional.softplus(zT + prior, beta=T_PRIOR_BETA)
    else:
        T = nn.functional.softplus(zT)
        if gate is not None:  # without T_prior: the reduced model's tension blended in at the end
            T = (1.0 - gate) * T + gate * pinned
    if spec.T_ic_tau_s > 0.0:  # T = 0 at t = 0 (t clamped: no overflow before t = 0)
        T = T * -torch.expm1(-torch.clamp(x[:, :1], min=0.0) * (spec.t_max_s / spec.T_ic_tau_s))
    if spec.v_prior:
        sc = torch.clamp(x[:, 1:2], 0.0, 1.0)  # the line's ends: no overflow outside [0, 1]
        if spec.v_payload_bc_width > 0.0:
            zv = zv * -torch.expm1(-sc / spec.v_payload_bc_width)
        if spec.v_pilot_bc_width > 0.0:
            zv = zv * -torch.expm1((sc - 1.0) / spec.v_pilot_bc_width)
        zv = zv + x[:, V_PRIOR_COLUMN : V_PRIOR_COLUMN + 1]
    return [T, zv]


#: Width of the above-the-tape mask of the event features, normalised s.
EVENT_MASK_WIDTH = 0.01


def n_event_features(spec: ArchSpec) -> int:
    """Number of event-relative point features: 4 per tape slot, 3 for the stretch time."""
    if not spec.event_basis:
        return 0
    return n_tape_terms(spec) * 6 + (3 if spec.n_context == 19 else 0)


def n_tape_terms(spec: ArchSpec) -> int:
    """Event features per tape slot: 4, and 2 more at the retarded time with ``wave_delay_s``."""
    return 6 if spec.wave_delay_s > 0.0 else 4


def _tape_terms(
    t: torch.Tensor,
    s: torch.Tensor,
    sk: torch.Tensor,
    tr: torch.Tensor,
    tb: torch.Tensor,
    span: torch.Tensor,
    tau: list[float],
    present: torch.Tensor | None = None,
    delay: float = 0.0,
) -> list[torch.Tensor]:
    """The event features of each tape slot (see :func:`event_features`), one op order."""
    load = torch.clamp((t - tr) / span, 0.0, 1.0)
    if present is not None:
        load = load * present
    after = torch.relu(t - tb)
    a = torch.sigmoid((s - sk) / EVENT_MASK_WIDTH)
    e1 = load * torch.exp(-after / tau[0])
    e2 = load * torch.exp(-after / tau[1])
    out = [e1, e2, a * e1, a * e2]
    if delay > 0.0:
        t_ret = t - torch.relu(s - sk) * delay
        load_r = torch.clamp((t_ret - tr) / span, 0.0, 1.0)
        if present is not None:
            load_r = load_r * present
        after_r = torch.relu(t_ret - tb)
        out += [a * (load_r * torch.exp(-after_r / tau[0])), a * (load_r * torch.exp(-after_r / tau[1]))]
    return out


def _stretch_terms(t: torch.Tensor, te: torch.Tensor, tau: list[float]) -> list[torch.Tensor]:
    """The three stretch-time features (see :func:`event_features`)."""
    h = torch.sigmoid((t - te) / tau[0])
    d = torch.relu(t - te)
    return [h, h * torch.exp(-d / tau[0]), h * torch.exp(-d / tau[1])]


def event_features(x: torch.Tensor, context: torch.Tensor, spec: ArchSpec) -> torch.Tensor:
    r"""Event-relative point features from (t_norm, s) and the ``events`` context.

    For tape slot k with normalised (s_k, t_reach,k, t_break,k) (absent slots are zeros and give
    zeros), with the loading progress of the paper's eq. 18,
    :math:`l_k = \mathrm{clip}((t - t_{reach,k}) / (t_{break,k} - t_{reach,k}), 0, 1)`, and
    :math:`a_k = \sigma((s - s_k) / 0.01)`:

    .. math::

        e_{k,j} = l_k \exp(-\max(0, t - t_{break,k}) / \tau_j),\qquad
        [e_{k,1}, e_{k,2}, a_k e_{k,1}, a_k e_{k,2}]

    with the decay times ``event_tau_s``. With ``wave_delay_s`` = L / c (c = sqrt(EA / mu), the
    line's elastic wave speed) two more per slot, :math:`a_k e_{k,j}` evaluated at the retarded
    time :math:`t - \max(0, s - s_k) L / c`: a change of the tape's load reaches a point
    (s - s_k) L above it that much later (d'Alembert; the tape-release front). And, with the
    stretch time t_e in the context
    (``events+stretch``), :math:`[h, h e^{-\max(0, t - t_e)/\tau_1}, h e^{-\max(0, t - t_e)/\tau_2}]`,
    :math:`h = \sigma((t - t_e) / \tau_1)`, decay times ``stretch_tau_s``. They give the network
    the shapes the max() correction assumes, at the reduced model's event times, which it
    can rescale and combine.
    """
    t = x[:, :1]
    s = x[:, 1:2]
    ctx = context.expand(x.shape[0], -1) if context.ndim == 1 else context
    tapes = ctx[:, :18].reshape(-1, 6, 3)
    sk, tr, tb = tapes[..., 0], tapes[..., 1], tapes[..., 2]
    present = (sk > 0).to(x.dtype)
    span = torch.clamp(tb - tr, min=1e-5)
    tau = [v / spec.t_max_s for v in spec.event_tau_s]
    feats = _tape_terms(t, s, sk, tr, tb, span, tau, present, spec.wave_delay_s / spec.t_max_s)
    if spec.n_context == 19:
        feats += _stretch_terms(t, ctx[:, 18:19], [v / spec.t_max_s for v in spec.stretch_tau_s])
    return torch.cat(feats, dim=1)


class ResidualBlock(nn.Module):
    """``h + LayerNorm(SiLU(Linear(h)))`` (one Linear) or with two Linears and a SiLU between."""

    def __init__(self, width: int, n_linear: int) -> None:
        super().__init__()
        layers: list[nn.Module] = []
        for i in range(n_linear):
            layers.append(nn.Linear(width, width))
            if i < n_linear - 1:
                layers.append(nn.SiLU())
        self.body = nn.Sequential(*layers)
        self.act = nn.SiLU()
        self.norm = nn.LayerNorm(width)

    def forward(self, h: torch.Tensor) -> torch.Tensor:
        return h + self.norm(self.act(self.body(h)))


class SurrogateNet(nn.Module):
    """The network of an :class:`ArchSpec`; outputs physical alpha, T (N, bundle), v_y (m/s).

    ``forward(x, context)`` takes ``x`` of shape (B, 2) = (t_norm, s_norm) and ``context`` of
    shape (B, n_context) or (n_context,) (one configuration for the whole batch), and returns
    a (B, 3) tensor of *normalised* outputs (alpha, T / T_scale, v_y / v_scale); use
    :meth:`physical` for physical units.
    """

    def __init__(self, spec: ArchSpec) -> None:
        super().__init__()
        self.spec = spec
        if spec.input_affine:
            self.in_scale = nn.Parameter(torch.ones(2))
            self.in_shift = nn.Parameter(torch.zeros(2))
        self.fourier = FourierFeatures(spec.n_frequencies, spec.fourier_sigma, spec.fourier_seed)
        if (spec.v_prior or spec.T_prior or spec.T_pilot_bc_width > 0.0) and spec.n_state <= T_PRIOR_COLUMN - 2:
            raise ChutelineError(
                "v_prior, T_prior and T_pilot_bc_width need the reduced-state inputs (features events+state)"
            )
        self.n_point = 2 * spec.n_frequencies + (2 if spec.raw_inputs else 0) + n_event_features(spec) + spec.n_state
        self.proj = nn.Linear(self.n_point + spec.n_context, spec.width)
        self.blocks = nn.ModuleList([ResidualBlock(spec.width, spec.linears_per_block) for _ in range(spec.n_blocks)])
        self.bottleneck: nn.Linear | None
        if spec.bottleneck:
            self.bottleneck = nn.Linear(spec.width, spec.bottleneck)
            head_in = spec.bottleneck
        else:
            self.bottleneck = None
            head_in = spec.width
        self.head_alpha = nn.Linear(head_in, 1)
        self.head_T = nn.Linear(head_in, 1)
        self.head_v = nn.Linear(head_in, 1)
        self.act = nn.SiLU()

    # ------------------------------------------------------------------ pieces

    def point_features(self, x: torch.Tensor, context: torch.Tensor | None = None) -> torch.Tensor:
        """Fourier (raw, event, state) features of x = (t_norm, s_norm[, state]), shape (B, n_point)."""
        n_state = self.spec.n_state
        if x.shape[-1] != 2 + n_state:
            raise ValueError(f"x has {x.shape[-1]} columns; this network takes 2 + {n_state} (t_norm, s_norm, state)")
        state = x[:, 2:] if n_state else None
        x = x[:, :2] if n_state else x
        x0 = x
        if self.spec.input_affine:
            x = x * self.in_scale + self.in_shift
        parts = [self.fourier(x)]
        if self.spec.raw_inputs:
            parts.append(x)
        if self.spec.event_basis:
            if context is None:
                raise ValueError("event features need the context")
            parts.append(event_features(x0, context, self.spec))
        if state is not None:
            parts.append(state)
        return torch.cat(parts, dim=-1) if len(parts) > 1 else parts[0]

    def context_bias(self, context: torch.Tensor | None) -> torch.Tensor:
        """Projection bias plus the contribution of the context: ``b_p + W_f f``.

        For one configuration this is computed once per batch (a query speed-up, exact in
        real arithmetic).
        """
        if self.spec.n_context == 0:
            return self.proj.bias
        if context is None:
            raise ValueError("this network needs a context (tape features)")
        Wf = self.proj.weight[:, self.n_point :]
        return self.proj.bias + context @ Wf.T

    def forward(self, x: torch.Tensor, context: torch.Tensor | None = None) -> torch.Tensor:
        feats = self.point_features(x, context)
        Wx = self.proj.weight[:, : self.n_point]
        h = self.act(feats @ Wx.T + self.context_bias(context))
        for blk in self.blocks:
            h = blk(h)
        if self.bottleneck is not None:
            h = self.act(self.bottleneck(h))
        a = torch.sigmoid(self.head_alpha(h))
        heads = _heads_T_v(self.head_T(h), self.head_v(h), x, self.spec, first_reach(context))
        return torch.cat([a, *heads], dim=-1)

    def physical(self, x: torch.Tensor, context: torch.Tensor | None = None) -> torch.Tensor:
        """Outputs in physical units: columns alpha [-], T [N, bundle], v_y [m/s]."""
        out = self.forward(x, context)
        scale = out.new_tensor([1.0, self.spec.T_scale_N, self.spec.v_scale_m_s])
        return out * scale


def count_parameters(module: nn.Module) -> int:
    """Number of trainable parameters (buffers such as the Fourier matrix excluded)."""
    return sum(p.numel() for p in module.parameters() if p.requires_grad)


def build(spec: ArchSpec, seed: int = 0) -> SurrogateNet:
    """Build a network with weights initialised from ``seed`` (torch's default init)."""
    with torch.random.fork_rng(devices=[]):
        torch.manual_seed(seed)
        return SurrogateNet(spec)


class BoundNet:
    """A network with one configuration's context folded in: the fast, exact query path.

    Everything that depends on the configuration alone is computed once, here, instead of
    once per batch: the context's contribution to the projection (``b_p + W_f f``, a bias),
    the tape slots of the event features (slots without a tape give zero features, so they
    and their projection columns are dropped), the stretch-time constants, and transposed,
    contiguous copies of every weight (one ``addmm`` per Linear, the three heads merged into
    one). The trunk runs in place (SiLU, the residual add) and large batches in chunks of ``chunk`` rows so that
    the activations stay in cache. The point features are computed in the same operation order
    as :meth:`SurrogateNet.point_features` (the Fourier phases reach ~10^2 rad, so a fused
    multiply-add there would already change the result at 1e-5); the outputs match
    ``net.forward(x, context)`` to float32 rounding (~1e-6 of each output's scale,
    tests/unit/surrogate/test_surrogate_fast.py).

    Call it on ``x`` of shape (B, 2 + n_state) = (t_norm, s_norm[, state]), float32, under
    ``torch.inference_mode()`` or ``torch.no_grad()``; returns the (B, 3) normalised outputs
    of :meth:`SurrogateNet.forward` (:meth:`physical`: physical units).
    """

    def __init__(self, net: SurrogateNet, context: torch.Tensor | None = None, chunk: int = 4096) -> None:
        spec = net.spec
        if spec.linears_per_block != 1:
            raise ValueError("BoundNet supports one Linear per residual block")
        self.spec = spec
        self.chunk = int(chunk)
        with torch.no_grad():
            ctx = None
            if spec.n_context:
                if context is None:
                    raise ValueError("this network needs a context (tape features)")
                ctx = context.detach().to(torch.float32).reshape(-1)
            self.in_scale = net.in_scale.detach().clone() if spec.input_affine else None
            self.in_shift = net.in_shift.detach().clone() if spec.input_affine else None
            self.B = net.fourier.B.detach().clone()
            W = net.proj.weight.detach()
            n_base = 2 * spec.n_frequencies + (2 if spec.raw_inputs else 0)
            cols = list(range(n_base))
            # event features: the present tape slots only, with their constants
            self.tapes: torch.Tensor | None = None
            self.stretch_t: torch.Tensor | None = None
            if spec.event_basis:
                assert ctx is not None
                tapes = ctx[:18].reshape(6, 3)
                idx = [k for k in range(6) if float(tapes[k, 0]) > 0.0]
                if idx:
                    t_k = tapes[idx]
                    # (s_k, t_reach, t_break, span): the same values event_features computes
                    span = torch.clamp(t_k[:, 2] - t_k[:, 1], min=1e-5)
                    self.tapes = torch.stack([t_k[:, 0], t_k[:, 1], t_k[:, 2], span], dim=0).contiguous()
                for j in range(n_tape_terms(spec)):
                    cols += [n_base + 6 * j + k for k in idx]
                if spec.n_context == 19:
                    self.stretch_t = ctx[18:19].clone()
                    cols += [n_base + 6 * n_tape_terms(spec) + i for i in range(3)]
            n_ev = n_event_features(spec)
            cols += [n_base + n_ev + i for i in range(spec.n_state)]
            self.tau = [v / spec.t_max_s for v in spec.event_tau_s]
            self.delay = spec.wave_delay_s / spec.t_max_s
            self.stretch_tau = [v / spec.t_max_s for v in spec.stretch_tau_s]
            self.W_proj = W[:, cols].T.contiguous()
            self.b_proj = net.context_bias(ctx).detach().clone()
            self.t_first = first_reach(ctx)
            self.blocks: list[tuple[torch.Tensor, torch.Tensor, torch.Tensor, torch.Tensor, float]] = []
            for blk in net.blocks:
                assert isinstance(blk, ResidualBlock)
                lin = blk.body[0]
                assert isinstance(lin, nn.Linear)
                self.blocks.append(
                    (
                        lin.weight.detach().T.contiguous(),
                        lin.bias.detach().clone(),
                        blk.norm.weight.detach().clone(),
                        blk.norm.bias.detach().clone(),
                        float(blk.norm.eps),
                    )
                )
            self.bottleneck: tuple[torch.Tensor, torch.Tensor] | None = None
            if net.bottleneck is not None:
                self.bottleneck = (net.bottleneck.weight.detach().T.contiguous(), net.bottleneck.bias.detach().clone())
            heads = (net.head_alpha, net.head_T, net.head_v)
            self.W_head = torch.cat([h.weight.detach() for h in heads]).T.contiguous()
            self.b_head = torch.cat([h.bias.detach() for h in heads]).clone()
            self.scale = torch.tensor([1.0, spec.T_scale_N, spec.v_scale_m_s], dtype=torch.float32)

    def _features(self, x: torch.Tensor) -> torch.Tensor:
        state = None
        if self.spec.n_state:
            state = x[:, 2:]
            x = x[:, :2]
        xa = x
        if self.in_scale is not None and self.in_shift is not None:
            xa = x * self.in_scale + self.in_shift
        p = xa @ self.B
        parts = [torch.sin(p), torch.cos(p)]
        if self.spec.raw_inputs:
            parts.append(xa)
        if self.spec.event_basis:
            t = x[:, :1]
            if self.tapes is not None:
                sk, tr, tb, span = self.tapes
                parts += _tape_terms(t, x[:, 1:2], sk, tr, tb, span, self.tau, delay=self.delay)
            if self.stretch_t is not None:
                parts += _stretch_terms(t, self.stretch_t, self.stretch_tau)
        if state is not None:
            parts.append(state)
        return torch.cat(parts, dim=1)

    def _run(self, x: torch.Tensor) -> torch.Tensor:
        silu = nn.functional.silu
        h = silu(torch.addmm(self.b_proj, self._features(x), self.W_proj), inplace=True)
        for W, b, g, beta, eps in self.blocks:
            z = silu(torch.addmm(b, h, W), inplace=True)
            h.add_(nn.functional.layer_norm(z, (z.shape[1],), g, beta, eps))  # h is this call's own buffer
        if self.bottleneck is not None:
            h = silu(torch.addmm(self.bottleneck[1], h, self.bottleneck[0]), inplace=True)
        o = torch.addmm(self.b_head, h, self.W_head)
        heads = _heads_T_v(o[:, 1:2], o[:, 2:], x, self.spec, self.t_first)
        return torch.cat([torch.sigmoid(o[:, :1]), *heads], dim=1)

    def __call__(self, x: torch.Tensor) -> torch.Tensor:
        if x.shape[0] <= self.chunk:
            return self._run(x)
        return torch.cat([self._run(c) for c in x.split(self.chunk)])

    def physical(self, x: torch.Tensor) -> torch.Tensor:
        """Outputs in physical units: columns alpha [-], T [N, bundle], v_y [m/s]."""
        return self(x) * self.scale
