"""Reduced modes kept on disk (core.disk_cache), so that a later process reducing a mode of the
same structure skips the exact elimination that picks its states.

What is kept is the store selection of ``reduction.ModeSystem`` (step 1-2 of its method: which
energy stores are states, in what order, and each dependent store's value as a combination of
states and input derivatives), the part whose exact null spaces and rref cost most; the linear
system M z = K k is assembled afresh from it. The key is the mode's structure, exactly as the
in-memory cache keys it: the switch states, every branch (name, element, nodes, kind, coefficient
expression in the element symbols, input signal), the transformer couplings and the node order;
element values enter only as symbols, so one entry serves every value of a sweep.

The coefficients are written as expression trees of plain data (integers, rationals, doubles,
pi, +, *, ** and the symbols of this structure, looked up by name) and rebuilt with sympy's
constructors; nothing read is evaluated as code. An entry that does not decode, or does not fit
the structure (an unknown branch, symbol or label, a state order that is not 0..n-1), is ignored.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Mapping, Sequence

import sympy as sp

from ..core import disk_cache
from ..core.elements import Branch, Coupling
from ..core.laws import stored

KIND = "mode-stores"
Label = tuple


class Unencodable(ValueError):
    """An expression with a node the tree form does not have (it is then not cached)."""


@dataclass
class StoreSelection:
    """The states of a mode and the values of its dependent stores.

    ``order``: (branch name, state index or None) in ModeSystem.stores order; ``values``: per
    dependent store's branch name, {known label: coefficient}."""
    order: list[tuple[str, int | None]]
    values: dict[str, dict[Label, Any]]


def _text(x: Any) -> str:
    return sp.srepr(x) if isinstance(x, sp.Basic) else repr(x)


def structure_key(mode: Mapping[str, str], branches: Sequence[Branch], couplings: Sequence[Coupling],
                  nodes: Sequence[str]) -> str:
    """The text that identifies a mode's structure (``reduction.mode_system``'s key, written out)."""
    lines = [repr(sorted(mode.items())), repr(list(nodes))]
    for b in branches:
        signal = None if b.signal is None else (b.signal.channel, b.signal.order, _text(b.signal.scale))
        kind = None if b.kind is None else b.kind.value
        lines.append(repr((b.name, b.element, b.a, b.b, kind, _text(b.coef), signal, b.dissipative)))
    lines += [repr((c.port1, c.port2, _text(c.ratio))) for c in couplings]
    return "\n".join(lines)


def encode(e: Any) -> list:
    """An expression (sympy, or a Python int) as a tree of plain data; Unencodable otherwise."""
    if isinstance(e, bool):
        raise Unencodable(e)
    if isinstance(e, int):
        return ["n", str(e)]
    if not isinstance(e, sp.Basic):
        raise Unencodable(e)
    if e.is_Symbol:
        return ["S", e.name]
    if e.is_Integer:
        return ["I", str(int(e))]
    if e.is_Rational:
        return ["Q", str(int(e.p)), str(int(e.q))]
    if e.is_Float and e._prec == 53:
        return ["F", repr(float(e))]
    if e is sp.pi:
        return ["pi"]
    for op, cls in (("+", sp.Add), ("*", sp.Mul), ("**", sp.Pow)):
        if type(e) is cls:
            return [op] + [encode(a) for a in e.args]
    raise Unencodable(e)


def decode(tree: Any, symbols: Mapping[str, sp.Symbol]) -> Any:
    """The expression of an ``encode`` tree, its symbols taken from `symbols` by name; ValueError
    for anything else."""
    if not isinstance(tree, list) or not tree or not isinstance(tree[0], str):
        raise ValueError("not an expression tree")
    tag, args = tree[0], tree[1:]
    leaf = len(args) == 1 and isinstance(args[0], str)
    if tag == "n" and leaf:
        return int(args[0])
    if tag == "I" and leaf:
        return sp.Integer(int(args[0]))
    if tag == "Q" and len(args) == 2 and all(isinstance(a, str) for a in args):
        return sp.Rational(int(args[0]), int(args[1]))
    if tag == "F" and leaf:
        return sp.Float(float(args[0]))
    if tag == "S" and leaf and args[0] in symbols:
        return symbols[args[0]]
    if tag == "pi" and not args:
        return sp.pi
    if tag in ("+", "*") and len(args) >= 2 or tag == "**" and len(args) == 2:
        parts = [decode(a, symbols) for a in args]
        return sp.Add(*parts) if tag == "+" else sp.Mul(*parts) if tag == "*" else sp.Pow(*parts)
    raise ValueError(f"not an expression tree node: {tag!r}")


