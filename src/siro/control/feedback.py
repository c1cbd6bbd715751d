"""State feedback: LQR on the linear plant, scheduled along the opening angle.

At each angle of a grid the actuated robot is linearised (:func:`siro.control.plant.linear_plant`)
and python-control's ``lqr`` gives the gain ``K`` of ``u = -K x`` that minimises
``integral x^T Q x + u^T R u``. The weights follow Bryson's rule, ``Q = diag(1 / x_max^2)``,
``R = diag(1 / u_max^2)``: each deviation and each input counted against how large it may
become, the inputs' limits read from the robot's ``[actuators]``. Between grid angles the
gain is interpolated linearly, entry by entry (gain scheduling on the measured alpha).

A controller that samples every ``period`` seconds and holds its output (the engine's,
:mod:`siro.simulation.engine.controller`) is designed for what it is: the plant is
discretised with a zero-order hold at that period and python-control's ``dlqr`` gives
the gain. A continuous design sampled at 100 Hz asks the hinge motors for more than the
sampling can deliver (measured on the combined strategy: the hinge torques sat on their
limits and switched sign from tick to tick); the discrete design does not. The
closed-loop poles are reported in the s-plane either way (``log(z) / period`` for a
discrete design), so "stable" is a negative real part.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import control
import numpy as np

from siro.control.plant import LinearPlant, linear_plant
from siro.description import Robot

__all__ = ["ScheduledGain", "Tolerances", "design_lqr"]


@dataclass(frozen=True)
class Tolerances:
    """The deviations Bryson's rule weighs against (``Q = diag(1 / x_max^2)``).

    Attributes
    ----------
    swing : float
        Cable and body angles, rad.
    arm : float
        Arm angles from the scheduled one, rad.
    trolley : float
        The hanging point's excursion, m (``None`` in :func:`design_lqr`: the robot's
        trolley stroke).
    rate_time : float
        A rate's tolerance is its angle's tolerance divided by this time, s.
    """

    swing: float = math.radians(1.0)
    arm: float = math.radians(5.0)
    trolley: float | None = None
    rate_time: float = 0.5


# eq=False: array fields (identity is the honest equality).
@dataclass(frozen=True, eq=False)
class ScheduledGain:
    """``u = -K(alpha) x``: LQR gains on a grid of opening angles.

    Attributes
    ----------
    alphas : numpy.ndarray, shape (k,)
        The grid, rad, ascending.
    gains : numpy.ndarray, shape (k, m, n)
        ``K`` at each angle.
    closed_loop_poles : numpy.ndarray, shape (k, n)
        Eigenvalues of ``A - B K`` at each angle, 1/s.
    states, inputs : tuple of str
        Names of ``x`` and ``u`` (as the plant's).
    holding_torques : numpy.ndarray, shape (k,)
        Each hinge drive's torque at the equilibrium, N m (added to ``u``'s torques).
    """

    alphas: np.ndarray
    gains: np.ndarray
    closed_loop_poles: np.ndarray
    states: tuple[str, ...]
    inputs: tuple[str, ...]
    holding_torques: np.ndarray

    def gain(self, alpha: float) -> np.ndarray:
        """``K`` at ``alpha`` (rad), interpolated linearly, held constant beyond the grid."""
        flat = self.gains.reshape(len(self.alphas), -1)
        return np.array([np.interp(alpha, self.alphas, column) for column in flat.T]).reshape(self.gains.shape[1:])

    @property
    def slowest_decay(self) -> float:
        """The largest real part of any closed-loop pole on the grid, 1/s (negative: stable)."""
        return float(self.closed_loop_poles.real.max())


def _weights(robot: Robot, plant: LinearPlant, tolerances: Tolerances) -> tuple[np.ndarray, np.ndarray]:
    """Bryson's ``Q`` and ``R`` for the plant's states and inputs."""
    limits = robot.actuators
    trolley = limits.trolley_stroke if tolerances.trolley is None else tolerances.trolley
    coordinate = {"theta": tolerances.swing, "psi": tolerances.swing, "alpha1": tolerances.arm,
                  "alpha2": tolerances.arm, "x_p": trolley}
    n = len(plant.states) // 2
    names = plant.states[:n]
    largest = [coordinate[name] for name in names] + [coordinate[name] / tolerances.rate_time for name in names]
    headroom = limits.hinge_torque - abs(plant.holding_torque)
    if headroom <= 0.0 and any(name.startswith("tau") for name in plant.inputs):
        raise ValueError(f"alpha = {math.degrees(plant.alpha):.4g} deg: holding the arms takes "
                         f"{abs(plant.holding_torque):.4g} N m, more than actuators.hinge_torque")
    input_limit = {"tau1": headroom, "tau2": headroom, "x_p_ddot": limits.trolley_acceleration}
    return (np.diag(1.0 / np.square(largest)),
            np.diag([1.0 / input_limit[name] ** 2 for name in plant.inputs]))


def design_lqr(robot: Robot, alphas: np.ndarray, *, arms: str = "held",
               inputs: tuple[str, ...] = ("x_p_ddot",), tolerances: Tolerances = Tolerances(),
               period: float | None = None) -> ScheduledGain:
    """LQR gains at each opening angle of a grid.

    Parameters
    ----------
    robot : Robot
        The nominal description (the controller's model).
    alphas : array_like, shape (k,)
        Opening angles, rad, ascending.
    arms, inputs
        As :func:`siro.control.plant.linear_plant`.
    tolerances : Tolerances
        The deviations the weights count against.
    period : float, optional
        The controller's sampling period, s: a discrete design for a zero-order hold
        (module docstring); ``None``: continuous.

    Returns
    -------
    ScheduledGain

    Raises
    ------
    ValueError
        For a grid that is empty, not finite or not ascending, or an angle at which
        holding the arms takes more than the hinge motors' torque.
    """
    grid = np.asarray(alphas, dtype=float).ravel()
    if grid.size == 0 or not np.all(np.isfinite(grid)) or np.any(np.diff(grid) <= 0):
        raise ValueError(f"alphas = {grid!r}: must be a non-empty ascending grid of finite angles in rad")
    if period is not None and not (math.isfinite(period) and period > 0):
        raise ValueError(f"period = {period!r}: must be a positive number of seconds, or None")
    gains, poles, holding = [], [], []
    for alpha in grid:
        plant = linear_plant(robot, float(alpha), arms=arms, inputs=inputs)
        q, r = _weights(robot, plant, tolerances)
        if period is None:
            k, _, eigenvalues = control.lqr(plant.a, plant.b, q, r)
        else:
            held = control.c2d(control.ss(plant.a, plant.b, np.eye(plant.a.shape[0]), 0.0), period, method="zoh")
            k, _, eigenvalues = control.dlqr(held.A, held.B, q, r)
            eigenvalues = np.log(np.asarray(eigenvalues, dtype=complex)) / period
        gains.append(np.asarray(k))
        poles.append(np.sort_complex(np.asarray(eigenvalues)))
        holding.append(plant.holding_torque)
    return ScheduledGain(alphas=grid, gains=np.array(gains), closed_loop_poles=np.array(poles),
                         states=plant.states, inputs=plant.inputs, holding_torques=np.array(holding))
