"""Pieces where the split form cancels, taken unsplit by Taylor steps.

The propagator writes the core as y = w + Y xi (the free response w = expm(Mc t) (y0 - Y xi0)
plus the sines' forced response). Where y is small against both terms, the sum cancels: from
rest w0 = -Y xi0 exactly, and near a resonance |Y| ~ 1 / |lambda - j w| is large, so a mass on a
spring driven at 0.96 of its natural frequency had its state 7e-11 off after 1 ms and its
window energy 5 % off (the quadratic forms cancel to the square). Per core state i the ratio

    rho_i = (|w_i(0)| + |w_i(T)|) / (|y_i(0)| + |y_i(T)|)

bounds the digits the sum loses (a state carries about rho eps of rounding, a quadratic form
of the window rho^2 eps). Where rho exceeds STATE_RHO (a state) or MOMENT_RHO (a window
moment) the piece is taken from the unsplit system dy/dt = Mc y + Gs xi, d(xi)/dt = S xi
(balanced core, the sines as they are) by Taylor steps of reach (|B| + max w) h <= STEP_REACH:
every term of such a series is a product of the inputs and the matrix entries with no
subtraction of large terms, so each state and each entry of int z z^T dt = h C^T H C (C the
step's Taylor coefficients, H_jl = 1 / (j + l + 1)) is exact to rounding of itself. The sines'
states at the step ends are the exact rotations. A piece that needs more than STEP_BUDGET
steps x states keeps the split form (a long piece of a many-sine road; its cancellation is
mild there: rho <= 10 on the 2-DOF car's window).
"""
from __future__ import annotations

import math
import weakref

import numpy as np

from .moment_blocks import MomentParts

STATE_LIMIT = 100.0     # rho (1 + r T) above which a state is redone unsplit (its rounding > ~2e-14)
MOMENT_LIMIT = 100.0    # rho^2 (1 + r T) above which a window moment is redone unsplit (likewise)
STEP_REACH = 0.5        # r h of one Taylor step, r = |B|_inf + max w
TAIL = 1e-34            # a step keeps the terms j with (r h)^j / j! above this (the leading
                        # term of a state from rest can be a few orders in: its own rounding then)
MAX_TERMS = 40
WORK_BUDGET = 2 ** 18   # multiply-adds of an unsplit piece above which the split form is kept


def cancels(w0: np.ndarray, w1: np.ndarray, y0: np.ndarray, y1: np.ndarray, limit: float) -> bool:
    """Whether some core state y = w + Y xi has rho_i > limit over a piece (ends 0 and 1)."""
    if w0.size > 32:
        return bool(np.any(np.abs(w0) + np.abs(w1) > limit * (np.abs(y0) + np.abs(y1))))
    for a, b, c, d in zip(w0.tolist(), w1.tolist(), y0.tolist(), y1.tolist()):   # a few states: scalars
        if abs(a) + abs(b) > limit * (abs(c) + abs(d)):
            return True
    return False


def cancelling_rows(w0: np.ndarray, W: np.ndarray, y0: np.ndarray, Y: np.ndarray, limit) -> np.ndarray:
    """Indices of the rows of W (free responses) and Y (core states) whose piece from the start
    (w0, y0) has rho_i > limit (a number, or one per row) for some state i."""
    limit = np.reshape(limit, (-1, 1)) if np.ndim(limit) else limit
    bad = np.abs(w0)[None, :] + np.abs(W) > limit * (np.abs(y0)[None, :] + np.abs(Y))
    return np.flatnonzero(bad.any(axis=1))


def state_cancels(p, T: float, w0, w1, y0, y1) -> bool:
    """Whether the split form's state of `p` after T [s] from (w0, y0) to (w1, y1) carries more
    rounding than STATE_LIMIT eps (rho (1 + r T): the free response's phase error grows with
    T) and the piece is affordable unsplit."""
    u = _unsplit(p)
    return cancels(w0, w1, y0, y1, STATE_LIMIT / (1.0 + u.rate * T)) and u.affordable(T, False)


