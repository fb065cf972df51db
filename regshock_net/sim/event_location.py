"""Event location along one mode: the first instant in (t0, t1] at which a guard g = G z of the
mode goes negative (or dips below zero between grid points).

Guards are linear in the augmented state, so along a mode g(t) = G expm(M t) z0 is known in
closed form. Events are bracketed on a grid of a step from the guards' own content (their
modes and input sines weighted by their amplitudes, ``guard_bounds``; on a power-of-two ladder
from the mode's fastest dynamics that coarsens once fast transients have died out), a chunk of
steps per batched evaluation; a dip between grid points shows as a sign change of g' and is
found by Newton on g' with g'', and a bound on the third derivative certifies every other
step: where the floor it gives is not clear of zero, the step is searched by bisection
(``_search``; the argument that no crossing is missed is in docs/design.md, section 4). The
crossing is refined by Newton steps on the exact slope inside the bracket (bisection where
Newton would leave it), to 1e-13 max(1, t). Where the guards' states are few
and diagonalisable (``guard_curves``), bracketing and Newton steps evaluate the guards as
exponential polynomials; elsewhere they propagate the state exactly (``propagator``).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .guard_bounds import ModalBounds, SplitBounds, scalar_floor, scalar_slope_ceiling, step_floor
from . import kernels
from .guard_curves import GuardCurves
from .mode_selection import ZERO
from .model import AugmentedMode, ModeKey

CHUNK = 16                # bracketing steps taken in one batched product
MODAL_CHUNK = 64          # ... on the modal form (an exponential of a (chunk, |S|) outer product)
CHUNK_ELEMENTS = 400_000  # ... as long as the arrays the propagator builds for them stay this small
SEARCH_BUDGET = 64        # midpoints one certified step may be searched at (``EventLocator._search``)
LOG_GROWTH = float(np.log(1e3))   # the growth of the guards' bounds over a batch that is certified


class EventLocator:
    """Finds guard crossings along modes; per-mode data (guard derivatives, modal form) is kept
    across runs. `modal`: use the guards' modal form where it is exact."""

    def __init__(self, modal: bool = True):
        self.modal = modal
        self.kernels: dict[ModeKey, Kernel] = {}
        self.compiled: dict = {}        # per mode, its compiled walk or None (``kernels.ModeWalk``)

    def next_event(self, key: ModeKey, aug: AugmentedMode, G: np.ndarray, z: np.ndarray, t0: float,
                   t1: float) -> tuple[float, np.ndarray] | None:
        """(t_event, z_event) of the first crossing of guard rows G of mode `key` in (t0, t1]
        from state z at t0, or None. The bracketing grid is walked a chunk of equal steps at a
        time (one batched evaluation per chunk), on the guards' modal form where it is exact,
        else on exact steps."""
        kern = self.kernel(key, aug, G)
        fast = kernels.compiled_walk(self, key, aug, kern, exact_chunk(aug))
        if fast is not None:                # the same walk, compiled in one call (``compiled_walk``)
            return fast.next_event(kernels.walk_module(), z, t0, t1 - t0)
        if kern.curves is not None:
            cv = kern.curves
            c = cv.coordinates(z)
            walker = _ModalWalk(aug, kern, c, z)
        else:
            walker = _ExactWalk(aug, kern, z)
        both, size = walker.both, walker.size
        r = size.shape[0]
        zk = walker.start
        start = both @ zk
        gk, dk, ek = start[:r], start[r:2 * r], start[2 * r:]
        gk[np.abs(gk) <= _zero_tolerance(size, zk)] = 0.0     # starts on its boundary
        tau_k, span = 0.0, t1 - t0
        drops: dict[int, tuple] = {}        # guard -> the grid step where it last went from > 0 to <= 0
        peak = np.maximum(gk, 0.0)          # the largest value each guard has had on the grid so far
        h_guard, growth = _guard_step(aug, walker, zk)
        while tau_k < span:
            h_fine = grid_step(aug, tau_k)
            h = max(h_fine, h_guard)
            certified = growth * walker.chunk * h <= LOG_GROWTH       # else the ladder, as before
            h = h if certified else h_fine
            left = span - tau_k
            if left <= h * (1 + 1e-9) or left - h < 1e-12 * span:
                h, k = left, 1
            else:
                k = int(min(walker.chunk, max(1.0, np.floor(left / h - 1e-9))))
            Z = walker.steps(tau_k, h, k, zk)                  # at tau_k + h, ..., tau_k + k h
            Y = Z @ both.T
            Gn, Dn, En = Y[:, :r], Y[:, r:2 * r], Y[:, 2 * r:]
            Dp = np.concatenate((dk[None], Dn[:-1]))
            Gp = np.concatenate((gk[None], Gn[:-1]))
            crossing = (Dp < 0) & (Dn > 0)                     # dips between grid points
            Ep = np.concatenate((ek[None], En[:-1]))
            bound3 = walker.step_bound3(tau_k, h, zk, Z) if certified else None     # (k, guards)
            floor = None if bound3 is None else step_floor(Gp, Dp, Ep, Gn, Dn, En, h, bound3)
            G_all = None                                       # the guards at tau_k, ..., tau_k + k h
            if crossing.any() or (Gn < 0).any() or floor is not None and (floor < 0).any():
                tol = _zero_tolerance(size, Z)
                crossing |= Gn < -tol
                # a step whose floor is not clear of -tol may hide a crossing neither end shows
                hidden = np.zeros_like(crossing) if floor is None else (floor < -tol) & ~crossing
                G_all = np.concatenate((gk[None], Gn))
                for j in np.nonzero((crossing | hidden).any(axis=1))[0]:
                    a = tau_k + j * h
                    found = []                           # (root, where it was seen below -tol, guard)
                    for i in np.nonzero(crossing[j] | hidden[j])[0]:
                        seen = a + h
                        drop = None
                        if crossing[j, i] and Gp[j, i] <= 0 and max(peak[i], G_all[:j + 1, i].max()) > tol[j, i]:
                            # below zero already, after it had clearly left it: where did it cross?
                            drop = _drop(G_all[:j + 1, i], tau_k, h) or drops.get(i)
                        curve = walker.curve(i, on_boundary=Gp[j, i] <= 0)
                        if drop is not None:             # crossed zero within its tolerance earlier
                            root = _drop_root(walker.curve(i), drop, t0)
                        elif crossing[j, i] and h <= h_fine:
                            root = self._root(curve, a, a + h, Gp[j, i], Gn[j, i], t0, tol[j, i])
                            if root is None and floor is not None and floor[j, i] < -tol[j, i]:
                                hidden[j, i] = True      # a dip the minimiser did not reach below -tol
                        if drop is None and (hidden[j, i] or not crossing[j, i] or h > h_fine):
                            # a step longer than the ladder's, or one its floor does not clear: certified
                            root, seen = self._search(curve, a, a + h, (Gp[j, i], Dp[j, i], Ep[j, i]),
                                                      (Gn[j, i], Dn[j, i], En[j, i]), float(bound3[j, i]), h_fine,
                                                      t0, float(tol[j, i]))
                        if root is not None:
                            found.append((root, seen, i))
                    if found:                            # as on the ladder: of the guards seen below
                        first = min(f[1] for f in found) + h_fine * (1 + 1e-9)    # within its first step
                        hit, _, row = min(f for f in found if f[1] <= first)
                        hit, z_hit = walker.event(hit, row, t0)
                        return t0 + hit, z_hit
            low = np.flatnonzero(Gn[-1] <= 0)
            if low.size:                       # keep where each guard now at or below zero went there
                G_all = np.concatenate((gk[None], Gn)) if G_all is None else G_all
                for i in low.tolist():
                    drops[i] = _drop(G_all[:, i], tau_k, h) or drops.get(i)
            for i in [i for i in drops if Gn[-1, i] > 0]:
                del drops[i]
            peak = np.maximum(peak, Gn.max(axis=0))
            zk, gk, dk, ek = Z[-1], Gn[-1], Dn[-1], En[-1]
            tau_k = span if k == 1 and h == left else tau_k + k * h
        return None

    def _search(self, curve, a: float, b: float, end_a: tuple, end_b: tuple, bound3, h_fine: float,
                t0: float, tol: float) -> tuple[float | None, float]:
        """(first crossing, the end of the piece where the guard was first seen below -tol) in
        (a, b] of a guard on a certified step longer than the ladder's
        (``_guard_step``); end_a, end_b: (g, g', g'') at its ends. The step is bisected, left
        half first: a piece whose floor (``guard_bounds.step_floor``) clears -tol holds no
        crossing; a piece no longer than the ladder's step h_fine that ends below -tol brackets
        the first crossing (as a grid step of the ladder does: from the piece where the guard
        last went from > 0 to <= 0, if it has stayed there); a piece shorter than the time
        tolerance that does neither is a graze. The pieces are settled in time order."""
        xtol = 1e-13 * max(1.0, t0 + b)
        pending = [(a, b, tuple(map(float, end_a)), tuple(map(float, end_b)))]
        drop = None                          # (a, b, g(a), g(b)) of the last settled piece into <= 0
        budget = SEARCH_BUDGET
        while pending:
            a, b, ea, eb = pending.pop()
            monotone = eb[0] < -tol < 0 < ea[0] and scalar_slope_ceiling(ea, eb, b - a, bound3) < 0
            if eb[0] < -tol and (b - a <= h_fine * (1 + 1e-9) or monotone):
                if ea[0] <= 0 and drop is not None:
                    return _drop_root(curve, drop, t0), b
                root = self._root(curve, a, b, ea[0], eb[0], t0, tol)
                if root is not None:               # one crossing if monotone: seen below -tol at once
                    return root, (root if monotone else b)
            elif b - a > xtol and budget and scalar_floor(ea, eb, b - a, bound3) < -tol:
                budget -= 1
                m = 0.5 * (a + b)
                em = tuple(float(v) for v in curve(m)[:3])
                pending += [(m, b, em, eb), (a, m, ea, em)]
                continue
            if ea[0] > 0 >= eb[0]:
                drop = (a, b, ea[0], eb[0])
            elif eb[0] > 0:
                drop = None
        return None, b

    def kernel(self, key: ModeKey, aug: AugmentedMode, G: np.ndarray) -> "Kernel":
        """Per-mode event-location data: guard rows and their derivatives, modal form."""
        kern = self.kernels.get(key)
        if kern is None:
            GM = G @ aug.M
            curves = GuardCurves.build(aug.M, G) if self.modal else None
            GMM = GM @ aug.M
            absG = np.abs(G)
            rate = float(np.abs(aug.eigenvalues).max(initial=0.0)) or 1.0
            kern = self.kernels[key] = Kernel(G, GM, GMM, absG, curves, np.stack([G, GM, GMM], axis=1),
                                              np.vstack([G, GM, GMM]), absG + (1e-3 / rate) * np.abs(GM))
        return kern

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
        fa, fb = ga, gb                              # the grid's values bracket the crossing
        if ga <= 0:                                  # starts at zero: find where it is still >= 0
            lo = a
            step = (b - a) * 1e-6
            while step > 1e-15 * max(1.0, t0 + a) and f(a + step) < 0:
                step /= 10
            if f(a + step) < 0:
                rise = _rise(point, lo, b, xtol, tol)
                if rise is None:                     # it leaves its boundary downwards: at once
                    return a if a > 0 else max(step, 1e-15 * max(1.0, t0))
                step = rise - lo                     # it rose clearly first (a rounding offset hid it)
            a = lo + step
            fa, fb = f(a), f(b)                      # on this (exact) curve
        if fb >= 0:
            return None
        if fa <= 0:
            return a
        return _newton_bisection(lambda tau: (f(tau), float(point(tau)[1])), a, b, xtol, fa, fb)


