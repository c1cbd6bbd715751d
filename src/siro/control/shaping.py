"""Input shapers: impulse sequences that cancel a mode's residual vibration.

A shaper is a sequence of impulses of amplitudes ``A_i > 0`` (``sum A_i = 1``) at
times ``0 = t_0 < t_1 < ... < t_n``. Convolving a command ``r(t)`` with it gives
``u(t) = sum_i A_i r(t - t_i)``: the same final value, reached at most ``t_n`` later.

Residual vibration
------------------
A mode ``x'' + 2 zeta w x' + w^2 x = w^2 u`` answers an impulse ``A_i`` at ``t_i``
with ``A_i (w / beta) exp(-zeta w (t - t_i)) sin(w_d (t - t_i))``, where
``beta = sqrt(1 - zeta^2)`` and ``w_d = beta w``. After ``t_n`` the sum of these is
one damped sinusoid; its amplitude over that of a unit impulse given at ``t_n`` is

    V(w, zeta) = exp(-zeta w t_n) sqrt(C^2 + S^2),
    C = sum_i A_i exp(zeta w t_i) cos(w_d t_i),
    S = sum_i A_i exp(zeta w t_i) sin(w_d t_i).

The mode is linear and time invariant, so the same ratio holds for any command
(a step, a ramp, a planned opening): the residual swing of the shaped command over
that of the unshaped command delayed by ``t_n``. ``V = 1`` for no shaping.

The shapers
-----------
* **ZV** (zero vibration): two impulses with ``V(w) = 0``. The second must cancel
  the first's oscillation after half a damped period, ``t_1 = pi / w_d``, where the
  first has decayed by ``K = exp(-zeta pi / beta)``: ``A = (1, K) / (1 + K)``.
* **ZVD** (zero vibration and derivative): also ``dV/dw = 0`` at the design
  frequency. ``sum A_i exp(-s t_i)`` of a convolution is the product of the factors'
  sums, so ZV convolved with itself has a double zero at the mode:
  ``A = (1, 2K, K^2) / (1 + K)^2`` at ``0, pi / w_d, 2 pi / w_d``.
* **EI** (extra insensitive): three impulses that allow ``V = tolerance`` at the
  design frequency in exchange for a wider band of low vibration (see :func:`ei`).

Convolving two shapers multiplies their residual vibrations, so a shaper for each
mode of the robot (the cable and the body pendulum) convolved gives one for both.
"""

from __future__ import annotations

import dataclasses
import itertools
import math
from collections.abc import Callable
from typing import TYPE_CHECKING, Any

import numpy as np
import numpy.typing as npt

if TYPE_CHECKING:
    from siro.description import Robot

__all__ = ["ShapedReference", "Shaper", "ei", "robot_shaper", "zv", "zvd"]

# Amplitudes given by hand or by a solver sum to 1 only to rounding.
_SUM_TOLERANCE = 1.0e-9

# Impulse times of a convolution closer than this times max(duration, 1 s) are one
# impulse: ZV * ZV puts two at exactly T/2, which ZVD has as one.
_MERGE = 1.0e-12

# The damping ratios and tolerances over which ei() was checked to find a shaper
# with positive amplitudes (its solution branch ends beyond them), and the step of
# its continuation in the damping ratio from the closed-form undamped shaper.
_EI_DAMPING = 0.3
_EI_TOLERANCES = (1.0e-3, 0.2)
_EI_STEP = 0.02


def _check_frequency(name: str, value: float) -> float:
    """A finite angular frequency > 0 as a float, or a one-line ValueError."""
    number = float(value)
    if not (math.isfinite(number) and number > 0.0):
        raise ValueError(f"{name} = {value!r}: must be a finite angular frequency > 0 in rad/s")
    return number


def _check_damping(value: float) -> float:
    """A damping ratio in [0, 1) (an oscillating mode) as a float, or a one-line ValueError."""
    number = float(value)
    if not (math.isfinite(number) and 0.0 <= number < 1.0):
        raise ValueError(f"damping_ratio = {value!r}: must lie in [0, 1)")
    return number


