"""The crawling gait of the paper's Fig. 2 as a timed state machine with quasi-static forces.

Two platforms, each with its cable: the suspension cable holds the top platform
from the support unit; the crawling cable hangs the bottom platform from the top
one. At a stop (position K) both platforms grip the wall a step apart and both
cables are slack. One step down moves the bottom platform first, then the top one;
a step up moves the top one first. Each platform's move is five phases:

1. ``load``: its cable takes the platform's weight from the grip;
2. ``retract``: the ball screws pull the pads back from the wall;
3. ``move``: the cable is paid out (down) or pulled in (up) by the step;
4. ``extend``: the pads are pushed back onto the wall with the set push force;
5. ``unload``: the cable hands the weight back to the grip and goes slack.

Quasi-statically, with ``lambda_s`` and ``lambda_c`` the share of its platform's
load each cable carries (0 slack, 1 all of it) and ``W_t``, ``W_b`` the platforms'
weights::

    T_c = lambda_c W_b                 (the crawling cable pulls the bottom up, the top down)
    T_s = lambda_s (W_t + T_c)
    grip load: bottom W_b - T_c,  top W_t + T_c - T_s

so while the bottom platform moves, the top one's grip holds the whole robot.
Every quantity is linear in time within a phase. At every sample the invariants
are checked and any violation recorded (:data:`INVARIANTS`).
"""

from __future__ import annotations

import dataclasses
import itertools
import math
from dataclasses import dataclass

import numpy as np

from siro.description.silo import Silo
from siro.studies.operation.holding import (
    arm_extension,
    contact_angle,
    holding_capacity,
)
from siro.studies.operation.layout import Layout

#: The platforms, in the order of every (n, 2) array; each is held by one cable.
PLATFORMS: tuple[str, str] = ("top", "bottom")
CABLES: dict[str, str] = {"top": "suspension", "bottom": "crawling"}
ACTIONS: tuple[str, ...] = ("load", "unload", "retract", "extend", "move", "clean")

#: What is checked at every sample, and what it means.
INVARIANTS: dict[str, str] = {
    "holding": "at least one platform grips hard enough to hold the whole robot with the safety factor",
    "carried": "each platform's load not on its cable is within its grip's capacity with the safety factor",
    "tension": "cable tensions are non-negative",
    "stroke": "no ball screw is extended below 0 or beyond its stroke",
    "step": "the platforms are never closer than the step and exactly the step apart at a stop; "
            "no move is longer than the step",
    "released": "a platform moves only with its pads released",
}

#: Samples per phase, both ends included.
_SAMPLES = 5
#: Tolerance of the checks, in the units of each quantity (N, m).
_TOLERANCE = 1e-9


@dataclass(frozen=True)
class Phase:
    """One phase of the gait.

    Attributes
    ----------
    action : str
        One of :data:`ACTIONS`.
    platform : str
        ``"top"`` or ``"bottom"``; ``"both"`` for ``clean``.
    duration : float
        s.
    distance : float
        For ``move``: the platform's displacement, m, up positive.
    """

    action: str
    platform: str
    duration: float
    distance: float = 0.0

    def describe(self) -> str:
        """The phase in words, e.g. ``"pay out the crawling cable 2.5 m (bottom platform down)"``."""
        if self.action == "clean":
            return "clean: the tool turns, both platforms grip"
        cable = CABLES[self.platform]
        return {
            "load": f"pull the {cable} cable: it takes the {self.platform} platform's weight",
            "unload": f"release the {cable} cable: the {self.platform} platform's grip takes the weight",
            "retract": f"retract the {self.platform} platform's arms from the wall",
            "extend": f"extend the {self.platform} platform's arms onto the wall",
            "move": (f"{'pull in' if self.distance > 0 else 'pay out'} the {cable} cable "
                     f"{abs(self.distance):.3g} m ({self.platform} platform {'up' if self.distance > 0 else 'down'})"),
        }[self.action]


@dataclass(frozen=True)
class Violation:
    """An invariant broken during a phase: the worst sample of it.

    Attributes
    ----------
    time : float
        s.
    phase : int
        Index of the phase in the timeline.
    invariant : str
        A key of :data:`INVARIANTS`.
    detail : str
        What was found, with numbers.
    """

    time: float
    phase: int
    invariant: str
    detail: str


