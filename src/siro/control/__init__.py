"""Ways out of the swing: actuators, controllers and input shapers for the robot.

Modules: :mod:`~siro.control.shaping` (ZV, ZVD and EI input shapers, their residual
vibration and insensitivity curves, and a shaper for the robot's linear modes).
This package imports nothing on its own, so importing it stays cheap.
"""
