"""The compiled hybrid engine, split by concern (see :mod:`siro.simulation.hybrid`).

``records`` (flags and records), ``dynamics`` (right-hand side), ``events`` (event
functions and location), ``rigid`` (impacts and locking), ``compliant`` (contact
episodes), ``reduction`` (metrics on the fly) and ``loop`` (the integration loop).
"""
