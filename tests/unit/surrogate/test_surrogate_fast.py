"""The fast query path (BoundNet, the configuration folded in) matches the plain forward."""

import numpy as np
import pytest

torch = pytest.importorskip("torch")

from chuteline.config import config_from_dict  # noqa: E402
from chuteline.surrogate.features import TapeEvents  # noqa: E402
from chuteline.surrogate.network import BoundNet, arch_preset, build  # noqa: E402
from chuteline.surrogate.query import Surrogate, pretrained_dir  # noqa: E402

#: float32 rounding, relative to each output column's largest magnitude
TOL = 1e-5


def _rel(out, ref):
    scale = ref.abs().max(dim=0).values.clamp(min=1e-12)
    return float(((out - ref).abs().max(dim=0).values / scale).max())


def _context(n_tapes: int, n_context: int, rng: np.random.Generator) -> torch.Tensor:
    """An ``events``-style context: (s_k, t_reach, t_break) in the first n_tapes slots, zeros after."""
    c = np.zeros(n_context, dtype=np.float32)
    for k in range(n_tapes):
        tr = rng.uniform(0.05, 0.5)
        c[3 * k : 3 * k + 3] = (rng.uniform(0.1, 0.9), tr, tr + rng.uniform(0.0, 0.1))
    if n_context == 19:
        c[18] = rng.uniform(0.3, 0.8)
    return torch.from_numpy(c)


def _points(n: int, rng: np.random.Generator, cols: int = 2) -> torch.Tensor:
    return torch.from_numpy(rng.uniform(0.0, 1.0, (n, cols)).astype(np.float32))


@pytest.mark.parametrize("n_tapes", [0, 1, 6])
def test_bound_matches_forward_cpu_preset(n_tapes):
    rng = np.random.default_rng(n_tapes)
    net = build(arch_preset("cpu", width=32, n_blocks=2, n_frequencies=16), seed=1).eval()
    ctx = _context(n_tapes, net.spec.n_context, rng)
    fast = BoundNet(net, ctx, chunk=256)
    with torch.inference_mode():
        for n in (1, 7, 1000):  # one query, a small batch, several chunks with a ragged end
            x = _points(n, rng, 2 + net.spec.n_state)
            assert _rel(fast(x), net(x, ctx)) < TOL
            assert _rel(fast.physical(x), net.physical(x, ctx)) < TOL


@pytest.mark.parametrize("name", ["paper-a", "paper-b"])
def test_bound_matches_forward_paper(name):
    rng = np.random.default_rng(0)
    over = {"width": 64, "n_blocks": 2} if name == "paper-b" else {}
    net = build(arch_preset(name, **over), seed=2).eval()
    ctx = torch.from_numpy(rng.uniform(0, 1, net.spec.n_context).astype(np.float32)) if net.spec.n_context else None
    fast = BoundNet(net, ctx, chunk=300)
    with torch.inference_mode():
        for n in (1, 1000):
            x = _points(n, rng)
            out, ref = fast(x), net(x, ctx)
            assert out.shape == ref.shape == (n, 3)
            assert _rel(out, ref) < TOL


def test_bound_needs_context():
    net = build(arch_preset("cpu", width=16, n_blocks=1, n_frequencies=8)).eval()
    with pytest.raises(ValueError, match="context"):
        BoundNet(net, None)


@pytest.mark.skipif(not (pretrained_dir("cpu") / "model.json").is_file(), reason="no shipped cpu model")
def test_surrogate_predict_fast_equals_plain():
    sur = Surrogate.pretrained("cpu")
    cfg = config_from_dict(sur.base)
    ev = TapeEvents((), (), 1.0)
    t = np.linspace(0.0, 1.5, 301)[:, None]
    s = np.linspace(0.0, 1.0, 21)[None, :]
    assert sur.fast
    fast = sur.predict(cfg, t, s, events=ev)
    again = sur.predict(cfg, t, s, events=ev)  # the cached bound network
    sur.fast = False
    plain = sur.predict(cfg, t, s, events=ev)
    for k in ("alpha", "tension_N", "v_y_m_s"):
        scale = np.abs(plain[k]).max()
        assert np.abs(fast[k] - plain[k]).max() <= TOL * scale, k
        np.testing.assert_array_equal(fast[k], again[k])


