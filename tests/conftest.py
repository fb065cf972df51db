"""Shared by every test folder (tests/README.md).

The test files sit in one folder per layer (tests/core, tests/sim, ...) without __init__.py,
so pytest imports each by its basename (basenames are unique: tests/core/test_every_module_is_tested.py
checks it). This file puts tests/ itself on sys.path, so that every folder can import the shared
``helpers`` (paths and small assertions) and the independent ``reference`` solvers.
"""
from __future__ import annotations

import os
import shutil
import sys
import tempfile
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
os.environ.setdefault("REGSHOCK_KERNELS", "numpy")

_CACHE_ENV = "REGSHOCK_CACHE_DIR"      # core.disk_cache.ENV_DIR
_cache_state: dict[str, str | None] = {}


def pytest_configure(config):
    """Point the engine's disk cache (core.disk_cache) at a fresh folder of this test process (one
    per pytest-xdist worker: each runs this hook), before collection, so that the modules that
    copy os.environ for their subprocesses at import copy it too: no test reads or writes the
    user's own cache."""
    _cache_state["before"] = os.environ.get(_CACHE_ENV)
    _cache_state["dir"] = tempfile.mkdtemp(prefix="regshock_test_cache_")
    os.environ[_CACHE_ENV] = _cache_state["dir"]
    os.environ.pop("REGSHOCK_NO_CACHE", None)


def pytest_unconfigure(config):
    folder = _cache_state.pop("dir", None)
    if folder:
        shutil.rmtree(folder, ignore_errors=True)
    before = _cache_state.pop("before", None)
    if before is None:
        os.environ.pop(_CACHE_ENV, None)
    else:
        os.environ[_CACHE_ENV] = before


@pytest.fixture(scope="session", autouse=True)
def every_engine_module_imported() -> None:
    """Import every module of regshock_net before the first test of this process. Hypothesis
    draws some examples from the constants of the local modules loaded so far, so without this
    a property test's examples would depend on which tests a pytest-xdist worker happened to run
    before it (a failure in CI that a lone run of the file does not show)."""
    import importlib
    import pkgutil

    import regshock_net
    for info in pkgutil.walk_packages(regshock_net.__path__, "regshock_net."):
        if not info.name.endswith("__main__"):
            importlib.import_module(info.name)


@pytest.fixture(scope="session", autouse=True)
def disk_cache_dir() -> Path:
    """The disk cache folder of this test process (set by pytest_configure); fails if a test
    module moved it elsewhere."""
    folder = Path(_cache_state["dir"])
    assert os.environ.get(_CACHE_ENV) == str(folder), "the tests' disk cache must stay in their temporary folder"
    return folder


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
