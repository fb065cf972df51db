"""numba-compiled bracketing walk of one mode from one event to the next (``regshock_net[fast]``).

``walk`` is ``event_location.EventLocator.next_event`` on the exact walk of a split propagator
with a core eigenbasis (a car on a many-sine road), as one compiled call: the same grid (the
ladder's step or the certified guard step), the same batches, floors (``guard_bounds``), drops,
dip and graze handling, the certified bisection (``_search``) and the Newton refinement
(``_root``, ``_rise``, ``_newton_bisection``; ``compiled_search``), in the same order and with the
same tolerances. ``next_event`` adds the start values, the guard step and the polish of the
instant by one Newton step on the exactly propagated guard (as ``_ExactWalk.polish``).

The states of a batch are formed in the split coordinates, as ``Propagator.steps`` does: the
core's free response w = Re(D V (c e^(lam t))) from its eigenbasis and the sine states rotated
(chained rotations by one step's cos/sin, k eps over a batch of k steps; the cos/sin and the
core's e^(lam h j) kept per step in the mode's tables, ``_rotation``; each sine's two states in
their own arrays, so that the rotation and the sums run in SIMD). A guard row over the state is
taken as its core part on w plus Q = G_core Y + G_sines on the sine states, O(guards (core +
2K)) a grid point (``_row_values``: sums in any order, which moves their last bits only; a row
that is another's exact negative, as the two slips of an overrunning clutch, is not summed
again). A batch is formed SUB steps at a time in time order, so the steps past the first one
with a crossing are never formed; states themselves (for the zero tolerance) are formed only
at the steps where something happens, up to that one. Nothing is skipped that the numpy walk
reads: the grid, the floors' decisions and the crossings are the same, step by step (to the
rounding of the rows' sums).
Guards are followed, as on the numpy path, on the modal form from the
walk's start (``kernels.ModeWalk``), and a guard that starts on its boundary on the exact
propagation from the walk's start state.

Imported only through ``kernels`` (``compiled_kernels``' rule: never by ``regshock check`` or a
short ``simulate``).
"""
from __future__ import annotations

import math

import numpy as np
from numba import njit

from .compiled_kernels import SUMS, batch_step, grid_step
from .compiled_search import _before, _drop_root, _floor, _forced, _last_drop, _propagate, _root, _search
from .compiled_trig import sincos_of

ZERO = 1e-9                       # mode_selection.ZERO
SUB = 4                           # steps of a batch formed at a time (``walk``)


# --- the walk -----------------------------------------------------------------------------------

