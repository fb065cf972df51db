"""numba-compiled pieces of the per-event loop (``compiled_loop``; the extra ``regshock_net[fast]``).

Imported only through ``kernels.loop_module`` (numba's disk cache set first), never by
``regshock check`` or a short ``simulate``. Each function ports a numpy reference:

- ``modal_event``: ``EventLocator.next_event`` on the guards' modal form (``_ModalWalk``), the
  same grid, floors and Newton refinement, then the event's exact state and its polish
  (``_ExactWalk.polish``). It handles the plain case, a guard that goes from clearly positive
  to clearly negative on a grid step no longer than the ladder's; anything else (a dip, a
  hidden crossing, a guard that starts on its boundary or stays at zero) returns FALLBACK and
  the numpy walk takes the event from the start.
- ``boundary_rows``: the guards at their boundary at an event (``SwitchingLogic.transition``).

A transition's candidates are re-evaluated by ``compiled_candidates`` (``compiled_replay``).
"""
from __future__ import annotations

import math

import numpy as np
from numba import njit

from .compiled_kernels import batch_step, grid_step

NONE, EVENT, FALLBACK = 0, 1, 2
ZERO = 1e-9                       # mode_selection.ZERO
TIME_TOL = 1e-12                  # mode_selection.TIME_TOL


@njit(cache=True)
def _guard_step(c, mag, lam_abs, rho, fastest):
    """``event_location._guard_step`` on the modal bounds (``ModalBounds.terms`` at 0)."""
    growth = 0.0
    for v in rho:
        growth = max(growth, v)
    rate = 0.0
    for i in range(mag.shape[0]):
        b0 = 0.0
        b3 = 0.0
        for m in range(mag.shape[1]):
            a = mag[i, m] * abs(c[m])
            b0 += a
            b3 += a * lam_abs[m] ** 3
        if b0 > 0:
            rate = max(rate, np.cbrt(b3 / b0))
    if not (rate > 0 and np.isfinite(rate)):
        return 0.0, growth
    return (0.2 / fastest) * 2.0 ** math.floor(math.log2(max(fastest / rate, 1.0))), growth


@njit(cache=True)
def _cubic(g, d, e, b, s):
    return g + s * (d + s * (0.5 * e - s * b / 6.0))


@njit(cache=True)
def _cubic_floor(g, d, e, b, length):
    """``guard_bounds._scalar_cubic_floor``."""
    out = min(g, _cubic(g, d, e, b, length))
    root = math.sqrt(max(e * e + 2.0 * b * d, 0.0))
    big = e + math.copysign(root, e)
    s1 = big / b if b > 0 else 0.0
    s2 = -2.0 * d / big if big != 0 else 0.0
    out = min(out, _cubic(g, d, e, b, min(max(s1, 0.0), length)))
    return min(out, _cubic(g, d, e, b, min(max(s2, 0.0), length)))


@njit(cache=True)
def _curve(rates, row, c, lam, tau):
    """(g, g') of guard `row` at tau from modal coordinates c (``GuardCurves.curve``)."""
    g = 0.0
    d = 0.0
    for m in range(lam.size):
        e = c[m] * np.exp(lam[m] * tau)
        g += (rates[0, row, m] * e).real
        d += (rates[1, row, m] * e).real
    return g, d


@njit(cache=True)
def _curve3(rates, row, c, lam, tau):
    """(g, g', g'') of guard `row` at tau."""
    out = np.zeros(3)
    for m in range(lam.size):
        e = c[m] * np.exp(lam[m] * tau)
        for p in range(3):
            out[p] += (rates[p, row, m] * e).real
    return out


@njit(cache=True)
def _slope_ceiling(da, ea, db, eb, h, bound3):
    """``guard_bounds.scalar_slope_ceiling``."""
    half = 0.5 * h
    rise = 0.5 * bound3 * half * half
    return max(da, da + ea * half + rise, db, db - eb * half + rise)


