"""Exact propagation z(t) = expm(M t) z0 of one mode, with the inputs' sines split off.

M = [[Mc, Gs], [0, Ss]]: the core c (the mode's stores, the node displacements, polynomial and
table inputs and any sine resonant with them) and the sine states s of the exosystem, one
(sin, cos) rotation block per angular frequency. For a sine not resonant with the core, the
forced response is exact from the mode's frequency response: Y with Mc Y - Y Ss = -Gs (column
pair k is [Re u, Im u], u = -(Mc - j w_k I)^-1 (g_sin + j g_cos)) makes w = y - Y xi obey
dw/dt = Mc w, so

    y(t) = expm(Mc t) (y0 - Y xi0) + Y xi(t),    xi(t) = rotations of xi0.

A step costs one exponential of the small core plus O(c K) for K sines, instead of an
exponential of size c + 2K: a 200-sine road no longer costs like a 400-state network. The
sines are rotated with exact cos/sin, which keeps long runs closer to the closed form: one
sine's RMS over [25, 40] s (tests/test_comfort.py) is within 1e-13 here, 3e-12 with one block
exponential; for a single sine the split costs about 40 % more time per event. Sines
whose shifted core matrix is ill-conditioned (resonance) stay in the core, where the block
exponential is exact for them too. Window integrals of z z^T are exact as well: Van Loan on
the core, closed forms for the sine products and for expm(Mc t) w0 times a sine.
"""
from __future__ import annotations

import math
from functools import cached_property
import numpy as np

from . import kernels
from .mode_moments import core_sine_integral as _core_sine_integral
from .moment_blocks import MomentParts
from .numeric_mode import norm_1
from .sine_products import SineProducts
from .unsplit_pieces import moment_cancels, state_cancels, unsplit_moments, unsplit_state, unsplit_steps

RESONANCE_COND = 1e5     # cond(Mc - j w I) above which a sine stays in the core (exact there)
EIGEN_COND = 1e3         # cond_1(V) of the core's eigenvectors above which expm is used
TRIG_TABLES = 32         # cos/sin tables of the sines' rotations kept per propagator (0: none)
TRIG_ELEMENTS = 16_384   # ... each of at most this many angles (a bracketing batch, not a long sampling)


def state_support(M: np.ndarray, rows: np.ndarray) -> np.ndarray:
    """Indices of the states that `rows` (over z) depend on along dz/dt = M z: their columns,
    closed under "feeds" (every state whose rate a kept state needs). The kept states form an
    invariant subsystem, so propagating or integrating only them is exact."""
    need = (rows != 0).any(axis=0) if rows.size else np.zeros(M.shape[0], dtype=bool)
    feeds = M != 0
    count = int(need.sum())
    while True:
        need = need | feeds[need].any(axis=0)
        grown = int(need.sum())
        if grown == count:
            return need.nonzero()[0]
        count = grown


