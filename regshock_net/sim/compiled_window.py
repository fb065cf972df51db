"""numba-compiled per-piece work of the window integrals (``regshock_net[fast]``).

``core_sine_integral`` is ``propagator._core_sine_integral`` where the core has no eigenbasis
(a restriction of the split to the states a window's rows need): one complex n x n solve per
sine, by Gaussian elimination with partial pivoting in complex arithmetic (a quarter of the
work of the real 2n system it replaced). ``moment_parts``
(the eliminations kept per restriction, ``sine_factors``, replayed per piece) is a piece's whole ``propagator._moment_parts`` of such a restriction in one call (Van Loan on
the core, the core-sine block, the rotated sines), and ``block_pairs`` its quadratic forms
(``moment_blocks.block_pairs`` without the sine block, which a window sums per mode);
``summed_core_sine`` a mode's core-sine block from its pieces' summed right-hand sides
(``mode_moments``), ``store_samples`` the store rows at a segment's sample times from the free
response and the rotated sines alone. Imported only through ``kernels``, as the other compiled
modules.
"""
from __future__ import annotations

import numpy as np
from numba import njit

from .compiled_kernels import van_loan
from .compiled_loop_kernels import propagate
from .compiled_trig import sincos_of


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
    cos_t, sin_t = np.empty(K), np.empty(K)
    sincos_of(omega, T, cos_t, sin_t)
    for k in range(K):
        rot = complex(cos_t[k], sin_t[k])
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


@njit(cache=True)
def sine_factors(B: np.ndarray, omega: np.ndarray):
    """The elimination of ``_solve_complex`` on B + j w_k for every sine k, kept to replay on
    each piece's right-hand side (``core_sine_factored``): (U (K, n, n), the multipliers F
    (K, n, n), F[k, c, r] of row r at step c, the pivots (K, n))."""
    n, K = B.shape[0], omega.size
    U = np.empty((K, n, n), dtype=np.complex128)
    F = np.zeros((K, n, n), dtype=np.complex128)
    piv = np.empty((K, n), dtype=np.int64)
    A = np.empty((n, n), dtype=np.complex128)
    for k in range(K):
        for i in range(n):
            for j in range(n):
                A[i, j] = B[i, j]
            A[i, i] += 1j * omega[k]
        for c in range(n):
            p = c
            for r in range(c + 1, n):
                if abs(A[r, c]) > abs(A[p, c]):
                    p = r
            piv[k, c] = p
            if p != c:
                for j in range(n):
                    A[c, j], A[p, j] = A[p, j], A[c, j]
            for r in range(c + 1, n):
                f = A[r, c] / A[c, c]
                F[k, c, r] = f
                if f != 0:
                    for j in range(c, n):
                        A[r, j] -= f * A[c, j]
        U[k] = A
    return U, F, piv


@njit(cache=True)
def core_sine_factored(U, F, piv, d, omega, w0, wT, a, T) -> np.ndarray:
    """``core_sine_integral`` from the kept elimination (``sine_factors``): the same operations
    on each right-hand side in the same order, so the same columns to the bit, at O(K n^2)."""
    return _core_sine_rotated(U, F, piv, d, _rotations(omega, T), w0, wT, a)


@njit(cache=True)
def _rotations(omega, T):
    """e^(j omega_k T) of each sine (``compiled_trig.sincos_of``)."""
    K = omega.size
    cos_t, sin_t = np.empty(K), np.empty(K)
    sincos_of(omega, T, cos_t, sin_t)
    rot = np.empty(K, dtype=np.complex128)
    for k in range(K):
        rot[k] = complex(cos_t[k], sin_t[k])
    return rot


@njit(cache=True)
def _solve_kept(U, F, piv, k, x) -> None:
    """x <- (B + j w_k)^-1 x in place from the kept elimination of sine k (``sine_factors``)."""
    n = U.shape[1]
    for c in range(n):
        p = piv[k, c]
        if p != c:
            x[c], x[p] = x[p], x[c]
        for r in range(c + 1, n):
            f = F[k, c, r]
            if f != 0:
                x[r] -= f * x[c]
    for c in range(n - 1, -1, -1):
        acc = x[c]
        for j in range(c + 1, n):
            acc -= U[k, c, j] * x[j]
        x[c] = acc / U[k, c, c]


