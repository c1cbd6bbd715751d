"""What one controlled run says: the swing, the actuators against their limits, the energy.

:data:`CONTROL_METRICS` declares every metric once (name, unit, meaning);
:func:`control_metrics` computes them from a :class:`~siro.simulation.SimulationResult`
(the passive run too: its actuators are idle). :data:`LIMITS` pairs each actuator metric
with the robot's limit it is judged against, and :func:`exceeded` lists the ones passed.

The actuators' inputs are held between the controller's ticks (zero-order hold), so a
hinge's work over a sampling interval that no tick splits is exactly
``tau * (alpha(t + dt) - alpha(t))``: the work is summed that way, which makes the energy
balance of a run close to the integrator's tolerance (tests/studies/control). The
trolley's force on the hanging point is the actuated model's reaction on ``x_p``
(:func:`siro.model.actuation.accelerations`, the robot's coordinates free and the arms
resting on a stop held), at each sample; its power is that force times the hanging
point's speed, integrated by the trapezoid rule.

Units: rad, rad/s, s, N m, N, m, m/s, m/s^2, W, J.
"""

from __future__ import annotations

import math

import numpy as np

from siro.analysis.metrics import swing_metrics
from siro.description import Robot
from siro.model.actuation import LENGTH, X_P, accelerations
from siro.model.parameters import parameter_vector
from siro.simulation import SimulationResult
from siro.simulation.metric_layout import METRICS, Metric
from siro.simulation.sampled_law import Actuation

__all__ = ["CONTROL_METRICS", "LIMITS", "SETTLE_ANGLE", "control_metrics", "exceeded", "held_inputs",
           "limit_of", "settle_time", "trolley_force"]

#: Below this, in |theta| and |psi|, to the end of the run, the robot has settled, rad.
SETTLE_ANGLE = math.radians(1.0)
#: How long a swing must stay below SETTLE_ANGLE to the end of the run to count as settled, s:
#: longer than the robot's slowest swing (4.8 s on the default robot), so that one that
#: merely passes through small angles as the run ends is not called settled.
SETTLE_HOLD = 5.0

# A sample that falls on a tick takes that tick's inputs, even where the two clocks'
# sums of periods differ in the last bits (1e-13 s after 2000 ticks).
_TICK_TOLERANCE = 1e-9

#: The swing metrics every run has (siro.simulation.metric_layout): a controlled run
#: takes their declarations and their values (:func:`siro.analysis.metrics.swing_metrics`).
_SWING: dict[str, Metric] = {metric.name: metric for metric in METRICS}
SHARED: tuple[str, ...] = ("peak_theta_after_opening", "peak_psi_during_opening", "peak_psi_after_opening",
                           "opening_time", "min_wall_clearance", "wall_contacts")

#: The metrics of a controlled run, in table order.
CONTROL_METRICS: tuple[Metric, ...] = (
    Metric("peak_theta_during_opening", "rad", "Largest |theta| over the samples before the robot is open."),
    _SWING["peak_theta_after_opening"],
    _SWING["peak_psi_during_opening"],
    _SWING["peak_psi_after_opening"],
    Metric("peak_psi", "rad", "Largest |psi| over the whole run."),
    _SWING["opening_time"],
    Metric("settle_time", "s", "The later of the opening and the first sample from which |theta| and |psi| "
           "stay below 1 deg to the end, for at least SETTLE_HOLD (inf: not so by the end of the run, or never "
           "open)."),
    Metric("peak_hinge_torque", "N m", "Largest |tau| of either hinge actuator over the ticks."),
    Metric("hinge_saturation", "1", "Share of the ticks with a hinge torque applied at which it sits on its limit."),
    Metric("peak_hinge_speed", "rad/s", "Largest |alpha'| of either arm over the samples (a motor's shaft speed)."),
    Metric("peak_hinge_power", "W", "Largest |tau alpha'| of either hinge over the samples."),
    Metric("peak_trolley_acceleration", "m/s^2", "Largest |x_p''| the hanging point was given."),
    Metric("peak_trolley_speed", "m/s", "Largest |x_p'| of the hanging point over the ticks."),
    Metric("peak_trolley_stroke", "m", "Largest |x_p| of the hanging point over the ticks and samples."),
    Metric("peak_trolley_force", "N", "Largest |F| the trolley applied to the hanging point (model's reaction)."),
    Metric("peak_trolley_power", "W", "Largest |F x_p'| over the samples."),
    Metric("energy_used", "J", "Positive work of every actuator (hinges and trolley): the energy they spend."),
    Metric("net_actuator_work", "J", "Signed work of every actuator: the robot's energy change plus its losses."),
    Metric("impact_speed", "rad/s", "Largest arm rate at a shoulder hit (0 without one)."),
    _SWING["min_wall_clearance"],
    _SWING["wall_contacts"],
)
METRIC_NAMES: tuple[str, ...] = tuple(metric.name for metric in CONTROL_METRICS)
METRIC_UNITS: dict[str, str] = {metric.name: metric.unit for metric in CONTROL_METRICS}

