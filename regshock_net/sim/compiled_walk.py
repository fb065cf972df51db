"""numba-compiled bracketing walk of one mode from one event to the next (``regshock_net[fast]``).

``walk`` is ``event_location.EventLocator.next_event`` on the exact walk of a split propagator
with a core eigenbasis (a car on a many-sine road), as one compiled call: the same grid (the
ladder's step or the certified guard step), the same batches, floors (``guard_bounds``), drops,
dip and graze handling, the certified bisection (``_search``) and the Newton refinement
(``_root``, ``_rise``, ``_newton_bisection``), in the same order and with the same tolerances.
It returns the instant and the guard of the first crossing; the caller polishes it on the
exactly propagated guard (``_ExactWalk.polish``), as on the numpy path.

The states of a batch are formed in the split coordinates, as ``Propagator.steps`` does: the
core's free response w = Re(D V (c e^(lam t))) from its eigenbasis and the sine states rotated
(chained rotations by one step's cos/sin, k eps over a batch of k steps). A guard row over the
state is taken as its core part on w plus Q = G_core Y + G_sines on the sine states, O(guards
(core + 2K)) a grid point; states themselves (for the zero tolerance) are formed only in a batch
where something happens. Guards are followed, as on the numpy path, on the modal form from the
walk's start (``kernels.ModalGuards``), and a guard that starts on its boundary on the exact
propagation from the walk's start state.

Imported only through ``kernels`` (``compiled_kernels``' rule: never by ``regshock check`` or a
short ``simulate``).
"""
from __future__ import annotations

import math

import numpy as np
from numba import njit

from .compiled_kernels import grid_step

ZERO = 1e-9                       # mode_selection.ZERO
LOG_GROWTH = math.log(1e3)        # event_location.LOG_GROWTH
SEARCH_BUDGET = 64                # event_location.SEARCH_BUDGET


# --- the guards' curves: (g, g', g'') of guard i at tau from the walk's start -------------------

@njit(cache=True)
def _modal_curve(R, lam, c, tau):
    """``compiled_kernels.modal_curve``: Re(R (c e^(lam tau))) of one guard's (3, modes) rows."""
    out = np.zeros(3)
    for q in range(lam.size):
        e = c[q] * np.exp(lam[q] * tau)
        for row in range(3):
            out[row] += R[row, q].real * e.real - R[row, q].imag * e.imag
    return out


@njit(cache=True)
def _propagate(ex, tau):
    """propagate(tau, z0) (``Propagator.propagate``) of the split with the core's eigenbasis:
    ex = (z0, ci, si, Y, Vc, Vinv, lam_c, d, omega, w0), w0 = z0[ci] - Y z0[si]."""
    z0, ci, si, Y, Vc, Vinv, lam_c, d, omega, w0 = ex
    if tau == 0.0:
        return z0.copy()
    z = np.empty(z0.size)
    K = omega.size
    xi_h = np.empty(2 * K)
    for k in range(K):
        cs, sn = math.cos(omega[k] * tau), math.sin(omega[k] * tau)
        s0, c0 = z0[si[2 * k]], z0[si[2 * k + 1]]
        xi_h[2 * k] = s0 * cs + c0 * sn
        xi_h[2 * k + 1] = c0 * cs - s0 * sn
    n = ci.size
    e = np.exp(lam_c * tau)
    for a in range(n):
        acc = 0.0
        for b in range(n):
            s = 0.0 + 0.0j
            for q in range(lam_c.size):
                s += Vc[a, q] * e[q] * Vinv[q, b]
            acc += d[a] * s.real / d[b] * w0[b]
        for b in range(2 * K):
            acc += Y[a, b] * xi_h[b]
        z[ci[a]] = acc
    for b in range(2 * K):
        z[si[b]] = xi_h[b]
    return z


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


# --- the walk -----------------------------------------------------------------------------------