class Propagator:
    """z(t) = expm(M t) z0 for dz/dt = M z, where M[sines, sines] holds rotation blocks."""

    def __init__(self, M: np.ndarray, sine_states: np.ndarray, omegas: np.ndarray):
        self.M, self.dim = M, M.shape[0]
        self._expm: dict[float, np.ndarray] = {}
        self._trig: dict[tuple[float, int], tuple[np.ndarray, np.ndarray]] = {}    # ``_rotated``
        self._restrictions: dict[bytes, _Restriction] = {}     # ``_part``, per states kept
        sine_states, omegas = np.asarray(sine_states, dtype=int), np.asarray(omegas, dtype=float)
        modal = self._modal_split(M, sine_states, omegas)
        if modal is not None:
            split, self.balanced, self.eigenbasis = modal     # the cached properties' values, given
        else:
            split = self._solvable(M, sine_states, omegas)
        self.split = split is not None
        if split is None:
            self.ci, self.si = np.arange(self.dim), np.zeros(0, dtype=int)
            self.omega, self.Y = np.zeros(0), np.zeros((self.dim, 0))
            self.Mc = M
        else:
            self.ci, self.si, self.omega, self.Y = split
            self.Mc = M[np.ix_(self.ci, self.ci)]

    # --- construction --------------------------------------------------------------------
    @staticmethod
    def _modal_split(M, sine_states, omegas):
        """Every sine split off through the core's eigenbasis (each resolvent is then a
        diagonal): (the split as for ``_solvable``, the balanced core, its eigenbasis), or None
        where that basis is not trusted or a sine may be near resonance, judged mode by mode:
        (|lam_k| + w) cond(V) / |lam_k - j w| <= RESONANCE_COND for every eigenvalue lam_k
        (then ``_solvable`` decides, sine by sine). Per mode, not with |B| for all: a stiff
        pole (1/RC = 1e9 1/s beside a 50 Hz drive) is no resonance, and keeping its sine in the
        exponential made a 100 pF capacitor's resistor power 26 % wrong."""
        si = sine_states[: 2 * omegas.size]
        ci = _complement(M.shape[0], si)
        if omegas.size == 0 or ci.size == 0:
            return None
        B, d = _balance(M[np.ix_(ci, ci)])
        basis = _eigenbasis(B)
        if basis is None:
            return None
        lam, V, Vinv = basis
        shift = lam[None, :] - 1j * omegas[:, None]                     # (sines, core)
        cond_v = norm_1(V) * norm_1(Vinv)
        if ((np.abs(lam)[None, :] + omegas[:, None]) * cond_v > RESONANCE_COND * np.abs(shift)).any():
            return None
        Gs = M[np.ix_(ci, si)]
        g = (Gs[:, 0::2] + 1j * Gs[:, 1::2]) / d[:, None]
        u = -d[:, None] * (V @ ((Vinv @ g) / shift.T))
        Y = np.empty((ci.size, si.size))
        Y[:, 0::2], Y[:, 1::2] = u.real, u.imag
        return (ci, si, omegas, Y), (B, d), basis

    @staticmethod
    def _solvable(M, sine_states, omegas):
        """(core indices, sine indices, their block frequencies, Y), or None if no sine splits off."""
        if omegas.size == 0:
            return None
        blocks = list(range(omegas.size))
        for _ in range(3):             # a sine moved to the core can shift another's conditioning
            si = np.concatenate([sine_states[2 * k: 2 * k + 2] for k in blocks]) if blocks else np.zeros(0, int)
            ci = _complement(M.shape[0], si)
            if not blocks:
                return None
            Mc, Gs = M[np.ix_(ci, ci)], M[np.ix_(ci, si)]
            B, d = _balance(Mc)
            Y = np.empty((ci.size, si.size))
            keep = []
            for j, k in enumerate(blocks):
                shifted = B - 1j * omegas[k] * np.eye(ci.size)
                if ci.size and np.linalg.cond(shifted) > RESONANCE_COND:
                    continue
                g = (Gs[:, 2 * j] + 1j * Gs[:, 2 * j + 1]) / d
                u = -d * np.linalg.solve(shifted, g) if ci.size else np.zeros(0, complex)
                Y[:, 2 * j], Y[:, 2 * j + 1] = u.real, u.imag
                keep.append(j)
            if len(keep) == len(blocks):
                return ci, si, omegas[blocks], Y
            blocks = [blocks[j] for j in keep]
        return None

    @cached_property
    def balanced(self) -> tuple[np.ndarray, np.ndarray]:
        """(B, d): the core in balanced coordinates, B = D^-1 Mc D."""
        return _balance(self.Mc)

    @cached_property
    def split_basis(self) -> np.ndarray:
        """z = basis [w; xi] (``_split_basis``), formed once."""
        return _split_basis(self)

    @cached_property
    def eigenvalues(self) -> np.ndarray:
        basis = self.eigenbasis if self.ci.size else None
        core = basis[0] if basis is not None else \
            np.linalg.eigvals(self.balanced[0]) if self.ci.size else np.zeros(0)
        return np.concatenate([core, 1j * self.omega, -1j * self.omega])

    # --- propagation ---------------------------------------------------------------------
    def core_expm(self, h: float) -> np.ndarray:
        """expm(Mc h), cached per step: from the core's eigenbasis where that is as exact as
        scipy's expm (``eigenbasis``), else scipy's expm."""
        if h not in self._expm:
            if len(self._expm) > 64:
                self._expm.clear()
            B, d = self.balanced
            basis = self.eigenbasis
            if basis is not None:
                lam, V, Vinv = basis
                E = np.real((V * np.exp(lam * h)) @ Vinv)
            else:
                from scipy.linalg import expm      # loaded on first propagation, not by `check`
                E = expm(B * h)
            self._expm[h] = d[:, None] * E / d[None, :]
        return self._expm[h]

    @cached_property
    def eigenbasis(self) -> tuple[np.ndarray, np.ndarray, np.ndarray] | None:
        """(lam, V, V^-1) of the balanced core B = V diag(lam) V^-1, or None. Kept only where
        V is well conditioned (cond <= EIGEN_COND) and B V = V diag(lam) holds to rounding;
        then V e^(lam t) V^-1 is within cond(V) eps of e^(B t), as exact as scipy's Pade
        expm or more (tests/test_guard_curves.py: 2e-16 where expm is off by 6e-14 against
        40 digits), and an exponential at a new step costs one exp of a vector. A Jordan block
        (a polynomial input, a free mass under a constant force, a resonance kept in the
        core) keeps expm."""
        return _eigenbasis(self.balanced[0])

    def rotate(self, xi: np.ndarray, t) -> np.ndarray:
        """Sine states after time t (scalar -> (2K,), array (k,) -> (k, 2K))."""
        return _rotate(self.omega, xi, t)

    @property
    def step_elements(self) -> int:
        """Numbers ``steps`` builds per step (its arrays are (k, this)): the state, and the
        core's complex modal coordinates; no dim x dim matrix per step (the core's exponential
        is formed once per step length)."""
        return self.dim + 2 * self.ci.size

    def _rotated(self, xi: np.ndarray, h: float, k: int) -> np.ndarray:
        """``rotate(xi, h * [1..k])`` (k > 0) or ``rotate(xi, h)`` (k = 0) with the cos/sin
        table of those angles kept per (h, k) (up to TRIG_TABLES tables of TRIG_ELEMENTS angles):
        the bracketing grid and the propagation reuse a few step lengths, and the table is the
        same numbers ``_rotate`` forms."""
        if self.omega.size <= 4 and k == 0 or not TRIG_TABLES or k * self.omega.size > TRIG_ELEMENTS:
            return self.rotate(xi, h if k == 0 else h * np.arange(1, k + 1))
        key = (h, k)
        table = self._trig.get(key)
        if table is None:
            if len(self._trig) >= TRIG_TABLES:
                self._trig.clear()
            ang = np.multiply.outer(h * np.arange(1, k + 1), self.omega) if k else h * self.omega
            table = self._trig[key] = (np.cos(ang), np.sin(ang))
        return _rotate_by(*table, xi)

    def propagate(self, h: float, z: np.ndarray) -> np.ndarray:
        """z(h) from z(0) = z."""
        if not self.split:
            return self.core_expm(h) @ z
        xi, y = z[self.si], z[self.ci]
        w = y - self.Y @ xi
        xi_h = self._rotated(xi, h, 0)
        out = np.empty_like(z)
        free = self.core_expm(h) @ w
        out[self.ci] = y_h = free + self.Y @ xi_h
        out[self.si] = xi_h
        if state_cancels(self, h, w, free, y, y_h):     # from rest near a resonance: unsplit
            return unsplit_state(self, h, z)
        return out

    def sampled_steps(self, h: float, k: int, z: np.ndarray) -> np.ndarray:
        """``steps`` for sampled outputs: states where the split form cancels (from rest near a
        resonance) redone unsplit, as ``propagate`` does (an event grid only brackets: ``steps``)."""
        out = self.steps(h, k, z)
        return unsplit_steps(self, h, z, out) if self.split else out

    def steps(self, h: float, k: int, z: np.ndarray) -> np.ndarray:
        """States at h, 2h, ..., kh from z, shape (k, dim): the core at all k times at once
        from its eigenbasis, else by repeated products with expm(Mc h)."""
        if not self.split:
            return self._core_steps(h, k, z)
        xi = z[self.si]
        w = z[self.ci] - self.Y @ xi
        Xi = self._rotated(xi, h, k)
        W = self._core_steps(h, k, w)
        out = np.empty((k, self.dim))
        out[:, self.ci] = W + Xi @ self.Y.T
        out[:, self.si] = Xi
        return out

    def _core_steps(self, h: float, k: int, w: np.ndarray) -> np.ndarray:
        """expm(Mc j h) w for j = 1..k, shape (k, core size)."""
        basis = self.eigenbasis
        if basis is not None:
            lam, V, Vinv = basis
            d = self.balanced[1]
            c = Vinv @ (w / d)
            return np.real((np.exp(np.multiply.outer(h * np.arange(1, k + 1), lam)) * c) @ V.T) * d
        E = self.core_expm(h)
        W = np.empty((k, w.size))
        for j in range(k):
            w = E @ w
            W[j] = w
        return W

    def phi(self, h: float) -> np.ndarray:
        """The dense transition matrix expm(M h)."""
        if not self.split:
            return self.core_expm(h)
        E = self.core_expm(h)
        R = np.zeros((self.si.size, self.si.size))
        c, s = np.cos(self.omega * h), np.sin(self.omega * h)
        i = np.arange(0, self.si.size, 2)
        R[i, i], R[i, i + 1], R[i + 1, i], R[i + 1, i + 1] = c, s, -s, c
        out = np.zeros((self.dim, self.dim))
        out[np.ix_(self.ci, self.ci)] = E
        out[np.ix_(self.ci, self.si)] = self.Y @ R - E @ self.Y
        out[np.ix_(self.si, self.si)] = R
        return out

    # --- window integrals ----------------------------------------------------------------
    def second_moment(self, z0: np.ndarray, T: float, keep: np.ndarray | None = None
                      ) -> tuple[np.ndarray, np.ndarray]:
        """Exact P = int_0^T z z^T dt and z(T). With `keep`, indices of z closed under M (no
        kept state depends on one left out: the node displacements feed nothing), P and z(T)
        of those states alone, from the same split restricted to them (smaller exponentials)."""
        part = self._part(keep)
        return _second_moment(part, z0 if part is self else z0[keep], T)

    def moment_parts(self, z0: np.ndarray, T: float, keep: np.ndarray | None = None, cross: bool = True
                     ) -> "MomentParts":
        """P = int_0^T u u^T dt over the split's own coordinates u = [w; xi] (z = basis u; of the
        states `keep`, as ``second_moment``) without the sine states' products, which a window
        sums over all its pieces at once (``SineProducts``) into the block P[n_core:, n_core:].
        A quadratic form of z is taken with its rows in u: a small difference of the forced
        response and the input (a capacitor that follows its source to 3e-6) is then formed
        once in the row, not out of the products of the large terms. `cross` False: a split
        piece's core-sine block is left to its mode's sum (``MomentParts.deferred``)."""
        part = self._part(keep)
        return _moment_parts(part, z0 if part is self else z0[keep], T, cross)

    def _part(self, keep: np.ndarray | None):
        """This propagator, or its restriction to the states `keep` (cached)."""
        if keep is None or keep.size >= self.dim:
            return self
        cache = self._restrictions
        part = cache.get(keep.tobytes())
        if part is None:
            part = cache[keep.tobytes()] = _Restriction(self, keep)
        return part


