"""The engine's element vocabulary: branches with a handful of linear constitutive kinds.

An element (defined declaratively in ``regshock_net.components``) turns its parameters into
branches. The engine only knows these branch kinds, never particular devices:

=============  =========================================  ===================
kind           constitutive relation (flow f, across u)   energy
=============  =========================================  ===================
ACROSS_STORE   f = coef * du/dt   (inerter, capacitor)    coef u^2 / 2
FLOW_STORE     u = coef * df/dt   (spring 1/k, inductor)  coef f^2 / 2
CONDUCTANCE    f = coef * (u - signal) (damper, 1/R; the   dissipates
               signal, if any, is an offset: a diode's v_f)
ACROSS_SOURCE  u = signal                                 -
FLOW_SOURCE    f = -signal        (injects into node a)   -
=============  =========================================  ===================

plus ``Coupling`` (an ideal transformer joining two branches: u2 = n u1, f1 = -n f2) and
switching elements, whose ``branches(mode)`` depend on their state (``core.switch``). The laws
themselves are written once, in ``core.laws``.
"""
from __future__ import annotations

import enum
import math
import re
from dataclasses import dataclass
from functools import cached_property
from typing import Any, Callable, ClassVar, Mapping, Sequence

from .errors import ParameterError, RegshockError, TopologyError
from .lazy_sympy import sympy as sp
from .waveforms import Constant, Waveform

TRANSLATIONAL, ROTATIONAL, ELECTRICAL = "translational", "rotational", "electrical"
GROUND = "ground"


class Kind(enum.Enum):
    ACROSS_STORE = "across_store"
    FLOW_STORE = "flow_store"
    CONDUCTANCE = "conductance"
    ACROSS_SOURCE = "across_source"
    FLOW_SOURCE = "flow_source"


@dataclass(frozen=True)
class Signal:
    """The `order`-th derivative of input channel `channel`, times `scale`."""
    channel: str
    order: int = 0
    scale: Any = 1


@dataclass
class Branch:
    """One two-terminal constitutive branch between nodes a and b."""
    name: str                 # quantity name: element name, or 'element.port1' for two-ports
    element: str              # owning (primitive) element
    a: str
    b: str
    kind: Kind
    coef: Any = None          # sympy expression of element parameter symbols
    signal: Signal | None = None
    dissipative: bool = False  # counts as dissipation in the energy balance (sources: no)


@dataclass
class Coupling:
    """Ideal transformer between two branches: u(port2) = n u(port1), f(port1) = -n f(port2)."""
    port1: str
    port2: str
    ratio: Any


MIN_MAGNITUDE, MAX_MAGNITUDE = 1e-150, 1e150     # SI magnitudes of a nonzero element value


@dataclass(frozen=True)
class Param:
    """A declared parameter: name, SI unit (for docs and YAML unit checks), range, default."""
    name: str
    unit: str
    check: str = "positive"          # 'positive', 'nonnegative', 'nonzero', 'any'
    default: Any = None
    doc: str = ""

    def validate(self, value: float, element: str) -> None:
        ok = {"positive": value > 0, "nonnegative": value >= 0,
              "nonzero": value != 0, "any": True}[self.check]
        if not ok or not math.isfinite(value):
            need = {"positive": "> 0", "nonnegative": ">= 0", "nonzero": "nonzero",
                    "any": "finite"}[self.check]
            raise ParameterError(f"parameter {self.name} = {value:g} is out of range; it must be {need} "
                                 f"[{self.unit}]", element=element)
        if value != 0 and not MIN_MAGNITUDE <= abs(value) <= MAX_MAGNITUDE:
            raise ParameterError(f"parameter {self.name} = {value:g} [{self.unit}] is outside the magnitudes "
                                 f"{MIN_MAGNITUDE:g} .. {MAX_MAGNITUDE:g} whose products stay in double "
                                 f"precision; write the network in other units", element=element)


REGISTRY: dict[str, type["Element"]] = {}


def register(cls: type["Element"]) -> type["Element"]:
    """Class decorator: make an element available by its ``type_name`` (YAML ``type``)."""
    REGISTRY[cls.type_name] = cls
    return cls


MAX_NAME = 200
_NAME = re.compile(r"[A-Za-z0-9_][A-Za-z0-9_\-]*\Z")
_CONTROL = re.compile(r"[\x00-\x1f\x7f-\x9f]")


