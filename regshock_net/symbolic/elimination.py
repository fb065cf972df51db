"""Exact sparse elimination of a linear system ``M z = K k`` with symbolic coefficients.

The tableau of a network is very sparse (a few entries per row) and most of its coefficients
are +-1. Dense LU over the field of rational functions of every element symbol fills it in and
pays for each operation in a field of hundreds of generators. Here instead:

- Markowitz pivoting: each step takes, among the entries of the shortest column and of the
  shortest row, the one of least fill ``(row length - 1)(column length - 1)``, and among equal
  fill the simplest coefficient (+-1 first), so most eliminations are additions and
  coefficients stay small;
- every coefficient (given or created by an update) is put in lowest terms in the field of
  fractions over the few symbols it contains (``lowest_terms``): exact, canonical, and an
  exact zero is dropped (no spurious fill, never a zero pivot);
- back-substitution gives only the unknowns asked for (and those they depend on), each a
  sparse row over the knowns.

On the tableau of a ladder or chain of masses every step touches a bounded number of entries
of bounded size, so the work grows linearly with the network.
"""
from __future__ import annotations

import heapq
from dataclasses import dataclass
from functools import lru_cache
from typing import Iterable, Mapping

import sympy as sp
from sympy.polys.polyerrors import CoercionFailed

from ..core.expressions import as_sympy

Row = dict[int, sp.Expr]


class SingularSystem(ValueError):
    """The system has no unique solution (a column or row without a nonzero coefficient)."""


def _is_monomial(expr: sp.Expr) -> bool:
    """A number, a symbol, an integer power of a symbol, or a product of those."""
    def atom(f: sp.Expr) -> bool:
        return f.is_Number or f.is_Symbol or (f.is_Pow and f.base.is_Symbol and f.exp.is_Integer)
    return atom(expr) or (expr.is_Mul and all(atom(f) for f in expr.args))


@lru_cache(maxsize=4096)
def _field(gens: tuple[sp.Expr, ...]):
    return sp.QQ.frac_field(*gens)


def lowest_terms(expr: sp.Expr) -> sp.Expr:
    """``expr`` (a rational function of symbols and pi) as p/q in lowest terms, in the
    canonical form of sympy's field of fractions over its own symbols (pi first, then the
    symbols sorted by name; integer coefficients, positive leading coefficient of q): the form
    does not depend on how the value was computed. Monomials are already in that form."""
    if _is_monomial(expr):
        return expr
    gens = sorted(expr.free_symbols, key=str)
    if expr.has(sp.pi):
        gens.insert(0, sp.pi)
    if not gens:
        return expr
    field = _field(tuple(gens))
    try:
        value = field.from_sympy(expr)
    except (ValueError, CoercionFailed):           # not a rational function (a root, exp, ...)
        return sp.cancel(expr)
    value = value.new(value.numer, value.denom)    # from_sympy leaves 1/(-a - b) as it is: cancel
    return field.to_sympy(value)


def _complexity(value: sp.Expr) -> int:
    """Rank of a pivot: +-1, other numbers, monomials, anything else."""
    if value.is_Number:
        return 0 if abs(value) == 1 else 1
    if value.is_Symbol or value.is_Pow or value.is_Mul:
        return 2
    return 3 + len(value.args)


@dataclass
class Pivot:
    """One elimination step: ``value * z[col] + sum others[u] z[u] = sum rhs[k] k[k]``, where
    every ``u`` in ``others`` is pivoted later."""
    col: int
    value: sp.Expr
    others: Row
    rhs: Row


