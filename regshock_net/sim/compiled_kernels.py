"""numba-compiled kernels of the event loop (the optional extra ``regshock_net[fast]``).

Imported only through ``kernels`` (which sets numba's disk cache first and decides when they
pay); never by ``regshock check`` or a short ``simulate``. Each function here has a numpy
counterpart that stays the reference: ``event_location.grid_step`` for ``grid_step`` and the
chunk loop of ``EventLocator.next_event`` for ``quiet_walk``.

A guard's values along a mode are an exponential polynomial over the mode's modal coordinates,
g(tau) = Re(sum_m GV[i, m] c_m e^(lam_m tau)) (the core's eigenbasis and one e^(j w tau) per
split sine; ``kernels.ModalGuards``), so the walk costs O(guards x modes) a grid point and no
state is formed.
"""
from __future__ import annotations

import math

import numpy as np
from numba import njit

QUIET_MARGIN = 1e-11   # a guard counts as clearly positive (or a slope as clearly signed) only above
                       # this fraction of the sum of its terms' magnitudes: far above rounding, so a
                       # chunk the kernel calls quiet is quiet for the numpy walk too


@njit(cache=True)
def grid_step(tau: float, fastest: float, min_real: float, lam_abs: np.ndarray,
              lam_real: np.ndarray) -> float:
    """``event_location.grid_step`` from the mode's eigenvalue magnitudes and real parts [1/s]
    and its ladder (largest |lambda|, least Re lambda)."""
    if lam_abs.size == 0:
        return np.inf
    if tau * min_real > -40.0:
        return 0.2 / fastest
    rate = 0.0
    for i in range(lam_abs.size):
        if lam_real[i] * tau > -40.0 and lam_abs[i] > rate:
            rate = lam_abs[i]
    rate = max(rate, 1e-9)
    h_min = 0.2 / fastest
    return h_min * 2.0 ** math.floor(math.log2(max(fastest / rate, 1.0)))


@njit(cache=True)
def quiet_walk(GV: np.ndarray, lam: np.ndarray, c: np.ndarray, tau_k: float, span: float, chunk: int,
               fastest: float, min_real: float, lam_abs: np.ndarray, lam_real: np.ndarray,
               dk: np.ndarray, peak: np.ndarray) -> tuple[float, np.ndarray]:
    """Walk the bracketing grid of ``next_event`` from tau_k [s] over chunks in which nothing can
    happen: every guard clearly positive at every grid point and no slope that could go from
    negative to positive (a dip). Returns (the start of the first chunk that is not quiet, or
    span; the guards' running maxima over the grid). GV: (2 guards, modes) rows of the guards
    and their slopes on the modal coordinates c, dk the slopes at tau_k."""
    r = GV.shape[0] // 2
    m = lam.size
    absGV = np.abs(GV)
    peak = peak.copy()
    d_prev = dk.copy()
    val = np.empty(2 * r)
    mag = np.empty(2 * r)
    gmax = np.empty(r)
    d_last = np.empty(r)
    e = np.empty(m, dtype=np.complex128)       # c e^(lam t) at the current grid point
    f = np.empty(m, dtype=np.complex128)       # e^(lam h): one grid step
    grow = np.empty(m)                         # e^(Re lam h)
    bound = np.empty(m)                        # the largest |e| over the chunk
    for q in range(m):                         # chained from here: k eps a step, far below the margin
        e[q] = c[q] * np.exp(lam[q] * tau_k)
    h_last = -1.0
    while tau_k < span:
        h = grid_step(tau_k, fastest, min_real, lam_abs, lam_real)
        left = span - tau_k
        if left <= h * (1 + 1e-9) or left - h < 1e-12 * span:
            h, k = left, 1
        else:
            k = int(min(chunk, max(1.0, math.floor(left / h - 1e-9))))
        if h != h_last:
            for q in range(m):
                f[q] = np.exp(lam[q] * h)
                grow[q] = math.exp(lam[q].real * h)
            h_last = h
        for q in range(m):
            bound[q] = abs(e[q]) * max(1.0, grow[q] ** k)
        for row in range(2 * r):               # the terms' size over the chunk, bounded once
            a = 0.0
            for q in range(m):
                a += absGV[row, q] * bound[q]
            mag[row] = a
        quiet = True
        for i in range(r):
            gmax[i] = -np.inf
            d_last[i] = d_prev[i]
        for j in range(k):
            for q in range(m):
                e[q] *= f[q]
            for row in range(2 * r):
                s = 0.0
                for q in range(m):
                    s += GV[row, q].real * e[q].real - GV[row, q].imag * e[q].imag
                val[row] = s
            for i in range(r):
                g, dn = val[i], val[r + i]
                if g <= QUIET_MARGIN * mag[i]:
                    quiet = False                    # at or near zero, or below: the numpy walk decides
                if d_last[i] < QUIET_MARGIN * mag[r + i] and dn > -QUIET_MARGIN * mag[r + i]:
                    quiet = False                    # a slope that may turn from negative to positive
                d_last[i] = dn
                if g > gmax[i]:
                    gmax[i] = g
            if not quiet:
                return tau_k, peak
        for i in range(r):
            peak[i] = max(peak[i], gmax[i])
            d_prev[i] = d_last[i]
        tau_k = span if k == 1 and h == left else tau_k + k * h
    return tau_k, peak


