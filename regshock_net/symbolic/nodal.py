"""The exact Laplace-domain nodal solver of one mode (used by the frequency domain).

Unknowns are every node potential X_n(s) and the flow of every branch without an admittance
(across sources, transformer ports); admittances are ACROSS_STORE coef s, FLOW_STORE
1/(coef s), CONDUCTANCE coef; couplings are ideal transformers u2 = n u1, f1 = -n f2; KCL holds
at every node. Each output c^T M^-1 r = -det([[M, r], [c^T, 0]]) / det M is computed
fraction-free (Bareiss over the polynomial ring of s, pi and the element symbols) in a static
minimum-degree order, so results are rational functions in lowest terms.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Callable, Iterable, Mapping, Sequence

import networkx as nx
import numpy as np
import sympy as sp
from sympy.polys.matrices.dense import ddm_idet

from ..core.elements import GROUND, Branch, Coupling, Kind
from ..core.errors import AnalysisError
from ..core.expressions import as_sympy

S = sp.Symbol("s")
K_NUM = sp.QQ.frac_field(S, sp.pi)   # the field of bound responses


def field_of(symbols: Iterable[sp.Symbol]):
    """QQ(s, pi, symbols): the field of symbolic responses in these element symbols."""
    syms = sorted(set(symbols) - {S}, key=str)
    return sp.QQ.frac_field(S, sp.pi, *syms)


@dataclass
class NodalEquations:
    """M z = r (sympy entries) and the outputs c^T z (or constants) of one drive."""
    n: int
    rows: dict          # row -> {col: expr}
    rhs: dict           # row -> expr
    forms: list         # ('lin', {col: expr}) | ('const', expr)
    symbols: set
    mode: dict

    def _rows(self, K, subs: Mapping | None):
        """(rows of M | r as dicts of ring polynomials, ring domain, converter to K)."""
        def conv(e):
            e = as_sympy(e)
            if subs:
                e = e.xreplace(subs)
            return K.from_sympy(e)
        ring = K.field.ring
        R = ring.to_domain()

        def poly_row(entries):
            den = ring.one
            for v in entries.values():
                den = den.lcm(v.denom)
            return {j: v.numer * den.exquo(v.denom) for j, v in entries.items() if v}, den

        prow = []
        for i in range(self.n):
            entries = {j: conv(v) for j, v in self.rows.get(i, {}).items()}
            if i in self.rhs:
                entries[self.n] = conv(self.rhs[i])
            prow.append(poly_row(entries)[0])
        return prow, R, conv, poly_row

    def numeric(self, subs: Mapping) -> Callable:
        """The outputs evaluated numerically, vectorised over s: a function of an array of
        complex s returning an array (len(s), outputs), every element symbol bound by `subs`.
        One batched LU solve of the nodal matrix per frequency: cheap and well conditioned
        where the exact rational function has coefficients too large for floating point."""
        def bind(e):
            return as_sympy(e).xreplace(subs)
        cells = [(i, j, bind(v)) for i, row in self.rows.items() for j, v in row.items()]
        rhs = [(i, bind(v)) for i, v in self.rhs.items()]
        forms = [("const", bind(f)) if k == "const" else ("lin", [(c, bind(v)) for c, v in f.items()])
                 for k, f in self.forms]
        exprs = [v for *_, v in cells] + [v for _, v in rhs] + \
                [v for k, f in forms for v in ([f] if k == "const" else [x for _, x in f])]
        f_all = sp.lambdify([S], exprs, "numpy") if exprs else (lambda s: [])
        n = self.n

        def evaluate(s_values) -> np.ndarray:
            s_arr = np.atleast_1d(np.asarray(s_values, dtype=complex))
            vals = [np.broadcast_to(np.asarray(v, dtype=complex), s_arr.shape) for v in f_all(s_arr)]
            it = iter(vals)
            A = np.zeros((s_arr.size, n, n), dtype=complex)
            b = np.zeros((s_arr.size, n), dtype=complex)
            for i, j, _ in cells:
                A[:, i, j] += next(it)
            for i, _ in rhs:
                b[:, i] += next(it)
            with np.errstate(all="ignore"):
                # equilibrate rows and columns per frequency (stiff springs k/s beside masses m s)
                r = 1.0 / np.maximum(np.abs(A).max(axis=2), 1e-300)
                A, b = A * r[:, :, None], b * r
                c = 1.0 / np.maximum(np.abs(A).max(axis=1), 1e-300)
                A = A * c[:, None, :]
                try:
                    y = np.linalg.solve(A, b[..., None])[..., 0] if n else np.zeros((s_arr.size, 0))
                except np.linalg.LinAlgError:       # singular at some s (a pole on the grid)
                    y = np.stack([_solve_or_nan(A[k], b[k]) for k in range(s_arr.size)])
                x = y * c
            out = np.zeros((s_arr.size, len(forms)), dtype=complex)
            for k, (kind, form) in enumerate(forms):
                if kind == "const":
                    out[:, k] = next(it)
                else:
                    for c, _ in form:
                        out[:, k] += next(it) * x[:, c]
            return out
        return evaluate

    def is_singular(self, K, subs: Mapping | None = None) -> bool:
        """True if det M vanishes identically (part of the network is undetermined)."""
        prow, R, _, _ = self._rows(K, subs)
        return not bordered_determinant(prow, self.n, R, None, minimum_degree_order(prow, self.n))

    def solve(self, K, subs: Mapping | None = None) -> list:
        """Every output as an element of field K (element symbols replaced by subs first)."""
        prow, R, conv, poly_row = self._rows(K, subs)
        has_rhs = any(self.n in r and r[self.n] for r in prow)
        order = minimum_degree_order(prow, self.n)
        out, det_m = [], None
        for kind, form in self.forms:
            if kind == "const":
                out.append(conv(form))
                continue
            cform = {c: conv(v) for c, v in form.items()}
            cform = {c: v for c, v in cform.items() if v}
            if not cform or not has_rhs:
                out.append(K.zero)
                continue
            if det_m is None:
                det_m = bordered_determinant(prow, self.n, R, None, order)
                if not det_m:
                    raise AnalysisError("the Laplace-domain network equations are singular in this mode "
                                        f"{self.mode or ''}: part of the network is undetermined (an isolated "
                                        f"transformer port, a node fixed by nothing, or switches closed in a "
                                        f"loop such as both clutches of an MMR); pick another mode with "
                                        f"--mode NAME=off,...")
            crow, cden = poly_row(cform)
            num = bordered_determinant(prow, self.n, R, crow, order)
            out.append(K.field.new(-num, det_m * cden) if num else K.zero)
        return out


def _solve_or_nan(A: np.ndarray, b: np.ndarray) -> np.ndarray:
    try:
        return np.linalg.solve(A, b)
    except np.linalg.LinAlgError:
        return np.full(b.shape, np.nan + 0j)


def minimum_degree_order(rows: list[dict], n: int) -> list[int]:
    """A symmetric elimination order: unknowns with the fewest couplings first (a static
    minimum-degree order, which keeps the fraction-free elimination small)."""
    deg = [set() for _ in range(n)]
    for i in range(n):
        for j in rows[i]:
            if j < n and j != i:
                deg[i].add(j)
                deg[j].add(i)
    return sorted(range(n), key=lambda i: (len(deg[i]), i))


def bordered_determinant(rows: list[dict], n: int, R, bordered: dict | None, order: list[int] | None = None):
    """det M (bordered None) or det [[M, r], [c, 0]] with r = column n of rows and c =
    bordered, fraction-free (Bareiss) over the polynomial ring R. `order` permutes rows and
    columns of M alike, which leaves both determinants unchanged."""
    order = order if order is not None else list(range(n))
    pos = {old: new for new, old in enumerate(order)}
    pos[n] = n
    m = n if bordered is None else n + 1
    a = [[R.zero] * m for _ in range(m)]
    for i in range(n):
        for j, v in rows[i].items():
            if j < n or bordered is not None:
                a[pos[i]][pos[j]] = v
    if bordered is not None:
        for j, v in bordered.items():
            a[n][pos[j]] = v
    return ddm_idet(a, R)


def nodal_equations(branches: Sequence[Branch], couplings: Sequence[Coupling], nodes: Sequence[str],
                    mode: Mapping[str, str], *, inject: Mapping[str, Any] | None = None,
                    drive: str | None = None, outputs: Sequence[tuple], sign: int = 1) -> NodalEquations:
    """Modified-nodal Laplace equations of one mode's `branches` and `couplings` for one drive
    (the source channel `drive`, or unit flows `inject` at nodes), and the output forms:
    ('node', n), ('disp', n), ('across', a, b), ('flow', branch); `sign` scales every output."""
    branches = list(branches)
    by_name = {b.name: b for b in branches}
    nodes = list(nodes)
    syms: set = set()
    for b in branches:
        for x in (b.coef, b.signal.scale if b.signal else None):
            if x is not None:
                syms |= as_sympy(x).free_symbols
    for c in couplings:
        syms |= as_sympy(c.ratio).free_symbols
    syms -= {S, sp.pi}

    for b in branches:
        if b.a == b.b:
            raise AnalysisError(f"element '{b.element}' has both terminals on node '{b.a}'")
    # floating groups: node levels that nothing but through sources ties to ground
    g = nx.Graph()
    g.add_nodes_from(nodes + [GROUND])
    for b in branches:
        if b.kind is not Kind.FLOW_SOURCE:
            g.add_edge(b.a, b.b)
    group_of: dict[str, int] = {}
    groups: list[list[str]] = []
    for comp in nx.connected_components(g):
        if GROUND not in comp:
            groups.append(sorted(comp, key=nodes.index))
            for n in comp:
                group_of[n] = len(groups) - 1
    # loops of across sources (a zeroed one is a short) leave their flows undetermined
    sg = nx.Graph()
    for b in branches:
        if b.kind is Kind.ACROSS_SOURCE:
            if sg.has_node(b.a) and sg.has_node(b.b) and nx.has_path(sg, b.a, b.b):
                raise AnalysisError(f"loop of across sources through '{b.element}' (zeroed sources are "
                                    f"shorts): the flows in it are undetermined")
            sg.add_edge(b.a, b.b)

    def source_value(b: Branch):
        if drive is not None and b.signal is not None and b.signal.channel == drive:
            return as_sympy(b.signal.scale) * S ** b.signal.order
        return sp.Integer(0)

    inj = {n: as_sympy(v) for n, v in (inject or {}).items() if n != GROUND}
    net = [sp.Integer(0)] * len(groups)
    for n, v in inj.items():
        if n in group_of:
            net[group_of[n]] += v
    for b in branches:
        if b.kind is Kind.FLOW_SOURCE:
            val = source_value(b)          # the flow a -> b through the source is -val
            if b.a in group_of:
                net[group_of[b.a]] += val
            if b.b in group_of:
                net[group_of[b.b]] -= val
    for gi, v in enumerate(net):
        if sp.simplify(v) != 0:
            raise AnalysisError(f"node(s) {', '.join(groups[gi])} are joined to the rest only through "
                                f"through sources or the port, so the driven flow has nowhere to go "
                                f"(the response is infinite)")

    idx = {("e", n): i for i, n in enumerate(nodes)}
    flow_branches = [b for b in branches if b.kind is Kind.ACROSS_SOURCE or b.kind is None]
    for b in flow_branches:
        idx[("f", b.name)] = len(idx)
    rows: dict[int, dict[int, Any]] = {}
    rhs: dict[int, Any] = {}
    pinned = {grp[0] for grp in groups}

    def add(r, c, v):
        d = rows.setdefault(r, {})
        d[c] = d.get(c, 0) + v

    def addrhs(r, v):
        rhs[r] = rhs.get(r, 0) + v

    def kcl(n):
        return None if n == GROUND or n in pinned else idx[("e", n)]

    admittance = {}
    for b in branches:
        if b.kind is Kind.ACROSS_STORE:
            admittance[b.name] = as_sympy(b.coef) * S
        elif b.kind is Kind.FLOW_STORE:
            admittance[b.name] = 1 / (as_sympy(b.coef) * S)
        elif b.kind is Kind.CONDUCTANCE:
            admittance[b.name] = as_sympy(b.coef)
    for b in branches:
        if b.name in admittance:
            y = admittance[b.name]
            for n, sn in ((b.a, 1), (b.b, -1)):
                r = kcl(n)
                if r is None:
                    continue
                for m, sm in ((b.a, 1), (b.b, -1)):
                    if m != GROUND:
                        add(r, idx[("e", m)], sn * sm * y)
        elif b.kind is Kind.FLOW_SOURCE:
            val = source_value(b)
            if val != 0:
                for n, sn in ((b.a, 1), (b.b, -1)):
                    r = kcl(n)
                    if r is not None:
                        addrhs(r, sn * val)
        else:
            col = idx[("f", b.name)]
            for n, sn in ((b.a, 1), (b.b, -1)):
                r = kcl(n)
                if r is not None:
                    add(r, col, sn)
    for n, v in inj.items():
        r = kcl(n)
        if r is not None:
            addrhs(r, v)
    for n in pinned:
        add(idx[("e", n)], idx[("e", n)], 1)

    def across_row(r, a, b, coef):
        if a != GROUND:
            add(r, idx[("e", a)], coef)
        if b != GROUND:
            add(r, idx[("e", b)], -coef)

    for b in flow_branches:
        if b.kind is Kind.ACROSS_SOURCE:
            r = idx[("f", b.name)]
            across_row(r, b.a, b.b, 1)
            val = source_value(b)
            if val != 0:
                addrhs(r, val)
    coupled = set()
    for c in couplings:
        p1, p2 = by_name.get(c.port1), by_name.get(c.port2)
        if p1 is None or p2 is None:
            continue
        n_ratio = as_sympy(c.ratio)
        r1, r2 = idx[("f", p1.name)], idx[("f", p2.name)]
        across_row(r1, p2.a, p2.b, 1)           # u2 - n u1 = 0
        across_row(r1, p1.a, p1.b, -n_ratio)
        add(r2, r1, 1)                          # f1 + n f2 = 0
        add(r2, r2, n_ratio)
        coupled |= {p1.name, p2.name}
    for b in flow_branches:
        if b.kind is None and b.name not in coupled:
            raise AnalysisError(f"branch '{b.name}' of '{b.element}' has no law in this analysis (an "
                                f"uncoupled port)")

    forms = []
    for out in outputs:
        form: dict[int, Any] = {}

        def acc(col, v):
            form[col] = form.get(col, 0) + sign * v
        kind = out[0]
        if kind in ("node", "disp"):
            n = out[1]
            if n in group_of:
                raise AnalysisError(f"node '{n}' floats in this mode (nothing fixes its level); ask for an "
                                    f"across difference instead")
            if n != GROUND:
                acc(idx[("e", n)], 1 if kind == "node" else 1 / S)
        elif kind == "across":
            _, a, b = out
            if group_of.get(a, -1) != group_of.get(b, -1):
                raise AnalysisError(f"the across between '{a}' and '{b}' is undetermined: one of them floats "
                                    f"in this mode")
            if a != GROUND:
                acc(idx[("e", a)], 1)
            if b != GROUND:
                acc(idx[("e", b)], -1)
        elif kind == "flow":
            br = by_name[out[1]]
            if br.name in admittance:
                y = admittance[br.name]
                if br.a != GROUND:
                    acc(idx[("e", br.a)], y)
                if br.b != GROUND:
                    acc(idx[("e", br.b)], -y)
            elif br.kind is Kind.FLOW_SOURCE:
                forms.append(("const", -sign * source_value(br)))
                continue
            else:
                acc(idx[("f", br.name)], 1)
        forms.append(("lin", form))
    return NodalEquations(len(idx), rows, rhs, forms, syms, dict(mode))
