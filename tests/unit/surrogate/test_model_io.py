"""Saving and loading: identical outputs after a round trip; non-safetensors weights refused."""

import json
import pickle

import numpy as np
import pytest

torch = pytest.importorskip("torch")

from chuteline.errors import ChutelineError  # noqa: E402
from chuteline.surrogate import model_io  # noqa: E402
from chuteline.surrogate.network import arch_preset, build  # noqa: E402


def _meta():
    return {"features": {"kind": "none", "t_max_s": 1.5, "F_ref_N": 2000.0}}


def test_round_trip_gives_identical_outputs(tmp_path):
    net = build(arch_preset("cpu"), seed=5).eval()
    model_io.save(tmp_path, net, _meta())
    net2, meta = model_io.load(tmp_path)
    x = torch.rand(1000, 2 + net.spec.n_state)
    c = torch.randn(net.spec.n_context)
    with torch.no_grad():
        assert torch.equal(net(x, c), net2(x, c))
    assert meta["arch"]["name"] == "cpu"
    assert (tmp_path / "model.safetensors").read_bytes()[8:9] == b"{"


def test_round_trip_through_the_query_api(tiny_model):
    from chuteline.surrogate.query import Surrogate

    a, b = Surrogate.load(tiny_model.dir), Surrogate.load(tiny_model.dir)
    X = np.random.default_rng(0).random((500, 2 + a.net.spec.n_state))
    ctx = np.zeros(a.net.spec.n_context)
    assert np.array_equal(a.raw(X, ctx), b.raw(X, ctx))


def test_pickled_weights_are_refused(tmp_path):
    net = build(arch_preset("cpu"))
    model_io.save(tmp_path, net, _meta())
    torch.save(net.state_dict(), tmp_path / "model.safetensors")  # a pickle under the right name
    with pytest.raises(ChutelineError, match="not a safetensors file"):
        model_io.load(tmp_path)


def test_other_weight_suffix_is_refused(tmp_path):
    net = build(arch_preset("cpu"))
    model_io.save(tmp_path, net, _meta())
    (tmp_path / "model.pt").write_bytes(pickle.dumps({"a": 1}))
    meta = json.loads((tmp_path / "model.json").read_text())
    meta["weights"] = "model.pt"
    (tmp_path / "model.json").write_text(json.dumps(meta))
    with pytest.raises(ChutelineError, match=r"\.safetensors"):
        model_io.load(tmp_path)


def test_garbage_and_missing(tmp_path):
    with pytest.raises(ChutelineError, match="no model.json"):
        model_io.load(tmp_path)
    net = build(arch_preset("cpu"))
    model_io.save(tmp_path, net, _meta())
    (tmp_path / "model.safetensors").write_bytes(b"\x00" * 3)
    with pytest.raises(ChutelineError, match="not a safetensors file"):
        model_io.load(tmp_path)