class SparseElimination:
    """Exact Markowitz elimination of ``M z = K k`` (square M, sympy entries). Rows are given as
    ``{column: coefficient}``; zero coefficients may be omitted."""

    def __init__(self, lhs: list[Mapping[int, sp.Expr]], rhs: list[Mapping[int, sp.Expr]], n_unknowns: int):
        if len(lhs) != n_unknowns or len(rhs) != n_unknowns:
            raise SingularSystem(f"{len(lhs)} equations for {n_unknowns} unknowns")
        self.n = n_unknowns
        self.rows: list[Row] = [_nonzero(r) for r in lhs]
        self.rhs: list[Row] = [_nonzero(r) for r in rhs]
        self.col_rows: list[set[int]] = [set() for _ in range(n_unknowns)]
        for i, r in enumerate(self.rows):
            for j in r:
                self.col_rows[j].add(i)
        self.pivots: list[Pivot] = []
        self.step_of: dict[int, int] = {}
        self._solution: dict[int, Row] = {}       # ``solve``: rows of z = T k found so far
        self._eliminate()

    # --- forward elimination -------------------------------------------------------------------
    def _eliminate(self) -> None:
        live_rows, live_cols = set(range(self.n)), set(range(self.n))
        row_heap = [(len(r), i) for i, r in enumerate(self.rows)]
        col_heap = [(len(c), j) for j, c in enumerate(self.col_rows)]
        heapq.heapify(row_heap)
        heapq.heapify(col_heap)
        while live_cols:
            r_min = _top(row_heap, live_rows, lambda i: len(self.rows[i]))
            c_min = _top(col_heap, live_cols, lambda j: len(self.col_rows[j]))
            if not self.rows[r_min]:
                raise SingularSystem(f"equation {r_min} has no unknown left: the equations are dependent")
            if not self.col_rows[c_min]:
                raise SingularSystem(f"unknown {c_min} has no nonzero coefficient left: it is undetermined")
            p, c = self._choose(r_min, c_min)
            touched = self._pivot(p, c)
            live_rows.discard(p)
            live_cols.discard(c)
            for i in touched:
                heapq.heappush(row_heap, (len(self.rows[i]), i))
            for j in self.pivots[-1].others:          # only these columns changed
                heapq.heappush(col_heap, (len(self.col_rows[j]), j))

    def _choose(self, r_min: int, c_min: int) -> tuple[int, int]:
        """The pivot of least fill among the entries of the shortest row and column."""
        n_col = len(self.col_rows[c_min]) - 1
        n_row = len(self.rows[r_min]) - 1
        cands = [((len(self.rows[i]) - 1) * n_col, _complexity(self.rows[i][c_min]), i, c_min)
                 for i in self.col_rows[c_min]]
        cands += [(n_row * (len(self.col_rows[j]) - 1), _complexity(v), r_min, j)
                  for j, v in self.rows[r_min].items()]
        _, _, p, c = min(cands)
        return p, c

    def _pivot(self, p: int, c: int) -> set[int]:
        """Eliminate z[c] with row p from every other row; record the step."""
        prow, prhs = self.rows[p], self.rhs[p]
        value = prow.pop(c)
        for j in prow:
            self.col_rows[j].discard(p)
        self.col_rows[c].discard(p)
        touched = set(self.col_rows[c])
        for i in touched:
            row = self.rows[i]
            factor = lowest_terms(row.pop(c) / value)
            for j, v in prow.items():
                new = lowest_terms(row.get(j, 0) - factor * v)
                if new == 0:
                    if row.pop(j, None) is not None:
                        self.col_rows[j].discard(i)
                else:
                    if j not in row:
                        self.col_rows[j].add(i)
                    row[j] = new
            rhs = self.rhs[i]
            for k, v in prhs.items():
                new = lowest_terms(rhs.get(k, 0) - factor * v)
                if new == 0:
                    rhs.pop(k, None)
                else:
                    rhs[k] = new
        self.col_rows[c] = set()
        self.step_of[c] = len(self.pivots)
        self.pivots.append(Pivot(c, value, prow, prhs))
        self.rows[p], self.rhs[p] = {}, {}
        return touched

    # --- back-substitution ---------------------------------------------------------------------
    def solve(self, wanted: Iterable[int]) -> dict[int, Row]:
        """Rows of z = T k for the unknowns `wanted` (and what they depend on): {unknown:
        {known: coefficient}} with only nonzero coefficients, each in lowest terms."""
        cache = self._solution
        need, stack = set(), [c for c in wanted if c not in cache]
        while stack:
            c = stack.pop()
            if c in need or c in cache:
                continue
            need.add(c)
            stack.extend(u for u in self.pivots[self.step_of[c]].others if u not in cache)
        for c in sorted(need, key=self.step_of.get, reverse=True):
            pv = self.pivots[self.step_of[c]]
            terms: dict[int, list[sp.Expr]] = {k: [v] for k, v in pv.rhs.items()}
            for u, a in pv.others.items():
                for k, v in cache[u].items():
                    terms.setdefault(k, []).append(-a * v)
            row = {}
            for k, ts in terms.items():
                value = lowest_terms(sp.Add(*ts) / pv.value)
                if value != 0:
                    row[k] = value
            cache[c] = row
        return {c: cache[c] for c in wanted}


def _nonzero(row: Mapping[int, sp.Expr]) -> Row:
    """The nonzero coefficients of a row, in lowest terms (a given entry may be a zero in
    disguise: it must never become a pivot)."""
    out = {}
    for j, v in row.items():
        v = lowest_terms(as_sympy(v))
        if v != 0:
            out[j] = v
    return out


def _top(heap: list[tuple[int, int]], live: set[int], size) -> int:
    """Index at the top of a lazily updated heap of (size, index): stale entries dropped."""
    while heap:
        n, i = heap[0]
        if i in live and n == size(i):
            return i
        heapq.heappop(heap)
    raise SingularSystem("no unknown left to pivot")  # pragma: no cover (live is never empty here)
