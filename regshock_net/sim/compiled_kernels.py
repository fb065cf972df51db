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

# The small dense algebra below is written as loops, not numpy's @ and linalg.solve: for n <= ~40
# they are as fast, and numba compiles them in a fraction of the time (np.linalg.solve and the
# BLAS products of every array layout took 24 s of CPU to compile, these loops about 4 s).


@njit(cache=True)
def _matmul(A: np.ndarray, B: np.ndarray) -> np.ndarray:
    """A @ B."""
    n, m, p = A.shape[0], A.shape[1], B.shape[1]
    out = np.zeros((n, p))
    for i in range(n):
        for k in range(m):
            a = A[i, k]
            if a != 0.0:
                for j in range(p):
                    out[i, j] += a * B[k, j]
    return out


@njit(cache=True)
def _matmul_t(A: np.ndarray, B: np.ndarray) -> np.ndarray:
    """A @ B.T."""
    n, m, p = A.shape[0], A.shape[1], B.shape[0]
    out = np.zeros((n, p))
    for i in range(n):
        for j in range(p):
            acc = 0.0
            for k in range(m):
                acc += A[i, k] * B[j, k]
            out[i, j] = acc
    return out


@njit(cache=True)
def _solve(A: np.ndarray, B: np.ndarray) -> np.ndarray:
    """A^-1 B by Gaussian elimination with partial pivoting (A square, B (n, p))."""
    n, p = A.shape[0], B.shape[1]
    M, X = A.copy(), B.copy()
    for c in range(n):
        piv = c
        for r in range(c + 1, n):
            if abs(M[r, c]) > abs(M[piv, c]):
                piv = r
        if piv != c:
            for j in range(n):
                M[c, j], M[piv, j] = M[piv, j], M[c, j]
            for j in range(p):
                X[c, j], X[piv, j] = X[piv, j], X[c, j]
        for r in range(c + 1, n):
            f = M[r, c] / M[c, c]
            if f != 0.0:
                for j in range(c, n):
                    M[r, j] -= f * M[c, j]
                for j in range(p):
                    X[r, j] -= f * X[c, j]
    for c in range(n - 1, -1, -1):
        for j in range(p):
            acc = X[c, j]
            for k in range(c + 1, n):
                acc -= M[c, k] * X[k, j]
            X[c, j] = acc / M[c, c]
    return X


@njit(cache=True)
def _norm1(A: np.ndarray) -> float:
    """The largest absolute column sum."""
    norm = 0.0
    for j in range(A.shape[1]):
        col = 0.0
        for i in range(A.shape[0]):
            col += abs(A[i, j])
        norm = max(norm, col)
    return norm


@njit(cache=True)
def expm(A: np.ndarray) -> np.ndarray:
    """e^A of a small dense matrix: the [13/13] Pade approximant with scaling and squaring
    (Higham 2005), as exact to rounding as scipy's expm for the n <= ~40 blocks it is used on."""
    n = A.shape[0]
    norm = _norm1(A)
    s = 0
    if norm > THETA13:
        s = int(math.ceil(math.log2(norm / THETA13)))
    X = A / 2.0 ** s
    b = PADE13
    eye = np.eye(n)
    X2 = _matmul(X, X)
    X4 = _matmul(X2, X2)
    X6 = _matmul(X2, X4)
    U = _matmul(X, _matmul(X6, b[13] * X6 + b[11] * X4 + b[9] * X2) + b[7] * X6 + b[5] * X4 + b[3] * X2
                + b[1] * eye)
    V = _matmul(X6, b[12] * X6 + b[10] * X4 + b[8] * X2) + b[6] * X6 + b[4] * X4 + b[2] * X2 + b[0] * eye
    E = _solve(V - U, V + U)
    for _ in range(s):
        E = _matmul(E, E)
    return E


@njit(cache=True)
def van_loan(B: np.ndarray, scale: np.ndarray, z0: np.ndarray, T: float) -> tuple[np.ndarray, np.ndarray]:
    """``propagator._van_loan`` for d >= 2 states: exact P = int_0^T z z^T dt [state^2 s] and
    z(T) for dz/dt = M z, M = D B D^-1, by Van Loan's block exponential over steps |B| h <= 1/2
    combined by binary doubling."""
    d = B.shape[0]
    w0 = z0 / scale
    steps = max(1, int(math.ceil(T * _norm1(B) / 0.5)))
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
    Phi = E[:d, :d].copy()
    S = (size * size) * _matmul_t(E[:d, d:].copy(), Phi)
    P = np.zeros((d, d))
    Phi_acc = np.eye(d)
    A = Phi
    n = steps
    while n:
        if n & 1:
            P = P + _matmul_t(_matmul(Phi_acc, S), Phi_acc)
            Phi_acc = _matmul(A, Phi_acc)
        n >>= 1
        if n:
            S = S + _matmul_t(_matmul(A, S), A)
            A = _matmul(A, A)
    for i in range(d):
        for j in range(d):
            P[i, j] *= scale[i] * scale[j]
    zT = np.zeros(d)
    for i in range(d):
        acc = 0.0
        for j in range(d):
            acc += Phi_acc[i, j] * w0[j]
        zT[i] = scale[i] * acc
    return 0.5 * (P + P.T), zT


@njit(cache=True)
def core_sine_integral(B: np.ndarray, d: np.ndarray, omega: np.ndarray, w0: np.ndarray, wT: np.ndarray,
                       a: np.ndarray, T: float) -> np.ndarray:
    """``propagator._core_sine_integral`` without an eigenbasis: int_0^T expm(Mc t) w0 xi(t)^T dt,
    column pair k from one complex solve (B + j w_k) v = (e^(j w_k T) w(T) - w0) / d (as the
    real 2n system [[B, -w], [w, B]] [Re v; Im v] = [Re; Im]), n x 2K."""
    n, K = B.shape[0], omega.size
    cols = np.empty((n, 2 * K))
    shifted = np.zeros((2 * n, 2 * n))
    rhs = np.empty((2 * n, 1))
    for k in range(K):
        rot = np.exp(1j * omega[k] * T)
        for i in range(n):
            for j in range(n):
                shifted[i, j] = B[i, j]
                shifted[n + i, n + j] = B[i, j]
                shifted[i, n + j] = 0.0
                shifted[n + i, j] = 0.0
            shifted[i, n + i] = -omega[k]
            shifted[n + i, i] = omega[k]
            r = (rot * wT[i] - w0[i]) / d[i]
            rhs[i, 0], rhs[n + i, 0] = r.real, r.imag
        x = _solve(shifted, rhs)
        for i in range(n):
            v = d[i] * (x[i, 0] + 1j * x[n + i, 0])
            cols[i, 2 * k] = (a[2 * k] * v).real
            cols[i, 2 * k + 1] = (a[2 * k + 1] * v).real
    return cols
