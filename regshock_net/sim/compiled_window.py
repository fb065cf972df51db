"""numba-compiled per-piece work of the window integrals (``regshock_net[fast]``).

``core_sine_integral`` is ``propagator._core_sine_integral`` where the core has no eigenbasis
(a restriction of the split to the states a window's rows need): one complex n x n solve per
sine, by Gaussian elimination with partial pivoting in complex arithmetic (a quarter of the
work of the real 2n system ``compiled_kernels.core_sine_integral`` solves). Imported only
through ``kernels``, as the other compiled modules.
"""
from __future__ import annotations

import numpy as np
from numba import njit


@njit(cache=True)
def _solve_complex(A: np.ndarray, x: np.ndarray) -> None:
    """x <- A^-1 x in place (A (n, n) complex, overwritten), partial pivoting."""
    n = A.shape[0]
    for c in range(n):
        piv = c
        for r in range(c + 1, n):
            if abs(A[r, c]) > abs(A[piv, c]):
                piv = r
        if piv != c:
            for j in range(n):
                A[c, j], A[piv, j] = A[piv, j], A[c, j]
            x[c], x[piv] = x[piv], x[c]
        for r in range(c + 1, n):
            f = A[r, c] / A[c, c]
            if f != 0:
                for j in range(c, n):
                    A[r, j] -= f * A[c, j]
                x[r] -= f * x[c]
    for c in range(n - 1, -1, -1):
        acc = x[c]
        for k in range(c + 1, n):
            acc -= A[c, k] * x[k]
        x[c] = acc / A[c, c]


@njit(cache=True)
def core_sine_integral(B: np.ndarray, d: np.ndarray, omega: np.ndarray, w0: np.ndarray, wT: np.ndarray,
                       a: np.ndarray, T: float) -> np.ndarray:
    """int_0^T expm(Mc t) w0 xi(t)^T dt without an eigenbasis (Mc = D B D^-1), n x 2K: column
    pair k from (B + j w_k) v = (e^(j w_k T) w(T) - w0) / d, v scaled back by d, times the
    sine's amplitudes a (a_sin, a_cos per block)."""
    n, K = B.shape[0], omega.size
    cols = np.empty((n, 2 * K))
    A = np.empty((n, n), dtype=np.complex128)
    x = np.empty(n, dtype=np.complex128)
    for k in range(K):
        rot = np.exp(1j * omega[k] * T)
        for i in range(n):
            for j in range(n):
                A[i, j] = B[i, j]
            A[i, i] += 1j * omega[k]
            x[i] = (rot * wT[i] - w0[i]) / d[i]
        _solve_complex(A, x)
        for i in range(n):
            v = d[i] * x[i]
            cols[i, 2 * k] = (a[2 * k] * v).real
            cols[i, 2 * k + 1] = (a[2 * k + 1] * v).real
    return cols