def _residual_vector(
    amplitudes: np.ndarray, times: np.ndarray, frequency: npt.ArrayLike, damping_ratio: float
) -> tuple[np.ndarray, np.ndarray]:
    """``exp(-zeta w t_n) (C, S)`` of the module notes, broadcast over ``frequency``.

    The factor ``exp(-zeta w t_n)`` is taken inside the sums as
    ``exp(-zeta w (t_n - t_i)) <= 1``, which cannot overflow.
    """
    w = np.asarray(frequency, dtype=np.float64)[..., None]
    decay = amplitudes * np.exp(-damping_ratio * w * (times[-1] - times))
    phase = w * math.sqrt(1.0 - damping_ratio**2) * times
    return np.sum(decay * np.cos(phase), axis=-1), np.sum(decay * np.sin(phase), axis=-1)


@dataclasses.dataclass(frozen=True)
class Shaper:
    """A sequence of impulses that a command is convolved with.

    Attributes
    ----------
    amplitudes : tuple of float
        ``A_i``, dimensionless, each > 0, summing to 1.
    times : tuple of float
        ``t_i``, s, strictly increasing from ``t_0 = 0``; same length as ``amplitudes``.
    name : str
        A label for tables and plots, e.g. ``"ZVD"``.
    """

    amplitudes: tuple[float, ...]
    times: tuple[float, ...]
    name: str = "shaper"

    def __post_init__(self) -> None:
        amplitudes = tuple(float(a) for a in self.amplitudes)
        times = tuple(float(t) for t in self.times)
        if not amplitudes or len(times) != len(amplitudes):
            raise ValueError(
                f"times = {self.times!r}: must hold one time per amplitude "
                f"({len(amplitudes)}), at least one"
            )
        if not all(math.isfinite(a) and a > 0.0 for a in amplitudes):
            raise ValueError(f"amplitudes = {self.amplitudes!r}: must all be finite and > 0")
        if abs(math.fsum(amplitudes) - 1.0) > _SUM_TOLERANCE:
            raise ValueError(f"amplitudes = {self.amplitudes!r}: must sum to 1")
        if times[0] != 0.0 or not all(math.isfinite(t) for t in times) or any(
            later <= earlier for earlier, later in itertools.pairwise(times)
        ):
            raise ValueError(f"times = {self.times!r}: must be finite, start at 0 and increase strictly")
        object.__setattr__(self, "amplitudes", amplitudes)
        object.__setattr__(self, "times", times)

    @property
    def duration(self) -> float:
        """``t_n``, the time of the last impulse, s: how much later a command ends."""
        return self.times[-1]

    def residual_vibration(self, frequency: npt.ArrayLike, damping_ratio: float) -> np.ndarray:
        """Residual vibration ``V`` of a mode excited through this shaper.

        Parameters
        ----------
        frequency : float or array_like
            Natural (undamped) angular frequency ``w`` of the mode, rad/s, each > 0.
        damping_ratio : float
            ``zeta`` of the mode, in [0, 1), dimensionless.

        Returns
        -------
        numpy.ndarray
            ``V = exp(-zeta w t_n) sqrt(C^2 + S^2)`` (module notes), dimensionless,
            the shape of ``frequency`` (a 0-d array for a scalar): the residual
            amplitude over the unshaped command's; multiply by 100 for percent.
        """
        w = np.asarray(frequency, dtype=np.float64)
        if not np.all(np.isfinite(w) & (w > 0.0)):
            raise ValueError(f"frequency = {frequency!r}: must be finite angular frequencies > 0 in rad/s")
        cosine, sine = _residual_vector(
            np.array(self.amplitudes), np.array(self.times), w, _check_damping(damping_ratio)
        )
        return np.hypot(cosine, sine)

    def insensitivity(
        self, design_frequency: float, ratios: npt.ArrayLike, damping_ratio: float
    ) -> np.ndarray:
        """The insensitivity curve: ``V`` at true frequencies ``ratio * design_frequency``.

        Parameters
        ----------
        design_frequency : float
            The model's angular frequency the shaper was designed for, rad/s.
        ratios : array_like
            True over model frequency, dimensionless, each > 0 (0.5 to 1.5 is usual).
        damping_ratio : float
            ``zeta`` of the true mode, in [0, 1).

        Returns
        -------
        numpy.ndarray
            ``V`` (dimensionless), the shape of ``ratios``.
        """
        design = _check_frequency("design_frequency", design_frequency)
        ratio = np.asarray(ratios, dtype=np.float64)
        if not np.all(np.isfinite(ratio) & (ratio > 0.0)):
            raise ValueError(f"ratios = {ratios!r}: must be finite and > 0")
        return self.residual_vibration(ratio * design, damping_ratio)

    def convolve(self, other: Shaper) -> Shaper:
        """The shaper that applies this one and then ``other``.

        Its impulses are ``A_i B_j`` at ``t_i + s_j`` (coincident times merged), so
        its residual vibration is the product of the two at every frequency and its
        duration the sum of theirs.
        """
        times = np.add.outer(self.times, other.times).ravel()
        products = np.multiply.outer(self.amplitudes, other.amplitudes).ravel()
        order = np.argsort(times, kind="stable")
        times, products = times[order], products[order]
        starts = np.concatenate([[True], np.diff(times) > _MERGE * max(times[-1], 1.0)])
        return Shaper(
            amplitudes=tuple(np.add.reduceat(products, np.flatnonzero(starts))),
            times=tuple(times[starts]),
            name=f"{self.name} * {other.name}",
        )

    def apply(self, reference: Callable[[Any], Any], time: npt.ArrayLike) -> np.ndarray:
        """The shaped command ``sum_i A_i r(t - t_i)`` at ``time``.

        Parameters
        ----------
        reference : callable
            ``r(t)``, defined for every ``t`` (a command from rest should return its
            initial value for ``t < 0``); called with ``time - t_i``, so it must
            accept what ``time`` is. Its value may be an array or a tuple of arrays:
            a reference that returns ``(angle, rate, acceleration)`` gives the shaped
            ``(angle, rate, acceleration)``, because shaping is linear.
        time : float or array_like
            Times, s.

        Returns
        -------
        numpy.ndarray
            The shaped value, the shape of ``np.asarray(reference(time))``.
        """
        t = np.asarray(time, dtype=np.float64)
        return sum(a * np.asarray(reference(t - ti)) for a, ti in zip(self.amplitudes, self.times))

    def shape(self, reference: Callable[[Any], Any]) -> ShapedReference:
        """The shaped reference as a callable of time (see :meth:`apply`)."""
        return ShapedReference(shaper=self, reference=reference)

    def shape_samples(self, samples: npt.ArrayLike, time_step: float) -> np.ndarray:
        """Shape a command sampled on a uniform grid.

        Parameters
        ----------
        samples : array_like, shape (n,)
            ``r(k dt)`` for ``k = 0 .. n - 1``; between samples the command is taken
            as linear, before the first and after the last as held.
        time_step : float
            ``dt``, s, > 0.

        Returns
        -------
        numpy.ndarray, shape (n + m,)
            The shaped command at ``k dt``, ``m = ceil(t_n / dt)`` samples longer, so
            that it ends on the held final value.
        """
        values = np.asarray(samples, dtype=np.float64)
        step = float(time_step)
        if values.ndim != 1 or values.size == 0 or not np.all(np.isfinite(values)):
            raise ValueError(f"samples: must be a non-empty 1-D sequence of finite values, got shape {values.shape}")
        if not (math.isfinite(step) and step > 0.0):
            raise ValueError(f"time_step = {time_step!r}: must be finite and > 0 in s")
        grid = step * np.arange(values.size)
        extra = math.ceil(self.duration / step - 1.0e-9)
        return self.apply(lambda t: np.interp(t, grid, values), step * np.arange(values.size + extra))