@njit(cache=True)
def _core_sine_rotated(U, F, piv, d, rot, w0, wT, a) -> np.ndarray:
    """``core_sine_factored`` given each sine's e^(j w_k T), rot."""
    n, K = U.shape[1], rot.size
    cols = np.empty((n, 2 * K))
    x = np.empty(n, dtype=np.complex128)
    for k in range(K):
        for i in range(n):
            x[i] = (rot[k] * wT[i] - w0[i]) / d[i]
        _solve_kept(U, F, piv, k, x)
        for i in range(n):
            v = d[i] * x[i]
            cols[i, 2 * k] = (a[2 * k] * v).real
            cols[i, 2 * k + 1] = (a[2 * k + 1] * v).real
    return cols


@njit(cache=True)
def summed_core_sine(U, F, piv, d, rhs) -> np.ndarray:
    """``mode_moments.summed_core_sine`` from the kept elimination: column pair k (Re v, -Im v)
    of v = D (B + j w_k)^-1 rhs[k] (rhs (K, n) complex), n x 2K."""
    n, K = U.shape[1], rhs.shape[0]
    cols = np.empty((n, 2 * K))
    x = np.empty(n, dtype=np.complex128)
    for k in range(K):
        for i in range(n):
            x[i] = rhs[k, i]
        _solve_kept(U, F, piv, k, x)
        for i in range(n):
            v = d[i] * x[i]
            cols[i, 2 * k] = v.real
            cols[i, 2 * k + 1] = -v.imag
    return cols


@njit(cache=True)
def moment_parts(B: np.ndarray, d: np.ndarray, ci: np.ndarray, si: np.ndarray, YT: np.ndarray, omega: np.ndarray,
                 z0: np.ndarray, T: float, U: np.ndarray, F: np.ndarray, piv: np.ndarray, cross: bool):
    """``propagator._moment_parts`` of a split without a core eigenbasis (a restriction), T > 0:
    (P_w = int w w^T dt (Van Loan), the core-sine block C (n x 0 unless `cross`), z(T), the
    sines' amplitudes a = xi_sin - j xi_cos at the start and the end, the core's free response
    w at the start and the end); YT = Y^T (contiguous); U, F, piv: ``sine_factors`` of B."""
    n, K = ci.size, omega.size
    xi0 = np.empty(2 * K)
    for p in range(2 * K):
        xi0[p] = z0[si[p]]
    y_xi = np.empty(n)
    _forced(YT, xi0, y_xi)
    w0 = np.empty(n)
    for i in range(n):
        w0[i] = z0[ci[i]] - y_xi[i]
    if n == 1:                                   # closed form: w0^2 (e^{2 b T} - 1) / (2 b)
        b = B[0, 0]
        x = 2.0 * b * T
        growth = np.expm1(x) / x if x != 0.0 else 1.0
        Pw = np.array([[w0[0] ** 2 * T * growth]])
        wT = d * (np.exp(b * T) * (w0 / d))
    else:
        Pw, wT = van_loan(B, d, w0, T)
    a = np.empty(2 * K, dtype=np.complex128)     # xi_i(t) = Re(a_i exp(j w_i t))
    for k in range(K):
        a[2 * k] = xi0[2 * k] - 1j * xi0[2 * k + 1]
        a[2 * k + 1] = xi0[2 * k + 1] + 1j * xi0[2 * k]
    rot = _rotations(omega, T)                   # e^(j w_k T): (cos, sin) of the rotation too
    C = _core_sine_rotated(U, F, piv, d, rot, w0, wT, a) if cross else np.empty((n, 0))
    xiT = np.empty(2 * K)
    for k in range(K):
        cs, sn = rot[k].real, rot[k].imag
        xiT[2 * k] = xi0[2 * k] * cs + xi0[2 * k + 1] * sn
        xiT[2 * k + 1] = xi0[2 * k + 1] * cs - xi0[2 * k] * sn
    zT = np.empty(z0.size)
    _forced(YT, xiT, y_xi)
    for i in range(n):
        zT[ci[i]] = wT[i] + y_xi[i]
    for p in range(2 * K):
        zT[si[p]] = xiT[p]
    start, end = np.empty(K, dtype=np.complex128), np.empty(K, dtype=np.complex128)
    for k in range(K):
        start[k] = a[2 * k]
        end[k] = xiT[2 * k] - 1j * xiT[2 * k + 1]
    return Pw, C, zT, start, end, w0, wT


