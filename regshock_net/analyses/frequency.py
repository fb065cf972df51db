"""Frequency domain: symbolic impedance, mobility and transfer functions of one mode.

The Laplace-domain network equations are written straight from the branches of a mode (never
by inverting sI - A of the state equations), in modified-nodal form:

* unknowns: every node potential X_n(s) and the flow of every branch that has no admittance
  (across sources, the ports of ideal transformers); the flows of the other branches follow
  from their admittances;
* admittances: ACROSS_STORE f = coef s u (inerter, mass, capacitor), FLOW_STORE
  f = u / (coef s) (spring k/s, inductor 1/(L s)), CONDUCTANCE f = coef u (damper c, 1/R);
* sources: the driving source keeps its waveform W(s) (times its scale and s^order: a
  displacement source imposes the velocity s W(s)); every other source is zeroed, across
  sources (velocity, angular velocity, displacement, voltage) becoming shorts (u = 0) and
  through sources (force, torque, current) opens (f = 0), as DESIGN section 8 says;
* couplings (lead screw, gear, machines) as ideal transformers u2 = n u1, f1 = -n f2;
* KCL at every node: the flows leaving it sum to the flow injected there.

The equations are solved exactly over QQ(s, pi, element symbols) (``.symbolic``, computed on
first use) and over QQ(s, pi) with the bound numbers as exact rationals (``.evaluate``, the
numeric coefficients, ``--json``). Each output is c^T M^-1 r = -det([[M, r], [c^T, 0]]) / det M
with the determinants taken fraction-free (Bareiss, sympy ``DomainMatrix`` machinery) over the
polynomial ring and one gcd cancellation at the end, so results are rational functions in
lowest terms. ``.expression`` is the symbolic result with each element symbol replaced by the
user's expression (the YAML parameters). ``.nested()`` is the same function as the elimination
leaves it, never expanded (continued fractions: its size grows linearly along a chain where the
collected forms grow about 6.5x per mass). From DIRECT_UNKNOWNS unknowns, ``.evaluate`` solves
the bound equations numerically for the whole batch of frequencies (symbolic/nodal_numeric.py).

A response is *large* when the equations hold more than EXPANDED_SYMBOLS element values (a
chain of 5 masses with its springs and dampers has 14): the expanded rational function then
has hundreds to millions of terms (the exact symbolic route costs about 10x per mass), so its
text, LaTeX and JSON forms are the nested form, it is evaluated by the numeric solve whatever
the number of unknowns, and its default frequency range comes from the natural frequencies
of the bound equations (the finite eigenvalues of the matrix polynomial M(s), numerically).
Up to EXPANDED_SYMBOLS values the exact route takes under about a second and the expanded
forms are printed.

Conventions (DESIGN section 2, force-current analogy): a port (a, b) has across
u = x_a - x_b; the driving-point *mobility* is Y = u / F with a unit flow F injected into a
and taken out at b, every source zeroed; the *impedance* is Z = F / u with a unit across
imposed between a and b. Z = 1 / Y, but each is computed directly, so each stays defined where
the other is infinite (a port shorted by an across source has Y = 0).

In the electrical domain across / flow is V / I, so a "mobility" there is the circuit
impedance of electrical engineering and our "impedance" its admittance: the names follow the
force-current analogy throughout.

Quantities use the DESIGN names: ``NODE`` (its across), ``NODE.x`` (its displacement, the
across divided by s), ``BRANCH.flow``, ``BRANCH.across`` where BRANCH is an element name or,
for a two-port, ``ELEMENT.port1`` / ``ELEMENT.port2``.

Frequencies are in Hz throughout the public API; s = j 2 pi f on the imaginary axis.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Iterable, Mapping, Sequence

import numpy as np
import sympy as sp

from ..core.elements import GROUND, Branch, Coupling, Element, Kind, Signal
from ..core.errors import AnalysisError, ParameterError
from ..core.switch import parse_mode
from ..symbolic.structure import Structure
from ..core.network import as_network
from ..core.quantities import (ACCELERATION_UNITS, ACCELERATION_WHATS, ACROSS_UNITS, DISPLACEMENT_UNITS, FLOW_UNITS, RATIO_UNITS,
                               BRANCH_WHATS, ENERGY_WHATS, LINEAR_WHATS, resolve_quantity,
                               split_quantity_name)
from ..sim.model import Model
from ..symbolic.nodal import K_NUM, S, NodalEquations, field_of, nodal_equations
from ..symbolic.nodal_numeric import LaurentSystem, laurent_system
from .frequency_response import FrequencyResponse

__all__ = ["S", "FrequencyResponse", "FrequencyAnalysis", "SourceEquivalent", "impedance", "mobility",
           "transfer", "source_equivalent"]

DIRECT_UNKNOWNS = 24   # from this many nodal unknowns, numbers are evaluated by a numeric solve per
                       # frequency (the exact rational function's coefficients outgrow floating point)
EXPANDED_SYMBOLS = 12  # above this many element values a response is large: printed nested,
                       # evaluated numerically (module doc)
_PORT_DRIVE = "__port_drive__"       # channel of the across driver added for an impedance
_SHORT = "__port_short__"            # channel of the short added for a blocked flow


# --- source equivalents --------------------------------------------------------------------------

@dataclass
class SourceEquivalent:
    """A source sub-network seen from a port (a, b), per unit waveform of its driving source.

    Named by physics: ``free_across`` (alias ``free_velocity``: the across at the open port),
    ``blocked_flow`` (alias ``blocked_force``: the flow the source drives from a to b through a
    short across the port, i.e. the force on a blocking fixture), and the internal ``mobility``
    and ``impedance`` with the source zeroed. blocked_flow = impedance * free_across (thesis
    eq 6-3).

    On the names Thevenin and Norton: in circuit usage of the force-current (mobility) analogy
    used here, the free-velocity form (an across source V_free in series with the internal
    mobility) is the Thevenin equivalent and the blocked-force form (a through source F_b in
    parallel) the Norton one. The thesis thinks force-voltage and uses the reverse words
    (section 6.2.1: "blocked force F_b in parallel with source impedance Z_s (Thevenin
    equivalent source)"). The results here are named by what they are so neither reading
    misleads.
    """
    port: tuple[str, str]
    input: str
    free_across: FrequencyResponse
    blocked_flow: FrequencyResponse
    mobility: FrequencyResponse
    impedance: FrequencyResponse

    @property
    def free_velocity(self) -> FrequencyResponse:
        return self.free_across

    @property
    def blocked_force(self) -> FrequencyResponse:
        return self.blocked_flow


def _structure(network, overrides) -> Structure:
    """The structure of a Network, a loaded netlist or a Model (a Model's own where no
    overrides are given)."""
    if isinstance(network, Model):
        if not overrides:
            return network.structure
        env = dict(network.env)
        for k, v in overrides.items():
            env[sp.Symbol(k)] = float(v)
        return Structure(network.network, env)
    network = as_network(network)
    return Structure(network, network.environment(overrides))


class FrequencyAnalysis:
    """The Laplace-domain equations of one mode of a network (or of a subset of its elements).

    network: a ``Network``, ``Netlist`` or ``Model``; mode: {switch: state} or 'NAME=STATE,...'
    (default: every switch in its first mode, i.e. on); overrides: parameter values;
    elements: keep only these elements (primitive element names, or macro names for all their
    members), e.g. a source sub-network on its own; omit: leave these elements out (their
    branches removed, i.e. opened), e.g. the model without its inerter.
    """

    def __init__(self, network, mode: Mapping[str, str] | str | None = None,
                 overrides: Mapping[str, float] | None = None, *, elements: Iterable[str] | str | None = None,
                 omit: Iterable[str] | str | None = None):
        self.structure = _structure(network, overrides)
        self.network, self.env = self.structure.network, self.structure.env
        flat, self.macros = self.structure.elements, self.structure.macro_members
        self.all_elements = flat
        self.values: dict[sp.Symbol, float] | None = self.structure.values
        self.user_values = {el.symbol(p): el.values[p] for el in flat for p in el.values}
        keep = set(self.expand_names(elements)) if elements is not None else {e.name for e in flat}
        drop = set(self.expand_names(omit)) if omit is not None else set()
        self.elements: list[Element] = [e for e in flat if e.name in keep and e.name not in drop]
        if not self.elements:
            raise AnalysisError("no elements left to analyse (check the element selection)")
        self._subs = None if self.values is None else {k: sp.Rational(v) for k, v in self.values.items()}
        self.mode = self._mode(parse_mode(mode))
        self.branches, self.couplings = self.structure.branches(self.mode, self.elements)
        self.by_name = {b.name: b for b in self.branches}
        self.nodes = self.structure.used_nodes(self.branches)
        self.channels: dict[str, str] = {}
        for el in self.elements:
            for ch in el.inputs():
                self.channels[ch] = el.name

    # --- naming -----------------------------------------------------------------------------------
    def expand_names(self, names: Iterable[str] | str) -> list[str]:
        """Primitive element names of element or macro names (AnalysisError for unknown ones)."""
        if isinstance(names, str):
            names = [n.strip() for n in names.split(",") if n.strip()]
        flat = [e.name for e in self.all_elements]
        macros = self.macros
        out: list[str] = []
        for n in names:
            if n in macros:
                out += macros[n]
            elif n in flat:
                out.append(n)
            else:
                raise AnalysisError(f"no element or macro named '{n}'; elements: {', '.join(flat)}")
        return out

    def _mode(self, mode: dict[str, str]) -> dict[str, str]:
        """The named states, and for every other switch the default: in order, each closed
        (its first state) unless it drives the same node as a switch already closed (two
        one-way switches into one node take turns) or the equations would be singular; then
        open. For an MMR this is the engaged direct path (forward on, backward off)."""
        switches = {e.name: e for e in self.all_elements if e.switching}
        out = {}
        for name, state in mode.items():
            if name not in switches:
                known = ", ".join(sorted(switches)) or "none (the network has no switches)"
                raise AnalysisError(f"--mode: '{name}' is not a switching element; switches: {known}")
            if state not in switches[name].modes():
                raise AnalysisError(f"--mode: switch '{name}' has no state '{state}'; use "
                                    f"{' or '.join(switches[name].modes())}")
            out[name] = state
        free = [n for n in switches if n not in out]
        chosen = dict(out)
        for name in free:
            el = switches[name]
            first, rest = el.modes()[0], el.rest_state()
            driven = el.nodes[-1]
            parallel = any(chosen.get(o) == switches[o].modes()[0] and switches[o].nodes[-1] == driven
                           for o in chosen if o != name)
            trial = {**chosen, name: first,
                     **{n: switches[n].rest_state() for n in free if n not in chosen and n != name}}
            chosen[name] = rest if parallel or self._singular(trial) else first
        return chosen

    def _singular(self, mode: dict[str, str]) -> bool:
        """True if the Laplace equations of this mode are singular (or the mode is impossible)."""
        branches, couplings = self.structure.branches(mode, self.elements)
        nodes = self.structure.used_nodes(branches)
        try:
            eqs = nodal_equations(branches, couplings, nodes, mode, outputs=[])
            if self._subs is not None:
                return eqs.is_singular(K_NUM, self._subs)
            return eqs.is_singular(field_of(eqs.symbols))
        except AnalysisError:
            return True

    def sources(self) -> list[str]:
        """Names of the elements whose waveform can drive a transfer function."""
        return sorted(set(self.channels.values()))

    # --- responses ------------------------------------------------------------------------------
    def mobility(self, port: Sequence[str] | str) -> FrequencyResponse:
        """Driving-point mobility Y = (x_a - x_b) / F at port (a, b): unit flow F injected at a
        and taken out at b, every source zeroed."""
        a, b = self._port(port)
        eqs = self._equations(inject={a: 1, b: -1}, outputs=[("across", a, b)])
        electrical = self._domain(a, b) == "electrical"
        resp = self._response(eqs, 0, f"{'Z' if electrical else 'Y'}_{{{a},{b}}}",
                              f"mobility at ({a}, {b})" + (" (across/flow: the electrical impedance V/i)"
                                                           if electrical else ""))
        resp.unit = RATIO_UNITS.get((self._domain(a, b), "mobility"), "")
        return resp

    def impedance(self, port: Sequence[str] | str) -> FrequencyResponse:
        """Driving-point impedance Z = F / (x_a - x_b) at port (a, b): the flow F that a unit
        across imposed between a and b drives into a, every source zeroed."""
        a, b = self._port(port)
        drv = Branch(_PORT_DRIVE, _PORT_DRIVE, a, b, Kind.ACROSS_SOURCE, signal=Signal(_PORT_DRIVE))
        try:
            eqs = self._equations(extra=[drv], drive=_PORT_DRIVE, outputs=[("flow", _PORT_DRIVE)], sign=-1)
        except AnalysisError as exc:
            if "loop of across sources" in exc.message:
                raise AnalysisError(f"port ({a}, {b}) is shorted by an across source (a zeroed source is a "
                                    f"short): its impedance is infinite and its mobility 0") from None
            raise
        electrical = self._domain(a, b) == "electrical"
        resp = self._response(eqs, 0, f"{'Y' if electrical else 'Z'}_{{{a},{b}}}",
                              f"impedance at ({a}, {b})" + (" (flow/across: the electrical admittance i/V; the "
                                                            "impedance V/i in ohms is `mobility`)" if electrical else ""))
        resp.unit = RATIO_UNITS.get((self._domain(a, b), "impedance"), "")
        return resp

    def transfer(self, input: str, output: str) -> FrequencyResponse:
        """H = Q(s) / W(s) from source `input`'s waveform W to quantity `output` ('NODE',
        'NODE.x', 'BRANCH.flow', 'BRANCH.across'), every other source zeroed."""
        ch = self._input(input)
        accel = resolve_quantity(output, {*self.nodes, GROUND}, whats=ACCELERATION_WHATS)
        if accel is not None and accel.what is not None:          # NODE.a: s times the node's across
            h = self.transfer(input, accel.subject)
            resp = h.derivative(f"H_{{{output}/{input}}}", f"transfer {input} -> {output}")
            unit = ACCELERATION_UNITS.get(self._domain(accel.subject, accel.subject), ("", ""))[1]
            resp.unit = _ratio(unit, self._source_unit(ch))
            return resp
        quantity = self._quantity(output)
        eqs = self._equations(drive=ch, outputs=[quantity])
        resp = self._response(eqs, 0, f"H_{{{output}/{input}}}", f"transfer {input} -> {output}")
        resp.unit = self._transfer_unit(quantity, ch)
        return resp

    def _transfer_unit(self, quantity: tuple, channel: str) -> str:
        """'output unit/(input unit)' of a transfer function, '' where either is unknown."""
        into = self._source_unit(channel)
        kind = quantity[0]
        if kind in ("node", "disp"):
            domain = self._domain(quantity[1], quantity[1])
        else:
            b = self.by_name[quantity[1]] if kind == "flow" else None
            domain = self._domain(b.a, b.b) if b is not None else self._domain(quantity[1], quantity[2])
        table = {"node": ACROSS_UNITS, "disp": DISPLACEMENT_UNITS, "flow": FLOW_UNITS, "across": ACROSS_UNITS}[kind]
        return _ratio(table.get(domain, ("", ""))[1], into)

    def _source_unit(self, channel: str) -> str:
        """The SI unit of the waveform of the source behind `channel` ('' if unknown)."""
        source = next((e for e in self.elements if e.name == self.channels[channel]), None)
        return getattr(source, "waveform_unit", None) or ""

    def source_equivalent(self, port: Sequence[str] | str, input: str | None = None) -> SourceEquivalent:
        """Free across (free velocity), blocked flow (blocked force) and internal mobility and
        impedance of this network seen from `port`, per unit waveform of source `input`
        (default: the only source)."""
        a, b = self._port(port)
        if input is None:
            srcs = self.sources()
            if len(srcs) != 1:
                raise AnalysisError(f"source equivalent at ({a}, {b}): name the driving source "
                                    f"(sources: {', '.join(srcs) or 'none'})")
            input = srcs[0]
        ch = self._input(input)
        free = self._equations(drive=ch, outputs=[("across", a, b)])
        short = Branch(_SHORT, _SHORT, a, b, Kind.ACROSS_SOURCE, signal=Signal(_SHORT))
        try:
            blocked = self._equations(extra=[short], drive=ch, outputs=[("flow", _SHORT)])
        except AnalysisError as exc:
            if "loop of across sources" in exc.message:
                raise AnalysisError(f"port ({a}, {b}) has an across source across it; it cannot be "
                                    f"blocked") from None
            raise
        return SourceEquivalent(
            (a, b), input,
            self._response(free, 0, "V_{free}", f"free across at ({a}, {b}) per unit {input}"),
            self._response(blocked, 0, "F_{b}", f"blocked flow at ({a}, {b}) per unit {input}"),
            self.mobility((a, b)), self.impedance((a, b)))

    # --- internals ---------------------------------------------------------------------------------
    def _port(self, port) -> tuple[str, str]:
        parts = [p.strip() for p in port.split(",")] if isinstance(port, str) else [str(p) for p in (port or ())]
        if len(parts) == 1:
            parts.append(GROUND)
        if len(parts) != 2 or not all(parts):
            raise AnalysisError(f"a port is two nodes A,B (B defaults to ground); got '{port}'")
        a, b = parts
        for n in (a, b):
            if n != GROUND and n not in self.nodes:
                raise AnalysisError(f"port ({a}, {b}): no node '{n}' in the network; nodes: "
                                    f"{', '.join(self.nodes)}, ground")
        if a == b:
            raise AnalysisError(f"port ({a}, {b}) joins a node to itself")
        return a, b

    def _domain(self, a: str, b: str) -> str:
        """The domain of a port's nodes ('' when no analysed element touches them)."""
        for el in self.elements:
            for node, domain in zip(el.nodes, el.domains):
                if node in (a, b) and node != GROUND:
                    return domain
        return ""

    def _input(self, input: str) -> str:
        if input in self.channels:
            return input
        known = ", ".join(self.sources()) or "none"
        raise AnalysisError(f"--input: '{input}' is not a source of this network; sources: {known}")

    def _quantity(self, name: str) -> tuple:
        q = resolve_quantity(name, {*self.nodes, GROUND}, branches=self.by_name, whats=LINEAR_WHATS)
        if q is not None and q.kind == "node":
            return ("node", q.subject) if q.what is None else ("disp", q.subject)
        if q is not None:
            b = self.by_name[q.subject]
            return ("flow", b.name) if q.what == "flow" else ("across", b.a, b.b)
        base, what = split_quantity_name(name)
        if base and what in ENERGY_WHATS:
            raise AnalysisError(f"--output: '{name}' is quadratic in the network variables, not a transfer "
                                f"function; ask for {base}.flow or {base}.across")
        if base in {e.name for e in self.elements} and what in BRANCH_WHATS:
            ports = [b.name for b in self.branches if b.element == base]
            raise AnalysisError(f"--output: '{base}' has several branches; name one: "
                                f"{', '.join(p + '.' + what for p in ports)}")
        raise AnalysisError(f"--output: no quantity '{name}'; use NODE (NODE.v), NODE.x, NODE.a, ELEMENT.flow or "
                            f"ELEMENT.across (nodes: {', '.join(self.nodes)})")

    def _response(self, eqs: NodalEquations, i: int, label: str, description: str) -> FrequencyResponse:
        subs = self._subs
        large = len(eqs.symbols) > EXPANDED_SYMBOLS

        def sym():
            K = field_of(eqs.symbols)
            return eqs.solve(K)[i], K

        def num():
            if subs is None:
                missing = sorted(str(s) for s in eqs.symbols)
                raise ParameterError(f"{label}: the network's parameters are not all bound ({', '.join(missing)}); "
                                     f"set them to evaluate")
            return eqs.solve(K_NUM, subs)[i]
        solver: list = []

        def system() -> LaurentSystem:
            if not solver:
                solver.append(laurent_system(eqs.n, eqs.rows, eqs.rhs, eqs.forms, subs))
            return solver[0]

        def solve_numerically(s_values):
            return system().evaluate(s_values)[:, i]
        bound = subs is not None
        return FrequencyResponse(sym, num, label=label, user_values=self.user_values, values=self.values,
                                 description=description,
                                 direct=solve_numerically if bound and (large or eqs.n >= DIRECT_UNKNOWNS) else None,
                                 nested=lambda: eqs.nested()[i], large=large,
                                 natural=(lambda: natural_frequencies(system())) if bound else None)

    def _equations(self, *, inject: Mapping[str, Any] | None = None, extra: Sequence[Branch] = (),
                   drive: str | None = None, outputs: Sequence[tuple], sign: int = 1) -> NodalEquations:
        """Modified-nodal Laplace equations of this mode for one drive, and the output forms."""
        return nodal_equations(list(self.branches) + list(extra), self.couplings, self.nodes, self.mode,
                               inject=inject, drive=drive, outputs=outputs, sign=sign)


