"""Mode selection at an event: a linear complementarity problem solved by principal pivoting.

Each switch at its boundary is a complementary pair: the flow of a closed one-way switch (a
diode's current, a clutch's torque) or the gap of an open one must be >= 0, and one of the two
is zero. Seen from the switches, a linear network makes the other variable of each pair an
affine function of the chosen ones; where that function is degenerate at the value level (a
capacitor across a diode, an inductor in series with it) the decision moves to the first
derivative that is not zero (the lexicographic order of g, g', g'', ...). Murty's least-index
principal pivoting solves this LCP: start from every boundary switch open, evaluate the mode,
and flip the switch of least index whose complementary variable is lexicographically negative,
until none is. For the passive networks of this field the LCP matrix is a P-matrix on the
clusters that matter and the pivoting ends after a few flips; its cost is polynomial in the
number of switches. Clusters that do not interact (``interaction``) are solved one by one.

Every zero test is judged against the terms that cancel in it: a guard derivative G M^k z
against |G| |M|^k |z| (its terms) plus the event-time tolerance times the next derivative
(the root is only known to within that time), and a store that a candidate mode makes
dependent against the terms of its dependency (the other stores and the sources in the loop
or cut-set) plus the time tolerance times its rate; both also against the rounding the
propagation to the event left in each state (``propagation_rounding``: ROUNDING times the terms
that propagation summed into it, the core's free response and the sines' forced response).
Rounding can never read as an impact or as a reversal.
"""
from __future__ import annotations

import itertools
from dataclasses import dataclass, field
from typing import Callable, Mapping

import numpy as np

from ..core.laws import store_quantity, stored
from ..core.errors import TopologyError
from .model import ROUNDING, AugmentedMode, Model, ModeKey

LEX_ORDER = 8          # derivatives looked at when a guard value is zero
ZERO = 1e-9            # relative size, against the terms that cancel, under which a value is zero
TIME_TOL = 1e-12       # relative event-time uncertainty (events are located to 1e-13 max(1, t))


def time_tolerance(t: float) -> float:
    """Uncertainty [s] of an event instant t."""
    return TIME_TOL * max(1.0, abs(t))


class LexicographicRows:
    """Lexicographic signs of guard rows G for fixed M: per row, the sign (+1, -1) of the first
    of g, g', ..., g^(levels-1) that is not zero, or 0 if all are. g^(k) = G M^k z counts as
    zero within ZERO T |M|^k |z| (its terms; T = `terms`, default |G|) + dt |g^(k+1)| (the
    event instant is known within dt). The rows G M^k and T |M|^k are stacked once, so each
    evaluation is two products."""

    def __init__(self, M: np.ndarray, G: np.ndarray, levels: int = LEX_ORDER, terms: np.ndarray | None = None):
        self.rows, self.levels = G.shape[0], levels
        absM = np.abs(M)
        value, size = [G], [np.abs(G) if terms is None else terms]
        for _ in range(levels):                   # one level ahead: g^(k+1) sets the time tolerance
            value.append(value[-1] @ M)
            size.append(size[-1] @ absM)
        self.value = np.concatenate(value)        # ((levels + 1) rows, dim)
        self.size = np.concatenate(size[:-1])

    def signs(self, z: np.ndarray, dt: float, noise: np.ndarray | None = None) -> list[float]:
        """The signs at state z, the instant known within dt and each component of z within
        `noise` (its rounding, ``propagation_rounding``); a row's scalars are walked in Python:
        there are a few rows, and most are decided at the first level."""
        r = self.rows
        vals = (self.value @ z).tolist()
        mags = ZERO * (self.size @ np.abs(z))
        if noise is not None:
            mags = mags + self.size @ noise
        mags = mags.tolist()
        out = [0.0] * r
        for i in range(r):
            for k in range(i, self.levels * r, r):
                v = vals[k]
                if abs(v) > mags[k] + dt * abs(vals[k + r]) + 1e-300:
                    out[i] = 1.0 if v > 0 else -1.0
                    break
        return out