@njit(cache=True)
def walk(gk, dk, ek, span, t0, chunk, h_guard, growth, ladder, grid, both_ct, Qt, Yt, size, bound_data, cv):
    """``EventLocator.next_event`` of the exact walk from its start values gk, dk, ek (g, g', g''
    per guard, exact, gk already set to 0 within its zero tolerance) over (0, span] [s]:
    (found, tau of the first crossing from the walk's start, its guard). ladder = (fastest,
    min_real) and grid = (|lam|, Re lam) of the mode (``grid_step``); both_ct (core, 3 guards)
    and Qt (2K, 3 guards): the rows of g, g', g'' over w and the sine states, transposed (walked
    side by side), Yt = Y^T; size (guards, dim)
    the zero tolerance's magnitudes; bound_data = (|G D V| (guards, core), |q| (guards, K))
    of ``guard_bounds.SplitBounds``; cv as ``_curve``."""
    z0, ci, si, Y, Vc, Vinv, lam_c, dsc, omega, w0 = cv[1]
    rdv, q_norm = bound_data
    r = gk.size
    n, K, dim = ci.size, omega.size, z0.size
    lam_abs3 = np.abs(lam_c) ** 3
    rho = np.maximum(lam_c.real, 0.0)
    om3 = omega ** 3
    # the walk's state at tau_k: core coordinates (free response) and sine states
    xi = np.empty(2 * K)
    for b in range(2 * K):
        xi[b] = z0[si[b]]
    w = w0.copy()
    x_norm = np.empty(K)
    for k in range(K):
        x_norm[k] = math.hypot(xi[2 * k], xi[2 * k + 1])
    sine_b3 = np.zeros(r)                       # |g'''| bound's sine part: constant along the mode
    for i in range(r):
        acc = 0.0
        for k in range(K):
            acc += x_norm[k] * om3[k] * q_norm[i, k]
        sine_b3[i] = acc
    peak = np.maximum(gk, 0.0)
    gk, dk, ek = gk.copy(), dk.copy(), ek.copy()
    has_drop = np.zeros(r, dtype=np.bool_)
    drops = np.zeros((r, 4))
    tau_k = 0.0
    cmax = chunk + 1
    Gv = np.empty((cmax, r))                    # values at tau_k + j h, j = 0..k (row 0: gk)
    Dv = np.empty((cmax, r))
    Ev = np.empty((cmax, r))
    W = np.empty((cmax, n))
    XI = np.empty((cmax, 2 * K))
    CC = np.empty((cmax, n), dtype=np.complex128)   # core modal coordinates at each grid point
    b3 = np.empty((cmax, r))
    fl = np.empty((cmax, r))
    tol = np.empty((cmax, r))
    crossing = np.zeros((cmax, r), dtype=np.bool_)
    hidden = np.zeros((cmax, r), dtype=np.bool_)
    drop = np.zeros(4)
    cz = np.empty(dim)
    core = np.empty(n)
    accs = np.empty(3 * r)
    rot_c, rot_s = np.empty(K), np.empty(K)
    f_core = np.empty(n, dtype=np.complex128)
    h_rot = -1.0
    while tau_k < span:
        h_fine = grid_step(tau_k, ladder[0], ladder[1], grid[0], grid[1])
        h = max(h_fine, h_guard)
        certified = growth * chunk * h <= LOG_GROWTH
        if not certified:
            h = h_fine
        left = span - tau_k
        if left <= h * (1 + 1e-9) or left - h < 1e-12 * span:
            h, k = left, 1
        else:
            k = int(min(chunk, max(1.0, math.floor(left / h - 1e-9))))
        if h != h_rot:
            for q in range(K):
                rot_c[q], rot_s[q] = math.cos(omega[q] * h), math.sin(omega[q] * h)
            for q in range(n):
                f_core[q] = np.exp(lam_c[q] * h)
            h_rot = h
        # modal core coordinates at tau_k: c = V^-1 (w / d) (Propagator._core_steps)
        for q in range(n):
            s = 0.0 + 0.0j
            for b in range(n):
                s += Vinv[q, b] * (w[b] / dsc[b])
            CC[0, q] = s
        for b in range(2 * K):
            XI[0, b] = xi[b]
        for b in range(n):
            W[0, b] = w[b]
        Gv[0, :] = gk
        Dv[0, :] = dk
        Ev[0, :] = ek
        for j in range(1, k + 1):
            for q in range(n):
                CC[j, q] = CC[0, q] * np.exp(lam_c[q] * (h * j))
            for b in range(n):
                s = 0.0
                for q in range(n):
                    s += (Vc[b, q] * CC[j, q]).real
                W[j, b] = s * dsc[b]
            for q in range(K):
                sn, cs = XI[j - 1, 2 * q], XI[j - 1, 2 * q + 1]
                XI[j, 2 * q] = sn * rot_c[q] + cs * rot_s[q]
                XI[j, 2 * q + 1] = cs * rot_c[q] - sn * rot_s[q]
            accs[:] = 0.0                       # every row's sum in b order, the rows side by side
            for b in range(n):
                x = W[j, b]
                for row in range(3 * r):
                    accs[row] += both_ct[b, row] * x
            for b in range(2 * K):
                x = XI[j, b]
                for row in range(3 * r):
                    accs[row] += Qt[b, row] * x
            for i in range(r):
                Gv[j, i], Dv[j, i], Ev[j, i] = accs[i], accs[r + i], accs[2 * r + i]
        anything = False
        for j in range(k):
            for i in range(r):
                crossing[j, i] = Dv[j, i] < 0 and Dv[j + 1, i] > 0
                hidden[j, i] = False
                if crossing[j, i] or Gv[j + 1, i] < 0:
                    anything = True
        if certified:                           # per step, |g'''| bound from its start (SplitBounds)
            quick_ok = True
            half = 0.5 * h
            for j in range(k):
                for i in range(r):
                    acc = sine_b3[i]
                    for q in range(n):
                        acc += abs(CC[j, q]) * (lam_abs3[q] * math.exp(min(rho[q] * h, 700.0))) * rdv[i, q]
                    b3[j, i] = acc
                    cubic = acc * half ** 3 / 6.0
                    quick = min(Gv[j, i] - abs(Dv[j, i]) * half + min(Ev[j, i], 0.0) * (0.5 * half * half),
                                Gv[j + 1, i] - abs(Dv[j + 1, i]) * half + min(Ev[j + 1, i], 0.0) * (0.5 * half * half)
                                ) - cubic
                    fl[j, i] = quick
                    if quick < 0:
                        quick_ok = False
            if not quick_ok:
                for j in range(k):
                    for i in range(r):
                        fl[j, i] = _floor(Gv[j, i], Dv[j, i], Ev[j, i], Gv[j + 1, i], Dv[j + 1, i], Ev[j + 1, i],
                                          h, b3[j, i])
                        if fl[j, i] < 0:
                            anything = True
        if anything:
            for j in range(k):                  # the zero tolerance from the states at the steps' ends
                need = False                    # (where a guard is below zero, dips or has a floor below)
                for i in range(r):
                    if Gv[j + 1, i] < 0 or crossing[j, i] or certified and fl[j, i] < 0:
                        need = True
                if not need:
                    continue
                for b in range(n):
                    core[b] = W[j + 1, b]
                for p in range(2 * K):
                    x = XI[j + 1, p]
                    for b in range(n):
                        core[b] += Yt[p, b] * x
                for b in range(n):
                    cz[ci[b]] = abs(core[b])
                for p in range(2 * K):
                    cz[si[p]] = abs(XI[j + 1, p])
                for i in range(r):
                    acc = 0.0
                    for p in range(dim):
                        acc += cz[p] * size[i, p]
                    tol[j, i] = ZERO * acc + 1e-300
                    if Gv[j + 1, i] < -tol[j, i]:
                        crossing[j, i] = True
                    hidden[j, i] = certified and fl[j, i] < -tol[j, i] and not crossing[j, i]
            for j in range(k):
                any_j = False
                for i in range(r):
                    if crossing[j, i] or hidden[j, i]:
                        any_j = True
                if not any_j:
                    continue
                a = tau_k + j * h
                n_found = 0
                f_root, f_seen, f_row = np.empty(r), np.empty(r), np.empty(r, dtype=np.int64)
                for i in range(r):
                    if not (crossing[j, i] or hidden[j, i]):
                        continue
                    seen = a + h
                    have = False
                    if crossing[j, i] and Gv[j, i] <= 0:
                        top = peak[i]
                        for jj in range(j + 1):
                            top = max(top, Gv[jj, i])
                        if top > tol[j, i]:
                            have = _last_drop(Gv, j + 1, i, tau_k, h, drop)
                            if not have and has_drop[i]:
                                drop[:] = drops[i]
                                have = True
                    on_b = Gv[j, i] <= 0
                    root = np.nan
                    if have:
                        root = _drop_root(i, cv, drop, t0)
                    elif crossing[j, i] and h <= h_fine:
                        root = _root(i, on_b, cv, a, a + h, Gv[j, i], Gv[j + 1, i], t0, tol[j, i])
                        if np.isnan(root) and certified and fl[j, i] < -tol[j, i]:
                            hidden[j, i] = True
                    if not have and (hidden[j, i] or not crossing[j, i] or h > h_fine):
                        root, seen = _search(i, on_b, cv, a, a + h,
                                             np.array([Gv[j, i], Dv[j, i], Ev[j, i]]),
                                             np.array([Gv[j + 1, i], Dv[j + 1, i], Ev[j + 1, i]]),
                                             b3[j, i], h_fine, t0, tol[j, i])
                    if not np.isnan(root):
                        f_root[n_found], f_seen[n_found], f_row[n_found] = root, seen, i
                        n_found += 1
                if n_found:
                    first = f_seen[:n_found].min() + h_fine * (1 + 1e-9)
                    best = -1
                    for f in range(n_found):          # the least (root, seen, guard) seen in time
                        if f_seen[f] <= first:
                            if best < 0 or _before(f_root[f], f_seen[f], f_row[f], f_root[best], f_seen[best],
                                                   f_row[best]):
                                best = f
                    return True, f_root[best], f_row[best]
        for i in range(r):
            if Gv[k, i] <= 0:                   # where each guard now at or below zero went there
                if _last_drop(Gv, k + 1, i, tau_k, h, drop):
                    drops[i, :] = drop
                    has_drop[i] = True
            else:
                has_drop[i] = False
            for j in range(1, k + 1):
                peak[i] = max(peak[i], Gv[j, i])
        gk[:] = Gv[k]
        dk[:] = Dv[k]
        ek[:] = Ev[k]
        for b in range(n):
            w[b] = W[k, b]
        for b in range(2 * K):
            xi[b] = XI[k, b]
        tau_k = span if k == 1 and h == left else tau_k + k * h
    return False, 0.0, -1


