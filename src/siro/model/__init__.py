"""The physics of the planar robot: equations of motion M(q) q'' = f(q, q') and energy.

Nothing here knows about time. The symbolic derivation (:mod:`siro.model.derivation`)
and its code generator (:mod:`siro.model.codegen`) need sympy and are run by
maintainers only; simulations call the generated numeric
code in :mod:`siro.model.generated`.
"""
