"""An estimated viscous damping for the robot, set by a target modal damping ratio.

The paper's ADAMS model of SIRO lets the swing die away "after several periods", so
it had losses; it publishes none, and the default robot here has none (a
conservative model). This module **estimates** joint damping coefficients that
give the open robot a chosen modal damping ratio ``zeta`` (2 % by default: the
amplitude halves in ``ln 2 / (2 pi zeta) = 5.5`` periods). They are a calibration
of the model to a qualitative statement, not measured values.

The estimate, with both arms held at the opening angle (the stop by default):

* The hook damping ``c_h`` (on ``psi - theta``) and pivot damping ``c_p`` (on
  ``theta``) give ``C = [[c_p + c_h, -c_h], [-c_h, c_h]]`` in ``(theta, psi)``.
  For an undamped mode ``(omega_i, v_i)`` of :func:`siro.analysis.modes.linear_modes`
  the modal damping ratio is
  ``zeta_i = v_i^T C v_i / (2 omega_i v_i^T M0 v_i)``, and
  ``v^T C v = c_p v_theta^2 + c_h (v_psi - v_theta)^2`` is linear in ``(c_p, c_h)``:
  requiring ``zeta_1 = zeta_2 = zeta`` is a 2x2 linear system.
* ``C`` is not proportional to ``M0`` and ``K``, so the modes are not exactly
  decoupled by it; the modal ratio is the first-order (small ``zeta``) estimate of
  the damped system's true ratio. :func:`modal_damping_ratios` gives both.
* The arm-hinge damping gives a free arm swinging about its hinge (hanging at
  ``alpha = 180 deg``, the platform held still) the same ratio:
  ``I_hinge = I_a + m_a (L/2)^2``, ``omega_arm = sqrt(m_a g (L/2) / I_hinge)``,
  ``c_arm = 2 zeta I_hinge omega_arm``.
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass

import numpy as np

from siro.analysis.modes import Modes, linear_modes, linearise
from siro.description import Robot

__all__ = [
    "DampingEstimate",
    "DampingWarning",
    "arm_pendulum",
    "damping_preset",
    "estimate_damping",
    "logarithmic_decrement",
    "modal_damping_ratios",
]


class DampingWarning(UserWarning):
    """The requested damping ratio could not be met by non-negative coefficients."""


# eq=False: ``achieved`` is an array, whose == is elementwise.
@dataclass(frozen=True, eq=False)
class DampingEstimate:
    """Estimated viscous joint damping for a target modal damping ratio.

    These values are an estimate chosen to make the linear model decay at the
    target rate, not measurements of the real robot's joints.

    Attributes
    ----------
    pivot : float
        Damping at the cable's suspension pivot, on ``theta``, N m s/rad.
    hook : float
        Damping at the hook, on ``psi - theta``, N m s/rad.
    arms : float
        Damping at each arm hinge, N m s/rad.
    damping_ratio : float
        The target ``zeta``, dimensionless.
    alpha : float
        The opening angle (both arms) at which the body modes were matched, rad.
    achieved : numpy.ndarray, shape (2,)
        Modal damping ratios of the two fixed-arm modes with these coefficients,
        dimensionless (equal to ``damping_ratio`` unless a coefficient was clipped).
    clipped : tuple of str
        Names (``"pivot"``, ``"hook"``) of coefficients that came out negative and
        were set to 0; empty when the target is met exactly.
    arm_frequency : float
        ``omega_arm`` of the free arm's pendulum about its hinge, rad/s.
    """

    pivot: float
    hook: float
    arms: float
    damping_ratio: float
    alpha: float
    achieved: np.ndarray
    clipped: tuple[str, ...]
    arm_frequency: float


def logarithmic_decrement(damping_ratio: float) -> float:
    """Natural log of the ratio of successive peaks of a damped oscillator.

    Parameters
    ----------
    damping_ratio : float
        ``zeta`` in [0, 1), dimensionless.

    Returns
    -------
    float
        ``2 pi zeta / sqrt(1 - zeta^2)``, dimensionless: one damped period
        multiplies the amplitude by ``exp(-delta)``.
    """
    return 2.0 * math.pi * damping_ratio / math.sqrt(1.0 - damping_ratio**2)


def arm_pendulum(robot: Robot) -> tuple[float, float]:
    """One arm as a compound pendulum about its hinge, the platform held still.

    Parameters
    ----------
    robot : Robot

    Returns
    -------
    inertia : float
        ``I_hinge = I_a + m_a (L/2)^2``, kg m^2.
    omega : float
        Small-oscillation angular frequency about the hanging position
        (``alpha = 180 deg``), ``sqrt(m_a g (L/2) / I_hinge)``, rad/s.
    """
    arms = robot.arms
    half = 0.5 * arms.length
    inertia = arms.inertia + arms.mass * half**2
    return inertia, math.sqrt(arms.mass * robot.gravity * half / inertia)


def _check_ratio(damping_ratio: float) -> float:
    """``damping_ratio`` as a float in (0, 1), or a ValueError naming it."""
    zeta = float(damping_ratio)
    if not (math.isfinite(zeta) and 0.0 < zeta < 1.0):
        raise ValueError(f"damping_ratio = {damping_ratio!r}: must lie in (0, 1)")
    return zeta


def _stable_modes(robot: Robot, alpha: float, model: str) -> Modes:
    """The fixed-arm modes, or a ValueError if one is unstable (no ratio exists)."""
    modes = linear_modes(robot, alpha, model=model)
    if not np.all(modes.stable):
        raise ValueError(
            f"alpha = {alpha!r} rad: the body is an inverted pendulum there "
            f"(omega^2 = {modes.omega_squared.tolist()} rad^2/s^2), so a mode has no "
            "damping ratio; choose an opening angle where r(alpha) > 0"
        )
    return modes


def _modal_rows(modes: Modes) -> tuple[np.ndarray, np.ndarray]:
    """Coefficients ``A`` and scale ``s`` with ``zeta_i = (A @ (c_p, c_h))_i / s_i``.

    ``A[i] = (v_theta^2, (v_psi - v_theta)^2)`` of mode ``i`` (dimensionless) and
    ``s_i = 2 omega_i v_i^T M0 v_i`` (kg m^2/s), so ``A c / s`` is dimensionless for
    ``c`` in N m s/rad.
    """
    theta, psi = modes.shapes
    rows = np.column_stack([theta**2, (psi - theta) ** 2])
    scale = 2.0 * modes.angular_frequencies * modes.modal_masses()
    return rows, scale


def estimate_damping(
    robot: Robot,
    *,
    damping_ratio: float = 0.02,
    alpha: float | None = None,
    model: str = "rigid-body",
) -> DampingEstimate:
    """Estimate pivot, hook and arm-hinge damping for a target modal damping ratio.

    Parameters
    ----------
    robot : Robot
        The description; its own damping values are ignored (replaced, not added).
    damping_ratio : float
        Target ``zeta`` of every mode, in (0, 1), dimensionless.
    alpha : float, optional
        Opening angle of both arms at which the body modes are matched, rad;
        defaults to the stop angle (the open robot, which swings after unfolding).
    model : {"rigid-body", "paper"}
        Model whose modes are matched.

    Returns
    -------
    DampingEstimate
        The coefficients (N m s/rad) and the ratios they achieve.

    Raises
    ------
    ValueError
        For a ratio outside (0, 1), or an opening angle at which a mode is unstable.

    Warns
    -----
    DampingWarning
        When the exact solution needs a negative coefficient: it is set to 0 and the
        other is refitted (least squares on the relative ratio errors), so the two
        modes then get different ratios, listed in the warning and in ``achieved``.
    """
    zeta = _check_ratio(damping_ratio)
    alpha = robot.arms.stop_angle if alpha is None else float(alpha)
    modes = _stable_modes(robot, alpha, model)
    rows, scale = _modal_rows(modes)
    # Row i / s_i maps (c_p, c_h) to zeta_i.
    gains = rows / scale[:, None]
    coefficients = np.linalg.solve(gains, np.full(2, zeta))
    names = ("pivot", "hook")
    clipped = tuple(name for name, value in zip(names, coefficients) if value < 0.0)
    if clipped:
        if len(clipped) == 2:
            coefficients = np.zeros(2)
        else:
            keep = 1 if clipped[0] == "pivot" else 0
            # With one coefficient c left, zeta_i = g_i c; minimising
            # sum((g_i c / zeta - 1)^2) weighs both modes' relative errors alike.
            g = gains[:, keep]
            coefficients = np.zeros(2)
            coefficients[keep] = zeta * g.sum() / (g @ g)
    achieved = gains @ coefficients
    if clipped:
        warnings.warn(
            f"damping_ratio = {zeta!r}: needs negative {' and '.join(clipped)} damping; "
            f"clipped to 0, the modes get damping ratios {achieved.tolist()} instead",
            DampingWarning,
            stacklevel=2,
        )
    inertia, omega_arm = arm_pendulum(robot)
    return DampingEstimate(
        pivot=float(coefficients[0]),
        hook=float(coefficients[1]),
        arms=2.0 * zeta * inertia * omega_arm,
        damping_ratio=zeta,
        alpha=alpha,
        achieved=achieved,
        clipped=clipped,
        arm_frequency=omega_arm,
    )


def damping_preset(
    robot: Robot, *, damping_ratio: float = 0.02, alpha: float | None = None
) -> Robot:
    """The robot with estimated viscous joint damping for a target damping ratio.

    The returned robot's ``damping.pivot``, ``damping.hook`` and ``damping.arms``
    (N m s/rad) are an **estimate** (see :func:`estimate_damping` and the module
    notes): the coefficients that give each linear mode of the open robot, and a
    free arm's swing about its hinge, the modal damping ratio ``damping_ratio``.
    They stand in for the unknown losses of the real robot (and of the paper's
    ADAMS model); they are not measured. Everything else is unchanged.

    Parameters
    ----------
    robot : Robot
        The description; its damping values are replaced.
    damping_ratio : float
        Target ``zeta``, in (0, 1), dimensionless; 0.02 halves the amplitude in
        about 5.5 periods.
    alpha : float, optional
        Opening angle at which the body modes are matched, rad; defaults to
        ``robot.arms.stop_angle``.

    Returns
    -------
    Robot
        A validated copy with the estimated damping.

    Warns
    -----
    DampingWarning
        When a coefficient had to be clipped to 0 (see :func:`estimate_damping`).
    """
    estimate = estimate_damping(robot, damping_ratio=damping_ratio, alpha=alpha)
    return robot.replace(
        **{
            "damping.pivot": estimate.pivot,
            "damping.hook": estimate.hook,
            "damping.arms": estimate.arms,
        }
    )


def _eigen_ratios(robot: Robot, alpha: float, model: str, modes: Modes) -> np.ndarray:
    """Damping ratios ``-Re(lambda) / |lambda|`` of the damped linear system.

    Each oscillating eigenvalue pair of the first-order system is matched to a
    stable undamped mode by order of ``|lambda|`` (close to ``omega_i`` for light
    damping); a mode left without a pair (overdamped or unstable) gets NaN.
    """
    system = linearise(robot, alpha, model=model)
    inverse_mass = np.linalg.inv(system.mass)
    state_matrix = np.block([
        [np.zeros((2, 2)), np.eye(2)],
        [-inverse_mass @ system.stiffness, -inverse_mass @ system.damping],
    ])
    eigenvalues = np.linalg.eigvals(state_matrix)
    pairs = sorted((lam for lam in eigenvalues if lam.imag > 0.0), key=abs)
    ratios = np.full(2, np.nan)
    stable = np.flatnonzero(modes.stable)
    if len(pairs) == stable.size:
        for index, lam in zip(stable, pairs):
            ratios[index] = -lam.real / abs(lam)
    return ratios


def modal_damping_ratios(
    robot: Robot, alpha: float, *, model: str = "rigid-body", method: str = "modal"
) -> np.ndarray:
    """Damping ratios of the fixed-arm modes, with the robot's own damping.

    Parameters
    ----------
    robot : Robot
        The description; ``C`` is taken from its equations of motion (the negative
        Jacobian of the forcing with respect to the rates), independently of the
        formula :func:`estimate_damping` uses.
    alpha : float
        Opening angle of both arms, rad.
    model : {"rigid-body", "paper"}
    method : {"modal", "eigen"}
        ``"modal"``: ``zeta_i = v_i^T C v_i / (2 omega_i v_i^T M0 v_i)`` on the
        undamped modes (what :func:`estimate_damping` matches). ``"eigen"``: from
        the eigenvalues of the damped linear system, ``-Re(lambda) / |lambda|``,
        which includes the coupling of the modes by a non-proportional ``C``.

    Returns
    -------
    numpy.ndarray, shape (2,)
        Dimensionless, in the mode order of
        :func:`siro.analysis.modes.linear_modes`; NaN for an unstable mode.
    """
    if method not in ("modal", "eigen"):
        raise ValueError(f"method = {method!r}: must be 'modal' or 'eigen'")
    modes = linear_modes(robot, alpha, model=model)
    if method == "eigen":
        return _eigen_ratios(robot, alpha, model, modes)
    damping = linearise(robot, alpha, model=model).damping
    shapes = modes.shapes
    dissipation = np.einsum("ji,jk,ki->i", shapes, damping, shapes)
    with np.errstate(invalid="ignore"):  # NaN frequency of an unstable mode stays NaN
        return dissipation / (2.0 * modes.angular_frequencies * modes.modal_masses())
