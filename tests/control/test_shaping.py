"""Input shapers: zero (or tolerated) vibration at the design mode, by the closed form and by simulation.

The independent check is a time simulation of the damped linear mode
``x'' + 2 zeta w x' + w^2 x = w^2 u(t)`` from rest, driven by the shaped command and
integrated by SciPy between the command's breakpoints. After the command has settled,
``e = x - 1`` is a free damped oscillation ``a exp(-zeta w t) cos(w_d t + phi)``, whose
envelope is exactly ``hypot(e, (e' + zeta w e) / w_d)``. The residual vibration is the
shaped run's envelope at ``t`` over the unshaped step's at ``t - t_n``.
"""

from __future__ import annotations

import itertools
import math
import subprocess
import sys

import numpy as np
import pytest
from scipy.integrate import solve_ivp
from scipy.optimize import minimize_scalar

from siro.analysis.damping import damping_preset
from siro.analysis.modes import linear_modes
from siro.control.shaping import Shaper, ei, robot_shaper, zv, zvd
from siro.description import default_robot

DEG = math.pi / 180
DESIGNS = {"zv": zv, "zvd": zvd, "ei": ei}
#: (w in rad/s, zeta): undamped, the robot's 2 %, and heavier damping within EI's range.
MODES = [(2.0, 0.0), (0.7, 0.02), (5.0, 0.1), (1.3, 0.25)]


def _mode_state(w: float, zeta: float, command, breaks: list[float], end: float) -> np.ndarray:
    """(x, x') at ``end`` of the mode driven by ``command(t)`` from rest, in pieces between ``breaks``."""
    def rhs(t, y):
        return [y[1], w * w * (float(command(t)) - y[0]) - 2.0 * zeta * w * y[1]]

    edges = sorted({0.0, *(b for b in breaks if 0.0 < b < end), end})
    state = np.zeros(2)
    for start, stop in itertools.pairwise(edges):
        state = solve_ivp(rhs, (start, stop), state, method="DOP853", rtol=1e-12, atol=1e-14).y[:, -1]
    return state


def _envelope(w: float, zeta: float, state: np.ndarray) -> float:
    """Amplitude ``a exp(-zeta w t)`` of the free oscillation about x = 1 through ``state``."""
    error = state[0] - 1.0
    return math.hypot(error, (state[1] + zeta * w * error) / (w * math.sqrt(1.0 - zeta**2)))


def _staircase(shaper: Shaper):
    """The shaped unit step, built from the impulses alone: the sum of the A_i already given."""
    times, levels = np.array(shaper.times), np.cumsum(shaper.amplitudes)
    return lambda t: levels[np.searchsorted(times, t, side="right") - 1] if t >= 0.0 else 0.0


def simulated_residual(shaper: Shaper, w: float, zeta: float) -> float:
    """Residual vibration of the mode ``(w, zeta)`` under the shaped step, from the time simulation."""
    after = 1.37 * 2.0 * math.pi / w  # any time after the last impulse will do
    end = shaper.duration + after
    shaped = _envelope(w, zeta, _mode_state(w, zeta, _staircase(shaper), list(shaper.times), end))
    unshaped = _envelope(w, zeta, _mode_state(w, zeta, lambda t: 1.0, [], after))
    return shaped / unshaped


@pytest.mark.parametrize(("w", "zeta"), MODES)
@pytest.mark.parametrize("name", ["zv", "zvd"])
def test_zero_vibration_at_the_design_mode(name, w, zeta):
    shaper = DESIGNS[name](w, zeta)
    assert shaper.residual_vibration(w, zeta) < 1e-12
    assert simulated_residual(shaper, w, zeta) < 1e-8


@pytest.mark.parametrize(("w", "zeta"), MODES)
@pytest.mark.parametrize("tolerance", [0.05, 0.1])
def test_ei_leaves_its_tolerance_at_a_peak_between_two_zeros(w, zeta, tolerance):
    shaper = ei(w, zeta, tolerance)
    assert shaper.residual_vibration(w, zeta) == pytest.approx(tolerance, abs=1e-9)
    assert simulated_residual(shaper, w, zeta) == pytest.approx(tolerance, abs=1e-8)
    h = 1e-4  # central difference: truncation ~ h^2 V''' / 6, about 1e-8 here
    slope = (shaper.residual_vibration(w * (1 + h), zeta) - shaper.residual_vibration(w * (1 - h), zeta)) / (2 * h)
    assert abs(slope) < 1e-6
    assert shaper.residual_vibration(w * np.array([0.98, 1.02]), zeta).max() < tolerance
    for side in ((0.5, 1.0), (1.0, 1.6)):
        lowest = minimize_scalar(lambda r: float(shaper.insensitivity(w, r, zeta)), bounds=side,
                                 method="bounded", options={"xatol": 1e-10})
        assert lowest.fun < 1e-6, side


