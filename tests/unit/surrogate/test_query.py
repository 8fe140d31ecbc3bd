"""The Python API: shapes, ranges of the outputs, refusal outside the trained range."""

import warnings

import numpy as np
import pytest

pytest.importorskip("torch")

from synthetic_fields import synthetic_events  # noqa: E402

from chuteline.config import Config, config_from_dict  # noqa: E402
from chuteline.errors import ChutelineError  # noqa: E402
from chuteline.surrogate.features import events_from_summary  # noqa: E402
from chuteline.surrogate.query import ExtrapolationWarning, Surrogate  # noqa: E402


def _cfg(pos=(), fb=(), **sections):
    d = Config().to_dict()
    d["tapes"] = {"positions_m": list(pos), "break_strength_N": list(fb)}
    for k, v in sections.items():
        d[k].update(v)
    return config_from_dict(d)


@pytest.fixture(scope="module")
def sur(tiny_model):
    return Surrogate.load(tiny_model.dir)


def _ev(cfg):
    return events_from_summary(synthetic_events(cfg))


def test_batched_prediction_shapes_and_ranges(sur):
    cfg = _cfg([5.0, 12.0], [1500.0, 1200.0])
    t = np.linspace(0, 1.2, 301)
    p = sur.predict(cfg, t[:, None], np.linspace(0, 1, 11)[None, :], events=_ev(cfg))
    assert p["alpha"].shape == p["tension_N"].shape == p["v_y_m_s"].shape == (301, 11)
    assert np.all((p["alpha"] >= 0) & (p["alpha"] <= 1))
    assert np.all(p["tension_N"] >= 0)
    q = sur.predict(cfg, 0.5, 0.3, events=_ev(cfg))
    assert q["tension_N"].shape == ()
    assert p["correction"] is None  # off by default


def test_correction_switch_never_lowers(sur):
    cfg = _cfg([5.0, 12.0], [1500.0, 1200.0])
    t, s = np.meshgrid(np.linspace(0, 1.2, 200), np.linspace(0, 1, 20), indexing="ij")
    on = sur.predict(cfg, t, s, events=_ev(cfg), correction=True)
    off = sur.predict(cfg, t, s, events=_ev(cfg), correction=False)
    assert np.all(on["tension_N"] >= off["tension_N"])
    assert on["correction"].n_acted > 0
    assert np.array_equal(on["alpha"], off["alpha"])
    # the correction applied afterwards (what evaluate does, one network pass) is the same
    T_after, rep = sur.correct(cfg, t, s, off["tension_N"], _ev(cfg))
    assert np.array_equal(T_after.reshape(t.shape), on["tension_N"])
    assert rep.n_acted == on["correction"].n_acted


@pytest.mark.parametrize(
    ("kw", "t", "match"),
    [
        ({}, 1.5, r"t = 1\.5 .* outside the trained range \[0, 1\.2\] s"),
        ({"pos": [1.0], "fb": [1500.0]}, 0.5, r"tapes.positions_m\[0\] = 1 m is outside"),
        ({"pos": [5.0], "fb": [2500.0]}, 0.5, r"tapes.break_strength_N\[0\] = 2500 N is outside"),
        ({"pos": [5.0, 6.0], "fb": [1500.0, 1500.0]}, 0.5, r"spacing 1 m is below"),
        ({"payload": {"mass_kg": 90.0}}, 0.5, r"payload.mass_kg = 90.0 differs"),
    ],
)
def test_out_of_range_is_refused_in_one_line(sur, kw, t, match):
    cfg = _cfg(kw.pop("pos", ()), kw.pop("fb", ()), **kw)
    with pytest.raises(ChutelineError, match=match) as err:
        sur.predict(cfg, t, 0.5, events=_ev(cfg))
    assert "\n" not in str(err.value)
    with warnings.catch_warnings(record=True) as w:
        warnings.simplefilter("always")
        p = sur.predict(cfg, t, 0.5, events=_ev(cfg), allow_extrapolation=True)
    assert any(issubclass(x.category, ExtrapolationWarning) for x in w)
    assert np.isfinite(p["tension_N"])


def test_too_many_tapes_and_bad_s_are_refused(sur):
    cfg = _cfg([2.0 + 2.5 * k for k in range(7)], [1500.0] * 7)
    with pytest.raises(ChutelineError, match="7 tapes"):
        sur.predict(cfg, 0.5, 0.5, events=_ev(cfg))
    with pytest.raises(ChutelineError, match=r"s = .* outside \[0, 1\]"):
        sur.predict(_cfg(), 0.5, 1.2)


def test_field_dataset_is_the_grid_prediction(sur):
    cfg = _cfg([5.0, 12.0], [1500.0, 1200.0])
    ds = sur.field(cfg, np.linspace(0, 1.2, 7), np.linspace(0, 1, 5))
    p = sur.predict_grid(cfg, np.linspace(0, 1.2, 7), np.linspace(0, 1, 5))
    assert np.array_equal(ds["tension_N"].values, p["tension_N"])
    assert np.array_equal(ds["v_y_m_s"].values, p["v_y_m_s"]) and np.array_equal(ds["alpha"].values, p["alpha"])
    assert ds["time"].attrs["units"] == "s" and ds["tension_N"].attrs["units"] == "N"
    full = sur.field(cfg)  # 1 ms over the trained time range, the training line's nodes
    assert full.sizes["time"] == 1201 and full["time"].values[-1] == pytest.approx(1.2)
    with pytest.raises(ChutelineError, match="outside the trained range"):
        sur.field(cfg, [2.0], [0.5])
