"""Filters riding on a run (the ISO 2631-1 weightings): their states carried through every
segment in one sweep for all the filters asked for at once, and the window's pieces of the
filtered accelerations.

A filter dw/dt = A w + B v is fed the node's velocity v = c z; over a segment [z; w] obeys
the linear system [[M, 0], [B c, A]], the filters side by side. Only the states the filters
need (``state_support``: the node's velocity and what feeds it, the road's sines, the filters)
form its ``Carrier``, an exact invariant subsystem with its own split propagator: Wk and Wd of
the MMR car are 4 of its 12-13 core states plus 14 filter states and the 100 sines. The filters'
state w is continuous at events, so it is carried from segment to segment; on the compiled
path, all the segments in one call (``compiled_moment_sums.sweep``) where every mode's carrier
has a core eigenbasis, a segment whose split form cancels taken on the numpy path
(``Propagator.propagate``, which redoes it unsplit: ``unsplit_pieces.state_cancels``).
"""
from __future__ import annotations

import weakref
from typing import NamedTuple

import numpy as np

from ..sim import kernels
from ..sim.propagator import Propagator, state_support
from ..sim.unsplit_pieces import unsplit_rate

Filter = tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]


class Carrier(NamedTuple):
    """One mode's filters on the states they need: the propagator over [z[car]; w] (the
    filters' states last, in the order given), the mode's states kept, and each filter's
    weighted acceleration row [0, C A] over the carrier's states."""
    prop: Propagator
    car: np.ndarray
    rows: list[np.ndarray]


_CARRIERS: "weakref.WeakKeyDictionary[Propagator, dict[bytes, Carrier]]" = weakref.WeakKeyDictionary()


def carrier(result, key: tuple, node: str, filters: list[Filter]) -> Carrier | None:
    """The filters fed by the node's velocity in mode `key`, or None if the node floats there;
    kept per mode propagator (shared by the Models whose mode matrix is the same to the bit)
    and the numbers that make the system (the velocity's row, the filters, the sines)."""
    aug = result.model.augmented(key)
    c = aug.output(node)
    if np.any(np.isnan(c)):
        return None
    omegas = result.model.exo.omegas
    made = b"".join(np.ascontiguousarray(a, dtype=float).tobytes() + bytes(str(np.shape(a)), "ascii")
                    for a in (c, omegas, [aug.xis.start], *[m for f in filters for m in f[:3]]))
    per_mode = _CARRIERS.setdefault(aug.propagator, {})
    if made not in per_mode:
        per_mode[made] = _carrier(aug, c, omegas, filters)
    return per_mode[made]


def _carrier(aug, c: np.ndarray, omegas: np.ndarray, filters: list[Filter]) -> Carrier:
    """``carrier``, made."""
    d, sizes = aug.dim, [f[0].shape[0] for f in filters]
    offsets = d + np.concatenate([[0], np.cumsum(sizes)])
    G = np.zeros((offsets[-1], offsets[-1]))
    G[:d, :d] = aug.M
    for (A, B, _, _), o, n in zip(filters, offsets, sizes):
        G[o:o + n, :d] = B @ c[None, :]
        G[o:o + n, o:o + n] = A
    carried = np.zeros((offsets[-1] - d, offsets[-1]))
    carried[:, d:] = np.eye(offsets[-1] - d)
    keep = state_support(G, carried)                     # sorted: the mode's states, then the filters'
    pos = np.full(G.shape[0], -1)
    pos[keep] = np.arange(keep.size)
    sines = aug.xis.start + np.arange(2 * omegas.size)
    blocks = np.flatnonzero(pos[sines[0::2]] >= 0)
    kept_sines = pos[np.stack([sines[2 * blocks], sines[2 * blocks + 1]], axis=1).ravel()]
    prop = Propagator(G[np.ix_(keep, keep)], kept_sines, omegas[blocks])
    rows = []
    for (A, _, C, _), o, n in zip(filters, offsets, sizes):
        row = np.zeros(keep.size)
        row[pos[o:o + n]] = (C @ A)[0]
        rows.append(row)
    return Carrier(prop, keep[keep < d], rows)


