"""The strategies a designer can compare, each a documented object with its parameters.

A strategy turns a robot (the controller's nominal model) into the law the engine runs
(:class:`~siro.simulation.sampled_law.SampledLaw`, or ``None`` for the passive robot)
with :meth:`~Strategy.law`; :func:`design` does the same by name. Every law is sampled
at ``period`` with a zero-order hold and clipped to the robot's ``[actuators]``.

=================  ==========================================================================
name               what it does
=================  ==========================================================================
passive            nothing: the arms fall open (the paper's robot, the baseline)
driven-opening     the hinge motors open both arms together along a quintic (LQR servo)
shaped-opening     the same opening, input-shaped (ZVD) for the robot's linear modes
brake-opening      brakes instead of motors: the arms fall, held back to the same plan
trolley-lqr        the arms fall; the hanging point moves by LQR on the swing
trolley-energy     the arms fall; the hanging point follows the swing to drain its energy
hook-lock          the arms fall; once both rest on their shoulders the hook locks
combined-hook-lock the combined strategy, the hook locked once the arms are open
combined           driven opening, with LQR on the hinges and the hanging point together
=================  ==========================================================================

One strategy of issue 13 is not here yet, because the engine lacks its actuator: winch
pumping (the cable's length as an input; the model has it, :mod:`siro.model.actuation`).
The hook locks at a tick where the relative rate ``psi' - theta'`` passes zero, so that
the lock's impulse is almost nothing (:mod:`siro.simulation.engine.hook`). A shaped move of
the hanging point (:func:`siro.control.references.trolley_motion`) is no strategy for
these scenarios: it moves the robot without making it swing, but leaves a swing that
is already there as it was (superposition; see its module).
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import numpy as np

from siro.control.feedback import Tolerances, design_lqr
from siro.control.laws import feedback_law
from siro.control.references import opening_motion, reference_table
from siro.control.shaping import robot_shaper
from siro.description import Robot
from siro.simulation.sampled_law import INPUT_NAMES, STATE_NAMES, SampledLaw

__all__ = ["STRATEGIES", "Strategy", "design"]

#: The opening angles of every gain schedule, rad (from folded to past the usual stop).
_SCHEDULE = np.radians(np.linspace(0.0, 170.0, 18))


@dataclass(frozen=True)
class Strategy:
    """A way to open the robot and calm its swing.

    Attributes
    ----------
    name : str
        As :data:`STRATEGIES` and ``siro control --strategy`` know it.
    hinges : {"none", "motor", "brake"}
        What the hinge actuators are.
    trolley : {"none", "lqr", "energy"}
        What the hanging point does.
    opening : float
        Duration of the planned opening, s (with hinge actuators).
    shaper : str or None
        ``"zv"``, ``"zvd"`` or ``"ei"``: the planned opening is shaped for the robot's
        linear modes at the release angle.
    period : float
        Sampling period of the controller, s (the LQR is designed for it: a discrete
        design with a zero-order hold).
    hook : bool
        Whether the hook locks once both arms rest on their shoulders.
    energy_gain : float
        ``trolley-energy``: the hanging point's acceleration per unit of the hook's
        speed, 1/s (clipped at the limit: bang-bang for a large swing).
    tolerances : Tolerances
        What the LQR weights count against (:class:`~siro.control.feedback.Tolerances`).
    summary : str
        One line for reports.
    """

    name: str
    hinges: str = "none"
    trolley: str = "none"
    opening: float = 5.0
    shaper: str | None = None
    period: float = 0.01
    hook: bool = False
    energy_gain: float = 2.0
    tolerances: Tolerances = Tolerances()
    summary: str = ""

    def law(self, robot: Robot) -> SampledLaw | None:
        """The law the engine runs for ``robot`` (its nominal model), or ``None``: passive."""
        if self.hinges == "none" and self.trolley == "none" and not self.hook:
            return None
        arms = None
        if self.hinges != "none":
            shaper = robot_shaper(robot, robot.arms.release_angle, design=self.shaper) if self.shaper else None
            arms = opening_motion(robot, self.opening, shaper=shaper)
        reference = reference_table(arms) if arms else None
        inputs = (("tau1", "tau2") if self.hinges != "none" else ()) + (("x_p_ddot",) if self.trolley == "lqr" else ())
        if inputs:
            schedule = design_lqr(robot, _SCHEDULE, arms="driven" if self.hinges != "none" else "held",
                                  inputs=inputs, tolerances=self.tolerances, period=self.period)
            law = feedback_law(schedule, reference=reference, period=self.period, name=self.name,
                               hinges=self.hinges)
        else:
            law = _plain_law(reference, self.period, self.name, self.hinges)
        if self.trolley == "energy":
            law = _with_trolley_gains(law, robot, self)
        return dataclasses.replace(law, hook_after=0.0) if self.hook else law


def _plain_law(reference: np.ndarray | None, period: float, name: str, hinges: str) -> SampledLaw:
    """A law with no feedback yet (one schedule angle, zero gains)."""
    return SampledLaw(alphas=np.zeros(1), gains=np.zeros((1, len(INPUT_NAMES), len(STATE_NAMES))),
                      holding=np.zeros(1), reference=reference, period=period, name=name, hinges=hinges)


def _with_trolley_gains(law: SampledLaw, robot: Robot, strategy: Strategy) -> SampledLaw:
    """The energy law of the hanging point, ``x_p'' = k l theta'`` with a soft pull back
    to its centre, as gains on the engine's state."""
    gains = law.gains.copy()
    row = INPUT_NAMES.index("x_p_ddot")
    position, speed = STATE_NAMES.index("x_p"), STATE_NAMES.index("x_p_dot")
    # the hook moves at l theta'; following it (a > 0 with theta' > 0) takes the swing's
    # energy out; the centring is ten times slower than the swing
    gains[:, row, STATE_NAMES.index("theta_dot")] = -strategy.energy_gain * robot.cable.length
    centring = math.sqrt(robot.gravity / robot.cable.length) / 10.0
    gains[:, row, position], gains[:, row, speed] = centring**2, 2.0 * centring
    return SampledLaw(alphas=law.alphas, gains=gains, holding=law.holding, reference=law.reference,
                      period=law.period, hinges=law.hinges, name=law.name)