@dataclass
class Candidate:
    """A mode tried at an event: its state (stores carried over) and what is wrong with it."""
    key: ModeKey
    z: np.ndarray | None
    violated: list[tuple[str, int | None]] = field(default_factory=list)   # (switch, guard)
    impacts: list[str] = field(default_factory=list)                        # stores forced to jump
    switches: frozenset = frozenset()        # the switches whose guards were checked
    stores_of: frozenset | None = None       # the stores whose jumps were checked (None: all)

    @property
    def consistent(self) -> bool:
        return self.z is not None and not self.violated and not self.impacts


@dataclass
class Before:
    """The network just before the event: its store values and their rates (arrays over
    ``Model.store_names`` and a trailing 0 that stands for an absent store), the node
    displacements and the exosystem state, the instant, and where the state was propagated to
    the event, the rounding that left in each of them (`noise`: over the stores with their
    trailing 0, then q, then xi; None: exact, a state given or made by a jump)."""
    stores: np.ndarray
    rates: np.ndarray
    q: np.ndarray
    xi: np.ndarray
    t: float
    noise: np.ndarray | None = None

    @classmethod
    def of(cls, model: Model, stores: Mapping[str, float], rates: Mapping[str, float] | None,
           q: np.ndarray, xi: np.ndarray, t: float) -> "Before":
        """From store values (and rates) by branch name; missing ones are 0."""
        names = model.store_names
        rates = rates or {}
        return cls(np.array([stores.get(n, 0.0) for n in names] + [0.0], dtype=float),
                   np.array([rates.get(n, 0.0) for n in names] + [0.0], dtype=float), q, xi, t)


@dataclass
class _Carry:
    """Per mode: where its states come from among the stores, and the rows of the stores it
    makes dependent (their value over z, the magnitudes of its terms)."""
    source: np.ndarray        # index into Model.store_names (or Before's trailing zero) per state
    dependent: np.ndarray     # indices into Model.store_names of dependent stores
    names: list[str]
    rows: np.ndarray          # (dependent, dim)
    terms: np.ndarray         # (dependent, dim)
    rest: np.ndarray | None = None          # states a contact's displacements fix (LinearLaw.rest)
    rest_q: np.ndarray | None = None        # (rested, nodes): their value over q ...
    rest_c: np.ndarray | None = None        # ... plus this constant


def _rests(model: Model, key: ModeKey, states) -> tuple:
    """(positions in x, rows over q, constants) of the states of mode `key` whose values the
    displacements fix: a contact spring's (x_a - x_b - L) / coef (``Switch.rests``)."""
    mode, pos, rows, const = dict(key), [], [], []
    fixed: dict[str, tuple] = {}
    for name in mode:
        el = model.element_of[name]
        for branch, (scale, level) in el.rests(mode[name], model.numeric_params[name]).items():
            fixed[branch] = (el.nodes, scale, level)
    for j, b in enumerate(states):
        if b.name in fixed:
            nodes, scale, level = fixed[b.name]
            row = np.zeros(len(model.nodes))
            for node, sign in zip(nodes[:2], (1.0, -1.0)):
                if node in model.node_index:
                    row[model.node_index[node]] += sign * scale
            pos.append(j)
            rows.append(row)
            const.append(-scale * level)
    return np.array(pos, dtype=int), np.array(rows).reshape(len(pos), len(model.nodes)), np.array(const)


def rested(model: Model, key: ModeKey) -> set[str]:
    """The stores of mode `key` that the displacements fix (not carried: never a jump)."""
    carry = _carry(model, key)
    states = model.augmented(key).system.states
    return {states[j].name for j in carry.rest.tolist()}


def with_rests(model: Model, key: ModeKey, z: np.ndarray) -> np.ndarray:
    """z with the states that the displacements fix in mode `key` set from z's q part."""
    carry = _carry(model, key)
    if carry.rest.size:
        aug = model.augmented(key)
        z = z.copy()
        z[carry.rest] = carry.rest_q @ z[aug.qs] + carry.rest_c
    return z


