"""BundleProperties: the bundle's derived values, computed once and read by the models, the summaries and the checks."""

from __future__ import annotations

import dataclasses
import math

import pytest

from chuteline.adequacy import impedance_N_s_m
from chuteline.config import load_config
from chuteline.line_bundle import BundleProperties, _properties
from chuteline.models import _reduced_kernel as RK
from chuteline.models.lumped import build_problem, effective_damping_Ns, ringdown_window_s
from chuteline.models.reduced import parameter_vector
from chuteline.results import strength_checks

# the bundle the hand values below are for (the presets' own E, BA and Cd_t are calibrated)
PAPER_BUNDLE = ("elastic_modulus_Pa=4.0e9", "damping_BA_Ns=0.0099", "cd_tangential=0.5")


def test_values_of_the_paper_bundle():
    """10 lines of 1.107 mm at 704.8 kg/m^3 and 4 GPa, 24 m, BA 0.0099 N s per line, air 1.156 kg/m^3."""
    cfg = load_config("paper-notape", [f"lines.{k}" for k in PAPER_BUNDLE])
    b = BundleProperties.from_config(cfg)
    area = math.pi * 1.107e-3**2 / 4  # one line, m^2
    assert b.area_per_line_m2 == pytest.approx(area, rel=1e-12)
    assert b.mass_per_length_kg_m == pytest.approx(10 * 704.8 * area, rel=1e-12)  # ~6.78 g/m
    assert b.line_mass_kg == pytest.approx(0.1628, abs=1e-4)  # the paper's bundle weighs 0.16 kg
    assert b.axial_stiffness_N == pytest.approx(10 * 4.0e9 * area, rel=1e-12)
    assert b.axial_stiffness_per_line_N == pytest.approx(4.0e9 * area, rel=1e-12)
    assert b.internal_damping_Ns == pytest.approx(0.099, rel=1e-12)
    assert b.impedance_N_s_m**2 == pytest.approx(b.axial_stiffness_N * b.mass_per_length_kg_m, rel=1e-12)
    assert b.wave_speed_m_s == pytest.approx(b.impedance_N_s_m / b.mass_per_length_kg_m, rel=1e-12)
    assert 2300 < b.wave_speed_m_s < 2450  # sqrt(4 GPa / 704.8 kg/m^3) = 2382 m/s
    assert b.stiffness_N_m == pytest.approx(b.axial_stiffness_N / 24.0, rel=1e-12)
    assert b.tangential_drag_factor_kg_m2 == pytest.approx(0.5 * 1.156 * 0.5 * math.pi * 10 * 1.107e-3, rel=1e-12)
    assert b.normal_drag_factor_kg_m2 == pytest.approx(0.5 * 1.156 * 1.2 * 10 * 1.107e-3, rel=1e-12)
    assert BundleProperties.from_lines(cfg.lines).tangential_drag_factor_kg_m2 is None


def test_equal_bundles_share_their_properties_and_others_do_not():
    a = load_config("paper-notape")
    b = load_config("paper-notape", ["lines.elastic_modulus_Pa=5e9"])
    assert BundleProperties.from_config(a) is BundleProperties.from_config(load_config("paper-notape"))
    assert BundleProperties.from_config(b).axial_stiffness_N == pytest.approx(
        5e9 / a.lines.elastic_modulus_Pa * BundleProperties.from_config(a).axial_stiffness_N
    )
    thin = load_config("paper-notape", ["flight.air_density_kg_m3=0.5"])
    assert (
        BundleProperties.from_config(thin).normal_drag_factor_kg_m2
        < BundleProperties.from_config(a).normal_drag_factor_kg_m2
    )


def test_every_consumer_reads_the_one_object(monkeypatch, request):
    """Doubling EA in BundleProperties alone moves the reduced and lumped kernels' EA, the lumped
    ring-down window, the adequacy rule's impedance and the strength check's strain."""
    cfg = load_config("paper-tapes6")
    before = (
        parameter_vector(cfg)[RK.P_EA],
        build_problem(cfg).dt_limit_s,
        ringdown_window_s(cfg),
        impedance_N_s_m(cfg),
        strength_checks(cfg, 5000.0)[1],
        effective_damping_Ns(
            cfg.model_copy(update={"lumped": cfg.lumped.model_copy(update={"numerical_damping_ratio": 0.5})}), 0.2
        ),
    )
    real = BundleProperties.build.__func__

    def stiffer(cls, lines, rho):
        b = real(cls, lines, rho)
        return dataclasses.replace(
            b,
            axial_stiffness_N=2 * b.axial_stiffness_N,
            axial_stiffness_per_line_N=2 * b.axial_stiffness_per_line_N,
            impedance_N_s_m=math.sqrt(2) * b.impedance_N_s_m,
        )

    monkeypatch.setattr(BundleProperties, "build", classmethod(stiffer))
    _properties.cache_clear()
    request.addfinalizer(_properties.cache_clear)
    after = (
        parameter_vector(cfg)[RK.P_EA],
        build_problem(cfg).dt_limit_s,
        ringdown_window_s(cfg),
        impedance_N_s_m(cfg),
        strength_checks(cfg, 5000.0)[1],
        effective_damping_Ns(
            cfg.model_copy(update={"lumped": cfg.lumped.model_copy(update={"numerical_damping_ratio": 0.5})}), 0.2
        ),
    )
    assert after[0] == pytest.approx(2 * before[0])
    assert after[1] < before[1]  # a stiffer chain has a smaller stable step
    assert after[2] == pytest.approx(before[2] / math.sqrt(2))  # T_bulk ~ 1 / sqrt(EA)
    assert after[3] == pytest.approx(math.sqrt(2) * before[3])
    assert after[4] == pytest.approx(before[4] / 2)
    assert after[5] > before[5]