def moment_cancels(p, T: float, w0, w1, y0, y1) -> bool:
    """Whether a window moment of `p` over T [s] (ends as ``state_cancels``) carries more than
    MOMENT_LIMIT eps (rho^2 (1 + r T)) and the piece is affordable unsplit."""
    u = _unsplit(p)
    return cancels(w0, w1, y0, y1, math.sqrt(MOMENT_LIMIT / (1.0 + u.rate * T))) and u.affordable(T, True)


def _terms(reach: float) -> int:
    """Taylor terms of a step of this reach: the first j >= 4 with reach^j / j! <= TAIL."""
    j, term = 0, 1.0
    while j < 4 or (term > TAIL and j < MAX_TERMS):
        j += 1
        term *= reach / j
    return j


class _Unsplit:
    """The unsplit system of a split propagator or restriction `p` in balanced core coordinates:
    B = D^-1 Mc D, G = D^-1 Gs, the sines' angular frequencies, and the rate that sets a step."""

    def __init__(self, p):
        self.B, self.d = p.balanced
        self.G = p.M[np.ix_(p.ci, p.si)] / self.d[:, None]
        self.omega, self.ci, self.si, self.dim = p.omega, p.ci, p.si, p.dim
        self.rate = float(np.linalg.norm(self.B, np.inf)) + float(np.max(self.omega, initial=0.0))

    def affordable(self, T: float, moments: bool) -> bool:
        """Whether a piece of length T [s] costs at most WORK_BUDGET unsplit (its Taylor steps,
        each terms x (core x (core + sines)), and (`moments`) x dim^2 more for int z z^T)."""
        n = max(1.0, math.ceil(self.rate * T / STEP_REACH))
        nc = self.ci.size
        per_term = nc * self.dim + (self.dim * self.dim if moments else 0)
        return n * _terms(self.rate * T / n) * per_term <= WORK_BUDGET

    def coefficients(self, yb: np.ndarray, xi: np.ndarray, h: float) -> np.ndarray:
        """(terms, dim): the Taylor terms c_j h^j over [balanced core, sines] of a step of
        length h [s] from (yb, xi); a sine block's j-th term is (w h)^j / j! turned by j pi / 2."""
        nc = self.ci.size
        j = np.arange(_terms(self.rate * h) + 1)
        fact = np.cumprod(np.maximum(j, 1).astype(float))
        scale = np.power.outer(self.omega * h, j).T / fact[:, None]                # (terms, K)
        turn = j % 4
        sn, cs = xi[0::2], xi[1::2]
        sign_s = np.where(turn[:, None] < 2, 1.0, -1.0)
        odd = (turn % 2 == 1)[:, None]
        C = np.empty((j.size, nc + xi.size))
        X = C[:, nc:]
        X[:, 0::2] = scale * np.where(odd, cs, sn) * sign_s                         # sn^(j): sn, cs, -sn, -cs
        X[:, 1::2] = scale * np.where(odd, -sn, cs) * sign_s                        # cs^(j): cs, -sn, -cs, sn
        forcing = h * (X @ self.G.T)                                               # (terms, core)
        Bh = h * self.B
        y = yb
        for k in range(j.size):
            C[k, :nc] = y
            y = (Bh @ y + forcing[k]) / (k + 1)
        return C

    def rotated(self, xi: np.ndarray, t) -> np.ndarray:
        """Sine states xi after the times t [s] ((k,) -> (k, 2K)): exact rotations."""
        ang = np.multiply.outer(np.atleast_1d(np.asarray(t, dtype=float)), self.omega)
        c, s = np.cos(ang), np.sin(ang)
        out = np.empty(ang.shape[:-1] + (xi.size,))
        out[:, 0::2] = xi[0::2] * c + xi[1::2] * s
        out[:, 1::2] = xi[1::2] * c - xi[0::2] * s
        return out

    def states(self, z: np.ndarray, times: np.ndarray) -> np.ndarray:
        """z at the increasing times > 0 [s] from z at 0, (k, dim): Taylor steps of reach <=
        STEP_REACH, each evaluated at every requested time it spans."""
        nc, reach = self.ci.size, STEP_REACH / max(self.rate, 1e-300)
        out = np.empty((times.size, self.dim))
        out[:, self.si] = self.rotated(z[self.si], times)
        anchor, yb, xi, i = 0.0, z[self.ci] / self.d, z[self.si], 0
        while i < times.size:
            span = np.searchsorted(times, anchor + reach, side="right")
            if span == i:                                    # no time within reach: step on
                h = reach
                C = self.coefficients(yb, xi, h)
                anchor, yb = anchor + h, C[:, :nc].sum(axis=0)
                xi = self.rotated(z[self.si], anchor)[0]
                continue
            h = float(times[span - 1] - anchor)
            if h > 0:
                C = self.coefficients(yb, xi, h)
                s = (times[i:span] - anchor) / h
                out[i:span, self.ci] = (np.power.outer(s, np.arange(C.shape[0])) @ C[:, :nc]) * self.d
            else:                                            # times at the anchor itself
                out[i:span, self.ci] = yb * self.d
            anchor, i = float(times[span - 1]), span
            yb, xi = out[span - 1, self.ci] / self.d, out[span - 1, self.si]
        return out

    def moments(self, z: np.ndarray, T: float) -> tuple[np.ndarray, np.ndarray]:
        """z(T) from z and int_0^T u u^T dt over u = [balanced core, sines], by Taylor steps."""
        nc = self.ci.size
        n = max(1, math.ceil(self.rate * T / STEP_REACH))
        h = T / n
        yb, xi0 = z[self.ci] / self.d, z[self.si]
        xi = xi0
        P = np.zeros((self.dim, self.dim))
        for k in range(n):
            C = self.coefficients(yb, xi, h)
            j = np.arange(C.shape[0])
            P += h * (C.T @ (1.0 / (j[:, None] + j[None, :] + 1.0)) @ C)
            yb = C[:, :nc].sum(axis=0)
            xi = self.rotated(xi0, (k + 1) * h)[0]
        zT = np.empty_like(z)
        zT[self.ci], zT[self.si] = yb * self.d, xi
        return zT, P


