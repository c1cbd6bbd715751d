"""What runs mean: metrics of one run, linear modes, a damping preset, Lyapunov exponents, Poincare sections.

Modules: :mod:`~siro.analysis.metrics` (what one run says about the swing),
:mod:`~siro.analysis.modes`, :mod:`~siro.analysis.damping`,
:mod:`~siro.analysis.lyapunov` and :mod:`~siro.analysis.poincare`.
"""
