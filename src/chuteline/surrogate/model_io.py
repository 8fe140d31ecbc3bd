"""Saving and loading a trained surrogate: safetensors weights plus ``model.json``.

A model directory holds

- ``model.safetensors``: the network's state dict (weights and the fixed Fourier matrix B),
  float32, in the safetensors format (no code execution on load, unlike pickles);
- ``model.json``: ``format`` (= :data:`FORMAT`), ``weights`` (the file name), ``arch``
  (:class:`~chuteline.surrogate.network.ArchSpec`), ``features``
  (:class:`~chuteline.surrogate.features.FeatureSpec`), ``normalisation`` (t_max_s, T_scale_N,
  v_scale_m_s), ``training_range`` (time, tape count, positions, spacing, strengths),
  ``base_config`` (the configuration everything but the tapes was fixed to), ``data``
  (:class:`~chuteline.surrogate.dataset.DataSpec`), ``loss``, ``training`` and ``metrics``.

:func:`load` refuses a weights file that is not safetensors with a one-line
:class:`~chuteline.errors.ChutelineError`; this package never unpickles weights.
"""

from __future__ import annotations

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


def save(model_dir: Path | str, net: Any, meta: dict[str, Any]) -> Path:
    """Write ``model.safetensors`` and ``model.json`` into ``model_dir``; returns the dir."""
    from safetensors.torch import save_file

    d = Path(model_dir)
    d.mkdir(parents=True, exist_ok=True)
    state = {k: v.detach().contiguous().cpu() for k, v in net.state_dict().items()}
    save_file(state, str(d / WEIGHTS), metadata={"format": FORMAT})
    out = {"format": FORMAT, "chuteline_version": __version__, "weights": WEIGHTS, **meta}
    out["arch"] = net.spec.to_dict()
    (d / META).write_text(json.dumps(out, indent=2, allow_nan=False) + "\n")
    return d


def read_meta(model_dir: Path | str) -> dict[str, Any]:
    """The parsed ``model.json`` of a model directory."""
    d = Path(model_dir)
    p = d / META
    if not p.is_file():
        raise ChutelineError(f"{d}: not a surrogate model directory (no {META})")
    try:
        meta = json.loads(p.read_text())
    except json.JSONDecodeError:
        raise ChutelineError(f"{p}: not valid JSON") from None
    if meta.get("format") != FORMAT:
        raise ChutelineError(f"{p}: format {meta.get('format')!r}, expected {FORMAT!r}")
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
    wpath = d / str(meta.get("weights", WEIGHTS))
    if not wpath.is_file():
        raise ChutelineError(f"{wpath}: weights file missing")
    _check_safetensors(wpath)
    try:
        state = load_file(str(wpath))
    except Exception:  # safetensors raises its own error types
        raise ChutelineError(f"{wpath}: not a valid safetensors file (refusing to load it)") from None
    net = build(ArchSpec.from_dict(meta["arch"]))
    try:
        net.load_state_dict(state, strict=True)
    except RuntimeError as err:
        first = str(err).splitlines()[0]
        raise ChutelineError(f"{wpath}: weights do not fit the architecture in {META} ({first})") from None
    net.eval()
    return net, meta
