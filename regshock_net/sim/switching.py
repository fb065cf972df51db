"""Mode logic of switching elements (one-way clutches, diodes, Coulomb friction).

Guards are linear in the augmented state z, so along a mode g(t) = G expm(M t) z0 is known in
closed form: events are bracketed on a grid fine for the mode's fastest dynamics (including
dips between grid points, found from g') and refined with Brent's method on the exact
solution. The next mode is the solution of the mode-selection LCP (``mode_selection``),
cluster by cluster of interacting switches (``interaction``). Potentials that float in a mode
are eliminated from the guards (Fourier-Motzkin), so a mode holds while some choice of them
keeps every gap >= 0.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Mapping

import numpy as np

from ..core.elements import Kind
from ..core.errors import SimulationError, TopologyError
from .interaction import switch_clusters
from .guard_curves import GuardCurves
from .mode_selection import ZERO, Before, Candidate, Selector, carried_state, time_tolerance
from .model import AugmentedMode, Model, ModeKey

MAX_ENUMERATION = 4096   # the enumeration fallback (degenerate pivoting) stops here
CHATTER_EVENTS = 20      # this many switching instants within CHATTER_WINDOW max(1, t): Zeno
CHATTER_WINDOW = 1e-9
CHUNK = 16                # bracketing steps taken in one batched product
MODAL_CHUNK = 64          # ... on the modal form (an exponential of a (chunk, |S|) outer product)
CHUNK_ELEMENTS = 400_000  # ... as long as the stacked step matrices stay this small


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
    logic = model.__dict__.get("_switching_logic")
    if logic is None:
        logic = model.__dict__["_switching_logic"] = SwitchingLogic(model)
    return logic


class SwitchingLogic:
    """Initial mode, event location and transitions for a model."""

    def __init__(self, model: Model, chatter_events: int = CHATTER_EVENTS, modal: bool = True):
        self.model = model
        self.switches = model.switches
        self.names = [sw.name for sw in model.switches]
        self.chatter_events = chatter_events
        self._guards: dict[ModeKey, GuardSet] = {}
        self._kernels: dict[ModeKey, _Kernel] = {}
        self.modal = modal                     # locate events on the guards' modal form
        self.selector = Selector(model, self.guards)
        br, cp = model.branches(model.mode_key(None))
        self.clusters = switch_clusters(br, cp, self.names)
        self.fallbacks = 0                     # pivotings that cycled (enumeration used instead)
        self._member_lists: dict[int, list[str]] = {}
        self._store_sets: dict[int, set[str]] = {}
        self._all_names, self._all_stores = frozenset(self.names), frozenset(model.store_names)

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
                if g.flow:
                    fr = aug.output(f"{sw.name}.flow") if sw.name in aug.system.by_name else np.zeros(aug.dim)
                    ft = aug.output_terms(f"{sw.name}.flow") if sw.name in aug.system.by_name else np.zeros(aug.dim)
                    r = r + g.flow * fr
                    terms = terms + abs(g.flow) * np.maximum(np.abs(fr), ft)
                if g.across:
                    for node, sign in ((sw.nodes[0], 1.0), (sw.nodes[1], -1.0)):
                        pr, pc, nd = potential(node)
                        r = r + g.across * sign * pr
                        pt = aug.output_terms(node) if node != "ground" and nd not in extra else np.zeros(aug.dim)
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

    def _before(self, key: ModeKey, z: np.ndarray, t: float) -> Before:
        """The state at an event in mode `key`, as mode selection needs it."""
        aug = self.model.augmented(key)
        rows = aug.model_store_rows
        return Before(rows @ z, rows @ (aug.M @ z), z[aug.qs], z[aug.xis], t)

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
            return float(aug.output(node) @ z) if node != "ground" else 0.0
        except (KeyError, TopologyError):
            return float("nan")

    # --- the three hooks of the simulator ---------------------------------------------------------------
    def initial_mode(self, stores: Mapping[str, float], xi: np.ndarray) -> ModeKey:
        """The mode a run starts in (see ``start``)."""
        return self.start(stores, xi)[0]

    def start(self, stores: Mapping[str, float], xi: np.ndarray) -> tuple[ModeKey, np.ndarray]:
        """Mode and augmented state at t = 0+. The network first makes its impulsive jump in
        the mode J whose closed switches carry forward impulses and whose open ones are not
        left with a negative gap (an LCP at the impulse level, pivoted like the others); from
        the stores after it, the run continues in the jump-free consistent mode C (C may
        differ from J: a clutch that takes the start-up impulse can overrun at once). Where
        everything starts at rest, C is decided by the inputs' first nonzero derivatives."""
        n_nodes = len(self.model.nodes)
        if not self.switches:
            key = self.model.mode_key(None)
            x = self.model.consistent_state(key, stores, xi)
            return key, np.concatenate([x, np.zeros(n_nodes), xi])
        rest = {n: self.model.element_of[n].rest_state() for n in self.names}
        clusters = sorted(set(self.clusters.of_switch.values()))
        jump_key = self._impulse_mode(rest, clusters, stores, xi)
        x = self.model.consistent_state(jump_key, stores, xi)
        z_j = np.concatenate([x, np.zeros(n_nodes), xi])
        before = Before.of(self.model, self.model.store_values(jump_key, z_j), None, np.zeros(n_nodes), xi, 0.0)
        return self._solve(dict(jump_key), clusters, before, dict(jump_key), "at t = 0")

    def _impulse_mode(self, rest: dict[str, str], clusters, stores: Mapping[str, float], xi: np.ndarray
                      ) -> ModeKey:
        """The impulse-level LCP: least-index pivoting on impulse and post-jump gap signs."""
        state = dict(rest)
        for c in clusters:
            members = self._members(c)
            seen: set[ModeKey] = set()
            for _ in range(4 * len(members) + 8):
                key = self.model.mode_key(state)
                bad = None if key in seen else self._impulse_violation(key, members, stores, xi)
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
                           xi: np.ndarray) -> tuple[str, int | None] | None:
        """(switch, guard) of the least-index switch of `members` whose impulse points
        backwards (closed) or whose gap the jump leaves negative (open); None if none."""
        try:
            aug = self.model.augmented(key)
        except TopologyError:
            return members[0], None
        x, impulses = self.model.consistent_jump(key, stores, xi)
        z = np.concatenate([x, np.zeros(len(self.model.nodes)), xi])
        after = self.model.store_values(key, z)
        momentum = sum(abs(self.model.coef(b.coef)) * (abs(stores.get(b.name, 0.0)) + abs(v))
                       for b in aug.system.branches if b.kind is Kind.ACROSS_STORE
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
            p = impulses.get(name, 0.0)
            if state[name] in el.conducting_states():
                if el.conducting_states() == {"stick"}:
                    if abs(p) > scale:
                        return name, 0 if p > 0 else 1
                elif p < -scale:
                    return name, None
            elif name in gap_sign:
                return name, gap_sign[name]
        return None

    def transition(self, key: ModeKey, z: np.ndarray, t: float):
        """Next mode at an event: the LCP over the clusters that have switches at their
        boundary, solved by least-index pivoting."""
        gs = self.guards(key)
        aug = self.model.augmented(key)
        kern = self._kernel(key, aug, gs)
        vals, rates = kern.G @ z, kern.GM @ z
        tol = 1e-7 * (kern.absG @ np.abs(z)) + 10 * time_tolerance(t) * np.abs(rates) + 1e-300
        boundary = set().union(*[o for o, v, t_ in zip(gs.owners, vals, tol) if abs(v) <= t_]) or set()
        current = dict(key)
        before = self._before(key, z, t)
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
        """(t_event, z_event) of the first guard crossing in (t0, t1], or None. The bracketing
        grid is walked a chunk of equal steps at a time (one batched evaluation per chunk), on
        the guards' modal form where it is exact (``guard_curves``), else on exact steps."""
        gs = self.guards(key) if self.switches else None
        if gs is None or not gs.owners:
            return None
        aug = self.model.augmented(key)
        kern = self._kernel(key, aug, gs)
        if kern.curves is not None:
            cv = kern.curves
            c = cv.coordinates(z)
            walker = _ModalWalk(aug, kern, c, z)
        else:
            walker = _ExactWalk(aug, kern, z)
        both, absG, row_max = walker.both, walker.absG, walker.row_max
        r = absG.shape[0]
        zk = walker.start
        gk, dk = np.split(both @ zk, 2)
        gk[np.abs(gk) <= _zero_tolerance(absG, zk, row_max=row_max)] = 0.0     # starts on its boundary
        tau_k, span = 0.0, t1 - t0
        while tau_k < span:
            h = self._grid_step(aug, tau_k)
            left = span - tau_k
            if left <= h * (1 + 1e-9) or left - h < 1e-12 * span:
                h, k = left, 1
            else:
                k = int(min(walker.chunk, max(1.0, np.floor(left / h - 1e-9))))
            Z = walker.steps(tau_k, h, k, zk)                  # at tau_k + h, ..., tau_k + k h
            Y = Z @ both.T
            Gn, Dn = Y[:, :r], Y[:, r:]
            Dp = np.concatenate((dk[None], Dn[:-1]))
            crossing = (Dp < 0) & (Dn > 0)                     # dips between grid points
            negative = Gn < 0
            if negative.any():
                tol = _zero_tolerance(absG, Z, row_max=row_max)
                crossing |= Gn < -tol
            elif crossing.any():
                tol = _zero_tolerance(absG, Z, row_max=row_max)
            else:
                zk, gk, dk = Z[-1], Gn[-1], Dn[-1]
                tau_k = span if k == 1 and h == left else tau_k + k * h
                continue
            Gp = np.concatenate((gk[None], Gn[:-1]))
            for j in np.nonzero(crossing.any(axis=1))[0]:
                a = tau_k + j * h
                hit, row = None, None
                for i in np.nonzero(crossing[j])[0]:
                    curve = walker.curve(i, on_boundary=Gp[j, i] <= 0)
                    root = self._root(curve, a, a + h, Gp[j, i], Gn[j, i], t0, tol[j, i])
                    if root is not None and (hit is None or root < hit):
                        hit, row = root, i
                if hit is not None:
                    hit, z_hit = walker.event(hit, row, t0)
                    return t0 + hit, z_hit
            zk, gk, dk = Z[-1], Gn[-1], Dn[-1]
            tau_k = span if k == 1 and h == left else tau_k + k * h
        return None

    def _kernel(self, key: ModeKey, aug: AugmentedMode, gs: GuardSet) -> "_Kernel":
        """Per-mode event-location data: guard rows and their derivatives, modal form."""
        kern = self._kernels.get(key)
        if kern is None:
            G = gs.G
            GM = G @ aug.M
            h = self._grid_step(aug, 0.0)
            curves = GuardCurves.build(aug.M, G, aug.phi, h) if self.modal else None
            GMM = GM @ aug.M
            absG = np.abs(G)
            kern = self._kernels[key] = _Kernel(G, GM, GMM, absG, curves, np.stack([G, GM, GMM], axis=1),
                                                np.vstack([G, GM]), absG.max(axis=1, initial=0.0))
        return kern

    @staticmethod
    def _grid_step(aug: AugmentedMode, tau: float) -> float:
        """Bracketing step at tau into a segment: 0.2 / |lambda| of the fastest mode still alive
        (a stable mode is gone once Re(lambda) tau < -40), on a power-of-two ladder so the
        step exponentials are reused. A fast transient after an event is resolved, then the
        step grows to the slow dynamics."""
        lam = aug.eigenvalues
        if lam.size == 0:
            return np.inf
        ladder = aug.__dict__.get("_grid_ladder")
        if ladder is None:
            ladder = aug.__dict__["_grid_ladder"] = (float(np.abs(lam).max()) or 1e-9, float(lam.real.min()))
        fastest, min_real = ladder
        if tau * min_real > -40.0:               # every mode still alive: the finest step
            return 0.2 / fastest
        alive = np.abs(lam[lam.real * tau > -40.0])
        rate = max(float(alive.max()) if alive.size else 0.0, 1e-9)
        h_min = 0.2 / fastest
        return h_min * 2.0 ** np.floor(np.log2(max(fastest / rate, 1.0)))

    @staticmethod
    def _root(at, a, b, ga, gb, t0, tol):
        """First zero of a guard g(tau) in (a, b] going negative, or None; at(tau) gives
        (g, g', g'') there."""
        values: dict[float, np.ndarray] = {}

        def point(tau: float) -> np.ndarray:
            if tau not in values:
                values[tau] = at(tau)
            return values[tau]
        f = lambda tau: float(point(tau)[0])  # noqa: E731
        xtol = 1e-13 * max(1.0, t0 + b)
        if gb >= -tol:                               # a dip between grid points?
            fd = lambda tau: float(point(tau)[1])  # noqa: E731
            if not fd(a) < 0 < fd(b):                # rounding flipped a tiny slope: no dip
                return None
            # the minimiser only to 1e-6 of the step: the value there is within g'' (1e-6 h)^2 / 2
            # of the minimum, far below the zero tolerance
            tm = _newton_bisection(lambda tau: (-float(point(tau)[1]), -float(point(tau)[2])), a, b,
                                   max(xtol, 1e-6 * (b - a)), -fd(a), -fd(b))
            if f(tm) >= -tol:
                return None
            b, gb = tm, f(tm)
        if ga <= 0:                                  # starts at zero: find where it is still >= 0
            lo = a
            step = (b - a) * 1e-6
            while step > 1e-15 * max(1.0, t0 + a) and f(a + step) < 0:
                step /= 10
            if f(a + step) < 0:
                return a if a > 0 else max(step, 1e-15 * max(1.0, t0))
            a = lo + step
        fa, fb = f(a), f(b)
        if fb >= 0:
            return None
        if fa <= 0:
            return a
        return _newton_bisection(lambda tau: (f(tau), float(point(tau)[1])), a, b, xtol, fa, fb)


@dataclass
class _Kernel:
    G: np.ndarray
    GM: np.ndarray
    GMM: np.ndarray
    absG: np.ndarray
    curves: GuardCurves | None
    rows: np.ndarray           # (guards, 3, dim): G, G M, G M^2 row by row
    both: np.ndarray           # (2 guards, dim): G above G M
    row_max: np.ndarray        # largest |G| of each row (the zero tolerance's floor)


class _ExactWalk:
    """Bracketing on exact steps of the mode (any M)."""
    chunk = CHUNK

    def __init__(self, aug: AugmentedMode, kern: _Kernel, z: np.ndarray):
        self.aug, self.z = aug, z
        self.both, self.absG, self.row_max = kern.both, kern.absG, kern.row_max
        self.rows = kern.rows
        self.start = z
        self.chunk = max(1, min(CHUNK, CHUNK_ELEMENTS // max(aug.dim * aug.dim, 1)))
        self._states: dict[float, np.ndarray] = {}

    def steps(self, tau: float, h: float, k: int, zk: np.ndarray) -> np.ndarray:
        return self.aug.steps(h, k, zk)

    def _z(self, tau: float) -> np.ndarray:
        if tau not in self._states:
            self._states[tau] = self.aug.propagate(tau, self.z) if tau else self.z
        return self._states[tau]

    def curve(self, i: int, on_boundary: bool = False):
        rows = self.rows[i]
        return lambda tau: rows @ self._z(tau)

    def event(self, tau: float, row: int, t0: float) -> tuple[float, np.ndarray]:
        """(instant, exact state) of the event found at tau on guard `row`."""
        return tau, self.aug.propagate(tau, self.z)


class _ModalWalk(_ExactWalk):
    """Bracketing on the guards' modal form (``guard_curves``). A guard that starts on its
    boundary (just switched) is followed on the exact propagation, where its first values are
    far below the modal form's rounding; the state at an event is propagated exactly, and the
    instant polished by a Newton step on the exact guard."""

    def __init__(self, aug: AugmentedMode, kern: _Kernel, c: np.ndarray, z: np.ndarray):
        super().__init__(aug, kern, z)
        cv = kern.curves
        self.cv, self.c = cv, c
        self.G, self.GM = cv.G, cv.GM
        self.both, self.absG, self.row_max = cv.both, cv.absG, kern.row_max
        self.start = z[cv.S]
        self.chunk = MODAL_CHUNK

    def steps(self, tau: float, h: float, k: int, zk: np.ndarray) -> np.ndarray:
        return self.cv.states(self.c, tau + h * np.arange(1, k + 1))

    def curve(self, i: int, on_boundary: bool = False):
        return super().curve(i) if on_boundary else self.cv.curve(self.c, i)

    def event(self, tau: float, row: int, t0: float) -> tuple[float, np.ndarray]:
        """(instant, exact state) of the event found at tau on guard `row`: one Newton step on
        the exactly propagated guard where the modal root is off by more than the root's
        tolerance (it is within rounding of cond(V) eps)."""
        z = self.aug.propagate(tau, self.z)
        zs = z[self.cv.S]
        g, slope = float(self.G[row] @ zs), float(self.GM[row] @ zs)
        if slope < 0 and g != 0.0:
            step = -g / slope
            if abs(step) > 1e-13 * max(1.0, t0 + tau) and tau + step > 0:
                tau += step
                z = self.aug.propagate(tau, self.z)
        return tau, z


def _newton_bisection(value_and_slope, a: float, b: float, xtol: float,
                      fa: float | None = None, fb: float | None = None) -> float:
    """Root of g in (a, b] with g(a) > 0 > g(b): Newton steps on the exact slope from the
    secant point, kept inside the bracket (a bisection wherever Newton would leave it or
    stall). Converges quadratically at a simple crossing: an event costs a few propagations."""
    lo, hi = a, b
    tau = a + (b - a) * fa / (fa - fb) if fa is not None and fb is not None and fa > fb else b
    g, dg = value_and_slope(tau)
    for _ in range(200):
        if g == 0.0:
            return tau
        if g > 0:
            lo = tau
        else:
            hi = tau
        step = -g / dg if dg != 0.0 else np.inf
        new = tau + step
        if not lo < new < hi or abs(step) > 0.5 * (hi - lo):
            new = 0.5 * (lo + hi)
        if hi - lo <= xtol or abs(new - tau) <= xtol:
            return new
        tau = new
        g, dg = value_and_slope(tau)
    return hi


def _zero_tolerance(absG: np.ndarray, w: np.ndarray, rel: float = ZERO,
                    row_max: np.ndarray | None = None) -> np.ndarray:
    """Size under which G_i w counts as zero, for one state w (-> per row) or a stack of states
    (k, dim) (-> (k, rows)): relative to the terms of the row, with a floor relative to the row
    and state norms (a sum of terms that all vanish is rounding). `row_max`: absG's row maxima."""
    aw = np.abs(w)
    if row_max is None:
        row_max = absG.max(axis=1, initial=0.0)
    return rel * (aw @ absG.T) + (1e-3 * rel) * row_max * aw.max(axis=-1, initial=0.0)[..., None] + 1e-300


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
