"""Analyses of many simulations: metrics, sweeps, modes, Lyapunov exponents, damping.

Modules: :mod:`~siro.analysis.metrics` (what one run says about the swing),
:mod:`~siro.analysis.sweep` (many runs, in parallel, into an xarray Dataset) with
:mod:`~siro.analysis.sweep_spec`, :mod:`~siro.analysis.sweep_store`,
:mod:`~siro.analysis.sweep_runner` and :mod:`~siro.analysis.backends` (``siro sweep``),
:mod:`~siro.analysis.modes`, :mod:`~siro.analysis.lyapunov`,
:mod:`~siro.analysis.poincare`, :mod:`~siro.analysis.damping` and
:mod:`~siro.analysis.paper_study` (the paper's study, reproduced and extended).
"""
