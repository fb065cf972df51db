"""Pieces where the split form cancels, taken unsplit by Taylor steps.

The propagator writes the core as y = w + Y xi (the free response w = expm(Mc t) (y0 - Y xi0)
plus the sines' forced response). Where y is small against both terms, the sum cancels: from
rest w0 = -Y xi0 exactly, and near a resonance |Y| ~ 1 / |lambda - j w| is large, so a mass on a
spring driven at 0.96 of its natural frequency had its state 7e-11 off after 1 ms and its
window energy 5 % off (the quadratic forms cancel to the square). Per core state i the ratio

    rho_i = (|w_i(0)| + |w_i(T)|) / (|y_i(0)| + |y_i(T)|)

bounds the digits the sum loses: a state carries about rho (1 + r T) eps of rounding (the
free response's phase error grows with r T, r = |B|_inf + max w of the balanced core B, and the
cancellation multiplies it), a quadratic form of the window rho^2 eps more than it would without
the cancellation. Where a state's exceeds STATE_LIMIT eps (1000 eps ~ 2e-13: 12.6 digits kept)
or rho exceeds MOMENT_RHO (10: a window moment loses two digits, ~2e-14, under the engine's
1e-13 for powers and the energy balance), the piece is taken from the unsplit system
dy/dt = Mc y + Gs xi, d(xi)/dt = S xi (balanced core, the sines as they are) by Taylor steps
of reach r h <= STEP_REACH: every term of such a series is a product of the inputs and the
matrix entries with no subtraction of large terms, so each state and each
entry of int z z^T dt = h C^T H C (C the step's Taylor terms, H_jl = 1 / (j + l + 1)) is exact
to rounding of itself. The sines' states at the step ends are the exact rotations. A piece
that would cost more than WORK_BUDGET multiply-adds keeps the split form (a long piece of a
many-sine road, whose cancellation is mild: rho <= 22 on the 2-DOF car's 100-sine road).
"""
from __future__ import annotations

import math
import weakref

import numpy as np

from .moment_blocks import MomentParts

STATE_LIMIT = 1000.0    # rho (1 + r T) above which a state is redone unsplit (its rounding > ~2e-13)
MOMENT_RHO = 10.0       # rho above which a window moment is redone unsplit (rho^2 = 100: two
                        # digits lost to the cancellation itself, ~2e-14 of the piece's energies)
STEP_REACH = 0.5        # r h of one Taylor step, r = |B|_inf + max w
TAIL = 1e-34            # a step keeps the terms j with (r h)^j / j! above this (the leading
                        # term of a state from rest can be a few orders in: its own rounding then)
MAX_TERMS = 40
WORK_BUDGET = 2 ** 21   # multiply-adds of an unsplit piece above which the split form is kept
STEP_OVERHEAD = 2000    # multiply-adds a Taylor term costs in numpy's call overhead (~1 us)


def cancels(w0: np.ndarray, w1: np.ndarray, y0: np.ndarray, y1: np.ndarray, limit: float) -> bool:
    """Whether some core state y = w + Y xi has rho_i > limit over a piece (ends 0 and 1)."""
    if w0.size > 32:
        return bool(np.any(np.abs(w0) + np.abs(w1) > limit * (np.abs(y0) + np.abs(y1))))
    for a, b, c, d in zip(w0.tolist(), w1.tolist(), y0.tolist(), y1.tolist()):   # a few states: scalars
        if abs(a) + abs(b) > limit * (abs(c) + abs(d)):
            return True
    return False


def state_cancels(p, T: float, w0, w1, y0, y1) -> bool:
    """Whether the split form's state of `p` after T [s] from (w0, y0) to (w1, y1) carries more
    rounding than STATE_LIMIT eps (rho (1 + r T): the free response's phase error grows with
    r T, the cancellation multiplies it), with rho >= MOMENT_RHO (below, the unsplit walk's own
    rounding, an eps a step, is no better on a long piece), and is affordable unsplit."""
    if not cancels(w0, w1, y0, y1, MOMENT_RHO):        # the least limit: most pieces stop here
        return False
    u = _unsplit(p)
    limit = STATE_LIMIT / (1.0 + u.rate * T)
    return (limit <= MOMENT_RHO or cancels(w0, w1, y0, y1, limit)) and u.affordable(T, False)


