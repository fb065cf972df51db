"""The state of one netlist being read: parameters and their values, dimensions and
symbols, macros, the file (for located messages), and where it may read other files."""
from __future__ import annotations

import math
from pathlib import Path
from typing import Any, Mapping

import sympy as sp

from ..core.errors import NetlistError, ParameterError, RegshockError
from ..core.units import angle_units, check_expression_dimension, frequency_hz, parse_quantity, quantity_dimension
from .yaml_reader import LineDict


def line_of(obj: Any, key: str | None = None) -> int | None:
    if isinstance(obj, LineDict):
        return obj.line_of(key) if key is not None else obj.line
    return getattr(obj, "line", None)


def with_line(data: dict, like: Any) -> LineDict:
    """A LineDict holding `data` with the line information of `like`."""
    out = LineDict(data)
    out.line = line_of(like)
    out.key_lines = dict(getattr(like, "key_lines", {}))
    return out


class _Recorded(dict):
    """Parameter values (sympy Floats) that record the names read from them (``Context.read``)."""

    def __init__(self):
        super().__init__()
        self.read: set[str] = set()

    def __getitem__(self, name: str):
        self.read.add(name)
        return super().__getitem__(name)


class Context:
    """Parameter symbols and values, and the file being read (for messages)."""

    def __init__(self, path: str, overrides: Mapping[str, float | str], allow_outside: bool = False):
        self.path = path
        self.overrides = dict(overrides)
        self.allow_outside = allow_outside
        self.symbols: dict[str, sp.Expr] = {}
        self.values: dict[str, float] = {}
        self.macros: dict[str, Any] = {}            # subcircuit name -> its definition
        self.dims: dict[str, object] = {}       # parameter -> pint dimensionality (None: no units)
        self.angular: set[str] = set()           # parameters given in angle units per time (rad/s, rpm)
        self._bound = _Recorded()                # parameter -> its value as a sympy Float (kept in step)
        self.files: list[Path] = []              # include and table files read (resolved), in order

    def error(self, cls, message: str, obj: Any = None, key: str | None = None, element: str | None = None):
        return cls(message, file=self.path, line=line_of(obj, key), element=element)

    def scoped(self, path: str, symbols: Mapping[str, sp.Expr] | None = None,
               dims: Mapping[str, object] | None = None) -> "Context":
        """A context for another file or a macro body, sharing this one's parameters (a macro
        body adds its own parameters' symbols and dimensions)."""
        sub = Context(path, {}, self.allow_outside)
        sub.symbols = self.symbols if symbols is None else dict(symbols)
        sub.values, sub.macros, sub.angular, sub._bound = self.values, self.macros, self.angular, self._bound
        sub.files = self.files
        sub.dims = self.dims if dims is None else {**self.dims, **dims}
        return sub

    @property
    def read(self) -> set[str]:
        """The parameters read into a number while loading (``numeric``: by another parameter's
        expression, a waveform, the road, an initial value or an analysis); the others reach
        only element values, which stay expressions of the parameters."""
        return self._bound.read

    def bind(self, name: str, value: float) -> None:
        """Set a parameter's value (and its bound form, so that reading n parameters is linear)."""
        self.values[name] = value
        self._bound[name] = sp.Float(value)

    def numeric(self, value: Any, what: str, unit: str | None = None, obj: Any = None,
                key: str | None = None) -> float:
        """A value with every parameter bound: a finite float. With `unit`, a quantity's unit
        and an expression's parameters must have its dimension; a frequency (unit Hz) given as
        an angular frequency (rad/s, rpm) is divided by 2 pi."""
        try:
            if unit == "Hz" and isinstance(value, str) and value.strip() in self.angular:
                raise ParameterError(f"{what}: parameter '{value.strip()}' is an angular frequency (given in "
                                     f"angle units per time) but this field is a frequency in Hz; give it in "
                                     f"Hz or write {value.strip()}/(2*pi)")
            if unit == "Hz" and angle_units(value):
                out = frequency_hz(value)
            else:
                out = float(parse_quantity(value, self._bound, unit=unit, what=what))
                if unit is not None and isinstance(value, str) and quantity_dimension(value) is None:
                    check_expression_dimension(parse_quantity(value, self.symbols, what=what), self.dims,
                                               unit, value, what)
        except RegshockError as exc:
            raise exc.located(self.path, line_of(obj, key)) from None
        except (TypeError, ValueError, OverflowError):
            raise self.error(NetlistError, f"{what}: '{value}' does not evaluate to a number", obj, key) from None
        if not math.isfinite(out):
            raise self.error(NetlistError, f"{what}: '{value}' evaluates to {out}, not a finite number", obj, key)
        return out

    def symbolic(self, value: Any, what: str, unit: str | None, obj: Any, key: str) -> sp.Expr:
        """A value kept in terms of the parameter symbols (numbers stay numbers)."""
        try:
            return parse_quantity(value, self.symbols, unit=unit, what=what)
        except RegshockError as exc:
            raise exc.located(self.path, line_of(obj, key)) from None


def resolve_file(ctx: Context, name: Any, obj: Any, key: str, what: str, element: str | None = None) -> Path:
    """A file named in the netlist, relative to its folder; outside it only when allowed."""
    if not isinstance(name, str) or not name.strip():
        raise ctx.error(NetlistError, f"{what} must be a file name, got {name!r}", obj, key, element=element)
    base = Path(ctx.path).parent.resolve()
    target = (base / name).resolve()
    if not ctx.allow_outside and (Path(name).is_absolute() or base not in target.parents):
        raise ctx.error(NetlistError, f"{what} '{name}' lies outside the netlist's folder {base}; "
                        f"move it there or pass --allow-outside (allow_outside=True)", obj, key, element=element)
    if target not in ctx.files:
        ctx.files.append(target)
    return target