def natural_frequencies(system: LaurentSystem) -> np.ndarray:
    """The nonzero finite roots s [rad/s] of det M(s) of bound nodal equations (the poles of
    their responses before any cancellation), numerically: the generalized eigenvalues of the
    first companion linearization of M(s) = sum_p s^p M_p, with s scaled by a power of two
    near (|M_0| / |M_d|)^(1/d) and rows and columns equilibrated by powers of two (neither
    changes an eigenvalue). Infinite eigenvalues (M_d singular), exact zeros and roots beyond
    1e9 of the scale either way are left out."""
    from scipy.linalg import eigvals
    n = system.n
    mats = {}
    for k, p in enumerate(system.mpowers.tolist()):
        a = np.zeros((n, n), dtype=complex)
        np.add.at(a, (system.rows, system.cols), system.vals[k])
        if np.any(a):
            mats[p] = a
    if not n or len(mats) < 2:
        return np.zeros(0, dtype=complex)
    lo, d = min(mats), max(mats)
    ratio = np.abs(mats[lo]).max() / np.abs(mats[d]).max()
    w0 = 2.0 ** round(float(np.log2(ratio)) / (d - lo))
    coef = [mats.get(p, np.zeros((n, n), dtype=complex)) * w0 ** p for p in range(d + 1)]
    big_x = np.eye(d * n, dtype=complex)
    big_x[:n, :n] = coef[d]
    big_y = np.zeros((d * n, d * n), dtype=complex)
    for j in range(d):
        big_y[:n, j * n:(j + 1) * n] = coef[d - 1 - j]
    for j in range(1, d):
        big_y[j * n:(j + 1) * n, (j - 1) * n:j * n] = -np.eye(n)
    mag = np.abs(big_x) + np.abs(big_y)
    r, c = np.ones(d * n), np.ones(d * n)
    for _ in range(4):
        r *= _pow2_reciprocal((mag * r[:, None] * c[None, :]).max(axis=1))
        c *= _pow2_reciprocal((mag * r[:, None] * c[None, :]).max(axis=0))
    big_x, big_y = big_x * r[:, None] * c[None, :], big_y * r[:, None] * c[None, :]
    if not (big_x.imag.any() or big_y.imag.any()):
        big_x, big_y = big_x.real, big_y.real
    alpha, beta = eigvals(-big_y, big_x, homogeneous_eigvals=True)
    finite = np.abs(beta) > 0
    t = alpha[finite] / beta[finite]
    t = t[(np.abs(t) > 1e-9) & (np.abs(t) < 1e9)]
    return t * w0