def _rise(point, a: float, b: float, xtol: float, tol: float) -> float | None:
    """Where a guard that starts on its boundary (within rounding) peaks clearly above it
    (> tol) before falling back inside (a, b]: the zero of its slope, from rising near a to
    falling at b; None if it does not rise so."""
    near = a + 1e-6 * (b - a)
    d0, d1 = float(point(near)[1]), float(point(b)[1])
    if not d0 > 0 > d1:
        return None
    tm = _newton_bisection(lambda tau: (float(point(tau)[1]), float(point(tau)[2])), near, b, xtol, d0, d1)
    return tm if float(point(tm)[0]) > tol else None


def _guard_step(aug: AugmentedMode, walker, z: np.ndarray) -> tuple[float, float]:
    """(the bracketing step from the guards' own rate, the fastest growth rate [1/s] of their
    bounds) from the state z at a walk's start: 0.2 / rate (``guard_bounds.BoundTerms.rate``:
    the guards' content weighted by amplitude, not the fastest eigenvalue or the top input sine
    alone) on the power-of-two ladder of ``grid_step``; the walk takes the larger of it and the
    ladder's step, and certifies every step (``step_floor``) while the bounds grow by at most
    e^LOG_GROWTH over a batch (else the ladder's step, as before)."""
    terms = walker.bound_terms(0.0, z)
    if not walker.kern.bounds.tight:          # no eigenbasis: the bound holds but is too loose
        return 0.0, np.inf
    rate, fastest = terms.rate(), aug.grid_ladder[0]
    growth = float(terms.rho.max(initial=0.0))
    if not (rate > 0 and np.isfinite(rate)):
        return 0.0, growth
    return (0.2 / fastest) * 2.0 ** np.floor(np.log2(max(fastest / rate, 1.0))), growth