class _Restriction:
    """The states `keep` of a propagator alone, an invariant subsystem of its M, for the window
    integrals: the sine blocks of the split that it holds, the rows of Y of its core (Y of a
    subsystem is the restriction of Y: Mc Y - Y Ss = -Gs holds row by row over the kept core,
    and the columns of sines it does not hold vanish there), its core balanced anew."""
    eigenbasis = None

    @cached_property
    def split_basis(self) -> np.ndarray:
        """z = basis [w; xi] (``_split_basis``), formed once."""
        return _split_basis(self)

    def __init__(self, prop: Propagator, keep: np.ndarray):
        pos = np.full(prop.dim, -1)
        pos[keep] = np.arange(keep.size)
        self.dim = keep.size
        blocks = [k for k in range(prop.omega.size) if pos[prop.si[2 * k]] >= 0] if prop.split else []
        self.split = bool(blocks)
        if self.split:
            core = prop.ci[pos[prop.ci] >= 0]
            self.ci = pos[core]
            self.si = pos[np.concatenate([prop.si[2 * k: 2 * k + 2] for k in blocks])]
            self.omega = prop.omega[blocks]
            self.Y = prop.Y[np.ix_(np.flatnonzero(pos[prop.ci] >= 0),
                                   np.concatenate([np.arange(2 * k, 2 * k + 2) for k in blocks]))]
        else:
            core = keep
            self.ci, self.si = np.arange(keep.size), np.zeros(0, dtype=int)
            self.omega, self.Y = np.zeros(0), np.zeros((keep.size, 0))
        self.M = prop.M[np.ix_(keep, keep)]
        Mc = prop.M[np.ix_(core, core)]
        self.balanced = _balance(Mc) if core.size > 1 else (Mc.copy(), np.ones(core.size))   # 1 x 1: balanced


