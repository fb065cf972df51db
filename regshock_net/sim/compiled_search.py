"""numba-compiled scalar searches of the compiled walk (``compiled_walk``, ``regshock_net[fast]``):
the guards' curves (g, g', g'') along a mode from the walk's start, on the modal form or on the
exact propagation, and ``event_location``'s searches on them, in the same order with the same
tolerances: ``_newton_bisection``, ``_rise``, ``EventLocator._root`` and ``EventLocator._search``
(the certified bisection), with the floors of ``guard_bounds``. A None there is NaN here.
Imported only through ``kernels`` (``compiled_kernels``' rule).
"""
from __future__ import annotations

import math

import numpy as np
from numba import njit

from .compiled_kernels import SUMS
from .compiled_trig import sincos_of

SEARCH_BUDGET = 64                # event_location.SEARCH_BUDGET


# --- the guards' curves: (g, g', g'') of guard i at tau from the walk's start -------------------

@njit(cache=True)
def _modal_curve(R, lam, c, tau):
    """Re(R (c e^(lam tau))) of one guard's (3, modes) rows R over the modal coordinates c:
    e^(lam tau) as e^(Re lam tau) (cos + j sin)(Im lam tau), the cos and sin of every mode at
    once (``compiled_trig.sincos_of``) and the factor e^0 = 1 of a sine's exponent (no real
    part) without an exp; the sums in any order (``_modal_sums``)."""
    m = lam.size
    w, mag = np.empty(m), np.empty(m)
    for q in range(m):
        w[q] = lam[q].imag
        mag[q] = 1.0 if lam[q].real == 0.0 else math.exp(lam[q].real * tau)
    co, si = np.empty(m), np.empty(m)
    sincos_of(w, tau, co, si)
    return _modal_sums(R, c, mag, co, si)


@njit(cache=True, fastmath=SUMS)
def _modal_sums(R, c, mag, co, si):
    """Re(R[row] . (c mag (co + j si))) per row of R (3, modes), each sum in any order (SIMD)."""
    out = np.zeros(3)
    for row in range(3):
        acc = 0.0
        for q in range(c.size):
            er, ei = mag[q] * co[q], mag[q] * si[q]
            pr = c[q].real * er - c[q].imag * ei
            pi = c[q].real * ei + c[q].imag * er
            acc += R[row, q].real * pr - R[row, q].imag * pi
        out[row] = acc
    return out


@njit(cache=True)
def _propagate(ex, tau):
    """propagate(tau, z0) (``Propagator.propagate``) of the split with the core's eigenbasis:
    ex = (z0, ci, si, (Ys, Yc) = Y's columns of each sine's two states, Vc, Vinv, lam_c, d,
    omega, w0), w0 = z0[ci] - Y z0[si]."""
    z0, ci, si, Yq, Vc, Vinv, lam_c, d, omega, w0 = ex
    if tau == 0.0:
        return z0.copy()
    z = np.empty(z0.size)
    K = omega.size
    xs, xc = np.empty(K), np.empty(K)          # each sine's two states at tau
    cos_t, sin_t = np.empty(K), np.empty(K)
    sincos_of(omega, tau, cos_t, sin_t)
    for k in range(K):
        cs, sn = cos_t[k], sin_t[k]
        s0, c0 = z0[si[2 * k]], z0[si[2 * k + 1]]
        xs[k] = s0 * cs + c0 * sn
        xc[k] = c0 * cs - s0 * sn
    n = ci.size
    e = np.exp(lam_c * tau)
    acc = np.empty(n)
    ve = np.empty(lam_c.size, dtype=np.complex128)
    for a in range(n):
        for q in range(lam_c.size):
            ve[q] = Vc[a, q] * e[q]
        s_a = 0.0
        for b in range(n):
            s = 0.0 + 0.0j
            for q in range(lam_c.size):
                s += ve[q] * Vinv[q, b]
            s_a += d[a] * s.real / d[b] * w0[b]
        acc[a] = s_a
    forced = np.empty(n)
    _forced(Yq[0], Yq[1], xs, xc, forced)
    for a in range(n):
        z[ci[a]] = acc[a] + forced[a]
    for k in range(K):
        z[si[2 * k]], z[si[2 * k + 1]] = xs[k], xc[k]
    return z