def test_raw_with_one_context_per_row(tiny_model):
    """Surrogate.raw with a context per point (as the optimizer calls it): fast == plain."""
    sur = Surrogate.load(tiny_model.dir)
    rng = np.random.default_rng(3)
    n_ctx = sur.net.spec.n_context
    blocks = [np.broadcast_to(_context(k, n_ctx, rng).numpy(), (50 + k, n_ctx)) for k in (0, 2, 2, 6)]
    C = np.concatenate(blocks)
    X = rng.uniform(0.0, 1.0, (len(C), 2 + sur.net.spec.n_state))
    fast = sur.raw(X, C)
    sur.fast = False
    plain = sur.raw(X, C)
    assert fast.shape == plain.shape == (len(C), 3)
    assert np.all(np.abs(fast - plain).max(axis=0) <= TOL * np.abs(plain).max(axis=0))


def test_bound_matches_forward_with_state_inputs():
    """Per-point state columns (events+state) go through the fast path exactly too."""
    rng = np.random.default_rng(5)
    net = build(arch_preset("cpu", width=32, n_blocks=2, n_frequencies=16, n_state=6), seed=4).eval()
    ctx = _context(3, net.spec.n_context, rng)
    fast = BoundNet(net, ctx, chunk=128)
    with torch.inference_mode():
        x = torch.from_numpy(rng.uniform(0.0, 1.0, (500, 8)).astype(np.float32))
        assert _rel(fast(x), net(x, ctx)) < TOL
        with pytest.raises(ValueError, match="columns"):
            net(x[:, :2], ctx)


def test_velocity_prior_is_added_exactly():
    """v_prior: with a zero velocity head the network answers the reduced model's velocity."""
    rng = np.random.default_rng(6)
    net = build(arch_preset("cpu", width=32, n_blocks=2, n_frequencies=16, n_state=6, v_prior=True), seed=4).eval()
    with torch.no_grad():
        net.head_v.weight.zero_()
        net.head_v.bias.zero_()
    ctx = _context(2, net.spec.n_context, rng)
    x = torch.from_numpy(rng.uniform(-1.0, 1.0, (300, 8)).astype(np.float32))
    with torch.inference_mode():
        assert torch.equal(net(x, ctx)[:, 2], x[:, 4])
        assert torch.equal(BoundNet(net, ctx, chunk=64)(x)[:, 2], x[:, 4])
    with pytest.raises(Exception, match="v_prior, T_prior and T_pilot_bc_width need the reduced-state"):
        build(arch_preset("cpu", n_state=0))


def test_priors_payload_condition_and_fast_path():
    """T_prior and the end conditions: exact in the fast path; v at s = 0 and s = 1 is the prior."""
    rng = np.random.default_rng(7)
    over = {"n_state": 6, "v_prior": True, "T_prior": True, "v_payload_bc_width": 0.01, "v_pilot_bc_width": 0.01}
    net = build(arch_preset("cpu", width=32, n_blocks=2, n_frequencies=16, **over), seed=5).eval()
    ctx = _context(4, net.spec.n_context, rng)
    x = torch.from_numpy(rng.uniform(0.0, 1.0, (400, 8)).astype(np.float32))
    x[:50, 1] = 0.0  # the payload end
    x[50:100, 1] = 1.0  # the pilot-chute end
    with torch.inference_mode():
        out = net(x, ctx)
        assert _rel(BoundNet(net, ctx, chunk=64)(x), out) < TOL
        assert torch.equal(out[:100, 2], x[:100, 4])
        assert not torch.equal(out[100:, 2], x[100:, 4])
        assert (out[:, 1] >= 0).all()