#: Actuator metric -> the ``[actuators]`` key it must not pass. The hinge speed is a
#: motor's (a brake's and a free arm's have none); the torque is the brake's for a brake.
LIMITS: dict[str, str] = {
    "peak_hinge_torque": "hinge_torque",
    "peak_hinge_speed": "hinge_speed",
    "peak_trolley_acceleration": "trolley_acceleration",
    "peak_trolley_speed": "trolley_speed",
    "peak_trolley_stroke": "trolley_stroke",
}
# a value is at its limit, not past it, within this fraction (the clipped inputs sit on it)
_LIMIT_ROUNDING = 1e-9


def _last_tick(actuation: Actuation, times: np.ndarray) -> np.ndarray:
    """The index of the tick at or before each of ``times`` (s); a run logs at least one."""
    tick = np.searchsorted(actuation.time, np.asarray(times) + _TICK_TOLERANCE * actuation.law.period,
                           side="right") - 1
    return np.clip(tick, 0, actuation.time.size - 1)


def held_inputs(actuation: Actuation, times: np.ndarray) -> np.ndarray:
    """The inputs applied at ``times`` (s): the last tick's, shape ``(len(times), 3)``."""
    if actuation.time.size == 0:
        return np.zeros((np.size(times), 3))
    return actuation.inputs[_last_tick(actuation, times)]


def settle_time(time: np.ndarray, theta: np.ndarray, psi: np.ndarray, opened_at: float,
                angle: float = SETTLE_ANGLE) -> float:
    """The later of ``opened_at`` and the first sample from which |theta|, |psi| < ``angle`` to the end, s.

    ``inf`` when that stretch is shorter than :data:`SETTLE_HOLD` (the last sample outside
    among them), or the robot never opens (``opened_at`` NaN).
    """
    outside = np.flatnonzero(np.maximum(np.abs(theta), np.abs(psi)) >= angle)
    if math.isnan(opened_at) or (outside.size and outside[-1] == time.size - 1):
        return math.inf
    calm = max(float(time[outside[-1] + 1]) if outside.size else float(time[0]), opened_at)
    return calm if time[-1] - calm >= SETTLE_HOLD else math.inf


def _on_stop(robot: Robot, alpha: np.ndarray, rate: np.ndarray) -> np.ndarray:
    """Whether an arm rests on its shoulder or fold stop (held there, not free)."""
    arms = robot.arms
    return (rate == 0.0) & ((alpha >= arms.stop_angle - 1e-9) | (alpha <= arms.fold_angle + 1e-9))


def trolley_force(result: SimulationResult) -> np.ndarray:
    """The trolley's horizontal force on the hanging point at each sample, N (0 without a controller)."""
    actuation = result.actuation
    if actuation is None:
        return np.zeros(result.time.size)
    robot = result.robot
    p = parameter_vector(robot)
    states = result.states
    inputs = held_inputs(actuation, result.time)
    position = actuation.hanging_point(result.time)
    held = _on_stop(robot, states[:, 2:4], states[:, 6:8])
    force = np.empty(result.time.size)
    q, qd, prescribed, free = np.zeros(6), np.zeros(6), np.zeros(6), np.zeros(6, dtype=bool)
    q[LENGTH] = robot.cable.length
    for row in range(result.time.size):
        q[:4], qd[:4], q[X_P] = states[row, :4], states[row, 4:], position[row]
        free[:2], free[2:4] = True, ~held[row]
        prescribed[X_P] = inputs[row, 2]
        # a held arm's drive idles: its stop holds it (siro.simulation.engine.controller)
        torques = np.where(held[row], 0.0, inputs[row, :2])
        _, reaction = accelerations(q, qd, free, prescribed, torques, p)
        force[row] = reaction[X_P]
    return force


def _hanging_point_speed(actuation: Actuation, times: np.ndarray) -> np.ndarray:
    """x_p' at ``times``: the last tick's speed plus the held acceleration since, m/s."""
    tick = _last_tick(actuation, times)
    return actuation.trolley[tick, 1] + actuation.inputs[tick, 2] * (times - actuation.time[tick])


def _hinge_work(result: SimulationResult) -> tuple[np.ndarray, np.ndarray]:
    """Each sampling interval's hinge work (both arms summed), and each sample's hinge powers."""
    time = result.time
    if result.actuation is None:
        return np.zeros(time.size - 1), np.zeros((time.size, 2))
    torques = held_inputs(result.actuation, time)[:, :2]
    alphas = np.column_stack([result["alpha1"], result["alpha2"]])
    rates = np.column_stack([result["alpha1_dot"], result["alpha2_dot"]])
    return np.sum(torques[:-1] * np.diff(alphas, axis=0), axis=1), torques * rates


