"""Shared by every test folder (tests/README.md).

The test files sit in one folder per layer (tests/core, tests/sim, ...) without __init__.py,
so pytest imports each by its basename (basenames are unique: tests/core/test_every_module_is_tested.py
checks it). This file puts tests/ itself on sys.path, so that every folder can import the shared
``helpers`` (paths and small assertions) and the independent ``reference`` solvers.
"""
from __future__ import annotations

import sys
from pathlib import Path

import pytest

_TESTS = str(Path(__file__).resolve().parent)
if _TESTS not in sys.path:
    sys.path.insert(0, _TESTS)

from helpers import MODELS, NETLISTS, ROOT  # noqa: E402

# The suite runs the numpy reference path unless told otherwise: under the default `auto` a long
# session would turn the compiled kernels on part-way (after AUTO_EVENTS events), and which tests
# ran compiled would depend on their order. tests/sim/test_kernels.py runs both paths on purpose;
# `REGSHOCK_KERNELS=numba python -m pytest` runs everything compiled.
import os  # noqa: E402
os.environ.setdefault("REGSHOCK_KERNELS", "numpy")


@pytest.fixture(scope="session")
def root() -> Path:
    """The repository's root folder."""
    return ROOT


@pytest.fixture(scope="session")
def models() -> Path:
    """models/: the shipped netlists."""
    return MODELS


@pytest.fixture(scope="session")
def netlists() -> Path:
    """tests/netlists/: the tests' own netlists."""
    return NETLISTS
