"""The actuated model in numbers: a moving hanging point, the winch, hinge drives, the hook lock.

The actuated model (:mod:`siro.model.generated.actuated`, derived with the passive one
in :mod:`siro.model.derivation`) has six coordinates ``q = (theta, psi, alpha1,
alpha2, x_p, l)``: the four of the passive model, the hanging point's ``x_p`` (the
lifting arm moves it like a crane's trolley, m) and the cable's length ``l`` (the
winch, m). The actuators *prescribe* ``x_p`` and ``l``: their accelerations
``d'' = (x_p'', l'')`` are inputs, and the last two rows of ``M q'' = f`` then say
what the trolley and the winch must supply. The hinge drives are torques
``u = (tau1, tau2)`` between the body and each arm, positive opening it.

Sign conventions (SI units):

* ``reaction[X_P]``: the trolley's horizontal force on the hanging point, N (positive
  along +x); its power is ``reaction[X_P] * x_p'``.
* ``reaction[LENGTH]``: the generalised force on ``l``, N; the cable's tension is
  ``-reaction[LENGTH]`` (the winch holds the robot up), and the winch's power on the
  robot is ``reaction[LENGTH] * l'`` (negative while it lowers a hanging load).
* A hinge drive's power is ``tau_i * alpha_i'``.

Held still (``x_p`` and ``l`` constant, no torque) the first four rows are the passive
rigid-body model exactly (``tests/model/test_actuation.py``).
"""

from __future__ import annotations

import numba
import numpy as np

import siro._numba_cache  # noqa: F401  (before numba compiles anything)
from siro.model.generated import actuated

#: Where the driven coordinates sit in the actuated model's six.
X_P = 4
LENGTH = 5


@numba.njit(cache=True)
def accelerations(q: np.ndarray, qd: np.ndarray, free: np.ndarray, prescribed: np.ndarray, u: np.ndarray,
                  p: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Accelerations with some coordinates prescribed, and what holds them to it.

    Parameters
    ----------
    q, qd : ndarray, shape (6,)
        Coordinates ``(theta, psi, alpha1, alpha2, x_p, l)`` (rad, m) and their rates.
    free : ndarray of bool, shape (6,)
        Which coordinates follow the dynamics; the others are prescribed (``x_p`` and
        ``l`` by their drives, an arm held by its stop or its motor).
    prescribed : ndarray, shape (6,)
        The accelerations of the prescribed coordinates (read where not ``free``).
    u : ndarray, shape (2,)
        The hinge torques ``(tau1, tau2)``, N m.
    p : ndarray
        The parameter vector (:func:`siro.model.parameters.parameter_vector`); its
        ``cable_length`` is not read (``l`` is a coordinate here).

    Returns
    -------
    qdd : ndarray, shape (6,)
        Every coordinate's acceleration.
    reaction : ndarray, shape (6,)
        ``M qdd - f``: zero on the free coordinates; on a prescribed one the
        generalised force that holds it to its motion (module docstring: the trolley's
        force, minus the tension, an arm's stop or holding torque).
    """
    mass = actuated.mass_matrix(q, p)
    forcing = actuated.forcing(q, qd, u, p)
    qdd = np.where(free, 0.0, prescribed)
    moving = np.nonzero(free)[0]
    rhs = forcing - mass @ qdd
    block = np.empty((moving.size, moving.size))
    for a in range(moving.size):
        for b in range(moving.size):
            block[a, b] = mass[moving[a], moving[b]]
    qdd[moving] = np.linalg.solve(block, rhs[moving])
    return qdd, mass @ qdd - forcing


#: The robot free, the hanging point and the cable driven: :func:`accelerations`' ``free``.
ROBOT_FREE = np.array([True, True, True, True, False, False])


@numba.njit(cache=True)
def hook_locked_basis(basis: np.ndarray) -> np.ndarray:
    """A structural basis with the hook joint locked: ``psi - theta`` held.

    Parameters
    ----------
    basis : ndarray, shape (4, k)
        An arm mode's basis (:func:`siro.model.equations.structural_basis`), whose
        first two columns move theta and psi.

    Returns
    -------
    ndarray, shape (4, k - 1)
        The same arm columns; one column that turns cable and body together.
    """
    locked = np.zeros((4, basis.shape[1] - 1))
    locked[0, 0] = 1.0
    locked[1, 0] = 1.0
    locked[:, 1:] = basis[:, 2:]
    return locked
