"""Quantities with units ("25 mm", "1.21 kg*m^2") converted to SI through pint.

pint is the authority on units, but importing it and building its registry costs about a
fifth of a second of every start-up, so a unit written in coherent SI (the symbols below,
unprefixed, joined by * and / with integer powers, such as 'N*m*s/rad', 'kg*m^2' or
'rad/s') is read here: its SI factor is exactly 1 and its dimension is the sum of its
symbols' (tests/test_startup.py checks both against pint for every symbol and for generated
expressions). Every other unit text (prefixes such as 'mm' or 'kN/m', 'rpm', 'deg', offset
units, and anything malformed, with pint's error) goes to pint. Dimensions are ``Dimension``
objects, which follow pint's dimensionality arithmetic and compare equal to it.
"""
from __future__ import annotations

import functools
import math
import os
import re
from collections.abc import Mapping
from typing import TYPE_CHECKING, Iterator

import sympy

from .errors import NetlistError, ParameterError
from .expressions import as_sympy, parse_expression

if TYPE_CHECKING:
    import pint

__all__ = ["registry", "parse_quantity", "to_si", "frequency_hz", "angle_units", "dimension_of", "format_dimension",
           "Dimension"]


@functools.cache
def registry() -> "pint.UnitRegistry":
    """pint's unit registry, built on first use. Its parsed definitions are cached on disk
    (the user cache folder, or $REGSHOCK_CACHE), which makes later builds about 10x faster;
    an unwritable cache folder only costs that time. pint accepts '^' as a power; radian is
    dimensionless."""
    import pint
    folder = os.environ.get("REGSHOCK_CACHE") or ":auto:"
    try:
        return pint.UnitRegistry(cache_folder=folder)
    except OSError:
        return pint.UnitRegistry()


class Dimension(Mapping):
    """A dimensionality such as {'[length]': 1, '[time]': -2}, immutable and hashable, with
    the arithmetic of pint's (a product drops the powers that cancel, a power keeps them);
    equal to a pint dimensionality or a mapping of the same powers."""

    __slots__ = ("_d",)

    def __init__(self, powers: Mapping | None = None):
        self._d = dict(powers.items()) if powers is not None else {}

    def __getitem__(self, key: str):
        return self._d[key]

    def __iter__(self) -> Iterator[str]:
        return iter(self._d)

    def __len__(self) -> int:
        return len(self._d)

    def __eq__(self, other: object) -> bool:
        if isinstance(other, Dimension):
            return self._d == other._d
        items = getattr(other, "items", None)
        if items is None:
            return NotImplemented
        return self._d == dict(items())

    def __hash__(self) -> int:
        return hash(frozenset(self._d.items()))

    def __mul__(self, other: Mapping) -> "Dimension":
        out = dict(self._d)
        for key, power in other.items():
            out[key] = out.get(key, 0) + power
            if out[key] == 0:
                del out[key]
        return Dimension(out)

    def __pow__(self, power: float) -> "Dimension":
        return Dimension({key: p * power for key, p in self._d.items()})

    def __repr__(self) -> str:
        return f"Dimension({self._d!r})"

    def __str__(self) -> str:
        return format_dimension(self)


_M, _L, _T, _I = "[mass]", "[length]", "[time]", "[current]"
# coherent SI symbols: (dimension, power of the radian), one SI unit each (factor exactly 1)
_COHERENT: dict[str, tuple[dict[str, int], int]] = {
    "m": ({_L: 1}, 0), "kg": ({_M: 1}, 0), "s": ({_T: 1}, 0), "A": ({_I: 1}, 0),
    "K": ({"[temperature]": 1}, 0), "mol": ({"[substance]": 1}, 0), "cd": ({"[luminosity]": 1}, 0),
    "N": ({_M: 1, _L: 1, _T: -2}, 0), "J": ({_M: 1, _L: 2, _T: -2}, 0), "W": ({_M: 1, _L: 2, _T: -3}, 0),
    "Pa": ({_M: 1, _L: -1, _T: -2}, 0), "Hz": ({_T: -1}, 0), "C": ({_I: 1, _T: 1}, 0),
    "V": ({_M: 1, _L: 2, _T: -3, _I: -1}, 0), "ohm": ({_M: 1, _L: 2, _T: -3, _I: -2}, 0),
    "S": ({_M: -1, _L: -2, _T: 3, _I: 2}, 0), "F": ({_M: -1, _L: -2, _T: 4, _I: 2}, 0),
    "H": ({_M: 1, _L: 2, _T: -2, _I: -2}, 0), "Wb": ({_M: 1, _L: 2, _T: -2, _I: -1}, 0),
    "T": ({_M: 1, _T: -2, _I: -1}, 0), "rad": ({}, 1), "sr": ({}, 2),
}
_UNIT_TERM = re.compile(r"\s*([A-Za-z]+)\s*(?:(?:\^|\*\*)\s*([+-]?[1-9]\d{0,2}))?\s*")   # pint refuses m^0
_UNIT_OP = re.compile(r"([*/])(?!\*)")