@njit(cache=True)
def walk(gk, dk, ek, span, t0, chunk, h_guard, growth, ladder, grid, both_c, Q, twin, Yq, size, bound_data, cv,
         trig, x_norm):
    """``EventLocator.next_event`` of the exact walk from its start values gk, dk, ek (g, g', g''
    per guard, exact, gk already set to 0 within its zero tolerance) over (0, span] [s]:
    (found, tau of the first crossing from the walk's start, its guard). ladder = (fastest,
    min_real) and grid = (|lam|, Re lam) of the mode (``grid_step``); both_c (3 guards, core)
    and Q = (Qs, Qc) (3 guards, K each): the rows of g, g', g'' over w and the sines' two states
    (``_row_values``), twin = (twin row or -1, its sign) per row over the sine states (``kernels._twins``),
    Yq = (Ys, Yc) Y's columns of each sine's two states; size (guards, dim) the zero tolerance's magnitudes; bound_data = (|G D V|
    (guards, core), |q| (guards, K)) of ``guard_bounds.SplitBounds``; cv as ``_curve``; trig
    the mode's kept cos/sin tables per step (``_rotation``); x_norm (K,) the sines' amplitudes
    at the start."""
    z0, ci, si, _, Vc, Vinv, lam_c, dsc, omega, w0 = cv[1]
    rdv, q_norm = bound_data
    r = gk.size
    n, K, dim = ci.size, omega.size, z0.size
    lam_abs3 = np.abs(lam_c) ** 3
    rho = np.maximum(lam_c.real, 0.0)
    om3 = omega ** 3
    # the walk's state at tau_k: core coordinates (free response) and sine states
    xs, xc = np.empty(K), np.empty(K)          # the sines' states (the first and second of each pair)
    for q in range(K):
        xs[q], xc[q] = z0[si[2 * q]], z0[si[2 * q + 1]]
    w = w0.copy()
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
    XS, XC = np.empty((cmax, K)), np.empty((cmax, K))
    CC = np.empty((cmax, n), dtype=np.complex128)   # core modal coordinates at each grid point
    b3 = np.empty((cmax, r))
    fl = np.empty((cmax, r))
    tol = np.empty((cmax, r))
    crossing = np.zeros((cmax, r), dtype=np.bool_)
    hidden = np.zeros((cmax, r), dtype=np.bool_)
    drop = np.zeros(4)
    cz = np.empty(dim)
    core = np.empty(n)
    weight3, cw3 = np.empty(n), np.empty(n)     # |lam|^3 e^(rho h), and times |c| at a step's start
    rows3 = np.empty((3 * r, cmax))             # g, g', g'' rows at the batch's grid points
    Qs, Qc = Q
    sine = np.empty(3 * r)                      # the rows' sine parts at a grid point
    rot_c, rot_s, e_core = trig[1][0], trig[2][0], trig[3][0]
    h_rot = -1.0
    while tau_k < span:
        h_fine = grid_step(tau_k, ladder[0], ladder[1], grid[0], grid[1])
        h, k, certified = batch_step(tau_k, span, h_fine, h_guard, growth, chunk)
        if h != h_rot:
            rot_c, rot_s, e_core = _rotation(trig, omega, lam_c, h, h == h_fine or h == h_guard)
            h_rot = h
        # modal core coordinates at tau_k: c = V^-1 (w / d) (Propagator._core_steps)
        for q in range(n):
            s = 0.0 + 0.0j
            for b in range(n):
                s += Vinv[q, b] * (w[b] / dsc[b])
            CC[0, q] = s
        for q in range(K):
            XS[0, q], XC[0, q] = xs[q], xc[q]
        for b in range(n):
            W[0, b] = w[b]
        Gv[0, :] = gk
        Dv[0, :] = dk
        Ev[0, :] = ek
        for lo in range(0, k, SUB):              # the batch in sub-batches, in time order: the steps past
            hi = min(k, lo + SUB)                # the first with a crossing are never formed
            for j in range(lo + 1, hi + 1):
                for q in range(n):
                    CC[j, q] = CC[0, q] * e_core[j, q]
                for b in range(n):
                    s = 0.0
                    for q in range(n):
                        s += (Vc[b, q] * CC[j, q]).real
                    W[j, b] = s * dsc[b]
                for q in range(K):
                    sn, cs = XS[j - 1, q], XC[j - 1, q]
                    XS[j, q] = sn * rot_c[q] + cs * rot_s[q]
                    XC[j, q] = cs * rot_c[q] - sn * rot_s[q]
                _row_values(both_c, Qs, Qc, twin, W, XS, XC, j, rows3, sine)
            for j in range(lo + 1, hi + 1):
                for i in range(r):
                    Gv[j, i], Dv[j, i], Ev[j, i] = rows3[i, j], rows3[r + i, j], rows3[2 * r + i, j]
            anything = False
            for j in range(lo, hi):
                for i in range(r):
                    crossing[j, i] = Dv[j, i] < 0 and Dv[j + 1, i] > 0
                    hidden[j, i] = False
                    if crossing[j, i] or Gv[j + 1, i] < 0:
                        anything = True
            if certified:                       # per step, |g'''| bound from its start (SplitBounds)
                quick_ok = True
                half = 0.5 * h
                for q in range(n):
                    weight3[q] = lam_abs3[q] * math.exp(min(rho[q] * h, 700.0))
                for j in range(lo, hi):
                    for q in range(n):
                        cw3[q] = abs(CC[j, q]) * weight3[q]
                    for i in range(r):
                        acc = sine_b3[i]
                        for q in range(n):
                            acc += cw3[q] * rdv[i, q]
                        b3[j, i] = acc
                        cubic = acc * half ** 3 / 6.0
                        q_a = Gv[j, i] - abs(Dv[j, i]) * half + min(Ev[j, i], 0.0) * (0.5 * half * half)
                        q_b = Gv[j + 1, i] - abs(Dv[j + 1, i]) * half + min(Ev[j + 1, i], 0.0) * (0.5 * half * half)
                        quick = min(q_a, q_b) - cubic
                        fl[j, i] = quick
                        if quick < 0:
                            quick_ok = False
                if not quick_ok:
                    for j in range(lo, hi):
                        for i in range(r):
                            fl[j, i] = _floor(Gv[j, i], Dv[j, i], Ev[j, i], Gv[j + 1, i], Dv[j + 1, i],
                                              Ev[j + 1, i], h, b3[j, i])
                            if fl[j, i] < 0:
                                anything = True
            if anything:
                for j in range(lo, hi):         # the steps in time order, up to the first with a crossing:
                    need = False                # the zero tolerance from the state at the step's end where
                    for i in range(r):          # a guard is below zero, dips or has a floor below
                        if Gv[j + 1, i] < 0 or crossing[j, i] or certified and fl[j, i] < 0:
                            need = True
                    if need:
                        _tolerance(j, W, XS, XC, Yq, ci, si, size, Gv, fl, certified, cz, core, tol, crossing, hidden)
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
        for q in range(K):
            xs[q], xc[q] = XS[k, q], XC[k, q]
        tau_k = span if k == 1 and h == span - tau_k else tau_k + k * h
    return False, 0.0, -1