def check_name(value: object, what: str, scoped: bool = False) -> str:
    """A user's element or node name: a string of letters, digits, '_' and '-' (at most
    MAX_NAME), so that a message can never carry control characters or terminal escapes and
    '.' stays reserved for the names inside macros (`scoped` allows it)."""
    if not isinstance(value, str):
        raise ParameterError(f"{what} must be a string, got {type(value).__name__} {value!r}"[:300])
    if not value:
        raise ParameterError(f"{what} is empty")
    if len(value) > MAX_NAME:
        raise ParameterError(f"{what} is {len(value)} characters long; at most {MAX_NAME}")
    parts = value.split(".") if scoped else [value]
    if any(not _NAME.match(p) for p in parts):
        if _CONTROL.search(value):
            reason = "control characters (newlines, escapes)"
        elif "." in value and not scoped:
            reason = "'.', which is reserved for the names inside macros (rect.forward)"
        else:
            reason = "characters other than letters, digits, '_' and '-'"
        raise ParameterError(f"{what} {value!r} contains {reason}"[:300])
    return value


class Element:
    """Base of every element. Subclasses declare the class attributes and ``branches``."""
    type_name: ClassVar[str] = ""
    domains: ClassVar[tuple[str, ...]] = ()      # domain of each terminal
    terminals: ClassVar[tuple[str, ...]] = ()
    params: ClassVar[tuple[Param, ...]] = ()
    has_waveform: ClassVar[bool] = False
    waveform_unit: ClassVar[str | None] = None   # SI unit of the waveform's values (sources)
    switching: ClassVar[bool] = False

    def __init__(self, name: str, nodes: Sequence[str], waveform: Waveform | None = None,
                 **values: Any):
        self.name = check_name(name, "element name", scoped=True)
        self.nodes = [check_name(str(n) if isinstance(n, int) and not isinstance(n, bool) else n,
                                 f"node of element '{self.name}'", scoped=True) for n in nodes]
        if len(self.nodes) != len(self.terminals):
            raise TopologyError(f"{self.type_name} needs {len(self.terminals)} nodes "
                                f"[{', '.join(self.terminals)}], got {len(self.nodes)}", element=self.name)
        known = {p.name for p in self.params}
        unknown = sorted(set(values) - known)
        refused = [m for m in map(self.refused_parameter, unknown) if m]
        if refused:
            raise ParameterError(refused[0], element=self.name)
        if unknown:
            raise ParameterError(f"{self.type_name} has no parameter {', '.join(unknown)} "
                                 f"(it takes {', '.join(sorted(known)) or 'none'})", element=self.name)
        from .expressions import api_value
        self.values: dict[str, Any] = {}
        for p in self.params:
            if p.name in values and values[p.name] is not None:
                try:
                    self.values[p.name] = api_value(values[p.name], f"{self.type_name} {p.name}")
                except RegshockError as exc:
                    raise ParameterError(exc.message, element=self.name) from None
            elif p.default is not None:
                self.values[p.name] = api_value(p.default)
            else:
                raise ParameterError(f"{self.type_name} needs parameter {p.name} [{p.unit}]", element=self.name)
        if self.has_waveform:
            if waveform is None:
                raise ParameterError(f"{self.type_name} needs a waveform", element=self.name)
            if not isinstance(waveform, Waveform):
                raise ParameterError("waveform must be a regshock_net.waveforms.Waveform", element=self.name)
        elif waveform is not None:
            raise ParameterError(f"{self.type_name} takes no waveform", element=self.name)
        self.waveform = waveform
        self.line: int | None = None     # netlist line, for messages

    @classmethod
    def refused_parameter(cls, name: str) -> str | None:
        """Why parameter `name`, which this element does not take, is refused by name (a
        feature not yet available), or None: an unknown parameter."""
        return None

    # --- symbols -------------------------------------------------------------------------
    @cached_property
    def _symbols(self) -> dict[str, sp.Symbol]:
        """The reduction symbols made so far, by parameter (``symbol``); a class-level lazy
        attribute, so that subclasses that skip ``Element.__init__`` (SubcircuitMacro) have it."""
        return {}

    def symbol(self, param: str) -> sp.Symbol:
        """The reduction symbol of one parameter, e.g. ``k_{spring1}`` (made once per element)."""
        made = self._symbols
        if param not in made:
            made[param] = sp.Symbol(f"{param}_{{{self.name}}}", positive=(self.param(param).check == "positive"))
        return made[param]

    def param(self, name: str) -> Param:
        return next(p for p in self.params if p.name == name)

    def symbols(self) -> dict[str, sp.Symbol]:
        return {p.name: self.symbol(p.name) for p in self.params}

    def numeric(self, param: str, env: Mapping[sp.Symbol, float]) -> float:
        """Value of one parameter with the user parameters bound in env (a bare user parameter
        or a plain number is read straight; anything else, and every error, through sympy)."""
        expr = self.values[param]
        if type(expr) is float:             # a value of a numeric snapshot (sim.frozen_model)
            return expr
        from .expressions import as_sympy
        plain = env.get(expr) if isinstance(expr, sp.Symbol) else \
            float(expr) if isinstance(expr, (sp.Integer, sp.Float)) else None
        if type(plain) is float and math.isfinite(plain):
            return plain
        val = expr.xreplace({s: env[s] for s in expr.free_symbols if s in env}) if expr.free_symbols else expr
        val = as_sympy(val)
        if val.free_symbols:
            missing = ", ".join(sorted(str(s) for s in val.free_symbols))
            raise ParameterError(f"parameter {param} needs a value for {missing}", element=self.name)
        if val.has(sp.zoo, sp.oo, -sp.oo, sp.nan):
            raise ParameterError(f"parameter {param} = {expr} is infinite or undefined with the values given "
                                 f"(a division by zero?)", element=self.name)
        try:
            number = complex(val)
        except (TypeError, ValueError, OverflowError):
            raise ParameterError(f"parameter {param} = {expr} does not evaluate to a number", element=self.name) from None
        if number.imag != 0:
            raise ParameterError(f"parameter {param} = {expr} is not real with the values given (the square root "
                                 f"or log of a negative number?)", element=self.name)
        if not math.isfinite(number.real):
            raise ParameterError(f"parameter {param} = {expr} is not finite", element=self.name)
        return number.real

    def validate(self, env: Mapping[sp.Symbol, float]) -> dict[str, float]:
        vals = {p.name: self.numeric(p.name, env) for p in self.params}
        for p in self.params:
            p.validate(vals[p.name], self.name)
        return vals

    # --- constitutive description ----------------------------------------------------------
    def branches(self, mode: str | None = None, numeric: Mapping[str, float] | None = None
                 ) -> tuple[list[Branch], list[Coupling]]:
        """Branches (and couplings) in terms of ``self.symbols()``; ``mode`` for switches;
        ``numeric`` gives parameter values where the structure depends on them (0 = absent)."""
        raise NotImplementedError

    def inputs(self) -> dict[str, Waveform]:
        """Input channels this element feeds (its waveform)."""
        return {self.name: self.waveform} if self.has_waveform else {}

    def __repr__(self) -> str:
        vals = ", ".join(f"{k}={v}" for k, v in self.values.items())
        return f"{type(self).__name__}({self.name!r}, {self.nodes}{', ' if vals else ''}{vals})"


