"""Reduction of one mode of a network to state equations.

Method (structural elimination, no symbolic inversion of large matrices):

1. Dependent across stores. The potentials obey the across sources (u = s) and transformer
   laws (u2 = n u1). Linear relations among the across values of the across stores
   (inerters, masses, capacitors) and the source values are the left null space of the stacked
   node-incidence rows; row reduction picks the dependent stores (a mass driven straight by a
   velocity source, inertias locked by a gear or an engaged clutch).
2. Dependent flow stores, dually: relations among spring/inductor flows and through-source
   values that KCL and the transformer laws impose once the flows of every other branch are
   left free (springs in a cut-set with a force source).
3. One sparse linear system in the node potentials, every branch flow and the state
   derivatives, with states, inputs and their derivatives (the derivative of a dependent store
   brings in input derivatives) as knowns. Its solution gives dx/dt = A x + sum_k B_k u^(k) and
   every across, flow and potential as outputs.

Potentials of a group of nodes that nothing fixes in a mode (all diodes of a bridge off) are
pinned to a free symbol per group; quantities that depend on it read NaN.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property
from typing import Any, Mapping, Sequence

import numpy as np
import sympy as sp

from ..core.cache import NetworkCache
from ..core.elements import GROUND, Branch, Coupling
from ..core.errors import TopologyError
from ..core.expressions import as_sympy
from ..core.laws import fixes, incidence, law_of, store_quantity, stored
from . import mode_store
from .elimination import SingularSystem, SparseElimination
from .mode_store import StoreSelection
from .numeric_code import numeric_function
from .stamps import floating_groups, merge, time_stamp, transformer_stamp

Label = tuple  # ('x', i) | ('w', channel, order) | ('c', group) | ('e', node) | ('f', branch) | ('d', i)


@dataclass
class Linear:
    """A linear combination: {known label: coefficient}."""
    terms: dict = field(default_factory=dict)

    def add(self, label: Label, coef: Any) -> None:
        if coef != 0:
            self.terms[label] = self.terms.get(label, 0) + coef


@dataclass
class Store:
    """An energy store of this mode: an independent state or a dependent one."""
    branch: Branch
    state: int | None            # index into the state vector, None if dependent
    value: Linear | None = None  # dependent: its across (flow) value in terms of knowns


class ModeSystem:
    """Structure and symbolic equations of one mode.

    ``M z = K k`` with unknowns z = potentials, branch flows, state derivatives and knowns
    k = states, input derivatives, floating-potential symbols.
    """

    def __init__(self, branches: Sequence[Branch], couplings: Sequence[Coupling], nodes: Sequence[str],
                 mode: Mapping[str, str] | None = None, selection: StoreSelection | None = None):
        """`selection`: the store selection of this structure, read back (``mode_store``); None
        finds it."""
        self.mode = dict(mode or {})
        self.branches = list(branches)
        self.couplings = list(couplings)
        self.by_name = {b.name: b for b in self.branches}
        used = {n for b in self.branches for n in (b.a, b.b)} - {GROUND}
        self.nodes = [n for n in nodes if n in used] + sorted(used - set(nodes))
        self.all_nodes = list(nodes)
        self.node_index = {n: i for i, n in enumerate(self.nodes)}
        self._floating_groups()
        if selection is None:
            self._select_stores()
        else:
            self._apply_selection(selection)
        self._assemble()

    # --- structure -------------------------------------------------------------------------
    def _incidence_row(self, b: Branch) -> dict[int, int]:
        return {self.node_index[n]: v for n, v in incidence(b.a, b.b).items()}

    def _floating_groups(self) -> None:
        self.groups: list[list[str]] = floating_groups(self.nodes, self.branches)
        self.floating = {n: i for i, c in enumerate(self.groups) for n in c}

    def _signal_linear(self, b: Branch, sign: int = 1) -> Linear:
        lin = Linear()
        s = b.signal
        lin.add(("w", s.channel, s.order), sign * s.scale)
        return lin

    def _select_stores(self) -> None:
        """Decide which stores are states; express the dependent ones."""
        N = len(self.nodes)
        # pivots (dependent stores) fall on the leftmost columns: list floating inerters before
        # grounded masses so that masses stay states
        caps = sorted((b for b in self.branches if stored(b) == "across"), key=lambda b: GROUND in (b.a, b.b))
        inds = [b for b in self.branches if stored(b) == "flow"]
        esrc = [b for b in self.branches if fixes(b) == "across"]
        fsrc = [b for b in self.branches if fixes(b) == "flow"]

        def vec(row: dict[int, Any], scale=1) -> list:
            v = [0] * N
            for i, c in row.items():
                v[i] += scale * c
            return v

        # across side: rows of potentials constrained by sources and transformers
        rows = [vec(self._incidence_row(b)) for b in caps + esrc]
        for c in self.couplings:
            r2, r1 = self._incidence_row(self.by_name[c.port2]), self._incidence_row(self.by_name[c.port1])
            v = vec(r2)
            for i, x in r1.items():
                v[i] -= c.ratio * x
            rows.append(v)
        cap_rel = _relations(rows, len(caps), len(caps) + len(esrc))
        # flow side: columns of KCL whose flows stay free
        free_cols = [vec(self._incidence_row(b)) for b in self.branches if b.kind is not None and law_of(b).flow_is_free]
        for c in self.couplings:
            v = vec(self._incidence_row(self.by_name[c.port2]))
            for i, x in self._incidence_row(self.by_name[c.port1]).items():
                v[i] -= c.ratio * x
            free_cols.append(v)
        cols = [vec(self._incidence_row(b)) for b in inds + fsrc]
        ind_rel = _flow_relations(free_cols, cols, N, len(inds))

        self.stores: list[Store] = []
        self.states: list[Branch] = []
        for group, rel, sources, source_sign in ((caps, cap_rel, esrc, 1), (inds, ind_rel, fsrc, -1)):
            pivots = rel[0]
            for j, b in enumerate(group):
                if j not in pivots:
                    self.stores.append(Store(b, len(self.states)))
                    self.states.append(b)
            for r, p in enumerate(pivots):
                self.stores.append(Store(group[p], None))
            # values of dependent ones, once every state index is known
        self.store_of = {s.branch.name: s for s in self.stores}
        for group, rel, sources, source_sign, what in ((caps, cap_rel, esrc, 1, "loop of across sources"),
                                                       (inds, ind_rel, fsrc, -1, "cut-set of through sources")):
            pivots, reduced, source_only = rel
            for r, p in enumerate(pivots):
                lin = Linear()
                for j, coef in enumerate(reduced[r]):
                    if j == p or coef == 0:
                        continue
                    if j < len(group):
                        lin.add(("x", self.store_of[group[j].name].state), -coef)
                    else:
                        src = sources[j - len(group)]
                        for lab, c in self._signal_linear(src, source_sign).terms.items():
                            lin.add(lab, -coef * c)
                self.store_of[group[p].name].value = lin
            if source_only:
                self._source_constraint(source_only, len(group), sources, what)

    def _apply_selection(self, selection: StoreSelection) -> None:
        """The stores, states and dependent values of a selection read back."""
        self.stores = [Store(self.by_name[name], state) for name, state in selection.order]
        self.states = [st.branch for st in self.stores if st.state is not None]
        self.store_of = {st.branch.name: st for st in self.stores}
        for name, terms in selection.values.items():
            self.store_of[name].value = Linear(dict(terms))

    def store_selection(self) -> StoreSelection:
        """What ``_select_stores`` decided, as kept on disk (``mode_store``)."""
        return StoreSelection([(st.branch.name, st.state) for st in self.stores],
                              {st.branch.name: dict(st.value.terms) for st in self.stores if st.state is None})

    def _source_constraint(self, rows, n_stores: int, sources: list[Branch], what: str) -> None:
        """Relations among source values alone: the sources overdetermine the network."""
        names = sorted({sources[j - n_stores].element for row in rows
                        for j, c in enumerate(row) if c != 0 and j >= n_stores})
        raise TopologyError(f"{what} (possibly through transformers) among "
                            f"{', '.join(repr(n) for n in names)}: their values would be constrained; "
                            f"put an element with its own law (damper, spring, mass) in the "
                            f"{what.split()[0]}", element=names[0] if names else None)

    # --- the linear system -------------------------------------------------------------------
    def _assemble(self) -> None:
        unknowns: list[Label] = [("e", n) for n in self.nodes] + [("f", b.name) for b in self.branches] + \
            [("d", i) for i in range(len(self.states))]
        self.unknown_index = {u: i for i, u in enumerate(unknowns)}
        knowns: dict[Label, int] = {("x", i): i for i in range(len(self.states))}
        eqs: list[tuple[dict, dict]] = []   # ({unknown: coef}, {known: coef}) meaning lhs = rhs
        dropped = {g[0] for g in self.groups}
        for n in self.nodes:                # KCL: the flows leaving each node sum to zero
            if n in dropped:
                continue
            eqs.append((merge(*({("f", b.name): v} for b in self.branches
                                for m, v in incidence(b.a, b.b).items() if m == n)), {}))
        for gi, g in enumerate(self.groups):
            eqs.append(({("e", g[0]): 1}, {("c", gi): 1}))
        for b in self.branches:
            if b.kind is None:
                continue                    # a transformer port: its law is its coupling
            signal = self._signal_linear(b).terms if b.signal else {}
            st = self.store_of.get(b.name)
            rate = _derivative(st.value) if st is not None and st.state is None else None
            eqs += time_stamp(b, signal, st.state if st is not None else None, rate)
        for c in self.couplings:
            eqs += [(row, {}) for row in transformer_stamp(self.by_name[c.port1], self.by_name[c.port2], c.ratio)]
        if len(eqs) != len(unknowns):
            raise TopologyError(f"internal: {len(eqs)} equations for {len(unknowns)} unknowns")
        for _, kn in eqs:
            for lab in kn:
                knowns.setdefault(lab, len(knowns))
        self.known_labels = sorted(knowns, key=knowns.get)
        self.known_index = {k: i for i, k in enumerate(self.known_labels)}
        M = sp.zeros(len(eqs), len(unknowns))
        K = sp.zeros(len(eqs), len(self.known_labels))
        for r, (lhs, rhs) in enumerate(eqs):
            for lab, c in lhs.items():
                M[r, self.unknown_index[lab]] += c
            for lab, c in rhs.items():
                K[r, self.known_index[lab]] += c
        self.M, self.K = M, K
        self.unknown_labels = unknowns

    # --- metadata ------------------------------------------------------------------------------
    @property
    def n_states(self) -> int:
        return len(self.states)

    def state_names(self) -> list[str]:
        return [store_quantity(b) for b in self.states]

    def input_labels(self) -> list[Label]:
        return [k for k in self.known_labels if k[0] == "w"]

    @cached_property
    def symbols(self) -> list[sp.Symbol]:
        syms = set(self.M.free_symbols) | set(self.K.free_symbols)
        return sorted(syms, key=str)

    @cached_property
    def _evaluator(self):
        """One generated function giving the nonzero entries of M and K (``numeric_code``)."""
        entries = [(0, i, j, v) for (i, j), v in self.M.todok().items()] + \
                  [(1, i, j, v) for (i, j), v in self.K.todok().items()]
        f = numeric_function(self.symbols, [as_sympy(v) for *_, v in entries])
        where = [(w, i, j) for w, i, j, _ in entries]
        return f, where

    @cached_property
    def _numeric_layout(self):
        """Where the generated values go: (positions, rows, cols) in M and in K."""
        _, where = self._evaluator
        w = np.array([x[0] for x in where], dtype=int)
        ij = np.array([x[1:] for x in where], dtype=int).reshape(len(where), 2)
        in_m = np.flatnonzero(w == 0)
        in_k = np.flatnonzero(w == 1)
        return (in_m, ij[in_m, 0], ij[in_m, 1]), (in_k, ij[in_k, 0], ij[in_k, 1])

    @cached_property
    def kind_rows(self) -> list[np.ndarray]:
        """Per kind of unknown (a potential, a flow, a derivative), the mask of its rows."""
        kinds = np.array([lab[0] for lab in self.unknown_labels])
        return [kinds == kind for kind in dict.fromkeys(kinds.tolist())]

    def numeric_matrices(self, values: tuple[float, ...]) -> tuple[np.ndarray, np.ndarray]:
        """M and K with the element symbols (in ``symbols`` order) bound to `values`, by the
        generated code (the numeric solve is sim.numeric_mode's)."""
        f, _ = self._evaluator
        (m_at, m_i, m_j), (k_at, k_i, k_j) = self._numeric_layout
        generated = np.array(f(*values), dtype=float).reshape(-1)
        M, K = np.zeros(self.M.shape), np.zeros(self.K.shape)
        M[m_i, m_j] = generated[m_at]
        K[k_i, k_j] = generated[k_at]
        return M, K

    @cached_property
    def _elimination(self) -> SparseElimination:
        """M z = K k eliminated exactly (sparse, Markowitz order), ready for back-substitution."""
        lhs: list[dict] = [{} for _ in range(self.M.rows)]
        rhs: list[dict] = [{} for _ in range(self.M.rows)]
        for rows, A in ((lhs, self.M), (rhs, self.K)):
            for (i, j), v in A.todok().items():
                rows[i][j] = as_sympy(v)
        try:
            return SparseElimination(lhs, rhs, self.M.cols)
        except SingularSystem:
            raise TopologyError("the network equations are singular in this mode "
                                f"{self.mode or ''}; check for elements that leave a node or a "
                                f"two-port undetermined") from None

    def symbolic_rows(self, labels: Sequence[Label]) -> list[dict[int, sp.Expr]]:
        """Rows of T (z = T k) of the unknowns `labels`: {index into known_labels: exact
        rational function of the element symbols}, nonzero entries only. Solves only for these
        and what they depend on."""
        wanted = [self.unknown_index[lab] for lab in labels]
        sol = self._elimination.solve(wanted)
        return [sol[i] for i in wanted]

    @cached_property
    def symbolic_solution(self) -> sp.Matrix:
        """T with z = T k, exact rational functions of the element symbols (sparse elimination,
        each entry in lowest terms)."""
        T = sp.zeros(*self.K.shape)
        for i, row in enumerate(self.symbolic_rows(self.unknown_labels)):
            for k, v in row.items():
                T[i, k] = v
        return T


def _derivative(lin: Linear) -> tuple[dict, dict]:
    """d/dt of a linear combination of knowns: (unknown part, known part)."""
    unk, kn = {}, {}
    for lab, c in lin.terms.items():
        if lab[0] == "x":
            unk[("d", lab[1])] = c
        elif lab[0] == "w":
            kn[("w", lab[1], lab[2] + 1)] = c
    return unk, kn


def _field_matrix(M: sp.Matrix):
    """M as a DomainMatrix over the smallest exact field of its entries (QQ, QQ(pi, l, ...)):
    exact, and far faster than rref on sympy expressions."""
    from sympy.polys.matrices import DomainMatrix
    return DomainMatrix.from_Matrix(M).to_field()


def _left_null(R: sp.Matrix) -> sp.Matrix | None:
    """Rows spanning the left null space of R (y with y^T R = 0), or None."""
    null = _field_matrix(R.T).nullspace()
    return null.to_Matrix() if null.shape[0] else None


def _relations(rows: list[list], n_first: int, n_second: int):
    """Left null space of the stacked rows, reduced: relations among the first n_first rows
    (stores) and the next ones (sources); transformer rows (beyond) are eliminated."""
    if not rows or n_second == 0:
        return [], [], []
    Y = _left_null(sp.Matrix(rows))
    if Y is None:
        return [], [], []
    return _reduce(Y[:, :n_second], n_first)


def _flow_relations(free_cols: list[list], cols: list[list], N: int, n_first: int):
    """Relations among flows of `cols` imposed by KCL once the `free_cols` flows are free."""
    if not cols or N == 0:
        return [], [], []
    Y = _left_null(sp.Matrix(free_cols).T) if free_cols else sp.eye(N)   # y with y^T A = 0
    if Y is None:
        return [], [], []
    return _reduce(Y * sp.Matrix(cols).T, n_first)


def _reduce(Y: sp.Matrix, n_first: int):
    """rref of relations; pivots in the store part mark dependent stores."""
    rref, piv = _field_matrix(Y).rref()
    rref = rref.to_Matrix()
    pivots, reduced, source_only = [], [], []
    for r, p in enumerate(piv):
        row = [sp.cancel(v) for v in rref.row(r)]
        if p < n_first:
            pivots.append(p)
            reduced.append(row)
        else:
            source_only.append(row)
    return pivots, reduced, source_only


def mode_system(shared: NetworkCache, branches: list[Branch], couplings: list[Coupling], mode: Mapping[str, str],
                nodes: Sequence[str]) -> ModeSystem:
    """The reduced system of one mode, kept in `shared` (``NetworkCache.mode_systems``, a
    network's own or one passed to its Models) by structure, so every Model sharing it reduces
    each mode once."""
    key = (tuple(sorted(mode.items())),
           tuple((b.name, b.element, b.a, b.b, b.kind, b.coef, b.signal, b.dissipative) for b in branches),
           tuple((c.port1, c.port2, c.ratio) for c in couplings), tuple(nodes))
    cache = shared.mode_systems
    if key not in cache:
        cache[key] = _reduced(branches, couplings, nodes, dict(mode))
    return cache[key]


def _reduced(branches: list[Branch], couplings: list[Coupling], nodes: Sequence[str], mode: dict) -> ModeSystem:
    """A new ModeSystem, its store selection read from the disk cache where this structure was
    reduced before (``mode_store``), else found and written there."""
    text = mode_store.structure_key(mode, branches, couplings, nodes)
    selection = mode_store.load(text, branches, couplings)
    system = ModeSystem(branches, couplings, nodes, mode, selection)
    if selection is None:
        mode_store.save(text, system.store_selection(), branches, couplings)
    return system


def check_network(network, env=None) -> None:
    """``Network.check`` and, for a network without switches, its reduction (cached for the
    simulation), which finds loops closed through transformers (across sources joined by a
    lead screw)."""
    env = network.environment() if env is None else env
    network.check(env)
    if not any(e.switching for e in network.flat_elements(env)):
        branches, couplings = network.closed_branches(env)
        mode_system(network.cache, branches, couplings, {}, network.nodes(env))
