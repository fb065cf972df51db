"""numba-compiled peaks and power integrals of a linear system's outputs (``regshock_net[fast]``).

On a piece of a split propagator with a core eigenbasis, an output y = row . z(t0 + s) is, as
``Propagator.steps`` propagates it (the core in its eigenbasis, the sines by exact rotations),

    y(t0 + s) = Re(sum_m G_m e^(mu_m s)),   mu = [core eigenvalues lam_l, j omega_k],

with G_l = (row_c D V)_l c_l (c = V^-1 D^-1 (y_c - Y xi), the core's modal coordinates) and
G_k = b_sin (sin_k - j cos_k) + b_cos (cos_k + j sin_k) (b = row_c Y + row_s, the sine pair's
weight). Modes with mu = 0 are a constant. ``peaks`` walks the piece's Taylor intervals (the
grid of ``exact_signals``): y and dy/ds at every interval end from e^(mu_m i h) (exact every
RESET steps, products by e^(mu_m h) between: at most RESET roundings), and on each interval
where dy/ds changes sign the Taylor series sum_p C_p u^p (u = s / h in [0, 1],
C_p = Re(sum_m G_m e^(mu_m i h) (mu_m h)^p / p!)) whose derivative's zero is found by Newton in
the shrinking bracket (``exact_signals._bracketed_zeros``), unless a bound on |y| there cannot
beat the peak so far: first the Hermite cubic of the interval's end values and slopes (at most
max |y_end| + 4/27 (|y_0'| + |y_1'|)) plus its error, max |d^4 y / du^4| / 384, which spares the
series of almost every interval, then the series' own sum_p |C_p|. ``power_integrals`` is Gauss-Legendre quadrature of
y^2 and y^4 on the intervals, y at the nodes from the same modal form. Imported only through
``modal_signals`` once the compiled path is on.
"""
from __future__ import annotations

import numpy as np
from numba import njit

from .compiled_kernels import SUMS

RESET = 16          # grid steps between exponentials formed anew (the products between add one rounding each)
EPS = 2.0 ** -52
PRUNE_MARGIN = 1e-12  # an interval is searched unless its bound is below the peak so far by this much (relative)


@njit(cache=True)
def _modes(z, ci, si, Y, Vinv, d, lam, omega, RV, Bs):
    """(mu (M,), G (m, M), const (m,)): y_j(t0 + s) = const_j + Re(sum_m G[j, m] e^(mu_m s)) for
    the signals of rows RV (m, core modes: (row_c D) V) and Bs (m, 2K: row_c Y + row_s) from the
    piece's start z; modes with mu = 0 exactly are folded into the constant."""
    nc, nl, K, m = ci.size, lam.size, omega.size, RV.shape[0]
    w = np.empty(nc)
    for i in range(nc):
        acc = z[ci[i]]
        for k in range(2 * K):
            acc -= Y[i, k] * z[si[k]]
        w[i] = acc / d[i]
    keep = 0
    for l in range(nl):
        if lam[l] != 0:
            keep += 1
    mu = np.empty(keep + K, dtype=np.complex128)
    G = np.empty((m, keep + K), dtype=np.complex128)
    const = np.zeros(m)
    col = 0
    for l in range(nl):
        c = 0j
        for i in range(nc):
            c += Vinv[l, i] * w[i]
        if lam[l] == 0:
            for j in range(m):
                const[j] += (RV[j, l] * c).real
            continue
        mu[col] = lam[l]
        for j in range(m):
            G[j, col] = RV[j, l] * c
        col += 1
    for k in range(K):
        sn, cs = z[si[2 * k]], z[si[2 * k + 1]]
        mu[col + k] = 1j * omega[k]
        for j in range(m):
            G[j, col + k] = Bs[j, 2 * k] * (sn - 1j * cs) + Bs[j, 2 * k + 1] * (cs + 1j * sn)
    return mu, G, const


@njit(cache=True)
def _powers(mu, h, i, E1, P):
    """P <- e^(mu i h): formed anew every RESET steps, else the previous P times E1 = e^(mu h)."""
    if i == 0:
        P[:] = 1.0
    elif i % RESET == 0:
        t = i * h
        for m in range(mu.size):
            P[m] = np.exp(mu[m] * t)
    else:
        for m in range(mu.size):
            P[m] = P[m] * E1[m]


