"""Centre of mass and inertia of the robot body, checked against physics."""

from __future__ import annotations

import math

import numpy as np
import numpy.typing as npt
import pytest
from scipy.optimize import brentq

from siro.description import Robot, default_robot
from siro.description.mass_properties import (
    body_mass,
    centre_of_mass,
    hook_to_centre_of_mass,
    inertia_about_centre_of_mass,
    inertia_about_hook,
    paper_inertia_eq5,
    sign_change_angle,
    total_mass,
)

DEG = math.pi / 180.0


def random_robot(seed: int, *, cm_at_hinges: bool = False) -> Robot:
    """A plausible robot with random geometry; arm inertia that of a thin rod."""
    rng = np.random.default_rng(seed)
    hinge_depth = float(rng.uniform(0.0, 1.0))
    changes = {
        "platform.mass": float(rng.uniform(20.0, 200.0)),
        "platform.inertia": float(rng.uniform(1.0, 30.0)),
        "platform.hinge_depth": hinge_depth,
        "platform.hinge_offset": float(rng.uniform(0.0, 0.5)),
        "platform.cm_depth": hinge_depth if cm_at_hinges else float(rng.uniform(0.0, 1.2)),
        "arms.mass": float(rng.uniform(1.0, 30.0)),
        "arms.length": float(rng.uniform(0.3, 3.0)),
        "arms.inertia": None,  # re-derived: the thin rod the brute force builds
        "arms.stop_angle": 179.0,
    }
    return default_robot().replace(**changes)


def point_cloud(
    robot: Robot, alpha1: float, alpha2: float, n_arm: int = 4000, n_ring: int = 64
) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64], npt.NDArray[np.float64]]:
    """The body as point masses ``(m, x, y)`` built from the description alone.

    Each arm is a thin rod cut into ``n_arm`` equal pieces, each a point at its
    piece's middle. The platform is a ring of ``n_ring`` equal points of radius
    ``sqrt(I_p / m_p)`` around its centre, which has exactly the platform's mass,
    centre and own inertia.
    """
    p, a = robot.platform, robot.arms
    s = (np.arange(n_arm) + 0.5) / n_arm * a.length  # distance from the hinge
    x1 = p.hinge_offset + s * math.sin(alpha1)
    y1 = -p.hinge_depth + s * math.cos(alpha1)
    x2 = -p.hinge_offset - s * math.sin(alpha2)
    y2 = -p.hinge_depth + s * math.cos(alpha2)
    phi = 2.0 * math.pi * np.arange(n_ring) / n_ring
    radius = math.sqrt(p.inertia / p.mass)
    xp = radius * np.cos(phi)
    yp = -p.cm_depth + radius * np.sin(phi)
    m = np.concatenate(
        [np.full(2 * n_arm, a.mass / n_arm), np.full(n_ring, p.mass / n_ring)]
    )
    return m, np.concatenate([x1, x2, xp]), np.concatenate([y1, y2, yp])


# --------------------------------------------------------------------------
# Masses
# --------------------------------------------------------------------------


def test_masses_of_the_default_robot() -> None:
    robot = default_robot()
    assert body_mass(robot) == 100.0
    assert total_mass(robot) == 103.0  # the hook counts only here


# --------------------------------------------------------------------------
# Against a brute-force sum over point masses
# --------------------------------------------------------------------------


