"""The adequacy rule: its ratios, its verdicts, and --model auto's choice (Python API)."""

from __future__ import annotations

import math

import pytest

from chuteline.adequacy import SNATCH_TOLERANCE, assess
from chuteline.config import load_config
from chuteline.models import simulate

LIGHT = ["lines.density_kg_m3=1.0"]  # a line of almost no mass: no wave effects


def _reduced(*ov, base="paper-notape"):
    c = load_config(base, list(ov))
    return c, simulate(c, "reduced", record=False).summary


def test_impact_ratio_is_impedance_times_dv_over_snatch():
    c, s = _reduced()
    a = assess(c, s)
    area = math.pi / 4 * c.lines.diameter_m**2 * c.lines.n_lines
    z = math.sqrt(c.lines.elastic_modulus_Pa * area * c.lines.density_kg_m3 * area)
    assert a.impedance_N_s_m == pytest.approx(z, rel=1e-12)
    assert a.impact_ratio == pytest.approx(z * s.straightening_dv_m_s / s.snatch_load_N, rel=1e-12)
    assert a.expected_snatch_difference == a.impact_ratio
    mu_l = c.lines.density_kg_m3 * area * c.lines.length_m
    assert a.line_mass_ratio == pytest.approx(mu_l / c.pilot_chute.mass_kg, rel=1e-12)


def test_light_line_is_trusted_and_reported_in_the_summary():
    c, s = _reduced(*LIGHT)
    a = assess(c, s)
    assert a.impact_ratio < SNATCH_TOLERANCE and not a.use_lumped and a.reasons == ()
    assert s.extra["adequacy"]["use_lumped"] is False
    assert not any("outside its domain" in w for w in s.warnings)


def test_heavy_line_warns_in_the_summary():
    c, s = _reduced("lines.density_kg_m3=3000")
    assert s.extra["adequacy"]["use_lumped"] is True
    assert any("outside its domain" in w and "snatch" in w for w in s.warnings)


def test_rule_predicts_the_lumped_snatch_excess():
    """The measured excess of the lumped snatch over the reduced one is the impact ratio to
    within the rule's scatter (docs/REDUCED_MODEL.md: ~7 % RMS on random configurations).
    The rule is the undamped line's wave: at the paper's BA (the preset's 0.3 N s rounds the
    wave steps of the peak, docs/CALIBRATION.md)."""
    c, s = _reduced("lines.damping_BA_Ns=0.0099")
    lum = simulate(c, "lumped", record=False).summary
    measured = lum.snatch_load_N / s.snatch_load_N - 1.0
    assert measured > 0.0
    assert measured == pytest.approx(s.extra["adequacy"]["impact_ratio"], abs=0.1)


def test_release_recoil_flags_faded_friction_only():
    base = ["tapes.break_strength_N=1500", *LIGHT]
    c, s = _reduced(*base, "pack.friction_law=constant", base="paper-tapes6")
    assert assess(c, s).recoil_tapes == ()
    fading = ["pack.friction_law=proportional_stowed", "pack.friction_floor_fraction=0"]
    c, s = _reduced(*base, *fading, base="paper-tapes6")
    a = assess(c, s)
    # friction (L - l) / L has faded below half beyond l = 12 m: tapes 4-6 (13.7, 17.1, 20.6 m)
    assert a.recoil_tapes == (3, 4, 5) and a.use_lumped
    assert any("recoil" in r for r in a.reasons)


def test_stagnation_is_referred_to_the_lumped_model():
    c, s = _reduced("tapes.break_strength_N=1e5", base="paper-tapes6")
    assert s.stagnated and assess(c, s).use_lumped


def test_auto_runs_the_model_the_rule_names():
    light = load_config("paper-notape", LIGHT)
    r = simulate(light, "auto", record=False)
    assert r.summary.model == "reduced"
    assert r.summary.extra["model_choice"] == {
        "requested": "auto",
        "model": "reduced",
        "reasons": ["the reduced model is inside its domain (docs/REDUCED_MODEL.md)"],
    }
    r = simulate(load_config("paper-notape"), "auto", record=False)
    assert r.summary.model == "lumped"
    assert r.summary.extra["model_choice"]["reasons"] == r.summary.extra["adequacy"]["reasons"] != []
    assert not any("use --model lumped" in w for w in r.summary.warnings)