#: Every strategy by name, at its documented defaults.
STRATEGIES: dict[str, Strategy] = {s.name: s for s in (
    Strategy("passive", summary="nothing: the arms fall open (the baseline)"),
    Strategy("driven-opening", hinges="motor", summary="hinge motors open both arms along a quintic (LQR servo)"),
    Strategy("shaped-opening", hinges="motor", shaper="zvd", summary="the driven opening, ZVD-shaped"),
    Strategy("brake-opening", hinges="brake", summary="brakes hold the falling arms back to the same plan"),
    Strategy("trolley-lqr", trolley="lqr", summary="the arms fall; LQR moves the hanging point"),
    Strategy("trolley-energy", trolley="energy", summary="the arms fall; the hanging point drains the swing"),
    Strategy("hook-lock", hook=True, summary="the arms fall; the hook locks once they rest on their shoulders"),
    Strategy("combined", hinges="motor", trolley="lqr",
             summary="driven opening, LQR on the hinges and the hanging point together"),
    Strategy("combined-hook-lock", hinges="motor", trolley="lqr", hook=True,
             summary="the combined strategy, the hook locked once the arms are open"),
)}


def design(robot: Robot, strategy: str | Strategy) -> SampledLaw | None:
    """The law of a strategy for ``robot``: by name (:data:`STRATEGIES`) or as an object.

    Raises
    ------
    ValueError
        For an unknown name.
    """
    if isinstance(strategy, str):
        if strategy not in STRATEGIES:
            raise ValueError(f"strategy = {strategy!r}: must be one of {', '.join(STRATEGIES)}")
        strategy = STRATEGIES[strategy]
    if not isinstance(strategy, Strategy):
        raise ValueError(f"strategy = {strategy!r}: must be a name of STRATEGIES ({', '.join(STRATEGIES)}) "
                         "or a Strategy")
    return strategy.law(robot)
