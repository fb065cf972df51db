"""sympy, imported on first use.

The engine's core modules name sympy (symbols of element values, their expressions), but a run
rebuilt from the disk cache's numeric snapshot (sim.frozen_model) never touches it, and sympy
costs about a third of a cached command's start-up. ``sympy`` here is a stand-in whose first
attribute access imports the real module; ``loaded`` says whether that has happened, so that a
type test (is this value a sympy expression?) can answer without importing it: nothing can be a
sympy object before sympy is imported.
"""
from __future__ import annotations

import importlib
import sys
from typing import Any


class _LazySympy:
    """Attribute access imports sympy (once) and reads the attribute from it."""

    def __getattr__(self, name: str) -> Any:
        value = getattr(importlib.import_module("sympy"), name)
        setattr(self, name, value)          # later reads skip __getattr__
        return value


sympy: Any = _LazySympy()


def loaded() -> bool:
    """True once sympy is imported (by this stand-in or anyone else)."""
    return sys.modules.get("sympy") is not None


def is_sympy(value: object) -> bool:
    """True if `value` is a sympy object; never imports sympy to answer."""
    return loaded() and isinstance(value, sympy.Basic)
