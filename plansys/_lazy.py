"""Lazy re-exports for a package's ``__init__`` (PEP 562): a public name loads its
submodule on first access and is then cached in the package. Standard library only."""

from __future__ import annotations

from collections.abc import Callable, Mapping
from importlib import import_module
from typing import Any


def lazy_getattr(package: str, where: Mapping[str, str], namespace: dict) -> Callable[[str], Any]:
    """The module ``__getattr__`` of ``package``: ``where`` maps a public name to the
    submodule defining it; the loaded value is stored in ``namespace`` (the package's
    ``globals()``), so later accesses do not come back here."""

    def __getattr__(name: str) -> Any:
        mod = where.get(name)
        if mod is None:
            raise AttributeError(f"module {package!r} has no attribute {name!r}")
        value = getattr(import_module(f"{package}.{mod}"), name)
        namespace[name] = value
        return value

    return __getattr__
