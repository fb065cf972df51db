"""core.lazy_sympy: the stand-in imports sympy on first attribute access, and its type test
answers without importing it (nothing is a sympy object before sympy is imported)."""
from __future__ import annotations

import subprocess
import sys

from regshock_net.core.lazy_sympy import is_sympy, loaded, sympy

CODE = """import sys
from regshock_net.core.lazy_sympy import is_sympy, loaded, sympy
assert not loaded() and not is_sympy(1.0) and 'sympy' not in sys.modules
x = sympy.Symbol('x')
assert loaded() and is_sympy(x) and sympy.Symbol is sys.modules['sympy'].Symbol
"""


def test_sympy_is_imported_on_first_use_only():
    subprocess.run([sys.executable, "-c", CODE], check=True, timeout=120)
    assert not is_sympy(2) and is_sympy(sympy.Integer(2)) and loaded()