@dataclass(frozen=True)
class Timeline:
    """A simulated gait: the phases and the state at every sample.

    Arrays of shape ``(m, 2)`` hold the top platform in column 0 and the bottom one
    in column 1 (cables: suspension, crawling).

    Attributes
    ----------
    phases : tuple of Phase
    start : ndarray, shape (p,)
        Start time of each phase, s.
    time : ndarray, shape (m,)
        s.
    phase_index : ndarray of int, shape (m,)
        The phase of each sample.
    height : ndarray
        Height of each platform's hinges, m.
    extension : ndarray
        Ball screw extension of each platform's arms, m.
    push_force : ndarray
        Axial force of each platform's ball screws, N per arm.
    tension : ndarray
        Suspension and crawling cable tensions, N.
    grip_load : ndarray
        Weight each platform's grip carries (total over its pads), N.
    capacity : ndarray
        Weight each platform's grip could hold with the safety factor, N.
    weight : float
        The whole robot's weight, N.
    violations : tuple of Violation
    """

    phases: tuple[Phase, ...]
    start: np.ndarray
    time: np.ndarray
    phase_index: np.ndarray
    height: np.ndarray
    extension: np.ndarray
    push_force: np.ndarray
    tension: np.ndarray
    grip_load: np.ndarray
    capacity: np.ndarray
    weight: float
    violations: tuple[Violation, ...]

    @property
    def duration(self) -> float:
        """s."""
        return float(self.time[-1]) if self.time.size else 0.0

    @property
    def holding_reserve(self) -> float:
        """Smallest margin over the run of the best grip's capacity over the robot's weight, N."""
        return float(np.min(self.capacity.max(axis=1) - self.weight))

    def positions(self) -> list[int]:
        """Samples at phase boundaries where both platforms grip with both cables slack.

        These are the positions K, K+1, K+2, ... of the paper's Fig. 2 (each
        listed once, however long the robot stays there).
        """
        last = np.flatnonzero(np.diff(self.phase_index, append=self.phase_index[-1] + 1))
        boundaries = np.concatenate([[0], last])
        resting = (self.push_force[boundaries] > 0.0).all(axis=1) & (self.tension[boundaries] <= _TOLERANCE).all(axis=1)
        found: list[int] = []
        for sample in boundaries[resting]:
            if not found or not np.allclose(self.height[sample], self.height[found[-1]]):
                found.append(int(sample))
        return found

    def to_records(self) -> list[dict[str, object]]:
        """The phase sequence with times, for the plan file."""
        return [{"index": i, "start": float(t), "duration": phase.duration, "action": phase.action,
                 "platform": phase.platform, "distance": phase.distance, "description": phase.describe()}
                for i, (phase, t) in enumerate(zip(self.phases, self.start))]


