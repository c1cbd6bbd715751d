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

* ``drive[0]``: the trolley's horizontal force on the hanging point, N (positive
  along +x); its power is ``drive[0] * x_p'``.
* ``drive[1]``: the generalised force on ``l``, N; the cable's tension is
  ``-drive[1]`` (the winch holds the robot up), and the winch's power on the robot is
  ``drive[1] * l'`` (negative while it lowers a hanging load).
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
def driven_accelerations(q: np.ndarray, qd: np.ndarray, driven: np.ndarray, u: np.ndarray,
                         p: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Accelerations of the four free coordinates and the drives' forces.

    Parameters
    ----------
    q, qd : ndarray, shape (6,)
        Coordinates ``(theta, psi, alpha1, alpha2, x_p, l)`` (rad, m) and their rates.
    driven : ndarray, shape (2,)
        The prescribed ``(x_p'', l'')``, m/s^2.
    u : ndarray, shape (2,)
        The hinge torques ``(tau1, tau2)``, N m.
    p : ndarray
        The parameter vector (:func:`siro.model.parameters.parameter_vector`); its
        ``cable_length`` is not read (``l`` is a coordinate here).

    Returns
    -------
    qdd : ndarray, shape (4,)
        ``(theta'', psi'', alpha1'', alpha2'')``, rad/s^2.
    drive : ndarray, shape (2,)
        The trolley's force and the generalised force on ``l`` (minus the tension), N.
    """
    mass = actuated.mass_matrix(q, p)
    forcing = actuated.forcing(q, qd, u, p)
    coupling = np.ascontiguousarray(mass[:, 4:]) @ driven
    qdd = np.linalg.solve(mass[:4, :4], forcing[:4] - coupling[:4])
    drive = np.ascontiguousarray(mass[4:, :4]) @ qdd + coupling[4:] - forcing[4:]
    return qdd, drive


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
