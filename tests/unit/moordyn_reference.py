"""The same straight line run in MoorDyn (the `moordyn` package, MoorDyn-C v2), an independent
lumped-mass cable code, for the validation of the lumped model (docs/LUMPED_MODEL.md section 9).

MoorDyn's line: N equal segments, node masses mu l0 (half at the ends, which belong to the end
points), T = EA strain + BA strain rate in tension, no bending, node-based Morison drag with
the fluid density ``rho`` (here the air's), no added mass (Ca = 0). End A is a *coupled* point
whose motion we prescribe; end B is a free point of mass ``m_end_kg``. Buoyancy is made
negligible by a small volume-equivalent diameter with drag coefficients scaled to give the
bundle's drag per length (Cd d = Cd_n N d_line, CdAx d = Cd_t N d_line). Time integration:
MoorDyn's RK4 at a step far below its stability limit.

Imported by tests/unit/test_lumped_validation.py and docs/scripts/lumped_validation.py.
"""

from __future__ import annotations

import contextlib
import math
import os
import sys
import tempfile
from dataclasses import dataclass
from pathlib import Path

import numpy as np

#: volume-equivalent diameter given to MoorDyn, m: its buoyancy rho g pi d^2 / 4 is then
#: ~1e-6 of the bundle's weight in air
MD_DIAMETER_M = 1e-4


@dataclass(frozen=True)
class LineCase:
    """A straight line from a driven end A (x = 0) to a free mass at B, in the x-z plane."""

    EA_N: float
    mu_kg_m: float
    length_m: float
    n_seg: int
    m_end_kg: float
    BA_Ns: float = 0.0
    g_m_s2: float = 0.0
    rho_kg_m3: float = 0.0
    cd_d_normal_m: float = 0.0  # Cd_n N d_line, m (normal drag per length 0.5 rho this |v_n| v_n)
    cd_d_tangential_m: float = 0.0  # Cd_t N d_line, m (tangential: 0.5 rho pi this |v_t| v_t)
    cds_end_m2: float = 0.0  # drag area of the end mass (0.5 rho CdS |v| v)
    v_pull_m_s: float = 0.0  # end A's velocity along -x after the onset
    onset_s: float = 0.0  # smoothstep ramp of end A's velocity (0: a step)


def _smooth(t: float, ramp: float) -> tuple[float, float]:
    """Smoothstep S(t / ramp) and its integral over [0, t] (for the prescribed position)."""
    if ramp <= 0.0:
        return (1.0 if t >= 0 else 0.0), max(t, 0.0)
    q = min(max(t / ramp, 0.0), 1.0)
    s = q * q * (3.0 - 2.0 * q)
    integ = ramp * (q**3 - 0.5 * q**4) if t < ramp else ramp * 0.5 + (t - ramp)
    return s, integ


def _input_file(case: LineCase, dt_s: float) -> str:
    d = MD_DIAMETER_M
    cd = case.cd_d_normal_m / d
    cdax = case.cd_d_tangential_m / d
    return f"""--------------------- MoorDyn Input File ------------------------------------
straight line, end A prescribed, end B a free mass
----------------------- LINE TYPES ------------------------------------------
TypeName Diam Mass/m EA BA/-zeta EI Cd Ca CdAx CaAx
(name) (m) (kg/m) (N) (N-s/-) (N-m^2) (-) (-) (-) (-)
bundle {d!r} {case.mu_kg_m!r} {case.EA_N!r} {case.BA_Ns!r} 0.0 {cd!r} 0.0 {cdax!r} 0.0
---------------------- POINTS --------------------------------
ID Attachment X Y Z Mass Volume CdA Ca
(#) (-) (m) (m) (m) (kg) (m^3) (m^2) (-)
1 Coupled 0 0 -100 0 0 0 0
2 Free {case.length_m!r} 0 -100 {case.m_end_kg!r} 0 {case.cds_end_m2!r} 0
---------------------- LINES --------------------------------------
ID LineType AttachA AttachB UnstrLen NumSegs Outputs
(#) (name) (#) (#) (m) (-) (-)
1 bundle 1 2 {case.length_m!r} {case.n_seg} -
---------------------- OPTIONS -----------------------------------------
{dt_s!r} dtM
RK4 tScheme
{case.g_m_s2!r} g
{case.rho_kg_m3!r} rho
10000 WtrDpth
0 TmaxIC
0 writeLog
1 disableOutput
---------------------- OUTPUTS -----------------------------------------
------------------------- need this line -------------------------------------
"""


@dataclass(frozen=True)
class MoorDynRun:
    """MoorDyn's output: times, |tension| at the requested nodes (N), and its initial state.

    ``x0_m``, ``z0_m``: every node's position after MoorDyn's initialisation (its static solve
    sags a line under gravity), from end A, z up; the lumped run starts from the same state.
    """

    t_s: np.ndarray
    tension_N: np.ndarray
    x0_m: np.ndarray
    z0_m: np.ndarray


@contextlib.contextmanager
def _quiet_stdout():
    """MoorDyn's C++ core reports its set-up on the process's stdout: send it to /dev/null."""
    sys.stdout.flush()
    saved = os.dup(1)
    null = os.open(os.devnull, os.O_WRONLY)
    try:
        os.dup2(null, 1)
        yield
    finally:
        os.dup2(saved, 1)
        os.close(null)
        os.close(saved)


def run_moordyn(case: LineCase, t_end_s: float, out_dt_s: float, nodes: list[int]) -> MoorDynRun:
    """Run the case in MoorDyn; node tensions (MoorDyn's own output, 0 = end A) every out_dt_s.

    MoorDyn's internal step is 1/20 of the segment transit l0 / sqrt(EA / mu).
    """
    import moordyn

    l0 = case.length_m / case.n_seg
    dt = 0.05 * l0 / math.sqrt(case.EA_N / case.mu_kg_m)
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "line.txt"
        path.write_text(_input_file(case, dt))
        with _quiet_stdout():
            system = moordyn.Create(str(path))
            moordyn.Init(system, np.array([0.0, 0.0, -100.0]), np.zeros(3))
        try:
            line = moordyn.GetLine(system, 1)
            r0 = np.array([moordyn.GetLineNodePos(line, i) for i in range(case.n_seg + 1)])
            steps = int(round(t_end_s / out_dt_s))
            times = np.arange(1, steps + 1) * out_dt_s
            tens = np.empty((steps, len(nodes)))
            t = 0.0
            for k in range(steps):
                t1 = times[k]
                s, integ = _smooth(t1, case.onset_s)
                x = np.array([-case.v_pull_m_s * integ, 0.0, -100.0])
                v = np.array([-case.v_pull_m_s * s, 0.0, 0.0])
                moordyn.Step(system, x, v, t, t1 - t)
                t = t1
                for q, i in enumerate(nodes):
                    tens[k, q] = float(np.linalg.norm(moordyn.GetLineNodeTen(line, i)))
        finally:
            with _quiet_stdout():
                moordyn.Close(system)
    return MoorDynRun(t_s=times, tension_N=tens, x0_m=r0[:, 0], z0_m=r0[:, 2] + 100.0)