@dataclass(frozen=True)
class Gait:
    """The numbers the gait runs on, from the robot, the silo and the safety factor.

    Attributes
    ----------
    top_weight, bottom_weight : float
        N.
    push_force : float
        The force the ball screws press the pads with, N per arm: the largest they
        produce, so that a gripping platform holds all it can.
    grip_extension, released_extension : float
        Ball screw extension with the pad on the wall and pulled back, m.
    stroke : float
        m.
    friction, contact_angle, safety : float
        Pad-wall friction coefficient, arm angle at the wall (rad), safety factor.
    arm_count : int
    step : float
        The crawling step, m.
    suspension_speed, crawling_speed, screw_speed : float
        m/s.
    load_transfer_time, dwell : float
        Time of a load or unload phase and of a clean phase, s.
    """

    top_weight: float
    bottom_weight: float
    push_force: float
    grip_extension: float
    released_extension: float
    stroke: float
    friction: float
    contact_angle: float
    safety: float
    arm_count: int
    step: float
    suspension_speed: float
    crawling_speed: float
    screw_speed: float
    load_transfer_time: float
    dwell: float

    @property
    def weight(self) -> float:
        """The whole robot's weight, N."""
        return self.top_weight + self.bottom_weight

    def platform_move(self, platform: str, distance: float) -> list[Phase]:
        """The five phases that move one platform by ``distance`` (m, up positive)."""
        speed = self.suspension_speed if platform == "top" else self.crawling_speed
        screw = (self.grip_extension - self.released_extension) / self.screw_speed
        return [Phase("load", platform, self.load_transfer_time), Phase("retract", platform, screw),
                Phase("move", platform, abs(distance) / speed, distance), Phase("extend", platform, screw),
                Phase("unload", platform, self.load_transfer_time)]

    def cycle(self, distance: float) -> list[Phase]:
        """One crawling cycle from a stop to the next, ``distance`` m up (negative: down).

        Going down the bottom platform leads, going up the top one, so that the
        platforms never come closer than the step.
        """
        order = ("bottom", "top") if distance < 0 else ("top", "bottom")
        return [phase for platform in order for phase in self.platform_move(platform, distance)]

    def clean(self) -> Phase:
        """The stop at which the tool cleans."""
        return Phase("clean", "both", self.dwell)

    def travel(self, stops: list[float], *, clean: bool) -> list[Phase]:
        """Cycles through ``stops`` (top platform heights, m) in order, cleaning at each if asked.

        The first stop is where the robot already is; a stop farther than a step
        from the previous one is reached in full steps and one shorter step.
        """
        phases: list[Phase] = [self.clean()] if clean and stops else []
        for here, there in itertools.pairwise(stops):
            remaining = there - here
            while abs(remaining) > _TOLERANCE:
                move = math.copysign(min(abs(remaining), self.step), remaining)
                phases += self.cycle(move)
                remaining -= move
            if clean:
                phases.append(self.clean())
        return phases

    def simulate(self, phases: list[Phase], top_height: float, bottom_height: float | None = None) -> Timeline:
        """Run ``phases`` from a stop with both platforms gripping and both cables slack.

        Parameters
        ----------
        phases : list of Phase
        top_height : float
            Height of the top platform's hinges at the start, m.
        bottom_height : float, optional
            The bottom platform's; a step below the top one by default.

        Returns
        -------
        Timeline
            With every violation of :data:`INVARIANTS` found.

        Raises
        ------
        ValueError
            If ``phases`` is empty.
        """
        if not phases:
            raise ValueError("phases = []: a gait needs at least one phase")
        state = {
            "height": np.array([top_height, top_height - self.step if bottom_height is None else bottom_height]),
            "extension": np.full(2, self.grip_extension),
            "push_force": np.full(2, self.push_force),
            "share": np.zeros(2),
        }
        samples: dict[str, list[np.ndarray]] = {name: [] for name in state}
        times, starts = [], []
        clock = 0.0
        fraction = np.linspace(0.0, 1.0, _SAMPLES)
        for phase in phases:
            end = self._apply(phase, state)
            for name, value in state.items():
                samples[name].append(value + fraction[:, None] * (end[name] - value))
            times.append(clock + fraction * phase.duration)
            starts.append(clock)
            clock += phase.duration
            state = end
        stack = {name: np.concatenate(parts) for name, parts in samples.items()}
        crawling = stack["share"][:, 1] * self.bottom_weight
        suspension = stack["share"][:, 0] * (self.top_weight + crawling)
        timeline = Timeline(
            phases=tuple(phases), start=np.array(starts), time=np.concatenate(times),
            phase_index=np.repeat(np.arange(len(phases)), _SAMPLES), height=stack["height"],
            extension=stack["extension"], push_force=stack["push_force"],
            tension=np.column_stack([suspension, crawling]),
            grip_load=np.column_stack([self.top_weight + crawling - suspension, self.bottom_weight - crawling]),
            capacity=holding_capacity(stack["push_force"], self.friction, self.contact_angle, self.safety,
                                      self.arm_count),
            weight=self.weight, violations=())
        return _with_violations(timeline, self)

    def _apply(self, phase: Phase, state: dict[str, np.ndarray]) -> dict[str, np.ndarray]:
        """The state at the end of ``phase``."""
        end = {name: value.copy() for name, value in state.items()}
        if phase.action == "clean":
            return end
        column = PLATFORMS.index(phase.platform)
        if phase.action in ("load", "unload"):
            end["share"][column] = 1.0 if phase.action == "load" else 0.0
        elif phase.action == "retract":
            end["extension"][column], end["push_force"][column] = self.released_extension, 0.0
        elif phase.action == "extend":
            end["extension"][column], end["push_force"][column] = self.grip_extension, self.push_force
        else:
            end["height"][column] += phase.distance
        return end


