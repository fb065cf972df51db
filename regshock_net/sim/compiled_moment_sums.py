"""numba-compiled window sums over many pieces of split propagators with a core eigenbasis
(the optional extra ``regshock_net[fast]``): one call per mode instead of Python per piece.

A piece of a split mode from z over T [s] has the core's free response
w(t) = d o V (c o e^(lam t)), c = V^-1 ((z_core - Y xi) / d), and the sines
xi_k(t) = Re(a_k e^(j w_k t)). A row r over z is, in the split's coordinates, r_c (the core)
and s = r_c Y + r_s (the sines), so r z(t) = sum_i rho_i c_i e^(lam_i t) + Re sum_k u_k a_k e^(j w_k t)
with rho = (r_c o d) V and u_k = s_sin,k + j s_cos,k. The integral of a product of two rows is then
closed form, with E(x) = int_0^T e^(x t) dt = (e^(x T) - 1) / x (T phi_1(x T) by its series
where |x| T < SERIES: a zero eigenvalue, a short piece):

    core x core   sum_ij g_i h_j E(lam_i + lam_j)                 g = rho_l o c, h = rho_r o c
    core x sines  Re sum_ik g_i u_r,k a_k E(lam_i + j w_k)   (and the rows swapped)

(y_core is real, so its product with Re(...) is the real part of its product with (...)). The
sines' own products are summed per mode over a window (``SineProducts``), outside. The
reference is ``propagator._moment_parts`` (Van Loan on the core, the same closed form for the
core-sine block) with ``moment_blocks.block_pairs``: tests/sim/test_compiled_moment_sums.py.

``sweep`` carries a chain of segments (one mode each, from states given but for a carried part,
a filter's state) through the split form, ``Propagator.propagate``'s arithmetic in another order.

Both flag a piece whose split form cancels (``unsplit_pieces.cancels`` at MOMENT_RHO) so that
the caller takes it on the numpy path, which decides whether to redo it unsplit. Imported only
where the compiled path is on (``kernels.active``), as the other compiled modules.
"""
from __future__ import annotations

import math

import numpy as np
from numba import njit

from .unsplit_pieces import MAX_TERMS, MOMENT_RHO, STATE_LIMIT, STEP_OVERHEAD, STEP_REACH, TAIL, WORK_BUDGET

SERIES = 0.1        # |x| T under which E(x) is T phi_1(x T) by its series (13 terms: 0.1^13 / 14! ~ 1e-24)
SINE_SERIES = 1e-3  # ... for x = lam_i + j w_k (never 0 where a sine is split: the difference
                    # (e^(x T) - 1) / x loses at most eps / (|x| T) ~ 2e-13 of its entry above it)


@njit(cache=True)
def _integral(x: complex, T: float, e_xT: complex, inv_x: complex) -> complex:
    """int_0^T e^(x t) dt, given e^(x T) and 1 / x (unused where |x| T < SERIES)."""
    z = x * T
    if abs(z) < SERIES:
        return T * _phi(z)
    return (e_xT - 1.0) * inv_x


@njit(cache=True)
def _phi(z: complex) -> complex:
    """(e^z - 1) / z for |z| < SERIES: its series, 13 terms."""
    term = 1.0 + 0.0j
    total = 1.0 + 0.0j
    for n in range(2, 15):
        term = term * z * (1.0 / n)
        total += term
    return total


@njit(cache=True)
def _forced(YT, x, out):
    """out[a] = sum_p Y[a, p] x[p] (YT = Y^T, contiguous), each sum in order from p = 0."""
    out[:] = 0.0
    for p in range(x.size):
        v = x[p]
        for a in range(out.size):
            out[a] += YT[p, a] * v


@njit(cache=True)
def _free_start(z, ci, si, YT, w0, xi0):
    """xi0 <- z's sine states, w0 <- z's core less the sines' forced response Y xi0."""
    for p in range(si.size):
        xi0[p] = z[si[p]]
    _forced(YT, xi0, w0)
    for a in range(ci.size):
        w0[a] = z[ci[a]] - w0[a]


@njit(cache=True)
def _cancels(w0, wT, y0, yT, rho) -> bool:
    """``unsplit_pieces.cancels``: some core state with (|w0| + |wT|) > rho (|y0| + |yT|)."""
    for a in range(w0.size):
        if abs(w0[a]) + abs(wT[a]) > rho * (abs(y0[a]) + abs(yT[a])):
            return True
    return False


@njit(cache=True)
def _state_cancels(w0, wT, y0, yT, rate: float, dim: int, T: float) -> bool:
    """``unsplit_pieces.state_cancels`` of a split state from (w0, y0) to (wT, yT) over T [s],
    given the unsplit system's rate r [1/s] and size."""
    if not _cancels(w0, wT, y0, yT, MOMENT_RHO):
        return False
    limit = STATE_LIMIT / (1.0 + rate * T)
    if limit > MOMENT_RHO and not _cancels(w0, wT, y0, yT, limit):
        return False
    n = max(1.0, math.ceil(rate * T / STEP_REACH))
    reach, j, term = rate * T / n, 0, 1.0                     # ``unsplit_pieces._terms``
    while j < 4 or (term > TAIL and j < MAX_TERMS):
        j += 1
        term *= reach / j
    return n * j * (dim * dim + STEP_OVERHEAD) <= WORK_BUDGET


