"""numba-compiled re-evaluation of a recorded transition's candidates (``compiled_loop``,
``compiled_replay``; the extra ``regshock_net[fast]``).

- ``rounding``: ``mode_selection.propagation_rounding``, the rows of Y side by side.
- ``boundary_rows``: the guards at their boundary at an event (``SwitchingLogic.transition``).
- ``before_values``: the store values, their rates and their rounding before an event
  (``SwitchingLogic._before``), once per transition for all its candidates.
- ``candidate``: one candidate of mode selection (``Selector.evaluate``: the carried state, the
  jumps it forces, the guards' lexicographic signs), checked against the outcome recorded when
  the numpy selection first took this path.

A candidate's row arrays are dense over the state (n + 2K wide) but nearly empty (a dependency
row has 2-4 nonzeros, the lexicographic rows' first level 3-5), so they come as sparse rows
(``sparse_rows`` in ``compiled_loop``: per row its nonzeros' columns in increasing order, their
values and where the row starts) and each sum runs over the nonzeros only, in increasing
column order from the same start as the dense sum in column order. Where every input is finite
that sum has the dense one's bits: a dropped term is an exact zero (0 x finite = +-0), and
adding +-0 leaves a nonzero accumulator unchanged and a zero one a zero (only its sign can
differ, and only where the sum starts from a store value: a dependency's residual, read as
|residual|). ``finite`` checks that the state, its rounding and the values before are finite;
where they are not, the caller leaves the choice to the numpy selection.
"""
from __future__ import annotations

import numpy as np
from numba import njit

ZERO = 1e-9                       # mode_selection.ZERO
TIME_TOL = 1e-12                  # mode_selection.TIME_TOL
ROUNDING = 64 * np.finfo(np.float64).eps          # model.ROUNDING


@njit(cache=True)
def _dot(start, col, val, row, x):
    """Row `row` of a sparse matrix (start, col, val) times x: its nonzeros in column order."""
    acc = 0.0
    for p in range(start[row], start[row + 1]):
        acc += val[p] * x[col[p]]
    return acc


@njit(cache=True)
def _dot_abs(start, col, val, row, x):
    """Row `row` of a sparse matrix times |x|."""
    acc = 0.0
    for p in range(start[row], start[row + 1]):
        acc += val[p] * abs(x[col[p]])
    return acc


@njit(cache=True)
def _size(start, col, val, row, zc, nc):
    """ZERO (row . |zc|) + row . nc of a sparse matrix's row `row`: the two sums side by side,
    each in column order."""
    on_z = 0.0
    on_n = 0.0
    for p in range(start[row], start[row + 1]):
        on_z += val[p] * abs(zc[col[p]])
        on_n += val[p] * nc[col[p]]
    return ZERO * on_z + on_n


@njit(cache=True)
def finite(x):
    """Whether every entry of x is finite."""
    for v in x:
        if not np.isfinite(v):
            return False
    return True


@njit(cache=True)
def rounding(z, split, ci, si, Yt):
    """``mode_selection.propagation_rounding``: per component of z, the rounding a propagation
    left in it (ROUNDING times the terms summed into it), from the transposed Yt = Y^T
    (2K x n_core; |Y| taken entry by entry as it is read). Each row's sums in k order from 0,
    the rows side by side."""
    noise = ROUNDING * np.abs(z)
    nc = ci.size
    if split and Yt.size:
        forced = np.zeros(nc)
        terms = np.zeros(nc)
        for k in range(si.size):
            x = z[si[k]]
            ax = abs(x)
            for a in range(nc):
                forced[a] += Yt[k, a] * x
                terms[a] += abs(Yt[k, a]) * ax
        for a in range(nc):
            noise[ci[a]] += ROUNDING * (abs(z[ci[a]] - forced[a]) + terms[a])
    return noise


@njit(cache=True)
def boundary_rows(z, t, G0, G1, G2, GM0, GM1, GM2, A0, A1, A2):
    """``compiled_loop_kernels.boundary_rows`` (the bits of the guard rows at their boundary at
    an event at t [s]) from G, G M and |G| as sparse rows."""
    bits = 0
    dt = TIME_TOL * max(1.0, abs(t))
    for i in range(G0.size - 1):
        v, dd, s = _dot(G0, G1, G2, i, z), _dot(GM0, GM1, GM2, i, z), _dot_abs(A0, A1, A2, i, z)
        if abs(v) <= 1e-7 * s + 10 * dt * abs(dd) + 1e-300:
            bits |= 1 << i
    return bits


