"""The core-sine block of a window's moments, and a mode's split pieces summed before their
quadratic forms.

A piece of a split mode over T [s] has u = [w; xi], w(t) = expm(Mc t) w0 the core's free
response, xi_i(t) = Re(a_i e^(j w_i t)), and int w xi^T dt has column pair k

    Re(a_k v_k), Re(j a_k v_k),   a_k v_k = D (B + j w_k)^-1 x_k,   x_k = (b_k w(T) - a_k w0) / d

(Mc = D B D^-1, a_k and b_k = a_k e^(j w_k T) the sine's amplitudes at the piece's start and
end). Each column pair is linear in x_k, and (B + j w_k) is the mode's, so a mode's pieces in a
window sum their x_k (one product of the stacked amplitudes and free responses, O(K n) a piece)
and solve once per mode (``summed_core_sine``, O(K n^2) from the kept elimination on the
compiled path), not once per piece; their core blocks sum too, and the rows' quadratic forms
(the mode's rows) are taken once per mode (``ModeMoments``).
"""
from __future__ import annotations

import numpy as np

from . import kernels
from .moment_blocks import MomentParts, block_pairs


def core_sine_integral(p, w0, wT, a, om, T) -> np.ndarray:
    """int_0^T expm(Mc t) w0 xi(t)^T dt of one piece, column i = Re(a_i (Mc + j w_i)^-1
    (e^{j w_i T} w(T) - w0)): from the core's eigenbasis where `p` has one, else one batched
    solve over the sines."""
    B, d = p.balanced
    n = B.shape[0]
    cols = np.empty((n, om.size))
    if n == 0:
        return cols
    basis = p.eigenbasis
    if basis is not None:                    # (B + j w)^-1 = V (lam + j w)^-1 V^-1, every w at once
        lam, V, Vinv = basis
        pT, q = Vinv @ (wT / d), Vinv @ (w0 / d)
        Q = (np.multiply.outer(pT, np.exp(1j * p.omega * T)) - q[:, None]) / \
            (lam[:, None] + 1j * p.omega[None, :])
        v = d[:, None] * (V @ Q)
        cols[:, 0::2] = np.real(a[0::2] * v)
        cols[:, 1::2] = np.real(a[1::2] * v)
        return cols
    if (compiled := kernels.core_sine_integral(B, d, p.omega, w0, wT, a, T)) is not None:    # else numpy
        return compiled
    rhs = (np.exp(1j * p.omega * T)[:, None] * wT[None, :] - w0[None, :]) / d[None, :]     # (K, n)
    shifted = B[None, :, :] + 1j * p.omega[:, None, None] * np.eye(n)[None, :, :]
    V = d[None, :] * np.linalg.solve(shifted, rhs[:, :, None])[:, :, 0]                      # (K, n)
    cols[:, 0::2] = np.real(a[0::2][:, None] * V).T
    cols[:, 1::2] = np.real(a[1::2][:, None] * V).T
    return cols


def summed_core_sine(p, rhs: np.ndarray) -> np.ndarray:
    """The core-sine block (n x 2K) summed over pieces of `p` (a propagator or a restriction)
    whose x_k (module docstring) sum to rhs (K, n complex): D (B + j w_k)^-1 rhs_k per sine,
    from the core's eigenbasis where `p` has one, else the kept elimination (compiled) or one
    batched solve (numpy)."""
    B, d = p.balanced
    n, K = B.shape[0], p.omega.size
    cols = np.empty((n, 2 * K))
    if n == 0:
        return cols
    basis = p.eigenbasis
    if basis is not None:
        lam, V, Vinv = basis
        v = d[:, None] * (V @ ((Vinv @ rhs.T) / (lam[:, None] + 1j * p.omega[None, :])))     # (n, K)
    elif (compiled := kernels.summed_core_sine(p, rhs)) is not None:
        return compiled
    else:
        shifted = B[None, :, :] + 1j * p.omega[:, None, None] * np.eye(n)[None, :, :]
        v = (d[None, :] * np.linalg.solve(shifted, rhs[:, :, None])[:, :, 0]).T
    cols[:, 0::2], cols[:, 1::2] = v.real, -v.imag           # Re(v), Re(j v)
    return cols


class ModeMoments:
    """A mode's split pieces in a window (``MomentParts`` with the core-sine block deferred,
    ``Propagator.moment_parts(..., cross=False)``), all of one propagator or restriction:
    their core blocks summed, their core-sine block solved once from the summed x_k."""

    def __init__(self) -> None:
        self.core: np.ndarray | None = None
        self._system = None
        self._n_core = 0
        self._amplitudes: list[np.ndarray] = []     # per piece: its end's amplitudes, then its start's negated
        self._free: list[np.ndarray] = []           # per piece: w(T), then w0
        self._cross: np.ndarray | None = None

    def add(self, parts: MomentParts) -> None:
        """One piece (its core-sine block deferred: ``parts.deferred`` = (system, w0, w(T)))."""
        system, w0, wT = parts.deferred
        if self.core is None:
            self.core, self._system, self._n_core = parts.core.copy(), system, parts.n_core
        else:
            self.core += parts.core
        self._amplitudes += [parts.end, -parts.start]
        self._free += [wT, w0]
        self._cross = None

    def cross(self) -> np.ndarray:
        """The pieces' summed core-sine block (n_core x 2K), formed on the first call."""
        if self._cross is None:
            d = self._system.balanced[1]
            rhs = (np.array(self._amplitudes).T @ np.array(self._free)) / d[None, :]      # (K, n)
            self._cross = summed_core_sine(self._system, rhs)
        return self._cross

    def pairs(self, left: np.ndarray, right: np.ndarray) -> np.ndarray:
        """left_i P right_i per row pair over the summed core and core-sine blocks (rows over
        u, the split's coordinates; the sine block is the window's ``SinePairs``)."""
        cross = self.cross()
        if cross.size and (compiled := kernels.block_pairs(left, right, self._n_core, self.core, cross)) is not None:
            return compiled
        return block_pairs(left, right, self._n_core, self.core, cross)
