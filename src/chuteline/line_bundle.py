"""The suspension-line bundle: N identical lines handled as one.

All derived properties are bundle totals (MODEL.md section 1), computed in one place,
:class:`BundleProperties` (``BundleProperties.from_config(config)``), which the models, the
summaries, the adequacy rule and the strength checks read::

    A_line = pi d^2 / 4                   [m^2]
    mu     = N rho_line A_line            [kg/m]   bundle mass per length
    EA     = N E A_line                   [N]      bundle axial stiffness
    BA     = N BA_line                    [N s]    bundle internal damping (MoorDyn convention)
    k      = EA / l,  c = BA / l          for a segment of length l (MODEL.md section 2)
    c_wave = sqrt(EA / mu)                [m/s]    elastic wave speed (textbook)
    Z      = sqrt(EA mu)                  [N s/m]  wave impedance (textbook string/bar)
    m_line = mu L                         [kg]     mass of the whole bundle

Diameter choice: the paper gives no diameter; its node mass 1.345e-4 kg at 122 nodes on 24 m
(0.198 m per segment) and rho = 704.8 kg/m^3 imply d = 1.107 mm (MODEL.md section 2), the
default, so the bundle weighs what the paper's does (0.16 kg). With E = 1.412 GPa that bundle
is too soft for tapes of 2500 N to break (Table 6), so E is calibrated instead (4.0 GPa,
docs/CALIBRATION.md; MODEL.md section 2 reads Table 6's substage-B durations as a bundle ~3 x
stiffer than Table 2's).
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

from pydantic import Field

from chuteline._base import Params

if TYPE_CHECKING:
    from chuteline.config import Config

#: Diameter implied by the paper's node mass (Table 2): m / (rho * l_seg) = pi d^2 / 4.
PAPER_NODE_MASS_KG = 1.345e-4
PAPER_SEGMENT_M = 24.0 / 121


def paper_diameter_m() -> float:
    """Diameter implied by the paper's node mass (Table 2): 1.107 mm."""
    area = PAPER_NODE_MASS_KG / (704.8 * PAPER_SEGMENT_M)
    return round(math.sqrt(4.0 * area / math.pi), 6)


class LineBundle(Params):
    """Line-bundle parameters. Material constants are per line; derived values are bundle totals."""

    length_m: float = Field(24.0, gt=0, le=1000, description="line length L, m (paper Table 2)")
    n_lines: int = Field(10, ge=1, le=200, description="number of lines in the bundle (paper Table 2)")
    diameter_m: float = Field(
        0.001107,
        gt=0,
        le=0.05,
        description="line diameter, m. The paper's node mass (Table 2) at its density implies "
        "1.107 mm (paper_diameter_m()); it sets the bundle's mass per length and drag width.",
    )
    density_kg_m3: float = Field(704.8, gt=0, le=5000, description="line density, kg/m^3 (paper Table 2)")
    elastic_modulus_Pa: float = Field(
        1.089e10,
        gt=0,
        le=5e11,
        description="Young's modulus E, Pa. Calibrated on the lumped model (docs/CALIBRATION.md): "
        "EA = 105 kN for the paper's bundle, a braided textile cord's modulus on its gross section; "
        "Table 2's 1.412 GPa lets no tape matter",
    )
    damping_BA_Ns: float = Field(
        0.3,
        ge=0,
        description="internal damping per line BA, N s (segment c = BA / l). Assumed "
        "(docs/CALIBRATION.md): a textile cord's loss factor BA omega_1 / EA = 1.5 % at the 24 m "
        "line's fundamental; the paper's c = 0.05 N s/m per 0.198 m segment (Table 2) is "
        "BA = 0.0099 N s.",
    )
    cd_normal: float = Field(
        1.2, ge=0, le=5, description="cross-flow drag coefficient on d (assumed: circular cylinder, Hoerner)"
    )
    cd_tangential: float = Field(
        0.0752,
        ge=0,
        le=1,
        description="tangential drag coefficient on pi d. Calibrated (docs/CALIBRATION.md, <= 0.1): "
        "skin friction of a paying-out textile bundle; a smooth single cable is ~0.01-0.02",
    )
    rated_strength_N: float = Field(
        419.2,
        gt=0,
        description="rated breaking strength of one line, N (assumed: the paper omits it; E A "
        "strain_limit, the linear cord's strength at its break strain)",
    )
    strain_limit: float = Field(
        0.04,
        gt=0,
        le=1,
        description="largest acceptable line strain (assumed: aramid breaks at ~3-4 %, MODEL.md section 2)",
    )


def area_per_line_m2(lines: LineBundle) -> float:
    """Cross-section of one line, pi d^2 / 4, m^2."""
    return math.pi * lines.diameter_m**2 / 4.0


def mass_per_length_kg_m(lines: LineBundle) -> float:
    """Bundle mass per length mu = N rho A, kg/m."""
    return lines.n_lines * lines.density_kg_m3 * area_per_line_m2(lines)


def axial_stiffness_N(lines: LineBundle) -> float:
    """Bundle axial stiffness EA = N E A, N."""
    return lines.n_lines * lines.elastic_modulus_Pa * area_per_line_m2(lines)