@njit(cache=True, fastmath=SUMS)
def _real_sum(Gr, Gi, Pr, Pi) -> float:
    """Re(sum_m (Gr + j Gi)_m (Pr + j Pi)_m)."""
    acc = 0.0
    for m in range(Gr.size):
        acc += Gr[m] * Pr[m] - Gi[m] * Pi[m]
    return acc


@njit(cache=True)
def _taylor(Gr, Gi, Pr, Pi, Qr, Qi, c0, C):
    """C[p] = Re(sum_m G_m P_m Q[p, m]) (+ c0 for p = 0): the series in u of one interval."""
    M = Gr.size
    gr, gi = np.empty(M), np.empty(M)
    for m in range(M):
        gr[m] = Gr[m] * Pr[m] - Gi[m] * Pi[m]
        gi[m] = Gr[m] * Pi[m] + Gi[m] * Pr[m]
    for p in range(C.size):
        C[p] = _real_sum(gr, gi, Qr[p], Qi[p])
    C[0] += c0


@njit(cache=True)
def _zero(C, d0: float, d1: float, rounds: int) -> float:
    """The zero u in (0, 1) of the series' derivative, whose values d0 at 0 and d1 at 1 differ
    in sign: Newton kept inside the shrinking bracket, bisection where a step would leave it,
    until the value is within its rounding or the step below 2^-50 (``_bracketed_zeros``)."""
    J = C.size
    lo, hi = 0.0, 1.0
    u = min(max(d0 / (d0 - d1), 0.25), 0.75)
    for _ in range(rounds):
        f = g = scale = 0.0
        for p in range(J - 1, 0, -1):           # Horner: f = sum p C_p u^(p-1), g = f', scale = sum |p C_p| u^(p-1)
            f = f * u + p * C[p]
            scale = scale * u + abs(p * C[p])
            if p >= 2:
                g = g * u + p * (p - 1) * C[p]
        if f * d0 > 0:
            lo = u
        else:
            hi = u
        step = 0.5 * (lo + hi)
        if g != 0:
            newton = u - f / g
            if np.isfinite(newton) and lo < newton < hi:
                step = newton
        if abs(f) <= 64 * EPS * scale or abs(step - u) <= 2.0 ** -50:
            break
        u = step
    return u


@njit(cache=True)
def _value(C, u: float) -> float:
    acc = 0.0
    for p in range(C.size - 1, -1, -1):
        acc = acc * u + C[p]
    return acc


@njit(cache=True)
def peaks(Z0, t0s, Ts, ns, ci, si, Y, Vinv, d, lam, omega, RV, Bs, offsets, best, at, order: int, rounds: int):
    """Raise best[j] (max |y_j - offsets[j]| so far) and at[j] (its time [s]) over the pieces
    starting at Z0[q] (t0s[q], Ts[q] long, ns[q] Taylor intervals of order `order`): every
    interval end and every zero of the derivative."""
    m = RV.shape[0]
    C = np.empty(order + 1)
    for q in range(Z0.shape[0]):
        mu, G, const = _modes(Z0[q], ci, si, Y, Vinv, d, lam, omega, RV, Bs)
        M, n = mu.size, ns[q]
        h = Ts[q] / n
        muh = mu * h
        E1 = np.exp(muh)
        Gr, Gi = np.ascontiguousarray(G.real), np.ascontiguousarray(G.imag)
        D = G * muh
        Dr, Di = np.ascontiguousarray(D.real), np.ascontiguousarray(D.imag)
        Qr, Qi = np.empty((order + 1, M)), np.empty((order + 1, M))
        have_q = False
        P = np.empty(M, dtype=np.complex128)
        Pr, Pi, Pr0, Pi0 = np.empty(M), np.empty(M), np.empty(M), np.empty(M)
        slope, level = np.zeros(m), np.zeros(m)
        fourth = _fourth_derivative_bounds(mu, G, h, Ts[q])
        for i in range(n + 1):
            _powers(mu, h, i, E1, P)
            for k in range(M):
                Pr[k], Pi[k] = P[k].real, P[k].imag
            for j in range(m):
                y = const[j] - offsets[j] + _real_sum(Gr[j], Gi[j], Pr, Pi)
                dy = _real_sum(Dr[j], Di[j], Pr, Pi)
                if abs(y) > best[j]:
                    best[j], at[j] = abs(y), t0s[q] + i * h
                # |y| on the interval is at most its Hermite cubic's bound plus the cubic's error
                hermite = max(abs(y), level[j]) + 4.0 / 27.0 * (abs(dy) + abs(slope[j])) + fourth[j] / 384.0
                if i > 0 and slope[j] * dy < 0 and not hermite * (1.0 + PRUNE_MARGIN) <= best[j]:   # NaN: searched
                    if not have_q:
                        _series_table(muh, Qr, Qi)
                        have_q = True
                    _taylor(Gr[j], Gi[j], Pr0, Pi0, Qr, Qi, const[j] - offsets[j], C)
                    bound = 0.0
                    for p in range(order + 1):
                        bound += abs(C[p])
                    if bound > best[j]:
                        u = _zero(C, slope[j], dy, rounds)
                        v = abs(_value(C, u))
                        if v > best[j]:
                            best[j], at[j] = v, t0s[q] + (i - 1) * h + u * h
                slope[j], level[j] = dy, abs(y)
            Pr0[:], Pi0[:] = Pr, Pi