def grid_step(aug: AugmentedMode, tau: float) -> float:
    """Bracketing step at tau into a segment: 0.2 / |lambda| of the fastest mode still alive
    (a stable mode is gone once Re(lambda) tau < -40), on a power-of-two ladder so the
    step exponentials are reused. A fast transient after an event is resolved, then the
    step grows to the slow dynamics."""
    lam = aug.eigenvalues
    if lam.size == 0:
        return np.inf
    fastest, min_real = aug.grid_ladder
    if tau * min_real > -40.0:               # every mode still alive: the finest step
        return 0.2 / fastest
    alive = np.abs(lam[lam.real * tau > -40.0])
    rate = max(float(alive.max()) if alive.size else 0.0, 1e-9)
    h_min = 0.2 / fastest
    return h_min * 2.0 ** np.floor(np.log2(max(fastest / rate, 1.0)))


@dataclass
class Kernel:
    """Per-mode event-location data."""
    G: np.ndarray
    GM: np.ndarray
    GMM: np.ndarray
    absG: np.ndarray
    curves: GuardCurves | None
    rows: np.ndarray           # (guards, 3, dim): G, G M, G M^2 row by row
    both: np.ndarray           # (3 guards, dim): G above G M above G M^2
    size: np.ndarray           # |G| + 1e-3 |G M| / rate: the magnitudes a guard value is judged by
    bounds: object = None      # ``guard_bounds`` data of the walk (SplitBounds or ModalBounds), made once


