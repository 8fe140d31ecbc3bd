"""Code the models share: the pilot-chute and pack block of the kernels' parameter vectors, and the time series' names.

Both compiled kernels (:mod:`chuteline.models._reduced_kernel`, :mod:`chuteline.models._lumped_kernel`)
read the pilot chute's drag area and the pack friction from a block of eight consecutive
entries of their parameter vector, in the order of :data:`BLOCK_FIELDS`; a kernel names where
its block starts (``base``) and calls :func:`pilot_cds_m2` and :func:`pack_friction_N` with it.
:func:`fill_block` writes the block from a configuration.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from chuteline.pack import friction_law_code, friction_scalar_N
from chuteline.pilot_chute import drag_area_scalar_m2, inflation_time_s

#: The block's entries, in order (offsets 0-7 from its start): the pilot chute's steady and peak
#: drag areas (m^2), its linear rise time, Gaussian width and inflation time (s), the pack friction
#: (N), its law code (:func:`chuteline.pack.friction_law_code`) and the line length (m).
BLOCK_FIELDS = ("cds_steady_m2", "cds_peak_m2", "ramp_s", "sigma_s", "t_f_s", "friction_N", "friction_law", "length_m")
B_CDS0, B_CDSPK, B_RAMP, B_SIGMA, B_TF, B_FRIC, B_FRICLAW, B_L = range(8)
N_BLOCK = 8


@njit(cache=True)
def pilot_cds_m2(t: float, p: np.ndarray, base: int) -> float:
    """Pilot-chute drag area CdS(t), m^2 (paper eq. 6, :func:`chuteline.pilot_chute.drag_area_scalar_m2`).

    ``p[base:base + 8]`` is the block of :data:`BLOCK_FIELDS`.
    """
    return drag_area_scalar_m2(
        p[base + B_CDS0], p[base + B_CDSPK], p[base + B_RAMP], p[base + B_SIGMA], p[base + B_TF], t
    )


@njit(cache=True)
def pack_friction_N(extracted_m: float, p: np.ndarray, base: int) -> float:
    """Pack friction on the paying-out bundle at extracted length l, N (:func:`chuteline.pack.friction_scalar_N`).

    ``p[base:base + 8]`` is the block of :data:`BLOCK_FIELDS`.
    """
    return friction_scalar_N(p[base + B_FRIC], p[base + B_FRICLAW], extracted_m, p[base + B_L])


def fill_block(p: np.ndarray, base: int, config) -> None:
    """Write the block of :data:`BLOCK_FIELDS` of ``config`` into ``p[base:base + 8]`` (SI)."""
    pc = config.pilot_chute
    p[base + B_CDS0] = pc.cds_steady_m2
    p[base + B_CDSPK] = pc.cds_peak_m2
    p[base + B_RAMP] = pc.ramp_s
    p[base + B_SIGMA] = pc.sigma_s
    p[base + B_TF] = inflation_time_s(pc, config.flight.v0_m_s)
    p[base + B_FRIC] = config.pack.friction_N
    p[base + B_FRICLAW] = friction_law_code(config.pack)
    p[base + B_L] = config.lines.length_m


def timeseries_units(path: str = "the flight path", **descriptions: str) -> dict[str, tuple[str, str]]:
    """The models' common time-series variables: name -> (unit, long name).

    ``path`` names the axis the positions and velocities are taken along; ``descriptions``
    replaces a variable's long name (a model's own reading of it).
    """
    table = {
        "payload_along_path_m": ("m", f"payload position along {path}"),
        "payload_v_along_path_m_s": ("m/s", f"payload velocity along {path}"),
        "pilot_chute_along_path_m": ("m", f"pilot-chute position along {path}"),
        "pilot_chute_v_along_path_m_s": ("m/s", f"pilot-chute velocity along {path}"),
        "extracted_length_m": ("m", "extracted line length"),
        "tension_pilot_end_N": ("N", "bundle tension at the pilot-chute end"),
        "tension_pack_mouth_N": ("N", "bundle tension at the pack mouth"),
        "cds_m2": ("m^2", "pilot-chute drag area"),
    }
    for name, text in descriptions.items():
        if name not in table:
            raise KeyError(f"timeseries_units: unknown variable {name!r}")
        table[name] = (table[name][0], text)
    return table