@njit(cache=True)
def _guard_step(z0, ci, si, Y, Vinv, d, omega, rdv, q_norm, lam_c, fastest):
    """``event_location._guard_step`` from the walk's start state z0 (``SplitBounds.terms``):
    (0.2 / rate on the ladder's powers of two, the bounds' fastest growth rate [1/s])."""
    r, n, K = rdv.shape[0], ci.size, omega.size
    growth = 0.0
    for q in range(lam_c.size):
        growth = max(growth, lam_c[q].real)
    xi = np.empty(2 * K)
    for b in range(2 * K):
        xi[b] = z0[si[b]]
    cabs = np.empty(n)
    w = np.empty(n)
    for a in range(n):
        acc = z0[ci[a]]
        s = 0.0
        for b in range(2 * K):
            s += Y[a, b] * xi[b]
        w[a] = (acc - s) / d[a]
    for q in range(n):
        s = 0.0 + 0.0j
        for b in range(n):
            s += Vinv[q, b] * w[b]
        cabs[q] = abs(s)
    rate = 0.0
    for i in range(r):
        b0, b3 = 0.0, 0.0                       # the core part
        for q in range(n):
            mag = rdv[i, q] * cabs[q]
            b0 += mag
            b3 += mag * abs(lam_c[q]) ** 3
        if b0 > 0:
            rate = max(rate, np.cbrt(b3 / b0))
        b0, b3 = 0.0, 0.0                       # the sine part
        for k in range(K):
            x = math.hypot(xi[2 * k], xi[2 * k + 1])
            b0 += q_norm[i, k] * x
            b3 += q_norm[i, k] * (omega[k] ** 3 * x)
        if b0 > 0:
            rate = max(rate, np.cbrt(b3 / b0))
    if not (rate > 0 and np.isfinite(rate)):
        return 0.0, growth
    return (0.2 / fastest) * 2.0 ** math.floor(math.log2(max(fastest / rate, 1.0))), growth


