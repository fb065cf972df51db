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
    try:
        from threadpoolctl import threadpool_limits
    except ImportError:                              # pragma: no cover - a base dependency
        limits = contextlib.nullcontext()
    else:
        limits = threadpool_limits(limits=1, user_api="blas")
    _depth += 1
    try:
        with limits:
            yield
    finally:
        _depth -= 1


def small_matrices(fn: F) -> F:
    """Decorator: run `fn` with single-threaded BLAS."""
    @functools.wraps(fn)
    def wrapper(*args, **kwargs):
        with single_threaded_blas():
            return fn(*args, **kwargs)
    return wrapper  # type: ignore[return-value]