def _saturation(torques: np.ndarray, result: SimulationResult) -> float:
    """Share of the ticks with a torque on either hinge at which one sits on its limit (0: none applied)."""
    if result.actuation is None:
        return 0.0
    limits = result.robot.actuators
    largest = limits.brake_torque if result.actuation.law.hinges == "brake" else limits.hinge_torque
    applied = np.any(torques != 0.0, axis=1)
    at_limit = np.any(np.abs(torques) >= largest * (1.0 - _LIMIT_ROUNDING), axis=1)
    return float(at_limit[applied].mean()) if applied.any() else 0.0


def control_metrics(result: SimulationResult) -> dict[str, float]:
    """The :data:`CONTROL_METRICS` of a run, by name (floats in :data:`METRIC_UNITS`)."""
    time, theta, psi = result.time, result["theta"], result["psi"]
    swing = swing_metrics(result).as_dict()
    opened_at = swing["opening_time"]
    before = ~(time >= opened_at)  # all True while not open (NaN)

    def peak(values: np.ndarray, where: np.ndarray) -> float:
        return float(np.abs(values[where]).max()) if where.any() else math.nan

    interval_work, hinge_power = _hinge_work(result)
    actuation = result.actuation
    if actuation is None or not np.any(actuation.inputs[:, 2]) and not np.any(actuation.trolley):
        force = speed = np.zeros(time.size)
        position = np.zeros(1)
    else:
        force = trolley_force(result)
        speed = _hanging_point_speed(actuation, time)
        position = np.concatenate([actuation.trolley[:, 0], actuation.hanging_point(time)])
    trolley_power = force * speed
    trolley_work = 0.5 * (trolley_power[1:] + trolley_power[:-1]) * np.diff(time)
    log = np.zeros((1, 3)) if actuation is None or actuation.time.size == 0 else actuation.inputs
    ticks_speed = np.zeros(1) if actuation is None or actuation.time.size == 0 else actuation.trolley[:, 1]
    shoulder = [abs(event.state_before[f"alpha{arm}_dot"]) for event in result.events
                if event.kind == "stop_hit" and event.stop == "shoulder" for arm in (1, 2) if event.involves(arm)]
    return {
        **{name: float(swing[name]) for name in SHARED},
        "peak_theta_during_opening": peak(theta, before),
        "peak_psi": float(np.abs(psi).max()),
        "settle_time": settle_time(time, theta, psi, opened_at),
        "peak_hinge_torque": float(np.abs(log[:, :2]).max()),
        "hinge_saturation": _saturation(log[:, :2], result),
        "peak_hinge_speed": float(np.abs(np.column_stack([result["alpha1_dot"], result["alpha2_dot"]])).max()),
        "peak_hinge_power": float(np.abs(hinge_power).max()),
        "peak_trolley_acceleration": float(np.abs(log[:, 2]).max()),
        "peak_trolley_speed": float(np.abs(ticks_speed).max()),
        "peak_trolley_stroke": float(np.abs(position).max()),
        "peak_trolley_force": float(np.abs(force).max()),
        "peak_trolley_power": float(np.abs(trolley_power).max()),
        "energy_used": float(np.clip(interval_work, 0.0, None).sum() + np.clip(trolley_work, 0.0, None).sum()),
        "net_actuator_work": float(interval_work.sum() + trolley_work.sum()),
        "impact_speed": max(shoulder, default=0.0),
    }


def limit_of(metric: str, robot: Robot, *, hinges: str) -> float:
    """The limit of an actuator metric for ``hinges`` ("none", "motor" or "brake"); NaN: no limit applies.

    A strategy without hinge actuators has no hinge limits (its arms fall freely); a
    brake has a torque limit but no motor speed; the trolley's limits hold for every run.
    """
    key = LIMITS[metric]
    if key.startswith("hinge") and (hinges == "none" or (hinges == "brake" and key == "hinge_speed")):
        return math.nan
    limits = robot.actuators
    return limits.brake_torque if hinges == "brake" and key == "hinge_torque" else float(getattr(limits, key))


def exceeded(values: dict[str, float], robot: Robot, *, hinges: str) -> list[str]:
    """The actuator metrics of ``values`` past their limit (:data:`LIMITS`), in table order."""
    passed = []
    for metric in LIMITS:
        limit = limit_of(metric, robot, hinges=hinges)
        if not math.isnan(limit) and values[metric] > limit * (1.0 + _LIMIT_ROUNDING):
            passed.append(metric)
    return passed
