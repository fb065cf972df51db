"""The structure of a network under one set of parameter values: the middle stage between the
network (core, data) and a bound system (sim).

``Structure`` flattens the network once (macros expanded), validates every element value,
lists nodes and switches, names modes, and stamps the branches of any mode. ``sim.Model``
(the time domain) and ``analyses.FrequencyAnalysis`` (the Laplace domain) are both built on
one; a frequency analysis of a Model reuses the Model's.
"""
from __future__ import annotations

from typing import Iterable, Mapping

import sympy as sp

from ..core.cache import NetworkCache
from ..core.elements import GROUND, Branch, Coupling, Element
from ..core.errors import ParameterError
from ..core.network import Network, check_topology

ModeKey = tuple  # ((switch, state), ...) sorted by switch name


class Structure:
    """A network flattened under `env` (user parameter symbol -> value).

    `values` holds every element parameter's number (validated against its range), or is None
    where some value is not a number (a symbolic analysis); `value_error` then says why."""

    def __init__(self, network: Network, env: Mapping[sp.Symbol, float]):
        self.network, self.env = network, dict(env)
        self.elements: list[Element] = network.flat_elements(self.env)
        self.element_of = {e.name: e for e in self.elements}
        self.macro_members = network.macro_members(self.env)
        self.nodes = network.nodes(self.env)
        self.node_index = {n: i for i, n in enumerate(self.nodes)}
        self.switches = [e for e in self.elements if e.switching]
        self.switch_index = {e.name: i for i, e in enumerate(self.switches)}
        self.value_error: ParameterError | None = None
        try:
            self.values: dict[sp.Symbol, float] | None = network.element_values(self.env)
        except ParameterError as exc:
            self.values, self.value_error = None, exc
        self.numeric_params: dict[str, dict[str, float]] | None = None if self.values is None else {
            e.name: {p: self.values[e.symbol(p)] for p in e.values} for e in self.elements}

    def require_values(self) -> dict[sp.Symbol, float]:
        """The element values; the ParameterError of the first that is not a valid number."""
        if self.values is None:
            raise self.value_error
        return self.values

    def check_domains(self) -> None:
        """TopologyError where a node joins terminals of different domains."""
        self.network.node_domains(self.env)

    # --- modes -------------------------------------------------------------------------------
    def mode_key(self, mode: Mapping[str, str] | None) -> ModeKey:
        """Canonical key of a mode; switches not named take their first state (ParameterError
        for an unknown switch or state)."""
        mode = dict(mode or {})
        names = {s.name: s for s in self.switches}
        for name, state in mode.items():
            if name not in names:
                raise ParameterError(f"no switch '{name}' in the network; switches: "
                                     f"{', '.join(names) or 'none'}")
            if state not in names[name].modes():
                raise ParameterError(f"switch '{name}' has no state '{state}'; its states are "
                                     f"{', '.join(names[name].modes())}", element=name)
        return tuple(sorted((s.name, mode.get(s.name, s.modes()[0])) for s in self.switches))

    def element_branches(self, element: Element, state: str | None = None) -> tuple[list[Branch], list[Coupling]]:
        """One element's branches in `state` (switches; default its first), values bound where
        they are numbers."""
        if element.switching and state is None:
            state = element.modes()[0]
        numeric = None if self.numeric_params is None else self.numeric_params[element.name]
        return element.branches(state if element.switching else None, numeric)

    def branches(self, mode: Mapping[str, str] | ModeKey, elements: Iterable[Element] | None = None
                 ) -> tuple[list[Branch], list[Coupling]]:
        """Branches and couplings of `elements` (default all) in `mode` ({switch: state} or a
        mode key; a switch not named takes its first state)."""
        mode = dict(mode)
        br, cp = [], []
        for e in self.elements if elements is None else elements:
            b, c = self.element_branches(e, mode.get(e.name))
            br += b
            cp += c
        return br, cp

    def topology(self) -> tuple:
        """What the topology checks and the switch clusters read, with every switch closed (its
        first mode): the branches' names, elements, nodes and kinds, the couplings' ports, and
        the switches. Values do not enter, so a sweep over values shares it."""
        br, cp = self.branches(self.mode_key(None))
        return (tuple((b.name, b.element, b.a, b.b, b.kind) for b in br),
                tuple((c.port1, c.port2) for c in cp), tuple(s.name for s in self.switches))

    def check_topology(self, cache: NetworkCache) -> tuple:
        """Connectivity, across-source loops and flow-source cut-sets with every switch closed,
        once per topology in `cache`; returns the topology key."""
        key = self.topology()
        if key not in cache.topology_passed:
            br, cp = self.branches(self.mode_key(None))
            check_topology(br, cp, list(key[2]))
            cache.topology_passed.add(key)
        return key

    def used_nodes(self, branches: Iterable[Branch]) -> list[str]:
        """The nodes `branches` touch, in order of appearance (ground left out)."""
        return list(dict.fromkeys(n for b in branches for n in (b.a, b.b) if n != GROUND))
