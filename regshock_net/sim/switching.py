"""Mode logic of switching elements (one-way clutches, diodes, Coulomb friction).

Guards are linear in the augmented state z (g = G z >= 0 keeps a mode); the first crossing
along a mode is found by ``event_location`` on the exact solution. The next mode is the
solution of the mode-selection LCP (``mode_selection``), cluster by cluster of interacting
switches (``interaction``). Potentials that float in a mode are eliminated from the guards
(Fourier-Motzkin), so a mode holds while some choice of them keeps every gap >= 0.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Mapping

import numpy as np

from ..core.elements import GROUND
from ..core.laws import energy_coefficient, stored
from ..core.errors import SimulationError, TopologyError
from .interaction import switch_clusters
from .event_location import EventLocator
from .flux_impulse import flow_store_jumps, switch_flux
from .impacts import ImpactLog, closing_contacts, impact
from .mode_selection import (ZERO, Before, Candidate, Selector, carried_state, propagation_rounding,
                             time_tolerance, with_rests)
from .model import Model, ModeKey

MAX_ENUMERATION = 4096   # the enumeration fallback (degenerate pivoting) stops here
CHATTER_EVENTS = 20      # this many switching instants within CHATTER_WINDOW max(1, t): Zeno
CHATTER_WINDOW = 1e-9


@dataclass
class GuardSet:
    """Rows G over z (g = G z >= 0 keeps the mode), the switches each row belongs to, and the
    row's guard number within its switch's guards (None for a combination of several)."""
    G: np.ndarray
    owners: list[frozenset]
    numbers: list[int | None]
    terms: np.ndarray          # |coefficients| of the terms that were summed into each entry of G


def switching_logic(model: Model) -> "SwitchingLogic":
    """The switching logic of `model`, built once and kept with it (guards cached per mode
    across runs, e.g. of a shooting)."""
    if model.logic is None:
        model.logic = SwitchingLogic(model)
    return model.logic


class SwitchingLogic:
    """Initial mode, event location and transitions for a model."""

    def __init__(self, model: Model, chatter_events: int = CHATTER_EVENTS, modal: bool = True):
        self.model = model
        self.switches = model.switches
        self.names = [sw.name for sw in model.switches]
        self.chatter_events = chatter_events
        self._guards: dict[ModeKey, GuardSet] = {}
        self.locator = EventLocator(modal)     # modal: locate events on the guards' modal form
        self.selector = Selector(model, self.guards)
        shared = model.cache.clusters    # structural: one per structure
        if model.topology not in shared:
            br, cp = model.branches(model.mode_key(None))
            shared[model.topology] = switch_clusters(br, cp, self.names)
        self.clusters = shared[model.topology]
        self.fallbacks = 0                     # pivotings that cycled (enumeration used instead)
        self._member_lists: dict[int, list[str]] = {}
        self._store_sets: dict[int, set[str]] = {}
        self._all_names, self._all_stores = frozenset(self.names), frozenset(model.store_names)
        self.rigid = any(sw.restitution(model.numeric_params[sw.name]) is not None for sw in model.switches)
        self.loop_plans: dict = {}             # the compiled loop's packed modes and transitions (``compiled_loop``)

    # --- guards --------------------------------------------------------------------------------
    def guards(self, key: ModeKey) -> GuardSet:
        if key not in self._guards:
            self._guards[key] = self._build_guards(key)
        return self._guards[key]

    def _build_guards(self, key: ModeKey) -> GuardSet:
        aug = self.model.augmented(key)
        mode = dict(key)
        one = np.zeros(aug.dim)
        one[aug.xis] = self.model.exo.one_row()
        groups = len(aug.system.groups)
        extra: dict[str, int] = {}                # nodes no branch touches: free potentials
        rows: list[tuple[np.ndarray, np.ndarray, frozenset]] = []

        def potential(node: str):
            try:
                r, c = aug.node_potential(node)
            except KeyError:
                extra.setdefault(node, groups + len(extra))
                r, c = np.zeros(aug.dim), np.zeros(0)
            return r, c, node

        for sw in self.switches:
            numeric = self.model.numeric_params[sw.name]
            for number, g in enumerate(sw.guards(mode[sw.name], numeric)):
                r = g.const * one
                terms = np.abs(r)
                c: dict[int, float] = {}
                if g.flow:                        # the element's total flow: the sum of its branches
                    mine = [b.name for b in aug.system.branches if b.element == sw.name]
                    fr = sum((aug.output(f"{n}.flow") for n in mine), np.zeros(aug.dim))
                    ft = sum((aug.output_terms(f"{n}.flow") for n in mine), np.zeros(aug.dim))
                    r = r + g.flow * fr
                    terms = terms + abs(g.flow) * np.maximum(np.abs(fr), ft)
                if g.gap:                         # displacement of the terminals since the start
                    for node, sign in ((sw.nodes[0], 1.0), (sw.nodes[1], -1.0)):
                        if node != GROUND:
                            r = r.copy()
                            r[aug.qs.start + self.model.node_index[node]] += g.gap * sign
                            terms = terms.copy()
                            terms[aug.qs.start + self.model.node_index[node]] += abs(g.gap)
                if g.across:
                    for node, sign in ((sw.nodes[0], 1.0), (sw.nodes[1], -1.0)):
                        pr, pc, nd = potential(node)
                        r = r + g.across * sign * pr
                        pt = aug.output_terms(node) if node != GROUND and nd not in extra else np.zeros(aug.dim)
                        terms = terms + abs(g.across) * np.maximum(np.abs(pr), pt)
                        for i, v in enumerate(pc):
                            c[i] = c.get(i, 0.0) + g.across * sign * v
                        if nd in extra:
                            c[extra[nd]] = c.get(extra[nd], 0.0) + g.across * sign
                rows.append((r, c, frozenset([sw.name]), number, terms))
        n_free = groups + len(extra)
        full = [(r, np.array([c.get(i, 0.0) for i in range(n_free)]), o, k, a) for r, c, o, k, a in rows]
        for i in range(n_free):
            full = _eliminate(full, i)
        if not full:
            return GuardSet(np.zeros((0, aug.dim)), [], [], np.zeros((0, aug.dim)))
        G = np.array([f[0] for f in full])
        terms = np.array([f[4] for f in full])
        G[_cancelled(G, terms)] = 0.0
        return GuardSet(G, [f[2] for f in full], [f[3] for f in full], terms)

    # --- mode selection ------------------------------------------------------------------------
    def _members(self, cluster: int) -> list[str]:
        if cluster not in self._member_lists:
            self._member_lists[cluster] = [n for n in self.names if self.clusters.of_switch[n] == cluster]
        return self._member_lists[cluster]

    def _stores_of(self, cluster: int) -> set[str]:
        if cluster not in self._store_sets:
            self._store_sets[cluster] = {b for b, c in self.clusters.of_store.items() if c == cluster}
        return self._store_sets[cluster]

    def _whole_check(self, cand: Candidate) -> bool:
        """True if `cand` was evaluated against every switch and every store."""
        return cand.switches >= self._all_names and (
            cand.stores_of is None or cand.stores_of >= self._all_stores)

    def _before(self, key: ModeKey, z: np.ndarray, t: float, propagated: bool = False) -> Before:
        """The state at an event in mode `key`, as mode selection needs it (`propagated`: z
        was propagated there, with the rounding ``propagation_rounding`` says)."""
        aug = self.model.augmented(key)
        rows = aug.model_store_rows
        noise = None
        if propagated:
            nz = propagation_rounding(aug, z)
            noise = np.concatenate([np.abs(rows) @ nz, nz[aug.qs], nz[aug.xis]])
        return Before(rows @ z, rows @ aug.rate(z), z[aug.qs], z[aug.xis], t, noise)

    def _select(self, state: dict[str, str], cluster: int, before: Before, start: Mapping[str, str]
                ) -> Candidate | None:
        """The consistent states of one cluster's switches (the others as in `state`)."""
        members = self._members(cluster)
        stores_of = self._stores_of(cluster)
        cand = self.selector.pivot(state, members, before, stores_of, start)
        if cand is not None and cand.consistent:
            return cand
        # degenerate: the pivoting cycled. Enumerate the switches it found violated (the others
        # as it started), then, if that is not enough, the whole cluster; take the simplest.
        self.fallbacks += 1
        rest = {n: self.model.element_of[n].rest_state() for n in members}
        base = {**state, **{n: start.get(n, rest[n]) for n in members}}
        implicated = [n for n in members if n in self.selector.implicated]
        for focus in (implicated, members):
            if not focus or np.prod([len(self.model.element_of[n].modes()) for n in focus]) > MAX_ENUMERATION:
                continue
            found = self.selector.enumerate(base, focus, before, stores_of)
            if found:
                found.sort(key=lambda c: (sum(dict(c.key)[n] != rest[n] for n in members),
                                          sum(dict(c.key)[n] != start.get(n, rest[n]) for n in members)))
                return found[0]
        return cand

    def _solve(self, current: Mapping[str, str], clusters, before: Before, start: Mapping[str, str],
               what: str) -> tuple[ModeKey, np.ndarray]:
        """Decide the given clusters one by one (they do not interact); check the result."""
        state = dict(current)
        cand = None
        for c in clusters:
            cand = self._select(state, c, before, start)
            if cand is None or not cand.consistent:
                raise self._refusal(cand, c, before, what)
            state.update({n: dict(cand.key)[n] for n in self._members(c)})
        key = self.model.mode_key(state)
        if len(clusters) == 1 and self._whole_check(cand):
            return cand.key, cand.z
        final = self.selector.evaluate(key, before, set(self.names), None)
        if not final.consistent:                # clusters were not independent after all
            joint = self.selector.pivot(current, self.names, before, None, start)
            if joint is None or not joint.consistent:
                raise self._refusal(joint or final, None, before, what)
            final = joint
        return final.key, final.z

    def _refusal(self, cand: Candidate | None, cluster: int | None, before: Before, what: str
                 ) -> SimulationError:
        names = self._members(cluster) if cluster is not None else self.names
        t = before.t
        if cand is not None and cand.impacts:
            sw = [n for n in names if dict(cand.key)[n] in self.model.element_of[n].conducting_states()]
            el = self.model.element_of[sw[-1]] if sw else None
            speeds = ""
            if el is not None:
                vals = [self._potential(cand.key, node, before) for node in el.nodes]
                speeds = f" while its terminals {el.nodes[0]} and {el.nodes[1]} are at " \
                         f"{vals[0]:.6g} and {vals[1]:.6g}"
            return SimulationError(f"impact at t = {t:.12g} s: closing '{el.name if el else '?'}'{speeds} "
                                   f"would make {', '.join(cand.impacts)} jump; the element does not "
                                   f"allow impacts", element=el.name if el else None)
        hint = "check the switch orientations and the initial values"
        if self.selector.singular and "loop" in self.selector.singular:
            hint = (f"closing them together makes {self.selector.singular.split(';')[0]}, whose "
                    f"circulating flow ideal switches leave undetermined (diodes commutating "
                    f"together, as in a bridge with a DC choke); give the diodes r_on > 0")
        return SimulationError(f"{what}: no consistent state of switches {', '.join(names)} at t = {t:.12g} s "
                               f"({hint})", element=names[0] if names else None)

    def _potential(self, key: ModeKey, node: str, before: Before) -> float:
        try:
            aug = self.model.augmented(key)
            z, _ = carried_state(self.model, key, before)
            return float(aug.output(node) @ z) if node != GROUND else 0.0
        except (KeyError, TopologyError):
            return float("nan")

    # --- the three hooks of the simulator ---------------------------------------------------------------
    def initial_mode(self, stores: Mapping[str, float], xi: np.ndarray) -> ModeKey:
        """The mode a run starts in (see ``start``)."""
        return self.start(stores, xi)[0]

    def start(self, stores: Mapping[str, float], xi: np.ndarray, continuing: ModeKey | None = None,
              q: np.ndarray | None = None, t: float = 0.0, cause: str = "the input's breakpoint"
              ) -> tuple[ModeKey, np.ndarray]:
        """Mode and augmented state at t = 0+. The network first makes its impulsive jump in
        the mode J whose closed switches carry forward impulses and whose open ones are not
        left with a negative gap (an LCP at the impulse level, pivoted like the others); from
        the stores after it, the run continues in the jump-free consistent mode C (C may
        differ from J: a clutch that takes the start-up impulse can overrun at once). Where
        everything starts at rest, C is decided by the inputs' first nonzero derivatives. A
        state `continuing` in a mode (the end of the previous period) keeps that mode where
        the stores are consistent with it: the run goes on, nothing jumps. The same start serves
        a jump mid-run (an input table's breakpoint, where a displacement's velocity steps), at
        time t from node positions q (default 0); `cause` names that jump in an error."""
        n_nodes = len(self.model.nodes)
        q = np.zeros(n_nodes) if q is None else q
        if continuing is not None and self.switches:   # a state going on in its mode: no jump if consistent
            before = Before.of(self.model, stores, None, q, xi, t)
            cand = self.selector.evaluate(continuing, before, set(self.names), None)
            if cand.consistent:
                return continuing, cand.z
        if not self.switches:
            key = self.model.mode_key(None)
            x = self.model.consistent_state(key, stores, xi)
            return key, np.concatenate([x, q, xi])
        rest = {n: self.model.element_of[n].rest_state() for n in self.names}
        clusters = sorted(set(self.clusters.of_switch.values()))
        try:
            return self._start_from(rest, clusters, stores, xi, q, t, True, cause)
        except SimulationError:           # no mode keeps every flow store: the laws cut one
            return self._start_from(rest, clusters, stores, xi, q, t, False, cause)

    def _start_from(self, rest: dict[str, str], clusters, stores: Mapping[str, float], xi: np.ndarray,
                    q: np.ndarray, t: float, flux: bool, cause: str) -> tuple[ModeKey, np.ndarray]:
        jump_key = self._impulse_mode(rest, clusters, stores, xi, q, flux)
        x = self.model.consistent_state(jump_key, stores, xi)
        z_j = with_rests(self.model, jump_key, np.concatenate([x, q, xi]))
        # with the rates of J: the start is an instant like any event, known within the time
        # tolerance (a period map's end lands within 1e-14 s of an engagement: its stores are
        # then that close to the lock, but slip at the rate J gives them)
        return self._solve(dict(jump_key), clusters, self._before(jump_key, z_j, t), dict(jump_key),
                           "at t = 0" if t == 0 else f"after {cause} at t = {t:.12g} s")

    def _impulse_mode(self, rest: dict[str, str], clusters, stores: Mapping[str, float], xi: np.ndarray,
                      q: np.ndarray, flux: bool = True) -> ModeKey:
        """The impulse-level LCP: least-index pivoting on impulse and post-jump gap signs (with
        `flux`, also on the across impulses of the flow stores a candidate makes jump)."""
        state = dict(rest)
        for c in clusters:
            members = self._members(c)
            seen: set[ModeKey] = set()
            for _ in range(4 * len(members) + 8):
                key = self.model.mode_key(state)
                bad = None if key in seen else self._impulse_violation(key, members, stores, xi, q, flux)
                if bad is None:
                    break
                seen.add(key)
                state[bad[0]] = self.model.element_of[bad[0]].pivot(state[bad[0]], bad[1])
            else:
                raise SimulationError("at t = 0: the start-up impulse finds no consistent state of "
                                      f"switches {', '.join(members)}")
            if key in seen:
                # degenerate: impulses and gaps all at rounding level, so no impulse passes
                # through these switches; the continuing mode decides them
                state.update({n: rest[n] for n in members})
        return self.model.mode_key(state)

    def _impulse_violation(self, key: ModeKey, members: list[str], stores: Mapping[str, float],
                           xi: np.ndarray, q: np.ndarray, flux: bool = True) -> tuple[str, int | None] | None:
        """(switch, guard) of the least-index switch of `members` whose impulse points
        backwards (closed) or whose gap the jump leaves negative (open), or, with `flux`, an
        open one that the across impulse of a jumping flow store (a coil's current cut) would
        drive forward (``flux_impulse``); None if none. An impulse counts against the momenta
        and charges of the stores and of the potentials after the jump, C (|u-| + |u+| + |e+|)."""
        try:
            aug = self.model.augmented(key)
        except TopologyError:
            return members[0], None
        x, impulses, potentials = self.model.consistent_jump(key, stores, xi)
        z = with_rests(self.model, key, np.concatenate([x, q, xi]))      # node positions: gaps
        after = self.model.store_values(key, z)
        reach = float(np.abs(potentials).max(initial=0.0))
        momentum = sum(abs(self.model.coef(energy_coefficient(b))) * (abs(stores.get(b.name, 0.0)) + abs(v) + reach)
                       for b in aug.system.branches if stored(b) == "across"
                       for v in [after.get(b.name, 0.0)])
        scale = ZERO * (momentum + max((abs(p) for p in impulses.values()), default=0.0)) + 1e-300
        gs = self.guards(key)
        gap_sign = {}
        vals = gs.G @ z
        tol = ZERO * (np.abs(gs.G) @ np.abs(z)) + 1e-300
        for i, owners in enumerate(gs.owners):
            if vals[i] < -tol[i]:
                for o in owners:
                    gap_sign.setdefault(o, gs.numbers[i] if len(owners) == 1 else None)
        state = dict(key)
        for name in members:
            el = self.model.element_of[name]
            if el.holds_across(state[name]):      # the impulse rule: flow guards without constants
                broken = el.impulse_guard(state[name], impulses.get(name, 0.0), scale)
                if broken is not None:
                    return name, broken
            elif name in gap_sign:
                return name, gap_sign[name]
            elif el.restitution(self.model.numeric_params[name]) is not None:
                closing = self._closing_guard(el, state[name], aug, z, potentials, ZERO * reach + 1e-300)
                if closing is not None:           # a rigid contact at its gap left closing: an impact
                    return name, closing
        return self._flux_violation(key, members, state, stores, after) if flux else None

    def _closing_guard(self, el, state: str, aug, z: np.ndarray, potentials: np.ndarray, tol: float) -> int | None:
        """The gap guard of an open rigid contact that is at zero with the relative velocity
        after a jump (node `potentials`) still closing it beyond `tol`, or None."""
        sides = [(n, s) for n, s in zip(el.nodes[:2], (1.0, -1.0)) if n != GROUND]
        u = sum(s * float(potentials[self.model.node_index[n]]) for n, s in sides)
        x = sum(s * float(z[aug.qs.start + self.model.node_index[n]]) for n, s in sides)
        for number, g in enumerate(el.guards(state, self.model.numeric_params[el.name])):
            at_gap = abs(g.gap * x + g.const) <= ZERO * (abs(g.gap * x) + abs(g.const)) + 1e-300
            if g.gap and at_gap and g.gap * u < -tol:
                return number
        return None

    def _flux_violation(self, key: ModeKey, members: list[str], state: dict[str, str],
                        stores: Mapping[str, float], after: Mapping[str, float]) -> tuple[str, int] | None:
        """(switch, guard) of the least-index open switch of `members` whose gap the across
        impulse of the flow stores that mode `key` makes jump would drive negative."""
        jumps = flow_store_jumps(self.model, key, stores, after, ZERO)
        if not jumps:
            return None
        opened = [n for n in members if not self.model.element_of[n].holds_across(state[n])]
        flux = switch_flux(self.model, key, jumps, opened)
        scale = ZERO * max(abs(v) for v in jumps.values())
        for name in opened:
            numeric = self.model.numeric_params[name]
            for number, g in enumerate(self.model.element_of[name].guards(state[name], numeric)):
                if g.across and not g.flow and g.across * flux.get(name, 0.0) < -scale:
                    return name, number
        return None

    def impulse_mode(self, key: ModeKey, closing: Mapping[str, int], stores: Mapping[str, float],
                     xi: np.ndarray, q: np.ndarray) -> ModeKey:
        """The jump mode of an impact: the impulse-level LCP from mode `key`, the `closing`
        contacts ({switch: its broken guard}) tried closed first."""
        state = dict(key)
        for name, guard in closing.items():
            state[name] = self.model.element_of[name].pivot(state[name], guard)
        return self._impulse_mode(state, sorted({self.clusters.of_switch[n] for n in closing}), stores, xi, q)

    def transition(self, key: ModeKey, z: np.ndarray, t: float, impacts: ImpactLog | None = None):
        """Next mode at an event: the LCP over the clusters that have switches at their
        boundary, solved by least-index pivoting; a rigid contact closing at a nonzero speed
        first makes its impact (``impacts``, recorded in the run's `impacts` log)."""
        gs = self.guards(key)
        aug = self.model.augmented(key)
        kern = self.locator.kernel(key, aug, gs.G)
        vals, rates = kern.G @ z, kern.GM @ z
        tol = 1e-7 * (kern.absG @ np.abs(z)) + 10 * time_tolerance(t) * np.abs(rates) + 1e-300
        boundary = set().union(*[o for o, v, t_ in zip(gs.owners, vals, tol) if abs(v) <= t_]) or set()
        closing, touching = closing_contacts(self, key, z, boundary) if self.rigid else ({}, {})
        if closing:
            done = impact(self, key, z, t, closing, ImpactLog() if impacts is None else impacts, touching)
            if done is not None:
                return done
        current = dict(key)
        before = self._before(key, z, t, propagated=True)
        clusters = sorted({self.clusters.of_switch[n] for n in boundary})
        start = {n: (self.model.element_of[n].rest_state() if n in boundary else current[n])
                 for n in self.names}
        new_key, z_new = self._solve(current, clusters, before, start, "at an event")
        if new_key == key:                     # rounding put the root just short of the crossing
            new_key, z_new = self._solve(current, sorted(set(self.clusters.of_switch.values())), before,
                                         {n: self.model.element_of[n].rest_state() for n in self.names},
                                         "at an event")
        new = dict(new_key)
        changed = [(n, self.model.element_of[n].event_label(new[n])) for n in new if new[n] != current.get(n)]
        return new_key, z_new, changed

    def budget(self, events, t: float) -> None:
        """Stop chattering (Zeno): `chatter_events` switching instants (a simultaneous switch
        of many elements is one instant) within CHATTER_WINDOW max(1, t) seconds."""
        n = self.chatter_events
        if len(events) < n or events[-1].t - events[-n].t > CHATTER_WINDOW * max(1.0, t):
            return                             # the n-th last instant is older still
        instants: list[float] = []
        names: set[str] = set()
        for e in reversed(events):
            if not instants or e.t != instants[-1]:
                if len(instants) == n:
                    break
                instants.append(e.t)
            names.add(e.element)
        if len(instants) == n and instants[0] - instants[-1] <= CHATTER_WINDOW * max(1.0, t):
            listed = sorted(names)
            raise SimulationError(f"chattering (Zeno) at t = {t:.12g} s: {n} switching instants within "
                                  f"{instants[0] - instants[-1]:.2e} s by {', '.join(listed)}; the switching "
                                  f"accumulates there (an input or a model that reverses ever faster)",
                                  element=listed[0])

    def next_event(self, key: ModeKey, z: np.ndarray, t0: float, t1: float):
        """(t_event, z_event) of the first guard crossing in (t0, t1] from z at t0, or None."""
        gs = self.guards(key) if self.switches else None
        if gs is None or not gs.owners:
            return None
        return self.locator.next_event(key, self.model.augmented(key), gs.G, z, t0, t1)


def _eliminate(rows, i):
    """Fourier-Motzkin: remove free potential i from the guard set (rows are (row over z,
    free-potential coefficients, owners, guard number, magnitudes of the row's terms))."""
    pos = [r for r in rows if r[1][i] > 1e-12]
    neg = [r for r in rows if r[1][i] < -1e-12]
    out = [r for r in rows if abs(r[1][i]) <= 1e-12]
    for rp, cp, op, _, tp in pos:
        for rn, cn, on, _, tn in neg:
            a, b = -cn[i], cp[i]
            out.append((a * rp + b * rn, a * cp + b * cn, op | on, None, a * tp + b * tn))
    return out


def _cancelled(rows: np.ndarray, terms: np.ndarray) -> np.ndarray:
    """Entries that are rounding left over from terms that cancel exactly (a combination of
    two diodes' drops, v_f - v_f): below 1e-12 of their own terms or 1e-14 of the row's."""
    a = np.abs(rows)
    return (a <= 1e-12 * terms) | (a <= 1e-14 * terms.max(axis=1, initial=0.0)[:, None])
