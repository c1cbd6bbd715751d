"""The quantitative statements of the paper's §4, judged from a computed study's numbers.

:func:`check_claims` judges each claim from a
:class:`~siro.studies.paper.claim_numbers.ClaimNumbers` alone (read from the study by
:func:`~siro.studies.paper.claim_numbers.claim_numbers`), so that a test can hand it
numbers of its own. A claim has one part or more, each one number against one
criterion. The claims on Figs 4, 5 and 7 are judged on the run closest to the paper's
ADAMS model (§4: a revolute joint per arm and a contact force at the shoulders, i.e.
independent arms with compliant stops) and shown on the other variants beside it.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from siro.studies.paper.claim_numbers import ClaimNumbers, VariantNumbers
from siro.studies.paper.study import DEG, FIGURE_THETA0, VARIANTS

#: The variant of the paper's ADAMS model: each arm on its own revolute joint, contact forces.
PAPER_VARIANT = ("independent", "compliant")
#: 1/s. An exponent below this doubles a separation only every 69 s (ln 2 / 0.01), longer
#: than the study's 60 s runs: no sign of chaos even where it exceeds its spread.
CLEAR_EXPONENT = 0.01
REPRODUCED, NOT_REPRODUCED, PARTLY, NOT_EVALUATED = "reproduced", "not reproduced", "partly", "not evaluated"


def variant_name(arms: str, contact: str) -> str:
    """``"independent arms, compliant stops"``."""
    return f"{arms} arms, {contact} stops"


@dataclass(frozen=True)
class Part:
    """One number siro computes against one criterion of a claim.

    Attributes
    ----------
    criterion : str
        What counts as agreement.
    value : str
        The number with its unit, or why the study cannot compute it for this robot.
    holds : bool or None
        Whether the number meets the criterion; None when there is no number.
    """

    criterion: str
    value: str
    holds: bool | None


@dataclass(frozen=True)
class ClaimCheck:
    """One claim of the paper against siro.

    Attributes
    ----------
    claim : str
        The paper's statement (§4).
    run : str
        The siro run the parts are computed on.
    parts : tuple of Part
        The claim's parts on that run.
    reason : str
        The physical reason where siro differs, or what the agreement rests on.
    variants : dict of str to tuple of Part
        The same parts on each arm mode and stop model (empty for a claim on one run).
    """

    claim: str
    run: str
    parts: tuple[Part, ...]
    reason: str
    variants: dict[str, tuple[Part, ...]] = field(default_factory=dict)

    @property
    def verdict(self) -> str:
        """"reproduced" when every part holds, "not reproduced" when none does, "partly"
        when some do; "not evaluated" when a part has no number."""
        holds = [part.holds for part in self.parts]
        if None in holds:
            return NOT_EVALUATED
        return REPRODUCED if all(holds) else NOT_REPRODUCED if not any(holds) else PARTLY


def clearly_positive(exponent: np.ndarray, spread: np.ndarray) -> np.ndarray:
    """Whether each exponent (1/s) is above :data:`CLEAR_EXPONENT` and twice its spread (1/s)."""
    return (exponent > CLEAR_EXPONENT) & (exponent > 2.0 * spread)


def chaos_onset(theta0: np.ndarray, exponent: np.ndarray, spread: np.ndarray) -> float:
    """Where the exponents turn clearly positive, rad; NaN when they never do.

    The theta0 that best splits the computed points into regular ones below it and
    clearly positive ones from it on: the one that misplaces the fewest (the smallest of
    equally good ones). NaN when no split misplaces fewer than putting every point below,
    i.e. than no chaos at all; so one stray positive point moves no onset.
    """
    computed = np.isfinite(exponent)
    order = np.argsort(theta0[computed])
    angles = theta0[computed][order]
    positive = clearly_positive(exponent[computed], spread[computed])[order]
    # split at angles[k]: the positive points before k and the regular ones from k on are misplaced
    misplaced = np.cumsum(positive) - positive + np.cumsum((~positive)[::-1])[::-1]
    if angles.size == 0 or misplaced.min() >= positive.sum():
        return math.nan
    return float(angles[np.argmin(misplaced)])


def _part(criterion: str, value: float, shown: str, test: Callable[[float], bool], missing: str) -> Part:
    """``value`` shown with ``shown`` and judged by ``test``; ``missing`` when it is not finite."""
    if not math.isfinite(value):
        return Part(criterion, missing, None)
    return Part(criterion, shown.format(value), bool(test(value)))


def _unopened(numbers: ClaimNumbers) -> str:
    return f"not computed: an arm does not reach its shoulder within the {numbers.figure_duration:g} s run"


def _on_variants(numbers: ClaimNumbers, parts: Callable[[VariantNumbers], tuple[Part, ...]]
                 ) -> tuple[tuple[Part, ...], dict[str, tuple[Part, ...]]]:
    """The parts on the paper's variant and, by name, on every variant."""
    variants = {variant_name(*variant): parts(numbers.variants[variant]) for variant in VARIANTS}
    return variants[variant_name(*PAPER_VARIANT)], variants