@dataclasses.dataclass(frozen=True)
class ShapedReference:
    """A reference command convolved with a shaper, callable as ``u(t)``.

    A plain object rather than a closure, so that it pickles (for process pools)
    whenever its reference does.

    Attributes
    ----------
    shaper : Shaper
    reference : callable
        ``r(t)`` (see :meth:`Shaper.apply`).
    """

    shaper: Shaper
    reference: Callable[[Any], Any]

    def __call__(self, time: npt.ArrayLike) -> np.ndarray:
        """``sum_i A_i r(t - t_i)`` at ``time`` (s)."""
        return self.shaper.apply(self.reference, time)


def _ratio_and_half_period(frequency: float, damping_ratio: float) -> tuple[float, float]:
    """``K = exp(-zeta pi / beta)`` and half the damped period ``pi / w_d`` (s)."""
    w = _check_frequency("frequency", frequency)
    zeta = _check_damping(damping_ratio)
    beta = math.sqrt(1.0 - zeta**2)
    return math.exp(-zeta * math.pi / beta), math.pi / (w * beta)


def zv(frequency: float, damping_ratio: float = 0.0) -> Shaper:
    """The zero-vibration shaper: ``V = 0`` at the design mode, two impulses.

    Parameters
    ----------
    frequency : float
        Natural angular frequency of the mode, rad/s.
    damping_ratio : float
        Its ``zeta``, in [0, 1).

    Returns
    -------
    Shaper
        ``(1, K) / (1 + K)`` at ``0, pi / w_d``; ``1/2, 1/2`` at ``0, T/2`` undamped.
    """
    k, half = _ratio_and_half_period(frequency, damping_ratio)
    return Shaper(amplitudes=(1.0 / (1.0 + k), k / (1.0 + k)), times=(0.0, half), name="ZV")