def test_initial_condition_on_tension_is_exact():
    """T_ic_tau_s: T = 0 at t = 0 for every s, T > 0 after, the same in the fast path."""
    rng = np.random.default_rng(8)
    over = {"n_state": 6, "v_prior": True, "T_ic_tau_s": 0.002}
    net = build(arch_preset("cpu", width=32, n_blocks=2, n_frequencies=16, **over), seed=6).eval()
    ctx = _context(3, net.spec.n_context, rng)
    x = torch.from_numpy(rng.uniform(0.0, 1.0, (300, 8)).astype(np.float32))
    x[:100, 0] = 0.0  # t = 0
    with torch.inference_mode():
        out = net(x, ctx)
        assert _rel(BoundNet(net, ctx, chunk=64)(x), out) < TOL
        assert torch.equal(out[:100, 1], torch.zeros(100))
        assert (out[100:, 1] > 0).all()
        plain = build(arch_preset("cpu", width=32, n_blocks=2, n_frequencies=16, n_state=6, v_prior=True), seed=6)
        plain.load_state_dict(net.state_dict())
        late = x[100:].clone()
        late[:, 0] = 0.5  # 0.75 s: the factor is 1 to float32 rounding
        assert torch.allclose(net(late, ctx)[:, 1], plain.eval()(late, ctx)[:, 1], rtol=1e-6, atol=0)


@pytest.mark.parametrize("n_tapes", [0, 2, 6])
def test_retarded_event_features_exact_and_delayed(n_tapes):
    """wave_delay_s: the two extra features per tape are the masked ones at t - (s - s_k) L / c."""
    from chuteline.surrogate.network import event_features, n_event_features

    rng = np.random.default_rng(10 + n_tapes)
    delay_s = 0.01
    net = build(arch_preset("cpu", width=32, n_blocks=2, n_frequencies=16, wave_delay_s=delay_s), seed=7).eval()
    assert n_event_features(net.spec) == 6 * 6 + 3
    ctx = _context(n_tapes, net.spec.n_context, rng)
    x = torch.from_numpy(rng.uniform(0.0, 1.0, (400, 8)).astype(np.float32))
    with torch.inference_mode():
        assert _rel(BoundNet(net, ctx, chunk=64)(x), net(x, ctx)) < TOL
        if n_tapes:
            s_k = float(ctx[0])
            pts = torch.tensor([[0.3, s_k + 0.5]], dtype=torch.float32)
            late = event_features(pts, ctx, net.spec)
            dt = 0.5 * delay_s / net.spec.t_max_s
            early = event_features(pts - torch.tensor([[dt, 0.0]]), ctx, net.spec)
            # slot 0: masked terms are columns 2*6, 3*6; their retarded copies 4*6, 5*6
            assert torch.allclose(late[0, [24, 30]], early[0, [12, 18]], atol=1e-6)


def test_pilot_end_tension_condition_holds_before_the_first_reach_only():
    """T_pilot_bc_width: T(t, 1) is the reduced model's tension (through the prior's softplus)
    before the first tape's reach, whatever the head says; free after it and below the end."""
    from chuteline.surrogate.network import CHI_COLUMN, T_PRIOR_BETA, T_PRIOR_COLUMN

    rng = np.random.default_rng(9)
    over = {"n_state": 6, "v_prior": True, "T_prior": True, "T_pilot_bc_width": 0.01, "T_pilot_bc_tau_s": 0.002}
    net = build(arch_preset("cpu", width=32, n_blocks=2, n_frequencies=16, **over), seed=7).eval()
    with torch.no_grad():
        net.head_T.weight.zero_()
        net.head_T.bias.fill_(0.5)  # a head far from the prior, so the condition is what pins T
    ctx = torch.zeros(net.spec.n_context)
    ctx[0:3] = torch.tensor([0.8, 0.1, 0.12])  # the first tape slot: s_k 0.8, reached at t_norm 0.1
    ctx[18] = 0.7  # line stretch
    x = torch.from_numpy(rng.uniform(0.0, 1.0, (300, 8)).astype(np.float32))
    x[:, T_PRIOR_COLUMN] = torch.from_numpy(rng.uniform(0.05, 0.2, 300).astype(np.float32))
    x[:, CHI_COLUMN] = 1.0  # on the deployed line: the state input is the reduced tension itself
    x[:100, 1], x[:100, 0] = 1.0, torch.from_numpy(rng.uniform(0.0, 0.08, 100).astype(np.float32))  # end, before
    x[100:200, 1], x[100:200, 0] = 1.0, torch.from_numpy(rng.uniform(0.12, 1.0, 100).astype(np.float32))  # 8+ tau after
    x[200:, 1] = torch.from_numpy(rng.uniform(0.0, 0.9, 100).astype(np.float32))  # below the end
    prior = torch.nn.functional.softplus(x[:, T_PRIOR_COLUMN] * T_PRIOR_BETA) / T_PRIOR_BETA
    with torch.inference_mode():
        out = net(x, ctx)
        assert _rel(BoundNet(net, ctx, chunk=64)(x), out) < TOL
        # before the reach (at least 5 tau ahead of it) the gate is closed to ~1e-3 of the head
        early = x[:100, 0] <= 0.1  # up to the reach itself (the gate is shifted 4 tau late)
        assert torch.allclose(out[:100][early, 1], prior[:100][early], rtol=0, atol=1e-2)
        assert (out[100:200, 1] - prior[100:200]).abs().min() > 0.05  # after the reach: the head acts
        assert (out[200:, 1] - prior[200:]).abs().min() > 0.05  # below the end likewise