@pytest.mark.parametrize("seed", range(6))
def test_against_brute_force_point_masses(seed: int) -> None:
    robot = random_robot(seed)
    rng = np.random.default_rng(100 + seed)
    alpha1 = rng.uniform(0.0, math.pi, 12)
    alpha2 = rng.uniform(0.0, math.pi, 12)
    x, y = centre_of_mass(robot, alpha1, alpha2)
    about_cm = inertia_about_centre_of_mass(robot, alpha1, alpha2)
    about_hook = inertia_about_hook(robot, alpha1, alpha2)
    for i in range(alpha1.size):
        m, px, py = point_cloud(robot, float(alpha1[i]), float(alpha2[i]))
        assert m.sum() == pytest.approx(body_mass(robot), rel=1e-12)
        xc, yc = (m * px).sum() / m.sum(), (m * py).sum() / m.sum()
        # Midpoint sums place a rod's centre exactly; its inertia is low by
        # m L^2 / (12 n^2), a relative error below 1e-7 here.
        scale = math.hypot(robot.platform.hinge_offset + robot.arms.length, 1.0)
        assert x[i] == pytest.approx(xc, abs=1e-12 * scale)
        assert y[i] == pytest.approx(yc, abs=1e-12 * scale)
        brute_hook = (m * (px**2 + py**2)).sum()
        brute_cm = (m * ((px - xc) ** 2 + (py - yc) ** 2)).sum()
        assert about_hook[i] == pytest.approx(brute_hook, rel=1e-7)
        assert about_cm[i] == pytest.approx(brute_cm, rel=1e-7)


@pytest.mark.parametrize("seed", range(4))
def test_hook_to_centre_of_mass_against_brute_force(seed: int) -> None:
    robot = random_robot(seed)
    for alpha in np.linspace(0.0, math.pi, 7):
        m, _, py = point_cloud(robot, float(alpha), float(alpha))
        r_brute = -(m * py).sum() / m.sum()
        assert hook_to_centre_of_mass(robot, alpha) == pytest.approx(r_brute, abs=1e-12)


# --------------------------------------------------------------------------
# Physical identities
# --------------------------------------------------------------------------


@pytest.mark.parametrize("seed", range(6))
def test_parallel_axis_theorem(seed: int) -> None:
    robot = random_robot(seed)
    rng = np.random.default_rng(seed)
    alpha1, alpha2 = rng.uniform(0.0, math.pi, (2, 50))
    x, y = centre_of_mass(robot, alpha1, alpha2)
    expected = inertia_about_centre_of_mass(robot, alpha1, alpha2) + body_mass(robot) * (
        x**2 + y**2
    )
    np.testing.assert_allclose(inertia_about_hook(robot, alpha1, alpha2), expected, rtol=1e-13)
    # The centre of mass is the point of least inertia.
    assert np.all(inertia_about_centre_of_mass(robot, alpha1, alpha2) <= expected)


@pytest.mark.parametrize("seed", range(4))
def test_mirror_symmetry(seed: int) -> None:
    robot = random_robot(seed)
    rng = np.random.default_rng(seed)
    alpha1, alpha2 = rng.uniform(0.0, math.pi, (2, 30))
    x, y = centre_of_mass(robot, alpha1, alpha2)
    x_swapped, y_swapped = centre_of_mass(robot, alpha2, alpha1)
    np.testing.assert_allclose(x_swapped, -x, rtol=1e-14, atol=1e-15)
    np.testing.assert_allclose(y_swapped, y, rtol=1e-14)
    for inertia in (inertia_about_centre_of_mass, inertia_about_hook):
        np.testing.assert_allclose(
            inertia(robot, alpha2, alpha1), inertia(robot, alpha1, alpha2), rtol=1e-14
        )
    # Symmetric arms keep the centre on the body axis.
    np.testing.assert_allclose(centre_of_mass(robot, alpha1, alpha1)[0], 0.0, atol=1e-15)


