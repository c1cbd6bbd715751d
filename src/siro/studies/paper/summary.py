"""The answer first: the report's opening summary, computed from the study's numbers.

:func:`summary_numbers` reads every number the summary states from a
:class:`~siro.studies.paper.study.PaperStudy` into a :class:`SummaryNumbers`;
:func:`summary_sentences` turns those into the sentences and adds no number of its
own, so that a test can hand it other numbers and read other words. A swing is safe
as :func:`~siro.studies.paper.study.is_safe` says: the tilt after the opening below the
limit and no wall contact, in the silo.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from siro.studies.paper.study import (
    ARM_MODES,
    DEG,
    MAP_AXES,
    PaperStudy,
    design_unit,
    is_safe,
    safe_range,
    silo_words,
)


@dataclass(frozen=True)
class ArmVerdict:
    """What the theta0 sweep in the silo says about one arm mode (angles in rad, speeds in m/s).

    Attributes
    ----------
    safe_up_to : float
        The largest theta0 of the safe range that starts at the smallest one (NaN: not
        even that is safe).
    first_unsafe : float
        The theta0 that ends the safe range (inf: every theta0 of the sweep is safe).
    tilt_from, tilt_there : float
        The first theta0 whose largest tilt after the opening reaches the limit (inf:
        none) and that tilt (NaN: none).
    largest_tilt, largest_tilt_at : float
        The largest tilt after the opening over the sweep and its theta0.
    wall_from : float
        The first theta0 whose run touches the wall (inf: none).
    fastest_impact, fastest_impact_at : float
        The largest speed into the wall over the sweep and its theta0 (NaN: no contact).
    starts_in_wall_from : float
        The first theta0 at which a point of the robot starts beyond a wall line, so
        that the run cannot start (inf: none; only arms held open reach that far).
    failed : int
        Runs the engine could not finish, besides those that start in the wall; they
        count as unsafe.
    """

    safe_up_to: float
    first_unsafe: float
    tilt_from: float
    tilt_there: float
    largest_tilt: float
    largest_tilt_at: float
    wall_from: float
    fastest_impact: float
    fastest_impact_at: float
    starts_in_wall_from: float
    failed: int


@dataclass(frozen=True)
class Lever:
    """One design parameter of the maps and how far it moves the safe range (independent arms).

    Attributes
    ----------
    key, label, unit : str
        The robot key, its name in words and its unit in the robot file (``""``: a ratio).
    own, best : float
        The robot's value and the value of the map that gives the widest safe range
        (the nearest to the robot's of equally good ones), robot file units.
    safe_now, safe_best : float
        The largest safe theta0 at those two values, rad (NaN: none).
    """

    key: str
    label: str
    unit: str
    own: float
    best: float
    safe_now: float
    safe_best: float

    @property
    def gain(self) -> float:
        """How much wider the safe range gets at the best value, rad (0 when the robot's is the best)."""
        return _or_below(self.safe_best) - _or_below(self.safe_now)


@dataclass(frozen=True)
class SummaryNumbers:
    """Every number of the summary (SI, angles in rad).

    Attributes
    ----------
    cable_length : float
        m.
    silo : str
        The silo in words (:func:`~siro.studies.paper.study.silo_words`).
    tilt_limit : float
    theta0_low, theta0_high, theta0_step : float
        The range of the theta0 sweep and its spacing.
    arms : dict of str to ArmVerdict
        Each arm mode of :data:`~siro.studies.paper.study.ARM_MODES`.
    levers : tuple of Lever
        The maps' parameters, the one that widens the safe range most first.
    map_step : float
        The spacing of the maps' theta0 grid.
    arm_mass : float
        One arm, kg.
    fold_angle, stop_angle : float
        Each arm's inner and outer stop.
    """

    cable_length: float
    silo: str
    tilt_limit: float
    theta0_low: float
    theta0_high: float
    theta0_step: float
    arms: dict[str, ArmVerdict]
    levers: tuple[Lever, ...]
    map_step: float
    arm_mass: float
    fold_angle: float
    stop_angle: float


def _or_below(angle: float) -> float:
    """A largest safe theta0 for ranking: "none" (NaN) below every angle."""
    return angle if math.isfinite(angle) else -1.0


def _first(theta0: np.ndarray, where: np.ndarray) -> int | None:
    """The index of the smallest theta0 where ``where`` holds (theta0 ascending), None if nowhere."""
    found = np.flatnonzero(where)
    return int(found[0]) if found.size else None


def _verdict(study: PaperStudy, arms: str) -> ArmVerdict:
    sweep = study.theta_sweep.sel(arms=arms).sortby("theta0")
    theta0, limit = sweep.theta0.values, study.settings.tilt_limit
    tilt, speed = sweep.peak_psi_after_opening.values, sweep.peak_wall_impact_speed.values
    touches = sweep.wall_contacts.values > 0
    starts_in_wall = study.start_clearance.sel(arms=arms).sortby("theta0").values < 0.0
    safe_up_to, first_unsafe = safe_range(theta0, is_safe(sweep, limit).values)
    tilt_index = _first(theta0, tilt >= limit)
    wall_index, start_index = _first(theta0, touches), _first(theta0, starts_in_wall)
    largest = int(np.nanargmax(tilt)) if np.isfinite(tilt).any() else None
    fastest = int(np.nanargmax(np.where(touches, speed, np.nan))) if touches.any() else None
    failed = int(((sweep.error.values != "") & ~starts_in_wall).sum())

    def at(index: int | None, values: np.ndarray, none: float) -> float:
        return none if index is None else float(values[index])

    return ArmVerdict(
        safe_up_to=safe_up_to, first_unsafe=first_unsafe, tilt_from=at(tilt_index, theta0, math.inf),
        tilt_there=at(tilt_index, tilt, math.nan), largest_tilt=at(largest, tilt, math.nan),
        largest_tilt_at=at(largest, theta0, math.nan), wall_from=at(wall_index, theta0, math.inf),
        fastest_impact=at(fastest, speed, math.nan), fastest_impact_at=at(fastest, theta0, math.nan),
        starts_in_wall_from=at(start_index, theta0, math.inf), failed=failed)


def _lever(study: PaperStudy, key: str) -> Lever:
    data = study.maps[key]
    section, _, name = key.rpartition(".")
    own = float(study.robot.to_dict()[section][name])
    values = data[key].values
    largest = np.array([safe_range(data.theta0.values, is_safe(data.sel({key: value}), study.settings.tilt_limit)
                                   .values)[0] for value in values])
    ranked = np.array([_or_below(angle) for angle in largest])
    # the widest safe range; of equally wide ones, the smallest change from the robot's value
    best = min(np.flatnonzero(ranked == ranked.max()), key=lambda index: abs(values[index] - own))
    own_index = int(np.flatnonzero(values == own)[0])  # the map's grid holds the robot's own value
    return Lever(key=key, label=MAP_AXES[key][0], unit=design_unit(key), own=own, best=float(values[best]),
                 safe_now=float(largest[own_index]), safe_best=float(largest[best]))


def summary_numbers(study: PaperStudy) -> SummaryNumbers:
    """Read every number the summary states from the study."""
    robot, theta0 = study.robot, np.sort(study.theta_sweep.theta0.values)
    levers = sorted((_lever(study, key) for key in MAP_AXES), key=lambda lever: -lever.gain)
    return SummaryNumbers(
        cable_length=robot.cable.length, silo=silo_words(study.silo), tilt_limit=study.settings.tilt_limit,
        theta0_low=float(theta0[0]), theta0_high=float(theta0[-1]), theta0_step=float(np.diff(theta0).min()),
        arms={arms: _verdict(study, arms) for arms in ARM_MODES}, levers=tuple(levers),
        map_step=float(np.diff(np.sort(next(iter(study.maps.values())).theta0.values)).min()),
        arm_mass=robot.arms.mass, fold_angle=robot.arms.fold_angle, stop_angle=robot.arms.stop_angle)


def _deg(angle: float) -> str:
    return f"{angle / DEG:.2f} deg"


def _value(value: float, unit: str) -> str:
    return f"{value:.3g} {unit}" if unit else f"{value:.3g}"


def _arm_sentence(arms: str, verdict: ArmVerdict, numbers: SummaryNumbers) -> str:
    """``"Independent arms: safe up to theta0 = 0.20 deg; from 0.25 deg the tilt ..."``."""
    if math.isnan(verdict.safe_up_to):
        safe = f"not safe even at theta0 = {_deg(numbers.theta0_low)}"
    elif math.isinf(verdict.first_unsafe):
        safe = f"safe over the whole sweep, up to theta0 = {_deg(numbers.theta0_high)}"
    else:
        safe = f"safe up to theta0 = {_deg(verdict.safe_up_to)}"
    # what goes wrong, each from where it starts, in the order it starts
    wrong: list[tuple[float, str]] = []
    if math.isfinite(verdict.tilt_from):
        wrong.append((verdict.tilt_from, f"from theta0 = {_deg(verdict.tilt_from)} the tilt after the opening "
                      f"reaches {numbers.tilt_limit / DEG:g} deg ({verdict.tilt_there / DEG:.1f} deg there, up to "
                      f"{verdict.largest_tilt / DEG:.1f} deg at theta0 = {_deg(verdict.largest_tilt_at)})"))
    if math.isfinite(verdict.wall_from):
        wrong.append((verdict.wall_from, f"from theta0 = {_deg(verdict.wall_from)} the robot hits the wall, at up "
                      f"to {verdict.fastest_impact:.2f} m/s (theta0 = {_deg(verdict.fastest_impact_at)})"))
    if math.isfinite(verdict.starts_in_wall_from):
        wrong.append((verdict.starts_in_wall_from, f"from theta0 = {_deg(verdict.starts_in_wall_from)} the arms, "
                      "held open, start in the wall"))
    if verdict.failed:
        wrong.append((math.inf, f"{verdict.failed} run(s) of the sweep failed in the engine and count as unsafe"))
    wrong.sort(key=lambda item: item[0])
    described = " (the robot as described)" if arms == "independent" else ""
    return (f"{arms.capitalize()} arms{described}: {safe}" + ("; " + "; ".join(text for _, text in wrong)
                                                              if wrong else "") + ".")


def _largest_effect(numbers: SummaryNumbers) -> str:
    verdicts = {arms: v for arms, v in numbers.arms.items() if math.isfinite(v.largest_tilt)}
    if not verdicts:
        return "No run of the sweep finished, so no effect can be named."
    worst = max(verdicts, key=lambda arms: verdicts[arms].largest_tilt)
    others = " and ".join(f"{verdicts[arms].largest_tilt / DEG:.1f} deg with {arms} arms"
                          for arms in verdicts if arms != worst)
    sentence = (f"The largest effect found: {worst} arms tilt the body up to "
                f"{verdicts[worst].largest_tilt / DEG:.1f} deg after the opening (theta0 = "
                f"{_deg(verdicts[worst].largest_tilt_at)})" + (f", against at most {others}" if others else ""))
    if worst == "independent":
        sentence += ("; separate arms open at different times, and the first to hit its shoulder kicks the body "
                     "on its own")
    return sentence + "."


def _levers(numbers: SummaryNumbers) -> str:
    helping = [lever for lever in numbers.levers if lever.gain > 0]
    resolution = f"at the maps' spacing of {numbers.map_step / DEG:.2f} deg in theta0"
    if not helping:
        return (f"What to change: no single parameter of the maps ({', '.join(l.label for l in numbers.levers)}) "
                f"widens the safe range of independent arms within its range ({resolution}).")
    first, *rest = helping
    words = [f"the {first.label} moves the safe range of independent arms most: {_value(first.best, first.unit)} "
             f"instead of {_value(first.own, first.unit)} makes it safe up to theta0 = {_deg(first.safe_best)} "
             f"(now {_deg(first.safe_now) if math.isfinite(first.safe_now) else 'none'}, {resolution})"]
    words += [f"then the {lever.label}: {_value(lever.best, lever.unit)} gives theta0 = {_deg(lever.safe_best)}"
              for lever in rest]
    still = [lever.label for lever in numbers.levers if lever.gain <= 0]
    if still:
        words.append(f"the {' and the '.join(still)} do{'es' if len(still) == 1 else ''} not widen it")
    return "What to change: " + "; ".join(words) + "."


def _arm_mode_sentence(numbers: SummaryNumbers) -> str:
    sentence = (f"The robot file gives each arm its own hinge, mass ({numbers.arm_mass:g} kg) and stops "
                f"({numbers.fold_angle / DEG:g} and {numbers.stop_angle / DEG:g} deg) and nothing that couples "
                "them: it describes independent arms, the physical mode and the result to trust. Symmetric arms "
                "(alpha1 = alpha2) and fixed arms are the paper's simplifications")
    independent, symmetric = numbers.arms["independent"], numbers.arms["symmetric"]
    if independent.largest_tilt > symmetric.largest_tilt:
        sentence += (": coupled arms reach their shoulders together, so their impacts cancel in the tilt and "
                     "they understate it")
    return sentence + "."


def summary_sentences(numbers: SummaryNumbers) -> tuple[str, ...]:
    """The summary, one sentence (or short paragraph) per point, from ``numbers`` alone."""
    frame = (f"For this robot ({numbers.cable_length:g} m cable) in {numbers.silo}, an initial swing is safe when "
             f"the tilt after the opening stays below {numbers.tilt_limit / DEG:g} deg and no point of the robot "
             f"touches the wall (theta0 from {_deg(numbers.theta0_low)} to {_deg(numbers.theta0_high)} in steps of "
             f"{_deg(numbers.theta0_step)}, psi0 = 0):")
    return (frame, *(_arm_sentence(arms, numbers.arms[arms], numbers) for arms in numbers.arms),
            _largest_effect(numbers), _levers(numbers), _arm_mode_sentence(numbers))