@njit(cache=True)
def _search(rates, row, c, lam, a, b, ga, da, ea, gb, db, eb, bound3, h_fine, t0, tol):
    """``EventLocator._search`` on a modal curve: (status, first crossing, where it was seen
    below -tol); FALLBACK where the numpy search would leave the plain case (a piece that
    starts at zero with no drop before it)."""
    xtol = 1e-13 * max(1.0, t0 + b)
    cap = 2 * 64 + 4
    A, B = np.empty(cap), np.empty(cap)
    EA, EB = np.empty((cap, 3)), np.empty((cap, 3))
    A[0], B[0] = a, b
    EA[0, 0], EA[0, 1], EA[0, 2] = ga, da, ea
    EB[0, 0], EB[0, 1], EB[0, 2] = gb, db, eb
    n = 1
    has_drop = False
    drop_a = drop_b = drop_ga = drop_gb = 0.0
    budget = 64
    while n:
        n -= 1
        pa, pb = A[n], B[n]
        ga_, da_, ea_ = EA[n, 0], EA[n, 1], EA[n, 2]
        gb_, db_, eb_ = EB[n, 0], EB[n, 1], EB[n, 2]
        monotone = gb_ < -tol < 0 < ga_ and _slope_ceiling(da_, ea_, db_, eb_, pb - pa, bound3) < 0
        if gb_ < -tol and (pb - pa <= h_fine * (1 + 1e-9) or monotone):
            if ga_ <= 0 and has_drop:
                root = _newton_bisection(rates, row, c, lam, drop_a, drop_b, 1e-13 * max(1.0, t0 + drop_b),
                                         drop_ga, drop_gb)
                return EVENT, root, pb
            if ga_ <= 0:
                return FALLBACK, 0.0, pb
            root = _newton_bisection(rates, row, c, lam, pa, pb, 1e-13 * max(1.0, t0 + pb), ga_, gb_)
            return EVENT, root, (root if monotone else pb)
        elif pb - pa > xtol and budget and min(_cubic_floor(ga_, da_, ea_, bound3, 0.5 * (pb - pa)),
                                               _cubic_floor(gb_, -db_, eb_, bound3, 0.5 * (pb - pa))) < -tol:
            budget -= 1
            m = 0.5 * (pa + pb)
            em = _curve3(rates, row, c, lam, m)
            A[n], B[n] = m, pb
            EA[n, 0], EA[n, 1], EA[n, 2] = em[0], em[1], em[2]
            EB[n, 0], EB[n, 1], EB[n, 2] = gb_, db_, eb_
            A[n + 1], B[n + 1] = pa, m
            EA[n + 1, 0], EA[n + 1, 1], EA[n + 1, 2] = ga_, da_, ea_
            EB[n + 1, 0], EB[n + 1, 1], EB[n + 1, 2] = em[0], em[1], em[2]
            n += 2
            continue
        if ga_ > 0 >= gb_:
            has_drop, drop_a, drop_b, drop_ga, drop_gb = True, pa, pb, ga_, gb_
        elif gb_ > 0:
            has_drop = False
    return NONE, 0.0, b


@njit(cache=True)
def _newton_bisection(rates, row, c, lam, a, b, xtol, fa, fb):
    """``event_location._newton_bisection`` on a modal curve."""
    lo, hi = a, b
    tau = a + (b - a) * fa / (fa - fb) if fa > fb else b
    g, dg = _curve(rates, row, c, lam, tau)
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
        g, dg = _curve(rates, row, c, lam, tau)
    return hi


@njit(cache=True)
def propagate(h, z, split, ci, si, Y, d, lamc, Vc, Vcinv, omega):
    """``Propagator.propagate`` from the core's eigenbasis (the balanced core
    d^-1 Mc d = Vc diag(lamc) Vc^-1) and, split off, the sines' exact rotations."""
    nc = ci.size
    out = np.empty(z.size)
    w = np.empty(nc)
    K = omega.size
    xi_h = np.empty(2 * K)
    for a in range(nc):
        w[a] = z[ci[a]]
    if split:
        forced = np.zeros(nc)                # Y z[si]: each row's sum in k order from 0, the rows side by side
        for k in range(2 * K):
            x = z[si[k]]
            for a in range(nc):
                forced[a] += Y[a, k] * x
        for a in range(nc):
            w[a] -= forced[a]
        for k in range(K):
            sn, cs = z[si[2 * k]], z[si[2 * k + 1]]
            co, s_ = math.cos(omega[k] * h), math.sin(omega[k] * h)
            xi_h[2 * k] = sn * co + cs * s_
            xi_h[2 * k + 1] = cs * co - sn * s_
    m = lamc.size
    coef = np.empty(m, dtype=np.complex128)
    for j in range(m):
        s = 0j
        for b in range(nc):
            s += Vcinv[j, b] * (w[b] / d[b])
        coef[j] = s * np.exp(lamc[j] * h)
    core = np.empty(nc)
    for a in range(nc):
        s = 0j
        for j in range(m):
            s += Vc[a, j] * coef[j]
        core[a] = d[a] * s.real
    if split:                                # + Y xi_h, each row's sum in k order, the rows side by side
        for k in range(2 * K):
            x = xi_h[k]
            for a in range(nc):
                core[a] += Y[a, k] * x
    for a in range(nc):
        out[ci[a]] = core[a]
    for k in range(2 * K):
        out[si[k]] = xi_h[k]
    return out