def _carry(model: Model, key: ModeKey) -> _Carry:
    cache = model.carries
    if key not in cache:
        aug = model.augmented(key)
        index = {n: i for i, n in enumerate(model.store_names)}
        zero = len(model.store_names)
        source = np.array([index.get(b.name, zero) for b in aug.system.states], dtype=int)
        independent = {b.name for b in aug.system.states}
        dep, names, rows, terms = [], [], [], []
        for b in aug.system.branches:
            if not stored(b) or b.name in independent:
                continue
            quantity = store_quantity(b)
            row = aug.output(quantity)
            if np.isnan(row).any():
                continue
            dep.append(index.get(b.name, zero))
            names.append(b.name)
            rows.append(row)
            terms.append(aug.output_terms(quantity))
        shape = (0, aug.dim)
        cache[key] = _Carry(source, np.array(dep, dtype=int), names,
                            np.array(rows) if rows else np.zeros(shape),
                            np.array(terms) if terms else np.zeros(shape),
                            *_rests(model, key, aug.system.states))
    return cache[key]


def propagation_rounding(aug: AugmentedMode, z: np.ndarray) -> np.ndarray:
    """Per component of z, a state that ``Propagator.propagate`` reached in mode `aug`, the
    rounding that left in it: ROUNDING times the terms it summed into the component, the core's
    free response w = z_c - Y xi and the forced response Y xi of the split sines (|w| + |Y| |xi|),
    and the component itself (all there is to go on where no sine is split off). Just after a
    start a generator on a road is the difference of the two (0.17 rad/s each): known to 1e-17."""
    p = aug.propagator
    noise = ROUNDING * np.abs(z)
    if p.split and p.Y.size:
        xi = z[p.si]
        w = z[p.ci] - p.Y @ xi
        noise[p.ci] += ROUNDING * (np.abs(w) + np.abs(p.Y) @ np.abs(xi))
    return noise


def _carried_noise(model: Model, key: ModeKey, before: Before) -> np.ndarray | None:
    """The rounding `before.noise` as it falls on the state of mode `key` (None if exact)."""
    if before.noise is None:
        return None
    carry = _carry(model, key)
    n = len(model.store_names) + 1
    noise = np.concatenate([before.noise[:n][carry.source], before.noise[n:]])
    if carry.rest.size:
        aug = model.augmented(key)
        noise[carry.rest] = np.abs(carry.rest_q) @ noise[aug.qs]
    return noise


def carried_state(model: Model, key: ModeKey, before: Before, stores_of: set[str] | None = None
                  ) -> tuple[np.ndarray, list[str]]:
    """State of mode `key` with every independent store carried over unchanged, and the
    dependent stores (of `stores_of`, default all) that this mode would force to jump: a store
    whose dependency (loop or cut-set) does not hold for the values before, beyond the terms
    of that dependency, the time tolerance times its rate (the rates before, of the store
    and of what the dependency sums, and in this mode) and the rounding of the values before."""
    aug = model.augmented(key)
    carry = _carry(model, key)
    values, rates = before.stores, before.rates
    z = np.concatenate([values[carry.source], before.q, before.xi])
    if carry.rest.size:                   # a contact spring: from the displacements, not carried
        z[carry.rest] = carry.rest_q @ before.q + carry.rest_c
    if not carry.names:
        return z, []
    absz = np.abs(z)
    dt = time_tolerance(before.t)
    old = values[carry.dependent]
    residual = old - carry.rows @ z
    xs, xis = aug.xs, aug.xis
    drift = np.abs(carry.rows[:, xs] @ rates[carry.source] + carry.rows[:, xis] @ model.exo.rate(before.xi))
    tol = ZERO * (np.abs(old) + carry.terms @ absz) + \
        dt * (np.abs(rates[carry.dependent]) + np.abs(carry.rows @ aug.rate(z)) + drift) + 1e-300
    noise = _carried_noise(model, key, before)
    if noise is not None:
        tol = tol + before.noise[carry.dependent] + np.abs(carry.rows) @ noise
    bad = np.abs(residual) > tol
    return z, [n for n, b in zip(carry.names, bad) if b and (stores_of is None or n in stores_of)]