@njit(cache=True, fastmath=SUMS)
def _forced(Ys, Yc, xs, xc, out):
    """out[a] = Y[a] . xi, the sines' forced response on the core, from Y's columns of each
    sine's two states (Ys, Yc) and those states (xs, xc); each sum in any order (SIMD)."""
    for a in range(Ys.shape[0]):
        acc = 0.0
        for k in range(xs.size):
            acc += Ys[a, k] * xs[k] + Yc[a, k] * xc[k]
        out[a] = acc


@njit(cache=True)
def _exact_curve(rows, ex, tau):
    """rows @ propagate(tau, z0): (g, g', g'') of one guard's (3, dim) rows."""
    z = _propagate(ex, tau)
    out = np.zeros(3)
    for row in range(3):
        acc = 0.0
        for p in range(z.size):
            acc += rows[row, p] * z[p]
        out[row] = acc
    return out


@njit(cache=True)
def _curve(i, exact, tau, cv):
    """(g, g', g'') of guard i at tau: on the exact propagation (a guard on its boundary) or the
    modal form; cv = (mo, ex, rows): mo = (modal rows (guards, 3, modes), lam, c), ex as
    ``_exact_curve``, rows the exact rows (guards, 3, dim)."""
    if exact:
        return _exact_curve(cv[2][i], cv[1], tau)
    mo = cv[0]
    return _modal_curve(mo[0][i], mo[1], mo[2], tau)


# --- the scalar searches of event_location ------------------------------------------------------

@njit(cache=True)
def _newton_bisection(i, exact, order, sign, cv, a, b, xtol, fa, fb):
    """``event_location._newton_bisection`` on (sign p[order], sign p[order + 1]) of the curve."""
    lo, hi = a, b
    tau = a + (b - a) * fa / (fa - fb) if fa > fb else b
    p = _curve(i, exact, tau, cv)
    g, dg = sign * p[order], sign * p[order + 1]
    for _ in range(200):
        if g == 0.0:
            return tau
        if g > 0:
            lo = tau
        else:
            hi = tau
        step = -g / dg if dg != 0.0 else np.inf
        if abs(step) <= xtol:
            return min(max(tau + step, lo), hi)
        new = tau + step
        if not lo < new < hi or abs(step) > 0.5 * (hi - lo):
            new = 0.5 * (lo + hi)
        if hi - lo <= xtol or abs(new - tau) <= xtol:
            return new
        tau = new
        p = _curve(i, exact, tau, cv)
        g, dg = sign * p[order], sign * p[order + 1]
    return hi


@njit(cache=True)
def _rise(i, exact, cv, a, b, xtol, tol):
    """``event_location._rise``; NaN for None."""
    near = a + 1e-6 * (b - a)
    d0, d1 = _curve(i, exact, near, cv)[1], _curve(i, exact, b, cv)[1]
    if not d0 > 0 > d1:
        return np.nan
    tm = _newton_bisection(i, exact, 1, 1.0, cv, near, b, xtol, d0, d1)
    return tm if _curve(i, exact, tm, cv)[0] > tol else np.nan


@njit(cache=True)
def _root(i, exact, cv, a, b, ga, gb, t0, tol):
    """``EventLocator._root``; NaN for None."""
    xtol = 1e-13 * max(1.0, t0 + b)
    if gb >= -tol:
        da, db = _curve(i, exact, a, cv)[1], _curve(i, exact, b, cv)[1]
        if not da < 0 < db:
            return np.nan
        tm = _newton_bisection(i, exact, 1, -1.0, cv, a, b, max(xtol, 1e-6 * (b - a)), -da, -db)
        gm = _curve(i, exact, tm, cv)[0]
        if gm >= -tol:
            return np.nan
        b, gb = tm, gm
    fa, fb = ga, gb
    if ga <= 0:
        lo = a
        step = (b - a) * 1e-6
        while step > 1e-15 * max(1.0, t0 + a) and _curve(i, exact, a + step, cv)[0] < 0:
            step /= 10
        if _curve(i, exact, a + step, cv)[0] < 0:
            rise = _rise(i, exact, cv, lo, b, xtol, tol)
            if np.isnan(rise):
                return a if a > 0 else max(step, 1e-15 * max(1.0, t0))
            step = rise - lo
        a = lo + step
        fa, fb = _curve(i, exact, a, cv)[0], _curve(i, exact, b, cv)[0]
    if fb >= 0:
        return np.nan
    if fa <= 0:
        return a
    return _newton_bisection(i, exact, 0, 1.0, cv, a, b, xtol, fa, fb)


