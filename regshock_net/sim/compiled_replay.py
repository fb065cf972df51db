"""numba-compiled stretches of replayed events (``replay``; the extra ``regshock_net[fast]``).

``replay`` runs the compiled per-event loop's event-to-event steps in one call: on a mode
packed for ``modal_event``, it locates the event, reads the boundary bits, looks up the
transition recorded for them, re-evaluates every recorded candidate (``candidate``, with the
state's rounding ``rounding`` computed here as ``mode_selection.propagation_rounding`` does)
and, where every outcome is the recorded one, goes on from the successor's state in the
successor's mode. It stops where Python must decide: no event before t1, an event the numpy
walk must locate (FALLBACK), an event without a replayable recorded transition or whose
candidates' outcomes differ (the numpy selection decides), a state that is not finite, an
event at t1 itself, a successor mode that is not packed, or `cap` events.

``transition`` re-evaluates one recorded transition the same way, from its path's own buffers
(``compiled_loop.Path.buffers``), for an event located outside the compiled walk (the car on
its road), and ``boundary_bits`` gives the boundary bits that choose the path. The rounding,
the values before and the candidates are ``compiled_candidates``'.

The modes' and candidates' arrays come flattened into four buffers (float, complex, int, bool)
with a table ``meta`` of (offset, shape) rows (``replay.Flat``), so that one signature serves
every network: a new network compiles nothing.
"""
from __future__ import annotations

import numpy as np
from numba import njit

from .compiled_candidates import before_values, boundary_rows, candidate, finite, rounding
from .compiled_loop_kernels import EVENT, FALLBACK, NONE, modal_event

LOCATED, STOPPED = 3, 4           # an event left to Python / a stretch ended after a replayed event
# meta rows of a mode's walk, of its store rows (``compiled_loop.ModePack.before``), of a candidate
WALK_ITEMS, BEFORE_ITEMS, CANDIDATE_ITEMS = 27, 11, 28


@njit(cache=True)
def _f1(F, meta, r):
    o = meta[r, 0]
    return F[o:o + meta[r, 1]]


@njit(cache=True)
def _f2(F, meta, r):
    o, a, b = meta[r, 0], meta[r, 1], meta[r, 2]
    return F[o:o + a * b].reshape((a, b))


@njit(cache=True)
def _c3(C, meta, r):
    o, a, b, c = meta[r, 0], meta[r, 1], meta[r, 2], meta[r, 3]
    return C[o:o + a * b * c].reshape((a, b, c))


@njit(cache=True)
def _walk_event(z, t, t1, F, C, I, B, meta, r):
    """``modal_event`` from z at t over (t, t1] on the mode whose walk starts at meta row r."""
    return modal_event(z, t, t1, _f1(I, meta, r), _f1(C, meta, r + 1), _f2(C, meta, r + 2), _f2(C, meta, r + 3),
                       _c3(C, meta, r + 4), _f2(F, meta, r + 5), _f2(F, meta, r + 6), _f2(F, meta, r + 7),
                       _f1(F, meta, r + 8), _f1(F, meta, r + 9), F[meta[r + 10, 0]], F[meta[r + 11, 0]],
                       _f1(F, meta, r + 12), _f1(F, meta, r + 13), I[meta[r + 14, 0]], I[meta[r + 15, 0]] != 0,
                       _f1(I, meta, r + 16), _f1(I, meta, r + 17), _f2(F, meta, r + 18), _f1(F, meta, r + 19),
                       _f1(C, meta, r + 20), _f2(C, meta, r + 21), _f2(C, meta, r + 22), _f1(F, meta, r + 23),
                       _f2(F, meta, r + 24), _f2(F, meta, r + 25), _f2(F, meta, r + 26))


@njit(cache=True)
def boundary_bits(z, t, F, I, meta):
    """``boundary_rows`` of a mode's guard rows G, G M and |G| flattened as sparse rows
    (``compiled_loop.ModePack.bounds``)."""
    return boundary_rows(z, t, _f1(I, meta, 0), _f1(I, meta, 1), _f1(F, meta, 2), _f1(I, meta, 3), _f1(I, meta, 4),
                         _f1(F, meta, 5), _f1(I, meta, 6), _f1(I, meta, 7), _f1(F, meta, 8))


@njit(cache=True)
def _before(z, nz, F, I, meta, r):
    """``before_values`` of the mode whose store rows start at meta row r (R, R M, |R| as
    sparse rows, then where its node displacements and inputs start)."""
    return before_values(z, nz, _f1(I, meta, r), _f1(I, meta, r + 1), _f1(F, meta, r + 2), _f1(I, meta, r + 3),
                         _f1(I, meta, r + 4), _f1(F, meta, r + 5), _f1(I, meta, r + 6), _f1(I, meta, r + 7),
                         _f1(F, meta, r + 8))


