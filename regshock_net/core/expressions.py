"""Safe arithmetic expressions for netlist fields.

The text is parsed with :mod:`ast` and the tree is walked against a whitelist; the sympy
expression is built node by node. Nothing is ever evaluated with ``eval``, ``exec`` or
``sympify``.
"""
from __future__ import annotations

import ast
import math
from collections.abc import Callable, Mapping

import sympy

from .errors import NetlistError
from .names import shown

__all__ = ["parse_expression", "api_value", "as_sympy", "FUNCTIONS", "RESERVED", "MAX_LENGTH", "MAX_EXPONENT"]

MAX_LENGTH = 1000
MAX_EXPONENT = 64

FUNCTIONS: dict[str, Callable[[sympy.Expr], sympy.Expr]] = {
    "sqrt": sympy.sqrt, "sin": sympy.sin, "cos": sympy.cos, "tan": sympy.tan,
    "exp": sympy.exp, "log": sympy.log, "abs": sympy.Abs,
}
RESERVED: dict[str, sympy.Expr] = {"pi": sympy.pi, "e": sympy.E}

_ALLOWED = "use numbers, parameter names, + - * / ** and sqrt/sin/cos/tan/exp/log/abs"
_BINOPS = {ast.Add: "+", ast.Sub: "-", ast.Mult: "*", ast.Div: "/", ast.Pow: "**"}
_OTHER_OPS = {
    ast.Mod: "%", ast.FloorDiv: "//", ast.MatMult: "@", ast.LShift: "<<", ast.RShift: ">>",
    ast.BitOr: "|", ast.BitXor: "^", ast.BitAnd: "&", ast.Not: "not", ast.Invert: "~",
}
_CONSTRUCTS = {
    ast.Attribute: "attribute access ('.')", ast.Subscript: "subscript ('[...]')",
    ast.Lambda: "lambda", ast.ListComp: "comprehension", ast.SetComp: "comprehension",
    ast.DictComp: "comprehension", ast.GeneratorExp: "generator expression",
    ast.Compare: "comparison", ast.BoolOp: "boolean operator (and/or)",
    ast.IfExp: "conditional expression", ast.NamedExpr: "assignment expression (':=')",
    ast.Tuple: "tuple", ast.List: "list", ast.Dict: "dict", ast.Set: "set",
    ast.Starred: "starred argument", ast.JoinedStr: "f-string", ast.Await: "await",
    ast.Yield: "yield", ast.YieldFrom: "yield", ast.Slice: "slice",
}


