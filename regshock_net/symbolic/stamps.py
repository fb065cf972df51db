"""The four views of a mode's branches, each derived from the one law table (``core.laws``).

A stamp turns one branch (or one transformer) into rows of a view, as {label: coefficient}
dictionaries that the view's owner assembles into its matrix:

* ``time_stamp``: the time-domain equations of a mode (``reduction``), unknowns
  ('e', node) potentials, ('f', branch) flows and ('d', i) state derivatives, knowns
  ('x', i) states and ('w', channel, order) input derivatives; a rate term makes its quantity a
  state (or a dependent store, whose rate the network's relations give);
* ``laplace_stamp``: the branch in the Laplace domain (d/dt -> s) for the nodal solver
  (``nodal``): an admittance, an across law with its own flow unknown, or a fixed flow;
* ``impulse_stamp``: the law integrated over the instant of a jump in which every across value
  stays bounded (flow impulses P pass; ``sim.model``);
* ``flux_stamp``: its dual, every flow bounded (across impulses Lambda pass; ``sim.flux_balance``).

Plus ``floating_groups``, the node groups that nothing but flow sources ties to ground, for
every view.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Iterable, Sequence

from ..core.lazy_sympy import sympy as sp

from ..core.elements import GROUND, Branch, Coupling
from ..core.laws import Law, incidence, law_of, transformer_rows
from ..core.network import connected_components

Row = dict            # {label: coefficient}


def scaled(row: Row, c: Any) -> Row:
    """c times a row, zero coefficients dropped."""
    if c == 0:
        return {}
    return {k: c * v for k, v in row.items()} if c != 1 else dict(row)


def merge(*rows: Row) -> Row:
    """The sum of rows."""
    out: Row = {}
    for r in rows:
        for k, v in r.items():
            out[k] = out.get(k, 0) + v
    return out


def across_of(b: Branch, label: str = "e") -> Row:
    """The branch's across over the node unknowns (label, node)."""
    return {(label, n): v for n, v in incidence(b.a, b.b).items()}


def _law(b: Branch) -> Law:
    law = law_of(b)
    if law is None:
        raise ValueError(f"branch '{b.name}' is a transformer port: its law is its coupling")
    return law


def _terms(b: Branch):
    return _law(b).terms(b.coef if b.coef is not None else 1)


# --- time domain -------------------------------------------------------------------------------

def time_stamp(b: Branch, signal: Row, state: int | None = None,
               dependent_rate: tuple[Row, Row] | None = None) -> list[tuple[Row, Row]]:
    """Rows (unknowns, knowns) meaning lhs = rhs of branch `b`. `signal` is its signal over the
    knowns; a store is either state number `state` (its level = x, its rate = d) or dependent,
    with `dependent_rate` the d/dt of its value as (unknown part, known part)."""
    t = _terms(b)
    u, f = across_of(b), {("f", b.name): 1}
    stored = _law(b).stored
    if stored is None:
        return [(merge(scaled(u, t.across), scaled(f, t.flow)), scaled(signal, t.signal))]
    level, other, other_coef, rate_coef = (u, f, t.flow, t.across_rate) if stored == "across" else \
        (f, u, t.across, t.flow_rate)
    if state is not None:
        return [(level, {("x", state): 1}), (merge(scaled(other, other_coef), {("d", state): rate_coef}), {})]
    unknown, known = dependent_rate
    return [(merge(scaled(other, other_coef), scaled(unknown, rate_coef)), scaled(known, -rate_coef))]


def transformer_stamp(p1: Branch, p2: Branch, ratio: Any, across_label: str = "e",
                      flow_label: str = "f") -> list[Row]:
    """The ideal transformer's two rows (right-hand side 0): u2 - n u1 and f1 + n f2, over
    (across_label, node) potentials and (flow_label, port) flows."""
    (a1, a2), (f1, f2) = transformer_rows(ratio)
    return [merge(scaled(across_of(p1, across_label), a1), scaled(across_of(p2, across_label), a2)),
            merge({(flow_label, p1.name): f1}, {(flow_label, p2.name): f2})]


