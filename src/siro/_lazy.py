"""A package's public names imported on first use (PEP 562), written once for every package that wants it."""

from __future__ import annotations

import importlib
from collections.abc import Callable
from typing import Any


def lazy_names(package: str, homes: dict[str, str]) -> tuple[Callable[[str], Any], Callable[[], list[str]]]:
    """``(__getattr__, __dir__)`` for ``package``, each name of ``homes`` imported from its module when first asked for.

    Parameters
    ----------
    package : str
        The package's ``__name__``.
    homes : dict
        Each public name and the module that defines it.
    """
    namespace = importlib.import_module(package).__dict__

    def getattr_(name: str) -> Any:
        home = homes.get(name)
        if home is None:
            raise AttributeError(f"module {package!r} has no attribute {name!r}")
        module = importlib.import_module(home)
        # a subpackage named after itself (``siro.control``) is the module; a module with
        # a function of its name (``siro.simulation.simulate``) is the function
        value = getattr(module, name, module) if home == f"{package}.{name}" else getattr(module, name)
        namespace[name] = value  # looked up once: from now on an ordinary attribute
        return value

    def dir_() -> list[str]:
        return sorted({*namespace, *homes})

    return getattr_, dir_
