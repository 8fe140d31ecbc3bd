"""Evaluation: the Table 4 read-offs on a known field, and the end-to-end evaluation file."""

import dataclasses
import json

import numpy as np
import pytest
from synthetic_fields import synthetic_reduced, synthetic_simulate

from chuteline.config import config_from_dict
from chuteline.surrogate import dataset as ds
from chuteline.surrogate.evaluate import field_metrics, relative_errors_pct
from chuteline.surrogate.features import TapeEvents


def _hand_made_record():
    """A field with known read-offs: 2 tapes, extraction at 1.0 s, snatch 4321 N."""
    cfg = config_from_dict({"tapes": {"positions_m": [6.0, 12.0], "break_strength_N": [1200.0, 1800.0]}})
    t = np.round(np.arange(0, 1.2 + 1e-9, 1e-3), 6)
    s = np.linspace(0, 1, 41)  # s_tape 0.75 and 0.5 are nodes
    T = np.zeros((t.size, s.size))
    alpha = np.zeros_like(T)
    alpha[:, 1:] = (t[:, None] >= 1.0 - 1e-9) | (s[None, 1:] > 0.5)
    # tape 1 at s = 0.75 (node 30, window [0.198, 0.255] s), read on 0.75 < s <= 0.80 (nodes 31, 32)
    T[(t >= 0.2) & (t <= 0.25), 31] = 1190.0
    T[(t >= 0.2) & (t <= 0.25), 30] = 3000.0  # the node at the tape is not read
    T[t == 0.26, 31] = 3000.0  # after the window
    T[(t >= 0.5) & (t <= 0.55), 22] = 1790.0
    T[(t >= 0.5) & (t <= 0.55), 23] = 2500.0  # beyond the band (s = 0.575 > 0.55)
    T[t == 0.08, -1] = 900.0  # peak inflation at the pilot-chute end
    T[t == 1.03, 17] = 4321.0  # snatch
    T[t == 0.5, 5] = 5000.0  # before stretch: not a snatch
    v_y = np.zeros_like(T)
    v_y[:, 0] = -50.0
    v_y[:, -1] = -30.0
    ev = TapeEvents((0.2, 0.5), (0.25, 0.55), 1.0)
    return ds.ConfigRecord(0, cfg, t, s, alpha, T, v_y, ev, ev, {})


def test_read_offs_on_a_known_field():
    rec = _hand_made_record()
    m = field_metrics(rec.t, rec.s, rec.T, rec.alpha, rec.v_y, rec)
    assert m["peak_inflation_tension_N"] == 900.0
    assert m["mean_tension_at_tape_fracture_N"] == pytest.approx(1490.0)
    assert m["extraction_time_s"] == pytest.approx(0.9995)  # 0 at 0.999 s, 1 at 1.000 s: linear
    assert m["straightening_dv_m_s"] == pytest.approx(20.0)
    assert m["peak_snatch_load_N"] == 4321.0
    assert relative_errors_pct(m, m) == {k: 0.0 for k in m}
    m2 = dict(m, peak_snatch_load_N=4321.0 * 1.01)
    assert relative_errors_pct(m2, m)["peak_snatch_load_N"] == pytest.approx(1.0)


def test_evaluate_writes_json_and_figure(tiny_model, tmp_path):
    from chuteline.surrogate.evaluate import evaluate

    out = tmp_path / "ev"
    res = evaluate(
        tiny_model.dir,
        out,
        data_dir=tiny_model.dir / "data",
        simulate=synthetic_simulate,
        simulate_reduced=synthetic_reduced,
        progress=False,
    )
    data = json.loads((out / "evaluation.json").read_text())
    assert (out / "evaluation_tension.png").stat().st_size > 10_000
    assert data["held_out"] == "configurations"
    assert len(data["per_config"]) == len(res.per_config) >= 1
    for key in ("uncorrected", "corrected"):
        assert data[key]["rms_T_N_pooled"] > 0
        assert set(data[key]["relative_error_pct"]) >= {"peak_snatch_load_N", "straightening_dv_m_s"}
    # the typed result carries the numbers of the file, and cannot be changed
    assert res.json_path == out / "evaluation.json" and res.figure == out / "evaluation_tension.png"
    for key, agg in (("uncorrected", res.uncorrected), ("corrected", res.corrected)):
        assert agg.rms_T_N_pooled == pytest.approx(data[key]["rms_T_N_pooled"], rel=1e-12)
        assert agg.rms_T_pct_of_snatch.mean == pytest.approx(data[key]["rms_T_pct_of_snatch"]["mean"], rel=1e-12)
        rows = dict(agg.table4.rows())
        assert list(rows) == list(data[key]["relative_error_pct"])
        for m, stat in rows.items():
            want = data[key]["relative_error_pct"][m]
            assert (stat is None) == (want is None)
            if stat is not None:
                assert stat.n == want["n"]
                assert (stat.mean, stat.max) == (pytest.approx(want["mean"]), pytest.approx(want["max"]))
    first = res.per_config[0]
    assert first.index == data["per_config"][0]["index"]
    assert first.uncorrected.rms_T_N == pytest.approx(data["per_config"][0]["uncorrected"]["rms_T_N"], rel=1e-12)
    with pytest.raises(dataclasses.FrozenInstanceError):
        res.n_held_out = 0  # type: ignore[misc]


