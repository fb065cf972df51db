"""Python functions that evaluate lists of sympy expressions in floating point.

The entries of a mode's matrices are small rational expressions in the element parameters
(k_{spring}, 2 pi / l_{screw}, 1 / R_{load}). They are printed here to Python source over the
``math`` module and compiled once per mode: the same arithmetic as sympy's ``lambdify(...,
"math")``, without loading its code printers (about 20 ms at start-up). An expression with a
node this printer does not know (a function outside ``math``) goes through ``lambdify``.
"""
from __future__ import annotations

import math
from typing import Callable, Sequence

import sympy as sp

_FUNCTIONS = {"exp", "log", "sin", "cos", "tan", "asin", "acos", "atan", "sinh", "cosh", "tanh",
              "asinh", "acosh", "atanh", "atan2"}


class _Unknown(Exception):
    """An expression node without a plain Python form here."""


def _code(e: sp.Basic, names: dict[sp.Symbol, str]) -> str:
    if e.is_Symbol:
        if e not in names:
            raise _Unknown(e)
        return names[e]
    if e.is_Integer:
        return f"{int(e)}.0"
    if e.is_Rational:
        return f"({int(e.p)}.0/{int(e.q)}.0)"
    if e.is_Float or e.is_NumberSymbol:
        return repr(float(e))
    if e.is_Add:
        return "(" + " + ".join(_code(a, names) for a in e.args) + ")"
    if e.is_Mul:                        # x / y, not x * y**-1: one rounding, as lambdify
        num = [a for a in e.args if not (a.is_Pow and a.args[1].is_negative)]
        den = [a.args[0] ** -a.args[1] for a in e.args if a.is_Pow and a.args[1].is_negative]
        top = "*".join(_code(a, names) for a in num) or "1.0"
        return f"({top}/({'*'.join(_code(a, names) for a in den)}))" if den else f"({top})"
    if e.is_Pow:
        base, power = e.args
        if power == sp.S.Half:
            return f"math.sqrt({_code(base, names)})"
        if power.is_negative:
            return f"(1.0/{_code(base ** -power, names)})"
        exponent = str(int(power)) if power.is_Integer else _code(power, names)
        return f"({_code(base, names)}**{exponent})"
    if isinstance(e, sp.Abs):
        return f"abs({_code(e.args[0], names)})"
    if isinstance(e, sp.Function) and type(e).__name__ in _FUNCTIONS:
        return f"math.{type(e).__name__}(" + ", ".join(_code(a, names) for a in e.args) + ")"
    raise _Unknown(e)


def numeric_function(symbols: Sequence[sp.Symbol], exprs: Sequence[sp.Basic]) -> Callable[..., list]:
    """f(*values) -> [float(expr) for expr in exprs] with `symbols` bound to `values`."""
    names = {s: f"p{i}" for i, s in enumerate(symbols)}
    try:
        body = ", ".join(_code(_expression(e), names) for e in exprs)
    except _Unknown:
        return sp.lambdify(list(symbols), list(exprs), "math")
    source = f"def _entries({', '.join(names.values())}):\n    return [{body}]\n"
    scope: dict = {"math": math}
    # the source is printed here from sympy trees alone: argument names p0, p1, ..., numbers as
    # repr(float) and int, functions from a fixed list; no symbol name or user text is printed
    exec(compile(source, "<mode entries>", "exec"), scope)  # safe: printed from sympy trees only
    return scope["_entries"]


def _expression(e) -> sp.Basic:
    """A matrix entry as a sympy expression (a plain number becomes one; text is refused)."""
    if isinstance(e, sp.Basic):
        return e
    if isinstance(e, (int, float)) and not isinstance(e, bool):
        return sp.Integer(e) if isinstance(e, int) else sp.Float(e)
    raise TypeError(f"a mode entry must be a sympy expression or a number, not {type(e).__name__}")
