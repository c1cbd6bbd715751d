"""Ways out of the swing: actuators' models, controllers and input shapers (issue 13).

A library layer above the simulation and the analysis: :mod:`~siro.control.plant`
(the actuated robot linearised about the hanging equilibrium),
:mod:`~siro.control.feedback` (LQR scheduled along the opening),
:mod:`~siro.control.shaping` (ZV, ZVD and EI input shapers, their residual vibration
and insensitivity curves, and a shaper for the robot's linear modes). This package
imports nothing on its own, so importing it stays cheap.
"""