_CACHE: "weakref.WeakKeyDictionary[object, _Unsplit]" = weakref.WeakKeyDictionary()


def _unsplit(p) -> _Unsplit:
    u = _CACHE.get(p)
    if u is None:
        u = _CACHE[p] = _Unsplit(p)
    return u


def unsplit_state(p, h: float, z: np.ndarray) -> np.ndarray:
    """z(h) of the split propagator `p` from z, unsplit (Taylor steps)."""
    return _unsplit(p).states(z, np.array([h]))[0]


def unsplit_steps(p, h: float, w: np.ndarray, W: np.ndarray, z: np.ndarray, split: np.ndarray) -> np.ndarray:
    """``Propagator.steps`` from z (w its free response, W that at the steps) with the states of
    `split` (the split form's, (k, dim)) where it cancels (``state_cancels``) redone unsplit, up
    to the last."""
    u = _unsplit(p)
    k = split.shape[0]
    bad = cancelling_rows(w, W, z[p.ci], split[:, p.ci], STATE_LIMIT / (1.0 + u.rate * h * np.arange(1, k + 1)))
    if not bad.size or not u.affordable((bad[-1] + 1) * h, False):
        return split
    rows = int(bad[-1]) + 1
    out = split.copy()
    out[:rows] = u.states(z, h * np.arange(1, rows + 1))
    return out


def unsplit_moments(p, z0: np.ndarray, T: float) -> MomentParts:
    """The window moment of a piece of `p` from z0 over T [s] over z itself (no basis: rows are
    taken over z), unsplit."""
    u = _unsplit(p)
    zT, Pu = u.moments(z0, T)
    scale = np.concatenate([u.d, np.ones(u.si.size)])
    order = np.concatenate([u.ci, u.si])
    P = np.empty((u.dim, u.dim))
    P[np.ix_(order, order)] = scale[:, None] * Pu * scale[None, :]
    P = 0.5 * (P + P.T)
    return MomentParts(P, None, zT, None, u.dim, None, None, None)
