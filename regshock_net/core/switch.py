"""The switch protocol: a switching element declares its states, and the engine reads nothing
else about it.

Complementarity is written once here. Each ``SwitchState`` says what the element is between
its terminals a, b in that state (open, an across law ``u = level`` with an optional
resistance, a flow law ``f = +-level``, or a linear branch such as a contact spring), which
guards keep the state valid and which state to try when guard k is broken. A guard is

    g = flow * f + across * u + gap * (x_a - x_b) + const + level * L  >= 0

with f the element's flow a -> b (0 when open; the sum of its branches where a state's law is
several parallel branches, e.g. a contact spring and a damper), u = v_a - v_b its across,
x_a - x_b the displacement of its terminals since the start of the run and L the value of a level parameter
(by default the switch's ``level``: a diode's forward drop, a friction force, an end stop's gap;
a guard or a law may name another, ``param=``, e.g. a Zener diode's reverse voltage). A term's
coefficient may be scaled by a parameter of the element, ``per=(("gap", "k"), ...)`` (a
released contact's -(k p + c p') >= 0). A contact spring's value is fixed by the displacements
while its state holds, f = (x_a - x_b - L) / coef with the rest ``LinearLaw.rest`` L; the
engine sets it from them (not carried) wherever the mode starts. From the same declaration
follow:

* the impulse rule at a jump: a state whose guards bound the flow (``holds_across``) passes a
  flow impulse P only where the homogeneous part of those guards, flow * P >= 0, holds (an
  impulse is an unbounded flow over an instant, so the constants drop out): a one-way switch
  takes forward impulses, a sticking friction none;
* the impact rule: ``restitution`` (None: an engagement at unequal speeds is an error; a
  number e in [0, 1]: Newton's law, the closing relative velocity reverses times e).

A concrete switch is then a few declarative lines (``components/switches.py``).
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Callable, ClassVar, Mapping

from .elements import Branch, Element, Kind, Signal, constant_channel
from .errors import ParameterError


@dataclass(frozen=True)
class Guard:
    """g = flow f + across u + gap (x_a - x_b) + const + level L >= 0 (see the module); L is
    parameter `param` (default: the switch's level)."""
    flow: float = 0.0
    across: float = 0.0
    gap: float = 0.0
    const: float = 0.0
    level: float = 0.0
    param: str = ""
    per: tuple[tuple[str, str], ...] = ()       # (term, parameter): that term's coefficient times it

    def bound(self, level: float, values: Mapping[str, float] | None = None) -> "Guard":
        """This guard with the level parameter's value folded into const and the coefficients
        scaled by the values of their parameters (``per``; `values` {parameter: value})."""
        s = {term: float((values or {}).get(p, 0.0)) for term, p in self.per}
        c = {t: getattr(self, t) * s.get(t, 1.0) for t in ("flow", "across", "gap", "const", "level")}
        return Guard(c["flow"], c["across"], c["gap"], c["const"] + c["level"] * level, 0.0)


@dataclass(frozen=True)
class Open:
    """No branch: the terminals are disconnected."""


@dataclass(frozen=True)
class AcrossLaw:
    """u = level_scale L (0: u = 0), plus r i where the element's `resistance` parameter is
    declared and positive; L is parameter `param` (default: the switch's level)."""
    level_scale: float = 1.0
    resistance: str | None = None
    param: str = ""


@dataclass(frozen=True)
class FlowLaw:
    """f = sign L; L is parameter `param` (default: the switch's level)."""
    sign: float = 1.0
    param: str = ""


@dataclass(frozen=True)
class LinearLaw:
    """A linear branch of `kind` whose coef is coef(symbol of `param`) (a contact spring:
    FLOW_STORE, 1 / k). `optional`: present only where `param` is declared and > 0 (a contact
    damper). `rest` (param, scale[, divisor]): a store whose value the displacements fix while
    the state holds, value = (x_a - x_b - L) / coef with L = scale * param [/ divisor] (an end
    stop's spring ("gap", 1.0): f = k (x_a - x_b - gap))."""
    kind: Kind
    param: str
    coef: Callable[[Any], Any] = field(default=lambda p: p)
    dissipative: bool = False
    optional: bool = False
    rest: tuple = ()


Law = Open | AcrossLaw | FlowLaw | LinearLaw
Laws = Law | tuple          # a state's law: one, or a tuple of parallel branches' laws


@dataclass(frozen=True)
class SwitchState:
    """One state: its law, its guards, the state to try when guard k breaks (``next[k]``;
    ``next[0]`` for a broken combination of several switches' guards), whether it counts as
    conducting (on_fraction) and the word its events use."""
    name: str
    law: Laws
    guards: tuple[Guard, ...]
    next: tuple[str, ...]
    conducting: bool = False
    label: str | None = None

    def __post_init__(self):
        if len(self.next) not in (1, len(self.guards)):
            raise ValueError(f"state {self.name}: one next state, or one per guard")

    @property
    def laws(self) -> tuple:
        """The laws of the state's parallel branches."""
        return self.law if isinstance(self.law, tuple) else (self.law,)


class Switch(Element):
    """Base of every switching element: subclasses declare ``states`` (the first is the state
    a mode takes when none is named; ``rest`` is tried first at a boundary), ``level`` (the
    parameter L of the guards and laws; absent means 0) and optionally ``restitution``."""
    switching: ClassVar[bool] = True
    states: ClassVar[tuple[SwitchState, ...]] = ()
    rest: ClassVar[str] = ""
    level: ClassVar[str] = ""

    # --- declarations read ------------------------------------------------------------------
    def modes(self) -> tuple[str, ...]:
        return tuple(s.name for s in self.states)

    def state(self, name: str) -> SwitchState:
        for s in self.states:           # a handful of states: a scan
            if s.name is name or s.name == name:
                return s
        raise ValueError(f"{self.type_name} {self.name} has no state {name!r}")

    def rest_state(self) -> str:
        """The state tried first for a switch at its boundary."""
        return self.rest

    def conducting_states(self) -> set[str]:
        return {s.name for s in self.states if s.conducting}

    def event_label(self, state: str) -> str:
        return self.state(state).label or state

    def pivot(self, state: str, guard: int | None) -> str:
        """The state to try when guard `guard` of `state` is broken (None: a combination)."""
        nxt = self.state(state).next
        return nxt[guard] if guard is not None and len(nxt) > 1 else nxt[0]

    def _level_param(self, name: str = "") -> str:
        return name or self.level

    def _has_level(self, name: str = "") -> bool:
        name = self._level_param(name)
        return bool(name) and any(p.name == name for p in self.params)

    def level_value(self, numeric: Mapping[str, float], name: str = "") -> float:
        """The value of level parameter `name` (default the switch's level; absent: 0)."""
        return float(numeric.get(self._level_param(name), 0.0)) if self._has_level(name) else 0.0

    def _channel(self, name: str = "") -> str:
        return constant_channel(self.name, self._level_param(name) or "level")

    def guards(self, state: str, numeric: Mapping[str, float]) -> list[Guard]:
        """The guards of `state`, the levels' values bound."""
        return [g.bound(self.level_value(numeric, g.param), {p: numeric.get(p, 0.0) for _, p in g.per})
                for g in self.state(state).guards]

    def rests(self, state: str, numeric: Mapping[str, float]) -> dict[str, tuple[float, float]]:
        """{branch name: (1 / coef, L)} of the branches of `state` whose store the
        displacements fix (``LinearLaw.rest``): value = (x_a - x_b - L) / coef."""
        named = self._present(self.state(state).laws, numeric)
        out = {}
        for name, law in named:
            if isinstance(law, LinearLaw) and law.rest:
                param, scale, *per = law.rest
                level = scale * self.level_value(numeric, param) / (float(numeric[per[0]]) if per else 1.0)
                out[name] = (1.0 / float(law.coef(float(numeric[law.param]))), level)
        return out

    def _present(self, laws: tuple, numeric: Mapping[str, float]) -> list[tuple[str, Law]]:
        """(branch name, law) of the branches present: an optional one only where its
        parameter is > 0; one branch is named as the element, several ELEMENT.PARAM."""
        laws = [law for law in laws if not (isinstance(law, LinearLaw) and law.optional
                                            and not numeric.get(law.param, 0.0) > 0)]
        laws = [law for law in laws if not isinstance(law, Open)]
        if len(laws) == 1:
            return [(self.name, laws[0])]
        return [(f"{self.name}.{law.param or self.level or 'level'}", law) for law in laws]

    def holds_across(self, state: str) -> bool:
        """True if `state`'s guards bound the flow (a closed contact, a sticking friction)."""
        return any(g.flow for g in self.state(state).guards)

    def impulse_guard(self, state: str, impulse: float, scale: float) -> int | None:
        """The guard of `state` that a flow impulse [flow x s] through the element breaks
        beyond `scale` (flow * impulse < -scale), or None."""
        for k, g in enumerate(self.state(state).guards):
            if g.flow and g.flow * impulse < -scale:
                return k
        return None

    def restitution(self, numeric: Mapping[str, float]) -> float | None:
        """Newton's coefficient e of an impact on closing, or None: impacts are refused."""
        return None

    # --- what the engine stamps -------------------------------------------------------------
    def constant_inputs(self, numeric: Mapping[str, float]) -> dict[str, float]:
        """Each level the laws use as an internal constant input channel (absent: 0)."""
        names = dict.fromkeys([""] + [law.param for s in self.states for law in s.laws
                                      if isinstance(law, (AcrossLaw, FlowLaw))])
        return {self._channel(n): self.level_value(numeric, n) for n in names}

    def branches(self, mode: str | None = None, numeric: Mapping[str, float] | None = None):
        numeric = numeric or {}
        laws = self.state(mode or self.states[0].name).laws
        return [self._branch(name, law, numeric) for name, law in self._present(laws, numeric)], []

    def _branch(self, name: str, law: Law, numeric: Mapping[str, float]) -> Branch:
        a, b = self.nodes[:2]
        if isinstance(law, FlowLaw):          # flow source: f = -signal
            signal = Signal(self._channel(law.param), 0, -law.sign if self._has_level(law.param) else 0)
            return Branch(name, self.name, a, b, Kind.FLOW_SOURCE, signal=signal, dissipative=True)
        if isinstance(law, LinearLaw):
            return Branch(name, self.name, a, b, law.kind, coef=law.coef(self.symbol(law.param)),
                          dissipative=law.dissipative)
        # an across law: the level as an input of its own; an element without one stamps a
        # structural zero, so its modes' equations carry no input that is always 0
        drop = Signal(self._channel(law.param), 0, law.level_scale if self._has_level(law.param) else 0)
        r = law.resistance
        if r is not None and numeric.get(r, 0.0) > 0:
            return Branch(name, self.name, a, b, Kind.CONDUCTANCE, coef=1 / self.symbol(r),
                          signal=drop, dissipative=True)
        return Branch(name, self.name, a, b, Kind.ACROSS_SOURCE, signal=drop, dissipative=True)


def parse_mode(text: str | Mapping[str, str] | None) -> dict[str, str]:
    """A mode named as text, 'rectifier.forward=on,d1=off', -> {switch: state} (a mapping
    passes through, None is {}); ParameterError for a part that is not NAME=STATE."""
    if text is None:
        return {}
    if isinstance(text, Mapping):
        return {str(k): str(v) for k, v in text.items()}
    out = {}
    for part in str(text).split(","):
        part = part.strip()
        if not part:
            continue
        name, sep, state = part.partition("=")
        if not sep or not name.strip() or not state.strip():
            raise ParameterError(f"mode '{part}' is not NAME=STATE (e.g. rectifier.forward=on)")
        out[name.strip()] = state.strip()
    return out