def _rotate(omega: np.ndarray, xi: np.ndarray, t) -> np.ndarray:
    """Sine states xi (sin, cos per block of angular frequency omega) after time t (scalar ->
    (2K,), array (k,) -> (k, 2K)): exact rotations."""
    if omega.size <= 4 and np.ndim(t) == 0:           # a few sines: scalar arithmetic
        out = []
        for w, sn, cs in zip(omega.tolist(), xi[0::2].tolist(), xi[1::2].tolist()):
            c, s = math.cos(w * t), math.sin(w * t)
            out += [sn * c + cs * s, cs * c - sn * s]
        return np.array(out)
    ang = np.multiply.outer(np.asarray(t, dtype=float), omega)
    return _rotate_by(np.cos(ang), np.sin(ang), xi)


def _rotate_by(c: np.ndarray, s: np.ndarray, xi: np.ndarray) -> np.ndarray:
    """Sine states xi rotated by the angles whose cos and sin are c, s ((..., K))."""
    sn, cs = xi[0::2], xi[1::2]
    out = np.empty(c.shape[:-1] + (xi.size,))
    out[..., 0::2] = sn * c + cs * s
    out[..., 1::2] = cs * c - sn * s
    return out


def _second_moment(p, z0: np.ndarray, T: float) -> tuple[np.ndarray, np.ndarray]:
    """Exact P = int_0^T z z^T dt and z(T) of a propagator or a restriction `p`."""
    parts = _moment_parts(p, z0, T)
    if parts.basis is None:
        return parts.P, parts.zT
    sines = SineProducts(parts.omega)
    sines.add(parts.start, parts.end, T)
    Q, nc = parts.P.copy(), parts.n_core
    Q[nc:, nc:] += sines.total()
    P = parts.basis @ Q @ parts.basis.T
    return 0.5 * (P + P.T), parts.zT