@njit(cache=True)
def block_pairs(left: np.ndarray, right: np.ndarray, n_core: int, core: np.ndarray, cross: np.ndarray) -> np.ndarray:
    """``moment_blocks.block_pairs`` with the core and core-sine blocks (no sine block): left_i P
    right_i per row pair, P = [[core, cross], [cross^T, 0]]. (lc cross) and (rc cross) are
    formed for all sines at once, each entry summed in the core's order; two rows' sums over
    the sines run side by side."""
    rows, m = left.shape[0], cross.shape[1]
    out = np.zeros(rows)
    SL, SR = np.empty((2, m)), np.empty((2, m))
    for i0 in range(0, rows, 2):
        pair = min(2, rows - i0)
        for t in range(pair):
            i = i0 + t
            for p in range(m):
                SL[t, p] = 0.0
                SR[t, p] = 0.0
            for a in range(n_core):
                la, ra = left[i, a], right[i, a]
                for p in range(m):
                    SL[t, p] += la * cross[a, p]
                    SR[t, p] += ra * cross[a, p]
        c0 = c1 = 0.0                            # lc cross rs + rc cross ls
        i1, t1 = i0 + pair - 1, pair - 1
        for p in range(m):
            c0 += SL[0, p] * right[i0, n_core + p] + SR[0, p] * left[i0, n_core + p]
            c1 += SL[t1, p] * right[i1, n_core + p] + SR[t1, p] * left[i1, n_core + p]
        for t in range(pair):
            i = i0 + t
            acc = 0.0
            for a in range(n_core):              # lc core rc
                s = 0.0
                for b in range(n_core):
                    s += left[i, b] * core[b, a]
                acc += s * right[i, a]
            out[i] = acc + (c0 if t == 0 else c1)
    return out



@njit(cache=True)
def _free(z, ci, si, Y):
    """The core's free response w = y - Y xi of a split state z."""
    forced = np.zeros(ci.size)                 # each row's sum in k order from 0, the rows side by side
    for k in range(si.size):
        x = z[si[k]]
        for a in range(ci.size):
            forced[a] += Y[a, k] * x
    w = np.empty(ci.size)
    for a in range(ci.size):
        w[a] = z[ci[a]] - forced[a]
    return w


@njit(cache=True)
def _cancels(w0, w1, z0, z1, ci, rho):
    """``unsplit_pieces.cancels`` of a piece from z0 to z1 (free responses w0, w1)."""
    for a in range(ci.size):
        if abs(w0[a]) + abs(w1[a]) > rho * (abs(z0[ci[a]]) + abs(z1[ci[a]])):
            return True
    return False


@njit(cache=True)
def split_samples(z0, dts, ci, si, Y, d, lamc, Vc, Vcinv, omega, rho):
    """(ok, columns z(dts[j])) of a split propagator with a core eigenbasis
    (``trajectory._sample``); not ok where one of the pieces whose ends the numpy sampling
    checks (``Propagator.propagate``, ``unsplit_pieces.unsplit_steps``) cancels by more than
    rho, so that it might be redone unsplit: the numpy path samples that segment."""
    n = dts.size
    Z = np.empty((z0.size, n))
    for j in range(n):
        z = propagate(dts[j], z0, True, ci, si, Y, d, lamc, Vc, Vcinv, omega) if dts[j] > 0 else z0.copy()
        Z[:, j] = z
    if n == 0:
        return True, Z
    uniform = n > 2
    for j in range(1, n - 1):
        if abs((dts[j + 1] - dts[j]) - (dts[1] - dts[0])) > 1e-9 * abs(dts[1] - dts[0]):
            uniform = False
    w0 = _free(z0, ci, si, Y)                    # the free responses only where a check reads them
    if (dts[0] > 0 or not uniform) and _cancels(w0, _free(Z[:, 0], ci, si, Y), z0, Z[:, 0], ci, rho):
        return False, Z
    if uniform:
        return not _cancels(_free(Z[:, 0], ci, si, Y), _free(Z[:, n - 1], ci, si, Y), Z[:, 0], Z[:, n - 1], ci,
                            rho), Z
    for j in range(1, n):
        if _cancels(w0, _free(Z[:, j], ci, si, Y), z0, Z[:, j], ci, rho):
            return False, Z
    return True, Z