class _Walker:
    """Turns a whitelisted AST into a sympy expression."""

    def __init__(self, text: str, names: Mapping[str, sympy.Expr], what: str):
        self.source = text
        self.text = text if len(text) <= 80 else text[:77] + "..."  # as shown in messages
        self.names = names
        self.prefix = f"{what}: " if what else ""

    def fail(self, message: str) -> NetlistError:
        return NetlistError(f"{self.prefix}{message}")

    def not_allowed(self, construct: str) -> NetlistError:
        return self.fail(f"{construct} (in '{self.text}') is not allowed in expressions; "
                         f"{_ALLOWED}")

    def build(self, node: ast.AST) -> sympy.Expr:
        if isinstance(node, ast.Expression):
            return self.build(node.body)
        if isinstance(node, ast.Constant):
            return self.constant(node)
        if isinstance(node, ast.Name):
            return self.name(node.id)
        if isinstance(node, ast.BinOp):
            return self.binop(node)
        if isinstance(node, ast.UnaryOp):
            return self.unaryop(node)
        if isinstance(node, ast.Call):
            return self.call(node)
        raise self.not_allowed(_CONSTRUCTS.get(type(node), type(node).__name__))

    def constant(self, node: ast.Constant) -> sympy.Expr:
        value = node.value
        if isinstance(value, bool) or value is None or value is Ellipsis:
            raise self.not_allowed(f"the constant {value!r}")
        if isinstance(value, str):
            raise self.not_allowed("a string literal")
        if isinstance(value, bytes):
            raise self.not_allowed("a bytes literal")
        if isinstance(value, complex):
            raise self.not_allowed("a complex number")
        if isinstance(value, int):
            return sympy.Integer(value)
        if isinstance(value, float):
            if not math.isfinite(value):
                raise self.fail(f"number out of range in '{self.text}'")
            literal = (ast.get_source_segment(self.source, node) or repr(value)).replace("_", "")
            return sympy.Float(literal, 17)
        raise self.not_allowed(f"the constant {value!r}")

    def name(self, ident: str) -> sympy.Expr:
        if ident in RESERVED:
            return RESERVED[ident]
        if ident in self.names:
            return _as_sympy(self.names[ident], ident)
        if ident in FUNCTIONS:
            raise self.fail(f"function '{ident}' must be called with one argument, "
                            f"e.g. {ident}(x), in '{self.text}'")
        exc = self.fail(f"undefined name '{ident}' in expression '{self.text}'; define it under parameters:")
        exc.undefined = ident           # a reader may define it first and try again
        raise exc

    def binop(self, node: ast.BinOp) -> sympy.Expr:
        op = type(node.op)
        if op not in _BINOPS:
            raise self.not_allowed(f"operator '{_OTHER_OPS.get(op, op.__name__)}'")
        left = self.build(node.left)
        right = self.build(node.right)
        if op is ast.Add:
            return left + right
        if op is ast.Sub:
            return left - right
        if op is ast.Mult:
            return left * right
        if op is ast.Div:
            return left / right
        return self.power(node, left, right)

    def power(self, node: ast.BinOp, base: sympy.Expr, exponent: sympy.Expr) -> sympy.Expr:
        if exponent.is_number and _too_large(exponent):
            raise self.fail(f"exponent {exponent} too large in '{self.text}' "
                            f"(|exponent| must be <= {MAX_EXPONENT})")
        if base.is_number and exponent.is_number and _has_pow(node.left):
            raise self.fail(f"nested powers of numbers are not allowed in '{self.text}'")
        return base ** exponent

    def unaryop(self, node: ast.UnaryOp) -> sympy.Expr:
        operand = self.build(node.operand)
        if isinstance(node.op, ast.USub):
            return -operand
        if isinstance(node.op, ast.UAdd):
            return operand
        op = type(node.op)
        raise self.not_allowed(f"operator '{_OTHER_OPS.get(op, op.__name__)}'")

    def call(self, node: ast.Call) -> sympy.Expr:
        if not isinstance(node.func, ast.Name):
            raise self.not_allowed(_CONSTRUCTS.get(type(node.func), "calling an expression"))
        fname = node.func.id
        if fname not in FUNCTIONS:
            raise self.not_allowed(f"calling '{fname}'")
        if node.keywords:
            raise self.not_allowed(f"a keyword argument to {fname}()")
        if len(node.args) != 1:
            raise self.fail(f"{fname}() takes exactly one argument, got {len(node.args)} "
                            f"in '{self.text}'")
        if isinstance(node.args[0], ast.Starred):
            raise self.not_allowed(_CONSTRUCTS[ast.Starred])
        return FUNCTIONS[fname](self.build(node.args[0]))


def _as_sympy(value: object, ident: str) -> sympy.Expr:
    if isinstance(value, sympy.Basic):
        return value
    if isinstance(value, int) and not isinstance(value, bool):
        return sympy.Integer(value)
    if isinstance(value, float):
        return sympy.Float(value)
    raise TypeError(f"value of name '{ident}' must be a sympy expression or a number")


def _too_large(exponent: sympy.Expr) -> bool:
    try:
        return float(abs(exponent.evalf(20))) > MAX_EXPONENT
    except (TypeError, ValueError, OverflowError):
        return True


def _has_pow(node: ast.AST) -> bool:
    return any(isinstance(n, ast.BinOp) and isinstance(n.op, ast.Pow) for n in ast.walk(node))


def _parse_tree(text: str, walker: _Walker) -> ast.Expression:
    if len(text) > MAX_LENGTH:  # checked on the full text, not the shortened one
        raise walker.fail(f"expression too long ({len(text)} characters, at most {MAX_LENGTH})")
    if not text.strip():
        raise walker.fail("empty expression")
    try:
        tree = ast.parse(walker.source, mode="eval")
        if not walker.source.isascii():
            _check_written(tree, walker)
        return tree
    except SyntaxError as exc:
        raise walker.fail(f"cannot parse expression '{walker.text}': {exc.msg}") from None
    except (RecursionError, MemoryError, ValueError):
        raise walker.fail(f"cannot parse expression '{walker.text}': too complex") from None


