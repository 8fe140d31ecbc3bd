"""Tape features: 3 per tape, 6 slots, padded and masked, two (three) choices."""

import numpy as np
import pytest

from chuteline.config import Config, config_from_dict
from chuteline.errors import ChutelineError
from chuteline.surrogate.features import NEVER, FeatureSpec, TapeEvents, tape_features


def _cfg(pos, fb):
    d = Config().to_dict()
    d["tapes"] = {"positions_m": pos, "break_strength_N": fb}
    return config_from_dict(d)


def test_design_features_padded_and_masked():
    cfg = _cfg([4.8, 12.0], [1000.0, 2000.0])
    f, present = tape_features(cfg, FeatureSpec("design", F_ref_N=2000.0))
    assert f.shape == (18,)
    assert present.tolist() == [True, True, False, False, False, False]
    assert np.allclose(f[:6], [1 - 4.8 / 24, 0.5, 1.0, 0.5, 1.0, 1.0])
    assert np.all(f[6:] == 0)


def test_events_features_with_never():
    cfg = _cfg([4.8, 12.0], [1000.0, 2000.0])
    ev = TapeEvents(t_reach_s=(0.15, 0.6), t_break_s=(0.165, None), extraction_time_s=None)
    spec = FeatureSpec("events+stretch", t_max_s=1.5)
    f, _ = tape_features(cfg, spec, ev)
    assert f.shape == (19,)
    assert np.allclose(f[:6], [0.8, 0.1, 0.11, 0.5, 0.4, NEVER])
    assert f[-1] == NEVER
    f2, _ = tape_features(cfg, FeatureSpec("events", t_max_s=1.5), ev)
    assert f2.shape == (18,) and np.allclose(f2, f[:18])


def test_no_tapes_all_zero_and_too_many_tapes_refused():
    f, present = tape_features(Config(), FeatureSpec("design"))
    assert not present.any() and not f.any()
    cfg = _cfg([2.0, 4.0, 6.0, 8.0, 10.0, 12.0, 14.0], [1500.0] * 7)
    with pytest.raises(ChutelineError, match="at most 6"):
        tape_features(cfg, FeatureSpec("design"))


def test_unknown_kind():
    with pytest.raises(ChutelineError):
        FeatureSpec("positions")
