"""The numeric solve of one mode's linear system M z = K k (z = T k), with numbers bound: the
reduced mode (symbolic.reduction.ModeSystem) evaluated at the element values and solved
(``numeric_mode``, cached per mode system and values in the network's cache).

The dense solve mixes scales (a 1e-6 kg m^2 generator next to a 1e4 N m s/rad load), so a
potential that the across laws alone fix (an inertia locked to another by an engaged clutch, a
node held by a velocity source) could pick up rounding from the rest of the network: an
engaged clutch whose two sides differed by 1e-13 of their speed, plus 1e-17 of the torque
input, read as slipping. Those potentials are therefore taken from the across laws by
themselves (level equations of the state stores, across sources, transformer laws, pins of
floating groups), a small system of unit incidences and ratios (``KinematicRows``): a lock is
an identity, and knowns those laws do not involve stay exactly zero.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property
from typing import Any

import numpy as np

from ..core.elements import GROUND
from ..core.errors import TopologyError
from ..core.quantities import BRANCH_WHATS, resolve_quantity

EPS = np.finfo(float).eps
NULL_TOL = 1e-12       # relative size, against its terms, under which an eliminated coefficient of the across laws is zero


class KinematicRows:
    """The potentials that the across laws fix by themselves, as combinations of those laws'
    right-hand sides: with E the row operations that bring the laws A e = b to reduced row
    echelon form (E [A | I] = [R | E], Gauss-Jordan with partial pivoting, exact for unit
    incidences), a pivot row of R that is a unit vector gives its potential as E_k b. A holds
    incidences and transformer ratios only, so E is kept per distinct A (a sweep over c_e or
    J_g eliminates once)."""

    CACHE = 16

    def __init__(self, system: Any):
        """`system`: the reduction.ModeSystem of the mode."""
        potentials = [i for i, lab in enumerate(system.unknown_labels) if lab[0] == "e"]
        is_potential = set(potentials)
        other = {i for (i, j) in system.M.todok() if j not in is_potential}
        self.laws = np.array([i for i in range(system.M.rows) if i not in other], dtype=int)
        self.potentials = np.array(potentials, dtype=int)
        self._eliminated: dict[bytes, tuple[np.ndarray, np.ndarray]] = {}

    def rows(self, M: np.ndarray, K: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(unknowns of the fixed potentials, their rows over the knowns) for the numeric
        system M z = K k."""
        if not self.laws.size or not self.potentials.size:
            return np.zeros(0, dtype=int), np.zeros((0, K.shape[1]))
        A = M[np.ix_(self.laws, self.potentials)]
        key = A.tobytes()
        if key not in self._eliminated:
            if len(self._eliminated) >= self.CACHE:
                self._eliminated.pop(next(iter(self._eliminated)))
            fixed, E = _row_operations(A)
            self._eliminated[key] = (self.potentials[fixed], E)
        unknowns, E = self._eliminated[key]
        return unknowns, E @ K[self.laws]