@functools.lru_cache(maxsize=512)
def _coherent(unit: str) -> tuple[Dimension, int] | None:
    """(dimension, power of the radian) of a coherent SI unit text such as 'N*m*s/rad',
    'kg*m^2', '1/s' or 'm/s**2' (SI factor exactly 1); None for any other text, which is
    pint's to read. Products and quotients bind left to right, as in pint."""
    pos, sign, dims, radian = 0, 1, {}, 0
    if unit.startswith("1/"):
        pos, sign = 2, -1
    while True:
        term = _UNIT_TERM.match(unit, pos)
        if term is None or term.group(1) not in _COHERENT:
            return None
        powers, rad = _COHERENT[term.group(1)]
        exponent = sign * int(term.group(2) or 1)
        for key, p in powers.items():
            dims[key] = dims.get(key, 0) + p * exponent
        radian += rad * exponent
        pos = term.end()
        if pos == len(unit):
            break
        op = _UNIT_OP.match(unit, pos)
        if op is None:
            return None
        sign = -1 if op.group(1) == "/" else 1
        pos = op.end()
    return Dimension({k: p for k, p in dims.items() if p}), radian


_NUMBER = re.compile(r"\s*([+-]?(?:\d+\.?\d*|\.\d+)(?:[eE][+-]?\d+)?)")
_DIM_ORDER = ["[mass]", "[length]", "[time]", "[current]", "[temperature]",
              "[substance]", "[luminosity]"]


def _prefix(what: str) -> str:
    return f"{what}: " if what else ""


def _split_quantity(text: str) -> tuple[str, str] | None:
    """Split 'NUMBER UNIT' into its parts; None if *text* is not of that form."""
    match = _NUMBER.match(text)
    if not match:
        return None
    unit = text[match.end():].strip()
    if not unit or not (unit[0].isalpha() or unit[0] in "µΩ°"):
        return None
    return match.group(1), unit


def _parse_units(unit: str, text: str, what: str) -> pint.Unit:
    import pint
    try:
        return registry().parse_units(unit)
    except pint.UndefinedUnitError as exc:
        bad = ", ".join(exc.unit_names) if getattr(exc, "unit_names", None) else unit
        raise NetlistError(f"{_prefix(what)}unknown unit '{bad}' in '{text}'") from None
    except Exception:  # pint raises assorted errors for malformed unit text
        raise NetlistError(f"{_prefix(what)}cannot read the unit '{unit}' in '{text}'; "
                           f"write NUMBER UNIT such as '25 mm' or an expression") from None


@functools.lru_cache(maxsize=512)
def dimension_of(unit: str) -> Dimension:
    """Dimensionality of a declared SI unit string such as 'N/m' or '1'."""
    if unit.strip() in ("", "1"):
        return Dimension()
    coherent = _coherent(unit)
    if coherent is not None:
        return coherent[0]
    try:
        return Dimension(registry().parse_units(unit).dimensionality)
    except Exception as exc:
        raise ValueError(f"bad declared unit {unit!r}: {exc}") from None


def format_dimension(dims: Mapping[str, float]) -> str:
    """Format a dimensionality like '[mass]/[time]**2' ('dimensionless' if empty)."""
    items = sorted(((d, p) for d, p in dims.items() if p),
                   key=lambda dp: (_DIM_ORDER.index(dp[0]) if dp[0] in _DIM_ORDER
                                   else len(_DIM_ORDER), dp[0]))
    if not items:
        return "dimensionless"

    def term(dim: str, power: float) -> str:
        power = int(power) if float(power).is_integer() else power
        return dim if power == 1 else f"{dim}**{power}"

    num = "*".join(term(d, p) for d, p in items if p > 0) or "1"
    den = [term(d, -p) for d, p in items if p < 0]
    if not den:
        return num
    return f"{num}/{den[0]}" if len(den) == 1 else f"{num}/({'*'.join(den)})"