@njit(cache=True)
def _fourth_derivative_bounds(mu, G, h: float, T: float):
    """Per signal, a bound on |d^4 y / du^4| over the piece (u = s / h): sum_m |G_m| |mu_m h|^4
    max(1, e^(Re mu_m T))."""
    m = G.shape[0]
    out = np.zeros(m)
    for k in range(mu.size):
        grow = max(1.0, np.exp(mu[k].real * T)) * abs(mu[k] * h) ** 4
        for j in range(m):
            out[j] += abs(G[j, k]) * grow
    return out


@njit(cache=True)
def _series_table(muh, Qr, Qi):
    """Q[p, m] = (mu_m h)^p / p! (real and imaginary parts)."""
    for m in range(muh.size):
        q = 1.0 + 0j
        for p in range(Qr.shape[0]):
            Qr[p, m], Qi[p, m] = q.real, q.imag
            q = q * muh[m] * (1.0 / (p + 1))


@njit(cache=True)
def _node_table(muh, nodes):
    """e^(mu_m h x_g) (real and imaginary parts, (nodes, modes)) for nodes symmetric about 1/2
    (x_(G-1-g) = 1 - x_g): the upper half as e^(mu h) / e^(mu h x_g), a conjugate product for a
    sine (mu h imaginary), so half the exponentials."""
    G, M = nodes.size, muh.size
    Er, Ei = np.empty((G, M)), np.empty((G, M))
    for k in range(M):
        a, b = muh[k].real, muh[k].imag
        whole = np.exp(muh[k])
        for g in range((G + 1) // 2):
            if a == 0.0:
                e = complex(np.cos(b * nodes[g]), np.sin(b * nodes[g]))
                mirror = whole * e.conjugate()
            else:
                e = np.exp(muh[k] * nodes[g])
                mirror = whole / e
            Er[g, k], Ei[g, k] = e.real, e.imag
            if G - 1 - g != g:
                Er[G - 1 - g, k], Ei[G - 1 - g, k] = mirror.real, mirror.imag
    return Er, Ei


@njit(cache=True)
def power_integrals(Z0, Ts, ns, ci, si, Y, Vinv, d, lam, omega, RV, Bs, nodes, weights):
    """(int y^2 dt, int y^4 dt) per signal over the pieces (as ``peaks``): Gauss-Legendre with
    `nodes` in [0, 1] and `weights` summing to 1 on each of a piece's ns[q] intervals."""
    m = RV.shape[0]
    i2, i4 = np.zeros(m), np.zeros(m)
    G_nodes = nodes.size
    for q in range(Z0.shape[0]):
        mu, G, const = _modes(Z0[q], ci, si, Y, Vinv, d, lam, omega, RV, Bs)
        M, n = mu.size, ns[q]
        h = Ts[q] / n
        muh = mu * h
        E1 = np.exp(muh)
        Er, Ei = _node_table(muh, nodes)
        P = np.empty(M, dtype=np.complex128)
        gr, gi = np.empty(M), np.empty(M)
        for i in range(n):
            _powers(mu, h, i, E1, P)
            for j in range(m):
                s2 = s4 = 0.0
                for k in range(M):
                    gk = G[j, k] * P[k]
                    gr[k], gi[k] = gk.real, gk.imag
                for g in range(G_nodes):
                    y = const[j] + _real_sum(gr, gi, Er[g], Ei[g])
                    y2 = y * y
                    s2 += weights[g] * y2
                    s4 += weights[g] * y2 * y2
                i2[j] += h * s2
                i4[j] += h * s4
    return i2, i4