@njit(cache=True)
def _candidate(z, nz, t, before, qs0, xis0, F, I, B, meta, r):
    """``candidate`` of the recorded candidate whose arrays start at meta row r, the values
    before (``_before``) given."""
    values, rates, noise_v = before
    return candidate(z, nz, t, values, rates, noise_v, qs0, xis0, _f1(I, meta, r), _f1(I, meta, r + 1),
                     _f2(F, meta, r + 2), _f1(F, meta, r + 3), _f1(I, meta, r + 4), _f1(I, meta, r + 5),
                     _f1(I, meta, r + 6), _f1(F, meta, r + 7), _f1(I, meta, r + 8), _f1(I, meta, r + 9),
                     _f1(F, meta, r + 10), _f1(B, meta, r + 11), _f1(B, meta, r + 12), I[meta[r + 13, 0]],
                     _f1(I, meta, r + 14), _f1(I, meta, r + 15), _f1(F, meta, r + 16), _f1(I, meta, r + 17),
                     _f1(I, meta, r + 18), _f1(F, meta, r + 19), _f1(I, meta, r + 20), _f1(I, meta, r + 21),
                     _f1(F, meta, r + 22), _f1(I, meta, r + 23), _f1(I, meta, r + 24), _f1(F, meta, r + 25),
                     I[meta[r + 26, 0]], _f1(B, meta, r + 27))


@njit(cache=True)
def _outcome(z, nz, t, F, I, B, meta, before_row, rows):
    """(every candidate at meta rows `rows` has its recorded outcome, the last one's state)
    from the state z at t, the mode's store rows at meta row `before_row`; False where z, its
    rounding nz or the values before are not finite (``compiled_candidates``: the numpy
    selection decides)."""
    zc = np.zeros(0)
    if not finite(nz):                        # nz >= ROUNDING |z|: z is finite where nz is
        return False, zc
    before = _before(z, nz, F, I, meta, before_row)
    if not (finite(before[0]) and finite(before[1]) and finite(before[2])):
        return False, zc
    qs0, xis0 = I[meta[before_row + 9, 0]], I[meta[before_row + 10, 0]]
    for r in rows:
        same, zc = _candidate(z, nz, t, before, qs0, xis0, F, I, B, meta, r)
        if not same:
            return False, zc
    return True, zc


@njit(cache=True)
def transition(z, t, split, ci, si, Yt, F, I, B, meta, n):
    """(every candidate has its recorded outcome, the successor's state) of one recorded
    transition from the state z at the event t [s], in a mode with the propagator's split
    (split, ci, si, Yt = Y^T): the path's own buffers, its mode's store rows
    first, then its n candidates (``compiled_loop.Path.buffers``)."""
    nz = rounding(z, split, ci, si, Yt)
    rows = BEFORE_ITEMS + CANDIDATE_ITEMS * np.arange(n)
    return _outcome(z, nz, t, F, I, B, meta, 0, rows)


@njit(cache=True)
def replay(z, t, t1, mode, cap, F, C, I, B, meta, walk_row, path_of, path_next, path_first, cand_row, width):
    """(n, status, t_event, z_event, bits, times, paths, states) of a stretch of replayed events
    from z at t in packed mode `mode`: n events replayed at times[:n] along recorded transitions
    paths[:n], each leaving the successor's state states[k, :dim]; then status NONE (no event
    in (t, t1]), FALLBACK (the numpy walk locates the next event), LOCATED (the next event at
    t_event, state z_event, boundary bits `bits`, for Python's transition) or STOPPED."""
    times = np.empty(cap)
    paths = np.empty(cap, dtype=np.int64)
    states = np.empty((cap, width))
    empty = np.zeros(0)
    n = 0
    while True:
        status, t_e, z_e, bits = _walk_event(z, t, t1, F, C, I, B, meta, walk_row[mode])
        if status != EVENT:
            return n, (NONE if status == NONE else FALLBACK), 0.0, empty, 0, times, paths, states
        p = path_of[mode, bits] if bits < path_of.shape[1] else -1
        if p < 0 or t_e >= t1 or not finite(z_e):
            return n, LOCATED, t_e, z_e, bits, times, paths, states
        r = walk_row[mode]
        nz = rounding(z_e, I[meta[r + 15, 0]] != 0, _f1(I, meta, r + 16), _f1(I, meta, r + 17),
                      _f2(F, meta, r + WALK_ITEMS + BEFORE_ITEMS))
        same, zc = _outcome(z_e, nz, t_e, F, I, B, meta, r + WALK_ITEMS, cand_row[path_first[p]:path_first[p + 1]])
        if not same:
            return n, LOCATED, t_e, z_e, bits, times, paths, states
        times[n] = t_e
        paths[n] = p
        states[n, :zc.size] = zc
        n += 1
        z, t, mode = zc, t_e, path_next[p]
        if mode < 0 or n == cap:
            return n, STOPPED, 0.0, empty, 0, times, paths, states
