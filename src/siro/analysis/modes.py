"""Linear modes of the robot with its arms held still: the 2-DOF double pendulum.

With both arms fixed at an opening angle ``alpha`` the robot is a double pendulum:
the hook, a point mass ``m_h`` on a cable of length ``l`` (coordinate ``theta``),
carrying the body, a rigid pendulum of mass ``M`` hinged at the hook with its centre
of mass a signed distance ``r(alpha)`` below it (coordinate ``psi``). Linearised about
``theta = psi = 0`` the motion obeys

    M0 x'' + C x' + K x = 0,        x = (theta, psi)  [rad],

with ``M0`` the reduced mass matrix at the equilibrium [kg m^2], ``K`` the negative
Jacobian of the reduced forcing with respect to the angles [N m/rad] and ``C`` the
negative Jacobian with respect to the rates [N m s/rad]. All three are taken from
the generated equations of motion (:func:`siro.model.equations.mass_and_forcing`),
not from a formula, so that the modes follow whatever model variant is chosen; for
the rigid-body model ``K = diag((m_h + M) g l, M g r)`` and
``M0 = [[(m_h + M) l^2, M l r], [M l r, I_cm + M r^2]]``.

The undamped modes solve ``K v = omega^2 M0 v``. When ``r(alpha) > 0`` both
``omega^2`` are positive (the hanging equilibrium). When ``r(alpha) < 0`` the body
is an inverted pendulum on the hook, ``K`` is indefinite and one ``omega^2`` is
negative: that mode is unstable and grows like ``exp(sigma t)`` with
``sigma = sqrt(-omega^2)``; it is reported with that growth rate and a NaN frequency.

Conventions
-----------
* Modes are ordered by ``omega^2``, ascending, so an unstable mode comes first.
  Sorted eigenvalues of a symmetric-definite pencil are continuous in the
  parameters, which keeps a sweep's ``mode`` index continuous; the physical
  character of mode 0 can still change across a sweep (see ``label``).
* Mode shapes are columns ``(theta, psi)`` scaled so that the component of largest
  magnitude is exactly ``+1``. (A "theta = 1" scaling would blow up for the body
  mode, whose cable component is small.)
* Each mode is labelled by the coordinate that holds most of its potential energy
  (``K`` is diagonal, so ``K_00 v_theta^2`` and ``K_11 v_psi^2`` split it exactly;
  magnitudes are used so that an unstable mode is labelled too): ``"cable"`` or
  ``"body"``; and by the relative sign of its two components: ``"in-phase"``
  (cable and body turn the same way), ``"anti-phase"`` or, when one component
  vanishes (``r = 0`` decouples the two), ``"uncoupled"``.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Iterator
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt
import scipy.linalg
import xarray as xr

from siro.description import Robot
from siro.description.mass_properties import hook_to_centre_of_mass
from siro.model.equations import FIXED, MODEL_IDS, mass_and_forcing, structural_basis
from siro.model.parameters import parameter_vector

__all__ = [
    "COORDINATES",
    "LinearSystem",
    "Modes",
    "linear_modes",
    "linearise",
    "modes_against_cable_length",
    "modes_along_opening",
]

#: The fixed-arm coordinates, in the order of every vector and matrix row here.
COORDINATES: tuple[str, str] = ("theta", "psi")

#: The fixed-arm structural basis J, shape (4, 2): q' = J (theta', psi').
_BASIS: np.ndarray = structural_basis(FIXED)

# Step of the finite differences, rad and rad/s. With the fourth-order stencil below
# the truncation error is about h^4 / 30 relative (3e-14) and the rounding error
# about eps / h (2e-13), both far below the 1e-10 the tests ask for. The stencil is
# exact for polynomials of degree <= 4, so the rate Jacobian (the forcing is linear
# plus quadratic in the rates) carries rounding error only.
_STEP: float = 1.0e-3

# A mode shape component below this (after scaling the largest to 1) counts as zero
# when its phase is named: r = 0 decouples the coordinates only up to rounding.
_UNCOUPLED: float = 1.0e-12


# eq=False: the fields are arrays, whose == is elementwise, so a generated __eq__
# would raise instead of answering; identity is the honest equality here.
@dataclass(frozen=True, eq=False)
class LinearSystem:
    """The fixed-arm robot linearised about ``theta = psi = 0``.

    ``mass @ x'' + damping @ x' + stiffness @ x = 0`` for ``x = (theta, psi)`` in rad.

    Attributes
    ----------
    alpha : float
        Opening angle of both arms, rad.
    model : str
        Model variant, ``"rigid-body"`` or ``"paper"``.
    mass : numpy.ndarray, shape (2, 2)
        ``M0``, the reduced mass matrix at the equilibrium, kg m^2 (rows and
        columns theta, psi).
    stiffness : numpy.ndarray, shape (2, 2)
        ``K = -d(J^T f)/d(theta, psi)`` at zero rates, N m/rad, symmetrised.
    damping : numpy.ndarray, shape (2, 2)
        ``C = -d(J^T f)/d(theta', psi')`` at the equilibrium, N m s/rad.
    """

    alpha: float
    model: str
    mass: np.ndarray
    stiffness: np.ndarray
    damping: np.ndarray


@dataclass(frozen=True, eq=False)
class Modes:
    """Undamped linear modes of the fixed-arm robot at one opening angle.

    Arrays of shape (2,) are indexed by mode, ordered by ``omega_squared``
    ascending; ``shapes`` holds one mode per column.

    Attributes
    ----------
    alpha : float
        Opening angle of both arms, rad.
    model : str
        Model variant.
    mass, stiffness : numpy.ndarray, shape (2, 2)
        ``M0`` (kg m^2) and ``K`` (N m/rad) of the linearisation, rows and columns
        (theta, psi).
    omega_squared : numpy.ndarray, shape (2,)
        Eigenvalues of ``K v = omega^2 M0 v``, rad^2/s^2; negative for an unstable
        mode.
    frequencies : numpy.ndarray, shape (2,)
        ``sqrt(omega^2) / (2 pi)``, Hz; NaN for an unstable mode.
    growth_rates : numpy.ndarray, shape (2,)
        ``sqrt(-omega^2)``, 1/s, for an unstable mode (its amplitude grows like
        ``exp(rate t)``); 0 for a stable one.
    shapes : numpy.ndarray, shape (2, 2)
        Mode shapes as columns, rows (theta, psi), dimensionless (rad per rad),
        each scaled so that its largest-magnitude component is +1.
    cable_share : numpy.ndarray, shape (2,)
        Fraction of each mode's potential energy (in magnitude) stored by the cable
        coordinate, ``|K_00| v_theta^2 / (|K_00| v_theta^2 + |K_11| v_psi^2)``.
    dominant : tuple of str
        ``"cable"`` where ``cable_share > 0.5``, else ``"body"``.
    phase : tuple of str
        ``"in-phase"``, ``"anti-phase"`` or ``"uncoupled"``.
    """

    alpha: float
    model: str
    mass: np.ndarray
    stiffness: np.ndarray
    omega_squared: np.ndarray
    frequencies: np.ndarray
    growth_rates: np.ndarray
    shapes: np.ndarray
    cable_share: np.ndarray
    dominant: tuple[str, ...]
    phase: tuple[str, ...]

    @property
    def labels(self) -> tuple[str, ...]:
        """One label per mode, e.g. ``"cable, in-phase"`` or ``"body, anti-phase"``."""
        return tuple(f"{d}, {p}" for d, p in zip(self.dominant, self.phase))

    @property
    def stable(self) -> np.ndarray:
        """Whether each mode oscillates (``omega^2 > 0``), bool array of shape (2,)."""
        return self.omega_squared > 0.0

    @property
    def angular_frequencies(self) -> np.ndarray:
        """``sqrt(omega^2)``, rad/s, shape (2,); NaN for an unstable mode."""
        return 2.0 * math.pi * self.frequencies

    @property
    def periods(self) -> np.ndarray:
        """``1 / frequency``, s, shape (2,); NaN for an unstable mode."""
        return 1.0 / self.frequencies

    def modal_masses(self) -> np.ndarray:
        """``v_i^T M0 v_i`` for the scaled shapes, kg m^2, shape (2,)."""
        return np.einsum("ji,jk,ki->i", self.shapes, self.mass, self.shapes)


def _read_only(array: np.ndarray) -> np.ndarray:
    """Mark an array read-only, so that a frozen result cannot be changed in place."""
    array.setflags(write=False)
    return array


def _model_id(model: str) -> int:
    """The generated model's integer id, with a readable error for a bad name."""
    if model not in MODEL_IDS:
        raise ValueError(f"model = {model!r}: must be one of {sorted(MODEL_IDS)}")
    return MODEL_IDS[model]