# --- Laplace domain ----------------------------------------------------------------------------

@dataclass(frozen=True)
class LaplaceLaw:
    """A branch in the Laplace domain: f = admittance u + source S (form 'admittance'),
    across u = source S with the flow an unknown (form 'across'; across_coef u = source S),
    or f = source S (form 'flow'); S is the transform of its signal."""
    form: str
    admittance: Any = 0
    across_coef: Any = 1
    source: Any = 0


def _exact(value: Any) -> Any:
    """A law coefficient as an exact sympy number (the table's 0, 1, -1 are Python ints, and
    1 / 1 in Python would be the float 1.0); coefficients of the branch's coef are sympy already."""
    return sp.Integer(value) if isinstance(value, int) else value


def laplace_stamp(b: Branch, s: Any) -> LaplaceLaw:
    """The law of `b` with d/dt -> s."""
    t = _terms(b)
    t = type(t)(*(_exact(v) for v in (t.across, t.flow, t.across_rate, t.flow_rate, t.signal)))
    on_u = t.across + s * t.across_rate
    on_f = t.flow + s * t.flow_rate
    if on_u != 0 and on_f != 0:
        return LaplaceLaw("admittance", admittance=-on_u / on_f, source=t.signal / on_f)
    if on_f == 0:
        return LaplaceLaw("across", across_coef=on_u, source=t.signal)
    return LaplaceLaw("flow", source=t.signal / on_f)


# --- jumps ---------------------------------------------------------------------------------------

@dataclass(frozen=True)
class ImpulseLaw:
    """A branch at a jump with bounded across values: a store, flow * P + rate * (u+ - u-) = 0
    (form 'store'), or a fixed across, across * u+ = signal * s (form 'across', P free).
    Branches whose flow stays bounded take no impulse and have no ImpulseLaw."""
    form: str
    flow: Any = 0
    rate: Any = 0
    across: Any = 0
    signal: Any = 0


def impulse_stamp(b: Branch) -> ImpulseLaw | None:
    """The flow-impulse law of `b` (None: no impulse passes through it)."""
    law = _law(b)
    if not law.passes_impulse:
        return None
    t = _terms(b)
    if law.stored == "across":
        return ImpulseLaw("store", flow=t.flow, rate=t.across_rate)
    return ImpulseLaw("across", across=t.across, signal=t.signal)


@dataclass(frozen=True)
class FluxLaw:
    """A branch at a jump with bounded flows: no across impulse (form 'none': Lambda = 0), or a
    flow store, across * Lambda + rate * (y - x-) = 0 (form 'store'). Branches whose across is
    free (flow sources) have no FluxLaw."""
    form: str
    across: Any = 1
    rate: Any = 0


def flux_stamp(b: Branch) -> FluxLaw | None:
    """The across-impulse law of `b` (None: it takes whatever the loops leave it)."""
    law = _law(b)
    if law.flow_is_free:
        return FluxLaw("none")
    if law.stored == "flow":
        t = _terms(b)
        return FluxLaw("store", across=t.across, rate=t.flow_rate)
    return None


# --- topology shared by the views ----------------------------------------------------------------

def floating_groups(nodes: Sequence[str], branches: Iterable[Branch]) -> list[list[str]]:
    """Groups of `nodes` that only flow sources join to ground (their level is fixed by
    nothing), each in the order of `nodes`; transformer ports count as joining."""
    order = {n: i for i, n in enumerate(nodes)}
    edges = [(b.a, b.b) for b in branches if law_of(b) is None or law_of(b).fixes != "flow"]
    comps = connected_components(list(nodes) + [GROUND], edges)
    return [sorted(c, key=lambda n: order.get(n, len(order))) for c in comps if GROUND not in c]


def coupled_ports(couplings: Iterable[Coupling], by_name: dict) -> list[tuple[Branch, Branch, Any]]:
    """(port 1, port 2, ratio) of each coupling whose ports are both among the branches."""
    out = []
    for c in couplings:
        p1, p2 = by_name.get(c.port1), by_name.get(c.port2)
        if p1 is not None and p2 is not None:
            out.append((p1, p2, c.ratio))
    return out