def zvd(frequency: float, damping_ratio: float = 0.0) -> Shaper:
    """The zero-vibration-and-derivative shaper: ``V = dV/dw = 0`` at the mode.

    Parameters
    ----------
    frequency : float
        Natural angular frequency of the mode, rad/s.
    damping_ratio : float
        Its ``zeta``, in [0, 1).

    Returns
    -------
    Shaper
        ZV convolved with itself: ``(1, 2K, K^2) / (1 + K)^2`` at
        ``0, pi / w_d, 2 pi / w_d``; ``1/4, 1/2, 1/4`` at ``0, T/2, T`` undamped.
    """
    single = zv(frequency, damping_ratio)
    return dataclasses.replace(single.convolve(single), name="ZVD")


def _ei_conditions(unknowns: np.ndarray, damping_ratio: float, tolerance: float) -> np.ndarray:
    """The six EI conditions of :func:`ei`, in time ``tau = w t`` and ratio ``r = w_true / w``.

    ``unknowns = (A_0, A_1, tau_1, tau_2, r_lo, r_hi)`` with ``A_2 = 1 - A_0 - A_1``.
    Zero vibration is asked as ``C = S = 0`` rather than ``V = 0``, whose square root
    has no derivative at its zero.
    """
    a0, a1, tau1, tau2, low, high = unknowns
    amplitudes = np.array([a0, a1, 1.0 - a0 - a1])
    tau = np.array([0.0, tau1, tau2])
    low_c, low_s = _residual_vector(amplitudes, tau, low, damping_ratio)
    high_c, high_s = _residual_vector(amplitudes, tau, high, damping_ratio)
    c, s = _residual_vector(amplitudes, tau, 1.0, damping_ratio)
    # d/dr of exp(-zeta r tau_n) (C, S) at r = 1; V' = 0 where (C, S) . (C', S') = 0.
    lag = damping_ratio * (tau2 - tau)
    decay = amplitudes * np.exp(-lag)
    phase = math.sqrt(1.0 - damping_ratio**2) * tau  # also d(phase)/dr at r = 1
    dc = np.sum(decay * (-lag * np.cos(phase) - phase * np.sin(phase)))
    ds = np.sum(decay * (-lag * np.sin(phase) + phase * np.cos(phase)))
    return np.array([low_c, low_s, high_c, high_s, math.hypot(c, s) - tolerance, c * dc + s * ds])