def test_evaluate_subset_keeps_the_last_held_out_configuration(tiny_model, tmp_path):
    from chuteline.errors import ChutelineError
    from chuteline.surrogate.evaluate import evaluate

    kw = {
        "data_dir": tiny_model.dir / "data",
        "simulate": synthetic_simulate,
        "simulate_reduced": synthetic_reduced,
        "progress": False,
        "figure": False,
    }
    test = json.loads((tiny_model.dir / "model.json").read_text())["split"]["test"]
    res = evaluate(tiny_model.dir, tmp_path / "one", max_configs=1, **kw)
    assert [r.index for r in res.per_config] == [test[-1]]
    assert (res.n_held_out_evaluated, res.n_held_out) == (1, len(test))
    with pytest.raises(ChutelineError, match="--max-configs = 0: must be at least 1"):
        evaluate(tiny_model.dir, tmp_path / "none", max_configs=0, **kw)
    assert not (tmp_path / "none").exists()  # nothing written on bad input


class _PulseSurrogate:
    """A stand-in for the surrogate: a 0.1 ms pulse of 2000 N at t = 0.2003 s in the band above
    the tape at s = 0.75 (between two 1 ms output steps), 0 elsewhere."""

    t_max_s = 1.2

    def predict_grid(self, config, t, s, **kw):
        tt, ss = np.meshgrid(np.asarray(t, float), np.asarray(s, float), indexing="ij")
        band = (ss > 0.75) & (ss <= 0.80)
        return {"tension_N": np.where(band, 2000.0 * np.exp(-(((tt - 0.2003) / 1e-4) ** 2)), 0.0)}


def _with_recorded_peaks(rec, peaks):
    tapes = [
        {"position_m": p, "break_strength_N": f, "t_release_s": None, "peak_tension_above_N": pk}
        for p, f, pk in zip(rec.config.tapes.positions_m, rec.config.tapes.break_strength_N, peaks, strict=True)
    ]
    return dataclasses.replace(rec, summary={"tapes": tapes})


def test_fracture_row_reads_the_solver_record_and_the_surrogate_on_a_fine_grid():
    from chuteline.surrogate.evaluate import fine_fracture_N, recorded_fracture_N

    rec = _hand_made_record()
    assert recorded_fracture_N(rec) is None  # a record without the band peak: the output-step read-off
    assert recorded_fracture_N(_with_recorded_peaks(rec, [1500.0, None])) is None
    rec2 = _with_recorded_peaks(rec, [1600.0, 2000.0])
    assert recorded_fracture_N(rec2) == pytest.approx(1800.0)
    # the 1 ms field misses the pulse between its steps; the 0.05 ms read-off catches it whole
    sur = _PulseSurrogate()
    t, s = rec.t, rec.s
    T = sur.predict_grid(rec.config, t, s)["tension_N"]
    assert field_metrics(t, s, T, rec.alpha, rec.v_y, rec)["mean_tension_at_tape_fracture_N"] < 1.0
    # tape at 0.75: 2000 N at 0.2003 s, on the fine grid from its reach at 0.2 s; tape at 0.5: nothing
    assert fine_fracture_N(sur, rec2, rec2.events, correction=False) == pytest.approx(1000.0)


class _InflationSurrogate:
    """A stand-in: at the pilot-chute end, a 0.1 ms pulse of 700 N at t = 0.0503 s (between two
    1 ms steps) and 5000 N from t = 0.2 s on (the first tape's load); 0 elsewhere."""

    t_max_s = 1.2

    def predict_grid(self, config, t, s, **kw):
        tt, ss = np.meshgrid(np.asarray(t, float), np.asarray(s, float), indexing="ij")
        pulse = 700.0 * np.exp(-(((tt - 0.0503) / 1e-4) ** 2)) + np.where(tt >= 0.2, 5000.0, 0.0)
        return {"tension_N": np.where(ss >= 1.0, pulse, 0.0)}


def test_inflation_row_reads_the_solver_record_and_the_surrogate_up_to_the_first_reach():
    from chuteline.pilot_chute import inflation_time_s, inflation_window_s
    from chuteline.surrogate.evaluate import fine_inflation_N, inflation_window_end_s, recorded_inflation_N

    rec = _hand_made_record()
    assert recorded_inflation_N(rec) is None  # no solver summary: the output-step read-off
    rec2 = dataclasses.replace(rec, summary={"peak_inflation_tension_N": 712.5})
    assert recorded_inflation_N(rec2) == 712.5
    cfg = rec.config
    _, hi = inflation_window_s(cfg.pilot_chute, inflation_time_s(cfg.pilot_chute, cfg.flight.v0_m_s))
    assert inflation_window_end_s(rec2) == pytest.approx(min(hi, 0.2))  # the first tape's reach at 0.2 s
    sur = _InflationSurrogate()
    # the 1 ms field misses the pulse; the fine read-off catches it, and stops at the first reach
    T = sur.predict_grid(cfg, rec.t, rec.s)["tension_N"]
    assert field_metrics(rec.t, rec.s, T, rec.alpha, rec.v_y, rec)["peak_inflation_tension_N"] < 700.0
    assert hi < 0.2  # this window ends before the first reach
    assert fine_inflation_N(sur, rec2, rec2.events, correction=False) == pytest.approx(700.0, rel=1e-6)
    # a tape reached at 40 ms ends the window there: the pulse at 50 ms is that tape's, not read
    early = dataclasses.replace(rec2, events=TapeEvents((0.04, 0.5), (0.25, 0.55), 1.0))
    assert inflation_window_end_s(early) == pytest.approx(0.04)
    assert fine_inflation_N(sur, early, early.events, correction=False) < 1.0
    # the surrogate's window ends at its own first reach (the events it is given), not the solver's
    assert fine_inflation_N(sur, early, rec2.events, correction=False) == pytest.approx(700.0, rel=1e-6)
    assert inflation_window_end_s(early, rec2.events) == pytest.approx(hi)