@njit(cache=True)
def next_event(z0, t0, span, chunk, both, ladder, grid, both_ct, Qt, Yt, size, bound_data, split, modal, rows):
    """``EventLocator.next_event`` of the exact walk in one call: (found, instant from t0 [s],
    the state there) of the first crossing in (0, span] from the state z0. The start values
    (zero within the tolerance set to 0), the guard step, the ``walk``, and the polish of its
    instant by one Newton step on the exactly propagated guard (``_ExactWalk.polish``). split =
    (ci, si, Y, Vc, Vinv, lam_c, d, omega); modal = (the guards' rows (guards, 3, modes) over the
    modal form, its exponents lam); rows (guards, 3, dim) over the state."""
    ci, si, Y, Vc, Vinv, lam_c, dsc, omega = split
    r = rows.shape[0]
    dim = z0.size
    n, K = ci.size, omega.size
    w0 = np.empty(n)
    for a in range(n):
        s = 0.0
        for b in range(2 * K):
            s += Y[a, b] * z0[si[b]]
        w0[a] = z0[ci[a]] - s
    m = modal[1].size
    c = np.empty(m, dtype=np.complex128)       # the modal coordinates (``ModalGuards.coordinates``)
    for q in range(n):
        s = 0.0 + 0.0j
        for b in range(n):
            s += Vinv[q, b] * (w0[b] / dsc[b])
        c[q] = s
    for k in range(K):
        c[n + k] = z0[si[2 * k]] - 1j * z0[si[2 * k + 1]]
    ex = (z0, ci, si, Y, Vc, Vinv, lam_c, dsc, omega, w0)
    cv = ((modal[0], modal[1], c), ex, rows)
    start = np.zeros(3 * r)
    for row in range(3 * r):
        acc = 0.0
        for p in range(dim):
            acc += both[row, p] * z0[p]
        start[row] = acc
    gk, dk, ek = start[:r].copy(), start[r:2 * r].copy(), start[2 * r:].copy()
    for i in range(r):
        acc = 0.0
        for p in range(dim):
            acc += abs(z0[p]) * size[i, p]
        if abs(gk[i]) <= ZERO * acc + 1e-300:
            gk[i] = 0.0                          # starts on its boundary
    h_guard, growth = _guard_step(z0, ci, si, Y, Vinv, dsc, omega, bound_data[0], bound_data[1], lam_c,
                                  ladder[0])
    found, tau, row = walk(gk, dk, ek, span, t0, chunk, h_guard, growth, ladder, grid, both_ct, Qt, Yt, size,
                           bound_data, cv)
    if not found:
        return False, 0.0, z0
    z = _propagate(ex, tau)
    g, slope = 0.0, 0.0
    for p in range(dim):
        g += rows[row, 0, p] * z[p]
        slope += rows[row, 1, p] * z[p]
    if slope < 0 and g != 0.0:
        step = -g / slope
        if abs(step) > 1e-16 * max(1.0, t0 + tau) and tau + step > 0:
            tau += step
            z = _propagate(ex, tau)
    return True, tau, z
