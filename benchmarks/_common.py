"""Shared helpers of the benchmarks: timing, log-log fits, tables, machine summary."""
from __future__ import annotations

import math
import os
import platform
import signal
import sys
import time
from contextlib import contextmanager
from typing import Callable, Iterable, Sequence

import numpy as np

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def best_of(fn: Callable[[], object], repeats: int = 3, setup: Callable[[], object] | None = None):
    """(best wall time [s], result of the last call); `setup` runs untimed before every call."""
    best, out = math.inf, None
    for _ in range(repeats):
        if setup:
            setup()
        t0 = time.perf_counter()
        out = fn()
        best = min(best, time.perf_counter() - t0)
    return best, out


def timed(fn: Callable[[], object]):
    t0 = time.perf_counter()
    out = fn()
    return time.perf_counter() - t0, out


class Timeout(Exception):
    pass


@contextmanager
def time_limit(seconds: float | None):
    """Raise Timeout in the main thread after `seconds` (pure-Python work such as sympy)."""
    if not seconds or not hasattr(signal, "SIGALRM"):
        yield
        return

    def handler(signum, frame):
        raise Timeout()
    old = signal.signal(signal.SIGALRM, handler)
    signal.setitimer(signal.ITIMER_REAL, seconds)
    try:
        yield
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, old)


def loglog_slope(ns: Sequence[float], ts: Sequence[float], min_time: float = 2e-3) -> float:
    """Least-squares slope of log t against log n over the points with t >= min_time (timer
    noise dominates below); nan with fewer than two such points."""
    pts = [(n, t) for n, t in zip(ns, ts) if t is not None and np.isfinite(t) and t >= min_time]
    if len(pts) < 2:
        return float("nan")
    x = np.log([p[0] for p in pts])
    y = np.log([p[1] for p in pts])
    return float(np.polyfit(x, y, 1)[0])


def predict(ns: Sequence[float], ts: Sequence[float], n_next: float) -> float:
    """Time predicted at n_next from the last two measured points (power law), 0 if unknown."""
    pts = [(n, t) for n, t in zip(ns, ts) if t is not None and np.isfinite(t) and t > 0]
    if len(pts) < 2:
        return pts[-1][1] if pts else 0.0
    (n1, t1), (n2, t2) = pts[-2], pts[-1]
    slope = max(1.0, math.log(t2 / t1) / math.log(n2 / n1)) if t2 > 1e-3 else 1.0
    return t2 * (n_next / n2) ** slope


def fmt_time(t: float | None) -> str:
    if t is None:
        return "-"
    if isinstance(t, str):
        return t
    if not np.isfinite(t):
        return "-"
    if t < 1e-3:
        return f"{t * 1e6:.0f} us"
    if t < 1:
        return f"{t * 1e3:.1f} ms"
    return f"{t:.2f} s"


def table(headers: Sequence[str], rows: Iterable[Sequence[object]]) -> str:
    rows = [[str(c) for c in r] for r in rows]
    widths = [max(len(h), *(len(r[i]) for r in rows)) if rows else len(h) for i, h in enumerate(headers)]
    line = lambda cells: "| " + " | ".join(c.rjust(w) for c, w in zip(cells, widths)) + " |"  # noqa: E731
    sep = "|" + "|".join("-" * (w + 2) for w in widths) + "|"
    return "\n".join([line(headers), sep] + [line(r) for r in rows])


def revision() -> str:
    """git commit of the checkout, '+dirty' if the engine sources differ from it."""
    import subprocess
    try:
        head = subprocess.run(["git", "-C", ROOT, "rev-parse", "--short", "HEAD"], capture_output=True,
                              text=True, check=True).stdout.strip()
        dirty = subprocess.run(["git", "-C", ROOT, "status", "--porcelain", "--", "regshock_net", "components"],
                               capture_output=True, text=True).stdout.strip()
        return head + ("+dirty" if dirty else "")
    except Exception:
        return "unknown"


def machine() -> str:
    import numpy
    import scipy
    import sympy
    return (f"regshock_net {revision()}; python {sys.version.split()[0]}, numpy {numpy.__version__}, scipy {scipy.__version__}, "
            f"sympy {sympy.__version__}; {os.cpu_count()} CPU(s), BLAS threads "
            f"{os.environ.get('OPENBLAS_NUM_THREADS', 'default')}; {platform.platform()}")