@njit(cache=True)
def modal_event(z, t0, t1, S, lam, V, Vinv, rates, both, size, mag, lam_abs, rho, fastest, min_real,
                eig_abs, eig_real, chunk, split, ci, si, Y, d, lamc, Vc, Vcinv, omega, G, GM, absG):
    """(status, t_event, exact state at it, ``boundary_rows`` there) of the first guard
    crossing in (t0, t1] from z at t0 (``EventLocator.next_event`` with ``_ModalWalk``); status
    NONE, EVENT or FALLBACK.

    The numpy walk evaluates a whole chunk, then its flagged steps in time order; a step's flags
    depend on that step alone (a floor is the cubic one only where the quick one is negative,
    and the cubic floor is never below the quick one), so the chunk is walked step by step here
    and left at the first step that holds the event: the same grid, the same decisions."""
    r = size.shape[0]
    ns = S.size
    m = lam.size
    zs = np.empty(ns)
    for a in range(ns):
        zs[a] = z[S[a]]
    c = np.zeros(m, dtype=np.complex128)
    for j in range(m):
        for a in range(ns):
            c[j] += Vinv[j, a] * zs[a]
    gp, dp, ep = np.empty(r), np.empty(r), np.empty(r)
    for i in range(r):
        g = dd = e = tol = 0.0
        for a in range(ns):
            g += both[i, a] * zs[a]
            dd += both[r + i, a] * zs[a]
            e += both[2 * r + i, a] * zs[a]
            tol += abs(zs[a]) * size[i, a]
        gp[i], dp[i], ep[i] = (0.0 if abs(g) <= ZERO * tol + 1e-300 else g), dd, e
    span = t1 - t0
    tau_k = 0.0
    h_guard, growth = _guard_step(c, mag, lam_abs, rho, fastest)
    empty = np.zeros(0)
    gn, dn, en, tol = np.empty(r), np.empty(r), np.empty(r), np.empty(r)
    b3 = np.zeros(r)
    zj = np.empty(ns)
    e_start = np.empty(m, dtype=np.complex128)
    e_end = np.empty(m, dtype=np.complex128)
    growth_h = np.empty(m)
    found = np.empty((r, 2))                   # (root, where it was seen below -tol) per guard
    found_rows = np.empty(r, dtype=np.int64)
    while tau_k < span:
        h_fine = grid_step(tau_k, fastest, min_real, eig_abs, eig_real)
        h, k, certified = batch_step(tau_k, span, h_fine, h_guard, growth, chunk)
        half = 0.5 * h
        for q in range(m):
            growth_h[q] = lam_abs[q] ** 3 * math.exp(min(rho[q] * h, 700.0))
            e_start[q] = np.exp(lam[q] * tau_k)
        for j in range(k):
            a_j = tau_k + j * h
            tau = tau_k + h * (j + 1)
            zj[:] = 0.0
            for q in range(m):
                e_end[q] = np.exp(lam[q] * tau)
                e = e_end[q] * c[q]
                for a in range(ns):
                    zj[a] += (e * V[a, q]).real
            for i in range(r):
                g = dd = e2 = t_ = 0.0
                for a in range(ns):
                    g += zj[a] * both[i, a]
                    dd += zj[a] * both[r + i, a]
                    e2 += zj[a] * both[2 * r + i, a]
                    t_ += abs(zj[a]) * size[i, a]
                gn[i], dn[i], en[i], tol[i] = g, dd, e2, ZERO * t_ + 1e-300
                b3[i] = 0.0
            if certified:
                for q in range(m):
                    wq = abs(e_start[q] * c[q]) * growth_h[q]
                    for i in range(r):
                        b3[i] += wq * mag[i, q]
            n_found = 0
            for i in range(r):
                crossing = (dp[i] < 0 and dn[i] > 0) or gn[i] < -tol[i]
                hidden = False
                if certified and not crossing:
                    quick = min(gp[i] - abs(dp[i]) * half + min(ep[i], 0.0) * (0.5 * half * half),
                                gn[i] - abs(dn[i]) * half + min(en[i], 0.0) * (0.5 * half * half)) \
                        - b3[i] * half ** 3 / 6.0
                    if quick < 0:
                        fl = min(_cubic_floor(gp[i], dp[i], ep[i], b3[i], half),
                                 _cubic_floor(gn[i], -dn[i], en[i], b3[i], half))
                        hidden = fl < -tol[i]
                if not (crossing or hidden):
                    continue
                if gp[i] <= 0:                 # on its boundary: the numpy walk's exact curve
                    return FALLBACK, 0.0, empty, 0
                if crossing and h <= h_fine:
                    if not gn[i] < -tol[i]:    # a dip between grid points
                        return FALLBACK, 0.0, empty, 0
                    root = _newton_bisection(rates, i, c, lam, a_j, a_j + h, 1e-13 * max(1.0, t0 + a_j + h),
                                             gp[i], gn[i])
                    seen = a_j + h
                else:
                    status, root, seen = _search(rates, i, c, lam, a_j, a_j + h, gp[i], dp[i], ep[i], gn[i],
                                                 dn[i], en[i], b3[i], h_fine, t0, tol[i])
                    if status == FALLBACK:
                        return FALLBACK, 0.0, empty, 0
                    if status == NONE:
                        continue
                found[i, 0], found[i, 1] = root, seen
                found_rows[n_found] = i
                n_found += 1
            if n_found:
                first = np.inf
                for f in range(n_found):
                    first = min(first, found[found_rows[f], 1])
                first += h_fine * (1 + 1e-9)
                best_root, best_seen, best_row = np.inf, np.inf, -1
                for f in range(n_found):         # numpy's min of (root, seen, row) over those seen first
                    i = found_rows[f]
                    root, seen = found[i, 0], found[i, 1]
                    if seen <= first and (root < best_root or root == best_root and seen < best_seen):
                        best_root, best_seen, best_row = root, seen, i
                t_e, z_e = _polish(best_root, best_row, z, t0, S, both, r, split, ci, si, Y, d, lamc, Vc,
                                   Vcinv, omega)
                return EVENT, t_e, z_e, boundary_rows(z_e, t_e, G, GM, absG)
            for i in range(r):
                gp[i], dp[i], ep[i] = gn[i], dn[i], en[i]
            for q in range(m):
                e_start[q] = e_end[q]
        for i in range(r):
            if gp[i] <= 0:                   # a guard left at zero or below: the numpy walk keeps its drop
                return FALLBACK, 0.0, empty, 0
        tau_k = span if (k == 1 and h == span - tau_k) else tau_k + k * h
    return NONE, 0.0, empty, 0