def _n(value: float, spec: str) -> str:
    """A number in a reason; "n/a" where the study has none."""
    return format(value, spec) if math.isfinite(value) else "n/a"


def _opening_time(numbers: ClaimNumbers) -> ClaimCheck:
    def parts(v: VariantNumbers) -> tuple[Part, ...]:
        return (_part("within 1.4 +- 0.2 s (theta0 = 0.4 deg)", v.opening_time, "{:.2f} s",
                      lambda t: abs(t - 1.4) <= 0.2, _unopened(numbers)),)

    paper, variants = _on_variants(numbers, parts)
    first, second = numbers.variants[PAPER_VARIANT].arm_openings
    reason = (
        "The opening time is fixed by each arm's pendulum about its hinge (inertia I_a + m_a (L/2)^2, gravity "
        "torque m_a g L/2 sin alpha) and the release angle: it grows like ln(1/alpha0). With independent arms "
        f"they open at different times ({_n(first, '.2f')} s and {_n(second, '.2f')} s at theta0 = "
        f"{FIGURE_THETA0[0] / DEG:g} deg). The paper's own eq (6) opens in {_n(numbers.paper_model_opening, '.2f')} s "
        "on the same robot, because it gives the arms no inertia of their own near alpha = 0 (docs/model.md)."
    )
    return ClaimCheck("The arms' opening takes about 1.4 s.", variant_name(*PAPER_VARIANT), paper, reason, variants)


def _small_swing(numbers: ClaimNumbers) -> ClaimCheck:
    def parts(v: VariantNumbers) -> tuple[Part, ...]:
        return (_part("largest |psi| after the opening at most 5 deg (theta0 = 0.4 deg)", v.small_swing / DEG,
                      "{:.1f} deg", lambda peak: peak <= 5.0, _unopened(numbers)),)

    paper, variants = _on_variants(numbers, parts)
    first, second = numbers.variants[PAPER_VARIANT].arm_openings
    worst = {arms: _n(peak / DEG, ".1f") for arms, peak in numbers.small_swing_sweep.items()}
    reason = (
        f"Over 0 <= theta0 < 0.5 deg ({numbers.stops} stops) the largest tilt after opening is "
        f"{worst['independent']} deg with independent arms and {worst['symmetric']} deg with coupled (symmetric) "
        f"arms. Independent arms open {_n(abs(first - second) * 1000, '.0f')} ms apart even at theta0 = "
        f"{FIGURE_THETA0[0] / DEG:g} deg, because the swing tilts the body and a tilt opens one arm and closes the "
        "other; the first arm to hit its shoulder then gives the body an angular impulse on its own. Coupled arms "
        "hit together and their impulses cancel in psi."
    )
    return ClaimCheck("For theta0 < 0.5 deg the oscillation stays within +-5 deg (Fig 4).",
                      variant_name(*PAPER_VARIANT), paper, reason, variants)