@njit(cache=True)
def store_samples(z0, dts, ci, si, YT, d, lamc, Vc, Vcinv, omega, rho, rows_core, rows_sines):
    """(ok, rows @ z(dts[j]) as columns) of a split propagator with a core eigenbasis for rows
    over z given by their parts over u = [w; xi] (rows_core over the core w, rows_sines =
    rows_core Y + rows over the sines): the core's free response w(t) and the rotated sines
    alone, O(K rows) a sample, not the full state. ok as ``split_samples``, its checks on the
    same numbers (the core y = w + Y xi as ``propagate`` forms it, its w again from y), formed
    only at the samples they read and where the free responses alone do not settle them
    (``_far_from_cancelling``); YT = Y^T (contiguous: the same sums in the same order)."""
    n, nc, K, s = dts.size, ci.size, omega.size, rows_core.shape[0]
    out = np.empty((s, n))
    if n == 0:
        return True, out
    y0, xi0, w0 = np.empty(nc), np.empty(2 * K), np.empty(nc)
    for a in range(nc):
        y0[a] = z0[ci[a]]
    for p in range(2 * K):
        xi0[p] = z0[si[p]]
    _forced(YT, xi0, w0)                              # ``_free``: y0 - Y xi0
    for a in range(nc):
        w0[a] = y0[a] - w0[a]
    m = lamc.size
    base = np.empty(m, dtype=np.complex128)           # V^-1 (w0 / d), as ``propagate`` sums it
    for j in range(m):
        acc = 0j
        for b in range(nc):
            acc += Vcinv[j, b] * (w0[b] / d[b])
        base[j] = acc
    uniform = n > 2
    for j in range(1, n - 1):
        if abs((dts[j + 1] - dts[j]) - (dts[1] - dts[0])) > 1e-9 * abs(dts[1] - dts[0]):
            uniform = False
    cos_h, sin_h = np.empty(K), np.empty(K)
    coef = np.empty(m, dtype=np.complex128)
    w, xi, y, w_y = np.empty(nc), np.empty(2 * K), np.empty(nc), np.empty(nc)
    w_first, y_first = np.empty(nc), np.empty(nc)
    ok = True
    for j in range(n):
        h = dts[j]
        if h > 0:
            sincos_of(omega, h, cos_h, sin_h)
            for k in range(K):
                sn, cs = xi0[2 * k], xi0[2 * k + 1]
                xi[2 * k] = sn * cos_h[k] + cs * sin_h[k]
                xi[2 * k + 1] = cs * cos_h[k] - sn * sin_h[k]
            for q in range(m):
                coef[q] = base[q] * np.exp(lamc[q] * h)
            for a in range(nc):
                acc = 0j
                for q in range(m):
                    acc += Vc[a, q] * coef[q]
                w[a] = d[a] * acc.real
        else:
            w[:] = w0
            xi[:] = xi0
        for r in range(s):
            acc_r = 0.0
            for a in range(nc):
                acc_r += rows_core[r, a] * w[a]
            for p in range(2 * K):
                acc_r += rows_sines[r, p] * xi[p]
            out[r, j] = acc_r
        if not ok or uniform and 0 < j < n - 1:
            continue
        if h > 0 and not uniform and _far_from_cancelling(w0, w, y0, rho):
            continue                                 # no cancellation from the start, whatever y(h)
        if h > 0:                                    # y and its w as ``split_samples`` reads them
            y[:] = w
            for p in range(2 * K):
                x = xi[p]
                for a in range(nc):
                    y[a] += YT[p, a] * x
            _forced(YT, xi, w_y)
            for a in range(nc):
                w_y[a] = y[a] - w_y[a]
        else:
            y[:] = y0
            w_y[:] = w0
        if uniform and j == 0:
            w_first[:], y_first[:] = w_y, y
            ok = not (h > 0 and _cancels_core(w0, w_y, y0, y, rho))
        elif uniform:
            ok = not _cancels_core(w_first, w_y, y_first, y, rho)
        else:
            ok = not _cancels_core(w0, w_y, y0, y, rho)
    return ok, out