class _ExactWalk:
    """Bracketing on exact steps of the mode (any M)."""
    chunk = CHUNK

    def __init__(self, aug: AugmentedMode, kern: Kernel, z: np.ndarray):
        self.aug, self.z, self.kern = aug, z, kern
        self.both, self.size = kern.both, kern.size
        self.rows = kern.rows
        self.start = z
        self.chunk = exact_chunk(aug)
        self._states: dict[float, np.ndarray] = {}

    def steps(self, tau: float, h: float, k: int, zk: np.ndarray) -> np.ndarray:
        return self.aug.steps(h, k, zk)

    def bound_terms(self, tau: float, zk: np.ndarray):
        """``guard_bounds.BoundTerms`` of the guards from the state zk at tau."""
        if not isinstance(self.kern.bounds, SplitBounds):
            self.kern.bounds = SplitBounds(self.aug.propagator, self.kern.G)
        return self.kern.bounds.terms(zk)

    def step_bound3(self, tau: float, h: float, zk: np.ndarray, Z: np.ndarray) -> np.ndarray:
        """Per step of a batch (from zk at tau to Z[-1]), the bound of each guard's third
        derivative over it (``guard_bounds``), (k, guards)."""
        return self.kern.bounds.step_bound3(np.vstack([zk[None], Z[:-1]]), h)

    def _z(self, tau: float) -> np.ndarray:
        if tau not in self._states:
            self._states[tau] = self.aug.propagate(tau, self.z) if tau else self.z
        return self._states[tau]

    def at(self, tau: float) -> np.ndarray:
        """The walked state at tau."""
        return self._z(tau)

    def curve(self, i: int, on_boundary: bool = False):
        rows = self.rows[i]
        return lambda tau: rows @ self._z(tau)

    def event(self, tau: float, row: int, t0: float) -> tuple[float, np.ndarray]:
        """(instant, exact state) of the event found at tau on guard `row`."""
        return tau, self.aug.propagate(tau, self.z)

    def polish(self, tau: float, row: int, t0: float, g_row, slope_row, S) -> tuple[float, np.ndarray]:
        """One Newton step on the exact guard g_row z[S] (slope slope_row z[S]) at tau."""
        z = self.aug.propagate(tau, self.z)
        zs = z[S]
        g, slope = float(g_row @ zs), float(slope_row @ zs)
        if slope < 0 and g != 0.0:
            step = -g / slope
            if abs(step) > 1e-16 * max(1.0, t0 + tau) and tau + step > 0:
                tau += step
                z = self.aug.propagate(tau, self.z)
        return tau, z


