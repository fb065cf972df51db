"""A network with numbers bound: per-mode systems (reduced on first visit, cached), the input
exosystem and, per mode, the augmented matrix that propagates everything exactly.

The augmented state is z = [x; q; xi]: the mode's independent stores x, the displacement q of
every node (the integral of its across) and the exosystem xi. Within a mode dz/dt = M z, so
z(t) = expm(M t) z(0) is exact for sums of sinusoids and polynomials, with A singular or not.
"""
from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property
from typing import Mapping

import numpy as np

from ..core.cache import NetworkCache
from ..core.elements import GROUND, Branch, Element, constant_waveform
from ..core.errors import TopologyError
from ..core.laws import store_quantity, stored
from ..core.waveforms import Waveform
from .exosystem import Exosystem
from .flux_balance import flux_balance
from .jump_system import JumpSystem, jump_system, jump_template
from .numeric_mode import NumericMode, numeric_mode
from .propagator import Propagator
from ..core.network import Network, as_network
from ..core.quantities import NODE_WHATS, resolve_quantity

ModeKey = tuple  # ((switch, state), ...) sorted by switch name


def _input_channels(elements: list, numeric_params: dict) -> dict:
    """The elements' input channels: their waveforms, and the constant levels of switches (a
    diode's drop, from its numeric parameters)."""
    channels = {}
    for e in elements:
        channels.update(e.inputs())
        if e.switching:
            channels.update(e.constant_inputs(numeric_params[e.name]))
    return channels


def _exosystem(shared: NetworkCache, channels: dict) -> Exosystem:
    """The inputs' exosystem of `channels` (waveforms, or constant levels: a diode's drop), shared
    by the Models of one cache whose channels are the same waveform objects and the same
    levels (a sweep over element values); the last EXOSYSTEMS are kept."""
    cache = shared.exosystems
    for held, exo in cache:
        if held.keys() == channels.keys() and all(
                (v is held[c]) if isinstance(v, Waveform) else
                (not isinstance(held[c], Waveform) and float(v) == float(held[c])) for c, v in channels.items()):
            return exo
    exo = Exosystem({c: v if isinstance(v, Waveform) else constant_waveform(v) for c, v in channels.items()})
    cache.insert(0, (dict(channels), exo))
    del cache[shared.EXOSYSTEMS:]
    return exo


ROUNDING = 64 * np.finfo(float).eps     # a value within this of its terms is rounding


def _snap(value, terms):
    """`value` with every component at most ROUNDING times its `terms` set to zero: a jump's
    result below the rounding of the sums that give it is not known, even in sign (a start from
    rest whose impulses come out as 1e-44 N s must not pick the jump mode by their signs)."""
    return np.where(np.abs(value) <= ROUNDING * terms, 0.0, value)


def _value(e, values: Mapping) -> float:
    """The number of a sympy expression at `values` {symbol: number}: a number, a symbol and
    minus a symbol directly (exact, as the substitution gives them), else by substitution."""
    if e.is_Number:
        return float(e)
    if e.is_Symbol:
        return float(values[e])
    if e.is_Mul and len(e.args) == 2 and e.args[0] == -1 and e.args[1].is_Symbol:
        return -float(values[e.args[1]])
    return float(e.xreplace({s: values[s] for s in e.free_symbols}))