def sweep(segments: list, carriers: dict, w: np.ndarray) -> list[np.ndarray]:
    """The filters' states at the start of each segment and after the last, from w at the first."""
    module = kernels.active_module("compiled_moment_sums")
    compiled = module is not None and _compilable(carriers)
    if compiled and len(segments) > 1:
        return _compiled_sweep(module, segments, carriers, w)
    out = [w]
    for seg in segments:
        out.append(_step(carriers[seg.key], seg, out[-1]))
    return out


def _step(car: Carrier, seg, w: np.ndarray) -> np.ndarray:
    """The filters' states at the segment's end from w at its start (numpy)."""
    return car.prop.propagate(seg.t1 - seg.t0, np.concatenate([seg.z0[car.car], w]))[car.car.size:]


def _compilable(carriers: dict) -> bool:
    return all(c.prop.split and c.prop.ci.size and c.prop.eigenbasis is not None for c in carriers.values())


def _compiled_sweep(module, segments: list, carriers: dict, w: np.ndarray) -> list[np.ndarray]:
    """``sweep`` in compiled calls (``compiled_moment_sums.sweep``), a segment flagged there on
    the numpy path; `module`: ``compiled_moment_sums``."""
    keys = list(carriers)
    index = {k: i for i, k in enumerate(keys)}
    args = _padded([carriers[k] for k in keys])
    n_kept = args[0]
    modes = np.array([index[seg.key] for seg in segments])
    Ts = np.array([seg.t1 - seg.t0 for seg in segments])
    Zs = np.zeros((len(segments), max(int(np.max(n_kept)), 1)))
    for m, key in enumerate(keys):                      # each mode's starts at once (one size a mode)
        rows = np.flatnonzero(modes == m)
        if rows.size:
            car = carriers[key].car
            Zs[rows, :car.size] = np.array([segments[s].z0 for s in rows.tolist()])[:, car]
    W = np.empty((len(segments) + 1, w.size))
    first = 0
    while True:
        out, stop = module.sweep(first, modes, Ts, Zs, np.ascontiguousarray(w, dtype=float), *args)
        W[first:stop + 1] = out[first:stop + 1]
        if stop == len(segments):
            return list(W)
        w = _step(carriers[segments[stop].key], segments[stop], out[stop])
        first = stop + 1
        W[first] = w


def _padded(carriers: list[Carrier]) -> tuple:
    """The carriers' split propagators as arrays padded to the largest (``compiled_moment_sums.sweep``)."""
    M = len(carriers)
    props = [c.prop for c in carriers]
    n = max(p.ci.size for p in props)
    ns = max(p.si.size for p in props)
    nc = props[0].dim - carriers[0].car.size
    n_kept = np.array([c.car.size for c in carriers])
    ci, si = np.zeros((M, n), dtype=np.int64), np.zeros((M, max(ns, 1)), dtype=np.int64)
    YT, d = np.zeros((M, max(ns, 1), n)), np.ones((M, n))
    lam, V, Vinv = np.zeros((M, n), complex), np.zeros((M, n, n), complex), np.zeros((M, n, n), complex)
    omega, carried_at = np.zeros((M, max(ns // 2, 1))), np.zeros((M, nc), dtype=np.int64)
    for m, (car, p) in enumerate(zip(carriers, props)):
        k, s = p.ci.size, p.si.size
        ci[m, :k], si[m, :s], YT[m, :s, :k], d[m, :k] = p.ci, p.si, p.Y.T, p.balanced[1]
        lam[m, :k], V[m, :k, :k], Vinv[m, :k, :k] = p.eigenbasis
        omega[m, :s // 2] = p.omega
        where = np.full(p.dim, -1)
        where[p.ci] = np.arange(k)
        carried_at[m] = where[car.car.size + np.arange(nc)]
    rates = np.array([unsplit_rate(p) for p in props])
    return (n_kept, ci, np.array([p.ci.size for p in props]), si, np.array([p.si.size for p in props]), YT, d, lam,
            V, Vinv, omega, carried_at, rates)
