"""The points of a parameter study: full grids (linear or logarithmic), explicit lists and
Latin hypercube samples (scipy.stats.qmc). A point is a dict {parameter: value [SI]}."""
from __future__ import annotations

import itertools
import math
from dataclasses import dataclass
from typing import Mapping, Sequence

import numpy as np

from ..core.errors import AnalysisError
from ..core.limits import MAX_POINTS, check_count


@dataclass(frozen=True)
class Axis:
    """One swept parameter: `values` [SI], in order."""
    name: str
    values: tuple[float, ...]


def linear_axis(name: str, start: float, stop: float, n: int, log: bool = False) -> Axis:
    """n values from start to stop (both included), evenly spaced or logarithmically."""
    if isinstance(n, bool) or not isinstance(n, int) or n < 1:
        raise AnalysisError(f"sweep of '{name}': the number of points must be a whole number >= 1, got {n!r}")
    check_count(n, MAX_POINTS, f"the number of points of --grid {name}")
    for v in (start, stop):
        if not math.isfinite(v):
            raise AnalysisError(f"sweep of '{name}': bounds must be finite, got {start} to {stop}")
    if log:
        if start <= 0 or stop <= 0:
            raise AnalysisError(f"sweep of '{name}': a log grid needs positive bounds, got {start:g} to {stop:g}")
        values = [float(f"{v:.15g}") for v in np.geomspace(start, stop, n)]   # 200, not 200.00000000000003
    else:
        with np.errstate(over="ignore", invalid="ignore"):
            values = np.linspace(start, stop, n)
        if not np.all(np.isfinite(values)):
            raise AnalysisError(f"sweep of '{name}': the span {start:g} to {stop:g} overflows double precision")
    if n == 1:
        values = np.array([start])
    return Axis(name, tuple(float(v) for v in values))


def value_axis(name: str, values: Sequence[float]) -> Axis:
    """An axis of explicit values."""
    vals = tuple(float(v) for v in values)
    if not vals or not all(math.isfinite(v) for v in vals):
        raise AnalysisError(f"sweep of '{name}': give one or more finite values, got {list(values)!r}")
    return Axis(name, vals)


def grid(axes: Sequence[Axis]) -> list[dict[str, float]]:
    """The full grid over the axes (the last axis varies fastest)."""
    names = [a.name for a in axes]
    if len(set(names)) != len(names):
        dup = next(n for n in names if names.count(n) > 1)
        raise AnalysisError(f"parameter '{dup}' is swept twice")
    check_count(math.prod(len(a.values) for a in axes), MAX_POINTS, "the grid's number of points (axes multiplied)")
    return [dict(zip(names, combo)) for combo in itertools.product(*(a.values for a in axes))]


def latin_hypercube(ranges: Mapping[str, tuple[float, float]], n: int, seed: int | None = 0,
                    log: Sequence[str] = ()) -> list[dict[str, float]]:
    """n points of a Latin hypercube within the ranges [lo, hi] (log-uniform for names in
    `log`), reproducible for a seed."""
    if isinstance(n, bool) or not isinstance(n, int) or n < 1:
        raise AnalysisError(f"--random needs a whole number of points >= 1, got {n!r}")
    check_count(n, MAX_POINTS, "the number of --random points")
    if isinstance(seed, bool) or not (seed is None or isinstance(seed, int) and 0 <= seed < 2 ** 63):
        raise AnalysisError(f"--seed must be a whole number from 0 to 2**63 - 1, got {seed!r}")
    if not ranges:
        raise AnalysisError("a random sweep needs at least one range (--range NAME=LO:HI)")
    from scipy.stats import qmc
    names = list(ranges)
    lo = np.array([ranges[k][0] for k in names], dtype=float)
    hi = np.array([ranges[k][1] for k in names], dtype=float)
    for k, a, b in zip(names, lo, hi):
        if not (math.isfinite(a) and math.isfinite(b) and a < b):
            raise AnalysisError(f"range of '{k}' must be LO < HI, finite, got {a:g}:{b:g}")
        if k in log and a <= 0:
            raise AnalysisError(f"range of '{k}': a log range needs LO > 0, got {a:g}")
    unit = qmc.LatinHypercube(d=len(names), seed=seed).random(n)
    logs = np.array([k in log for k in names])
    out = np.where(logs, np.exp(np.log(np.where(logs, lo, 1)) + unit * (np.log(np.where(logs, hi, 2))
                                                                         - np.log(np.where(logs, lo, 1)))),
                   lo + unit * (hi - lo))
    return [dict(zip(names, map(float, row))) for row in out]


def point_key(point: Mapping[str, float], names: Sequence[str]) -> tuple[float, ...]:
    """The identity of a point over the swept names (exact floats: CSV keeps them with repr)."""
    return tuple(float(point[n]) for n in names)
