"""Static equilibrium of a network under gravity, and the static loads it puts on its contacts.

The network's coordinates point up, so the weight m g of every translational mass (an across
store from a translational node to ground) pushes its node down, towards ground. The static
state is the equilibrium of these weights alone, read off the same branch laws as everything
else (``core.laws``), in static displacements X (m, rad, V s) of every node:

- a flow store (spring, inductor, a contact's spring in its state at the start: a tyre in
  contact) carries f = (X_a - X_b) / coef;
- an across source (the road's displacement source) holds X_a - X_b = 0, taking any flow;
- a coupling (lead screw, gear, machine: a lever of arm a is a lead screw of lead 2 pi a) is an
  ideal constraint, X_a2 - X_b2 = n (X_a1 - X_b1) and f1 = -n f2;
- everything else carries no static force: dampers and resistors (no static velocity),
  inerters and capacitors other than the weights, through sources (the equilibrium is that of
  the weights), and switches outside their springs (open clutches, diodes and stops,
  friction).

KCL at every node then gives one linear system. It is solved by least squares; a weight that
no spring carries (no solution) or a load the stiffnesses leave undetermined (its functional
not orthogonal to the null space) is refused. A statically indeterminate layout (a full car on
four tyres) comes out through its stiffnesses. The static load of a contact is the flow of its
spring, a -> b: for ``tyre_contact`` [road, wheel], k (X_road - X_wheel), positive in
compression.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Mapping, Sequence

import numpy as np
import scipy.linalg
import sympy as sp

from ..core.elements import GROUND, TRANSLATIONAL, Branch, Kind
from ..core.errors import AnalysisError, ParameterError
from ..core.expressions import as_sympy
from ..core.network import Network, as_network

STANDARD_GRAVITY = 9.80665      # [m/s^2]


@dataclass(frozen=True)
class StaticEquilibrium:
    """Static displacement of every node [m, rad, V s], static flow (a -> b) of every spring
    branch [N, N m, A] and its sum per element (``loads``), under gravity [m/s^2]."""
    gravity: float
    displacements: Mapping[str, float]
    forces: Mapping[str, float]
    loads: Mapping[str, float]

    def load(self, element: str) -> float:
        """The static force [N] an element's springs carry, a -> b (a tyre's static load)."""
        if element not in self.loads:
            raise AnalysisError(f"element '{element}' carries no static force (it has no spring at the start)",
                                element=element)
        return float(self.loads[element])


def _numeric_values(el, env: Mapping[sp.Symbol, float], skip: Sequence[str]) -> dict[str, float]:
    return {p: (1.0 if p in skip else el.numeric(p, env)) for p in el.values}


def _static_branches(network: Network, env: Mapping[sp.Symbol, float], derived: Mapping[str, Sequence[str]]):
    """(springs as (branch, stiffness), across sources, couplings with numeric ratio, weights
    {node: m}) of the flat network; the `derived` parameters of an element are not read."""
    springs, holds, couplings, masses = [], [], [], {}
    domains = network.node_domains(env)
    for el in network.flat_elements(env):
        numeric = _numeric_values(el, env, derived.get(el.name, ()))
        syms = {el.symbol(p): v for p, v in numeric.items()}
        mode = el.rest_state() if el.switching else None
        branches, coups = el.branches(mode, numeric)
        for b in branches:
            coef = float(as_sympy(b.coef).xreplace(syms)) if b.coef is not None else None
            if b.kind is Kind.FLOW_STORE:
                springs.append((b, 1.0 / coef))
            elif b.kind is Kind.ACROSS_SOURCE and not el.switching:
                holds.append(b)
            elif b.kind is Kind.ACROSS_STORE and not el.switching and GROUND in (b.a, b.b):
                node = b.b if b.a == GROUND else b.a
                if domains.get(node) == TRANSLATIONAL:
                    masses[node] = masses.get(node, 0.0) + coef
        ports = {b.name: b for b in branches}
        for c in coups:
            ratio = float(as_sympy(c.ratio).xreplace(syms))
            couplings.append((ports[c.port1], ports[c.port2], ratio))
    return springs, holds, couplings, masses


def static_equilibrium(network, gravity: float = STANDARD_GRAVITY, env: Mapping[sp.Symbol, float] | None = None,
                       derived: Mapping[str, Sequence[str]] | None = None) -> StaticEquilibrium:
    """The static equilibrium of `network` (a Network, netlist or Model) under the weights m g
    of its translational masses, gravity [m/s^2] > 0 pointing down (towards ground).
    `derived`: {element: [parameter]} values not read (the static loads being computed)."""
    net = as_network(network)
    if not gravity > 0:
        raise ParameterError(f"gravity must be > 0 [m/s^2], got {gravity:g}")
    env = net.environment() if env is None else env
    springs, holds, couplings, masses = _static_branches(net, env, derived or {})
    nodes = net.nodes(env)
    index = {n: i for i, n in enumerate(nodes)}
    n_x = len(nodes)
    n_unknowns = n_x + len(holds) + len(couplings)
    M = np.zeros((n_unknowns, n_unknowns))
    rhs = np.zeros(n_unknowns)

    def across(row: int, b: Branch, scale: float) -> None:       # scale * (X_a - X_b) into a row
        if b.a != GROUND:
            M[row, index[b.a]] += scale
        if b.b != GROUND:
            M[row, index[b.b]] -= scale

    def flow(column: int, b: Branch, scale: float) -> None:     # a flow a -> b leaves a, enters b
        if b.a != GROUND:
            M[index[b.a], column] += scale
        if b.b != GROUND:
            M[index[b.b], column] -= scale

    for b, k in springs:
        for node, sign in ((b.a, 1.0), (b.b, -1.0)):
            if node != GROUND:
                across(index[node], b, sign * k)
    for j, b in enumerate(holds):
        col = n_x + j
        flow(col, b, 1.0)
        across(col, b, 1.0)
    for j, (p1, p2, n) in enumerate(couplings):
        col = n_x + len(holds) + j
        flow(col, p1, 1.0)                       # f1 (unknown), f2 = -f1 / n
        flow(col, p2, -1.0 / n)
        across(col, p2, 1.0)
        across(col, p1, -n)
    for node, m in masses.items():
        rhs[index[node]] = -m * gravity         # the weight pushes the node down
    z = _solve(M, rhs, masses)
    X = dict(zip(nodes, z[:n_x].tolist()))
    x = lambda node: 0.0 if node == GROUND else X[node]  # noqa: E731
    forces = {b.name: k * (x(b.a) - x(b.b)) for b, k in springs}
    loads: dict[str, float] = {}
    for b, _ in springs:
        loads[b.element] = loads.get(b.element, 0.0) + forces[b.name]
    eq = StaticEquilibrium(float(gravity), X, forces, loads)
    _check_determined(M, [(b, k) for b, k in springs if not derived or b.element in derived], index)
    return eq


def _scales(M: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    rows = np.max(np.abs(M), axis=1)
    rows[rows == 0] = 1.0
    cols = np.max(np.abs(M / rows[:, None]), axis=0)
    cols[cols == 0] = 1.0
    return rows, cols


def _solve(M: np.ndarray, rhs: np.ndarray, masses: Mapping[str, float]) -> np.ndarray:
    """The least-squares solution, refused where it leaves a residual (a weight nothing holds)."""
    rows, cols = _scales(M)
    A, r = M / rows[:, None] / cols[None, :], rhs / rows
    y, *_ = scipy.linalg.lstsq(A, r, cond=1e-12)
    for _ in range(2):                          # iterative refinement: the loads to rounding
        y = y + scipy.linalg.lstsq(A, r - A @ y, cond=1e-12)[0]
    if np.linalg.norm(A @ y - r) > 1e-9 * max(np.linalg.norm(r), 1e-300):
        raise AnalysisError(f"no static equilibrium under gravity: a weight (masses on "
                            f"{', '.join(sorted(masses))}) is not carried to ground by springs, tyres or sources; "
                            f"a free body needs a spring or a tyre under it")
    return y / cols


def _check_determined(M: np.ndarray, springs, index: Mapping[str, int]) -> None:
    """Each of these springs' forces must be fixed by the equilibrium (orthogonal to the null space)."""
    rows, cols = _scales(M)
    null = scipy.linalg.null_space(M / rows[:, None] / cols[None, :], rcond=1e-12)
    if not null.size:
        return
    null = null / cols[:, None]
    for b, k in springs:
        row = np.zeros(M.shape[1])
        for node, sign in ((b.a, 1.0), (b.b, -1.0)):
            if node != GROUND:
                row[index[node]] += sign * k
        scale = np.linalg.norm(row) * max(np.linalg.norm(null, axis=0).max(), 1e-300)
        if scale and np.abs(row @ null).max() > 1e-9 * scale:
            raise AnalysisError(f"the static force of '{b.element}' is not determined by the equilibrium "
                                f"(a mechanism: nothing fixes its deflection)", element=b.element)


