"""Prescribed arm motion: the arms follow a given alpha(t); the swing and the drive torque follow.

This is the reduction in which the opening is actuated rather than free: the arm
coordinates are removed from the dynamics (their accelerations are given) and the
generalised torque each arm's drive must supply comes out of
:func:`siro.model.equations.constrained_accelerations`. The arm law is an arbitrary
Python callable, so this path uses SciPy's DOP853 on the compiled equations rather
than the compiled hybrid engine; no stops are involved (the law is the user's to keep
between the fold and stop angles).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from scipy.integrate import solve_ivp

from siro.description import Robot
from siro.model.equations import (
    MODEL_IDS,
    PAPER_EQ6,
    constrained_accelerations,
    mass_and_forcing,
)
from siro.model.parameters import parameter_vector
from siro.simulation.result import energies
from siro.simulation.simulate import sample_times

ArmLaw = Callable[[float], tuple[np.ndarray, np.ndarray, np.ndarray]]
"""``alpha(t) -> (angles, rates, accelerations)``, each of shape (2,) for arms 1 and 2, SI."""

_BASIS = np.eye(4)
_ACTIVE = np.array([True, True, False, False])


@dataclass(frozen=True)
class PrescribedMotion:
    """Swing under a prescribed opening.

    Attributes
    ----------
    time : ndarray, shape (n,)
        s.
    states : ndarray, shape (n, 8)
        ``theta, psi, alpha1, alpha2`` and their rates (rad, rad/s).
    arm_torque : ndarray, shape (n, 2)
        Generalised torque each arm's drive applies about its hinge along
        ``+alpha_i``, N m (gravity and damping already accounted for).
    energy : ndarray, shape (n,)
        Mechanical energy, J; it changes by the drives' work.
    """

    time: np.ndarray
    states: np.ndarray
    arm_torque: np.ndarray
    energy: np.ndarray


def arm_torques(q: np.ndarray, qd: np.ndarray, alpha_dd: np.ndarray, p: np.ndarray,
                model: int = 0) -> tuple[np.ndarray, np.ndarray]:
    """``(qdd, torque)`` for arm accelerations ``alpha_dd`` (shape (2,)) at one state."""
    mass, forcing = mass_and_forcing(model, q, qd, p)
    prescribed = np.concatenate([np.zeros(2), alpha_dd])
    qdd, residual = constrained_accelerations(mass, forcing, _BASIS, _ACTIVE, prescribed)
    return qdd, residual[2:]


def simulate_prescribed(
    robot: Robot,
    arm_law: ArmLaw,
    *,
    theta0: float = 0.0,
    psi0: float = 0.0,
    theta_rate0: float = 0.0,
    psi_rate0: float = 0.0,
    duration: float = 10.0,
    sample_rate: float = 1000.0,
    rtol: float = 1e-10,
    atol: float = 1e-12,
    model: str = "rigid-body",
) -> PrescribedMotion:
    """Integrate theta and psi while the arms follow ``arm_law``.

    Parameters
    ----------
    robot : Robot
    arm_law : callable
        ``t -> (alpha, alpha_dot, alpha_ddot)``, each an array of shape (2,), rad, rad/s,
        rad/s^2.
    theta0, psi0, theta_rate0, psi_rate0 : float
        Initial swing, rad and rad/s.
    duration, sample_rate : float
        s and Hz.
    rtol, atol : float
        DOP853 tolerances.
    model : {"rigid-body", "paper"}
        With "paper", pass equal angles for both arms.

    Returns
    -------
    PrescribedMotion
    """
    if model not in MODEL_IDS:
        raise ValueError(f"model = {model!r}: must be one of {sorted(MODEL_IDS)}")
    model_id = MODEL_IDS[model]
    p = parameter_vector(robot)

    def state(t: float, swing: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        alpha, alpha_dot, alpha_dd = (np.asarray(v, dtype=float) for v in arm_law(t))
        q = np.array([swing[0], swing[1], alpha[0], alpha[1]])
        qd = np.array([swing[2], swing[3], alpha_dot[0], alpha_dot[1]])
        return q, qd, alpha_dd

    def rhs(t: float, swing: np.ndarray) -> np.ndarray:
        q, qd, alpha_dd = state(t, swing)
        qdd, _ = arm_torques(q, qd, alpha_dd, p, model_id)
        return np.array([swing[2], swing[3], qdd[0], qdd[1]])

    if model_id == PAPER_EQ6:
        angles = np.asarray(arm_law(0.0)[0], dtype=float)
        if angles[0] != angles[1]:
            raise ValueError(f"arm_law(0) = {angles.tolist()}: the paper's model needs equal angles for both arms")
    times = sample_times(duration, sample_rate)
    solution = solve_ivp(rhs, (0.0, duration), [theta0, psi0, theta_rate0, psi_rate0], method="DOP853",
                         t_eval=times, rtol=rtol, atol=atol)
    if not solution.success:
        raise RuntimeError(f"prescribed-motion integration failed: {solution.message}")
    states = np.empty((times.size, 8))
    torque = np.empty((times.size, 2))
    for i, t in enumerate(times):
        q, qd, alpha_dd = state(t, solution.y[:, i])
        states[i, :4], states[i, 4:] = q, qd
        torque[i] = arm_torques(q, qd, alpha_dd, p, model_id)[1]
    return PrescribedMotion(time=times, states=states, arm_torque=torque, energy=energies(model_id, states, p))