def _reduced_forcing(
    model_id: int, p: np.ndarray, alpha: float, angles: np.ndarray, rates: np.ndarray
) -> np.ndarray:
    """``J^T f`` at ``q = (theta, psi, alpha, alpha)``, arms at rest, N m, shape (2,)."""
    q = np.array([angles[0], angles[1], alpha, alpha], dtype=np.float64)
    qd = np.array([rates[0], rates[1], 0.0, 0.0], dtype=np.float64)
    _, forcing = mass_and_forcing(model_id, q, qd, p)
    return _BASIS.T @ forcing


def _negative_jacobian(
    model_id: int, p: np.ndarray, alpha: float, *, with_respect_to: str
) -> np.ndarray:
    """``-d(J^T f)/dx`` at the equilibrium by a fourth-order central difference.

    ``with_respect_to`` is ``"angles"`` (giving K, N m/rad) or ``"rates"`` (giving C,
    N m s/rad). Shape (2, 2): row = equation, column = coordinate.
    """
    zero = np.zeros(2)
    jacobian = np.empty((2, 2))
    for column in range(2):
        step = np.zeros(2)
        step[column] = _STEP

        def at(k: float) -> np.ndarray:
            if with_respect_to == "angles":
                return _reduced_forcing(model_id, p, alpha, k * step, zero)
            return _reduced_forcing(model_id, p, alpha, zero, k * step)

        derivative = (8.0 * (at(1.0) - at(-1.0)) - (at(2.0) - at(-2.0))) / (12.0 * _STEP)
        jacobian[:, column] = -derivative
    return jacobian


