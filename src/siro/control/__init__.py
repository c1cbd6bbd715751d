"""Stabilising the swing: actuators' models, shapers and controllers (issue 13).

A library layer above the simulation and the analysis: :mod:`siro.control.plant`
(the actuated robot linearised), :mod:`siro.control.shaping` (input shapers),
:mod:`siro.control.feedback` (LQR scheduled along the opening).
"""
