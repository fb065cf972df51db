"""The exact Laplace-domain nodal solver of one mode (used by the frequency domain).

Unknowns are every node potential X_n(s) and the flow of every branch without an admittance
(across sources, transformer ports); admittances are ACROSS_STORE coef s, FLOW_STORE
1/(coef s), CONDUCTANCE coef; couplings are ideal transformers u2 = n u1, f1 = -n f2; KCL holds
at every node. Three routes to an output c^T M^-1 r:

* ``solve``: exact, -det([[M, r], [c^T, 0]]) / det M fraction-free (Bareiss over the
  polynomial ring of s, pi and the element symbols) in a static minimum-degree order, so results
  are rational functions in lowest terms;
* ``nested``: exact, the same elimination on expressions that are never expanded (continued
  fractions), whose size grows polynomially with the network;
* ``numeric``: numbers bound, the batch of matrices over frequency solved numerically
  (nodal_numeric).
"""
from __future__ import annotations

import random
from dataclasses import dataclass
from typing import Any, Callable, Iterable, Mapping, Sequence

import sympy as sp
from sympy.polys.matrices.dense import ddm_idet

from ..core.elements import GROUND, Branch, Coupling
from ..core.errors import AnalysisError
from ..core.expressions import as_sympy
from ..core.laws import incidence
from ..core.network import across_source_loop
from .nodal_numeric import laurent_system
from .stamps import across_of, coupled_ports, floating_groups, laplace_stamp, scaled, transformer_stamp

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
        The equations become a few constant matrices (one per power of s), solved per frequency
        by a batched LU with partial pivoting (banded where the network is a chain or ladder):
        cheap, and well conditioned where the exact rational function has coefficients too
        large for floating point."""
        return laurent_system(self.n, self.rows, self.rhs, self.forms, subs).evaluate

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
                    raise singular_error(self.mode)
            crow, cden = poly_row(cform)
            num = bordered_determinant(prow, self.n, R, crow, order)
            out.append(K.field.new(-num, det_m * cden) if num else K.zero)
        return out

    def nested(self, subs: Mapping | None = None) -> list:
        """Every output as a nested sympy expression, never expanded (element symbols replaced
        by subs first): see nested_elimination."""
        return nested_elimination(self.n, self.rows, self.rhs, self.forms, subs, self.mode)


def singular_error(mode: Mapping) -> AnalysisError:
    return AnalysisError("the Laplace-domain network equations are singular in this mode "
                         f"{dict(mode) or ''}: part of the network is undetermined (an isolated "
                         f"transformer port, a node fixed by nothing, or switches closed in a "
                         f"loop such as both clutches of an MMR); pick another mode with "
                         f"--mode NAME=off,...")


_PRIME = 2 ** 61 - 1          # zero tests of entries at random points modulo this prime


def _mod_value(e: sp.Expr, point: dict, rng: random.Random) -> int:
    """A rational function of s, pi and the symbols at a random point, modulo _PRIME (ValueError
    if a denominator vanishes there)."""
    if e.is_Rational:
        return e.p * pow(e.q, -1, _PRIME) % _PRIME
    if e.is_Float:
        return _mod_value(sp.Rational(e), point, rng)
    if e.is_Symbol or e.is_NumberSymbol:
        return point.setdefault(e, rng.randrange(2, _PRIME - 1))
    if e.is_Add or e.is_Mul:
        vals = [_mod_value(a, point, rng) for a in e.args]
        out = 0 if e.is_Add else 1
        for v in vals:
            out = (out + v if e.is_Add else out * v) % _PRIME
        return out
    if e.is_Pow and e.exp.is_Integer:
        return pow(_mod_value(e.base, point, rng), int(e.exp), _PRIME)
    raise AnalysisError(f"the network entry {e} is not a rational function of s and the parameters")


def nested_elimination(n: int, rows: Mapping, rhs: Mapping, forms: list, subs: Mapping | None = None,
                       mode: Mapping | None = None) -> list:
    """The outputs c^T M^-1 r as nested expressions: Gaussian elimination of the bordered matrix
    [[M, r], [C, 0]] down to its corner -C M^-1 r, without expanding anything (each update
    a_rc - a_rj a_ic / a_ij is a new node over the old ones). Pivots in Markowitz order
    (least fill) among entries that are not identically zero; every entry is tracked at two
    random points modulo a 61-bit prime, an entry zero at both being dropped as identically
    zero (wrong with probability about 1e-17 per entry). For a chain or a tree the result is a
    continued fraction whose size grows linearly with the number of elements."""
    for seed in range(1, 6):
        try:
            return _eliminate(n, rows, rhs, forms, subs, mode or {}, random.Random(seed))
        except ValueError:                 # a denominator vanished at the random point: redraw
            continue
    raise AnalysisError("the nested elimination found a denominator that is identically zero")


def _eliminate(n, rows, rhs, forms, subs, mode, rng) -> list:
    points: list[dict] = [{}, {}]
    a: dict[int, dict[int, tuple]] = {}
    col_rows: dict[int, set] = {}

    def put(i, j, e):
        e = as_sympy(e)
        e = e.xreplace(subs) if subs else e
        vals = tuple(_mod_value(e, p, rng) for p in points)
        if any(vals):
            a.setdefault(i, {})[j] = (e, vals)
            col_rows.setdefault(j, set()).add(i)
    for i, row in rows.items():
        for j, v in row.items():
            put(i, j, v)
    for i, v in rhs.items():
        put(i, n, v)
    border = {}
    for k, (kind, form) in enumerate(forms):
        if kind == "lin":
            border[k] = n + 1 + len(border)
            for j, v in form.items():
                put(border[k], j, v)
    rows_left, cols_left = set(range(n)), set(range(n))
    for _ in range(n):
        pivot = _markowitz_pivot(a, col_rows, rows_left, cols_left)
        if pivot is None:
            raise singular_error(mode)
        _pivot_step(a, col_rows, *pivot)
        rows_left.discard(pivot[0])
        cols_left.discard(pivot[1])
    out = []
    for k, (kind, form) in enumerate(forms):
        if kind == "const":
            e = as_sympy(form)
            out.append(e.xreplace(subs) if subs else e)
        else:
            corner = a.get(border[k], {}).get(n)
            out.append(-corner[0] if corner else sp.Integer(0))
    return out


def _markowitz_pivot(a, col_rows, rows_left, cols_left) -> tuple[int, int] | None:
    """(row, column) in the unknown block with the least fill (r - 1)(c - 1), the diagonal
    preferred, among entries nonzero at both points."""
    best, where = None, None
    for i in rows_left:
        row = a.get(i, {})
        for j, (_, vals) in row.items():
            if j in cols_left and all(vals):
                cost = ((len(row) - 1) * (len(col_rows[j]) - 1), i != j, i, j)
                if best is None or cost < best:
                    best, where = cost, (i, j)
    return where


def _pivot_step(a, col_rows, i: int, j: int) -> None:
    """Eliminate column j from every other row with pivot row i (entries as nested sympy
    expressions with their values at the random points), then drop row i and column j."""
    pe, pv = a[i][j]
    inv = [pow(v, -1, _PRIME) for v in pv]
    prow = [(c, ce, cv) for c, (ce, cv) in a[i].items() if c != j]
    for r in col_rows[j] - {i}:
        row = a[r]
        re_, rv = row.pop(j)
        factor = [x * y % _PRIME for x, y in zip(rv, inv)]
        for c, ce, cv in prow:
            old = row.get(c)
            vals = tuple((o - f * x) % _PRIME for o, f, x in zip(old[1] if old else (0, 0), factor, cv))
            if any(vals):
                row[c] = ((old[0] if old else 0) - re_ * ce / pe, vals)
                col_rows[c].add(r)
            elif old:
                del row[c]
                col_rows[c].discard(r)
    for c in a.pop(i):
        col_rows[c].discard(i)
    col_rows[j] = set()


def dag_xreplace(expr: sp.Expr, subs: Mapping) -> sp.Expr:
    """expr.xreplace(subs), each distinct subexpression rebuilt once: linear in the number of
    distinct subexpressions, where xreplace walks every path of a shared (nested) expression."""
    if not subs:
        return expr
    done: dict = {}
    stack = [expr]
    while stack:
        e = stack[-1]
        if e in done:
            stack.pop()
        elif e in subs:
            done[e] = subs[e]
        elif not e.args:
            done[e] = e
        else:
            todo = [a for a in e.args if a not in done]
            if todo:
                stack.extend(todo)
                continue
            args = [done[a] for a in e.args]
            done[e] = e.func(*args) if any(x is not y for x, y in zip(args, e.args)) else e
    return done[expr]


def dag_size(expr: sp.Expr) -> int:
    """The number of distinct subexpressions of expr (the length of its straight-line program)."""
    seen, stack = set(), [expr]
    while stack:
        e = stack.pop()
        if e not in seen:
            seen.add(e)
            stack.extend(e.args)
    return len(seen)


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
    groups = floating_groups(nodes, branches)     # levels that nothing but flow sources fix
    group_of = {n: gi for gi, g in enumerate(groups) for n in g}
    loop = across_source_loop(branches)           # a zeroed across source is a short
    if loop:
        raise AnalysisError(f"loop of across sources through '{loop[-1].element}' (zeroed sources are "
                            f"shorts): the flows in it are undetermined")

    def source_value(b: Branch):
        if drive is not None and b.signal is not None and b.signal.channel == drive:
            return as_sympy(b.signal.scale) * S ** b.signal.order
        return sp.Integer(0)

    laws = {b.name: laplace_stamp(b, S) for b in branches if b.kind is not None}
    inj = {n: as_sympy(v) for n, v in (inject or {}).items() if n != GROUND}
    net = [sp.Integer(0)] * len(groups)
    for n, v in inj.items():
        if n in group_of:
            net[group_of[n]] += v
    for b in branches:
        law = laws.get(b.name)
        if law is not None and law.form != "across":      # the flow a -> b it sets, injected at b
            val = law.source * source_value(b)
            if b.a in group_of:
                net[group_of[b.a]] -= val
            if b.b in group_of:
                net[group_of[b.b]] += val
    for gi, v in enumerate(net):
        if sp.simplify(v) != 0:
            raise AnalysisError(f"node(s) {', '.join(groups[gi])} are joined to the rest only through "
                                f"through sources or the port, so the driven flow has nowhere to go "
                                f"(the response is infinite)")

    idx = {("e", n): i for i, n in enumerate(nodes)}
    flow_branches = [b for b in branches if b.kind is None or laws[b.name].form == "across"]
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

    admittance = {name: law.admittance for name, law in laws.items() if law.form == "admittance"}
    for b in branches:
        law = laws.get(b.name)
        ends = incidence(b.a, b.b)
        if law is not None and law.form != "across":      # f = Y u + w: w's share of KCL moves right
            y, w = law.admittance, law.source * source_value(b)
            for n, sn in ends.items():
                r = kcl(n)
                if r is None:
                    continue
                for m, sm in ends.items():
                    if y != 0:
                        add(r, idx[("e", m)], sn * sm * y)
                if w != 0:
                    addrhs(r, -sn * w)
        else:
            col = idx[("f", b.name)]
            for n, sn in ends.items():
                r = kcl(n)
                if r is not None:
                    add(r, col, sn)
    for n, v in inj.items():
        r = kcl(n)
        if r is not None:
            addrhs(r, v)
    for n in pinned:
        add(idx[("e", n)], idx[("e", n)], 1)

    def put(r, row: dict):
        for lab, v in row.items():
            add(r, idx[lab], v)

    for b in flow_branches:
        law = laws.get(b.name)
        if law is not None:                                  # across * u = source S
            r = idx[("f", b.name)]
            put(r, scaled(across_of(b), law.across_coef))
            val = law.source * source_value(b)
            if val != 0:
                addrhs(r, val)
    coupled = set()
    for p1, p2, ratio in coupled_ports(couplings, by_name):
        across_row, flow_row = transformer_stamp(p1, p2, as_sympy(ratio))
        put(idx[("f", p1.name)], across_row)                 # u2 - n u1 = 0
        put(idx[("f", p2.name)], flow_row)                   # f1 + n f2 = 0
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
            elif br.name in laws and laws[br.name].form == "flow":
                forms.append(("const", sign * laws[br.name].source * source_value(br)))
                continue
            else:
                acc(idx[("f", br.name)], 1)
        forms.append(("lin", form))
    return NodalEquations(len(idx), rows, rhs, forms, syms, dict(mode))