@njit(cache=True)
def _end_state(c, e, V, d, YT, cs, sn, xi0, wT, xiT, yT):
    """wT <- the core's free response at T, xiT <- the sines rotated by the angles w T (their
    cos and sin cs, sn), yT <- wT + Y xiT."""
    n, K = d.size, cs.size
    for a in range(n):
        acc = 0.0 + 0.0j
        for i in range(n):
            acc += V[a, i] * (c[i] * e[i])
        wT[a] = d[a] * acc.real
    for k in range(K):
        xiT[2 * k] = xi0[2 * k] * cs[k] + xi0[2 * k + 1] * sn[k]
        xiT[2 * k + 1] = xi0[2 * k + 1] * cs[k] - xi0[2 * k] * sn[k]
    _forced(YT, xiT, yT)
    for a in range(n):
        yT[a] += wT[a]


@njit(cache=True)
def _angles(omega, T, cs, sn):
    """cs, sn <- cos, sin of w T."""
    for k in range(omega.size):
        cs[k] = math.cos(omega[k] * T)
        sn[k] = math.sin(omega[k] * T)


@njit(cache=True)
def _modal(w0, d, Vinv, lam, T, c, e):
    """c <- V^-1 (w0 / d), e <- e^(lam T)."""
    n = d.size
    for i in range(n):
        acc = 0.0 + 0.0j
        for j in range(n):
            acc += Vinv[i, j] * (w0[j] / d[j])
        c[i] = acc
        e[i] = np.exp(lam[i] * T)


@njit(cache=True)
def _core_sine(g, Hr, Hi, u, lam, omega, e, a, b, T, near, dist, to_end, to_start) -> float:
    """Re sum_ik g_i u_k a_k E(lam_i + j w_k) with H_ik = u_k / (lam_i + j w_k) given as its real
    and imaginary parts, transposed (K, n), b = a e^(j w T); near: (n,) min_k |lam_i + j w_k|
    [1/s], dist: (n, K) |lam_i + j w_k| (where that times T is under SINE_SERIES, the entry by
    the series). to_end, to_start: (2, n) scratch."""
    n, K = lam.size, omega.size
    to_end[:] = 0.0
    to_start[:] = 0.0
    for k in range(K):                      # sum_k H_ik b_k and H_ik a_k for every i, side by side
        br, bi, ar, ai = b[k].real, b[k].imag, a[k].real, a[k].imag
        for i in range(n):
            hr, hi = Hr[k, i], Hi[k, i]
            to_end[0, i] += hr * br - hi * bi
            to_end[1, i] += hr * bi + hi * br
            to_start[0, i] += hr * ar - hi * ai
            to_start[1, i] += hr * ai + hi * ar
    total = 0.0
    for i in range(n):
        s = e[i] * (to_end[0, i] + 1j * to_end[1, i]) - (to_start[0, i] + 1j * to_start[1, i])
        if near[i] * T < SINE_SERIES:
            for k in range(K):
                if dist[i, k] * T < SINE_SERIES:
                    x = lam[i] + 1j * omega[k]
                    h = Hr[k, i] + 1j * Hi[k, i]
                    s += u[k] * a[k] * (T * _phi(x * T)) - h * (e[i] * b[k] - a[k])
        total += (g[i] * s).real
    return total