def _moment_parts(p, z0: np.ndarray, T: float, cross: bool = True) -> MomentParts:
    """P = int_0^T u u^T dt, u = [w; xi], but for the sine products, and z(T), of a propagator
    or a restriction `p`: Van Loan on the core's free response w = y - Y xi, closed forms for
    w times a sine (`cross` False: left to the mode's sum, ``MomentParts.deferred``)."""
    d = p.dim
    if T <= 0:
        return MomentParts(np.zeros((d, d)), None, z0.copy(), None, d, None, None, None)
    if not p.split:
        P, zT = _van_loan(*p.balanced, z0, T)
        return MomentParts(P, None, zT, None, d, None, None, None)
    Y = p.Y
    if p.eigenbasis is None and (compiled := kernels.moment_parts(p, z0, T, cross)) is not None:     # else numpy
        Pw, C, zT, start, end, w0, wT = compiled       # w0, w(T): the free response its Van Loan took
    else:
        xi0 = z0[p.si]
        w0 = z0[p.ci] - Y @ xi0
        Pw, wT = _van_loan(*p.balanced, w0, T)
        a = np.empty(xi0.size, complex)          # xi_i(t) = Re(a_i exp(j w_i t))
        a[0::2] = xi0[0::2] - 1j * xi0[1::2]
        a[1::2] = xi0[1::2] + 1j * xi0[0::2]
        C = _core_sine_integral(p, w0, wT, a, np.repeat(p.omega, 2), T) if cross else None
        xiT = _rotate(p.omega, xi0, T)
        zT = np.empty(d)
        zT[p.ci] = wT + Y @ xiT
        zT[p.si] = xiT
        start, end = a[0::2], xiT[0::2] - 1j * xiT[1::2]
    if moment_cancels(p, T, w0, wT, z0[p.ci], zT[p.ci]):
        return unsplit_moments(p, z0, T)     # from rest near a resonance: over z, unsplit
    return MomentParts(Pw, C if cross else None, zT, p.split_basis, Pw.shape[0], start, end, p.omega,
                       (p.ci, p.si, Y), None if cross else (p, w0, wT))


def _split_basis(p) -> np.ndarray:
    """(dim, dim): z = basis [w; xi], the core y = w + Y xi and the sine states as they are, of
    a propagator or a restriction `p` (kept as its ``split_basis``)."""
    nc = p.ci.size
    basis = np.zeros((p.dim, p.dim))
    basis[p.ci, np.arange(nc)] = 1.0
    basis[np.ix_(p.ci, nc + np.arange(p.si.size))] = p.Y
    basis[p.si, nc + np.arange(p.si.size)] = 1.0
    return basis


