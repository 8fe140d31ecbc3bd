"""Saving and loading a trained surrogate: safetensors weights plus ``model.json``.

A model directory holds

- ``model.safetensors``: the network's state dict (weights and the fixed Fourier matrix B),
  float32, in the safetensors format (no code execution on load, unlike pickles);
- ``model.json``: ``format`` (= :data:`FORMAT`), ``weights`` (the file name),
  ``weights_sha256`` (the SHA-256 of the weights file, written by :func:`save` and checked
  by :func:`load`: altered or truncated weights are refused, not answered with), ``arch``
  (:class:`~chuteline.surrogate.network.ArchSpec`), ``features``
  (:class:`~chuteline.surrogate.features.FeatureSpec`), ``normalisation`` (t_max_s, T_scale_N,
  v_scale_m_s), ``training_range`` (time, tape count, positions, spacing, strengths),
  ``base_config`` (the configuration everything but the tapes was fixed to), ``data``
  (:class:`~chuteline.surrogate.dataset.DataSpec`), ``loss``, ``training`` and ``metrics``.

:func:`load` refuses a weights file that is not safetensors with a one-line
:class:`~chuteline.errors.ChutelineError`; this package never unpickles weights.
"""

from __future__ import annotations

import hashlib
import json
import struct
from pathlib import Path
from typing import Any

from chuteline._version import __version__
from chuteline.errors import ChutelineError

FORMAT = "chuteline-surrogate/1"
WEIGHTS = "model.safetensors"
META = "model.json"


def _check_safetensors(path: Path) -> None:
    """Raise unless ``path`` starts like a safetensors file (8-byte header size + JSON)."""
    if path.suffix != ".safetensors":
        raise ChutelineError(
            f"{path}: weights must be a .safetensors file (refusing {path.suffix or 'no suffix'}: "
            "pickled weights can run code)"
        )
    try:
        with open(path, "rb") as fh:
            head = fh.read(8)
            if len(head) < 8:
                raise ValueError
            (n,) = struct.unpack("<Q", head)
            if not 1 < n < 100_000_000:
                raise ValueError
            header = json.loads(fh.read(n))
            if not isinstance(header, dict):
                raise ValueError
    except (OSError, ValueError, UnicodeDecodeError):
        raise ChutelineError(f"{path}: not a safetensors file (refusing to load it)") from None


def weights_sha256(path: Path) -> str:
    """The SHA-256 (hex) of a weights file."""
    h = hashlib.sha256()
    with open(path, "rb") as fh:
        for block in iter(lambda: fh.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()


def stamp_checksum(model_dir: Path | str) -> str:
    """Write the weights' SHA-256 into a model directory's ``model.json`` (for a model saved
    without one); returns it. The weights are not touched."""
    d = Path(model_dir)
    meta = read_meta(d, check=False)
    meta["weights_sha256"] = weights_sha256(_weights_path(d, meta))
    (d / META).write_text(json.dumps(meta, indent=2, allow_nan=False) + "\n")
    return meta["weights_sha256"]


def _weights_path(d: Path, meta: dict[str, Any]) -> Path:
    """The weights file named in model.json: a plain file name inside the model directory."""
    name = meta.get("weights", WEIGHTS)
    if not isinstance(name, str) or not name or Path(name).name != name or name in (".", ".."):
        raise ChutelineError(f"{d / META}: weights {str(name)[:80]!r} must be a file name inside the model directory")
    return d / name


def save(model_dir: Path | str, net: Any, meta: dict[str, Any]) -> Path:
    """Write ``model.safetensors`` and ``model.json`` into ``model_dir``; returns the dir."""
    from safetensors.torch import save_file

    d = Path(model_dir)
    d.mkdir(parents=True, exist_ok=True)
    state = {k: v.detach().contiguous().cpu() for k, v in net.state_dict().items()}
    save_file(state, str(d / WEIGHTS), metadata={"format": FORMAT})
    out = {"format": FORMAT, "chuteline_version": __version__, "weights": WEIGHTS, **meta}
    out["weights_sha256"] = weights_sha256(d / WEIGHTS)
    out["arch"] = net.spec.to_dict()
    (d / META).write_text(json.dumps(out, indent=2, allow_nan=False) + "\n")
    return d


REQUIRED = {"format": str, "arch": dict}  # what loading needs; the rest is read (and checked) by Surrogate


def read_meta(model_dir: Path | str, check: bool = True) -> dict[str, Any]:
    """The parsed ``model.json`` of a model directory; a one-line error if it is malformed.

    Checked: valid UTF-8 JSON holding a mapping, the format, the keys of :data:`REQUIRED`
    with their types, and (``check``) a ``weights_sha256`` string.
    """
    d = Path(model_dir)
    p = d / META
    if not p.is_file():
        raise ChutelineError(f"{d}: not a surrogate model directory (no {META})")
    try:
        meta = json.loads(p.read_bytes().decode("utf-8"))
    except (OSError, ValueError, RecursionError):
        raise ChutelineError(f"{p}: not valid JSON") from None
    if not isinstance(meta, dict):
        raise ChutelineError(f"{p}: must hold a JSON object")
    if meta.get("format") != FORMAT:
        raise ChutelineError(f"{p}: format {str(meta.get('format'))[:60]!r}, expected {FORMAT!r}")
    for key, typ in REQUIRED.items():
        if not isinstance(meta.get(key), typ):
            raise ChutelineError(f"{p}: {key} is missing or not a {typ.__name__} (a malformed model.json)")
    if check and not isinstance(meta.get("weights_sha256"), str):
        raise ChutelineError(
            f"{p}: no weights_sha256 (the weights' checksum); a model saved by an older chuteline "
            "gets one from chuteline.surrogate.model_io.stamp_checksum"
        )
    return meta


def load(model_dir: Path | str) -> tuple[Any, dict[str, Any]]:
    """The network (eval mode) and the metadata of a model directory.

    Raises
    ------
    ChutelineError
        No model.json, a weights file that is not safetensors, or weights that do not fit the
        architecture.
    """
    from safetensors.torch import load_file

    from chuteline.surrogate.network import ArchSpec, build

    d = Path(model_dir)
    meta = read_meta(d)
    wpath = _weights_path(d, meta)
    if not wpath.is_file():
        raise ChutelineError(f"{wpath}: weights file missing")
    _check_safetensors(wpath)
    if weights_sha256(wpath) != meta["weights_sha256"]:
        raise ChutelineError(
            f"{wpath}: the weights' SHA-256 differs from model.json's weights_sha256 (altered or "
            "damaged weights; refusing to answer with them)"
        )
    try:
        state = load_file(str(wpath))
    except Exception:  # safetensors raises its own error types
        raise ChutelineError(f"{wpath}: not a valid safetensors file (refusing to load it)") from None
    try:
        net = build(ArchSpec.from_dict(meta["arch"]))
    except (KeyError, TypeError, ValueError) as err:
        raise ChutelineError(f"{d / META}: arch is malformed ({type(err).__name__}: {str(err)[:100]})") from None
    try:
        net.load_state_dict(state, strict=True)
    except RuntimeError as err:
        first = str(err).splitlines()[0]
        raise ChutelineError(f"{wpath}: weights do not fit the architecture in {META} ({first})") from None
    net.eval()
    return net, meta
