"""Training: the loss falls, runs are reproducible, a resumed run equals an uninterrupted one."""

import dataclasses
import json

import pytest

torch = pytest.importorskip("torch")

from safetensors.torch import load_file  # noqa: E402
from synthetic_fields import TINY_DATA, synthetic_reduced, synthetic_simulate  # noqa: E402

from chuteline.surrogate import dataset as ds  # noqa: E402
from chuteline.surrogate.loss import LossSpec  # noqa: E402
from chuteline.surrogate.training import TrainSpec, lr_at, train  # noqa: E402

ARCH = {"width": 32, "n_blocks": 2, "n_frequencies": 16}


@pytest.fixture(scope="module")
def data(tmp_path_factory):
    spec = ds.DataSpec(**TINY_DATA)
    records, split = ds.generate(
        spec,
        tmp_path_factory.mktemp("data"),
        simulate=synthetic_simulate,
        simulate_reduced=synthetic_reduced,
        progress=False,
    )
    return spec, records, split


def _train(out, data, steps=40, **kw):
    spec, records, split = data
    ts = TrainSpec(
        steps=steps, batch_size=256, eval_every=10, checkpoint_every=10, threads=1, val_points_per_config=300
    )
    return train(
        "cpu",
        out,
        data=spec,
        records=records,
        split=split,
        arch_overrides=ARCH,
        train_spec=ts,
        progress=False,
        **kw,
    )


def test_tiny_training_lowers_the_loss(tiny_model):
    h = tiny_model.result.history
    assert h[-1].val.loss < 0.5 * h[0].val.loss
    assert h[0].step == 0 and h[-1].step == 300
    log = json.loads((tiny_model.dir / "train_log.json").read_text())
    assert tiny_model.result.val.rms_T_N == pytest.approx(log["val"]["val_rms_T_N"], rel=1e-12)
    assert [e.step for e in h] == [e["step"] for e in log["history"]]
    assert tiny_model.result.model_dir == tiny_model.dir and not tiny_model.result.stopped
    with pytest.raises(dataclasses.FrozenInstanceError):
        tiny_model.result.steps = 0


def test_reproducible_and_resume_equals_uninterrupted(tmp_path, data):
    _train(tmp_path / "a", data)
    _train(tmp_path / "b", data)
    r = _train(tmp_path / "c", data, stop_after=20)
    assert r.stopped and r.model_dir is None and r.val is None
    assert not (tmp_path / "c" / "model.safetensors").exists()
    _train(tmp_path / "c", data)  # resumes from step 20
    wa = load_file(str(tmp_path / "a" / "model.safetensors"))
    wb = load_file(str(tmp_path / "b" / "model.safetensors"))
    wc = load_file(str(tmp_path / "c" / "model.safetensors"))
    for k in wa:
        assert torch.equal(wa[k], wb[k]), k
        assert torch.equal(wa[k], wc[k]), k


@pytest.mark.parametrize("physics", ["momentum", "monotone"])
def test_physics_terms_run_and_are_finite(tmp_path, data, physics):
    r = _train(tmp_path, data, steps=10, features="events+stretch", loss=LossSpec(physics=physics, w_physics=1.0))
    assert "physics" in r.history[-1].terms
    assert r.history[-1].terms["physics"] >= 0.0


def test_learning_rate_schedule():
    ts = TrainSpec(steps=100, lr=1e-3, warmup_steps=10, min_lr_fraction=0.1)
    assert lr_at(0, ts) == pytest.approx(1e-4)
    assert lr_at(9, ts) == pytest.approx(1e-3)
    assert lr_at(99, ts) == pytest.approx(1e-4, rel=0.01)
    assert all(lr_at(k, ts) >= lr_at(k + 1, ts) for k in range(10, 99))


def test_state_inputs_train_and_refuse_the_physics_residual(tmp_path, data):
    """events+state: the state columns reach the network; the (t, s) residual is refused."""
    from chuteline.errors import ChutelineError
    from chuteline.surrogate.query import Surrogate

    r = _train(tmp_path / "st", data, steps=10, features="events+state")
    sur = Surrogate.load(tmp_path / "st")
    assert sur.net.spec.n_state == 6 and sur.features.n_state == 6
    cfg = data[1][1].config
    X = sur.inputs(cfg, [0.1, 0.2], [0.5, 0.5])
    assert X.shape == (2, 8)
    out = sur.predict(cfg, [0.1, 0.2], [0.5, 0.5], allow_extrapolation=True)
    assert out["tension_N"].shape == (2,) and (out["tension_N"] >= 0).all()
    assert r.history[-1].step == 10
    with pytest.raises(ChutelineError, match="physics"):
        _train(tmp_path / "ph", data, steps=2, features="events+state", loss=LossSpec(physics="momentum"))


def test_progress_on_a_log_file_is_a_line_every_tenth_of_the_steps(tmp_path, data, capsys):
    spec, records, split = data
    ts = TrainSpec(steps=20, batch_size=64, eval_every=20, checkpoint_every=20, threads=1, val_points_per_config=100)
    train("cpu", tmp_path, data=spec, records=records, split=split, arch_overrides=ARCH, train_spec=ts, progress=True)
    lines = [x for x in capsys.readouterr().err.splitlines() if x.startswith("train cpu: ")]
    assert [x.split(",")[0] for x in lines] == [f"train cpu: {k}/20" for k in range(0, 21, 2)]