def _pow2_reciprocal(x: np.ndarray) -> np.ndarray:
    """2^-e with x = m 2^e, 0.5 <= m < 1 (1 where x is 0): an exact scale factor."""
    _, e = np.frexp(np.where(x > 0, x, 1.0))
    return np.ldexp(1.0, -e)


# --- convenience functions -------------------------------------------------------------------------

def impedance(network, port=None, mode=None, overrides=None, **kw) -> FrequencyResponse:
    """Driving-point impedance Z(s) at port (a, b) with every source zeroed (module doc)."""
    return FrequencyAnalysis(network, mode, overrides, **kw).impedance(port)


def mobility(network, port=None, mode=None, overrides=None, **kw) -> FrequencyResponse:
    """Driving-point mobility Y(s) = (x_a - x_b) / F at port (a, b), every source zeroed."""
    return FrequencyAnalysis(network, mode, overrides, **kw).mobility(port)


def transfer(network, input: str, output: str, mode=None, overrides=None, **kw) -> FrequencyResponse:
    """Transfer function from source `input`'s waveform to quantity `output`."""
    return FrequencyAnalysis(network, mode, overrides, **kw).transfer(input, output)


def source_equivalent(network, port, input: str | None = None, mode=None, overrides=None,
                      **kw) -> SourceEquivalent:
    """Free velocity, blocked force and internal mobility / impedance of `network` (or of its
    `elements=` subset) seen from `port`."""
    return FrequencyAnalysis(network, mode, overrides, **kw).source_equivalent(port, input)


def _ratio(out: str, into: str) -> str:
    """The unit out/into, compound units in parentheses: '(m/s)/m', 'N/(m/s)'; '' if either is
    unknown, '1' if they are equal."""
    if not out or not into:
        return ""
    wrap = lambda u: f"({u})" if any(c in u for c in " /*") else u  # noqa: E731
    return "1" if out == into else f"{wrap(out)}/{wrap(into)}"
