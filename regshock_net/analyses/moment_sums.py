"""The window sums of one mode's pieces in one compiled call (``sim.compiled_moment_sums``), for
``signal_moments.product_integrals`` on the compiled path.

A mode's subsystem (the states the rows need, ``signal_moments._subsystem``) with split sines
and a core eigenbasis gives each piece's core x core and core x sines parts of int (l z)(r z) dt
in closed form from the eigenbasis (the reference, ``Propagator.moment_parts``, takes the core
by Van Loan's block exponential; the two agree to about 1e-15 of the mean square on the car,
cond(V) ~ 5). Per mode, the rows are put in the split's coordinates once (rho, the sine rows u
and u_k / (lam_i + j w_k)); per piece, the kernel costs O(m n K + n^2). A piece whose split
form cancels (``unsplit_pieces``) and is affordable unsplit is left to ``moment_parts``, which
decides as on the numpy path. The sines' own products are summed per mode outside
(``signal_moments._Group``).
"""
from __future__ import annotations

import numpy as np

from ..sim import kernels
from ..sim.propagator import Propagator
from ..sim.unsplit_pieces import MOMENT_RHO, moment_affordable


SERIES, SINE_SERIES = 0.1, 1e-3   # |x| T under which int_0^T e^(x t) dt is T phi_1(x T) by its series, for
                                  # x = lam_i + lam_j and lam_i + j w_k (``compiled_moment_sums``)


def _integrals(x: np.ndarray, T: np.ndarray, e_xT: np.ndarray, inv_x: np.ndarray, series: float = SERIES
               ) -> np.ndarray:
    """int_0^T e^(x t) dt elementwise, given e^(x T) and 1 / x (where |x| T >= series)."""
    out = (e_xT - 1.0) * inv_x
    near = np.abs(x * T) < series
    if np.any(near):
        z = (x * T)[near]
        term, total = np.ones_like(z), np.ones_like(z)
        for n in range(2, 15):
            term = term * z * (1.0 / n)
            total = total + term
        out[near] = np.broadcast_to(T, near.shape)[near] * total
    return out


def piece_sums(Z0, Ts, ci, si, YT, d, lam, V, Vinv, omega, rho_l, rho_r, Hr_l, Hi_l, Hr_r, Hi_r, u_l, u_r,
               inv_pair, same: bool, near: np.ndarray, dist: np.ndarray, limit: float) -> tuple[np.ndarray, np.ndarray]:
    """The reference of ``compiled_moment_sums.piece_sums`` (its arguments), over all pieces at
    once: (P, m) core x core and core x sines parts of int (l_q z)(r_q z) dt, and the pieces
    whose split form cancels by more than `limit`."""
    T = Ts[:, None]
    xi0 = Z0[:, si]
    w0 = Z0[:, ci] - xi0 @ YT                                       # (P, n)
    c = (w0 / d) @ Vinv.T
    e = np.exp(T * lam)
    a = xi0[:, 0::2] - 1j * xi0[:, 1::2]                             # (P, K)
    cs, sn = np.cos(T * omega), np.sin(T * omega)
    b = a * (cs + 1j * sn)
    pair = lam[:, None] + lam[None, :]
    E = _integrals(pair, Ts[:, None, None], e[:, :, None] * e[:, None, :], inv_pair)     # (P, n, n)
    shift = lam[:, None] + 1j * omega[None, :]
    close = np.nonzero(dist[None, :, :] * Ts[:, None, None] < SINE_SERIES)          # (p, i, k) entries
    out = np.empty((Z0.shape[0], rho_l.shape[0]))

    def core_sine(g, Hr, Hi, u):
        H = (Hr + 1j * Hi).T                                         # (n, K)
        s = e * (b @ H.T) - a @ H.T                                  # (P, n)
        if close[0].size:
            p, i, k = close
            exact = _integrals(shift[i, k], Ts[p], np.zeros(p.size, complex), np.zeros(p.size, complex), 1.0)
            np.add.at(s, (p, i), u[k] * a[p, k] * exact - H[i, k] * (e[p, i] * b[p, k] - a[p, k]))
        return np.real(np.sum(g * s, axis=1))
    for q in range(rho_l.shape[0]):
        g, h = rho_l[q] * c, rho_r[q] * c
        core = np.real(np.einsum("pi,pij,pj->p", g, E, h))
        cross = core_sine(g, Hr_r[q], Hi_r[q], u_r[q])
        out[:, q] = core + (2.0 * cross if same else cross + core_sine(h, Hr_l[q], Hi_l[q], u_l[q]))
    wT = d * np.real((c * e) @ V.T)
    xiT = np.empty_like(xi0)
    xiT[:, 0::2] = xi0[:, 0::2] * cs + xi0[:, 1::2] * sn
    xiT[:, 1::2] = xi0[:, 1::2] * cs - xi0[:, 0::2] * sn
    yT, y0 = wT + xiT @ YT, Z0[:, ci]
    flags = np.any(np.abs(w0) + np.abs(wT) > limit * (np.abs(y0) + np.abs(yT)), axis=1)
    return out, flags