# --- helpers to define components concisely ---------------------------------------------------

def two_terminal(type_name: str, domain: str, kind: Kind, param: Param | None,
                 coef: Callable[[sp.Expr], sp.Expr] | None = None, doc: str = "",
                 terminals: tuple[str, ...] = ("a", "b"), dissipative: bool = False) -> type[Element]:
    """Make and register a linear two-terminal element class."""
    is_source = kind in (Kind.ACROSS_SOURCE, Kind.FLOW_SOURCE)

    def branches(self, mode=None, numeric=None):
        a = self.nodes[0]
        b = self.nodes[1] if len(self.nodes) > 1 else GROUND
        if is_source:
            return [Branch(self.name, self.name, a, b, kind, signal=self.source_signal())], []
        value = self.symbol(param.name)
        return [Branch(self.name, self.name, a, b, kind, coef=coef(value) if coef else value,
                       dissipative=dissipative)], []

    attrs = dict(type_name=type_name, domains=(domain,) * len(terminals), terminals=terminals,
                 params=(param,) if param else (), has_waveform=is_source, branches=branches,
                 __doc__=doc)
    if is_source:
        attrs["source_signal"] = lambda self: Signal(self.name, 0, 1)
    cls = type("".join(w.capitalize() for w in type_name.split("_")), (Element,), attrs)
    return register(cls)


def constant_channel(element: str, param: str) -> str:
    """Channel name of a constant internal input (a diode's v_f, a friction force)."""
    return f"{element}.{param}"


def constant_waveform(value: float) -> Waveform:
    return Constant(level=value)