class Selector:
    """Evaluates candidate modes for the switching logic and pivots to a consistent one."""

    def __init__(self, model: Model, guards: Callable[[ModeKey], "object"]):
        self.model = model
        self.guards = guards                 # key -> GuardSet (rows, owners, guard numbers)
        self.singular: str | None = None     # why the last mode the network cannot take failed
        self.implicated: list[str] = []      # switches found violated during the last pivoting
        self._rows: dict = {}                # (mode, switches) -> the guard rows they own

    def evaluate(self, key: ModeKey, before: Before, switches: set[str], stores_of: set[str] | None
                 ) -> Candidate:
        """Candidate `key`: stores carried over; the guards of `switches` tested
        lexicographically; jumps of the stores in `stores_of` (None: all) flagged."""
        try:
            aug = self.model.augmented(key)
        except TopologyError as exc:          # a mode the network cannot take (loop of sources)
            self.singular = exc.message
            return Candidate(key, None, [(n, None) for n in sorted(switches, key=self._order)])
        z, jumps = carried_state(self.model, key, before, stores_of)
        violated = self.violations(aug, key, z, switches, before.t, _carried_noise(self.model, key, before))
        return Candidate(key, z, violated, jumps, frozenset(switches),
                         None if stores_of is None else frozenset(stores_of))

    def violations(self, aug: AugmentedMode, key: ModeKey, z: np.ndarray, switches: set[str],
                   t: float, noise: np.ndarray | None = None) -> list[tuple[str, int | None]]:
        """(switch, guard number) of every guard of `switches` lexicographically negative at z
        (each component known within `noise`, default exactly)."""
        gs = self.guards(key)
        cache_key = (key, frozenset(switches))
        sel = self._rows.get(cache_key)
        if sel is None:
            rows = [i for i, o in enumerate(gs.owners) if o & switches]
            sel = self._rows[cache_key] = (rows, LexicographicRows(aug.M, gs.G[rows], terms=gs.terms[rows]))
        rows, lex = sel
        if not rows:
            return []
        signs = lex.signs(z, time_tolerance(t), noise)
        out = []
        for i, s in zip(rows, signs):
            if s < 0:
                owners = sorted(gs.owners[i] & switches, key=self._order)
                out.append((owners[0], gs.numbers[i] if len(gs.owners[i]) == 1 else None))
        return out

    def _order(self, name: str) -> int:
        return self.model.switch_index[name]

    def pivot(self, base: Mapping[str, str], free: list[str], before: Before, stores_of: set[str] | None,
              start: Mapping[str, str] | None = None, max_flips: int | None = None) -> Candidate | None:
        """Murty's least-index principal pivoting over the switches `free` (the others keep
        their state in `base`): start from `start` (default: each at its rest state), flip the
        least-index switch whose complementary variable is negative, until none is. None if it
        cycles or runs past `max_flips` (default 4 n + 8)."""
        state = dict(base)
        for n in free:
            state[n] = (start or {}).get(n, self.model.element_of[n].rest_state())
        free_set = set(free)
        seen: set[ModeKey] = set()
        self.implicated = []
        limit = max_flips if max_flips is not None else 4 * len(free) + 8
        for _ in range(limit + 1):
            key = self.model.mode_key(state)
            if key in seen:
                return None
            seen.add(key)
            cand = self.evaluate(key, before, free_set, stores_of)
            if cand.consistent:
                return cand
            self.implicated += [n for n, _ in cand.violated if n not in self.implicated]
            if cand.violated:
                name, guard = min(cand.violated, key=lambda v: self._order(v[0]))
            else:                               # a jump: reopen the latest-closed free switch
                closed = [n for n in free if state[n] != self.model.element_of[n].rest_state()]
                if not closed:
                    return cand
                name, guard = max(closed, key=self._order), None
                state[name] = self.model.element_of[name].rest_state()
                continue
            state[name] = self.model.element_of[name].pivot(state[name], guard)
        return None

    def enumerate(self, base: Mapping[str, str], free: list[str], before: Before,
                  stores_of: set[str] | None) -> list[Candidate]:
        """Every consistent assignment of `free` (test oracle: exponential in len(free))."""
        out = []
        states = [self.model.element_of[n].modes() for n in free]
        for combo in itertools.product(*states):
            state = dict(base)
            state.update(zip(free, combo))
            cand = self.evaluate(self.model.mode_key(state), before, set(free), stores_of)
            if cand.consistent:
                out.append(cand)
        return out