def moment_cancels(p, T: float, w0, w1, y0, y1) -> bool:
    """Whether a window moment of `p` over T [s] (ends as ``state_cancels``) cancels by rho >
    MOMENT_RHO and is affordable unsplit."""
    return cancels(w0, w1, y0, y1, MOMENT_RHO) and _unsplit(p).affordable(T, True)


def moment_affordable(p, T: float) -> bool:
    """Whether a window moment of `p` over T [s] is affordable unsplit (``moment_cancels`` of a
    piece already known to cancel), without forming the unsplit system."""
    return _affordable(unsplit_rate(p), p.dim, T, True)


def unsplit_rate(p) -> float:
    """The rate r = |B|_inf + max w [1/s] of `p`'s unsplit system (its Taylor steps' reach is
    r h), without forming that system."""
    u = _UNSPLIT.get(p)
    return u.rate if u is not None else _rate(p.balanced[0], p.omega)


def _rate(B: np.ndarray, omega: np.ndarray) -> float:
    """r = |B|_inf + max w of a balanced core B and its sines (``_Unsplit``)."""
    return float(np.linalg.norm(B, np.inf)) + float(np.max(omega, initial=0.0))


def _affordable(rate: float, dim: int, T: float, moments: bool) -> bool:
    """``_Unsplit.affordable`` of a system of this rate [1/s] and size."""
    n = max(1.0, math.ceil(rate * T / STEP_REACH))
    per_term = dim ** 2 * (2 if moments else 1) + STEP_OVERHEAD
    return n * _terms(rate * T / n) * per_term <= WORK_BUDGET


def _terms(reach: float) -> int:
    """Taylor terms of a step of this reach: the first j >= 4 with reach^j / j! <= TAIL."""
    j, term = 0, 1.0
    while j < 4 or (term > TAIL and j < MAX_TERMS):
        j += 1
        term *= reach / j
    return j


class _Unsplit:
    """The unsplit system of a split propagator or restriction `p` over u = [balanced core,
    sines] (z[order] = scale u): A = [[B, D^-1 Gs], [0, S]] with B = D^-1 Mc D, and the rate
    r = |B|_inf + max w that sets a step (the coupling D^-1 Gs enters each term once: no rate)."""

    def __init__(self, p):
        B, d = p.balanced
        nc, ns = p.ci.size, p.si.size
        self.A = np.zeros((nc + ns, nc + ns))
        self.A[:nc, :nc] = B
        self.A[:nc, nc:] = p.M[np.ix_(p.ci, p.si)] / d[:, None]
        self.A[nc:, nc:] = p.M[np.ix_(p.si, p.si)]
        self.order, self.scale = np.concatenate([p.ci, p.si]), np.concatenate([d, np.ones(ns)])
        self.nc, self.omega, self.dim = nc, p.omega, p.dim
        self.rate = _rate(B, self.omega)

    def affordable(self, T: float, moments: bool) -> bool:
        """Whether a piece of length T [s] costs at most WORK_BUDGET unsplit: its Taylor steps,
        each terms x (dim^2 + STEP_OVERHEAD) multiply-adds (twice the dim^2 with `moments`)."""
        return _affordable(self.rate, self.dim, T, moments)

    def series(self, v: np.ndarray, h: float) -> np.ndarray:
        """(terms, dim): the Taylor terms (h A)^j v / j! of a step of length h [s] from u = v."""
        n = _terms(self.rate * h) + 1
        C = np.empty((n, v.size))
        C[0] = v
        hA = h * self.A
        for j in range(1, n):
            np.dot(hA, C[j - 1], out=C[j])
            C[j] *= 1.0 / j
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
        """z at the increasing times >= 0 [s] from z at 0, (k, dim): Taylor steps of reach <=
        STEP_REACH, each evaluated at every requested time it spans."""
        nc, reach = self.nc, STEP_REACH / max(self.rate, 1e-300)
        v = z[self.order] / self.scale
        xi0 = v[nc:].copy()
        U = np.empty((times.size, self.dim))
        anchor, i = 0.0, 0
        while i < times.size:
            span = int(np.searchsorted(times, anchor + reach, side="right"))
            if span == i:                                    # no time within reach: step on
                anchor += reach
                v = self.series(v, reach).sum(axis=0)
                v[nc:] = self.rotated(xi0, anchor)[0]
                continue
            h = float(times[span - 1] - anchor)
            if h > 0:
                C = self.series(v, h)
                U[i:span] = np.power.outer((times[i:span] - anchor) / h, np.arange(C.shape[0])) @ C
            else:                                            # times at the anchor itself
                U[i:span] = v
            U[i:span, nc:] = self.rotated(xi0, times[i:span])
            anchor, i, v = float(times[span - 1]), span, U[span - 1]
        out = np.empty_like(U)
        out[:, self.order] = U * self.scale
        return out

    def moments(self, z: np.ndarray, T: float) -> tuple[np.ndarray, np.ndarray]:
        """z(T) from z and int_0^T u u^T dt (u as ``A``), by Taylor steps: per step h C^T H C,
        H_jl = 1 / (j + l + 1)."""
        nc = self.nc
        n = max(1, math.ceil(self.rate * T / STEP_REACH))
        h = T / n
        v = z[self.order] / self.scale
        xi0 = v[nc:].copy()
        P = np.zeros((self.dim, self.dim))
        for k in range(n):
            C = self.series(v, h)
            j = np.arange(C.shape[0])
            P += h * (C.T @ (1.0 / (j[:, None] + j[None, :] + 1.0)) @ C)
            v = C.sum(axis=0)
            v[nc:] = self.rotated(xi0, (k + 1) * h)[0]
        zT = np.empty_like(z)
        zT[self.order] = v * self.scale
        return zT, P