@pytest.mark.parametrize(("w", "zeta"), MODES)
def test_zvd_is_flat_at_the_design_frequency_where_zv_is_not(w, zeta):
    # V = |R| has a corner at a simple zero, so look at each side's one-sided slope:
    # ZV's is finite (pi/2 undamped), ZVD's double zero makes it O(h).
    h = 1e-5
    for design, flat in ((zvd, True), (zv, False)):
        shaper = design(w, zeta)
        slopes = np.abs(shaper.insensitivity(w, [1 - h, 1 + h], zeta) - shaper.residual_vibration(w, zeta)) / h
        assert (slopes.max() < 1e-3) if flat else (slopes.min() > 0.5), (design.__name__, slopes)


@pytest.mark.parametrize("name", DESIGNS)
def test_simulated_insensitivity_curve_follows_the_closed_form(name):
    w, zeta = 1.8, 0.05
    shaper = DESIGNS[name](w, zeta)
    ratios = np.linspace(0.5, 1.5, 21)
    simulated = [simulated_residual(shaper, r * w, zeta) for r in ratios]
    np.testing.assert_allclose(simulated, shaper.insensitivity(w, ratios, zeta), rtol=0, atol=1e-8)
    # The curve is not trivially small: off design the residual is a sizeable share.
    assert max(simulated) > 0.1


def test_undamped_shapers_are_the_textbook_ones():
    w = 3.0
    period = 2 * math.pi / w
    cases = {
        zv(w): ((0.5, 0.5), (0.0, period / 2)),
        zvd(w): ((0.25, 0.5, 0.25), (0.0, period / 2, period)),
        # EI: (1 + V)/4, (1 - V)/2, (1 + V)/4 = 0.2625, 0.475, 0.2625 for V = 5 %.
        ei(w, 0.0, 0.05): ((0.2625, 0.475, 0.2625), (0.0, period / 2, period)),
    }
    for shaper, (amplitudes, times) in cases.items():
        np.testing.assert_allclose(shaper.amplitudes, amplitudes, rtol=0, atol=1e-12)
        np.testing.assert_allclose(shaper.times, times, rtol=1e-12, atol=0)


def test_damped_zv_cancels_the_first_impulse_after_half_a_damped_period():
    # zeta = 0.1: beta = sqrt(0.99) = 0.994987, the first impulse's swing decays by
    # K = exp(-0.1 pi / 0.994987) = 0.729248 in half a damped period pi / (w beta).
    w, zeta = 2.0, 0.1
    shaper = zv(w, zeta)
    assert shaper.amplitudes[1] / shaper.amplitudes[0] == pytest.approx(0.729248, abs=1e-6)
    assert shaper.duration == pytest.approx(math.pi / (2.0 * 0.994987), rel=1e-6)


@pytest.mark.parametrize("shaper", [zv(1.0, 0.3), zvd(2.0, 0.05), ei(0.5, 0.2, 0.1),
                                    zvd(1.0, 0.02).convolve(ei(4.0, 0.02))])
def test_amplitudes_are_positive_and_sum_to_one_from_time_zero(shaper):
    assert math.fsum(shaper.amplitudes) == pytest.approx(1.0, abs=1e-12)
    assert min(shaper.amplitudes) > 0 and shaper.times[0] == 0.0
    assert np.all(np.diff(shaper.times) > 0)


def _band(shaper: Shaper, zeta: float, level: float = 0.05) -> float:
    """Width of the run of ratios around 1 where V <= level (grid step 1e-5)."""
    ratios = np.linspace(0.5, 1.5, 100_001)
    inside = shaper.insensitivity(1.0, ratios, zeta) <= level * (1 + 1e-6)
    centre = 50_000
    low = centre - np.argmin(inside[centre::-1])
    high = centre + np.argmin(inside[centre:])
    return ratios[high - 1] - ratios[low + 1]