def _larger_swing(numbers: ClaimNumbers) -> ClaimCheck:
    def parts(v: VariantNumbers) -> tuple[Part, ...]:
        return (_part("largest |psi| after the opening within 15 +- 5 deg (theta0 = 2.5 deg)", v.larger_swing / DEG,
                      "{:.1f} deg", lambda peak: 10.0 <= peak <= 20.0, _unopened(numbers)),)

    paper, variants = _on_variants(numbers, parts)
    ratio = {arms: _n(numbers.variants[arms, "compliant"].larger_swing / numbers.variants[arms, "rigid"].larger_swing,
                      ".2f") for arms in ("independent", "symmetric")}
    reason = (
        "With independent arms the unequal opening times make the second impact land while the body is already "
        "swinging; the size of the tilt depends on the delay between the two impacts, which the initial swing "
        "sets. With coupled arms only the swing the cable carries into the opening remains. Compliant stops "
        f"change the tilt by a factor {ratio['independent']} against rigid ones with independent arms (their "
        f"rebounds shift the impacts) and {ratio['symmetric']} with coupled arms."
    )
    return ClaimCheck("For theta0 = 2.5 deg the amplitude grows to +-15 deg (Fig 5).", variant_name(*PAPER_VARIANT),
                      paper, reason, variants)


def _psi_rate_jump(numbers: ClaimNumbers) -> ClaimCheck:
    def parts(v: VariantNumbers) -> tuple[Part, ...]:
        return (_part("|psi_dot| just after the first shoulder impact over the largest |psi_dot| during the "
                      "opening within 5-20 (theta0 = 2.5 deg)", v.rate_after_impact / v.rate_during_opening,
                      "x{:.1f}", lambda ratio: 5.0 <= ratio <= 20.0, _unopened(numbers)),)

    paper, variants = _on_variants(numbers, parts)
    reason = (
        "One ratio carries both parts: psi_dot starts at 0, so 'almost constant' during the opening means it stays "
        "small, and 'ten times the value before' is the jump over that size. The rate just before the impact "
        "itself is no reference: psi_dot oscillates during the opening and can pass near zero there. A single arm "
        "stopping on its shoulder transfers its angular momentum about the hook to the body, so with independent "
        "arms the first impact multiplies psi_dot; with coupled arms the two impulses cancel in psi."
    )
    return ClaimCheck("psi_dot is almost constant during the opening and about 10x larger right after the "
                      "collision (Fig 7).", variant_name(*PAPER_VARIANT), paper, reason, variants)


def _chaos(numbers: ClaimNumbers) -> ClaimCheck:
    theta0, exponent = numbers.lyapunov_theta0, numbers.exponent
    computed = np.isfinite(exponent)
    positive = clearly_positive(exponent, numbers.spread)
    onset = chaos_onset(theta0, exponent, numbers.spread)
    criterion = (f"clearly positive exponents (above {CLEAR_EXPONENT:g} 1/s and twice their spread) from about "
                 "3 deg on (2-4 deg) and not below: the onset, the theta0 that splits them best")
    reach = float(theta0[computed].max()) / DEG if computed.any() else math.nan
    if not reach > 3.0:
        part = Part(criterion, f"not computed: exponents only up to theta0 = {_n(reach, '.1f')} deg", None)
    elif math.isnan(onset):
        part = Part(criterion, f"no onset ({int(positive.sum())} of {int(computed.sum())} clearly positive)", False)
    else:
        part = Part(criterion, f"onset {onset / DEG:.1f} deg", 2.0 <= onset / DEG <= 4.0)
    after = (
        f"In the figure runs both arms lock on their shoulders by t = {numbers.locked_by:.2f} s and stay there, so "
        "after the opening the robot is a double pendulum at moderate amplitude, whose motion is quasi-periodic "
        "unless the exponent says otherwise (the Poincare sections show which)." if math.isfinite(numbers.locked_by)
        else "In the figure runs the arms do not both end locked on their shoulders, so the motion stays hybrid.")
    reason = (
        "Largest Lyapunov exponent from the divergence of nearby trajectories (method and spread in the "
        f"chaos section): at most {_n(float(np.nanmax(exponent, initial=-np.inf)), '.3f')} 1/s over "
        f"theta0 = {_n(float(np.nanmin(theta0, initial=np.inf)) / DEG, 'g')}-{_n(reach, 'g')} deg. {after}"
    )
    run = f"independent arms, {numbers.stops} stops, {theta0.size} values of theta0"
    return ClaimCheck("Beyond about theta0 = 3 deg the swinging is chaotic ...", run, (part,), reason)


