"""The robot as a plant: the actuated model linearised about the hanging equilibrium.

The state is ``x = (coordinates, rates)`` with the coordinates
``theta, psi[, alpha1, alpha2][, x_p]`` (rad and m): the arms are either *held* (at the
stop, and left out of the state) or *driven* (free coordinates whose hinge torques are
inputs); the hanging point is a state when its acceleration is an input. The inputs are a subset of
``tau1, tau2`` (hinge torques about their holding torque, N m) and ``x_p_ddot`` (the
hanging point's acceleration, m/s^2). The linearisation point is ``theta = psi = 0``,
both arms at ``alpha``, the hanging point at rest at its centre, the cable at the
robot's length, and the hinge drives holding the arms against gravity (so that it is
an equilibrium for every ``alpha``).

The winch is not an input here, and not by choice: at the hanging equilibrium the
cable's length enters the swing only parametrically (``l''`` moves the robot along the
cable, which is vertical), so its column of ``B`` is zero. Winch pumping works through
that parametric term and is a nonlinear strategy.

Built from the generated actuated equations (:mod:`siro.model.actuation`), by central
differences, not by formula, so it follows the derivation.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from siro.description import Robot
from siro.model.actuation import X_P, accelerations
from siro.model.parameters import parameter_vector

__all__ = ["INPUTS", "LinearPlant", "linear_plant"]

#: What a linear plant's inputs may be, in this order.
INPUTS: tuple[str, ...] = ("tau1", "tau2", "x_p_ddot")
_STEP = 1e-6
# which of the six coordinates follow the dynamics (siro.model.actuation.accelerations)
_ARMS_HELD = np.array([True, True, False, False, False, False])
_ARMS_DRIVEN = np.array([True, True, True, True, False, False])


@dataclass(frozen=True, eq=False)
class LinearPlant:
    """``x' = A x + B u`` about the hanging equilibrium at one opening angle.

    Attributes
    ----------
    alpha : float
        Both arms' angle at the equilibrium, rad.
    states : tuple of str
        Names of the entries of ``x``: the coordinates, then ``<name>_dot``.
    inputs : tuple of str
        Names of the entries of ``u`` (from :data:`INPUTS`).
    a : numpy.ndarray, shape (n, n)
    b : numpy.ndarray, shape (n, m)
    holding_torque : float
        The torque each hinge drive applies at the equilibrium to hold its arm, N m
        (0 when the arms are held by their stops).
    """

    alpha: float
    states: tuple[str, ...]
    inputs: tuple[str, ...]
    a: np.ndarray
    b: np.ndarray
    holding_torque: float


def _holding_torques(q: np.ndarray, p: np.ndarray) -> np.ndarray:
    """The hinge torques that keep both arms still at ``q`` (rest): their stops' reactions."""
    _, reaction = accelerations(q, np.zeros(6), _ARMS_HELD, np.zeros(6), np.zeros(2), p)
    return reaction[2:4]


def linear_plant(robot: Robot, alpha: float, *, arms: str = "held",
                 inputs: tuple[str, ...] = ("x_p_ddot",)) -> LinearPlant:
    """Linearise the actuated robot about the hanging equilibrium.

    Parameters
    ----------
    robot : Robot
        The description.
    alpha : float
        Both arms' angle, rad.
    arms : {"held", "driven"}
        ``"held"``: the arms do not move (their coordinates are not states);
        ``"driven"``: each arm is a free coordinate driven by its hinge torque.
    inputs : tuple of str
        A subset of :data:`INPUTS`; hinge torques only with ``arms="driven"``.

    Returns
    -------
    LinearPlant

    Raises
    ------
    ValueError
        For an unknown ``arms`` or input, a hinge torque with held arms, or a
        non-finite ``alpha``.
    """
    if arms not in ("held", "driven"):
        raise ValueError(f"arms = {arms!r}: must be 'held' or 'driven'")
    unknown = [name for name in inputs if name not in INPUTS]
    if unknown or not inputs:
        raise ValueError(f"inputs = {inputs!r}: must be a non-empty subset of {INPUTS}")
    if arms == "held" and any(name.startswith("tau") for name in inputs):
        raise ValueError(f"inputs = {inputs!r}: hinge torques need arms = 'driven'")
    if not math.isfinite(alpha):
        raise ValueError(f"alpha = {alpha!r}: must be a finite angle in rad")
    p = parameter_vector(robot)
    q0 = np.array([0.0, 0.0, alpha, alpha, 0.0, robot.cable.length])
    driven = arms == "driven"
    hold = _holding_torques(q0, p) if driven else np.zeros(2)
    free = _ARMS_DRIVEN if driven else _ARMS_HELD
    # the state's coordinates among the six: the hanging point's only when it is an input
    trolley = "x_p_ddot" in inputs
    coordinates = [0, 1] + ([2, 3] if driven else []) + ([X_P] if trolley else [])
    n = len(coordinates)

    def rates(x: np.ndarray, u: np.ndarray) -> np.ndarray:
        q, qd = q0.copy(), np.zeros(6)
        q[coordinates], qd[coordinates] = x[:n], x[n:]
        torques = hold + np.array([u[inputs.index(name)] if name in inputs else 0.0 for name in ("tau1", "tau2")])
        prescribed = np.zeros(6)
        prescribed[X_P] = u[inputs.index("x_p_ddot")] if trolley else 0.0
        qdd, _ = accelerations(q, qd, free, prescribed, torques, p)
        return np.concatenate([x[n:], qdd[coordinates]])

    x0, u0 = np.zeros(2 * n), np.zeros(len(inputs))
    a = np.column_stack([_difference(lambda s: rates(x0 + s, u0), 2 * n, k) for k in range(2 * n)])
    b = np.column_stack([_difference(lambda s: rates(x0, u0 + s), len(inputs), k) for k in range(len(inputs))])
    names = [("theta", "psi", "alpha1", "alpha2", "x_p", "l")[c] for c in coordinates]
    return LinearPlant(alpha=float(alpha), states=(*names, *(f"{name}_dot" for name in names)),
                       inputs=tuple(inputs), a=a, b=b, holding_torque=float(hold[0]))


def _difference(function, size: int, column: int) -> np.ndarray:
    """Central difference of ``function(step)`` along unit ``column`` of a vector of ``size``."""
    step = np.zeros(size)
    step[column] = _STEP
    return (function(step) - function(-step)) / (2.0 * _STEP)
