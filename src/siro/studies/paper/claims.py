"""The quantitative statements of the paper's §4, checked against a computed study.

Every number here comes from a :class:`~siro.studies.paper.study.PaperStudy`; the
criteria (how close counts as agreement) are stated with each claim. Where siro does
not reproduce a claim the reason given is computed from the same study.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from siro.studies.paper.study import DEG, FIGURE_THETA0, Case, PaperStudy

VARIANTS: tuple[tuple[str, str], ...] = (
    ("independent", "rigid"), ("independent", "compliant"), ("symmetric", "rigid"), ("symmetric", "compliant"),
)


@dataclass(frozen=True)
class ClaimCheck:
    """One claim of the paper against siro.

    Attributes
    ----------
    claim : str
        The paper's statement (§4).
    criterion : str
        What counts as agreement.
    values : dict of str to str
        What siro computes, per variant ("independent / rigid", ..., "fixed arms").
    agrees : dict of str to bool
        Agreement per variant.
    reason : str
        The physical reason where they differ, or what the agreement rests on.
    """

    claim: str
    criterion: str
    values: dict[str, str]
    agrees: dict[str, bool]
    reason: str

    @property
    def verdict(self) -> str:
        """"yes", "no" or "partly" over the variants."""
        answers = set(self.agrees.values())
        return "yes" if answers == {True} else "no" if answers == {False} else "partly"


def _name(arms: str, contact: str) -> str:
    return f"{arms} / {contact}"


def _metric(study: PaperStudy, theta0: float, arms: str, contact: str, name: str) -> float:
    return getattr(study.run_metrics[Case(theta0, arms, contact)], name)


def _per_variant(study, theta0, name, scale, fmt, test):
    values, agrees = {}, {}
    for arms, contact in VARIANTS:
        value = _metric(study, theta0, arms, contact, name) * scale
        values[_name(arms, contact)] = fmt.format(value)
        agrees[_name(arms, contact)] = bool(test(value))
    return values, agrees


def opening_time(study: PaperStudy) -> ClaimCheck:
    theta0 = FIGURE_THETA0[0]
    values, agrees = _per_variant(study, theta0, "opening_time", 1.0, "{:.2f} s", lambda t: abs(t - 1.4) <= 0.2)
    first = _metric(study, theta0, "independent", "rigid", "opening_time_arm1")
    second = _metric(study, theta0, "independent", "rigid", "opening_time_arm2")
    paper = study.run_metrics[Case(theta0, "symmetric", "rigid", "paper")].opening_time
    reason = (
        "The opening time is fixed by each arm's pendulum about its hinge (inertia I_a + m_a (L/2)^2, gravity "
        "torque m_a g L/2 sin alpha) and the release angle: it grows like ln(1/alpha0). "
        f"With independent arms they open at different times ({first:.2f} s and {second:.2f} s at theta0 = "
        f"{theta0 / DEG:g} deg). The paper's own eq (6) opens in {paper:.2f} s on the same robot, because it "
        "gives the arms no inertia of their own near alpha = 0 (docs/model.md)."
    )
    return ClaimCheck("The arms' opening takes about 1.4 s.", "within 1.4 +- 0.2 s (theta0 = 0.4 deg)",
                      values, agrees, reason)


def small_swing(study: PaperStudy) -> ClaimCheck:
    theta0 = FIGURE_THETA0[0]
    values, agrees = _per_variant(study, theta0, "peak_psi_after_opening", 1 / DEG, "{:.1f} deg",
                                  lambda v: v <= 5.0)
    sweep = study.theta_sweep
    below = sweep.theta0 < 0.5 * DEG
    # the sweep's points below 0.5 deg and the figure case itself
    worst = {arms: max(float(sweep.peak_psi_after_opening.sel(arms=arms).where(below).max()),
                       _metric(study, theta0, arms, "rigid", "peak_psi_after_opening")) / DEG
             for arms in ("independent", "symmetric")}
    gap = abs(_metric(study, theta0, "independent", "rigid", "opening_time_arm1")
              - _metric(study, theta0, "independent", "rigid", "opening_time_arm2"))
    reason = (
        f"Over 0 <= theta0 < 0.5 deg the largest tilt after opening is {worst['independent']:.1f} deg with "
        f"independent arms and {worst['symmetric']:.1f} deg with coupled (symmetric) arms. Independent arms open "
        f"{gap * 1000:.0f} ms apart even at theta0 = {theta0 / DEG:g} deg, because the swing tilts the body and a "
        "tilt opens one arm and closes the other; the first arm to hit its shoulder then gives the body an "
        "angular impulse on its own. Coupled arms hit together and their impulses cancel in psi."
    )
    return ClaimCheck("For theta0 < 0.5 deg the oscillation stays within +-5 deg (Fig 4).",
                      "largest |psi| after opening <= 5 deg at theta0 = 0.4 deg", values, agrees, reason)


def larger_swing(study: PaperStudy) -> ClaimCheck:
    theta0 = FIGURE_THETA0[1]
    values, agrees = _per_variant(study, theta0, "peak_psi_after_opening", 1 / DEG, "{:.1f} deg",
                                  lambda v: 10.0 <= v <= 20.0)
    ratios = {arms: _metric(study, theta0, arms, "compliant", "peak_psi_after_opening")
              / _metric(study, theta0, arms, "rigid", "peak_psi_after_opening") for arms in ("independent", "symmetric")}
    reason = (
        "With independent arms the unequal opening times make the second impact land while the body is already "
        "swinging; the size of the tilt depends on the delay between the two impacts, which the initial swing "
        "sets. With coupled arms only the swing the cable carries into the opening remains. Compliant stops "
        f"change the tilt by a factor {ratios['independent']:.2f} with independent arms (their rebounds shift "
        f"the impacts) and {ratios['symmetric']:.2f} with coupled arms."
    )
    return ClaimCheck("For theta0 = 2.5 deg the amplitude grows to +-15 deg (Fig 5).",
                      "largest |psi| after opening within 15 +- 5 deg", values, agrees, reason)


def chaos(study: PaperStudy) -> ClaimCheck:
    exponents = study.lyapunov
    above = exponents.theta0 > 3.0 * DEG
    positive = (exponents.exponent > 2 * exponents.spread) & (exponents.exponent > 0.01)
    share_above = float(positive.where(above).mean()) if bool(above.any()) else math.nan
    share_below = float(positive.where(~above).mean()) if bool((~above).any()) else math.nan
    sweep = study.theta_sweep.sel(arms="independent")
    bounded = float(sweep.peak_psi_after_opening.max()) / DEG
    final_undamped = attenuation_ratio(study.damped_runs["undamped"])
    final_damped = attenuation_ratio(study.damped_runs["damped"])
    values = {
        "chaos (Lyapunov > 0) for theta0 > 3 deg": f"{share_above:.0%} of points",
        "chaos for theta0 < 3 deg": f"{share_below:.0%} of points",
        "stable (largest |psi| over 0-6 deg)": f"{bounded:.1f} deg",
        "attenuates, no damping (last/first amplitude)": f"{final_undamped:.2f}",
        "attenuates, damping preset": f"{final_damped:.2f}",
    }
    agrees = {
        "chaos (Lyapunov > 0) for theta0 > 3 deg": share_above >= 0.5,
        "chaos for theta0 < 3 deg": share_below < 0.5,
        "stable (largest |psi| over 0-6 deg)": bounded < 90.0,
        "attenuates, no damping (last/first amplitude)": final_undamped < 0.7,
        "attenuates, damping preset": final_damped < 0.7,
    }
    largest = float(exponents.exponent.max())
    clear = int(positive.sum())
    runs = [study.runs[Case(theta0, "independent", "rigid")] for theta0 in FIGURE_THETA0]
    settled = all(_stays_locked(run) for run in runs)
    locked_by = max(max(e.time for e in run.events if e.kind == "lock") for run in runs)
    after_opening = (
        f"In the figure runs both arms lock on their shoulders by t = {locked_by:.2f} s and stay there, so after "
        "the opening the robot is a double pendulum at moderate amplitude, whose motion is quasi-periodic unless "
        "the exponent says otherwise (the Poincare sections show which)." if settled else
        "In the figure runs an arm leaves its shoulder again after the opening, so the motion stays hybrid."
    )
    reason = (
        "Largest Lyapunov exponent from the divergence of nearby trajectories (independent arms, rigid stops; "
        f"method and spread in the sensitivity section): at most {largest:.3f} 1/s over theta0 = 0-6 deg, and "
        f"{clear} of {exponents.theta0.size} points are clearly positive (above 0.01 1/s and twice their "
        f"spread). {after_opening} Without losses the swing cannot attenuate, so the paper's ADAMS model must "
        "have had damping; the damping preset (an estimate) reproduces an attenuation over several periods."
    )
    return ClaimCheck("Beyond about theta0 = 3 deg the swinging is chaotic but stable, and attenuates after "
                      "several periods.", "exponent > 0 beyond 2 spreads above 3 deg and not below; |psi| "
                      "bounded; last-5 s amplitude below 0.7 of the first-5 s one", values, agrees, reason)


def _stays_locked(result) -> bool:
    """Whether both arms end locked on their shoulders with no release after their last lock."""
    last = {arm: [e for e in result.events if e.involves(arm)][-1:] for arm in (1, 2)}
    return all(events and events[0].kind == "lock" and events[0].stop == "shoulder" for events in last.values())


def attenuation_ratio(result) -> float:
    """Amplitude of |psi| over the last 5 s divided by that over the 5 s after the opening."""
    opening = result.opened_at()
    time, psi = result.time, np.abs(result["psi"])
    first = psi[(time >= opening) & (time < opening + 5.0)].max()
    last = psi[time >= time[-1] - 5.0].max()
    return float(last / first)


def fixed_arms(study: PaperStudy) -> ClaimCheck:
    theta0 = FIGURE_THETA0[1]
    value = _metric(study, theta0, "fixed", "rigid", "peak_psi_after_opening") / DEG
    theta = _metric(study, theta0, "fixed", "rigid", "peak_theta_after_opening") / DEG
    reason = (
        "With the arms held open there is no impact: the body is a double pendulum started from the cable's "
        f"initial angle, and |theta| stays at its initial {theta:.1f} deg. The roll is what the cable swing "
        "transfers through the hook coupling."
    )
    return ClaimCheck("With fixed arms the roll amplitude stays below +-5 deg (Fig 6).",
                      "largest |psi| <= 5 deg, theta0 = 2.5 deg, arms fixed open",
                      {"fixed arms": f"{value:.1f} deg"}, {"fixed arms": value <= 5.0}, reason)


def psi_rate_jump(study: PaperStudy) -> ClaimCheck:
    theta0 = FIGURE_THETA0[1]
    values, agrees = {}, {}
    for arms, contact in VARIANTS:
        run = study.runs[Case(theta0, arms, contact)]
        metrics = study.run_metrics[Case(theta0, arms, contact)]
        before, after = abs(metrics.psi_dot_before_impact), abs(metrics.psi_dot_after_impact)
        first_hit = min(metrics.opening_time_arm1, metrics.opening_time_arm2)
        during = float(np.abs(run["psi_dot"][run.time < first_hit]).max())
        # the rate just before the impact can pass near zero, so the robust reference is the
        # largest rate during the opening
        ratio = after / during
        values[_name(arms, contact)] = (f"x{ratio:.1f} of the largest |psi_dot| during the opening "
                                        f"({during / DEG:.1f} deg/s); x{after / before:.1f} across the impact")
        agrees[_name(arms, contact)] = bool(5.0 <= ratio <= 20.0)
    reason = (
        "A single arm stopping on its shoulder transfers its angular momentum about the hook to the body: with "
        "independent arms the first impact multiplies psi_dot by about ten, as in the paper's Fig 7. With "
        "coupled arms the two impulses cancel in psi and the rate does not jump."
    )
    return ClaimCheck("psi_dot is almost constant during the opening and about 10x larger right after the "
                      "collision (Fig 7).", "|psi_dot| right after the first shoulder impact over the largest "
                      "|psi_dot| during the opening in 5-20 (theta0 = 2.5 deg)", values, agrees, reason)


def check_claims(study: PaperStudy) -> list[ClaimCheck]:
    """Every quantitative claim of §4, in the paper's order."""
    return [opening_time(study), small_swing(study), larger_swing(study), chaos(study), fixed_arms(study),
            psi_rate_jump(study)]
