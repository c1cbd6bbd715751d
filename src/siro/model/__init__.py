"""The physics of the planar robot: equations of motion M(q) q'' = f(q, q') and energy.

Nothing here knows about time. The symbolic derivation (:mod:`siro.model.derivation`)
needs sympy and is run by maintainers only; simulations call the generated numeric
code in :mod:`siro.model.generated`.
"""