def static_loads(network, gravity: float = STANDARD_GRAVITY, elements: Sequence[str] | None = None,
                 env: Mapping[sp.Symbol, float] | None = None) -> dict[str, float]:
    """{element: static force [N] its springs carry, a -> b} for the elements named (default:
    every switch with a spring at the start, e.g. each tyre_contact); their preloads are not read."""
    net = as_network(network)
    env = net.environment() if env is None else env
    eq = static_equilibrium(net, gravity, env, {name: ("preload",) for name in (elements or ())})
    if elements is None:
        elements = [e.name for e in net.flat_elements(env) if e.switching and e.name in eq.loads]
    return {name: eq.load(name) for name in elements}


def preload_symbol(element: str) -> sp.Symbol:
    """The derived parameter that stands for an element's static load (never a user's name)."""
    return sp.Symbol(f"{element}.static_load")


class GravityLoads:
    """The derived parameters of ``use_gravity``: for a set of parameter values, the static load
    of each named contact under `gravity` (a picklable callable, remembered per value set)."""

    def __init__(self, network: Network, gravity: float, elements: Sequence[str]):
        self.network, self.gravity, self.names = network, float(gravity), tuple(elements)
        self.symbols = {name: preload_symbol(name) for name in self.names}
        self._memo: dict[tuple, dict[sp.Symbol, float]] = {}

    def __call__(self, env: Mapping[sp.Symbol, float]) -> dict[sp.Symbol, float]:
        own = set(self.symbols.values())
        base = {k: v for k, v in env.items() if k not in own}
        key = tuple(sorted((str(k), float(v)) for k, v in base.items()))
        if key not in self._memo:
            eq = static_equilibrium(self.network, self.gravity, base, {n: ("preload",) for n in self.names})
            loads = {name: eq.load(name) for name in self.names}
            for name, load in loads.items():
                if not load > 0:
                    raise ParameterError(f"static load {load:.6g} N under gravity is not positive (the weights "
                                         f"lift this wheel); give its 'preload' or move the masses", element=name)
            if len(self._memo) > 256:
                self._memo.clear()
            self._memo[key] = {self.symbols[name]: load for name, load in loads.items()}
        return self._memo[key]


def use_gravity(network: Network, gravity: float, elements: Sequence[str]) -> None:
    """Give each named contact (a ``tyre_contact``) the static load it carries under `gravity`
    [m/s^2] as its preload: a derived parameter, recomputed for every set of parameter values
    (a sweep of a mass moves it). ParameterError, naming the element, for a load <= 0."""
    if not gravity > 0:
        raise ParameterError(f"gravity must be > 0 [m/s^2], got {gravity:g}")
    if not elements:
        return
    loads = GravityLoads(network, gravity, elements)
    for name, symbol in loads.symbols.items():
        network.elements[name].values["preload"] = symbol
    network.derived.append(loads)