def _symbols(branches: Sequence[Branch], couplings: Sequence[Coupling]) -> dict[str, sp.Symbol]:
    """The symbols a coefficient of this structure may hold, by name; ValueError where two of
    them share a name (a name would not say which)."""
    found: set = set()
    for x in [b.coef for b in branches] + [b.signal.scale for b in branches if b.signal] + \
            [c.ratio for c in couplings]:
        if isinstance(x, sp.Basic):
            found |= x.free_symbols
    table = {s.name: s for s in found}
    if len(table) != len(found):
        raise ValueError("two symbols of the structure share a name")
    return table


def _label(raw: Any, n_states: int, channels: set) -> Label:
    """A known label read back: ('x', state) or ('w', channel, order); ValueError otherwise."""
    if isinstance(raw, list) and len(raw) == 2 and raw[0] == "x" and type(raw[1]) is int and 0 <= raw[1] < n_states:
        return ("x", raw[1])
    if isinstance(raw, list) and len(raw) == 3 and raw[0] == "w" and raw[1] in channels \
            and type(raw[2]) is int and raw[2] >= 0:
        return ("w", raw[1], raw[2])
    raise ValueError(f"not a known label: {raw!r}")


def to_body(selection: StoreSelection) -> dict:
    """The JSON body of a selection (Unencodable where a coefficient has no tree form)."""
    values = {name: [[list(lab), encode(c)] for lab, c in terms.items()] for name, terms in selection.values.items()}
    return {"order": [[name, state] for name, state in selection.order], "values": values}


def from_body(body: Any, branches: Sequence[Branch], couplings: Sequence[Coupling]) -> StoreSelection:
    """The selection of a body read back, checked against this structure; ValueError (or
    TypeError, KeyError) where it does not fit."""
    names = [b.name for b in branches if stored(b) is not None]
    order = [(str(name), state) for name, state in body["order"]]
    if sorted(n for n, _ in order) != sorted(names):
        raise ValueError("the stores differ from the structure's")
    states = [s for _, s in order if s is not None]
    if states != list(range(len(states))) or any(type(s) is not int for s in states):
        raise ValueError("the states are not numbered 0..n-1 in order")
    dependent = {n for n, s in order if s is None}
    if set(body["values"]) != dependent:
        raise ValueError("the dependent stores differ")
    symbols = _symbols(branches, couplings)
    channels = {b.signal.channel for b in branches if b.signal}
    values = {name: {_label(lab, len(states), channels): decode(tree, symbols) for lab, tree in terms}
              for name, terms in body["values"].items()}
    return StoreSelection(order, values)


def load(key: str, branches: Sequence[Branch], couplings: Sequence[Coupling]) -> StoreSelection | None:
    """The selection kept on disk for this structure, or None (absent, off, or not fitting)."""
    body = disk_cache.read(KIND, key)
    if body is None:
        return None
    try:
        return from_body(body, branches, couplings)
    except (ValueError, TypeError, KeyError, AttributeError, RecursionError):
        return None


def save(key: str, selection: StoreSelection, branches: Sequence[Branch], couplings: Sequence[Coupling]) -> bool:
    """Keep `selection` on disk; False where the cache is off, or a coefficient has no tree form or
    a symbol that its name would not find again."""
    if disk_cache.cache_dir() is None:
        return False
    try:
        table = _symbols(branches, couplings)
        held = {s for terms in selection.values.values() for c in terms.values()
                if isinstance(c, sp.Basic) for s in c.free_symbols}
        if any(table.get(s.name) is not s for s in held):
            return False
        body = to_body(selection)
    except (Unencodable, ValueError):
        return False
    return disk_cache.write(KIND, key, body)
