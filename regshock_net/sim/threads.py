"""BLAS threads for the engine's small matrices: one. On matrices of ten to a few hundred
rows a multi-threaded BLAS spends more time waking threads than computing (2 to 5x slower
here, and erratic), so runs hold BLAS to a single thread for their duration (threadpoolctl),
and give the user's setting back afterwards."""
from __future__ import annotations

import contextlib
import functools
from typing import Callable, Iterator, TypeVar

F = TypeVar("F", bound=Callable)
_depth = 0


@contextlib.contextmanager
def single_threaded_blas() -> Iterator[None]:
    """Hold BLAS (OpenBLAS, MKL, BLIS) to one thread inside the block (re-entrant, cheap when
    nested)."""
    global _depth
    if _depth:
        _depth += 1
        try:
            yield
        finally:
            _depth -= 1
        return
    controller = _controller()
    limits = contextlib.nullcontext() if controller is None else controller.limit(limits=1, user_api="blas")
    _depth += 1
    try:
        with limits:
            yield
    finally:
        _depth -= 1


@functools.cache
def _controller():
    """threadpoolctl's view of the loaded BLAS libraries, inspected once (about 1 ms), after
    scipy.linalg has loaded its own BLAS (the wheels of numpy and scipy each bring one)."""
    import scipy.linalg  # noqa: F401  (loads its BLAS before the controller looks)
    try:
        from threadpoolctl import ThreadpoolController
    except ImportError:                              # pragma: no cover - a base dependency
        return None
    return ThreadpoolController()


def small_matrices(fn: F) -> F:
    """Decorator: run `fn` with single-threaded BLAS."""
    @functools.wraps(fn)
    def wrapper(*args, **kwargs):
        with single_threaded_blas():
            return fn(*args, **kwargs)
    return wrapper  # type: ignore[return-value]
