"""The model shipped in the package loads, fits its architecture and answers in range."""

import numpy as np
import pytest

pytest.importorskip("torch")

from chuteline.config import config_from_dict  # noqa: E402
from chuteline.errors import ChutelineError  # noqa: E402
from chuteline.surrogate.features import TapeEvents  # noqa: E402
from chuteline.surrogate.network import count_parameters  # noqa: E402
from chuteline.surrogate.query import Surrogate, pretrained_dir  # noqa: E402

pytestmark = pytest.mark.skipif(not (pretrained_dir("cpu") / "model.json").is_file(), reason="no shipped cpu model")


def test_shipped_cpu_model():
    sur = Surrogate.pretrained("cpu")
    assert count_parameters(sur.net) == 65_927
    assert (pretrained_dir("cpu") / "model.safetensors").stat().st_size < 2_000_000
    cfg = config_from_dict(sur.base)  # the base it was trained for (presets may be recalibrated)
    ev = TapeEvents((), (), 1.0)  # reduced-model events given, to keep the test fast
    t = np.linspace(0.0, 1.5, 151)
    p = sur.predict(cfg, t[:, None], np.array([[0.0, 0.5, 1.0]]), events=ev)
    assert np.all((p["alpha"] >= 0) & (p["alpha"] <= 1)) and np.all(p["tension_N"] >= 0)
    assert p["tension_N"].max() > 1000.0  # the snatch is there
    with pytest.raises(ChutelineError, match="outside the trained range"):
        sur.predict(cfg, 1.6, 0.5, events=ev)
