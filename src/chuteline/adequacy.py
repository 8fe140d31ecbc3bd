"""Model adequacy: how far a reduced-model run can be trusted, and when to run the lumped model.

The reduced two-body model (docs/REDUCED_MODEL.md) treats the bundle as a massless
spring-damper between two rigid bodies. The lumped line (docs/LUMPED_MODEL.md) carries the
line's mass along it, so it also sees the waves that a sudden change of speed sends up the
line. Two of those effects are outside the reduced model:

- **the snatch wave.** At the stretch the payload end of the line is jerked by dv; a line with
  mass answers with the impact tension Z dv at once (Z = sqrt(EA mu), the wave impedance),
  which rides on the spring's slower rise. The lumped snatch is then larger than the reduced
  one by about Z dv: the expected relative difference is the *impact ratio*
  iota = Z dv / F_snatch (checked on random configurations in docs/REDUCED_MODEL.md,
  "When to use the lumped model").
- **the release recoil.** When a tape that held breaks, the stretched line between it and
  the pilot chute recoils and pays out line at about (F_break - F_fric) / Z. The pack friction
  takes that energy back where it is large; where it fades as the pack empties
  (``pack.friction_law: proportional_stowed``) the recoil sets the late extraction, and the
  two models were seen to differ by up to ~18 % in extraction time and ~65 % in dv.

A stagnation verdict hangs on the last tape's load, which the line's waves set, so a
stagnated reduced run, or one that has not reached the stretch by ``solver.t_end_s``, is also
referred to the lumped model.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass
from typing import Any

from chuteline.config import Config
from chuteline.line_bundle import BundleProperties
from chuteline.pack import friction_law_code, friction_scalar_N

#: Largest expected snatch difference (lumped over reduced, relative) the reduced model is
#: trusted with. The rule's own scatter on random configurations is ~7 % RMS.
SNATCH_TOLERANCE = 0.10

#: A tape that held and broke where the pack friction has faded below this fraction of its
#: value at the start releases a recoil that the two models follow differently.
RECOIL_FRICTION_FRACTION = 0.5


@dataclass(frozen=True)
class Adequacy:
    """How far a reduced run holds, by the rule of :func:`assess`.

    Attributes
    ----------
    line_mass_ratio
        Line mass over the pilot chute's, mu L / M_pc (reported; the two-body lumping of the
        extracted line with the pilot chute assumes it is small).
    impedance_N_s_m
        Wave impedance of the bundle, Z = sqrt(EA mu), N s/m.
    impact_tension_N
        Impact tension of the snatch, Z dv, N (None without a stretch).
    impact_ratio
        Z dv / F_snatch (reduced): the expected relative excess of the lumped snatch over the
        reduced one (None without a stretch).
    recoil_tapes
        Indices of the tapes that held, then broke, where the pack friction had faded below
        :data:`RECOIL_FRICTION_FRACTION` of its initial value.
    use_lumped
        True where the lumped model should be used.
    reasons
        One line per reason for ``use_lumped``.
    """

    line_mass_ratio: float
    impedance_N_s_m: float
    impact_tension_N: float | None
    impact_ratio: float | None
    recoil_tapes: tuple[int, ...]
    use_lumped: bool
    reasons: tuple[str, ...]

    @property
    def expected_snatch_difference(self) -> float | None:
        """Expected (lumped - reduced) / reduced snatch, by the rule: the impact ratio."""
        return self.impact_ratio

    def to_dict(self) -> dict[str, Any]:
        out = asdict(self)
        out["recoil_tapes"] = list(self.recoil_tapes)
        out["reasons"] = list(self.reasons)
        out["expected_snatch_difference"] = self.expected_snatch_difference
        out["snatch_tolerance"] = SNATCH_TOLERANCE
        return out


def impedance_N_s_m(config: Config) -> float:
    """Wave impedance of the bundle, Z = sqrt(EA mu), N s/m (textbook string/bar impedance)."""
    return BundleProperties.from_lines(config.lines).impedance_N_s_m


def assess(config: Config, summary: Any) -> Adequacy:
    """The adequacy of a reduced run with ``summary`` (a :class:`~chuteline.results.Summary`).

    Parameters
    ----------
    config
        The run's parameters.
    summary
        The reduced model's summary (its dv, snatch and tape events are read).

    Returns
    -------
    Adequacy
        The ratios and the verdict. The lumped model is advised where
        (1) iota = Z dv / F_snatch > :data:`SNATCH_TOLERANCE` (the snatch wave, module docstring),
        (2) a tape held and broke where F_fric(l_i) < :data:`RECOIL_FRICTION_FRACTION` F_fric(0)
        (the release recoil), or (3) the run stagnated or did not reach the stretch.
    """
    lines = config.lines
    bundle = BundleProperties.from_lines(lines)
    z = impedance_N_s_m(config)
    reasons = []
    impact = ratio = None
    dv, snatch = summary.straightening_dv_m_s, summary.snatch_load_N
    if dv is not None and snatch:
        impact = z * abs(dv)
        ratio = impact / snatch
        if ratio > SNATCH_TOLERANCE:
            reasons.append(
                f"snatch: the line's impact tension Z dv = {impact:.0f} N is {100 * ratio:.0f} % of the reduced "
                f"snatch {snatch:.0f} N; the lumped snatch is expected ~{100 * ratio:.0f} % higher"
            )
    law = friction_law_code(config.pack)
    f_0 = friction_scalar_N(config.pack.friction_N, law, 0.0, lines.length_m)
    recoil = []
    for i, e in enumerate(summary.tapes):
        held = e.t_break_s is not None and e.t_reach_s is not None and e.t_break_s > e.t_reach_s
        f_i = friction_scalar_N(config.pack.friction_N, law, e.position_m, lines.length_m)
        if held and f_i < RECOIL_FRICTION_FRACTION * f_0:
            recoil.append(i)
    if recoil:
        reasons.append(
            f"release recoil: tape(s) {', '.join(str(i + 1) for i in recoil)} held and broke where the pack "
            f"friction has faded below {RECOIL_FRICTION_FRACTION:g} of its initial value; extraction time and dv "
            "follow the line's recoil, which the reduced model lacks"
        )
    if summary.stagnated:
        reasons.append("stagnation: the verdict hangs on the held tape's load, which the line's waves set")
    elif dv is None:
        reasons.append("no stretch before solver.t_end_s: the outcome of the extraction is undecided")
    return Adequacy(
        line_mass_ratio=bundle.line_mass_kg / config.pilot_chute.mass_kg,
        impedance_N_s_m=z,
        impact_tension_N=impact,
        impact_ratio=ratio,
        recoil_tapes=tuple(recoil),
        use_lumped=bool(reasons),
        reasons=tuple(reasons),
    )


def advice(adequacy: Adequacy) -> list[str]:
    """Warning lines for a reduced run that the rule refers to the lumped model."""
    return [f"reduced model outside its domain ({r}); use --model lumped or --model auto" for r in adequacy.reasons]