def linearise(robot: Robot, alpha: float, *, model: str = "rigid-body") -> LinearSystem:
    """Linearise the fixed-arm robot about its equilibrium ``theta = psi = 0``.

    Parameters
    ----------
    robot : Robot
        The description (its damping values give ``C``).
    alpha : float
        Opening angle at which both arms are held, rad.
    model : {"rigid-body", "paper"}
        Which generated equations to linearise.

    Returns
    -------
    LinearSystem
        ``M0`` (kg m^2), ``K`` (N m/rad) and ``C`` (N m s/rad), each (2, 2).

    Notes
    -----
    ``theta = psi = 0`` is an equilibrium for every ``alpha`` because symmetric
    arms keep the body's centre of mass on its axis. ``K`` is the Hessian of the
    potential energy, hence symmetric; it is symmetrised to remove the difference
    quotients' rounding so that the eigenproblem is exactly symmetric.
    """
    model_id = _model_id(model)
    alpha = float(alpha)
    if not math.isfinite(alpha):
        raise ValueError(f"alpha = {alpha!r}: must be a finite angle in rad")
    p = parameter_vector(robot)
    q0 = np.array([0.0, 0.0, alpha, alpha])
    mass, _ = mass_and_forcing(model_id, q0, np.zeros(4), p)
    reduced_mass = _BASIS.T @ mass @ _BASIS
    stiffness = _negative_jacobian(model_id, p, alpha, with_respect_to="angles")
    damping = _negative_jacobian(model_id, p, alpha, with_respect_to="rates")
    return LinearSystem(
        alpha=alpha,
        model=model,
        mass=_read_only(0.5 * (reduced_mass + reduced_mass.T)),
        stiffness=_read_only(0.5 * (stiffness + stiffness.T)),
        damping=_read_only(damping),
    )


def _scale_shapes(vectors: np.ndarray) -> np.ndarray:
    """Scale each column so that its largest-magnitude component is +1."""
    scaled = np.empty_like(vectors)
    for i in range(vectors.shape[1]):
        column = vectors[:, i]
        scaled[:, i] = column / column[np.argmax(np.abs(column))]
    return scaled