class _ModalWalk(_ExactWalk):
    """Bracketing on the guards' modal form (``guard_curves``). A guard that starts on its
    boundary (just switched) is followed on the exact propagation, where its first values are
    far below the modal form's rounding; the state at an event is propagated exactly, and the
    instant polished by a Newton step on the exact guard."""

    def __init__(self, aug: AugmentedMode, kern: Kernel, c: np.ndarray, z: np.ndarray):
        super().__init__(aug, kern, z)
        cv = kern.curves
        self.cv, self.c = cv, c
        self.G, self.GM = cv.G, cv.GM
        self.both, self.size = np.vstack([cv.both, kern.GMM[:, cv.S]]), kern.size[:, cv.S]
        self.start = z[cv.S]
        self.chunk = MODAL_CHUNK

    def steps(self, tau: float, h: float, k: int, zk: np.ndarray) -> np.ndarray:
        return self.cv.states(self.c, tau + h * np.arange(1, k + 1))

    def bound_terms(self, tau: float, zk: np.ndarray):
        """``guard_bounds.BoundTerms`` of the guards at tau, from the modal coordinates."""
        if not isinstance(self.kern.bounds, ModalBounds):
            self.kern.bounds = ModalBounds(self.cv)
        return self.kern.bounds.terms(self.c, tau)

    def step_bound3(self, tau: float, h: float, zk: np.ndarray, Z: np.ndarray) -> np.ndarray:
        """As for the exact walk, from the modal coordinates at each step's start."""
        return self.kern.bounds.step_bound3(self.c, tau + h * np.arange(Z.shape[0]), h)

    def at(self, tau: float) -> np.ndarray:
        return self.cv.states(self.c, np.array([tau]))[0]

    def curve(self, i: int, on_boundary: bool = False):
        return super().curve(i, on_boundary=True) if on_boundary else self.cv.curve(self.c, i)

    def event(self, tau: float, row: int, t0: float) -> tuple[float, np.ndarray]:
        """(instant, exact state) of the event found at tau on guard `row`, polished by one
        Newton step on the exactly propagated guard (the modal root is within cond(V) eps of
        the exact one; the step makes the instant exact to rounding, which a fast network
        needs: at a kHz the root tolerance 1e-13 s is 1e-10 of a period, and an engagement
        that far off the crossing shows as a 1e-10 energy-balance residual)."""
        return self.polish(tau, row, t0, self.G[row], self.GM[row], self.cv.S)


def exact_chunk(aug: AugmentedMode) -> int:
    """Bracketing steps per batch on exact steps: CHUNK, fewer only where the arrays the
    propagator builds per batch (``Propagator.step_elements`` a step) would pass CHUNK_ELEMENTS.
    A many-sine mode is propagated with its sines split off, so a batch costs O(dim) a step,
    not a dim x dim matrix (a 400-sine road was walked one step at a time)."""
    return max(1, min(CHUNK, CHUNK_ELEMENTS // max(aug.propagator.step_elements, 1)))


def _drop(g: np.ndarray, tau: float, h: float) -> tuple[float, float, float, float] | None:
    """(a, b, g(a), g(b)) of the last grid step in which the guard values g (at tau, tau + h,
    ...) went from above zero to zero or below, if it stayed there since; else None."""
    above = np.flatnonzero(g > 0)
    if not above.size or above[-1] == g.size - 1:
        return None
    m = int(above[-1])
    return tau + m * h, tau + (m + 1) * h, float(g[m]), float(g[m + 1])


def _drop_root(curve, drop: tuple[float, float, float, float], t0: float) -> float:
    """The crossing inside the step (a, b, g(a) > 0, g(b) <= 0) where a guard went to zero."""
    a, b, ga, gb = drop
    return _newton_bisection(_value_and_slope(curve), a, b, 1e-13 * max(1.0, t0 + b), ga, gb)


def _value_and_slope(curve):
    """tau -> (g, g') of a curve giving (g, g', g'')."""
    def at(tau: float) -> tuple[float, float]:
        v = curve(tau)
        return float(v[0]), float(v[1])
    return at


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
        if abs(step) <= xtol:                # converged (tau + step may round back onto tau)
            return min(max(tau + step, lo), hi)
        new = tau + step
        if not lo < new < hi or abs(step) > 0.5 * (hi - lo):
            new = 0.5 * (lo + hi)
        if hi - lo <= xtol or abs(new - tau) <= xtol:
            return new
        tau = new
        g, dg = value_and_slope(tau)
    return hi


def _zero_tolerance(size: np.ndarray, w: np.ndarray, rel: float = ZERO) -> np.ndarray:
    """Size under which G_i w counts as zero, for one state w (-> per row) or a stack of states
    (k, dim) (-> (k, rows)): relative to the terms of the row, |G_i| |w|, and, as a floor for a
    guard whose terms all vanish at once (a sum of vanishing terms is rounding), 1e-3 of the
    terms of its rate over the mode's fastest time scale, |G_i M| |w| / rate (`size` holds
    both). The floor scales with the network: a nN m torque at a kHz is judged by its own
    sizes, not by the unit amplitude of the inputs' exosystem states."""
    return rel * (np.abs(w) @ size.T) + 1e-300
