"""The linear plant: the passive modes' matrices, the equivalence principle, the holding torque."""

from __future__ import annotations

import numpy as np
import pytest

from siro.analysis.modes import linearise
from siro.control.plant import linear_plant
from siro.description import default_robot
from siro.model.equations import (
    INDEPENDENT,
    RIGID_BODY,
    constrained_accelerations,
    mass_and_forcing,
    structural_basis,
)
from siro.model.parameters import parameter_vector

ALPHAS = np.deg2rad([2.0, 45.0, 100.0])


@pytest.mark.parametrize("alpha", ALPHAS)
def test_held_arms_swing_as_the_passive_linear_modes_say(alpha):
    """theta'' and psi'' rows of A are -M0^-1 K of the passive model's linearisation."""
    robot = default_robot()
    plant = linear_plant(robot, alpha)
    passive = linearise(robot, alpha)
    n = len(plant.states) // 2
    swing = plant.a[n:n + 2, :2]
    np.testing.assert_allclose(swing, -np.linalg.solve(passive.mass, passive.stiffness), rtol=1e-6, atol=1e-6)


@pytest.mark.parametrize("arms, inputs", [("held", ("x_p_ddot",)), ("driven", ("tau1", "tau2", "x_p_ddot"))])
def test_a_trolley_acceleration_is_a_tilt_of_gravity(arms, inputs):
    """Pivot acceleration a = horizontal gravity -a: the robot rests tilted by -a/g,
    every angle alike, so A x_eq + B a = 0 in every acceleration row but the trolley's."""
    robot = default_robot()
    for alpha in ALPHAS:
        plant = linear_plant(robot, alpha, arms=arms, inputs=inputs)
        n = len(plant.states) // 2
        tilted = np.zeros(2 * n)
        tilted[:2] = -1.0 / robot.gravity
        accelerations = plant.a @ tilted + plant.b[:, inputs.index("x_p_ddot")]
        trolley = plant.states.index("x_p_dot")
        np.testing.assert_allclose(np.delete(accelerations, trolley), 0.0, atol=1e-7)
        assert accelerations[trolley] == pytest.approx(1.0)


def test_the_holding_torque_is_the_stop_reaction_of_a_locked_arm():
    """Holding an arm still takes the torque a stop would give it (the passive solve's residual)."""
    robot = default_robot()
    p = parameter_vector(robot)
    for alpha in ALPHAS:
        plant = linear_plant(robot, alpha, arms="driven", inputs=("tau1", "tau2"))
        q = np.array([0.0, 0.0, alpha, alpha])
        mass, forcing = mass_and_forcing(RIGID_BODY, q, np.zeros(4), p)
        _, residual = constrained_accelerations(mass, forcing, structural_basis(INDEPENDENT),
                                                np.array([True, True, False, False]), np.zeros(4))
        assert plant.holding_torque == pytest.approx(residual[2], rel=1e-9)


def test_a_differential_hinge_torque_tilts_the_body_the_opposite_way():
    """Arms as reaction wheels: opening arm 1 (clockwise, -z) pushes the body counter-clockwise."""
    plant = linear_plant(default_robot(), np.deg2rad(60.0), arms="driven", inputs=("tau1", "tau2"))
    psi_ddot = plant.states.index("psi_dot")
    assert plant.b[psi_ddot, 0] > 0.0
    assert plant.b[psi_ddot, 1] == pytest.approx(-plant.b[psi_ddot, 0])


@pytest.mark.parametrize("kwargs, message", [
    ({"arms": "loose"}, "arms = 'loose'"),
    ({"inputs": ("winch",)}, "inputs = ('winch',)"),
    ({"inputs": ("tau1",)}, "hinge torques need arms = 'driven'"),
    ({"inputs": ()}, "non-empty subset"),
])
def test_bad_plant_arguments_are_named(kwargs, message):
    with pytest.raises(ValueError, match=message.replace("(", r"\(").replace(")", r"\)")):
        linear_plant(default_robot(), 1.0, **kwargs)