_UNSPLIT: "weakref.WeakKeyDictionary[object, _Unsplit]" = weakref.WeakKeyDictionary()


def _unsplit(p) -> _Unsplit:
    """The unsplit system of `p`, kept while `p` lives (formed at its first check)."""
    u = _UNSPLIT.get(p)
    if u is None:
        u = _UNSPLIT[p] = _Unsplit(p)
    return u


def unsplit_state(p, h: float, z: np.ndarray) -> np.ndarray:
    """z(h) of the split propagator `p` from z, unsplit (Taylor steps)."""
    u = _unsplit(p)
    if u.rate * h > STEP_REACH:
        return u.states(z, np.array([h]))[0]
    v = u.series(z[u.order] / u.scale, h).sum(axis=0)        # one step (most pieces: an event's Newton)
    v[u.nc:] = u.rotated(z[p.si], h)[0]
    out = np.empty_like(z)
    out[u.order] = v * u.scale
    return out


def unsplit_steps(p, h: float, z: np.ndarray, split: np.ndarray) -> np.ndarray:
    """``Propagator.steps`` from z, the split form's states `split` ((k, dim)) redone unsplit
    where the span [0, k h] cancels (``state_cancels`` on its ends, as one piece)."""
    k = split.shape[0]
    y, y_end = z[p.ci], split[-1, p.ci]
    w, w_end = y - p.Y @ z[p.si], y_end - p.Y @ split[-1, p.si]
    if not state_cancels(p, k * h, w, w_end, y, y_end):
        return split
    return _unsplit(p).states(z, h * np.arange(1, k + 1))


def unsplit_moments(p, z0: np.ndarray, T: float) -> MomentParts:
    """The window moment of a piece of `p` from z0 over T [s] over z itself (no basis: rows are
    taken over z), unsplit."""
    u = _unsplit(p)
    zT, Pu = u.moments(z0, T)
    P = np.empty((u.dim, u.dim))
    P[np.ix_(u.order, u.order)] = u.scale[:, None] * Pu * u.scale[None, :]
    return MomentParts(0.5 * (P + P.T), None, zT, None, u.dim, None, None, None)