def _stable(numbers: ClaimNumbers) -> ClaimCheck:
    part = _part("largest |psi| after the opening below 90 deg (the body does not turn over), theta0 > 3 deg",
                 numbers.largest_tilt_beyond / DEG, "{:.1f} deg", lambda peak: peak < 90.0,
                 "not computed: the sweep has no theta0 above 3 deg")
    reason = ("Once both arms are locked the robot is a double pendulum that loses no energy (or loses it to "
              "damping): the energy left after the impacts bounds the swing.")
    return ClaimCheck("... but still stable ...", f"independent arms, {numbers.stops} stops, the theta0 "
                      "sweep in free space", (part,), reason)


_ATTENUATES = "|psi| over the last 5 s below 0.7 of |psi| over the 5 s after the opening (theta0 = 2.5 deg)"


def _attenuation_part(numbers: ClaimNumbers, ratio: float) -> Part:
    return _part(_ATTENUATES, ratio, "{:.2f}", lambda r: r < 0.7,
                 f"not computed: the {numbers.damped_duration:g} s run is not open for 10 s")


def _attenuates(numbers: ClaimNumbers) -> ClaimCheck:
    pivot, hook, arms = numbers.damping
    losses = ("The robot file has no damping, and once the arms are locked no impact takes energy either: the swing "
              "cannot attenuate, so the paper's ADAMS model must have had losses (see the next row)."
              if pivot == hook == arms == 0.0 else
              f"Once the arms are locked the robot file's damping at the pivot ({pivot:.3g} N m s/rad) and the hook "
              f"({hook:.3g} N m s/rad) is the only loss; the arm hinges' ({arms:.3g} N m s/rad) acts only while the "
              "arms move.")
    run = f"independent arms, {numbers.stops} stops, the robot file's damping, {numbers.damped_duration:g} s"
    return ClaimCheck("... and attenuates after several periods of oscillations.", run,
                      (_attenuation_part(numbers, numbers.attenuation),), losses)


def _damping_preset(numbers: ClaimNumbers) -> ClaimCheck:
    reason = (
        f"The preset is siro's estimate, not the paper's model: viscous damping at the pivot, hook and arm hinges "
        f"that gives each linear mode of the open robot a damping ratio of {numbers.damping_ratio:g}. It shows "
        "how little loss the paper's attenuation needs."
    )
    run = f"independent arms, {numbers.stops} stops, siro's damping preset, {numbers.damped_duration:g} s"
    return ClaimCheck("(siro's, not the paper's) The swing attenuates with siro's damping preset.", run,
                      (_attenuation_part(numbers, numbers.damped_attenuation),), reason)


def _fixed_arms(numbers: ClaimNumbers) -> ClaimCheck:
    theta0 = FIGURE_THETA0[1]
    parts = (
        _part(f"largest |theta| at most 1.2 theta0 = {1.2 * theta0 / DEG:g} deg (no growth beyond its start)",
              numbers.fixed_theta / DEG, "{:.1f} deg", lambda peak: peak <= 1.2 * theta0 / DEG, "not computed"),
        _part("largest |psi| at most 5 deg", numbers.fixed_swing / DEG, "{:.1f} deg", lambda peak: peak <= 5.0,
              "not computed"),
    )
    reason = (
        "With the arms held open there is no impact: the body is a double pendulum started from the cable's "
        "initial angle, so theta keeps about its initial amplitude; the roll is what the cable swing transfers "
        "through the hook coupling."
    )
    return ClaimCheck("With fixed arms theta oscillates within a small range and the roll amplitude stays below "
                      "+-5 deg (Fig 6).", f"arms fixed open, theta0 = {theta0 / DEG:g} deg", parts, reason)


def check_claims(numbers: ClaimNumbers) -> list[ClaimCheck]:
    """Every quantitative claim of §4, in the paper's order, judged from ``numbers``."""
    return [_opening_time(numbers), _small_swing(numbers), _larger_swing(numbers), _chaos(numbers), _stable(numbers),
            _attenuates(numbers), _damping_preset(numbers), _fixed_arms(numbers), _psi_rate_jump(numbers)]