@njit(cache=True)
def _cubic_min(g, d, e, b, length):
    """``guard_bounds._scalar_cubic_floor``."""
    out = min(g, g + length * (d + length * (0.5 * e - length * b / 6.0)))
    root = math.sqrt(max(e * e + 2.0 * b * d, 0.0))
    big = e + math.copysign(root, e)
    for s in (big / b if b > 0 else 0.0, -2.0 * d / big if big != 0 else 0.0):
        s = min(max(s, 0.0), length)
        out = min(out, g + s * (d + s * (0.5 * e - s * b / 6.0)))
    return out


@njit(cache=True)
def _floor(ga, da, ea, gb, db, eb, h, b3):
    """``guard_bounds.scalar_floor``."""
    half = 0.5 * h
    return min(_cubic_min(ga, da, ea, b3, half), _cubic_min(gb, -db, eb, b3, half))


@njit(cache=True)
def _drop_root(i, cv, drop, t0):
    """``event_location._drop_root`` on the modal curve."""
    a, b, ga, gb = drop[0], drop[1], drop[2], drop[3]
    return _newton_bisection(i, False, 0, 1.0, cv, a, b, 1e-13 * max(1.0, t0 + b), ga, gb)


@njit(cache=True)
def _search(i, exact, cv, a, b, end_a, end_b, bound3, h_fine, t0, tol):
    """``EventLocator._search``: (root or NaN, seen)."""
    xtol = 1e-13 * max(1.0, t0 + b)
    stack = np.empty((2 * SEARCH_BUDGET + 2, 8))
    stack[0, 0], stack[0, 1] = a, b
    stack[0, 2:5] = end_a
    stack[0, 5:8] = end_b
    top = 1
    have_drop = False
    drop = np.zeros(4)
    budget = SEARCH_BUDGET
    while top:
        top -= 1
        a, b = stack[top, 0], stack[top, 1]
        ga, da, ea, gb, db, eb = stack[top, 2], stack[top, 3], stack[top, 4], stack[top, 5], stack[top, 6], \
            stack[top, 7]
        monotone = False
        if gb < -tol < 0 < ga:
            half = 0.5 * (b - a)
            rise = 0.5 * bound3 * half * half
            monotone = max(da, da + ea * half + rise, db, db - eb * half + rise) < 0
        if gb < -tol and (b - a <= h_fine * (1 + 1e-9) or monotone):
            if ga <= 0 and have_drop:
                return _drop_root(i, cv, drop, t0), b
            root = _root(i, exact, cv, a, b, ga, gb, t0, tol)
            if not np.isnan(root):
                return root, (root if monotone else b)
        elif b - a > xtol and budget and _floor(ga, da, ea, gb, db, eb, b - a, bound3) < -tol:
            budget -= 1
            m = 0.5 * (a + b)
            em = _curve(i, exact, m, cv)
            stack[top, 0], stack[top, 1] = m, b
            stack[top, 2:5] = em
            stack[top, 5], stack[top, 6], stack[top, 7] = gb, db, eb
            stack[top + 1, 0], stack[top + 1, 1] = a, m
            stack[top + 1, 2], stack[top + 1, 3], stack[top + 1, 4] = ga, da, ea
            stack[top + 1, 5:8] = em
            top += 2
            continue
        if ga > 0 >= gb:
            have_drop = True
            drop[0], drop[1], drop[2], drop[3] = a, b, ga, gb
        elif gb > 0:
            have_drop = False
    return np.nan, b


@njit(cache=True)
def _last_drop(G_all, n, i, tau, h, out):
    """``event_location._drop`` of G_all[:n, i] into out; False for None."""
    m = -1
    for j in range(n):
        if G_all[j, i] > 0:
            m = j
    if m < 0 or m == n - 1:
        return False
    out[0], out[1], out[2], out[3] = tau + m * h, tau + (m + 1) * h, G_all[m, i], G_all[m + 1, i]
    return True


@njit(cache=True)
def _before(root, seen, row, root2, seen2, row2):
    """(root, seen, row) < (root2, seen2, row2), as tuples compare."""
    if root != root2:
        return root < root2
    if seen != seen2:
        return seen < seen2
    return row < row2