def test_hand_computed_default_robot() -> None:
    # m_p = 80, I_p = 12, a = c = 0.6, b = 0.3, m_a = 10, L = 1.5, I_a = 1.875.
    robot = default_robot()
    # alpha = 0: arm centres at (+-0.3, -0.6 + 0.75) = (+-0.3, 0.15).
    assert centre_of_mass(robot, 0.0, 0.0) == pytest.approx((0.0, -0.45), abs=1e-15)
    assert inertia_about_hook(robot, 0.0, 0.0) == pytest.approx(46.8, rel=1e-14)
    assert inertia_about_centre_of_mass(robot, 0.0, 0.0) == pytest.approx(26.55, rel=1e-14)
    assert hook_to_centre_of_mass(robot, 0.0) == pytest.approx(0.45, rel=1e-14)
    # alpha = 90 deg: arm centres at (+-1.05, -0.6), level with the platform's.
    right = math.pi / 2
    x, y = centre_of_mass(robot, right, right)
    assert (x, y) == pytest.approx((0.0, -0.6), abs=1e-15)
    assert inertia_about_hook(robot, right, right) == pytest.approx(73.8, rel=1e-14)
    assert inertia_about_centre_of_mass(robot, right, right) == pytest.approx(37.8, rel=1e-14)
    assert hook_to_centre_of_mass(robot, right) == pytest.approx(0.6, rel=1e-14)
    # One arm up (0), one out (90 deg): centres (0.3, 0.15) and (-1.05, -0.6).
    assert centre_of_mass(robot, 0.0, right) == pytest.approx((-0.075, -0.525), abs=1e-15)
    assert inertia_about_hook(robot, 0.0, right) == pytest.approx(60.3, rel=1e-14)
    assert inertia_about_centre_of_mass(robot, 0.0, right) == pytest.approx(32.175, rel=1e-14)


def test_hook_and_arm_inertia_enter_as_expected() -> None:
    robot = default_robot()
    heavier_hook = robot.replace(**{"cable.hook_mass": 50.0})
    # The hook is not part of the body.
    assert inertia_about_hook(heavier_hook, 0.3, 0.4) == inertia_about_hook(robot, 0.3, 0.4)
    assert centre_of_mass(heavier_hook, 0.3, 0.4) == centre_of_mass(robot, 0.3, 0.4)
    # Own inertias add once per body, independent of the angles.
    stiffer = robot.replace(**{"arms.inertia": 2.875, "platform.inertia": 13.0})
    for inertia in (inertia_about_centre_of_mass, inertia_about_hook):
        assert inertia(stiffer, 0.3, 0.4) - inertia(robot, 0.3, 0.4) == pytest.approx(3.0)


# --------------------------------------------------------------------------
# Vectorisation
# --------------------------------------------------------------------------


def test_scalars_give_floats_and_arrays_broadcast() -> None:
    robot = default_robot()
    assert isinstance(inertia_about_hook(robot, 0.1, 0.2), float)
    assert isinstance(inertia_about_centre_of_mass(robot, 0.1, 0.2), float)
    assert isinstance(hook_to_centre_of_mass(robot, 0.1), float)
    assert isinstance(paper_inertia_eq5(robot, 0.1), float)
    assert all(isinstance(v, float) for v in centre_of_mass(robot, 0.1, 0.2))

    alpha1 = np.linspace(0.0, 1.5, 5)[:, None]
    alpha2 = np.linspace(0.0, 1.5, 4)[None, :]
    grid = inertia_about_centre_of_mass(robot, alpha1, alpha2)
    x, y = centre_of_mass(robot, alpha1, 0.3)
    assert grid.shape == (5, 4)
    assert x.shape == y.shape == (5, 1)
    for i in range(5):
        for j in range(4):
            a1, a2 = float(alpha1[i, 0]), float(alpha2[0, j])
            assert grid[i, j] == pytest.approx(inertia_about_centre_of_mass(robot, a1, a2))


# --------------------------------------------------------------------------
# Where the body passes the hook
# --------------------------------------------------------------------------


def test_symmetric_distance_has_the_closed_form() -> None:
    robot = random_robot(3)
    p, a = robot.platform, robot.arms
    alpha = np.linspace(0.0, math.pi, 50)
    closed = (
        p.mass * p.cm_depth + 2 * a.mass * p.hinge_depth - a.mass * a.length * np.cos(alpha)
    ) / body_mass(robot)
    np.testing.assert_allclose(hook_to_centre_of_mass(robot, alpha), closed, rtol=1e-13)
    np.testing.assert_allclose(
        hook_to_centre_of_mass(robot, alpha), -centre_of_mass(robot, alpha, alpha)[1]
    )


def test_default_robot_always_hangs() -> None:
    robot = default_robot()
    assert sign_change_angle(robot) is None
    alpha = np.linspace(robot.arms.fold_angle, robot.arms.stop_angle, 100)
    assert np.all(hook_to_centre_of_mass(robot, alpha) > 0.0)