def _with_violations(timeline: Timeline, gait: Gait) -> Timeline:
    """Check every invariant at every sample; keep the worst sample of each per phase."""
    t = timeline
    phase_of = t.phase_index
    rows = np.arange(phase_of.size)
    action = np.array([p.action for p in t.phases])[phase_of]
    distance = np.array([p.distance for p in t.phases])[phase_of]
    mover = np.array([PLATFORMS.index(p.platform) if p.action == "move" else 0 for p in t.phases])[phase_of]
    apart = t.height[:, 0] - t.height[:, 1]
    at_stop = np.where(action == "clean", np.abs(apart - gait.step), 0.0)
    # each check: (invariant, badness per sample, > 0 where broken; the sample in words)
    checks = [
        ("holding", t.weight - t.capacity.max(axis=1),
         lambda i: f"the best grip holds {t.capacity[i].max():.0f} N of the robot's {t.weight:.0f} N"),
        ("carried", np.max(np.abs(t.grip_load) - t.capacity, axis=1),
         lambda i: "grip loads " + ", ".join(f"{name} {t.grip_load[i, k]:.0f} N (capacity {t.capacity[i, k]:.0f} N)"
                                              for k, name in enumerate(PLATFORMS))),
        ("tension", -t.tension.min(axis=1),
         lambda i: f"tensions: suspension {t.tension[i, 0]:.0f} N, crawling {t.tension[i, 1]:.0f} N"),
        ("stroke", np.maximum(-t.extension, t.extension - gait.stroke).max(axis=1),
         lambda i: f"extensions {t.extension[i, 0]:.3f} m and {t.extension[i, 1]:.3f} m, "
                   f"stroke {gait.stroke:.3f} m"),
        ("step", np.maximum.reduce([at_stop, np.abs(distance) - gait.step, gait.step - apart]),
         lambda i: f"platforms {apart[i]:.3f} m apart, move {distance[i]:.3f} m, step {gait.step:.3f} m"),
        ("released", np.where(action == "move", t.push_force[rows, mover], 0.0),
         lambda i: f"the {PLATFORMS[mover[i]]} platform moves with {t.push_force[i, mover[i]]:.0f} N "
                   "on each pad"),
    ]
    violations = []
    for invariant, badness, say in checks:
        broken = badness > _TOLERANCE
        for phase in np.unique(phase_of[broken]):
            in_phase = np.flatnonzero(broken & (phase_of == phase))
            worst = int(in_phase[np.argmax(badness[in_phase])])
            violations.append(Violation(float(t.time[worst]), int(phase), invariant, say(worst)))
    violations.sort(key=lambda v: (v.time, v.invariant))
    return dataclasses.replace(t, violations=tuple(violations))


def gait_of(layout: Layout, silo: Silo, safety: float) -> Gait:
    """The gait of ``layout`` in ``silo``, its grips checked against ``safety``.

    Parameters
    ----------
    layout : Layout
    silo : Silo
    safety : float
        Safety factor on friction.

    Returns
    -------
    Gait
    """
    op = layout.operation
    alpha = contact_angle(layout, silo.radius)
    grip = float(arm_extension(layout, silo.radius, alpha))
    g = layout.gravity
    return Gait(
        top_weight=layout.top_mass * g, bottom_weight=layout.bottom_mass * g,
        push_force=op.max_push_force, grip_extension=grip,
        # a pad cannot be pulled back beyond the fully retracted screw
        released_extension=max(grip - op.grip_clearance, min(grip, 0.0)), stroke=op.stroke,
        friction=silo.cylinder.wall_friction, contact_angle=alpha, safety=safety, arm_count=layout.arm_count,
        step=layout.step, suspension_speed=op.suspension_speed, crawling_speed=op.crawling_speed,
        screw_speed=op.screw_speed, load_transfer_time=op.load_transfer_time,
        dwell=op.tool_turns * op.tool_period,
    )