@njit(cache=True)
def _far_from_cancelling(w0, w1, y0, rho):
    """|w0| + |w1| <= rho |y0| / 2 for every core state: then no piece from the start cancels
    (``_cancels_core`` false for any y1, the margin for w1 taken directly rather than from y1)."""
    for a in range(w0.size):
        if not abs(w0[a]) + abs(w1[a]) <= 0.5 * rho * abs(y0[a]):
            return False
    return True


@njit(cache=True)
def _forced(YT, x, out):
    """out = Y x from YT = Y^T, each row's sum in order from 0, the rows side by side."""
    out[:] = 0.0
    for p in range(YT.shape[0]):
        v = x[p]
        for a in range(YT.shape[1]):
            out[a] += YT[p, a] * v


@njit(cache=True)
def _cancels_core(w0, w1, y0, y1, rho):
    """``unsplit_pieces.cancels`` of a piece whose core runs from y0 to y1 (free responses w0, w1)."""
    for a in range(w0.size):
        if abs(w0[a]) + abs(w1[a]) > rho * (abs(y0[a]) + abs(y1[a])):
            return True
    return False


@njit(cache=True)
def telescoped_integrals(last, first, rr, ii, q, small_plus, small_minus, over_plus, over_minus, big_plus,
                         big_minus):
    """``sine_products.window_sums`` and the divisors' products of ``upper_integrals`` in one
    pass over the upper triangles (Fortran order) of a window: the small modes' sums from
    their real parts (tuples rr, ii, q of ``real_upper_parts``: B B^T - A A^T = rr - ii +
    j (q + q^T), B B^H - A A^H = rr + ii + j (q^T - q)) times the divisors into small_plus,
    small_minus; the busiest mode's sums (last last^T - first first^T and last last^H - first
    first^H less the small ones') times the divisors into big_plus, big_minus. over_plus,
    over_minus: the divisors' imaginary parts (1 / (j x) = -j / x), by which a sum s is scaled
    as numpy's complex product with (0, c) scales it, (-s.imag c, s.real c)."""
    K = last.size
    for k in range(K):
        lk, fk = last[k], first[k]
        lc, fc = lk.conjugate(), fk.conjugate()
        for j in range(k + 1):
            cp, cm = over_plus[j, k], over_minus[j, k]
            ep = last[j] * lk - first[j] * fk
            em = last[j] * lc - first[j] * fc
            for s in range(len(rr)):
                r_, i_, q_jk, q_kj = rr[s][j, k], ii[s][j, k], q[s][j, k], q[s][k, j]
                sp = complex(r_ - i_, q_jk + q_kj)
                sm = complex(r_ + i_, q_kj - q_jk)
                ep -= sp
                em -= sm
                small_plus[s][j, k] = complex(-sp.imag * cp, sp.real * cp)
                small_minus[s][j, k] = complex(-sm.imag * cm, sm.real * cm)
            big_plus[j, k] = complex(-ep.imag * cp, ep.real * cp)
            big_minus[j, k] = complex(-em.imag * cm, em.real * cm)


@njit(cache=True)
def scale_upper(plus, minus, over_plus, over_minus):
    """``upper_integrals``' products with the divisors on the upper triangles alone, in place
    (``telescoped_integrals``' scaling)."""
    K = plus.shape[0]
    for k in range(K):
        for j in range(k + 1):
            cp, cm = over_plus[j, k], over_minus[j, k]
            sp, sm = plus[j, k], minus[j, k]
            plus[j, k] = complex(-sp.imag * cp, sp.real * cp)
            minus[j, k] = complex(-sm.imag * cm, sm.real * cm)