_SI_FACTORS: dict[str, tuple[float, Dimension]] = {}    # unit text -> (SI factor, dimensionality)


def _si_factor(unit_text: str, text: str, what: str) -> tuple[float, Dimension]:
    """(SI value of one unit, its dimensionality): 1 for coherent SI, else parsed by pint once
    per unit text (a netlist with thousands of '1.5 kN*s/m' values asks pint once)."""
    coherent = _coherent(unit_text)
    if coherent is not None:
        return 1.0, coherent[0]
    if unit_text not in _SI_FACTORS:
        units = _parse_units(unit_text, text, what)
        one = registry().Quantity(1.0, units)
        try:
            factor = float(one.to_base_units().magnitude)
        except Exception as exc:
            raise NetlistError(f"{_prefix(what)}cannot convert '{text}' to SI: {exc}") from None
        try:
            if float(registry().Quantity(2.0, units).to_base_units().magnitude) != 2 * factor:
                factor = math.nan                   # an offset unit (degC): converted value by value
        except Exception:
            factor = math.nan
        if len(_SI_FACTORS) < 4096:
            _SI_FACTORS[unit_text] = (factor, Dimension(one.dimensionality))
        else:
            return factor, Dimension(one.dimensionality)
    return _SI_FACTORS[unit_text]


_SPICE_SUFFIXES = {"f": ("e-15", "f"), "p": ("e-12", "p"), "n": ("e-9", "n"), "u": ("e-6", "u"),   # SPICE
                   "m": ("e-3", "m"), "k": ("e3", "k"), "meg": ("e6", "M"), "g": ("e9", "G"),      # multipliers
                   "t": ("e12", "T")}                                                              # (as pint's)


def _quantity_to_si(number: str, unit_text: str, text: str, unit: str | None,
                    what: str) -> sympy.Expr:
    factor, dimensionality = _si_factor(unit_text, text, what)
    if unit is not None and dimensionality != dimension_of(unit):
        field = what.split()[-1] if what else "the value"
        spice = _SPICE_SUFFIXES.get(unit_text.strip().lower())
        hint = (f"; '{unit_text.strip()}' reads as a unit, not a SPICE multiplier: write {number}{spice[0]} or "
                f"'{number} {spice[1]}{unit}'" if spice else "")
        raise ParameterError(f"{_prefix(what)}'{text}' has dimension {format_dimension(dimensionality)} "
                             f"but {field} expects {unit} ({format_dimension(dimension_of(unit))}){hint}")
    if math.isnan(factor):
        magnitude = float(registry().Quantity(float(number), _parse_units(unit_text, text, what))
                          .to_base_units().magnitude)
    else:
        magnitude = float(number) * factor
    if not math.isfinite(magnitude):
        raise NetlistError(f"{_prefix(what)}'{text}' is out of range")
    return sympy.Float(magnitude)


def _kind(value: object) -> str:
    if isinstance(value, dict):
        return "a mapping"
    if isinstance(value, list):
        return "a list"
    return "nothing" if value is None else type(value).__name__


def _number(value: int | float, what: str) -> sympy.Expr:
    if isinstance(value, int):
        return sympy.Integer(value)
    if not math.isfinite(value):
        raise NetlistError(f"{_prefix(what)}{value} is not a finite number")
    return sympy.Float(value)


def parse_quantity(value: object, names: Mapping[str, sympy.Expr], *, unit: str | None = None,
                   what: str = "") -> sympy.Expr:
    """SI value of a number, a 'NUMBER UNIT' string, or an expression of *names*.

    Numbers are taken as SI already. With *unit* (the declared SI unit) a quantity's
    dimension is checked (ParameterError on mismatch); expressions are not checked.
    """
    if isinstance(value, bool) or not isinstance(value, (int, float, str)):
        raise NetlistError(f"{_prefix(what)}expected a number, a quantity like '25 mm' "
                           f"or an expression, got {_kind(value)} {value!r}")
    if not isinstance(value, str):
        return _number(value, what)
    text = value.strip()
    parts = _split_quantity(text)
    if parts is None:
        return parse_expression(text, names, what=what)
    return _quantity_to_si(parts[0], parts[1], text, unit, what)


