"""Bounded work (issue 20 item 4): the size of every expansion is known before it is done and
refused over its limit with a LimitError that names the limit. Each value is documented in
docs/reference.md, "Limits and safety"."""
from __future__ import annotations

import math
import os

from .errors import LimitError

__all__ = ["MAX_ELEMENTS", "MAX_POINTS", "MAX_LIST_ROWS", "MAX_RECORD_LINES", "MAX_COMBINATIONS",
           "MAX_ROAD_SINE_METRES", "MIN_DURATION", "MAX_T_END", "MAX_FREQUENCY", "cpu_count", "check_count",
           "check_workers", "check_road_size", "time_window_problem"]

MAX_ELEMENTS = 500                # elements of a netlist after every subcircuit is expanded
MAX_POINTS = 1_000_000            # points of a study: grid (axes multiplied), --random N
MAX_LIST_ROWS = MAX_POINTS        # rows of a --list points file
MAX_RECORD_LINES = 1_000_000      # lines of a measured record
MAX_COMBINATIONS = 100_000        # catalogue combinations screened by `design`
MAX_ROAD_SINE_METRES = 1e7        # ISO 8608 road: length [m] x number of sines
MIN_DURATION = 1e-9               # s: the shortest run or averaging window (events are located to
                                  # 1e-10 max(1 s, t): a shorter run cannot be resolved)
MAX_T_END = 1e9                   # s: about 30 years; beyond it event times lose their resolution
MAX_FREQUENCY = 1e12              # Hz: the highest frequency a response is evaluated at (s^n of a
                                  # network's polynomial stays in double precision)


def check_count(count: float, limit: float, what: str, hint: str = "") -> None:
    """LimitError if `count` (computed before the work) is over `limit`."""
    if count > limit:
        shown = f"{count:.3g}" if count >= 1e15 else f"{int(count):,}"
        raise LimitError(f"{what} is {shown}, over the limit of {int(limit):,}{'; ' + hint if hint else ''} "
                         f"(docs/reference.md, Limits and safety)")


def time_window_problem(t_end: float, average_from: float | None = None) -> str | None:
    """What is wrong with a run to `t_end` [s] averaged from `average_from` [s], or None: each
    must be finite, t_end in [MIN_DURATION, MAX_T_END], the window at least MIN_DURATION."""
    if not (isinstance(t_end, (int, float)) and math.isfinite(t_end) and MIN_DURATION <= t_end <= MAX_T_END):
        return f"t_end must be a time from {MIN_DURATION:g} s to {MAX_T_END:g} s, got {t_end!r}"
    if average_from is None:
        return None
    if not (math.isfinite(average_from) and 0 <= average_from < t_end):
        return f"average_from = {average_from!r} must lie in [0, t_end = {t_end:g})"
    if t_end - average_from < MIN_DURATION:
        return (f"the averaging window [{average_from:g}, {t_end:g}] s is shorter than {MIN_DURATION:g} s, "
                f"the engine's time resolution")
    return None


def cpu_count() -> int:
    """CPUs this process may run on."""
    try:
        return len(os.sched_getaffinity(0)) or 1
    except (AttributeError, OSError):     # pragma: no cover - not Linux
        return os.cpu_count() or 1


def check_workers(workers: int | None, force: bool = False) -> int | None:
    """Worker processes: at most the CPU count unless `force` (each worker holds a copy of the
    model; 100 of them took 8 GB)."""
    if workers is not None and not force and workers > cpu_count():
        raise LimitError(f"--workers {workers}: more than the {cpu_count()} CPUs of this machine; give at most "
                         f"{cpu_count()}, or add --force-workers (docs/reference.md, Limits and safety)")
    return workers


def check_road_size(length: float, n_frequencies: int) -> None:
    """An ISO 8608 road of `length` m from `n_frequencies` sines: the work of a run over it
    grows with their product."""
    check_count(length * n_frequencies, MAX_ROAD_SINE_METRES,
                f"the ISO 8608 road's length x sines ({length:g} m x {n_frequencies})",
                "a shorter road gives the same statistics")
