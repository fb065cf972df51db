"""Mode logic of switching elements (one-way clutches, diodes, Coulomb friction).

Guards are linear in the augmented state z, so along a mode g(t) = G expm(M t) z0 is known in
closed form: events are bracketed on a grid fine for the mode's fastest dynamics (including
dips between grid points, found from g') and refined with Brent's method on the exact
solution. The next mode is chosen by enumerating the states of the switches at their
boundary and keeping the one that is consistent for all switches at once: every guard
lexicographically non-negative (g, g', g'', ... first nonzero term positive), no impact.
Potentials that float in a mode are eliminated from the guards (Fourier-Motzkin), so a mode
holds while some choice of them keeps every gap >= 0.
"""
from __future__ import annotations

import itertools
from dataclasses import dataclass
from typing import Mapping

import numpy as np

from ..core.errors import SimulationError, TopologyError
from .model import AugmentedMode, Model, ModeKey

LEX_ORDER = 8          # derivatives looked at when a guard starts at zero
ZERO = 1e-9            # relative size under which a guard value counts as zero
MAX_ENUMERATION = 4096


@dataclass
class GuardSet:
    """Rows G over z (g = G z >= 0 keeps the mode) and the switches each row belongs to."""
    G: np.ndarray
    owners: list[frozenset]


def switching_logic(model: Model) -> "SwitchingLogic":
    """The switching logic of `model`, built once and kept with it (guards cached per mode
    across runs, e.g. of a shooting)."""
    logic = model.__dict__.get("_switching_logic")
    if logic is None:
        logic = model.__dict__["_switching_logic"] = SwitchingLogic(model)
    return logic


