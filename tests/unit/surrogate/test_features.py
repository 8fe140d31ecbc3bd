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


def test_reduced_state_features_follow_the_reduced_run():
    """events+state inputs: the deployed-side indicator, the point's velocity and tension."""
    from chuteline.config import load_config
    from chuteline.surrogate.features import reduced_state, state_features

    cfg = load_config("paper-tapes6", ["solver.t_end_s=1.5"])
    st = reduced_state(cfg, 1.5)
    assert st.table.shape == (int(round(1.5 / st.dt_s)) + 1, 5)
    ev = tape_features(cfg, FeatureSpec("events+state"), st.events)[0]
    assert ev.shape == (19,) and FeatureSpec("events+state").n_state == 6
    t = np.full(3, 0.5)
    k = int(round(0.5 / st.dt_s))
    v_pc, v_pl, s_f, T_top, T_mouth = st.table[k]
    assert 0.05 < s_f < 0.95  # the line is half out at 0.5 s
    s = np.array([0.0, s_f + 0.2 * (1 - s_f), 1.0])  # in the pack, on the deployed line, at the pilot chute
    f = state_features(st, t, s, 5000.0, 50.0)
    assert f.shape == (3, 6) and f.dtype == np.float32
    chi, d, v_here, T_here, vpc, vpl = f.T
    assert chi[0] < 1e-6 and chi[2] > 1 - 1e-6
    np.testing.assert_allclose(d, s - s_f, atol=1e-6)
    np.testing.assert_allclose(v_here[[0, 2]], [v_pl / 50, v_pc / 50], rtol=1e-5)
    np.testing.assert_allclose(T_here[[0, 2]], [0.0, T_top / 5000], atol=1e-6, rtol=1e-5)
    lo, hi = sorted([T_mouth, T_top])
    assert lo / 5000 - 1e-6 <= T_here[1] <= hi / 5000 + 1e-6
    # after line stretch the whole line is out, and the payload's own node (s = 0) still moves with it
    k2 = int(round(1.3 / st.dt_s))
    assert st.table[k2, 2] == 0.0
    f2 = state_features(st, np.full(2, 1.3), np.array([0.0, 1.0 / 121]), 5000.0, 50.0)
    assert f2[0, 0] < 0.02 and f2[1, 0] > 0.98
    assert f2[0, 2] == pytest.approx(st.table[k2, 1] / 50, rel=0.02 * abs(st.table[k2, 0] / st.table[k2, 1] - 1) + 1e-6)
    # held at the last value past the table, and linear between rows
    late = state_features(st, np.array([5.0]), np.array([0.5]), 5000.0, 50.0)
    np.testing.assert_allclose(late, state_features(st, np.array([1.5]), np.array([0.5]), 5000.0, 50.0))
    mid = state_features(st, np.array([(k + 0.5) * st.dt_s]), np.array([1.0]), 1.0, 1.0)[0, 4]
    assert mid == pytest.approx(0.5 * (st.table[k, 0] + st.table[k + 1, 0]), rel=1e-5)