def _units_of(value: object) -> "pint.Unit | None":
    """The unit of a 'NUMBER UNIT' string; None for anything else or an unreadable unit."""
    if not isinstance(value, str):
        return None
    parts = _split_quantity(value.strip())
    if parts is None:
        return None
    try:
        return registry().parse_units(parts[1])
    except Exception:
        return None


def _coherent_of(value: object) -> tuple[Dimension, int] | None:
    """_coherent of the unit of a 'NUMBER UNIT' string (None for anything else)."""
    if not isinstance(value, str):
        return None
    parts = _split_quantity(value.strip())
    return None if parts is None else _coherent(parts[1])


def angle_units(text: object) -> bool:
    """True if `text` is a 'NUMBER UNIT' quantity whose unit holds an angle (rad, deg, rev,
    rpm): pint treats the radian as dimensionless, so an angular frequency needs care."""
    coherent = _coherent_of(text)
    if coherent is not None:
        return coherent[1] != 0
    units = _units_of(text)
    return units is not None and "radian" in registry().Quantity(1.0, units).to_base_units()._units


def frequency_hz(text: str) -> float:
    """A frequency field in Hz: '2 Hz' -> 2, '6.283185307179586 rad/s' -> 1, '60 rpm' -> 1
    (an angular frequency is divided by 2 pi)."""
    value = to_si(text, "Hz")
    return value / (2 * math.pi) if angle_units(text) else value


def to_si(text: str | int | float, unit: str | None = None) -> float:
    """Float SI value of a number or a quantity string such as '25 mm'."""
    expr = parse_quantity(text, {}, unit=unit)
    if not expr.is_number:
        raise NetlistError(f"'{text}' is not a number")
    return float(expr)


# --- dimensions of expressions of parameters ------------------------------------------------------

def quantity_dimension(value: object) -> Dimension | None:
    """Dimension of a 'NUMBER UNIT' string; None for a bare number or an expression."""
    coherent = _coherent_of(value)
    if coherent is not None:
        return coherent[0]
    units = _units_of(value)
    return None if units is None else Dimension(units.dimensionality)


def expression_dimension(expr: sympy.Expr, dims: Mapping[str, object]) -> Dimension | None:
    """Dimension of an expression of parameters whose dimensions are `dims` (None where a
    parameter was given without units: then the result is unknown, None). Raises
    ParameterError for a sum of unlike dimensions or a function of a dimensioned argument."""
    one = Dimension()
    if not as_sympy(expr).free_symbols:
        return None                      # a bare number: SI, dimension not stated

    def walk(e):
        if not e.free_symbols:
            return one                   # numeric factors (2, pi, 0.5) are pure numbers
        if e.is_Symbol:
            return dims.get(str(e))
        if e.is_Add:
            ds = [walk(a) for a in e.args if a.free_symbols]   # a number term takes the others' unit
            if any(d is None for d in ds):
                return None
            if any(d != ds[0] for d in ds):
                raise ParameterError(f"'{e}' adds quantities of different dimensions "
                                     f"({', '.join(sorted({format_dimension(d) for d in ds}))})")
            return ds[0]
        if e.is_Mul:
            out = one
            for a in e.args:
                d = walk(a)
                if d is None:
                    return None
                out = out * d
            return out
        if e.is_Pow:
            base, ex = walk(e.args[0]), e.args[1]
            if base is None:
                return None
            if not ex.is_Number:
                if base != one or walk(ex) not in (one, None):
                    raise ParameterError(f"'{e}': a non-numeric power needs dimensionless operands")
                return one
            return base ** float(ex)
        if isinstance(e, sympy.Abs):
            return walk(e.args[0])
        if e.is_Function:
            for a in e.args:
                d = walk(a)
                if d is not None and d != one:
                    raise ParameterError(f"'{e}': the argument of {e.func.__name__} must be "
                                         f"dimensionless, not {format_dimension(d)}")
            return one
        return None

    return walk(as_sympy(expr))


def check_expression_dimension(expr: sympy.Expr, dims: Mapping[str, object], unit: str | None,
                               text: str, what: str) -> None:
    """ParameterError if an expression of dimensioned parameters does not fit `unit`."""
    if unit is None:
        return
    got = expression_dimension(expr, dims)
    if got is None:
        return
    expected = dimension_of(unit)
    if got != expected:
        field = what.split()[-1] if what else "the value"
        raise ParameterError(f"{_prefix(what)}'{text}' has dimension {format_dimension(got)} "
                             f"but {field} expects {unit} ({format_dimension(expected)})")