@njit(cache=True)
def piece_sums(Z0, Ts, ci, si, YT, d, lam, V, Vinv, omega, rho_l, rho_r, Hr_l, Hi_l, Hr_r, Hi_r, u_l, u_r,
               inv_pair, same: bool, near, dist, limit: float):
    """Per piece (rows of Z0, lengths Ts [s]) and row pair q, the core x core and core x sines
    parts of int (l_q z)(r_q z) dt (module docstring), and whether the piece's split form
    cancels by more than `limit`. YT: Y^T, rho_*: (m, n) complex, Hr_*, Hi_*: (m, K, n) the real
    and imaginary parts of u_*,k / (lam_i + j w_k), u_*: (m, K), inv_pair: 1 / (lam_i + lam_j) (0 where that is 0), `same`: l is r (then the
    core x sines part is twice one side's), near, dist: min_k |lam_i + j w_k| (n,) and
    |lam_i + j w_k| (n, K) [1/s]."""
    P, n, K, m = Z0.shape[0], ci.size, omega.size, rho_l.shape[0]
    out = np.zeros((P, m))
    flags = np.zeros(P, dtype=np.bool_)
    xi0, w0 = np.empty(2 * K), np.empty(n)
    wT, xiT, yT, y0 = np.empty(n), np.empty(2 * K), np.empty(n), np.empty(n)
    c, e = np.empty(n, dtype=np.complex128), np.empty(n, dtype=np.complex128)
    a, b = np.empty(K, dtype=np.complex128), np.empty(K, dtype=np.complex128)
    cs, sn = np.empty(K), np.empty(K)
    g, h = np.empty(n, dtype=np.complex128), np.empty(n, dtype=np.complex128)
    E = np.empty((n, n), dtype=np.complex128)
    to_end, to_start = np.empty((2, n)), np.empty((2, n))
    for p in range(P):
        T = Ts[p]
        z = Z0[p]
        _free_start(z, ci, si, YT, w0, xi0)
        _modal(w0, d, Vinv, lam, T, c, e)
        _angles(omega, T, cs, sn)
        for k in range(K):
            a[k] = xi0[2 * k] - 1j * xi0[2 * k + 1]
            b[k] = a[k] * (cs[k] + 1j * sn[k])
        for i in range(n):
            for j in range(i, n):
                E[i, j] = _integral(lam[i] + lam[j], T, e[i] * e[j], inv_pair[i, j])
                E[j, i] = E[i, j]
        for q in range(m):
            for i in range(n):
                g[i] = rho_l[q, i] * c[i]
                h[i] = rho_r[q, i] * c[i]
            core = 0.0 + 0.0j
            for i in range(n):
                acc = 0.0 + 0.0j
                for j in range(n):
                    acc += E[i, j] * h[j]
                core += g[i] * acc
            cross = _core_sine(g, Hr_r[q], Hi_r[q], u_r[q], lam, omega, e, a, b, T, near, dist, to_end, to_start)
            if same:
                cross *= 2.0
            else:
                cross += _core_sine(h, Hr_l[q], Hi_l[q], u_l[q], lam, omega, e, a, b, T, near, dist, to_end, to_start)
            out[p, q] = core.real + cross
        _end_state(c, e, V, d, YT, cs, sn, xi0, wT, xiT, yT)
        for i in range(n):
            y0[i] = z[ci[i]]
        flags[p] = _cancels(w0, wT, y0, yT, limit)
    return out, flags


@njit(cache=True)
def sweep(first: int, modes, Ts, Zs, carried0, n_kept, ci, n_ci, si, n_si, YT, d, lam, V, Vinv, omega,
          carried_at, rates):
    """Carry the states `carried` through the segments first, first + 1, ... (mode modes[s], length
    Ts[s] [s], start state Zs[s, :n_kept] (padded) followed by the carried part) of split modes
    (per mode, padded: their core and sine indices, Y^T, d, the core eigenbasis lam, V, V^-1, the
    sines' omega, the carried states' places in the core carried_at, the unsplit systems' rates
    [1/s]): (the carried part at the start of each segment from `first` and after the last
    reached, the index of the first segment that ``Propagator.propagate`` would redo unsplit
    (``_state_cancels``), or len(Ts))."""
    S, nc = Ts.size, carried0.size
    out = np.zeros((S + 1, nc))
    carried = carried0.copy()
    n_max, ns_max = ci.shape[1], si.shape[1]
    z = np.empty(Zs.shape[1] + nc)
    xi0, w0 = np.empty(ns_max), np.empty(n_max)          # scratch of the largest mode, sliced per segment
    c, e = np.empty(n_max, dtype=np.complex128), np.empty(n_max, dtype=np.complex128)
    wT, xiT, yT, y0 = np.empty(n_max), np.empty(ns_max), np.empty(n_max), np.empty(n_max)
    cs, sn = np.empty(ns_max // 2 + 1), np.empty(ns_max // 2 + 1)
    for s in range(first, S):
        out[s] = carried
        mo = modes[s]
        nk, n, ns = n_kept[mo], n_ci[mo], n_si[mo]
        K = ns // 2
        zm = z[:nk + nc]
        zm[:nk] = Zs[s, :nk]
        zm[nk:] = carried
        cim, sim_, YTm, dm = ci[mo, :n], si[mo, :ns], YT[mo, :ns, :n], d[mo, :n]
        _free_start(zm, cim, sim_, YTm, w0[:n], xi0[:ns])
        _modal(w0[:n], dm, Vinv[mo, :n, :n], lam[mo, :n], Ts[s], c[:n], e[:n])
        _angles(omega[mo, :K], Ts[s], cs[:K], sn[:K])
        _end_state(c[:n], e[:n], V[mo, :n, :n], dm, YTm, cs[:K], sn[:K], xi0[:ns], wT[:n], xiT[:ns], yT[:n])
        for i in range(n):
            y0[i] = zm[cim[i]]
        if _state_cancels(w0[:n], wT[:n], y0[:n], yT[:n], rates[mo], nk + nc, Ts[s]):
            return out, s
        for j in range(nc):
            carried[j] = yT[carried_at[mo, j]]
    out[S] = carried
    return out, S