def test_insensitivity_bands_widen_from_zv_to_zvd_to_ei():
    # Undamped, r = w_true / w (hand derivation):
    #   ZV:  V = |cos(pi r / 2)| <= 0.05      for r >= (2/pi) acos(0.05)       = 0.96816
    #   ZVD: V = cos^2(pi r / 2) <= 0.05      for r >= (2/pi) acos(sqrt 0.05)  = 0.85643
    #   EI:  V = |0.525 cos(pi r) + 0.475| <= 0.05 for cos(pi r) <= -0.85/1.05, r >= 0.80027
    # each band symmetric about r = 1, so widths 0.0637, 0.2871 and 0.3995.
    expected = {
        "zv": 2 * (1 - 2 / math.pi * math.acos(0.05)),
        "zvd": 2 * (1 - 2 / math.pi * math.acos(math.sqrt(0.05))),
        "ei": 2 * (1 - math.acos(-0.85 / 1.05) / math.pi),
    }
    assert expected == pytest.approx({"zv": 0.0637, "zvd": 0.2871, "ei": 0.3995}, abs=1e-4)
    for name, width in expected.items():
        assert _band(DESIGNS[name](1.0), 0.0) == pytest.approx(width, abs=3e-5), name
    damped = [_band(DESIGNS[name](1.0, 0.05), 0.05) for name in ("zv", "zvd", "ei")]
    assert damped[0] < damped[1] < damped[2]


def test_convolved_shaper_multiplies_the_residuals_and_silences_both_modes():
    slow, fast, zeta = (0.9, 0.02), (4.1, 0.02), 0.02
    both = zv(*slow).convolve(zvd(*fast))
    frequencies = np.linspace(0.3, 6.0, 40)
    np.testing.assert_allclose(
        both.residual_vibration(frequencies, zeta),
        zv(*slow).residual_vibration(frequencies, zeta) * zvd(*fast).residual_vibration(frequencies, zeta),
        rtol=1e-12, atol=1e-15,
    )
    assert both.duration == pytest.approx(zv(*slow).duration + zvd(*fast).duration, rel=1e-14)
    for w in (slow[0], fast[0]):
        assert simulated_residual(both, w, zeta) < 1e-8
    # Coincident impulses merge: ZV * ZV is ZVD, three impulses, not four.
    twice = zv(1.3, 0.1).convolve(zv(1.3, 0.1))
    np.testing.assert_allclose(twice.amplitudes, zvd(1.3, 0.1).amplitudes, rtol=1e-14)
    np.testing.assert_allclose(twice.times, zvd(1.3, 0.1).times, rtol=1e-14)


def _smooth_step(width: float):
    """(r, r', r'') of a C1 smooth step 3s^2 - 2s^3 from 0 to 1 over [0, width]."""
    def reference(t):
        s = np.clip(np.asarray(t, dtype=float) / width, 0.0, 1.0)
        inside = (s > 0) & (s < 1)
        return (3 * s**2 - 2 * s**3, inside * 6 * s * (1 - s) / width, inside * (6 - 12 * s) / width**2)
    return reference


def test_shaped_reference_leaves_no_residual_swing_and_keeps_its_derivatives():
    w, zeta, width = 2.5, 0.02, 0.8
    reference = _smooth_step(width)
    shaper = zvd(w, zeta)
    shaped = shaper.shape(reference)
    breaks = [t + d for t in shaper.times for d in (0.0, width)]
    end = shaper.duration + width + 3.0
    residual = _envelope(w, zeta, _mode_state(w, zeta, lambda t: shaped(t)[0], breaks, end))
    unshaped = _envelope(w, zeta, _mode_state(w, zeta, lambda t: reference(t)[0], [width], end - shaper.duration))
    assert unshaped > 0.1 and residual < 1e-8 * unshaped
    # Shaping is linear, so the shaped rate is the shaped angle's derivative.
    t, h = np.linspace(0.1, 2.5, 9), 1e-6
    np.testing.assert_allclose((shaped(t + h)[0] - shaped(t - h)[0]) / (2 * h), shaped(t)[1], atol=1e-7)


def test_a_ramp_is_delayed_by_the_shapers_centroid():
    # sum A_i (t - t_i) = t - sum A_i t_i: undamped ZV delays by T/4.
    w = 2.0
    shaper = zv(w)
    t = np.linspace(2.0, 5.0, 7)
    np.testing.assert_allclose(shaper.apply(lambda s: s, t), t - math.pi / (2 * w), rtol=1e-14)


def test_sampled_command_is_shaped_like_the_continuous_one():
    shaper, step = zvd(3.0, 0.05), 0.01
    reference = _smooth_step(0.5)
    samples = reference(step * np.arange(80))[0]
    shaped = shaper.shape_samples(samples, step)
    assert shaped.size == 80 + math.ceil(shaper.duration / step)
    # Linear interpolation between samples: second-order accurate, error ~ dt^2 r'' / 8.
    np.testing.assert_allclose(shaped, shaper.apply(lambda t: reference(t)[0], step * np.arange(shaped.size)),
                               atol=2e-4)
    assert shaped[0] == 0.0 and shaped[-1] == pytest.approx(1.0, abs=1e-12)