class Model:
    """Compiled network: element values bound, modes reduced lazily. What does not depend on
    the values is shared through `cache` (core.cache.NetworkCache; default the network's own)."""

    def __init__(self, network: Network, overrides: Mapping[str, float] | None = None,
                 cache: NetworkCache | None = None):
        from ..symbolic.structure import Structure       # symbolic imports here: a model rebuilt from
        network = as_network(network)                  # the disk cache (sim.frozen_model) needs none
        self.network = network
        self.cache: NetworkCache = network.cache if cache is None else cache
        self.env = network.environment(overrides)
        self.structure = st = Structure(network, self.env)       # flattened, values validated
        self.values = st.require_values()
        st.check_domains()
        self.elements: list[Element] = st.elements
        self.numeric_params, self.element_of, self.macro_members = st.numeric_params, st.element_of, st.macro_members
        self.nodes, self.node_index = st.nodes, st.node_index
        self.switches, self.switch_index = st.switches, st.switch_index
        self.exo = _exosystem(self.cache, _input_channels(self.elements, self.numeric_params))
        self._systems: dict[ModeKey, ModeSystem] = {}
        self._augmented: dict[ModeKey, AugmentedMode] = {}
        self._coef_cache: dict[sp.Expr, float] = {}
        self._failed: dict[ModeKey, TopologyError] = {}     # modes the network cannot take
        self._flux_systems: dict[ModeKey, tuple | None] = {}
        self._jump_systems: dict[ModeKey, JumpSystem] = {}
        self.logic = None          # sim.switching.SwitchingLogic, made once by switching_logic()
        self.carries: dict[ModeKey, object] = {}     # sim.mode_selection._Carry per mode
        self.topology: tuple = ()  # the structural key of the topology checks and switch clusters
        self.check()

    # --- modes -------------------------------------------------------------------------------
    def mode_key(self, mode: Mapping[str, str] | None) -> ModeKey:
        """Canonical key of a mode; switches not named take their first state."""
        if mode is not None and len(mode) == len(self.switches):
            key = tuple(sorted(mode.items()))
            if key in self._augmented or key in self._systems:
                return key                     # a mode already built: names and states are valid
        return self.structure.mode_key(mode)

    def branches(self, key: ModeKey) -> tuple[list[Branch], list]:
        return self.structure.branches(key)

    def check(self) -> None:
        """Topology checks with every switch closed, remembered per topology in the cache, so
        that a sweep over values checks once."""
        self.topology = self.structure.check_topology(self.cache)
        if not self.switches:
            self.system(self.mode_key(None))    # loops closed through transformers show in the reduction

    def system(self, key: ModeKey) -> ModeSystem:
        """The reduced system of a mode; a mode the network cannot take raises its
        TopologyError, remembered so that it is reduced only once."""
        if key not in self._systems:
            failed = self._failed
            if key in failed:
                raise failed[key]
            br, cp = self.branches(key)
            from ..symbolic.reduction import mode_system
            try:
                self._systems[key] = mode_system(self.cache, br, cp, dict(key), self.nodes)
            except TopologyError as exc:
                failed[key] = exc
                raise
        return self._systems[key]

    def augmented(self, key: ModeKey) -> "AugmentedMode":
        if key not in self._augmented:
            num = self.numeric(key)
            self._augmented[key] = AugmentedMode(self, num)
        return self._augmented[key]

    def numeric(self, key: ModeKey) -> NumericMode:
        """Mode `key` with this model's values bound and solved (cached in the network's cache)."""
        return numeric_mode(self.system(key), self.values, self.cache.numeric_modes)

    def coef(self, expr) -> float:
        """Numeric value of a branch coefficient expression."""
        if expr not in self._coef_cache:
            from ..core.expressions import as_sympy
            self._coef_cache[expr] = _value(as_sympy(expr), self.values)
        return self._coef_cache[expr]

    # --- consistent (impulsive) start ----------------------------------------------------------
    def consistent_state(self, key: ModeKey, stores: Mapping[str, float], xi: np.ndarray) -> np.ndarray:
        """States of mode `key` after the jump a real network makes from store values `stores`
        (across of across-stores, flow of flow-stores; missing = 0): impulses pass only through
        across stores, across sources and transformers, and balance at every node."""
        return self.consistent_jump(key, stores, xi)[0]

    def consistent_jump(self, key: ModeKey, stores: Mapping[str, float], xi: np.ndarray,
                        across: Mapping[str, float] | None = None
                        ) -> tuple[np.ndarray, dict[str, float], np.ndarray]:
        """(states after the jump, impulse [N s, N m s, C] through every across source, node
        potentials after it): the least-squares (minimum-norm) solution of the impulse balance
        of ``_jump_system``; `across` {across source: its across after the jump} replaces those
        sources' laws (Newton's law at an impact: a contact's u+ = -e u-)."""
        jump = self._jump_system(key)
        rhs = np.zeros(jump.size)
        for i, name, c in jump.store_terms:
            rhs[i] = c * stores.get(name, 0.0)
        for i, row in jump.source_terms:
            rhs[i] = float(row @ xi)
        for name, value in (across or {}).items():
            rhs[jump.across_rows[name]] = value
        sol = jump.solve @ rhs if jump.size else np.zeros(len(self.nodes))
        for _ in range(2 if jump.size else 0):   # refined: every component to rounding, however far
            sol = sol + jump.solve @ (rhs - jump.A @ sol)     # apart their sizes (a lead screw's n^2)
        if jump.size:                             # below the rounding of its terms: zero
            sol = _snap(sol, np.abs(jump.solve) @ np.abs(rhs))
        x = np.array([float(_snap(r @ sol, np.abs(r) @ np.abs(sol))) if name is None
                      else stores.get(name, 0.0) for r, name in jump.states])
        x = self._flux_jump(key, x, stores, xi)
        return x, {name: float(sol[c]) for name, c in jump.impulses} if jump.size else {}, sol[:len(self.nodes)]

    def _flux_jump(self, key: ModeKey, x: np.ndarray, stores: Mapping[str, float], xi: np.ndarray) -> np.ndarray:
        """States x with the flow-store states after the across impulses of the jump
        (``flux_balance``) where the values `stores` break a dependency of mode `key` (a coil in
        series with another, a spring with a force source) beyond 1e-9 of its terms; else x."""
        flux = self._flux_system(key)
        if flux is None:
            return x
        balance, rows, dependent, positions, order = flux
        z = np.concatenate([x, np.zeros(len(self.nodes)), xi])
        before = np.array([stores.get(b.name, 0.0) for b in balance.stores])
        residual = before[dependent] - rows @ z
        if np.all(np.abs(residual) <= 1e-9 * (np.abs(before[dependent]) + np.abs(rows) @ np.abs(z)) + 1e-300):
            return x
        z[positions] = 0.0
        y = balance.after(before, z)
        if y is None:                     # no values obey every law: the stores stay as given
            return x
        x = x.copy()
        x[positions] = y[order]
        return x

    def _flux_system(self, key: ModeKey):
        """(FluxBalance, the dependent flow stores' rows over z, their indices, the flow states'
        positions in x, their indices among the flow stores) of mode `key`, or None where the
        mode makes no flow store dependent (cached)."""
        cache = self._flux_systems
        if key not in cache:
            sysm, aug = self.system(key), self.augmented(key)
            stores = [b for b in sysm.branches if stored(b) == "flow"]
            index = {b.name: i for i, b in enumerate(stores)}
            flow_states = [(j, index[b.name]) for j, b in enumerate(sysm.states) if b.name in index]
            positions = np.array([j for j, _ in flow_states], dtype=int)
            order = np.array([f for _, f in flow_states], dtype=int)
            dependent, rows = [], []
            for f, b in enumerate(stores):
                row = aug.output(f"{b.name}.flow")
                if b.name in {sysm.states[j].name for j in positions} or np.isnan(row).any():
                    continue
                over = np.zeros(len(stores))
                over[order] = row[positions]
                rest = row.copy()
                rest[positions] = 0.0
                dependent.append((f, over, rest))
                rows.append(row)
            cache[key] = None if not dependent else (
                flux_balance(sysm, self.node_index, self.coef, dependent), np.array(rows),
                np.array([f for f, _, _ in dependent], dtype=int), positions, order)
        return cache[key]

    def _jump_system(self, key: ModeKey) -> JumpSystem:
        """The impulse balance of mode `key` at a jump (sim.jump_system), with A's pseudo-inverse
        (lstsq's minimum-norm solution, its cutoff): built once per mode from its mode system's
        template (``NetworkCache.jump_templates``), which the Models of a sweep share."""
        cache = self._jump_systems
        if key not in cache:
            sysm = self.system(key)
            templates = self.cache.jump_templates
            if sysm not in templates:
                templates[sysm] = jump_template(sysm, self.nodes, self.node_index)
            cache[key] = jump_system(templates[sysm], self.coef, self.exo)
        return cache[key]

    def store_values(self, key: ModeKey, z: np.ndarray) -> dict[str, float]:
        """Across of every across store, flow of every flow store, in mode `key` at z."""
        names, rows = self.augmented(key).store_rows
        return dict(zip(names, (rows @ z).tolist()))

    def default_branches(self, element: Element) -> list[Branch]:
        """An element's branches with every switch in its first state."""
        return self.structure.element_branches(element)[0]

    @cached_property
    def store_branches(self) -> dict[str, list[Branch]]:
        """Element -> its energy-store branches; a switch's are those of any of its states (a
        contact spring), absent, with value 0, from the modes of its other states."""
        out = {}
        for el in self.elements:
            states = el.modes() if el.switching else (None,)
            found = {b.name: b for s in states for b in el.branches(s, self.numeric_params[el.name])[0] if stored(b)}
            if found:
                out[el.name] = list(found.values())
        return out

    @cached_property
    def store_names(self) -> list[str]:
        """Every energy-store branch, in a fixed order (the order of ``store_branches``)."""
        return [b.name for bs in self.store_branches.values() for b in bs]

    def stored_energy(self, stores: Mapping[str, float]) -> float:
        """Total energy [J] of store values (across of across stores, flow of flow stores)."""
        return sum(0.5 * self.coef(b.coef) * stores.get(b.name, 0.0) ** 2
                   for bs in self.store_branches.values() for b in bs)