@njit(cache=True, fastmath=SUMS)
def _row_values(both_c, Qs, Qc, twin, W, XS, XC, j, out, sine):
    """out[row, j] = both_c[row] . W[j] + (Qs[row] . XS[j] + Qc[row] . XC[j]), each sum in any
    order (SIMD; the last bits only). A row whose sine part is another's exactly, or its exact
    negative (twin[0][row] >= 0, sign twin[1][row]: the two slips of an overrunning clutch),
    takes that sum with its sign; sine: (rows,) scratch."""
    rows, n, K = Qs.shape[0], W.shape[1], XS.shape[1]
    at, sign = twin
    for row in range(rows):
        if at[row] >= 0:
            sine[row] = sign[row] * sine[at[row]]
            continue
        acc = 0.0
        for q in range(K):
            acc += Qs[row, q] * XS[j, q] + Qc[row, q] * XC[j, q]
        sine[row] = acc
    for row in range(rows):
        acc = 0.0
        for b in range(n):
            acc += both_c[row, b] * W[j, b]
        out[row, j] = acc + sine[row]


@njit(cache=True, fastmath=SUMS)
def _tolerance(j, W, XS, XC, Yq, ci, si, size, Gv, fl, certified, cz, core, tol, crossing, hidden):
    """The zero tolerance tol[j] of the guards from the state at the end of step j (core part
    W + Y xi, sine states xi = (XS, XC) per sine), and the crossings and hidden dips it settles."""
    n, K, r = W.shape[1], XS.shape[1], size.shape[0]
    _forced(Yq[0], Yq[1], XS[j + 1], XC[j + 1], core)
    for b in range(n):
        core[b] += W[j + 1, b]
    for b in range(n):
        cz[ci[b]] = abs(core[b])
    for q in range(K):
        cz[si[2 * q]] = abs(XS[j + 1, q])
        cz[si[2 * q + 1]] = abs(XC[j + 1, q])
    for i in range(r):
        acc = 0.0
        for p in range(cz.size):
            acc += cz[p] * size[i, p]
        tol[j, i] = ZERO * acc + 1e-300
        if Gv[j + 1, i] < -tol[j, i]:
            crossing[j, i] = True
        hidden[j, i] = certified and fl[j, i] < -tol[j, i] and not crossing[j, i]


@njit(cache=True)
def _rotation(trig, omega, lam_c, h, keep):
    """(cos omega h, sin omega h, e^(lam_c h j) for j = 0..chunk) of a step h [s]: from the
    mode's tables trig = (steps h (slots,), cos (slots, K), sin (slots, K), exponentials
    (slots, chunk + 1, core), the next slot to fill (1,)) if h is there, else computed, into a
    kept slot if keep (a step of the ladder or the guard's, which the walks of a mode share;
    else the scratch slot 0). The same numbers as computed afresh (``compiled_trig.sincos_of``)."""
    hs, tc, ts, ex, nxt = trig
    for slot in range(1, hs.size):
        if hs[slot] == h:
            return tc[slot], ts[slot], ex[slot]
    slot = 0
    if keep:
        slot = nxt[0]
        nxt[0] = slot + 1 if slot + 1 < hs.size else 1
        hs[slot] = h
    sincos_of(omega, h, tc[slot], ts[slot])
    for j in range(ex.shape[1]):
        for q in range(lam_c.size):
            ex[slot, j, q] = np.exp(lam_c[q] * (h * j))
    return tc[slot], ts[slot], ex[slot]


