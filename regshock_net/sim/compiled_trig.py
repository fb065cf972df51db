"""numba-compiled cos and sin of many arguments at once (``regshock_net[fast]``).

A K-sine road asks for cos and sin of K phases omega_k t at every exact evaluation of a guard or
a state (the compiled walk's Newton steps, ``compiled_search``; a segment's rotation,
``compiled_window``). libm's scalar cos and sin cost about 13 ns each there, the larger part of
such an evaluation at K = 400. ``sincos_of`` computes both in one loop that LLVM vectorises:
Cody-Waite reduction by pi/2 (its first two parts carry 32 and 31 bits, so their products with
an integer q, |q| <= 1e6, are exact) and the Taylor polynomials of sin and cos on |r| <= pi/4 to
r^19 and r^20 (their truncation is below 1e-19). Within an ulp of the correctly rounded values
(as libm) for |omega t| < 1.5e6 rad; from there on (where the reduction would lose bits)
``sincos_of`` takes libm's. No fused multiply-add: the same bits on every machine numba targets.
The numpy path keeps numpy's cos and sin; the two paths differ in the last bit of a phase's
cosine at most (tested to the issue's 1e-14 s and 1e-13 of power). The compiled loop's
``propagate`` (``compiled_loop_kernels``) keeps libm's: a replayed stretch (``compiled_replay``)
must meet the states its transitions were recorded on to the bit.
Imported only through ``kernels`` (``compiled_kernels``' rule).
"""
from __future__ import annotations

import math

import numpy as np
from numba import njit

PIO2_HI = 1.5707963267341256          # pi / 2 = PIO2_HI + PIO2_MID + PIO2_LO: 32 bits,
PIO2_MID = 6.07710050359346e-11       # the next 31 bits,
PIO2_LO = 2.912732056093356e-20       # the rest to double precision (1.2e-36 left)
TWO_OVER_PI = 0.6366197723675814
REDUCED_MAX = 1.0e6                   # |q| <= 1e6 < 2^20: q PIO2_HI and q PIO2_MID exact
LIBM_FROM = 1.5e6                     # |omega t| [rad] from which libm's cos and sin are used

S3, S5, S7, S9 = -1.0 / 6, 1.0 / 120, -1.0 / 5040, 1.0 / 362880
S11, S13, S15, S17, S19 = -1.0 / 39916800, 1.0 / 6227020800, -1.0 / 1307674368000, \
    1.0 / 355687428096000, -1.0 / 121645100408832000
C4, C6, C8, C10 = 1.0 / 24, -1.0 / 720, 1.0 / 40320, -1.0 / 3628800
C12, C14, C16, C18, C20 = 1.0 / 479001600, -1.0 / 87178291200, 1.0 / 20922789888000, \
    -1.0 / 6402373705728000, 1.0 / 2432902008176640000


@njit(cache=True)
def sincos_of(omega, t: float, co, si) -> None:
    """co[k], si[k] <- cos(omega[k] t), sin(omega[k] t), omega [rad/s], t [s]."""
    far = 0
    for k in range(omega.size):                     # branch-free, so that LLVM vectorises it
        v = omega[k] * t
        far |= not abs(v) < LIBM_FROM
        q = min(max(np.rint(v * TWO_OVER_PI), -REDUCED_MAX), REDUCED_MAX)
        r = ((v - q * PIO2_HI) - q * PIO2_MID) - q * PIO2_LO
        r2 = r * r
        ps = r + r * r2 * (S3 + r2 * (S5 + r2 * (S7 + r2 * (S9 + r2 * (S11 + r2 * (S13 + r2 * (
            S15 + r2 * (S17 + r2 * S19))))))))
        pc = 1.0 - 0.5 * r2 + r2 * r2 * (C4 + r2 * (C6 + r2 * (C8 + r2 * (C10 + r2 * (C12 + r2 * (
            C14 + r2 * (C16 + r2 * (C18 + r2 * C20))))))))
        n = int(q) & 3
        a = ps if n == 0 or n == 2 else pc         # sin: ps, pc, -ps, -pc in the quadrants 0..3
        b = pc if n == 0 or n == 2 else ps         # cos: pc, -ps, -pc, ps
        si[k] = a if n < 2 else -a
        co[k] = b if n == 0 or n == 3 else -b
    if not far:
        return
    for k in range(omega.size):                     # past the reduction's range (and NaN, inf): libm
        v = omega[k] * t
        if not abs(v) < LIBM_FROM:
            co[k], si[k] = math.cos(v), math.sin(v)