def linear_modes(robot: Robot, alpha: float, *, model: str = "rigid-body") -> Modes:
    """Undamped linear modes of the robot with both arms held at ``alpha``.

    Parameters
    ----------
    robot : Robot
        The description; its damping is ignored here (see
        :func:`siro.analysis.damping.modal_damping_ratios`).
    alpha : float
        Opening angle of both arms, rad.
    model : {"rigid-body", "paper"}
        Which generated equations to linearise.

    Returns
    -------
    Modes
        Frequencies (Hz), ``omega^2`` (rad^2/s^2), growth rates (1/s), scaled mode
        shapes and labels of the two modes, ordered by ``omega^2`` ascending. An
        inverted body (``r(alpha) < 0``) gives one mode with ``omega^2 < 0``, a NaN
        frequency and a positive growth rate.
    """
    system = linearise(robot, alpha, model=model)
    # M0 is positive definite (a kinetic energy), so the symmetric-definite solver
    # applies whatever the sign of K; its eigenvalues come back ascending.
    omega_squared, vectors = scipy.linalg.eigh(system.stiffness, system.mass)
    shapes = _scale_shapes(vectors)
    stable = omega_squared > 0.0
    frequencies = np.where(stable, np.sqrt(np.abs(omega_squared)) / (2.0 * math.pi), np.nan)
    growth_rates = np.where(stable, 0.0, np.sqrt(np.abs(omega_squared)))
    # K is diagonal in theory; its off-diagonal terms are rounding, so only the
    # diagonal enters the energy split.
    cable_energy = abs(system.stiffness[0, 0]) * shapes[0] ** 2
    body_energy = abs(system.stiffness[1, 1]) * shapes[1] ** 2
    cable_share = cable_energy / (cable_energy + body_energy)
    dominant = tuple("cable" if share > 0.5 else "body" for share in cable_share)
    phase = tuple(
        "uncoupled"
        if min(abs(shapes[0, i]), abs(shapes[1, i])) < _UNCOUPLED
        else ("in-phase" if shapes[0, i] * shapes[1, i] > 0.0 else "anti-phase")
        for i in range(2)
    )
    return Modes(
        alpha=system.alpha,
        model=model,
        mass=system.mass,
        stiffness=system.stiffness,
        omega_squared=_read_only(omega_squared),
        frequencies=_read_only(frequencies),
        growth_rates=_read_only(growth_rates),
        shapes=_read_only(shapes),
        cable_share=_read_only(cable_share),
        dominant=dominant,
        phase=phase,
    )


#: Units and meaning of the per-mode variables of the sweep datasets.
_MODE_VARIABLES: dict[str, dict[str, str]] = {
    "frequency": {"units": "Hz", "long_name": "natural frequency (NaN: unstable mode)"},
    "omega_squared": {"units": "rad^2/s^2", "long_name": "eigenvalue of K v = omega^2 M0 v"},
    "growth_rate": {"units": "1/s", "long_name": "exponential growth rate (0: stable mode)"},
    "shape_theta": {"units": "1", "long_name": "cable component of the mode shape"},
    "shape_psi": {"units": "1", "long_name": "body component of the mode shape"},
    "cable_share": {"units": "1", "long_name": "share of potential energy in the cable coordinate"},
    "label": {"units": "", "long_name": "dominant coordinate and relative phase"},
}

_NORMALISATION = "each mode shape scaled so that its largest-magnitude component is +1"


def _stack(modes: list[Modes], dim: str) -> dict[str, tuple[tuple[str, str], np.ndarray, dict[str, str]]]:
    """The per-mode variables of a sweep, each of shape (len(modes), 2)."""
    columns = {
        "frequency": np.array([m.frequencies for m in modes]),
        "omega_squared": np.array([m.omega_squared for m in modes]),
        "growth_rate": np.array([m.growth_rates for m in modes]),
        "shape_theta": np.array([m.shapes[0] for m in modes]),
        "shape_psi": np.array([m.shapes[1] for m in modes]),
        "cable_share": np.array([m.cable_share for m in modes]),
        "label": np.array([m.labels for m in modes], dtype=str),
    }
    return {name: ((dim, "mode"), values, _MODE_VARIABLES[name]) for name, values in columns.items()}