def ei(frequency: float, damping_ratio: float = 0.0, tolerance: float = 0.05) -> Shaper:
    """The extra-insensitive shaper: ``V = tolerance`` at the mode, zero on either side.

    Parameters
    ----------
    frequency : float
        Natural angular frequency of the mode, rad/s.
    damping_ratio : float
        Its ``zeta``, in [0, 0.3].
    tolerance : float
        ``V_tol``, the residual vibration accepted at the design frequency, in
        [0.001, 0.2], dimensionless (0.05: 5 %).

    Returns
    -------
    Shaper
        Three impulses.

    Notes
    -----
    Formulation: three impulses whose vibration vanishes at two frequencies
    ``w_lo < w < w_hi`` and whose curve between them peaks at the design frequency
    with height ``V_tol``: ``V(w_lo) = V(w_hi) = 0``, ``V(w) = V_tol``,
    ``dV/dw (w) = 0``. With ``sum A_i = 1`` these are seven equations for the
    three amplitudes, two times and two zeros.

    Undamped, the symmetric shaper ``(A, 1 - 2A, A)`` at ``0, T/2, T`` gives
    ``V(r) = |2A cos(pi r) + 1 - 2A|`` at ``r = w_true / w``: ``V(1) = 4A - 1``
    sets ``A = (1 + V_tol) / 4``, ``dV/dr`` vanishes at ``r = 1`` by symmetry, and
    ``V = 0`` where ``cos(pi r) = -(1 - V_tol) / (1 + V_tol)``, once on each side:
    the closed form ``((1 + V_tol) / 4, (1 - V_tol) / 2, (1 + V_tol) / 4)``.

    Damped, the equations are solved numerically (``scipy.optimize.root``, hybrid
    Powell) from that closed form, continued in ``zeta`` in steps of at most 0.02 so
    that each solve starts near its answer. The ranges of ``damping_ratio`` and
    ``tolerance`` are those over which this was checked to find positive amplitudes;
    beyond them the three-impulse solution degenerates.
    """
    w = _check_frequency("frequency", frequency)
    zeta = _check_damping(damping_ratio)
    if zeta > _EI_DAMPING:
        raise ValueError(f"damping_ratio = {damping_ratio!r}: must lie in [0, {_EI_DAMPING:g}] for an EI shaper")
    low_tol, high_tol = _EI_TOLERANCES
    if not (math.isfinite(float(tolerance)) and low_tol <= float(tolerance) <= high_tol):
        raise ValueError(f"tolerance = {tolerance!r}: must lie in [{low_tol:g}, {high_tol:g}]")
    tol = float(tolerance)
    # Imported here: a shaper's arithmetic should not pay for scipy.optimize.
    from scipy.optimize import root

    edge = math.acos(-(1.0 - tol) / (1.0 + tol)) / math.pi
    unknowns = np.array([(1.0 + tol) / 4.0, (1.0 - tol) / 2.0, math.pi, 2.0 * math.pi, edge, 2.0 - edge])
    for step_ratio in np.linspace(0.0, zeta, max(1, math.ceil(zeta / _EI_STEP)) + 1)[1:]:
        unknowns = root(_ei_conditions, unknowns, args=(step_ratio, tol), method="hybr").x
    a0, a1, tau1, tau2, low, high = unknowns
    amplitudes = (a0, a1, 1.0 - a0 - a1)
    if (np.max(np.abs(_ei_conditions(unknowns, zeta, tol))) > 1.0e-9 or min(amplitudes) <= 0.0
            or not 0.0 < tau1 < tau2 or not low < 1.0 < high):
        raise ValueError(
            f"damping_ratio = {damping_ratio!r}, tolerance = {tolerance!r}: no three-impulse EI shaper found"
        )
    return Shaper(amplitudes=amplitudes, times=(0.0, tau1 / w, tau2 / w), name="EI")


#: The shaper constructors by name, for :func:`robot_shaper`.
_DESIGNS: dict[str, Callable[..., Shaper]] = {"zv": zv, "zvd": zvd, "ei": ei}


def robot_shaper(
    robot: Robot, alpha: float, *, design: str = "zvd", model: str = "rigid-body", **options: float
) -> Shaper:
    """One shaper for both linear modes of the robot with its arms held at ``alpha``.

    Parameters
    ----------
    robot : Robot
        The description; its damping gives each mode's ratio.
    alpha : float
        Opening angle of both arms, rad, at which the modes are taken.
    design : {"zv", "zvd", "ei"}
        The shaper for each mode.
    model : {"rigid-body", "paper"}
        The model whose modes are shaped.
    **options
        Passed on to the design (``tolerance`` for ``"ei"``).

    Returns
    -------
    Shaper
        The lower mode's shaper convolved with the higher's, from the frequencies of
        :func:`siro.analysis.modes.linear_modes` and the modal damping ratios of
        :func:`siro.analysis.damping.modal_damping_ratios`.
    """
    if design not in _DESIGNS:
        raise ValueError(f"design = {design!r}: must be one of {sorted(_DESIGNS)}")
    # Imported here: the modes load the compiled equations (numba), which the
    # shapers themselves do not need.
    from siro.analysis.damping import modal_damping_ratios
    from siro.analysis.modes import linear_modes

    modes = linear_modes(robot, alpha, model=model)
    if not np.all(modes.stable):
        raise ValueError(
            f"alpha = {alpha!r}: a mode is unstable there (omega^2 = {modes.omega_squared.tolist()} "
            "rad^2/s^2), so it has no vibration to shape"
        )
    ratios = modal_damping_ratios(robot, alpha, model=model)
    lower, higher = (
        _DESIGNS[design](w, zeta, **options) for w, zeta in zip(modes.angular_frequencies, ratios)
    )
    return lower.convolve(higher)
