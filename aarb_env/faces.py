"""Package faces that import on demand. A room's ``__init__`` names what it exports and the module each name lives
in; a name is imported from its module at its first use (PEP 562), so importing one module of a room does not
import the whole room (the compiled kernels, python-control, matplotlib, torch)."""

from __future__ import annotations

import importlib
import sys


def lazy_exports(package: str, exports: dict[str, list[str]]):
    """``(__getattr__, __dir__, __all__)`` for the ``__init__`` of ``package``: ``exports`` maps each module (its
    name inside the package) to the public names it exports."""
    where = {name: f"{package}.{module}" for module, names in exports.items() for name in names}

    def __getattr__(name: str):
        if name not in where:
            raise AttributeError(f"module {package!r} has no attribute {name!r}")
        value = getattr(importlib.import_module(where[name]), name)
        setattr(sys.modules[package], name, value)
        return value

    def __dir__() -> list[str]:
        return sorted(set(vars(sys.modules[package])) | set(where))

    return __getattr__, __dir__, sorted(where)
