"""numba-compiled kernels of the event loop (the optional extra ``regshock_net[fast]``).

Imported only through ``kernels`` (which sets numba's disk cache first and decides when they
pay); never by ``regshock check`` or a short ``simulate``. Each function here has a numpy
counterpart that stays the reference: ``event_location.grid_step`` for ``grid_step`` (used by
the compiled walk, ``compiled_walk``) and ``propagator._van_loan`` for ``van_loan``
(the window's other compiled pieces are in ``compiled_window``).
"""
from __future__ import annotations

import math

import numpy as np
from numba import njit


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


SUMS = {"reassoc", "contract"}    # numba fastmath flags of a sum taken in any order (SIMD): the last bits only
LOG_GROWTH = math.log(1e3)        # event_location.LOG_GROWTH (importing it would close a cycle through kernels)


@njit(cache=True)
def batch_step(tau: float, span: float, h_fine: float, h_guard: float, growth: float, chunk: int):
    """(h, k, certified) of the next batch of an event walk at tau of (0, span] [s]
    (``EventLocator.next_event``): the guards' own step where its growth over the batch is
    certified, else the ladder's h_fine; k steps of h, or the last (shorter) one."""
    h = max(h_fine, h_guard)
    certified = growth * chunk * h <= LOG_GROWTH
    if not certified:
        h = h_fine
    left = span - tau
    if left <= h * (1 + 1e-9) or left - h < 1e-12 * span:
        return left, 1, certified
    return h, int(min(chunk, max(1.0, math.floor(left / h - 1e-9)))), certified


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
