"""Pilot chute: Pflanz inflation time and the drag-area history (paper eq. 5-6)."""

from __future__ import annotations

import math

import numpy as np

from chuteline.pilot_chute import (
    PilotChute,
    drag_area_m2,
    drag_area_scalar_m2,
    inflation_time_s,
    nominal_diameter_m,
)


def test_paper_inflation_time():
    pc = PilotChute()
    assert math.isclose(nominal_diameter_m(pc), 0.658, rel_tol=2e-3)  # paper: 0.66 m
    assert math.isclose(inflation_time_s(pc, 55.0), 0.084, rel_tol=1e-2)  # paper eq. 5


def test_drag_area_shape():
    pc = PilotChute()
    tf = inflation_time_s(pc, 55.0)
    # at t_f the overshoot is full: CdS_peak (the steady part has fully risen by then)
    assert math.isclose(drag_area_m2(pc, tf, tf), pc.cds_peak_m2, rel_tol=1e-12)
    # long after, the steady value
    assert math.isclose(drag_area_m2(pc, 1.0, tf), pc.cds_steady_m2, rel_tol=1e-9)
    # the linear rise: half-way through the ramp, with the Gaussian tail added
    t = pc.ramp_s / 2
    bump = (pc.cds_peak_m2 - pc.cds_steady_m2) * math.exp(-0.5 * ((t - tf) / pc.sigma_s) ** 2)
    assert math.isclose(drag_area_m2(pc, t, tf), 0.5 * pc.cds_steady_m2 + bump, rel_tol=1e-12)


def test_scalar_and_array_forms_agree():
    pc = PilotChute()
    tf = inflation_time_s(pc, 55.0)
    ts = np.linspace(0, 0.5, 101)
    arr = drag_area_m2(pc, ts, tf)
    sc = [drag_area_scalar_m2(pc.cds_steady_m2, pc.cds_peak_m2, pc.ramp_s, pc.sigma_s, tf, t) for t in ts]
    np.testing.assert_allclose(arr, sc, rtol=1e-14)
