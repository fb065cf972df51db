"""Bounds on a guard's derivatives along one mode, the bracketing step they give, and the floor
under a guard between two grid points (event location, ``event_location``).

Along a mode a guard is g(tau) = G z(tau). With the inputs' sines split off (``propagator``),
z = [w + Y xi; xi] with w(tau) = expm(Mc tau) w0, so g = r w + q xi (r = G_core,
q = G_core Y + G_sines) and, for tau in [0, L] from the state at tau = 0,

    |g^(p)(tau)| <= sum_j |(r D V)_j c_j| |lam_j|^p e^(max(Re lam_j, 0) L)     (core)
                  + sum_k w_k^p |q_k| |xi_k|                                    (sines)

where Mc = D B D^-1 (balanced), B = V diag(lam) V^-1, c = V^-1 D^-1 w0, and |q_k|, |xi_k| are
the 2-norms of sine block k's pair (S on a block is w_k times a rotation by 90 degrees, so
S^p keeps |xi_k| w_k^p). Without a trusted eigenbasis the core term is
|(r D) B^p|_1 |D^-1 w0|_inf e^(max(mu, 0) L), mu the logarithmic inf-norm of B
(|e^(B t)|_inf <= e^(mu t)). On the guards' modal form (``guard_curves``) the bound is the
same sum over its exponentials. Each bound costs O(core + K) per guard.

Floor: with g, g', g'' exact at both ends a, b = a + h of a grid step and |g'''| <= B3 on it,
Taylor's theorem from a over [a, a + h/2] and from b over [b - h/2, b] gives

    g(a + s) >= g_a + g'_a s + g''_a s^2 / 2 - B3 s^3 / 6,
    g(b - s) >= g_b - g'_b s + g''_b s^2 / 2 - B3 s^3 / 6,

and the least of the two cubics over their halves (at the ends or a critical point) is a floor
under g on the whole step. A step whose floor is at or above minus the zero tolerance holds no
crossing; the others are searched by bisection (``event_location``).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

ORDERS = (0, 3)           # the derivative orders bounded: the guard itself (for its rate) and g'''
MAX_GROWTH = 1e3          # e^(max(Re lam, 0) L) above which a chunk's bound is not used


@dataclass
class BoundTerms:
    """|g^(p)| <= core[p] @ e^(rho L) + sines[p] over a chunk of length L, per guard: core[p]
    (guards, m) the modal magnitudes times |lam|^p, rho (m,) their growth rates [1/s], sines[p]
    (guards,) the sine part (constant along the mode)."""
    core: dict[int, np.ndarray]
    rho: np.ndarray
    sines: dict[int, np.ndarray]

    def at(self, p: int, length: float) -> np.ndarray | None:
        """The bound of |g^(p)| over [0, length] per guard, or None where growth makes it loose."""
        growth = np.exp(np.minimum(self.rho * length, 700.0))
        if growth.size and float(growth.max()) > MAX_GROWTH:
            return None
        return self.core[p] @ growth + self.sines[p]

    def rate(self) -> float:
        """The guards' own rate [1/s] at the chunk's start: of the core part and of the sine
        part of each guard, (bound of the third derivative / bound of the value)^(1/3), their
        content weighted by amplitude; the largest (0 where a guard is identically zero).
        Taken part by part, so a loose core bound cannot hide a fast drive."""
        rates = [0.0]
        for b0, b3 in ((self.core[0].sum(axis=1), self.core[3].sum(axis=1)), (self.sines[0], self.sines[3])):
            ok = b0 > 0
            rates.append(float(np.max(np.cbrt(b3[ok] / b0[ok]), initial=0.0)))
        return max(rates)


class SplitBounds:
    """Per-mode data of the bounds on the split propagator (exact walk): the guard rows over
    the core and their sine blocks' norms. `tight`: from the core's eigenbasis; the logarithmic
    norm's bound (no eigenbasis: a Jordan block) holds, but one unit state beside nN m guards
    makes it so loose that the walk does not certify steps with it (the ladder's step there)."""

    def __init__(self, prop, G: np.ndarray):
        self.prop = prop
        ci, si = prop.ci, prop.si
        Gc = G[:, ci]
        q = Gc @ prop.Y + G[:, si]
        self.q_norm = np.hypot(q[:, 0::2], q[:, 1::2])                      # (guards, K)
        self.omega_p = {p: prop.omega ** p for p in ORDERS}
        B, d = prop.balanced
        basis = prop.eigenbasis if ci.size else None
        self.rd = Gc * d[None, :] if ci.size else Gc
        if basis is not None:
            lam, V, Vinv = basis
            self.modal = (np.abs(self.rd @ V), np.abs(lam), np.maximum(lam.real, 0.0), Vinv)
            self.lognorm = None
            self.tight = True
        else:
            self.modal, self.tight = None, not ci.size
            powers = {0: np.eye(B.shape[0]), 3: B @ B @ B}
            self.lognorm = ({p: np.abs(self.rd @ powers[p]).sum(axis=1) for p in ORDERS},
                            max(_log_norm(B), 0.0) if B.size else 0.0)

    def terms(self, z: np.ndarray) -> BoundTerms:
        """The bound terms from the state z at a chunk's start."""
        prop = self.prop
        xi = z[prop.si]
        x_norm = np.hypot(xi[0::2], xi[1::2])
        sines = {p: self.q_norm @ (self.omega_p[p] * x_norm) for p in ORDERS}
        if not prop.ci.size:
            return BoundTerms({p: np.zeros((self.q_norm.shape[0], 0)) for p in ORDERS}, np.zeros(0), sines)
        d = prop.balanced[1]
        w = (z[prop.ci] - prop.Y @ xi) / d
        if self.modal is not None:
            rdv, lam_abs, rho, Vinv = self.modal
            mag = rdv * np.abs(Vinv @ w)[None, :]
            return BoundTerms({p: mag * lam_abs[None, :] ** p for p in ORDERS}, rho, sines)
        norms, mu = self.lognorm
        w_inf = float(np.abs(w).max(initial=0.0))
        return BoundTerms({p: (norms[p] * w_inf)[:, None] for p in ORDERS}, np.array([mu]), sines)


    def step_bound3(self, states: np.ndarray, length: float) -> np.ndarray:
        """Bounds of |g'''| over [t, t + length] from the states at the starts t of a batch's
        steps ((k, dim) -> (k, guards)): each step its own, so a fast transient that has died
        out no longer loosens the later steps' floors."""
        prop = self.prop
        xi = states[:, prop.si]
        x_norm = np.hypot(xi[:, 0::2], xi[:, 1::2])
        out = (x_norm * self.omega_p[3]) @ self.q_norm.T
        if not prop.ci.size:
            return out
        w = (states[:, prop.ci] - xi @ prop.Y.T) / prop.balanced[1]
        if self.modal is not None:
            rdv, lam_abs, rho, Vinv = self.modal
            weight = np.abs(w @ Vinv.T) * (lam_abs ** 3 * np.exp(np.minimum(rho * length, 700.0)))
            return out + weight @ rdv.T
        norms, mu = self.lognorm
        return out + np.abs(w).max(axis=1)[:, None] * norms[3][None, :] * np.exp(min(mu * length, 700.0))


class ModalBounds:
    """Per-mode data of the bounds on the guards' modal form (``guard_curves``)."""
    tight = True

    def __init__(self, curves):
        GV = curves.G @ curves.V
        self.lam = curves.lam
        self.mag = np.abs(GV)
        self.lam_abs, self.rho = np.abs(curves.lam), np.maximum(curves.lam.real, 0.0)

    def step_bound3(self, c: np.ndarray, taus: np.ndarray, length: float) -> np.ndarray:
        """Bounds of |g'''| over [tau, tau + length] for each step start tau ((k,) -> (k, guards))."""
        weight = np.abs(np.exp(np.multiply.outer(taus, self.lam)) * c) * \
            (self.lam_abs ** 3 * np.exp(np.minimum(self.rho * length, 700.0)))
        return weight @ self.mag.T

    def terms(self, c: np.ndarray, tau: float) -> BoundTerms:
        """The bound terms at tau from the modal coordinates c at tau = 0."""
        mag = self.mag * np.abs(c * np.exp(self.lam * tau))[None, :]
        zero = np.zeros(mag.shape[0])
        return BoundTerms({p: mag * self.lam_abs[None, :] ** p for p in ORDERS}, self.rho, {p: zero for p in ORDERS})


def step_floor(g_a, d_a, e_a, g_b, d_b, e_b, h: float, bound3) -> np.ndarray:
    """A floor under each guard on each grid step [a, a + h] from its value, slope and
    curvature at both ends and a bound of |g'''| (arrays (steps, guards), bound3 (guards,))."""
    half = 0.5 * h
    cubic = bound3 * half ** 3 / 6.0           # each term at its worst over the half: a floor first
    quick = np.minimum(g_a - np.abs(d_a) * half + np.minimum(e_a, 0.0) * (0.5 * half * half),
                       g_b - np.abs(d_b) * half + np.minimum(e_b, 0.0) * (0.5 * half * half)) - cubic
    if np.all(quick >= 0):
        return quick
    both = _cubic_floor(np.stack([g_a, g_b]), np.stack([d_a, -d_b]), np.stack([e_a, e_b]), bound3, half)
    return np.minimum(both[0], both[1])


def _cubic_floor(g, d, e, b, length: float) -> np.ndarray:
    """min over s in [0, length] of g + d s + e s^2 / 2 - b s^3 / 6 (b >= 0): the least of its
    values at the ends and at the roots of d + e s - b s^2 / 2 (in the stable form), clipped
    into [0, length] (a clipped point is an end, so no point outside counts)."""
    def cubic(s):
        return g + s * (d + s * (0.5 * e - s * b / 6.0))
    out = np.minimum(g, cubic(length))
    root = np.sqrt(np.maximum(e * e + 2.0 * b * d, 0.0))      # a negative discriminant: no root
    big = e + np.copysign(root, e)
    for s in (big / np.where(b > 0, b, np.inf), -2.0 * d / np.where(big != 0, big, np.inf)):
        out = np.minimum(out, cubic(np.clip(s, 0.0, length)))
    return out


def scalar_floor(end_a: tuple, end_b: tuple, h: float, bound3: float) -> float:
    """``step_floor`` of one guard on one step, in scalar arithmetic (the bisection of
    ``event_location``): end_a, end_b = (g, g', g'') at a and b = a + h."""
    half = 0.5 * h
    (g_a, d_a, e_a), (g_b, d_b, e_b) = end_a, end_b
    return min(_scalar_cubic_floor(g_a, d_a, e_a, bound3, half), _scalar_cubic_floor(g_b, -d_b, e_b, bound3, half))


def scalar_slope_ceiling(end_a: tuple, end_b: tuple, h: float, bound3: float) -> float:
    """A ceiling over g' on the step [a, a + h] from g', g'' at both ends and |g'''| <= bound3
    (Taylor from each end over its half: a convex quadratic, largest at an end of the half).
    Below zero, g decreases on the whole step and crosses zero at most once."""
    half = 0.5 * h
    (_, d_a, e_a), (_, d_b, e_b) = end_a, end_b
    rise = 0.5 * bound3 * half * half
    return max(d_a, d_a + e_a * half + rise, d_b, d_b - e_b * half + rise)


def _scalar_cubic_floor(g: float, d: float, e: float, b: float, length: float) -> float:
    """``_cubic_floor`` of scalars."""
    def cubic(s):
        return g + s * (d + s * (0.5 * e - s * b / 6.0))
    out = min(g, cubic(length))
    root = math.sqrt(max(e * e + 2.0 * b * d, 0.0))
    big = e + math.copysign(root, e)
    for s in (big / b if b > 0 else 0.0, -2.0 * d / big if big != 0 else 0.0):
        out = min(out, cubic(min(max(s, 0.0), length)))
    return out


def _log_norm(B: np.ndarray) -> float:
    """The logarithmic inf-norm of B: max over rows of B_ii + sum_{j != i} |B_ij|."""
    off = np.abs(B).sum(axis=1) - np.abs(np.diag(B))
    return float(np.max(np.diag(B) + off))