def internal_damping_Ns(lines: LineBundle) -> float:
    """Bundle internal damping BA = N BA_line, N s."""
    return lines.n_lines * lines.damping_BA_Ns


def wave_speed_m_s(lines: LineBundle) -> float:
    """Longitudinal elastic wave speed sqrt(EA / mu), m/s."""
    return math.sqrt(axial_stiffness_N(lines) / mass_per_length_kg_m(lines))


def tangential_drag_factor_kg_m2(lines: LineBundle, rho_kg_m3: float) -> float:
    """Factor f with tangential drag D_t = f * l * |v_t| v_t on a length l, kg/m^2.

    f = 0.5 rho Cd_t pi N d (MODEL.md section 2, erratum on eq. 4).
    """
    return 0.5 * rho_kg_m3 * lines.cd_tangential * math.pi * lines.n_lines * lines.diameter_m


def normal_drag_factor_kg_m2(lines: LineBundle, rho_kg_m3: float) -> float:
    """Factor f with cross-flow drag D_n = f * l * |v_n| v_n on a length l: 0.5 rho Cd_n N d."""
    return 0.5 * rho_kg_m3 * lines.cd_normal * lines.n_lines * lines.diameter_m


@dataclass(frozen=True)
class BundleProperties:
    """The derived properties of a line bundle, SI, bundle totals unless named per line.

    Built by :meth:`from_config` (or :meth:`from_lines` without the air's drag factors); the
    equations are in the module docstring, each value the same number the functions above give.

    Attributes
    ----------
    length_m : L, m.
    n_lines : N.
    area_per_line_m2 : A_line = pi d^2 / 4, m^2.
    mass_per_length_kg_m : mu = N rho A_line, kg/m.
    axial_stiffness_N : EA = N E A_line, N.
    axial_stiffness_per_line_N : E A_line, N (the strain of one line is T_line / (E A_line)).
    internal_damping_Ns : BA = N BA_line, N s.
    impedance_N_s_m : Z = sqrt(EA mu), N s/m.
    wave_speed_m_s : sqrt(EA / mu), m/s.
    line_mass_kg : mu L, kg.
    tangential_drag_factor_kg_m2 : 0.5 rho Cd_t pi N d at the configuration's air density, kg/m^2
        (None from :meth:`from_lines`).
    normal_drag_factor_kg_m2 : 0.5 rho Cd_n N d, likewise.
    """

    length_m: float
    n_lines: int
    area_per_line_m2: float
    mass_per_length_kg_m: float
    axial_stiffness_N: float
    axial_stiffness_per_line_N: float
    internal_damping_Ns: float
    impedance_N_s_m: float
    wave_speed_m_s: float
    line_mass_kg: float
    tangential_drag_factor_kg_m2: float | None = None
    normal_drag_factor_kg_m2: float | None = None

    @property
    def stiffness_N_m(self) -> float:
        """Spring constant of the whole bundle, EA / L, N/m."""
        return self.axial_stiffness_N / self.length_m

    @property
    def damping_Ns_m(self) -> float:
        """Damping constant of the whole bundle, BA / L, N s/m."""
        return self.internal_damping_Ns / self.length_m

    @classmethod
    def from_lines(cls, lines: LineBundle) -> BundleProperties:
        """The properties of ``lines`` (no drag factors: they need the air's density)."""
        return _properties(lines, None)

    @classmethod
    def from_config(cls, config: Config) -> BundleProperties:
        """The properties of ``config.lines``, with the drag factors at ``config.flight``'s air density."""
        return _properties(config.lines, config.flight.air_density_kg_m3)

    @classmethod
    def build(cls, lines: LineBundle, air_density_kg_m3: float | None) -> BundleProperties:
        """Compute the properties (uncached; :meth:`from_lines` and :meth:`from_config` keep the
        last ones built, as a bundle's parameters are immutable)."""
        mu = mass_per_length_kg_m(lines)
        EA = axial_stiffness_N(lines)
        rho = air_density_kg_m3
        return cls(
            length_m=lines.length_m,
            n_lines=lines.n_lines,
            area_per_line_m2=area_per_line_m2(lines),
            mass_per_length_kg_m=mu,
            axial_stiffness_N=EA,
            axial_stiffness_per_line_N=lines.elastic_modulus_Pa * area_per_line_m2(lines),
            internal_damping_Ns=internal_damping_Ns(lines),
            impedance_N_s_m=math.sqrt(EA * mu),
            wave_speed_m_s=math.sqrt(EA / mu),
            line_mass_kg=mu * lines.length_m,
            tangential_drag_factor_kg_m2=None if rho is None else tangential_drag_factor_kg_m2(lines, rho),
            normal_drag_factor_kg_m2=None if rho is None else normal_drag_factor_kg_m2(lines, rho),
        )


@functools.lru_cache(maxsize=256)
def _properties(lines: LineBundle, air_density_kg_m3: float | None) -> BundleProperties:
    """:meth:`BundleProperties.build`, kept for the last bundles asked for (a run asks several times)."""
    return BundleProperties.build(lines, air_density_kg_m3)