def _as_grid(values: Iterable[float] | npt.ArrayLike, name: str, unit: str) -> np.ndarray:
    """A 1-D float array of finite sweep values, or a ValueError naming it."""
    if isinstance(values, Iterator):  # numpy cannot read a generator directly
        values = list(values)
    grid = np.atleast_1d(np.asarray(values, dtype=np.float64))
    if grid.ndim != 1 or grid.size == 0 or not np.all(np.isfinite(grid)):
        raise ValueError(f"{name}: must be a non-empty 1-D sequence of finite values in {unit}")
    return grid


def modes_along_opening(
    robot: Robot, alphas: Iterable[float] | npt.ArrayLike, *, model: str = "rigid-body"
) -> xr.Dataset:
    """Linear modes at each of a sequence of fixed opening angles.

    Parameters
    ----------
    robot : Robot
    alphas : array_like, shape (n,)
        Opening angles of both arms, rad.
    model : {"rigid-body", "paper"}

    Returns
    -------
    xarray.Dataset
        Dimensions ``(alpha, mode)`` with ``mode = 0, 1`` (ordered by ``omega^2``).
        Variables ``frequency`` [Hz], ``omega_squared`` [rad^2/s^2],
        ``growth_rate`` [1/s], ``shape_theta``, ``shape_psi``, ``cable_share`` [1],
        ``label`` (str), and ``r`` [m] (the hook-to-centre-of-mass distance
        ``r(alpha)``, dimension ``alpha``). Coordinates ``alpha`` [rad] and
        ``alpha_deg`` [deg]. Units in each variable's ``attrs``.
    """
    grid = _as_grid(alphas, "alphas", "rad")
    modes = [linear_modes(robot, alpha, model=model) for alpha in grid]
    variables = _stack(modes, "alpha")
    variables["r"] = (
        ("alpha",),
        np.asarray(hook_to_centre_of_mass(robot, grid), dtype=np.float64).reshape(grid.shape),
        {"units": "m", "long_name": "hook to body centre of mass, positive downward"},
    )
    return xr.Dataset(
        variables,
        coords={
            "alpha": ("alpha", grid, {"units": "rad", "long_name": "opening angle of both arms"}),
            "alpha_deg": ("alpha", np.degrees(grid), {"units": "deg"}),
            "mode": ("mode", np.arange(2)),
        },
        attrs={"model": model, "normalisation": _NORMALISATION, "robot_toml": robot.to_toml()},
    )


def modes_against_cable_length(
    robot: Robot,
    lengths: Iterable[float] | npt.ArrayLike,
    alpha: float,
    *,
    model: str = "rigid-body",
) -> xr.Dataset:
    """Linear modes of the robot at one opening angle for a sequence of cable lengths.

    Parameters
    ----------
    robot : Robot
        The description; only its ``cable.length`` is changed.
    lengths : array_like, shape (n,)
        Cable lengths, m (each must be positive).
    alpha : float
        Opening angle of both arms, rad.
    model : {"rigid-body", "paper"}

    Returns
    -------
    xarray.Dataset
        Dimensions ``(cable_length, mode)``; the variables of
        :func:`modes_along_opening` except ``r``, which is a scalar here
        (it does not depend on the cable), as are ``alpha`` [rad] and
        ``alpha_deg`` [deg].
    """
    grid = _as_grid(lengths, "lengths", "m")
    # Robot.replace validates, so a non-positive length is reported by the robot rules.
    modes = [
        linear_modes(robot.replace(**{"cable.length": float(length)}), alpha, model=model)
        for length in grid
    ]
    variables = _stack(modes, "cable_length")
    return xr.Dataset(
        variables,
        coords={
            "cable_length": ("cable_length", grid, {"units": "m"}),
            "mode": ("mode", np.arange(2)),
            "alpha": ((), float(alpha), {"units": "rad", "long_name": "opening angle of both arms"}),
            "alpha_deg": ((), math.degrees(float(alpha)), {"units": "deg"}),
            "r": ((), float(hook_to_centre_of_mass(robot, float(alpha))),
                  {"units": "m", "long_name": "hook to body centre of mass, positive downward"}),
        },
        attrs={"model": model, "normalisation": _NORMALISATION, "robot_toml": robot.to_toml()},
    )