@njit(cache=True)
def _polish(tau, row, z0, t0, S, both, r, split, ci, si, Y, d, lamc, Vc, Vcinv, omega):
    """``_ExactWalk.polish``: one Newton step on the exactly propagated guard."""
    z = propagate(tau, z0, split, ci, si, Y, d, lamc, Vc, Vcinv, omega)
    g = slope = 0.0
    for a in range(S.size):
        g += both[row, a] * z[S[a]]
        slope += both[r + row, a] * z[S[a]]
    if slope < 0 and g != 0.0:
        step = -g / slope
        if abs(step) > 1e-16 * max(1.0, t0 + tau) and tau + step > 0:
            tau += step
            z = propagate(tau, z0, split, ci, si, Y, d, lamc, Vc, Vcinv, omega)
    return t0 + tau, z


@njit(cache=True)
def boundary_rows(z, t, G, GM, absG):
    """Bits of the guard rows at their boundary at an event (``SwitchingLogic.transition``)."""
    bits = 0
    dt = TIME_TOL * max(1.0, abs(t))
    for i in range(G.shape[0]):
        v = dd = s = 0.0
        for a in range(z.size):
            v += G[i, a] * z[a]
            dd += GM[i, a] * z[a]
            s += absG[i, a] * abs(z[a])
        if abs(v) <= 1e-7 * s + 10 * dt * abs(dd) + 1e-300:
            bits |= 1 << i
    return bits
