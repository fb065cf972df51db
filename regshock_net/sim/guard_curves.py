"""Guards of one mode as exponential polynomials, for locating events cheaply.

Along a mode, z(tau) = expm(M tau) z0, so every guard g = G z is g(tau) = sum_k a_k e^(lam_k tau)
over the eigenvalues lam_k of M restricted to the states the guards see (the smallest set S of
states closed under "feeds": the guards' columns and every state whose rate they need). Node
displacements and unused input states are outside S, so S is small (a clutch rig: 3 or 4
states). With M_SS = V diag(lam) V^-1 the modal coordinates c = V^-1 z_S give

    z_S(tau) = Re(V (c * e^(lam tau))),    g(tau) = Re(sum_k (G_S V)_k c_k e^(lam_k tau)),

so a whole bracketing chunk is one complex exponential of an outer product and one product,
and a Newton step on a guard costs one exponential of a short vector: no matrix exponential
or propagation per evaluation. The modal form is used only where it is exact to rounding: M_SS
diagonalisable with well-conditioned eigenvectors and an eigen-decomposition that holds to
rounding (a Jordan block, such as a polynomial input or a free mass under a constant force,
keeps the exact propagation). The state at an event is always propagated exactly.
"""
from __future__ import annotations

from functools import lru_cache

import numpy as np

from .propagator import eigen_decomposition, state_support

MAX_CONDITION = 1e6       # cond_1(V) above which the eigenvector basis is not trusted
RESIDUAL = 1e-13          # |M_SS V - V diag(lam)| allowed, relative to |M_SS| |V|
MAX_STATES = 24           # beyond this many guard-relevant states (a many-sine road), the exact walk
                          # on the split propagator is cheaper than the dense modal products


class GuardCurves:
    """g(tau), g'(tau), g''(tau) and the guard-relevant states along one mode, in modal form."""

    def __init__(self, S: np.ndarray, lam: np.ndarray, V: np.ndarray, Vinv: np.ndarray,
                 G: np.ndarray, GM: np.ndarray):
        self.S, self.lam, self.V, self.Vinv = S, lam, V, Vinv
        self.G, self.GM = G[:, S], GM[:, S]            # rows over z_S
        self.absG = np.abs(self.G)
        self.both = np.vstack([self.G, self.GM])
        GV = self.G @ V
        self._rates = np.stack([GV, GV * lam, GV * lam * lam])   # (3, rows, m): g, g', g''

    @classmethod
    def build(cls, M: np.ndarray, G: np.ndarray) -> "GuardCurves | None":
        """The modal form of guards G of dz/dt = M z, or None where it would not be exact to
        rounding: M_SS must be diagonalisable with eigenvectors of condition <= MAX_CONDITION
        and M_SS V = V diag(lam) must hold to rounding (then V e^(lam t) V^-1 is within
        cond(V) eps of e^(M_SS t))."""
        if G.shape[0] == 0:
            return None
        S = state_support(M, G)
        if S.size == 0 or S.size > MAX_STATES:
            return None
        Ms = np.ascontiguousarray(M[np.ix_(S, S)])
        modal = _modal_form(Ms.tobytes(), S.size)
        return None if modal is None else cls(S, *modal, G, G @ M)

    def coordinates(self, z: np.ndarray) -> np.ndarray:
        """Modal coordinates c = V^-1 z_S of a state z."""
        return self.Vinv @ z[self.S]

    def states(self, c: np.ndarray, taus: np.ndarray) -> np.ndarray:
        """z_S at the times taus, shape (len(taus), |S|)."""
        return np.real((np.exp(np.multiply.outer(taus, self.lam)) * c) @ self.V.T)

    def curve(self, c: np.ndarray, row: int):
        """tau -> (g, g', g'') of guard `row` from modal coordinates c."""
        coef = self._rates[:, row, :] * c
        lam = self.lam

        def at(tau: float) -> np.ndarray:
            return np.real(coef @ np.exp(lam * tau))
        return at


@lru_cache(maxsize=256)
def _modal_form(matrix: bytes, n: int) -> tuple[np.ndarray, np.ndarray, np.ndarray] | None:
    """(lam, V, V^-1) of the n x n matrix held in `matrix` (its bytes, so that the modes of a
    sweep whose guard states do not see the swept values decompose once), or None where
    cond_1(V) > MAX_CONDITION or M V = V diag(lam) does not hold to rounding. The arrays are
    shared: read only."""
    modal = eigen_decomposition(np.frombuffer(matrix, dtype=float).reshape(n, n), MAX_CONDITION, RESIDUAL)
    if modal is None:
        return None
    lam, V, Vinv = modal
    for a in (lam, V, Vinv):
        a.setflags(write=False)
    return lam, V, Vinv