@njit(cache=True)
def _guard_step(w0, x_norm, Vinv, d, omega, rdv, q_norm, lam_c, fastest):
    """``event_location._guard_step`` from the walk's start (``SplitBounds.terms``): the core's
    part w0 = z0[ci] - Y z0[si] and the sines' amplitudes x_norm; (0.2 / rate on the ladder's
    powers of two, the bounds' fastest growth rate [1/s])."""
    r, n, K = rdv.shape[0], w0.size, omega.size
    growth = 0.0
    for q in range(lam_c.size):
        growth = max(growth, lam_c[q].real)
    cabs = np.empty(n)
    w = np.empty(n)
    for a in range(n):
        w[a] = w0[a] / d[a]
    for q in range(n):
        s = 0.0 + 0.0j
        for b in range(n):
            s += Vinv[q, b] * w[b]
        cabs[q] = abs(s)
    lam3, om3x = np.empty(n), np.empty(K)       # |lam|^3 and omega^3 |x|, once for every guard
    for q in range(n):
        lam3[q] = abs(lam_c[q]) ** 3
    for k in range(K):
        om3x[k] = omega[k] ** 3 * x_norm[k]
    rate = 0.0
    for i in range(r):
        b0, b3 = 0.0, 0.0                       # the core part
        for q in range(n):
            mag = rdv[i, q] * cabs[q]
            b0 += mag
            b3 += mag * lam3[q]
        if b0 > 0:
            rate = max(rate, np.cbrt(b3 / b0))
        b0, b3 = 0.0, 0.0                       # the sine part
        for k in range(K):
            b0 += q_norm[i, k] * x_norm[k]
            b3 += q_norm[i, k] * om3x[k]
        if b0 > 0:
            rate = max(rate, np.cbrt(b3 / b0))
    if not (rate > 0 and np.isfinite(rate)):
        return 0.0, growth
    return (0.2 / fastest) * 2.0 ** math.floor(math.log2(max(fastest / rate, 1.0))), growth


@njit(cache=True, fastmath=SUMS)
def _row_sums(A, x, out):
    """out[row] = A[row] . x, three rows side by side, each sum in any order (SIMD)."""
    rows, m = A.shape
    row = 0
    while row < rows:
        r1 = row + 1 if row + 1 < rows else row
        r2 = row + 2 if row + 2 < rows else r1
        a0 = a1 = a2 = 0.0
        for p in range(m):
            v = x[p]
            a0 += A[row, p] * v
            a1 += A[r1, p] * v
            a2 += A[r2, p] * v
        out[row], out[r1], out[r2] = a0, a1, a2
        row += 3


@njit(cache=True)
def next_event(z0, t0, span, chunk, both, ladder, grid, both_c, Q, twin, Yq, size, bound_data, split, modal, rows,
               trig):
    """``EventLocator.next_event`` of the exact walk in one call: (found, instant from t0 [s],
    the state there) of the first crossing in (0, span] from the state z0. The start values
    (zero within the tolerance set to 0), the guard step, the ``walk``, and the polish of its
    instant by one Newton step on the exactly propagated guard (``_ExactWalk.polish``). split =
    (ci, si, Y, Vc, Vinv, lam_c, d, omega); modal = (the guards' rows (guards, 3, modes) over the
    modal form, its exponents lam); rows (guards, 3, dim) over the state; trig the mode's
    kept tables per step (``_rotation``, filled here)."""
    ci, si, Y, Vc, Vinv, lam_c, dsc, omega = split
    r = rows.shape[0]
    dim = z0.size
    n, K = ci.size, omega.size
    xs, xc = np.empty(K), np.empty(K)          # each sine's two states
    for k in range(K):
        xs[k], xc[k] = z0[si[2 * k]], z0[si[2 * k + 1]]
    s_part = np.empty(n)                        # Y z0[si]
    _forced(Yq[0], Yq[1], xs, xc, s_part)
    w0 = np.empty(n)
    for a in range(n):
        w0[a] = z0[ci[a]] - s_part[a]
    x_norm = np.empty(K)                        # the sines' amplitudes (within 2 eps; SIMD)
    for k in range(K):
        x_norm[k] = math.sqrt(xs[k] * xs[k] + xc[k] * xc[k])
    m = modal[1].size
    c = np.empty(m, dtype=np.complex128)       # the modal coordinates: core eigenbasis, then a = s - j c per sine
    for q in range(n):
        s = 0.0 + 0.0j
        for b in range(n):
            s += Vinv[q, b] * (w0[b] / dsc[b])
        c[q] = s
    for k in range(K):
        c[n + k] = z0[si[2 * k]] - 1j * z0[si[2 * k + 1]]
    ex = (z0, ci, si, Yq, Vc, Vinv, lam_c, dsc, omega, w0)
    cv = ((modal[0], modal[1], c), ex, rows)
    start = np.empty(3 * r)
    _row_sums(both, z0, start)
    gk, dk, ek = start[:r].copy(), start[r:2 * r].copy(), start[2 * r:].copy()
    sizes = np.empty(r)
    _row_sums(size, np.abs(z0), sizes)
    for i in range(r):
        if abs(gk[i]) <= ZERO * sizes[i] + 1e-300:
            gk[i] = 0.0                          # starts on its boundary
    h_guard, growth = _guard_step(w0, x_norm, Vinv, dsc, omega, bound_data[0], bound_data[1], lam_c, ladder[0])
    found, tau, row = walk(gk, dk, ek, span, t0, chunk, h_guard, growth, ladder, grid, both_c, Q, twin, Yq, size,
                           bound_data, cv, trig, x_norm)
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