def _check_written(tree: ast.Expression, walker: _Walker) -> None:
    """Names are compared as written: ast folds identifiers to NFKC ('ｃ' reads as 'c'), so a
    name whose text is not its NFKC form is refused (core.names)."""
    for node in ast.walk(tree):
        if isinstance(node, ast.Name):
            written = ast.get_source_segment(walker.source, node)
            if written is not None and written != node.id:
                raise walker.fail(f"the name '{shown(written)}' in '{walker.text}' is not in Unicode normal form "
                                  f"NFKC: Python would read it as '{node.id}'; write names as declared, in NFKC")


def _check_finite(expr: sympy.Expr, walker: _Walker) -> sympy.Expr:
    if expr.has(sympy.zoo, sympy.nan, sympy.oo, -sympy.oo):
        raise walker.fail(f"expression '{walker.text}' is undefined or infinite "
                          f"(division by zero?)")
    return expr


def parse_expression(text: str, names: Mapping[str, sympy.Expr], *, what: str = "") -> sympy.Expr:
    """Parse *text* safely into a sympy expression over *names* (plus pi, e and functions).

    Raises NetlistError for anything outside the whitelist, undefined names, oversize
    input, huge powers and undefined results such as division by zero.
    """
    if not isinstance(text, str):
        raise NetlistError(f"{what + ': ' if what else ''}expected an expression string, "
                           f"got {type(text).__name__}")
    walker = _Walker(text.strip(), names, what)
    tree = _parse_tree(text, walker)
    try:
        expr = walker.build(tree)
    except RecursionError:
        raise walker.fail(f"expression '{walker.text}' is nested too deeply") from None
    except (ZeroDivisionError, OverflowError, ValueError, TypeError) as exc:
        raise walker.fail(f"cannot evaluate expression '{walker.text}': {exc}") from None
    return _check_finite(expr, walker)


class _FreeSymbols(Mapping):
    """Every identifier of a Python-API expression is a parameter symbol (bound later with
    ``Network.set_parameter``); dunder names are refused."""

    def __getitem__(self, ident: str) -> sympy.Expr:
        if ident.startswith("__"):
            raise KeyError(ident)
        return sympy.Symbol(ident)

    def __contains__(self, ident: object) -> bool:
        return isinstance(ident, str) and not ident.startswith("__")

    def __iter__(self):
        return iter(())

    def __len__(self) -> int:
        return 0


def api_value(value: object, what: str = "") -> sympy.Expr:
    """A value given to the Python API (a number, a sympy expression, or text such as "2*k_s")
    as a sympy expression. Text goes through the same safe parser as YAML: it is never
    evaluated. Anything else is an error."""
    if isinstance(value, sympy.Basic):
        if value.has(sympy.zoo, sympy.nan, sympy.oo, -sympy.oo):
            raise NetlistError(f"{what + ': ' if what else ''}value {value} is undefined or infinite")
        return value
    if isinstance(value, bool) or value is None:
        raise NetlistError(f"{what + ': ' if what else ''}expected a number or an expression, got {value!r}")
    if isinstance(value, int):
        return sympy.Integer(value)
    if isinstance(value, float):
        if not math.isfinite(value):
            raise NetlistError(f"{what + ': ' if what else ''}value {value} is not finite")
        return sympy.Float(value)
    if isinstance(value, str):
        return parse_expression(value, _FreeSymbols(), what=what)
    try:                                        # numpy scalars and the like
        number = float(value)  # type: ignore[arg-type]
    except (TypeError, ValueError):
        raise NetlistError(f"{what + ': ' if what else ''}expected a number or an expression, "
                           f"got {type(value).__name__}") from None
    return api_value(number, what)


def as_sympy(value: object) -> sympy.Expr:
    """An internal value (a sympy expression or a number) as a sympy expression. Text is
    refused rather than evaluated: user text goes through ``parse_expression``/``api_value``."""
    if isinstance(value, sympy.Basic):
        return value
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        try:
            import numpy as np
            if isinstance(value, np.number):
                return as_sympy(value.item())
        except ImportError:                      # pragma: no cover
            pass
        raise TypeError(f"expected a sympy expression or a number, got {type(value).__name__}")
    return sympy.Integer(value) if isinstance(value, int) else sympy.Float(value)
