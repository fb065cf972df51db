"""The constitutive law of every branch kind, written once.

Each kind is one linear law in its branch's across u = x_a - x_b and flow f (a -> b), their
rates and its signal s (an input channel's derivative times a scale):

    across * u + flow * f + across_rate * du/dt + flow_rate * df/dt = signal * s

with coefficients that are functions of the branch's ``coef``:

=============  ======  ====  ===========  =========  ======  ==================================
kind           across  flow  across_rate  flow_rate  signal  law
=============  ======  ====  ===========  =========  ======  ==================================
ACROSS_STORE   0       1     -c           0          0       f = c du/dt (inerter, capacitor)
FLOW_STORE     1       0     0            -c         0       u = c df/dt (spring 1/k, inductor)
CONDUCTANCE    -c      1     0            0          -c      f = c (u - s) (damper, resistor)
ACROSS_SOURCE  1       0     0            0          1       u = s
FLOW_SOURCE    0       1     0            0          -1      f = -s (injects s into node a)
=============  ======  ====  ===========  =========  ======  ==================================

plus the ideal transformer of a ``Coupling`` (u2 = n u1, f1 = -n f2). Every view of a network
is derived from this table and nowhere else (``symbolic.stamps``): the time-domain equations of
a mode (a rate term makes its quantity a state), the Laplace-domain nodal equations (d/dt -> s),
the flow-impulse balance of a jump (the law integrated over an instant in which the across
values stay bounded) and its dual, the across-impulse (flux) balance (flows bounded). The
predicates below (which quantity a kind stores, which it fixes) are read off the same table.
"""
from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property, lru_cache
from typing import Any, Callable, Mapping

from .elements import GROUND, Branch, Kind

Coefficient = Callable[[Any], Any]


def _zero(c: Any) -> int:
    return 0


def _one(c: Any) -> int:
    return 1


def _minus_c(c: Any) -> Any:
    return -c


@dataclass(frozen=True)
class Terms:
    """The coefficients of one branch's law, ``coef`` bound (sympy or float)."""
    across: Any
    flow: Any
    across_rate: Any
    flow_rate: Any
    signal: Any


@dataclass(frozen=True)
class Law:
    """One row of the table: the coefficients as functions of the branch's ``coef``."""
    kind: Kind
    across: Coefficient = _zero
    flow: Coefficient = _zero
    across_rate: Coefficient = _zero
    flow_rate: Coefficient = _zero
    signal: Coefficient = _zero

    def terms(self, coef: Any = 1) -> Terms:
        """The coefficients with the branch's coef bound (sources have none: pass 1); made
        once per law and coefficient."""
        return _terms(self, coef)

    @cached_property
    def _pattern(self) -> Terms:
        return self.terms(1)

    @cached_property
    def stored(self) -> str | None:
        """'across' or 'flow': the quantity whose rate enters the law (a store's state)."""
        t = self._pattern
        return "across" if t.across_rate else "flow" if t.flow_rate else None

    @cached_property
    def fixes(self) -> str | None:
        """'across' or 'flow': the quantity the law alone sets to its signal (a source)."""
        t = self._pattern
        if t.across_rate or t.flow_rate:
            return None
        if t.across and not t.flow:
            return "across"
        if t.flow and not t.across:
            return "flow"
        return None

    @cached_property
    def flow_is_free(self) -> bool:
        """The law leaves the flow to the network (it is no state and no source value): such a
        branch takes no across impulse at a jump (its across stays bounded) and its flow is
        free in the cut-set relations of the stores."""
        return self.stored != "flow" and self.fixes != "flow"

    @cached_property
    def passes_impulse(self) -> bool:
        """A flow impulse can pass: the law ties the flow to an across rate (P = c du), or
        leaves the flow undetermined while fixing the across (a source's impulse)."""
        return self.stored == "across" or self.fixes == "across"


@lru_cache(maxsize=65536)
def _terms(law: Law, coef: Any) -> Terms:
    return Terms(law.across(coef), law.flow(coef), law.across_rate(coef), law.flow_rate(coef), law.signal(coef))


LAWS: Mapping[Kind, Law] = {
    Kind.ACROSS_STORE: Law(Kind.ACROSS_STORE, flow=_one, across_rate=_minus_c),
    Kind.FLOW_STORE: Law(Kind.FLOW_STORE, across=_one, flow_rate=_minus_c),
    Kind.CONDUCTANCE: Law(Kind.CONDUCTANCE, across=_minus_c, flow=_one, signal=_minus_c),
    Kind.ACROSS_SOURCE: Law(Kind.ACROSS_SOURCE, across=_one, signal=_one),
    Kind.FLOW_SOURCE: Law(Kind.FLOW_SOURCE, flow=_one, signal=lambda c: -1),
}


def law_of(branch: Branch) -> Law | None:
    """The law of a branch; None for a transformer port (its law is its ``Coupling``)."""
    return LAWS.get(branch.kind) if branch.kind is not None else None


def stored(branch: Branch) -> str | None:
    """'across' for an across store, 'flow' for a flow store, None for any other branch."""
    law = law_of(branch)
    return law.stored if law else None


def fixes(branch: Branch) -> str | None:
    """'across' for an across source (or a closed ideal switch), 'flow' for a flow source."""
    law = law_of(branch)
    return law.fixes if law else None


def store_quantity(branch: Branch) -> str:
    """The quantity name of a store's state: 'NAME.across' or 'NAME.flow'."""
    return f"{branch.name}.{stored(branch)}"


def energy_coefficient(branch: Branch) -> Any:
    """c with the stored energy c x^2 / 2 of a store whose state is x (its across or flow):
    the rate coefficient over the other quantity's, from the law."""
    return _energy(law_of(branch), branch.coef)


@lru_cache(maxsize=65536)
def _energy(law: Law, coef: Any) -> Any:
    t = law.terms(coef)
    return -t.across_rate / t.flow if law.stored == "across" else -t.flow_rate / t.across


def transformer_rows(ratio: Any) -> tuple[tuple[Any, Any], tuple[Any, Any]]:
    """The ideal transformer's two laws as coefficients over (port 1, port 2): across
    u2 - n u1 = 0 and flow f1 + n f2 = 0."""
    return (-ratio, 1), (1, ratio)


def incidence(a: str, b: str) -> dict[str, int]:
    """The across from node a to node b over the node potentials, ground left out."""
    out: dict[str, int] = {}
    if a != GROUND:
        out[a] = 1
    if b != GROUND:
        out[b] = out.get(b, 0) - 1
    return out
