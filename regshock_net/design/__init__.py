"""design: device-specific design procedures built on the engine (thesis chapter 7's MMR shock
absorber designed for a vehicle). A layer between io and cli. Imports io, analyses, sim,
symbolic and core; only cli imports it, and ``import regshock_net`` does not load it.

The package is also callable, ``regshock_net.design(spec, catalogue, ...)``, which runs
``vehicle_design.design`` (the chapter 7 procedure), so ``rn.design`` stays one name whether
it was reached as the function or as this package.
"""
from __future__ import annotations

import sys
import types
from typing import Any


def design(*args: Any, **kwargs: Any):
    """Thesis chapter 7's design procedure: see ``vehicle_design.design``."""
    from .vehicle_design import design as run
    return run(*args, **kwargs)


class _CallablePackage(types.ModuleType):
    """This package, callable as its ``design`` function."""

    def __call__(self, *args: Any, **kwargs: Any):
        return design(*args, **kwargs)


sys.modules[__name__].__class__ = _CallablePackage