def test_robot_shaper_silences_both_linear_modes():
    robot = damping_preset(default_robot(), damping_ratio=0.02)
    alpha = robot.arms.stop_angle
    modes = linear_modes(robot, alpha)
    for design in DESIGNS:
        shaper = robot_shaper(robot, alpha, design=design)
        # EI tolerates 5 % at its own mode, times the other factor's V (<= 1) there.
        ceiling = 0.05 if design == "ei" else 1e-9
        assert np.all(shaper.residual_vibration(modes.angular_frequencies, 0.02) <= ceiling + 1e-9)
    # Off the modes the shaper does let vibration through: the check above is not empty.
    assert robot_shaper(robot, alpha).residual_vibration(1.2 * modes.angular_frequencies, 0.02).min() > 0.01


def test_robot_shaper_refuses_an_unstable_mode():
    # Heavy long arms on a light platform: the folded body is an inverted pendulum
    # (the robot of tests/analysis/test_modes.py, r < 0 below 82.8 deg).
    inverted = default_robot().replace(**{
        "platform.mass": 10.0, "platform.inertia": 0.5, "platform.hinge_depth": 0.1,
        "platform.cm_depth": None, "arms.mass": 20.0, "arms.length": 2.0, "arms.inertia": None,
    })
    with pytest.raises(ValueError, match=r"^alpha = .*: a mode is unstable"):
        robot_shaper(inverted, 2.0 * DEG)


@pytest.mark.parametrize(("call", "message"), [
    (lambda: zv(0.0), r"^frequency = 0.0: must be a finite angular frequency > 0 in rad/s$"),
    (lambda: zvd(float("nan")), r"^frequency = nan: "),
    (lambda: zv(1.0, 1.0), r"^damping_ratio = 1.0: must lie in \[0, 1\)$"),
    (lambda: zvd(1.0, -0.1), r"^damping_ratio = -0.1: "),
    (lambda: ei(1.0, 0.35), r"^damping_ratio = 0.35: must lie in \[0, 0.3\] for an EI shaper$"),
    (lambda: ei(1.0, 0.0, 0.5), r"^tolerance = 0.5: must lie in \[0.001, 0.2\]$"),
    (lambda: Shaper((0.5, 0.6), (0.0, 1.0)), r"^amplitudes = \(0.5, 0.6\): must sum to 1$"),
    (lambda: Shaper((1.5, -0.5), (0.0, 1.0)), r"^amplitudes = .*: must all be finite and > 0$"),
    (lambda: Shaper((0.5, 0.5), (0.1, 1.0)), r"^times = \(0.1, 1.0\): must be finite, start at 0"),
    (lambda: Shaper((0.5, 0.5), (0.0, 0.0)), r"^times = .*increase strictly$"),
    (lambda: Shaper((0.5, 0.5), (0.0,)), r"^times = \(0.0,\): must hold one time per amplitude"),
    (lambda: zv(1.0).residual_vibration(-2.0, 0.0), r"^frequency = -2.0: "),
    (lambda: zv(1.0).insensitivity(1.0, [0.5, 0.0], 0.0), r"^ratios = \[0.5, 0.0\]: must be finite and > 0$"),
    (lambda: zv(1.0).insensitivity(0.0, [0.5], 0.0), r"^design_frequency = 0.0: "),
    (lambda: zv(1.0).shape_samples([0.0, 1.0], 0.0), r"^time_step = 0.0: must be finite and > 0 in s$"),
    (lambda: zv(1.0).shape_samples([[0.0]], 0.1), r"^samples: must be a non-empty 1-D sequence"),
    (lambda: robot_shaper(default_robot(), 1.0, design="zvdd"), r"^design = 'zvdd': must be one of"),
])
def test_bad_input_is_named_in_one_line(call, message):
    with pytest.raises(ValueError, match=message) as caught:
        call()
    assert "\n" not in str(caught.value)


def test_importing_the_shapers_loads_neither_numba_nor_scipy_optimize():
    code = ("import sys, siro.control.shaping\n"
            "bad = [m for m in ('numba', 'scipy.optimize', 'siro.analysis') if m in sys.modules]\n"
            "assert not bad, bad\n")
    subprocess.run([sys.executable, "-c", code], check=True)