def _eigenbasis(B: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray] | None:
    """The balanced core's eigenbasis as ``Propagator.eigenbasis`` accepts it (cond_1(V) <=
    EIGEN_COND)."""
    return eigen_decomposition(B, EIGEN_COND)


def eigen_decomposition(B: np.ndarray, max_cond: float, residual: float = 1e-13
                        ) -> tuple[np.ndarray, np.ndarray, np.ndarray] | None:
    """(lam, V, V^-1) with B = V diag(lam) V^-1, or None unless cond_1(V) <= max_cond and
    B V = V diag(lam) holds to `residual` relative to |B| |V| (then V e^(lam t) V^-1 is within
    cond(V) eps of e^(B t))."""
    if B.size == 0:
        return None
    lam, V = np.linalg.eig(B)
    if not np.isfinite(lam).all():
        return None
    norm_v = norm_1(V)
    try:
        Vinv = np.linalg.inv(V)
    except np.linalg.LinAlgError:
        return None
    with np.errstate(over="ignore", invalid="ignore"):    # a defective B (a Jordan block): Vinv overflows
        cond = norm_v * norm_1(Vinv)
        if not (np.isfinite(cond) and cond <= max_cond):      # NaN (inv of a near-singular V) fails too
            return None
    if norm_1(B @ V - V * lam) > residual * max(norm_1(B) * norm_v, 1e-300):
        return None
    return lam, V, Vinv


def _complement(n: int, taken: np.ndarray) -> np.ndarray:
    """The indices 0, ..., n - 1 not in `taken`, in increasing order (``np.setdiff1d``'s)."""
    keep = np.ones(n, dtype=bool)
    keep[taken] = False
    return keep.nonzero()[0]


def _balance(M: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(B, d) with B = D^-1 M D, D = diag(d): the same dynamics with balanced scales (a tyre
    spring next to a body mass makes |M| far larger than its dynamics)."""
    if M.size == 0:
        return M.copy(), np.ones(M.shape[0])
    from scipy.linalg import matrix_balance
    B, (d, _) = matrix_balance(M, permute=False, separate=True)
    return B, d


def _van_loan(B: np.ndarray, scale: np.ndarray, z0: np.ndarray, T: float) -> tuple[np.ndarray, np.ndarray]:
    """Exact P = int_0^T z z^T dt and z(T) for dz/dt = M z, M = D B D^-1, D = diag(scale).

    In balanced coordinates, Van Loan's block exponential gives P over one step h short enough
    (|B| h <= 1/2) to be well conditioned; the steps are combined by binary doubling,
    P(2h) = P(h) + Phi P(h) Phi^T, so a long window costs O(log(T |B|)) matrix products."""
    d = B.shape[0]
    if d == 0:
        return np.zeros((0, 0)), z0.copy()
    w0 = z0 / scale
    if d == 1:                                   # closed form: z0^2 (e^{2 b T} - 1) / (2 b)
        b = float(B[0, 0])
        x = 2.0 * b * T
        growth = float(np.expm1(x) / x) if x != 0.0 else 1.0
        return np.array([[float(z0[0]) ** 2 * T * growth]]), scale * (float(np.exp(b * T)) * w0)
    if (compiled := kernels.van_loan(B, scale, z0, T)) is not None:      # else numpy (``kernels``)
        return compiled
    steps = max(1, int(np.ceil(T * np.linalg.norm(B, 1) / 0.5)))
    h = T / steps
    C = np.zeros((2 * d, 2 * d))
    C[:d, :d] = B
    size = float(np.linalg.norm(w0)) or 1.0    # linear in w0 w0^T: a unit w0 keeps expm's scaling (|w0| 1e8: 3e-6)
    C[:d, d:] = np.outer(w0 / size, w0 / size)
    C[d:, d:] = -B.T
    from scipy.linalg import expm
    E = expm(C * h)
    Phi = E[:d, :d]
    Ph = size * size * (E[:d, d:] @ Phi.T)       # int over [0, h] of w w^T
    P, Phi_acc = np.zeros((d, d)), np.eye(d)     # accumulated over the steps taken so far
    A, S = Phi, Ph                               # 2^j steps: transition and integral
    n = steps
    while n:
        if n & 1:
            P = P + Phi_acc @ S @ Phi_acc.T
            Phi_acc = A @ Phi_acc
        n >>= 1
        if n:
            S = S + A @ S @ A.T
            A = A @ A
    P = scale[:, None] * P * scale[None, :]
    return 0.5 * (P + P.T), scale * (Phi_acc @ w0)
