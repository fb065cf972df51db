"""Optimal design (issue 12 part 4): search a design space of lead, gear ratio, flywheel inertia
and load resistance around chosen parts, rank feasibility first and power second, with an
optional ride-comfort limit, and give the Pareto front of power against weighted acceleration.

Points are evaluated by `evaluate_points`, a plain loop (or `executor.map`): the one place to
swap in the generic sweep runner (regshock_net.analyses.sweep) once it exists.
"""
from __future__ import annotations

import itertools
import math
from dataclasses import dataclass, field
from typing import Any, Callable, Iterable, Sequence

from .constraints import Candidate, evaluate_candidate, with_performance
from .netlist import netlist_text
from .performance import exact_performance
from .spec import DesignError, DesignSpec

__all__ = ["DesignPoint", "Evaluated", "Optimum", "design_space", "evaluate_points", "optimise", "pareto_front"]


@dataclass(frozen=True)
class DesignPoint:
    """Lead [m], gear ratio, flywheel inertia [kg m^2] and load [ohm]; r_load None: the load
    that gives the target damping ratio."""
    lead: float
    gear_ratio: float
    j_flywheel: float
    r_load: float | None = None


@dataclass
class Evaluated:
    """A point with its candidate (constraints, performance) and its comfort value."""
    point: DesignPoint
    candidate: Candidate
    comfort: float | None = None
    comfort_limit: float | None = None

    @property
    def comfort_ok(self) -> bool:
        return self.comfort_limit is None or (self.comfort is not None and self.comfort <= self.comfort_limit)

    @property
    def feasible(self) -> bool:
        return self.candidate.feasible and self.comfort_ok

    @property
    def power(self) -> float:
        return self.candidate.performance.p_load

    def to_json(self) -> dict:
        return {**vars(self.point), "r_load": self.candidate.values.r_load, "power": self.power,
                "efficiency": self.candidate.performance.efficiency, "comfort": self.comfort,
                "feasible": self.feasible, "violated": [k.key for k in self.candidate.constraints if not k.holds]
                + ([] if self.comfort_ok else ["comfort"])}


@dataclass
class Optimum:
    """Every evaluated point, ranked feasible first then by power; `best` is the first."""
    ranked: list[Evaluated]
    pareto: list[Evaluated] = field(default_factory=list)

    @property
    def best(self) -> Evaluated:
        return self.ranked[0]

    @property
    def feasible(self) -> bool:
        return self.best.feasible


def design_space(lead: Sequence[float], gear_ratio: Sequence[float], j_flywheel: Sequence[float],
                 r_load: Sequence[float] | None = None) -> list[DesignPoint]:
    """The grid of every combination of the given values (SI)."""
    loads: Iterable[float | None] = r_load if r_load is not None else [None]
    return [DesignPoint(*p) for p in itertools.product(lead, gear_ratio, j_flywheel, loads)]


def evaluate_points(points: Sequence[Any], evaluate: Callable[[Any], Any], executor: Any = None) -> list:
    """evaluate(point) for every point, in order: a loop, or executor.map (a
    concurrent.futures executor or anything with that map) when one is given."""
    if executor is None:
        return [evaluate(p) for p in points]
    return list(executor.map(evaluate, points))


def _comfort_value(cand: Candidate, comfort: str | Callable[[Candidate], float]) -> float | None:
    if callable(comfort):
        return float(comfort(cand))
    if comfort == "wk_rms":
        return cand.performance.weighted_acceleration_rms
    if comfort == "rms":
        return cand.performance.body_acceleration_rms
    raise DesignError(f"comfort must be 'wk_rms', 'rms' or a callable(candidate) -> m/s^2, got {comfort!r}")


@dataclass(frozen=True)
class _Evaluator:
    """Evaluates one DesignPoint around fixed parts (picklable, for process executors)."""
    spec: DesignSpec
    base: Candidate
    method: str
    comfort: Any
    comfort_limit: float | None
    damping_tolerance: float

    def __call__(self, point: DesignPoint) -> Evaluated:
        b = self.base
        cand = evaluate_candidate(self.spec, b.screw, b.bearing, b.mmr, b.generator, b.flywheel, lead=point.lead,
                                  gear_ratio=point.gear_ratio, j_flywheel=point.j_flywheel, r_load=point.r_load,
                                  damping_tolerance=self.damping_tolerance)
        if self.method == "exact":
            text = netlist_text("optimise", "design point", self.spec.vehicle, self.spec.road, cand.values)
            cand = with_performance(self.spec, cand, exact_performance(text, self.spec.vehicle, comfort=True),
                                    point.r_load is not None, self.damping_tolerance)
        value = _comfort_value(cand, self.comfort) if self.comfort_limit is not None or self.comfort else None
        return Evaluated(point, cand, value, self.comfort_limit)


def optimise(spec: DesignSpec, base: Candidate, points: Sequence[DesignPoint], *, method: str = "linear",
             comfort: str | Callable[[Candidate], float] = "wk_rms", comfort_limit: float | None = None,
             damping_tolerance: float = 0.02, executor: Any = None) -> Optimum:
    """Evaluate every point around the parts of `base` (its screw geometry, bearing, MMR
    module and generator), with the closed-form linear model or the exact simulation
    (method 'exact'), and rank them: feasible first, then most load power. comfort_limit
    [m/s^2] caps the comfort metric (W_k-weighted RMS body acceleration by default). When a
    point gives r_load, its damping ratio must lie within damping_tolerance of the target."""
    if method not in ("linear", "exact"):
        raise DesignError(f"method must be 'linear' or 'exact', got {method!r}")
    if not points:
        raise DesignError("the design space is empty: give at least one value of each variable")
    evaluate = _Evaluator(spec, base, method, comfort, comfort_limit, damping_tolerance)
    done = evaluate_points(list(points), evaluate, executor)
    if comfort_limit is not None and any(e.comfort is None for e in done):
        raise DesignError("the comfort limit needs a comfort value for every point; with method 'exact' the "
                          "W_k metric comes from ..analyses.comfort, which is not available")
    ranked = sorted(done, key=lambda e: (not e.feasible, -e.power, e.candidate.worst.utilisation))
    front = [e for e in done if e.candidate.feasible and e.comfort is not None]
    return Optimum(ranked, pareto_front(front, maximise=lambda e: e.power, minimise=lambda e: e.comfort))


def pareto_front(items: Iterable[Any], maximise: Callable[[Any], float], minimise: Callable[[Any], float]) -> list:
    """The non-dominated items (no other has at least as much `maximise` and at most as much
    `minimise`, and is better in one), sorted by increasing `minimise`."""
    pool = [i for i in items if math.isfinite(maximise(i)) and math.isfinite(minimise(i))]
    pool.sort(key=lambda i: (minimise(i), -maximise(i)))
    front, best = [], -math.inf
    for item in pool:
        if maximise(item) > best:
            front.append(item)
            best = maximise(item)
    return front
