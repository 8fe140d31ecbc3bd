"""Architectures: exact parameter counts, output ranges, the context shortcut."""

import dataclasses

import pytest

torch = pytest.importorskip("torch")

from chuteline.errors import ChutelineError  # noqa: E402
from chuteline.surrogate.network import arch_preset, build, count_parameters  # noqa: E402


def test_paper_a_has_the_papers_count():
    net = build(arch_preset("paper-a"))
    assert count_parameters(net) == 323_335  # paper Sect. 2.3: "323,335 trainable parameters"


def test_paper_a_without_input_affine_is_one_linear_per_block():
    spec = dataclasses.replace(arch_preset("paper-a"), input_affine=False)
    assert count_parameters(build(spec)) == 323_331  # MODEL.md section 6


def test_paper_a_two_linears_per_block():
    spec = dataclasses.replace(arch_preset("paper-a"), input_affine=False, linears_per_block=2)
    assert count_parameters(build(spec)) == 586_499  # MODEL.md section 6


def test_paper_b_count():
    assert count_parameters(build(arch_preset("paper-b"))) == 1_707_015


def test_cpu_count():
    assert count_parameters(build(arch_preset("cpu"))) == 65_927  # 65,159 + 6 state inputs x 128
    plain = dataclasses.replace(
        arch_preset("cpu"), event_basis=False, n_context=18, width=96, n_state=0, v_prior=False, T_pilot_bc_width=0.0
    )
    assert count_parameters(build(plain)) == 36_967


def test_fourier_matrix_is_a_fixed_buffer():
    net = build(arch_preset("paper-a"))
    names = [n for n, _ in net.named_parameters()]
    assert not any("fourier" in n for n in names)
    assert "fourier.B" in net.state_dict()
    assert tuple(net.fourier.B.shape) == (2, 48)


def test_head_scales_are_bundle_scales():
    assert arch_preset("paper-a", n_lines=10).T_scale_N == 50_000.0  # 5000 N per line x 10
    assert arch_preset("paper-a", n_lines=4).T_scale_N == 20_000.0
    assert arch_preset("paper-a").v_scale_m_s == 50.0


@pytest.mark.parametrize("name", ["paper-a", "cpu"])
def test_output_ranges(name):
    spec = arch_preset(name)
    net = build(spec, seed=3)
    with torch.no_grad():  # push the heads to extremes
        for h in (net.head_alpha, net.head_T, net.head_v):
            h.weight.mul_(200.0)
            h.bias.add_(50.0 * torch.randn_like(h.bias))
    g = torch.Generator().manual_seed(0)
    x = torch.rand(5000, 2 + spec.n_state, generator=g) * 3 - 1
    ctx = torch.randn(5000, spec.n_context, generator=g) if spec.n_context else None
    out = net.physical(x, ctx)
    a, T = out[:, 0], out[:, 1]
    assert torch.all((a >= 0) & (a <= 1))
    assert torch.all(T >= 0)
    assert torch.isfinite(out).all()


def test_context_vector_broadcasts_like_per_row_context():
    spec = arch_preset("cpu")
    net = build(spec, seed=1)
    x = torch.rand(64, 2 + spec.n_state)
    f = torch.randn(spec.n_context)
    a = net(x, f)
    b = net(x, f.expand(64, -1))
    assert torch.allclose(a, b, atol=1e-6)


def test_unknown_preset_is_a_one_line_error():
    with pytest.raises(ChutelineError, match="unknown architecture"):
        arch_preset("paper-z")


def test_event_features_follow_the_loading_envelope():
    from chuteline.surrogate.network import event_features, n_event_features

    spec = arch_preset("cpu", event_basis=True, n_context=19, t_max_s=1.0)
    assert n_event_features(spec) == 27
    ctx = torch.zeros(19)
    ctx[0:3] = torch.tensor([0.8, 0.10, 0.12])  # one tape at s = 0.8, reached 0.10, broken 0.12
    ctx[18] = 0.9  # stretch
    t = torch.tensor([0.05, 0.11, 0.12, 0.12 + 0.003, 0.5])
    x = torch.stack([t, torch.full_like(t, 0.95)], dim=1)
    f = event_features(x, ctx, spec)
    assert f.shape == (5, 27)
    e1 = f[:, 0]  # slot 0, tau = 3 ms
    assert torch.allclose(e1, torch.tensor([0.0, 0.5, 1.0, float(torch.exp(torch.tensor(-1.0))), 0.0]), atol=1e-4)
    assert torch.all(f[:, 1:6] == 0)  # absent slots 1..5 of e1 are zero
    assert torch.allclose(f[:, 12], e1 * torch.sigmoid(torch.tensor(0.15 / 0.01)), atol=1e-6)
    h = f[:, 24]
    assert h[0] < 1e-6 and h[-1] < 1e-6  # before the stretch time


def test_event_basis_count():
    spec = arch_preset("cpu", event_basis=True, n_context=19, width=96, n_state=0, v_prior=False, T_pilot_bc_width=0.0)
    assert count_parameters(build(spec)) == 36_967 + 96 + 27 * 96  # 1 more context value, 27 features


def test_cpu_fast_is_the_cpu_preset_at_width_64():
    fast, cpu = arch_preset("cpu-fast"), arch_preset("cpu")
    assert dataclasses.replace(fast, name="cpu", width=128) == cpu
    assert count_parameters(build(fast)) == 20_679