def inverting_robot() -> Robot:
    """Light platform, heavy long arms: folded up, the body sits above the hook."""
    return default_robot().replace(
        **{
            "platform.mass": 20.0,
            "platform.cm_depth": 0.05,
            "platform.hinge_depth": 0.1,
            "arms.mass": 30.0,
            "arms.length": 2.0,
        }
    )


def test_sign_change_angle_is_the_root() -> None:
    robot = inverting_robot()
    angle = sign_change_angle(robot)
    assert angle is not None
    # cos(alpha*) = (20 * 0.05 + 2 * 30 * 0.1) / (30 * 2) = 7 / 60.
    assert angle == pytest.approx(math.acos(7.0 / 60.0), rel=1e-14)
    assert hook_to_centre_of_mass(robot, angle) == pytest.approx(0.0, abs=1e-15)
    assert hook_to_centre_of_mass(robot, robot.arms.fold_angle) < 0.0  # inverted
    assert hook_to_centre_of_mass(robot, robot.arms.stop_angle) > 0.0  # hanging
    root = brentq(
        lambda a: hook_to_centre_of_mass(robot, a),
        robot.arms.fold_angle,
        robot.arms.stop_angle,
        xtol=1e-15,
    )
    assert angle == pytest.approx(root, abs=1e-12)


def test_sign_change_outside_the_range_is_none() -> None:
    robot = inverting_robot()
    angle = sign_change_angle(robot)
    assert angle is not None
    degrees = math.degrees(angle)  # about 83.3
    before_stop = robot.replace(**{"arms.stop_angle": degrees - 5.0})
    assert sign_change_angle(before_stop) is None
    after_fold = robot.replace(
        **{"arms.fold_angle": degrees + 1.0, "arms.release_angle": degrees + 1.0}
    )
    assert sign_change_angle(after_fold) is None


# --------------------------------------------------------------------------
# The paper's eq. (5)
# --------------------------------------------------------------------------


@pytest.mark.parametrize("seed", range(6))
def test_paper_eq5_is_low_by_2_b_ma_la_sin_alpha(seed: int) -> None:
    robot = random_robot(seed, cm_at_hinges=True)
    p, a = robot.platform, robot.arms
    la = a.length / 2
    alpha = np.linspace(0.0, math.pi, 41)
    correct = inertia_about_centre_of_mass(robot, alpha, alpha)
    paper = paper_inertia_eq5(robot, alpha)
    difference = 2 * p.hinge_offset * a.mass * la * np.sin(alpha)
    np.testing.assert_allclose(correct - paper, difference, atol=1e-12 * float(correct.max()))
    # So the correct k2 is 4 b m_a la; the rest of eq. (5) holds.
    rho = a.mass / body_mass(robot)
    i0 = p.inertia + 2 * a.inertia
    k0 = 2 * a.mass * (p.hinge_offset**2 + la**2)
    k1 = -4 * body_mass(robot) * rho**2 * la**2
    k2 = 4 * p.hinge_offset * a.mass * la
    np.testing.assert_allclose(
        correct, i0 + k0 + k1 * np.cos(alpha) ** 2 + k2 * np.sin(alpha), rtol=1e-13
    )


def test_paper_eq5_agrees_without_hinge_offset() -> None:
    robot = default_robot().replace(**{"platform.hinge_offset": 0.0})
    alpha = np.linspace(0.0, math.pi, 19)
    np.testing.assert_allclose(
        paper_inertia_eq5(robot, alpha),
        inertia_about_centre_of_mass(robot, alpha, alpha),
        rtol=1e-13,
    )


def test_paper_eq5_on_the_default_robot() -> None:
    robot = default_robot()
    # 2 b m_a la = 2 * 0.3 * 10 * 0.75 = 4.5 kg m^2 short at 90 deg.
    assert paper_inertia_eq5(robot, 0.0) == pytest.approx(26.55, rel=1e-14)
    assert paper_inertia_eq5(robot, 90 * DEG) == pytest.approx(37.8 - 4.5, rel=1e-14)