def test_pilot_end_tension_condition_without_the_prior_blends_the_reduced_tension_in():
    """T_pilot_bc_width without T_prior: T(t, 1) = the reduced model's tension up to the first
    reach, the plain softplus head below the end and after it; the fast path agrees."""
    from chuteline.surrogate.network import CHI_COLUMN, T_PRIOR_COLUMN

    rng = np.random.default_rng(10)
    over = {"n_state": 6, "v_prior": True, "T_pilot_bc_width": 0.01}
    net = build(arch_preset("cpu", width=32, n_blocks=2, n_frequencies=16, **over), seed=8).eval()
    bare = {"n_state": 6, "v_prior": True, "T_pilot_bc_width": 0.0}
    plain = build(arch_preset("cpu", width=32, n_blocks=2, n_frequencies=16, **bare), seed=8).eval()
    ctx = torch.zeros(net.spec.n_context)
    ctx[0:3] = torch.tensor([0.8, 0.1, 0.12])
    ctx[18] = 0.7  # line stretch
    x = torch.from_numpy(rng.uniform(0.0, 1.0, (300, 8)).astype(np.float32))
    x[:, CHI_COLUMN] = 1.0  # on the deployed line: the state input is the reduced tension itself
    x[:100, 1], x[:100, 0] = 1.0, torch.from_numpy(rng.uniform(0.0, 0.1, 100).astype(np.float32))
    x[100:200, 1], x[100:200, 0] = 1.0, torch.from_numpy(rng.uniform(0.12, 1.0, 100).astype(np.float32))
    x[200:, 1] = torch.from_numpy(rng.uniform(0.0, 0.9, 100).astype(np.float32))
    with torch.inference_mode():
        # the line still in the pack (chi small at s = 1): the state input is chi x the pilot-end
        # tension, and the end is pinned to that tension, the indicator divided out
        packed = x[:10].clone()
        packed[:, CHI_COLUMN] = 0.05
        packed[:, T_PRIOR_COLUMN] = 0.05 * 0.088  # 440 N / 5000 N
        assert torch.allclose(net(packed, ctx)[:, 1], torch.full((10,), 0.088), rtol=0, atol=2e-3)
        out, ref = net(x, ctx), plain(x, ctx)
        assert _rel(BoundNet(net, ctx, chunk=64)(x), out) < TOL
        # the same weights (same seed, no new parameters): the plain head where the gate is shut
        assert torch.allclose(out[100:, 1], ref[100:, 1], rtol=1e-4, atol=1e-6)
        prior, head = x[:100, T_PRIOR_COLUMN], ref[:100, 1]
        assert ((out[:100, 1] - prior).abs() <= 0.02 * (head - prior).abs() + 1e-6).all()
        no_tapes = torch.zeros(net.spec.n_context)
        no_tapes[18] = 0.7  # no tape: pinned up to line stretch, free after it
        before = (x[:, 1] == 1.0) & (x[:, 0] < 0.69)
        after = (x[:, 1] == 1.0) & (x[:, 0] > 0.71)
        got = BoundNet(net, no_tapes)(x)[:, 1]
        assert torch.allclose(got[before], x[before, T_PRIOR_COLUMN], rtol=0, atol=1e-5)
        assert torch.allclose(got[after], plain(x, no_tapes)[after, 1], rtol=1e-4, atol=1e-6)