@njit(cache=True)
def modal_curve(R: np.ndarray, lam: np.ndarray, c: np.ndarray, tau: float) -> np.ndarray:
    """(g, g', g'') of one guard at tau [s]: Re(R (c e^(lam tau))), R its (3, modes) rows."""
    out = np.zeros(R.shape[0])
    for q in range(lam.size):
        e = c[q] * np.exp(lam[q] * tau)
        for row in range(R.shape[0]):
            out[row] += R[row, q].real * e.real - R[row, q].imag * e.imag
    return out


PADE13 = np.array([64764752532480000.0, 32382376266240000.0, 7771770303897600.0, 1187353796428800.0,
                   129060195264000.0, 10559470521600.0, 670442572800.0, 33522128640.0, 1323241920.0,
                   40840800.0, 960960.0, 16380.0, 182.0, 1.0])
THETA13 = 5.371920351148152      # the 1-norm up to which the [13/13] Pade approximant is exact to eps


@njit(cache=True)
def expm(A: np.ndarray) -> np.ndarray:
    """e^A of a small dense matrix: the [13/13] Pade approximant with scaling and squaring
    (Higham 2005), as exact to rounding as scipy's expm for the n <= ~40 blocks it is used on."""
    n = A.shape[0]
    norm = 0.0
    for j in range(n):
        col = 0.0
        for i in range(n):
            col += abs(A[i, j])
        norm = max(norm, col)
    s = 0
    if norm > THETA13:
        s = int(math.ceil(math.log2(norm / THETA13)))
    X = A / 2.0 ** s
    b = PADE13
    eye = np.eye(n)
    X2 = X @ X
    X4 = X2 @ X2
    X6 = X2 @ X4
    U = X @ (X6 @ (b[13] * X6 + b[11] * X4 + b[9] * X2) + b[7] * X6 + b[5] * X4 + b[3] * X2 + b[1] * eye)
    V = X6 @ (b[12] * X6 + b[10] * X4 + b[8] * X2) + b[6] * X6 + b[4] * X4 + b[2] * X2 + b[0] * eye
    E = np.ascontiguousarray(np.linalg.solve(V - U, V + U))
    for _ in range(s):
        E = E @ E
    return E


@njit(cache=True)
def van_loan(B: np.ndarray, scale: np.ndarray, z0: np.ndarray, T: float) -> tuple[np.ndarray, np.ndarray]:
    """``propagator._van_loan`` for d >= 2 states: exact P = int_0^T z z^T dt [state^2 s] and
    z(T) for dz/dt = M z, M = D B D^-1, by Van Loan's block exponential over steps |B| h <= 1/2
    combined by binary doubling."""
    d = B.shape[0]
    w0 = z0 / scale
    norm = 0.0
    for j in range(d):
        col = 0.0
        for i in range(d):
            col += abs(B[i, j])
        norm = max(norm, col)
    steps = max(1, int(math.ceil(T * norm / 0.5)))
    h = T / steps
    size = math.sqrt(np.sum(w0 * w0)) or 1.0      # the block is linear in w0 w0^T: with a unit w0,
    u = w0 / size                                 # a large state does not inflate expm's scaling
    C = np.zeros((2 * d, 2 * d))
    for i in range(d):
        for j in range(d):
            C[i, j] = B[i, j] * h
            C[i, d + j] = u[i] * u[j] * h
            C[d + i, d + j] = -B[j, i] * h
    E = expm(C)
    Phi = np.ascontiguousarray(E[:d, :d])
    S = (size * size) * (np.ascontiguousarray(E[:d, d:]) @ Phi.T)
    P = np.zeros((d, d))
    Phi_acc = np.eye(d)
    A = Phi
    n = steps
    while n:
        if n & 1:
            P = P + Phi_acc @ S @ Phi_acc.T
            Phi_acc = A @ Phi_acc
        n >>= 1
        if n:
            S = S + A @ S @ A.T
            A = A @ A
    for i in range(d):
        for j in range(d):
            P[i, j] *= scale[i] * scale[j]
    zT = scale * (Phi_acc @ w0)
    return 0.5 * (P + P.T), zT


@njit(cache=True)
def core_sine_integral(B: np.ndarray, d: np.ndarray, omega: np.ndarray, w0: np.ndarray, wT: np.ndarray,
                       a: np.ndarray, T: float) -> np.ndarray:
    """``propagator._core_sine_integral`` without an eigenbasis: int_0^T expm(Mc t) w0 xi(t)^T dt,
    column pair k from one complex solve (B + j w_k) v = (e^(j w_k T) w(T) - w0) / d, n x 2K."""
    n, K = B.shape[0], omega.size
    cols = np.empty((n, 2 * K))
    shifted = np.empty((n, n), dtype=np.complex128)
    rhs = np.empty(n, dtype=np.complex128)
    for k in range(K):
        rot = np.exp(1j * omega[k] * T)
        for i in range(n):
            for j in range(n):
                shifted[i, j] = B[i, j]
            shifted[i, i] += 1j * omega[k]
            rhs[i] = (rot * wT[i] - w0[i]) / d[i]
        v = np.linalg.solve(shifted, rhs)
        for i in range(n):
            cols[i, 2 * k] = (a[2 * k] * d[i] * v[i]).real
            cols[i, 2 * k + 1] = (a[2 * k + 1] * d[i] * v[i]).real
    return cols
