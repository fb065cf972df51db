"""Exact window sums of products of two signals, sum over pieces of int (r z)(s z) dt, at the
cost of the states the rows depend on and with the inputs' sine products summed per mode.

A piece's z obeys dz/dt = M z with the sines split off (``Propagator.moment_parts``). Its
integral of z z^T is the core's Van Loan block, the core-times-sine closed forms and the
sine-sine products. The first two are taken per piece, over the states the two rows depend on
(``state_support``: an invariant subsystem, exact, with its own Propagator). The last is summed over every piece of one
mode at once (``SineProducts``, as the power window does in ``sim.trajectory``), so a K-sine
road costs O(K^2) per mode instead of a (c + 2K)-square product per piece. Where the filter of
``filter_sweep.carrier`` rides on the run, its small state joins the core.
"""
from __future__ import annotations

import weakref
from typing import Callable, Sequence

import numpy as np

from ..sim.propagator import Propagator, state_support
from ..sim.sine_products import SineProducts
from . import moment_sums


class _Group:
    """The pieces of one propagator and one pair of rows: their rows in the split's
    coordinates, the sine block's start, and the sine amplitudes and lengths of its pieces."""

    def __init__(self, left: np.ndarray, right: np.ndarray, n_core: int, omega: np.ndarray):
        self.left, self.right, self.n_core = left, right, n_core
        self.omega = omega
        self.starts: list[np.ndarray] = []
        self.ends: list[np.ndarray | None] = []
        self.lengths: list[float] = []

    def add(self, start: np.ndarray, end: np.ndarray | None, T: float) -> None:
        """A piece of T [s] from the sine amplitudes `start` to `end` (None: start rotated by
        e^(j w T), formed in ``products`` only where the sums are not shared)."""
        self.starts.append(start)
        self.ends.append(end)
        self.lengths.append(T)

    def products(self) -> SineProducts:
        """The pieces' sine products (the ends not given: the starts' exact rotations)."""
        sines = SineProducts(self.omega)
        missing = [i for i, end in enumerate(self.ends) if end is None]
        rotated = {}
        if missing:
            T = np.array([self.lengths[i] for i in missing])[:, None]
            ends = np.array([self.starts[i] for i in missing]) * (np.cos(T * self.omega) + 1j * np.sin(T * self.omega))
            rotated = dict(zip(missing, ends))
        for i, (start, end, T) in enumerate(zip(self.starts, self.ends, self.lengths)):
            sines.add(start, rotated[i] if end is None else end, T)
        return sines

    def total(self, shared: dict | None = None) -> np.ndarray:
        """The sine block's row-pair sums; its summed products are taken from `shared` where a
        group of the same sines, starts, ends given and lengths has formed them (another signal
        on the same pieces: the same numbers), and kept there."""
        nc = self.n_core
        if not self.starts:
            return np.zeros(self.left.shape[0])
        if shared is None:
            P = self.products().total()
        else:
            given = [end for end in self.ends if end is not None]
            key = (self.omega.tobytes(), np.array(self.starts).tobytes(), np.array(self.lengths).tobytes(),
                   np.array([end is None for end in self.ends]).tobytes(), np.array(given).tobytes())
            P = shared.get(key)
            if P is None:
                P = shared[key] = self.products().total()
        return _pairs(self.left[:, nc:], P, self.right[:, nc:])


def _pairs(left: np.ndarray, P: np.ndarray, right: np.ndarray) -> np.ndarray:
    """left_i P right_i for every row pair i."""
    return np.einsum("ij,ij->i", left @ P, right)


_SUBSYSTEMS: "weakref.WeakKeyDictionary[Propagator, dict[bytes, Propagator]]" = weakref.WeakKeyDictionary()


def _subsystem(prop: Propagator, keep: np.ndarray) -> Propagator:
    """The Propagator of the states `keep` alone (closed under M: an invariant subsystem),
    with the sine blocks it holds split off again, so that its core has its own eigenbasis
    (``Propagator.moment_parts`` then takes the core-sine integrals from it); kept per
    propagator and states."""
    if keep.size == prop.dim:
        return prop
    per_prop = _SUBSYSTEMS.setdefault(prop, {})
    key = keep.tobytes()
    if key not in per_prop:
        pos = np.full(prop.dim, -1)
        pos[keep] = np.arange(keep.size)
        blocks = [k for k in range(prop.omega.size) if pos[prop.si[2 * k]] >= 0]
        sines = np.array([pos[prop.si[2 * k + i]] for k in blocks for i in (0, 1)], dtype=int)
        per_prop[key] = Propagator(prop.M[np.ix_(keep, keep)], sines, prop.omega[blocks])
    return per_prop[key]


def product_integrals(pieces: Sequence[tuple[object, np.ndarray]],
                      other: Callable[[object], np.ndarray] | None = None, shared: dict | None = None):
    """sum over (piece, row) of int_0^T (row z)(o z) dt, o = other(piece) (default: the row
    itself, the integral of the square). A piece has z (its start), T [s] and prop (its
    Propagator). Exact: the same quantity as row P o with P = int z z^T dt of each piece.
    Rows (m, dim) (and o alike) give the m sums at once, on one moment of each piece. `shared`:
    a dict where the modes' summed sine products are kept for other signals on the same pieces
    (``SignalCache``). The pieces of a mode whose subsystem has a core eigenbasis are summed at
    once from it (``moment_sums``: one compiled call on the compiled path)."""
    single = None
    total = None
    groups: dict[tuple, _Group] = {}
    supports: dict[tuple, np.ndarray] = {}
    batches: dict[tuple, moment_sums.Batch] = {}
    keys: dict[tuple[int, int], tuple] = {}         # (prop, row) objects -> (skey, both: held, so their
    for piece, row in pieces:                       # ids stay theirs); the pieces of a mode share their row
        single = row.ndim == 1 if single is None else single
        R = np.atleast_2d(row)
        O = R if other is None else np.atleast_2d(other(piece))
        total = np.zeros(R.shape[0]) if total is None else total
        prop: Propagator = piece.prop
        if other is None:
            known = keys.get((id(prop), id(row)))
            if known is None:
                known = keys[(id(prop), id(row))] = ((id(prop), R.tobytes(), O.tobytes()), prop, row)
            skey = known[0]
        else:
            skey = (id(prop), R.tobytes(), O.tobytes())
        keep = supports.get(skey)
        if keep is None:
            keep = supports[skey] = state_support(prop.M, np.vstack([R, O]))
        if keep.size == 0:
            continue
        sub = _subsystem(prop, keep)
        if moment_sums.eligible(sub):
            batch = batches.get(skey)
            if batch is None:
                batch = batches[skey] = moment_sums.Batch(sub, R[:, keep], O[:, keep], other is None)
            batch.pieces.append(piece)
            continue
        parts = sub.moment_parts(piece.z[keep], piece.T)
        r, s = R[:, keep], O[:, keep]
        if parts.basis is None:
            total += parts.pairs(r, s)
            continue
        group = groups.get(skey)
        if group is None:
            group = groups[skey] = _Group(r @ parts.basis, s @ parts.basis, parts.n_core, parts.omega)
        total += parts.pairs(group.left, group.right)
        group.add(parts.start, parts.end, piece.T)
    if total is None:
        return 0.0
    for skey, batch in batches.items():
        sums, split = batch.run(supports[skey])
        total += sums
        if split:
            group = groups[skey] = _Group(batch.left, batch.right, batch.sub.ci.size, batch.sub.omega)
            for start, end, T in split:
                group.add(start, end, T)
    for g in groups.values():
        total += g.total(shared)
    return float(total[0]) if single else total