def _row_operations(A: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(columns of A that the equations fix, the rows of E giving them): Gauss-Jordan on
    [A | I] with partial pivoting. An entry counts as zero within NULL_TOL of the terms summed
    into it (carried along as S), not of max|A|: a lead screw of 6e6 rad/m beside unit
    incidences leaves a genuine 1.6e-7 in an eliminated row, which must stay."""
    m, n = A.shape
    W = np.hstack([A, np.eye(m)])
    S = np.abs(W)                             # magnitudes of the terms summed into each entry
    pivots: list[int] = []
    for j in range(n):
        r = len(pivots)
        if r == m:
            break
        col = np.abs(W[r:, j])
        col[col <= NULL_TOL * S[r:, j]] = 0.0
        if not col.any():
            continue
        i = r + int(np.argmax(col))
        W[[r, i]], S[[r, i]] = W[[i, r]], S[[i, r]]
        pivot = W[r, j]
        W[r] /= pivot
        S[r] /= abs(pivot)
        f = W[:, j].copy()
        f[r] = 0.0
        W -= np.outer(f, W[r])
        S += np.outer(np.abs(f), S[r])
        pivots.append(j)
    free = np.ones(n, dtype=bool)
    free[pivots] = False
    fixed = [k for k in range(len(pivots))
             if not np.any(np.abs(W[k, :n][free]) > NULL_TOL * S[k, :n][free])]
    return np.array([pivots[k] for k in fixed], dtype=int), W[fixed, n:]


def _power_of_two(size: np.ndarray) -> np.ndarray:
    """1 / 2^round(log2 size) per entry (1 where size is 0): a scaling that rounds nothing."""
    return np.exp2(-np.round(np.log2(np.where(size > 0, size, 1.0))))


def norm_1(A: np.ndarray) -> float:
    """The 1-norm of a matrix, the largest column sum of |A| (``np.linalg.norm(A, 1)``'s value,
    without its dispatch: the engine takes it on small matrices many times a run)."""
    return float(np.abs(A).sum(axis=0).max(initial=0.0))


def equilibrated_pinv(A: np.ndarray) -> np.ndarray:
    """A generalised inverse of A from the pseudo-inverse of D_r A D_c (rows, then columns,
    scaled by powers of two to unit largest entries: exact), D_c pinv(D_r A D_c) D_r, so that
    values far apart (a 1e-12 kg m^2 flywheel behind a lead screw of 6e6 rad/m) do not read as
    a lost rank. Where A x = b is consistent it gives a solution (of least scaled norm)."""
    if not A.size:
        return np.zeros(A.shape[::-1])
    absA = np.abs(A)
    r = _power_of_two(absA.max(axis=1))
    c = _power_of_two((absA * r[:, None]).max(axis=0))       # |A| r: powers of two, exact
    As = A * r[:, None] * c[None, :]
    # np.linalg.pinv(As, rcond=eps max(shape)), step by step (its dispatch is most of its cost here)
    u, s, vt = np.linalg.svd(As, full_matrices=False)
    large = s > EPS * max(A.shape) * s.max(initial=0.0)
    inverse = np.zeros_like(s)
    inverse[large] = 1.0 / s[large]
    return c[:, None] * (vt.T @ (inverse[:, None] * u.T)) * r[None, :]


def solve_mode(M: np.ndarray, K: np.ndarray, kind_rows: list[np.ndarray], exact: tuple[np.ndarray, np.ndarray],
               mode: Any) -> np.ndarray:
    """T with M T = K, the rows `exact` = (unknowns, their rows) taken as given; raises
    TopologyError where M is singular to working precision. M is equilibrated first (rows,
    then columns, scaled by powers of two to unit largest entries: exact), so that element
    values far apart (a 1e-4 kg m^2 generator beside a 1e6 N s/m load) neither read as a
    singular network nor lose digits. Entries that are rounding of terms cancelling exactly
    are set to zero."""
    if not M.size:
        return np.zeros(K.shape)
    absM = np.abs(M)
    r = _power_of_two(absM.max(axis=1))
    c = _power_of_two((absM * r[:, None]).max(axis=0))       # |M| r: powers of two, exact
    Ms = M * r[:, None] * c[None, :]
    try:
        Msi = np.linalg.inv(Ms)
        T = c[:, None] * np.linalg.solve(Ms, K * r[:, None])
    except (np.linalg.LinAlgError, ValueError):
        T = None
    # singular to working precision: reciprocal condition number of the equilibrated M below eps
    if T is None or not 1.0 / (norm_1(Ms) * norm_1(Msi)) >= EPS or not np.isfinite(T).all():
        raise TopologyError(f"the network equations are singular{f' in mode {mode}' if mode else ''}: an "
                            f"element leaves a node or a two-port undetermined, or element values lie "
                            f"too far apart for double precision (time constants beyond 1e15 of each other)")
    # entries below the solve's forward-error bound n eps |M^-1| |M| |M^-1| |K| are zeros
    Mi = np.abs(Msi) * c[:, None] * r[None, :]                # |c Msi r|: powers of two, exact
    bound = Mi @ (absM @ (Mi @ np.abs(K)))
    absT = np.abs(T)
    zero = absT <= 4 * M.shape[0] * EPS * bound
    # and below 1e-15 of what the same known does to unknowns of the same kind (a flow, a
    # potential, a derivative): rounding of coefficients that cancel exactly
    absT[zero] = 0.0
    for rows in kind_rows:
        zero[rows] |= absT[rows] <= 1e-15 * absT[rows].max(axis=0, initial=0.0)
    T[zero] = 0.0
    T[exact[0]] = exact[1]
    return T


@dataclass
class NumericMode:
    """A mode with numbers bound: every unknown as a row over the knowns."""
    system: Any              # the reduction.ModeSystem
    T: np.ndarray
    # name -> how its row is read from T (``_quantity_plan``): structure only, so the modes of
    # one system at other values share it (``BoundModes.plans``)
    plans: dict = field(default_factory=dict, repr=False)

    @cached_property
    def _x_cols(self) -> np.ndarray:
        return np.array([self.system.known_index[("x", i)] for i in range(self.system.n_states)], dtype=int)

    def row(self, label: tuple) -> np.ndarray:
        return self.T[self.system.unknown_index[label]]

    @cached_property
    def A(self) -> np.ndarray:
        n = self.system.n_states
        rows = [self.system.unknown_index[("d", i)] for i in range(n)]
        return self.T[rows][:, self._x_cols] if n else np.zeros((0, 0))

    def quantity_row(self, name: str) -> np.ndarray | None:
        """Row over knowns of a potential 'NODE', or 'BRANCH.flow' / 'BRANCH.across'."""
        plan = self.plans.get(name, _UNPLANNED)
        if plan is _UNPLANNED:
            plan = self.plans[name] = self._quantity_plan(name)
        if plan is None:
            return None
        kind, a, b = plan
        if kind == "row":
            return self.T[a]
        if kind == "zero":
            return np.zeros(len(self.system.known_labels))
        return self.node_row(a) - self.node_row(b)

    def _quantity_plan(self, name: str) -> tuple | None:
        """("row", index into T, None), ("zero", None, None), ("across", node a, node b) or
        None (no such quantity) for the name (``quantity_row``)."""
        s = self.system
        if name == GROUND:
            return "zero", None, None
        q = resolve_quantity(name, self.node_names, branches=s.by_name, whats=BRANCH_WHATS)
        if q is None:
            return None
        if q.what is None:
            return "row", s.unknown_index[("e", q.subject)], None
        if q.what == "flow":
            return "row", s.unknown_index[("f", q.subject)], None
        br = s.by_name[q.subject]
        return "across", br.a, br.b

    @cached_property
    def node_names(self) -> frozenset:
        """The nodes whose potentials are unknowns of this mode."""
        return frozenset(label[1] for label in self.system.unknown_index if label[0] == "e")

    def node_row(self, node: str) -> np.ndarray:
        if node == GROUND:
            return np.zeros(len(self.system.known_labels))
        if ("e", node) in self.system.unknown_index:
            return self.row(("e", node))
        return np.full(len(self.system.known_labels), np.nan)


NUMERIC_CACHE = 64     # numeric modes kept per mode system (a sweep visits each point once)
_UNPLANNED = object()


@dataclass
class BoundModes:
    """The numeric modes of one mode system: its across laws' eliminations and the last
    NUMERIC_CACHE value sets solved."""
    kinematic: KinematicRows
    modes: dict[tuple[float, ...], NumericMode] = field(default_factory=dict)
    plans: dict = field(default_factory=dict)       # NumericMode.plans, shared by its modes


def numeric_mode(system: Any, values: dict, cache: dict) -> NumericMode:
    """The mode `system` (a reduction.ModeSystem) with the element values `values` {symbol:
    number} bound and solved; `cache` ({ModeSystem: BoundModes}, ``NetworkCache.numeric_modes``)
    keeps the last NUMERIC_CACHE value sets per mode system."""
    key = tuple(float(values[s]) for s in system.symbols)
    bound = cache.get(system)
    if bound is None:
        bound = cache[system] = BoundModes(KinematicRows(system))
    if key in bound.modes:
        return bound.modes[key]
    M, K = system.numeric_matrices(key)
    T = solve_mode(M, K, system.kind_rows, bound.kinematic.rows(M, K), system.mode)
    if len(bound.modes) >= NUMERIC_CACHE:
        bound.modes.pop(next(iter(bound.modes)))
    bound.modes[key] = NumericMode(system, T, bound.plans)
    return bound.modes[key]
