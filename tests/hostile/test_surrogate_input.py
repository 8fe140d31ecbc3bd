"""The surrogate's commands: non-finite input, altered weights, malformed model.json, bad options."""

from __future__ import annotations

import hashlib
import json
import shutil

import pytest

torch = pytest.importorskip("torch")

from chuteline.errors import ChutelineError  # noqa: E402
from chuteline.surrogate import model_io  # noqa: E402
from chuteline.surrogate.query import Surrogate, pretrained_dir  # noqa: E402

from .conftest import cli, refused  # noqa: E402

SHIPPED = pretrained_dir("cpu")
pytestmark = pytest.mark.skipif(not (SHIPPED / "model.json").is_file(), reason="no shipped cpu model")


@pytest.fixture
def model_copy(tmp_path):
    d = tmp_path / "model"
    shutil.copytree(SHIPPED, d)
    return d


def test_the_shipped_model_carries_the_checksum_of_its_weights():
    meta = json.loads((SHIPPED / "model.json").read_text())
    assert meta["weights_sha256"] == hashlib.sha256((SHIPPED / meta["weights"]).read_bytes()).hexdigest()


def test_save_writes_the_checksum_itself(tmp_path):
    from chuteline.surrogate.network import arch_preset, build

    model_io.save(tmp_path, build(arch_preset("cpu")), {"features": {"kind": "none"}})
    meta = json.loads((tmp_path / "model.json").read_text())
    assert meta["weights_sha256"] == hashlib.sha256((tmp_path / "model.safetensors").read_bytes()).hexdigest()


def test_altered_weights_are_refused(model_copy):
    w = model_copy / "model.safetensors"
    data = bytearray(w.read_bytes())
    data[-5] ^= 0x01  # one bit of one weight
    w.write_bytes(bytes(data))
    with pytest.raises(ChutelineError, match="SHA-256"):
        Surrogate.load(model_copy)


@pytest.mark.parametrize(
    ("change", "word"),
    [
        (lambda m: m.pop("arch"), "arch"),
        (lambda m: m.update(arch=[1, 2]), "arch"),
        (lambda m: m.update(arch={"name": "cpu"}), "arch"),
        (lambda m: m.pop("features"), "malformed"),
        (lambda m: m.update(normalisation="fast"), "malformed"),
        (lambda m: m.update(weights="../../model.safetensors"), "inside the model directory"),
        (lambda m: m.update(weights="/etc/passwd"), "inside the model directory"),
        (lambda m: m.pop("weights_sha256"), "weights_sha256"),
    ],
)
def test_malformed_model_json_is_one_line(model_copy, change, word):
    meta = json.loads((model_copy / "model.json").read_text())
    change(meta)
    (model_copy / "model.json").write_text(json.dumps(meta))
    with pytest.raises(ChutelineError, match=word):
        Surrogate.load(model_copy)


def test_query_refuses_non_finite_points_and_bad_model_names(work, model_copy):
    for t, s in (("0.5", "nan"), ("inf", "0.5"), ("nan", "0.5")):
        refused(work, "query", "cpu", "--config", "paper-tapes6", "--t", t, "--s", s, match="finite")
    refused(work, "query", "../../../etc", "--config", "paper-tapes6", "--t", "0.5", "--s", "0.5")
    (model_copy / "model.json").write_text("{not json")
    refused(work, "query", str(model_copy), "--config", "paper-tapes6", "--t", "0.5", "--s", "0.5", match="JSON")


def test_query_answers_strict_json(work, tmp_path):
    import yaml

    from chuteline.surrogate import Surrogate

    base = tmp_path / "base.yaml"  # the model's own base: the presets may be recalibrated since
    base.write_text(yaml.safe_dump(Surrogate.pretrained("cpu").base))
    r = cli("query", "cpu", "--config", str(base), "--t", "1.1", "--s", "0.5")
    assert r.exit_code == 0, r.stderr
    json.loads(r.stdout, parse_constant=lambda c: pytest.fail(f"{c} printed"))


@pytest.mark.parametrize(
    "args",
    [
        ["--steps", "-5"],
        ["--steps", "0"],
        ["--lr", "nan"],
        ["--lr", "-1"],
        ["--batch-size", "0"],
        ["--threads", "0"],
        ["--threads", "100000"],
        ["--workers", "0"],
        ["--workers", "100000"],
        ["--n-configs", "-1"],
        ["--physics-weight", "inf"],
        ["--checkpoint-every", "0"],
        ["--physics", "gravity"],
        ["--arch", "huge"],
        ["--t-max-s", "nan"],
        ["--n-nodes", "3"],
        ["--points-per-config", "0"],
    ],
)
def test_train_options_are_checked_before_any_data(work, args):
    refused(work, "train", "--out", "m", "--no-progress", *args)


def test_out_conflicts_of_the_surrogate_commands(work):
    (work / "file").write_text("x")
    refused(work, "train", "--out", "file", "--steps", "1", "--no-progress", match="not a folder")
    refused(work, "evaluate", "cpu", "--out", "file", match="not a folder")
    (work / "dir.nc").mkdir()
    refused(work, "field", "cpu", "--config", "paper-tapes6", "--out", "dir.nc", match="is a folder")


def test_a_field_grid_beyond_memory_is_refused_with_its_estimate(work):
    line = refused(
        work, "field", "cpu", "--config", "paper-tapes6", "--out", "f.nc", "--dt-ms", "0.01", "--n-s", "10000"
    )
    assert "GiB" in line and "memory" in line