class AugmentedMode:
    """dz/dt = M z for one mode; linear output rows and quadratic power forms over z."""

    def __init__(self, model: Model, num: NumericMode):
        self.model, self.num, self.system = model, num, num.system
        n, N, m = self.system.n_states, len(model.nodes), model.exo.size
        self.n, self.N, self.m = n, N, m
        self.dim = n + N + m
        self.xs, self.qs, self.xis = slice(0, n), slice(n, n + N), slice(n + N, n + N + m)
        M = np.zeros((self.dim, self.dim))
        rows = np.array([num.row(("d", i)) for i in range(n)] + [num.node_row(node) for node in model.nodes])
        if rows.size:
            lifted, floating = self.lift_checked(rows)
            floating[:n] = False                               # a state's rate is never floating
            M[:n + N] = np.where(floating[:, None], 0.0, lifted)
        M[self.xis, self.xis] = model.exo.S
        self.M = M
        self._out: dict[str, np.ndarray] = {}
        self._terms: dict[str, np.ndarray] = {}          # ``output_terms``
        self._power_forms: dict[str, np.ndarray] = {}    # ``power_form``
        self.window_rows: dict[str, object] = {}        # sim.trajectory's per-mode window rows

    def lift(self, row: np.ndarray) -> tuple[np.ndarray, bool]:
        """Row over the mode's knowns -> row over z; True if it depends on a floating potential."""
        if np.isnan(row).any():
            return np.zeros(self.dim), True
        out, c = self.lift_floating(row)
        return out, bool((np.abs(c) > 1e-12).any())

    def lift_checked(self, R: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Rows over the mode's knowns -> (rows over z, mask of the rows that are undefined:
        NaN (a node only open switches touch) or dependent on a floating potential); an
        undefined row lifts to zeros where it was NaN."""
        bad = np.isnan(R).any(axis=1)
        out, c = self.lift_rows(np.where(bad[:, None], 0.0, R))
        return out, bad | (np.abs(c) > 1e-12).any(axis=1)

    def lift_floating(self, row: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Row over knowns -> (row over z, coefficients of the floating-group potentials)."""
        out, c = self.lift_rows(row[None, :])
        return out[0], c[0]

    def lift_rows(self, R: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Rows over the mode's knowns (states, input derivatives, floating-group potentials)
        -> (the rows over z, their coefficients of the floating-group potentials)."""
        to_z, to_group = self._lift_maps
        return R @ to_z, R @ to_group

    @cached_property
    def _lift_maps(self) -> tuple[np.ndarray, np.ndarray]:
        labels = self.system.known_labels
        to_z = np.zeros((len(labels), self.dim))
        to_group = np.zeros((len(labels), len(self.system.groups)))
        for k, lab in enumerate(labels):
            if lab[0] == "x":
                to_z[k, lab[1]] = 1.0
            elif lab[0] == "w":
                to_z[k, self.xis] = self.model.exo.row(lab[1], lab[2])
            else:
                to_group[k, lab[1]] = 1.0
        return to_z, to_group

    @cached_property
    def store_rows(self) -> tuple[list[str], np.ndarray]:
        """(store branch names, their rows over z: across of across stores, flow of flow stores)."""
        names, rows = [], []
        for b in self.system.branches:
            if stored(b):
                names.append(b.name)
                rows.append(self.output(store_quantity(b)))
        return names, (np.array(rows) if rows else np.zeros((0, self.dim)))

    @cached_property
    def model_store_rows(self) -> np.ndarray:
        """Rows over z of every store of the model, in ``Model.store_names`` order, and a zero
        row (for a store absent from a mode's state)."""
        names, rows = self.store_rows
        at = {n: i for i, n in enumerate(names)}
        out = np.zeros((len(self.model.store_names) + 1, self.dim))
        for j, n in enumerate(self.model.store_names):
            if n in at:
                out[j] = rows[at[n]]
        return out

    def lift_terms(self, row: np.ndarray) -> np.ndarray:
        """Magnitudes of the terms a lifted row sums, over z: |row| lifted with |input rows|, so
        that inputs merging into one exosystem state (several diodes' drops) keep their size."""
        out = np.zeros(self.dim)
        for lab, v in zip(self.system.known_labels, row):
            if v == 0 or np.isnan(v):
                continue
            if lab[0] == "x":
                out[lab[1]] += abs(v)
            elif lab[0] == "w":
                out[self.xis] += abs(v) * np.abs(self.model.exo.row(lab[1], lab[2]))
        return out

    def output_terms(self, name: str) -> np.ndarray:
        """Term magnitudes (``lift_terms``) of a quantity named as for ``output``."""
        cache = self._terms
        if name not in cache:
            if ("e", name) in self.system.unknown_index:
                row = self.num.row(("e", name))
            else:
                row = self.num.quantity_row(name)
            cache[name] = np.zeros(self.dim) if row is None else self.lift_terms(np.abs(row))
        return cache[name]

    def node_potential(self, node: str) -> tuple[np.ndarray, np.ndarray]:
        """Potential of a node as (row over z, floating-potential coefficients)."""
        if node == GROUND:
            return np.zeros(self.dim), np.zeros(len(self.system.groups))
        if ("e", node) not in self.system.unknown_index:      # a node only open switches touch
            raise KeyError(node)
        return self.lift_floating(self.num.row(("e", node)))

    @cached_property
    def eigenvalues(self) -> np.ndarray:
        """Eigenvalues of M (the mode's dynamics, the inputs' frequencies and integrators)."""
        return self.propagator.eigenvalues if self.dim else np.zeros(0)

    @cached_property
    def grid_ladder(self) -> tuple[float, float]:
        """(largest |lambda| [1/s], 1e-9 if 0; least Re lambda [1/s]) of the eigenvalues (not
        empty): the ladder of ``event_location.grid_step``."""
        lam = self.eigenvalues
        return float(np.abs(lam).max()) or 1e-9, float(lam.real.min())

    def output(self, name: str) -> np.ndarray:
        """Row over z of a quantity: NODE, NODE.x, BRANCH.flow, BRANCH.across (NaN if floating)."""
        if name not in self._out:
            q = resolve_quantity(name, self.model.node_index, whats=NODE_WHATS)
            if q is not None and q.what == "x":
                r = np.zeros(self.dim)
                r[self.n + self.model.node_index[q.subject]] = 1.0
                if self.lift(self.num.node_row(q.subject))[1]:
                    r[:] = np.nan
            else:
                row = self.num.quantity_row(name)
                if row is None:
                    raise KeyError(name)
                r, floating = self.lift(row)
                if floating:
                    r = np.full(self.dim, np.nan)
            self._out[name] = r
        return self._out[name]

    def power_form(self, branch: Branch) -> np.ndarray:
        """Symmetric Q with p = z^T Q z for one branch (zero for a branch of an open switch);
        computed once per mode and branch."""
        forms = self._power_forms
        if branch.name not in forms:
            f = np.nan_to_num(self.output(f"{branch.name}.flow"))
            u = np.nan_to_num(self.output(f"{branch.name}.across"))
            forms[branch.name] = 0.5 * (np.outer(f, u) + np.outer(u, f))
        return forms[branch.name]

    @cached_property
    def propagator(self) -> Propagator:
        """Exact propagation of this mode, the inputs' sines split off (sim.propagator); shared
        by the Models of one network whose mode matrix is the same to the bit (a sweep over
        values this mode's dynamics does not involve: a generator locked to a velocity source
        has no state left), with its step exponentials. The last NetworkCache.PROPAGATORS are kept."""
        exo = self.model.exo
        cache = self.model.cache.propagators
        key = (self.M.shape, self.M.tobytes(), exo.omegas.tobytes(), self.xis.start)
        if key not in cache:
            if len(cache) >= self.model.cache.PROPAGATORS:
                cache.pop(next(iter(cache)))
            cache[key] = Propagator(self.M, self.xis.start + np.arange(2 * exo.omegas.size), exo.omegas)
        return cache[key]

    def rate(self, z: np.ndarray) -> np.ndarray:
        """dz/dt = M z without the dense product: the rows of the states and node displacements
        over z, then the exosystem's own O(K) rate (M's input block is S, nothing else)."""
        out = np.empty(self.dim)
        split = self.n + self.N
        out[:split] = self.M[:split] @ z
        out[split:] = self.model.exo.rate(z[split:])
        return out

    def phi(self, h: float) -> np.ndarray:
        """The transition matrix expm(M h)."""
        return self.propagator.phi(h)

    def propagate(self, h: float, z: np.ndarray) -> np.ndarray:
        """z(h) = expm(M h) z."""
        return self.propagator.propagate(h, z)

    def steps(self, h: float, k: int, z: np.ndarray) -> np.ndarray:
        """z at h, 2h, ..., kh, shape (k, dim)."""
        return self.propagator.steps(h, k, z)
