"""Ctrl-C as a flag, which outlives a KeyboardInterrupt that Python swallowed.

The command line's SIGINT handler (:func:`siro.cli.common.interruptible`) raises
KeyboardInterrupt in whatever Python code runs at that moment. In a finaliser or a
weakref callback (importlib's module locks, while numba loads the engine) Python prints
"Exception ignored" and goes on, and a run of hours would start as if no key had been
pressed. So the handler also sets :data:`requested`, which the engine's waiting thread
(:func:`siro.simulation.hybrid.watched`) and the progress reports look at. Only a
command sets it, and it is clear outside one.
"""

from __future__ import annotations

import threading

__all__ = ["requested"]

#: Set by the command line's SIGINT handler; cleared when a command starts and when it ends.
requested = threading.Event()