@njit(cache=True)
def before_values(z, nz, R0, R1, R2, RM0, RM1, RM2, absR0, absR1, absR2):
    """(store values R z, their rates R M z, their rounding |R| nz) before an event from the
    state z, each component known within nz; R, R M and |R| as sparse rows."""
    n = R0.size - 1
    values, rates, noise = np.empty(n), np.empty(n), np.empty(n)
    for i in range(n):
        values[i] = _dot(R0, R1, R2, i, z)
        rates[i] = _dot(RM0, RM1, RM2, i, z)
        noise[i] = _dot(absR0, absR1, absR2, i, nz)
    return values, rates, noise


@njit(cache=True)
def candidate(z, nz, t, values, rates, noise_v, qs0, xis0, source, rest, rest_q, rest_c, dependent, D0, D1, D2,
              T0, T1, T2, care, expect_jump, n_x, DR0, DR1, DR2, DX0, DX1, DX2, V0, V1, V2, S0, S1, S2, levels,
              expect_neg):
    """(matches the recorded outcome, carried state) of one candidate mode (``Selector.evaluate``:
    ``carried_state`` and ``violations``) from the state z before the event, each component
    known within nz (``rounding``), with the values, rates and rounding of the stores before
    (``before_values``), node displacements from z[qs0:xis0], inputs from z[xis0:]. Sparse rows (start,
    column, value): the dependencies D (terms T), their rates' rows DR = D M_c, the inputs'
    part of their drift DX = D[:, xis] S (so that no product with a mode's (n + 2K)-square
    matrix is taken per event), the lexicographic value rows V and size rows S."""
    n_tail = z.size - qs0                     # node displacements and inputs: z[qs0:] as they are
    dim = n_x + n_tail
    nq = xis0 - qs0
    zc = np.empty(dim)
    nc = np.empty(dim)                        # the rounding carried onto the candidate's state
    for a in range(n_x):
        zc[a] = values[source[a]]
        nc[a] = noise_v[source[a]]
    zc[n_x:] = z[qs0:]
    nc[n_x:] = nz[qs0:]
    for a in range(rest.size):
        s = rest_c[a]
        e = 0.0
        for b in range(nq):
            s += rest_q[a, b] * z[qs0 + b]
            e += abs(rest_q[a, b]) * nz[qs0 + b]
        zc[rest[a]] = s
        nc[rest[a]] = e
    dt = TIME_TOL * max(1.0, abs(t))
    for a in range(dependent.size):
        old = values[dependent[a]]
        res = old
        carried = noise_v[dependent[a]]
        drift = 0.0
        for p in range(D0[a], D0[a + 1]):
            res -= D2[p] * zc[D1[p]]
            carried += abs(D2[p]) * nc[D1[p]]
            if D1[p] < n_x:
                drift += D2[p] * rates[source[D1[p]]]
        for p in range(DX0[a], DX0[a + 1]):
            drift += DX2[p] * z[xis0 + DX1[p]]
        terms = _dot_abs(T0, T1, T2, a, zc)
        own = _dot(DR0, DR1, DR2, a, zc)
        tol = ZERO * (abs(old) + terms) + dt * (abs(rates[dependent[a]]) + abs(own) + abs(drift)) + 1e-300 \
            + carried
        if care[a] and (abs(res) > tol) != expect_jump[a]:
            return False, zc
    rs = expect_neg.size
    if rs:                                    # the levels' rows only as far as a sign is read (mostly the first)
        n_v, n_s = V0.size - 1, S0.size - 1
        vals, mags = np.empty(n_v), np.empty(n_s)
        have_v, have_m = np.zeros(n_v, dtype=np.bool_), np.zeros(n_s, dtype=np.bool_)
        for i in range(rs):
            sign = 0.0
            for kk in range(levels):
                idx = kk * rs + i
                for r in (idx, idx + rs):
                    if not have_v[r]:
                        vals[r] = _dot(V0, V1, V2, r, zc)
                        have_v[r] = True
                if not have_m[idx]:
                    mags[idx] = _size(S0, S1, S2, idx, zc, nc)
                    have_m[idx] = True
                v = vals[idx]
                if abs(v) > mags[idx] + dt * abs(vals[idx + rs]) + 1e-300:
                    sign = 1.0 if v > 0 else -1.0
                    break
            if (sign < 0) != expect_neg[i]:
                return False, zc
    return True, zc