class SwitchingLogic:
    """Initial mode, event location and transitions for a model."""

    def __init__(self, model: Model, chatter_events: int = 100):
        self.model = model
        self.switches = model.switches
        self.chatter_events = chatter_events
        self._guards: dict[ModeKey, GuardSet] = {}
        self._valid: dict[ModeKey, bool] = {}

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
            for g in sw.guards(mode[sw.name], numeric):
                r = g.const * one
                c: dict[int, float] = {}
                if g.flow:
                    fr = aug.output(f"{sw.name}.flow") if sw.name in aug.system.by_name else np.zeros(aug.dim)
                    r = r + g.flow * fr
                if g.across:
                    for node, sign in ((sw.nodes[0], 1.0), (sw.nodes[1], -1.0)):
                        pr, pc, nd = potential(node)
                        r = r + g.across * sign * pr
                        for i, v in enumerate(pc):
                            c[i] = c.get(i, 0.0) + g.across * sign * v
                        if nd in extra:
                            c[extra[nd]] = c.get(extra[nd], 0.0) + g.across * sign
                rows.append((r, c, frozenset([sw.name])))
        n_free = groups + len(extra)
        full = [(r, np.array([c.get(i, 0.0) for i in range(n_free)]), o) for r, c, o in rows]
        for i in range(n_free):
            full = _eliminate(full, i)
        if not full:
            return GuardSet(np.zeros((0, aug.dim)), [])
        return GuardSet(np.array([r for r, _, _ in full]), [o for _, _, o in full])

    # --- consistency -----------------------------------------------------------------------------
    def _lexicographic(self, aug: AugmentedMode, gs: GuardSet, z: np.ndarray) -> bool:
        """Every guard's first non-negligible derivative at z is positive."""
        if not gs.owners:
            return True
        undecided = np.ones(len(gs.owners), dtype=bool)
        w = z.copy()
        absG = np.abs(gs.G)
        for _ in range(LEX_ORDER):
            val = gs.G @ w
            big = np.abs(val) > _zero_tolerance(absG, w)
            if np.any(undecided & big & (val < 0)):
                return False
            undecided &= ~big
            if not undecided.any():
                return True
            w = aug.M @ w
        return True

    def _try_mode(self, key: ModeKey, stores: Mapping[str, float], z_old: np.ndarray, n_x_old: int,
                  allow_jump: bool):
        """(z, jump energy) in mode `key` if it is consistent, else None."""
        if self._valid.get(key) is False:
            return None
        try:
            aug = self.model.augmented(key)
        except TopologyError:
            self._valid[key] = False
            return None
        self._valid[key] = True
        xi = z_old[-self.model.exo.size:] if self.model.exo.size else np.zeros(0)
        q = z_old[n_x_old:n_x_old + aug.N]
        x = self.model.consistent_state(key, stores, xi)
        z = np.concatenate([x, q, xi])
        after = self.model.store_values(key, z)
        jump = self.model.stored_energy(after) - self.model.stored_energy(stores)
        if not allow_jump:
            mismatch = max((abs(after[k] - stores.get(k, 0.0)) for k in after), default=0.0)
            size = max((abs(v) for v in stores.values()), default=0.0)
            if mismatch > 1e-7 * max(size, 1e-12):
                return None
        if not self._lexicographic(aug, self.guards(key), z):
            return None
        return z, jump

    def _conducting(self, key: ModeKey) -> int:
        return sum(1 for k, v in key if v in self.model.element_of[k].conducting_states())

    def _choose(self, candidates, stores, z_old, n_x_old, allow_jump, current: dict[str, str]):
        """Best consistent candidate: no jump, then fewest conducting switches (ties are
        degenerate: a switch at zero flow and zero gap is taken open), then fewest changes.
        Candidates are tried by increasing number of conducting switches, stopping after the
        first level that holds a jump-free consistent mode."""
        best, level = None, None
        for key in sorted(candidates, key=self._conducting):
            n_on = self._conducting(key)
            if best is not None and n_on != level and best[0][0] == 0:
                break
            level = n_on
            got = self._try_mode(key, stores, z_old, n_x_old, allow_jump)
            if got is None:
                continue
            z, jump = got
            changes = sum(1 for k, v in key if current.get(k) != v)
            rank = (round(abs(jump), 12), n_on, changes)
            if best is None or rank < best[0]:
                best = (rank, key, z, jump)
        return best

    def _combinations(self, names: list[str], fixed: dict[str, str]):
        if np.prod([len(self.model.element_of[n].modes()) for n in names] or [1]) > MAX_ENUMERATION:
            raise SimulationError(f"{len(names)} switches change state at once; more than "
                                  f"{MAX_ENUMERATION} mode combinations to check")
        states = [self.model.element_of[n].modes() for n in names]
        for combo in itertools.product(*states):
            mode = dict(fixed)
            mode.update(zip(names, combo))
            yield self.model.mode_key(mode)

    # --- the three hooks of the simulator ---------------------------------------------------------------
    def initial_mode(self, stores: Mapping[str, float], xi: np.ndarray) -> ModeKey:
        """The mode a run starts in (see ``start``)."""
        return self.start(stores, xi)[0]

    def start(self, stores: Mapping[str, float], xi: np.ndarray) -> tuple[ModeKey, np.ndarray]:
        """Mode and augmented state at t = 0+. The network first makes its impulsive jump in
        some mode J whose switches carry admissible impulses (a clutch or diode only forward,
        friction none); from the stores after the jump, the run continues in the jump-free
        consistent mode C (C may differ from J: a clutch that takes the start-up impulse can
        overrun at once)."""
        n_nodes = len(self.model.nodes)
        if not self.switches:
            key = self.model.mode_key(None)
            x = self.model.consistent_state(key, stores, xi)
            return key, np.concatenate([x, np.zeros(n_nodes), xi])
        names = [s.name for s in self.switches]
        default = dict(self.model.mode_key(None))
        best = None
        for jump_key in sorted(self._combinations(names, {}), key=self._conducting):
            if best is not None and best[0][0] == 0 and self._conducting(jump_key) > best[0][1]:
                break
            x = self._admissible_jump(jump_key, stores, xi)
            if x is None:
                continue
            z_j = np.concatenate([x, np.zeros(n_nodes), xi])
            after = self.model.store_values(jump_key, z_j)
            chosen = self._choose(self._combinations(names, {}), after, z_j, len(x), False, dict(jump_key))
            if chosen is None:
                continue
            jump = self.model.stored_energy(after) - self.model.stored_energy(stores)
            rank = (round(abs(jump), 12), self._conducting(jump_key),
                    sum(1 for k, v in chosen[1] if default.get(k) != v))
            if best is None or rank < best[0]:
                best = (rank, chosen[1], chosen[2])
        if best is None:
            raise SimulationError("no switching mode is consistent at t = 0: check the orientation of "
                                  f"the switches ({', '.join(names)}) and the initial values")
        return best[1], best[2]

    def _admissible_jump(self, key: ModeKey, stores: Mapping[str, float], xi: np.ndarray
                         ) -> np.ndarray | None:
        """States after the jump in mode `key` if its impulses through closed switches point
        forward (none through sticking friction), else None."""
        try:
            self.model.augmented(key)
        except TopologyError:
            self._valid[key] = False
            return None
        x, impulses = self.model.consistent_jump(key, stores, xi)
        scale = max((abs(v) for v in impulses.values()), default=0.0)
        for name, state in key:
            p = impulses.get(name, 0.0)
            if self.model.element_of[name].conducting_states() == {"stick"}:
                if state == "stick" and abs(p) > 1e-9 * max(scale, 1e-300):
                    return None
            elif p < -1e-9 * max(scale, 1e-300):
                return None
        return x

    def next_event(self, key: ModeKey, z: np.ndarray, t0: float, t1: float):
        """(t_event, z_event) of the first guard crossing in (t0, t1], or None."""
        gs = self.guards(key) if self.switches else None
        if gs is None or not gs.owners:
            return None
        aug = self.model.augmented(key)
        G, GM = gs.G, gs.G @ aug.M
        absG = np.abs(G)
        zk = z
        gk = G @ zk
        gk[np.abs(gk) <= _zero_tolerance(absG, zk)] = 0.0     # starts on its boundary
        dk = GM @ zk
        tau_k, span = 0.0, t1 - t0
        while tau_k < span:
            h = min(self._grid_step(aug, tau_k), span - tau_k)
            if span - tau_k - h < 1e-12 * span:
                h = span - tau_k
            zn = aug.phi(h) @ zk
            gn, dn = G @ zn, GM @ zn
            tol = _zero_tolerance(absG, zn)
            hit = None
            for i in np.nonzero((gn < -tol) | ((dk < 0) & (dn > 0)))[0]:
                root = self._root(aug, G[i], GM[i], z, tau_k, tau_k + h, gk[i], gn[i], dk[i], dn[i], t0,
                                  tol[i])
                if root is not None and (hit is None or root < hit):
                    hit = root
            if hit is not None:
                return t0 + hit, aug.phi(hit) @ z
            zk, gk, dk = zn, gn, dn
            tau_k += h
        return None

    @staticmethod
    def _grid_step(aug: AugmentedMode, tau: float) -> float:
        """Bracketing step at tau into a segment: 0.2 / |lambda| of the fastest mode still alive
        (a stable mode is gone once Re(lambda) tau < -40), on a power-of-two ladder so the
        step exponentials are reused. A fast transient after an event is resolved, then the
        step grows to the slow dynamics."""
        lam = aug.eigenvalues
        if lam.size == 0:
            return np.inf
        fastest = float(np.abs(lam).max()) or 1e-9
        alive = np.abs(lam[lam.real * tau > -40.0]) if tau > 0 else np.abs(lam)
        rate = max(float(alive.max()) if alive.size else 0.0, 1e-9)
        h_min = 0.2 / fastest
        return h_min * 2.0 ** np.floor(np.log2(max(fastest / rate, 1.0)))

    def _root(self, aug, g, dg, z0, a, b, ga, gb, da, db, t0, tol):
        """First zero of g(tau) = g . expm(M tau) z0 in (a, b] going negative, or None."""
        f = lambda tau: float(g @ (aug.phi(tau) @ z0)) if tau else float(g @ z0)  # noqa: E731
        xtol = 1e-13 * max(1.0, t0 + b)
        if gb >= -tol:                               # a dip between grid points?
            fd = lambda tau: float(dg @ (aug.phi(tau) @ z0))  # noqa: E731
            if not fd(a) < 0 < fd(b):                # rounding flipped a tiny slope: no dip
                return None
            from scipy.optimize import brentq    # loaded on the first event, not by `check`
            tm = brentq(fd, a, b, xtol=xtol)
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
        from scipy.optimize import brentq
        return brentq(f, a, b, xtol=xtol, rtol=4 * np.finfo(float).eps)

    def transition(self, key: ModeKey, z: np.ndarray, t: float):
        """Next mode at an event: the consistent one among the switches at their boundary."""
        gs = self.guards(key)
        aug = self.model.augmented(key)
        vals = gs.G @ z
        tol = _zero_tolerance(np.abs(gs.G), z, 1e-7)
        boundary = sorted(set().union(*[o for o, v, t_ in zip(gs.owners, vals, tol) if abs(v) <= t_]) or set())
        stores = self.model.store_values(key, z)
        current = dict(key)
        fixed = {k: v for k, v in current.items() if k not in boundary}
        best = self._choose((k for k in self._combinations(boundary, fixed) if k != key), stores, z, aug.n,
                            False, current)
        if best is None:
            names = [s.name for s in self.switches]
            best = self._choose((k for k in self._combinations(names, {}) if k != key), stores, z, aug.n,
                                False, current)
        if best is None:
            raise SimulationError(f"at t = {t:.12g} s no mode is consistent for switches "
                                  f"{', '.join(boundary) or 'none'} (an impact or an overdetermined "
                                  f"network); check the switch orientations")
        _, new_key, z_new, _ = best
        new = dict(new_key)
        changed = [(n, self.model.element_of[n].event_label(new[n])) for n in new if new[n] != current.get(n)]
        return new_key, z_new, changed

    def budget(self, events, t: float) -> None:
        """Stop chattering: too many events in a vanishing time."""
        n = self.chatter_events
        if len(events) >= n and events[-1].t - events[-n].t <= 1e-9 * max(1.0, t):
            names = sorted({e.element for e in events[-n:]})
            raise SimulationError(f"chattering (Zeno) at t = {t:.12g} s: {n} events within "
                                  f"{events[-1].t - events[-n].t:.2e} s by {', '.join(names)}")


def _zero_tolerance(absG: np.ndarray, w: np.ndarray, rel: float = ZERO) -> np.ndarray:
    """Size under which G_i w counts as zero: relative to the terms of the row, with a floor
    relative to the row and state norms (a sum of terms that all vanish is rounding)."""
    return rel * (absG @ np.abs(w)) + 1e-3 * rel * absG.max(axis=1, initial=0.0) * np.abs(w).max(initial=0.0) + 1e-300


def _eliminate(rows, i):
    """Fourier-Motzkin: remove free potential i from the guard set."""
    pos = [r for r in rows if r[1][i] > 1e-12]
    neg = [r for r in rows if r[1][i] < -1e-12]
    out = [r for r in rows if abs(r[1][i]) <= 1e-12]
    for rp, cp, op in pos:
        for rn, cn, on in neg:
            a, b = -cn[i], cp[i]
            out.append((a * rp + b * rn, a * cp + b * cn, op | on))
    return out