def eligible(sub: Propagator) -> bool:
    """Whether a subsystem's window sums can be taken in one compiled call: split sines and a
    core with an eigenbasis."""
    return bool(sub.split and sub.ci.size and sub.omega.size and sub.eigenbasis is not None)


class Batch:
    """The pieces of one mode and one pair of row sets (over the subsystem's states), summed
    in one compiled call (``run``)."""

    def __init__(self, sub: Propagator, left: np.ndarray, right: np.ndarray, same: bool):
        self.sub, self.same = sub, same
        self.rows = (left, right)
        self.pieces: list = []
        core = [r[:, sub.ci] for r in (left, right)]
        self.left, self.right = (np.concatenate([c, c @ sub.Y + r[:, sub.si]], axis=1)
                                 for c, r in zip(core, (left, right)))          # over u = [w; xi]

    def _arguments(self) -> tuple:
        """The kernel's fixed arguments: the split, the eigenbasis, the rows in its coordinates."""
        sub, nc, c = self.sub, self.sub.ci.size, np.ascontiguousarray
        lam, V, Vinv = sub.eigenbasis
        d = sub.balanced[1]
        shift = lam[:, None] + 1j * sub.omega[None, :]                        # (n, K)
        pair = lam[:, None] + lam[None, :]
        inv_pair = np.divide(1.0, pair, out=np.zeros_like(pair), where=pair != 0)
        per_side = []
        for rows in (self.left, self.right):
            rho = (rows[:, :nc] * d) @ V                                          # (m, n)
            u = rows[:, nc::2] + 1j * rows[:, nc + 1::2]                          # (m, K)
            HT = np.transpose(u[:, None, :] / shift[None, :, :], (0, 2, 1))       # (m, K, n)
            per_side.append((c(rho), c(HT.real), c(HT.imag), c(u)))
        (rho_l, Hr_l, Hi_l, u_l), (rho_r, Hr_r, Hi_r, u_r) = per_side
        return (c(sub.ci), c(sub.si), c(sub.Y.T, dtype=float), c(d, dtype=float), c(lam, dtype=complex),
                c(V, dtype=complex), c(Vinv, dtype=complex), c(sub.omega, dtype=float), rho_l, rho_r, Hr_l, Hi_l,
                Hr_r, Hi_r, u_l, u_r, c(inv_pair), bool(self.same), c(np.min(np.abs(shift), axis=1)), c(np.abs(shift)), MOMENT_RHO)

    def run(self, keep: np.ndarray) -> tuple[np.ndarray, list[tuple[np.ndarray, np.ndarray, float]]]:
        """(the pieces' sums but for the sines' own products, (start, end, T) of each piece
        taken in the split form, for those: end None where it is start's rotation by w T),
        pieces in order; `keep`: the subsystem's states in the pieces' z."""
        sub = self.sub
        Z0 = np.ascontiguousarray(np.array([p.z for p in self.pieces])[:, keep])
        Ts = np.array([p.T for p in self.pieces])
        compiled = kernels.active_module("compiled_moment_sums")
        sums, flags = (compiled.piece_sums if compiled is not None else piece_sums)(Z0, Ts, *self._arguments())
        starts = Z0[:, sub.si[0::2]] - 1j * Z0[:, sub.si[1::2]]
        if not flags.any():
            return np.sum(sums, axis=0), [(a, None, T) for a, T in zip(starts, Ts.tolist())]
        total = np.zeros(sums.shape[1])
        split = []
        for i in range(len(self.pieces)):
            if flags[i] and moment_affordable(sub, Ts[i]):        # the numpy path's decision
                parts = sub.moment_parts(Z0[i], Ts[i])
                if parts.basis is None:
                    total += parts.pairs(*self.rows)
                    continue
                total += parts.pairs(self.left, self.right)
                split.append((parts.start, parts.end, float(Ts[i])))
                continue
            total += sums[i]
            split.append((starts[i], None, float(Ts[i])))
        return total, split
