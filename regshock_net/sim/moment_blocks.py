"""The window moment of a piece, int u u^T dt over the split coordinates u = [w; xi], kept in
its blocks: the core's free response w with itself (n_core x n_core), w with the sine states
(n_core x 2K), and (summed over a window, ``SineProducts``) the sines with themselves. A
quadratic form row_i P row_j^T is taken block by block, so a piece costs O(rows n_core K),
never the dense (n_core + 2K)-square matrix of a many-sine mode.
"""
from __future__ import annotations

from typing import NamedTuple

import numpy as np

from . import kernels


def block_pairs(left: np.ndarray, right: np.ndarray, n_core: int, core: np.ndarray | None = None,
                cross: np.ndarray | None = None, sines: np.ndarray | None = None) -> np.ndarray:
    """left_i P right_i for every row pair i, P = [[core, cross], [cross^T, sines]] over u
    (left, right: (rows, n_core + 2K)); a block given as None is zero."""
    out = np.zeros(left.shape[0])
    lc, ls = left[:, :n_core], left[:, n_core:]
    rc, rs = right[:, :n_core], right[:, n_core:]
    if core is not None:
        out += np.einsum("ij,ij->i", lc @ core, rc)
    if cross is not None and cross.size:
        out += np.einsum("ij,ij->i", lc @ cross, rs) + np.einsum("ij,ij->i", rc @ cross, ls)
    if sines is not None and sines.size:
        out += np.einsum("ij,ij->i", ls @ sines, rs)
    return out


class MomentParts(NamedTuple):
    """``Propagator.moment_parts``: int u u^T dt without the sine products, as its core block
    and its core-sine block (None without split sines; then `core` is the whole P over z),
    z(T), the basis (z = basis u; None: u = z), the core's size in u, and the sine blocks'
    amplitudes a = xi_sin - j xi_cos at the start and the end and their angular frequencies
    (None without split sines)."""
    core: np.ndarray
    cross: np.ndarray | None
    zT: np.ndarray
    basis: np.ndarray | None
    n_core: int
    start: np.ndarray | None
    end: np.ndarray | None
    omega: np.ndarray | None
    split: tuple | None = None      # (core indices, sine indices, Y) of z = basis u, where basis is not None
    # (system, w0, w(T)) where the core-sine block is left to a sum over a mode's pieces
    # (``mode_moments.ModeMoments``; cross None): the propagator or restriction, its free response's ends
    deferred: tuple | None = None

    def in_basis(self, rows: np.ndarray) -> np.ndarray:
        """rows @ basis (rows over z -> over u) from the basis' blocks, O(rows n_core 2K): u's
        core part is z's core, its sine part rows_core Y + rows_sines (``Propagator._split_basis``)."""
        if self.split is None:
            return rows @ self.basis
        ci, si, Y = self.split
        core = rows[:, ci]
        return np.concatenate([core, core @ Y + rows[:, si]], axis=1)

    @property
    def P(self) -> np.ndarray:
        """The dense int u u^T dt (the sine block zero), formed on each call."""
        self._check_whole()
        if self.cross is None:
            return self.core
        nc, d = self.n_core, self.n_core + self.cross.shape[1]
        P = np.zeros((d, d))
        P[:nc, :nc], P[:nc, nc:], P[nc:, :nc] = self.core, self.cross, self.cross.T
        return P

    def pairs(self, left: np.ndarray, right: np.ndarray) -> np.ndarray:
        """left_i P right_i for every row pair i, block by block (``block_pairs``; compiled on the
        compiled path, ``kernels.block_pairs``)."""
        self._check_whole()
        if self.cross is not None and self.cross.size and \
                (compiled := kernels.block_pairs(left, right, self.n_core, self.core, self.cross)) is not None:
            return compiled
        return block_pairs(left, right, self.n_core, self.core, self.cross)

    def _check_whole(self) -> None:
        if self.deferred is not None:
            raise ValueError("this piece's core-sine block is deferred to its mode's sum (mode_moments.ModeMoments)")
