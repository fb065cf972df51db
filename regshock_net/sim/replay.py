"""Stretches of replayed events in one compiled call (``compiled_replay.replay``).

Once a mode is packed for the compiled walk and its transitions are recorded
(``compiled_loop``), the numpy selection has nothing left to decide until an outcome differs:
the event-to-event loop then runs compiled, from mode to mode, and Python only appends the
segments and events it returns, with the chatter budget and the progress of each. The packed
modes and recorded transitions are flattened into a ``Table`` (kept with the switching logic's
``loop_plans``), each once, as they are added. A mode comes here only once one of its
transitions has been replayed event by event (``Stepper.starts``), so that a run that replays
nothing, such as a sweep point, packs nothing.
"""
from __future__ import annotations

from typing import Callable

import numpy as np

from .model import ModeKey
from .segments import Event, Segment

CAP = 1024                  # events a call replays at most


class Flat:
    """Arrays and scalars flattened into float, complex, int and bool buffers, each item a row
    (offset, shape) of ``meta``; ``add`` returns an item list's first row. Items are appended:
    ``buffers`` joins only what was added since its last call to the buffers it returned."""

    KINDS = {"f": np.float64, "c": np.complex128, "i": np.int64, "b": np.bool_}

    def __init__(self):
        self.chunks: dict[str, list[np.ndarray]] = {k: [] for k in self.KINDS}
        self.sizes = dict.fromkeys(self.KINDS, 0)
        self.meta: list[tuple[int, int, int, int]] = []
        self._joined = tuple(np.zeros(0, dtype=t) for t in self.KINDS.values()) + (np.zeros((0, 4), dtype=np.int64),)

    def add(self, items) -> int:
        first = len(self.meta) + self._joined[-1].shape[0]
        for item in items:
            a = np.asarray(item)
            kind = {"f": "f", "c": "c", "i": "i", "u": "i", "b": "b" if a.ndim else "i"}[a.dtype.kind]
            shape = a.shape + (0,) * (3 - a.ndim)
            self.meta.append((self.sizes[kind], *shape))
            self.chunks[kind].append(a.ravel())
            self.sizes[kind] += a.size
        return first

    def buffers(self) -> tuple:
        """(floats, complexes, ints, bools, meta); a buffer is never empty (numba slices it)."""
        if self.meta:
            joined = [np.concatenate([old] + self.chunks[k]).astype(t, copy=False)
                      for old, (k, t) in zip(self._joined, self.KINDS.items())]
            meta = np.concatenate([self._joined[-1], np.array(self.meta, dtype=np.int64).reshape(-1, 4)])
            self._joined = tuple(np.ascontiguousarray(b) for b in joined) + (meta,)
            self.chunks = {k: [] for k in self.KINDS}
            self.meta = []
        return tuple(b if b.size else np.zeros(1, dtype=b.dtype) for b in self._joined[:-1]) + (self._joined[-1],)


class Table:
    """The packed modes with a compiled walk (``index``: mode -> number) and the replayable
    recorded transitions between them, as ``compiled_replay.replay``'s arguments (``args``);
    ``paths[p]``: the successor mode, the switches changed and the successor's state size.
    ``update`` packs the modes and transitions added since (each packed once)."""

    def __init__(self):
        self.flat = Flat()
        self.index: dict[ModeKey, int] = {}
        self.walk_row: list[int] = []
        self.entries: dict[tuple, int] = {}              # (mode, bits) -> path number
        self.records: list[list] = []                    # each packed path's candidates (as packed)
        self.paths: list[tuple[ModeKey, tuple, int]] = []
        self.first, self.rows = [0], []
        self.args: tuple = ()

    def stale(self, paths: dict) -> bool:
        """Whether a packed path's candidates were replaced since (then a new table is built)."""
        return any(getattr(paths.get(entry), "candidates", None) is not self.records[p]
                   for entry, p in self.entries.items())

    def update(self, model, modes: dict, paths: dict) -> None:
        added = False
        for key, pack in modes.items():
            if key not in self.index and pack is not None and pack.walk is not None:
                self.index[key] = len(self.walk_row)
                self.walk_row.append(self.flat.add(pack.walk + pack.stores(model.augmented(key)) + pack.rounding[3:]))    # then Y^T
                added = True
        for entry, path in paths.items():
            if path is not None and entry[0] in self.index and entry not in self.entries:
                self.entries[entry] = len(self.paths)
                self.records.append(path.candidates)
                self.rows += [self.flat.add(arrays) for arrays in path.candidates]
                self.first.append(len(self.rows))
                self.paths.append((path.key, path.changed, model.augmented(path.key).dim))
                added = True
        if added or not self.args:
            self._pack(paths)

    def _pack(self, paths: dict) -> None:
        path_of = np.full((max(len(self.walk_row), 1), 1 + max((bits for _, bits in self.entries), default=0)), -1,
                          dtype=np.int64)
        for (key, bits), p in self.entries.items():
            path_of[self.index[key], bits] = p
        successor = [self.index.get(new_key, -1) for new_key, _, _ in self.paths]
        width = max((dim for _, _, dim in self.paths), default=1)
        ints = tuple(np.array(v, dtype=np.int64) for v in (self.walk_row, successor, self.first, self.rows))
        self.args = self.flat.buffers() + (ints[0], path_of) + ints[1:] + (width,)


def table(plans: dict, model) -> Table:
    """The replay table of the switching logic's ``loop_plans``, its packed modes and recorded
    paths brought up to date (a new one where a packed path's candidates were replaced)."""
    modes, paths = plans["modes"], plans["paths"]
    held, size = plans.get("replay"), (len(modes), len(paths))
    if held is None or held[1].stale(paths):
        held = (None, Table())
    if held[0] != size:
        held[1].update(model, modes, paths)
        held = plans["replay"] = (size, held[1])
    return held[1]


def replay(module, logic, plans: dict, key: ModeKey, z: np.ndarray, t: float, t1: float, segments: list,
           events: list, progress: Callable[[float], None] | None):
    """(mode, state, time, end) after the replayed events from z at t [s] in mode `key` before
    t1 [s], their segments and events appended; end = (status, t_event, z_event, bits, events
    replayed) of ``compiled_replay.replay``, or None where mode `key` is not packed."""
    tab = table(plans, logic.model)
    mode = tab.index.get(key)
    if mode is None:
        return key, z, t, None
    n, status, t_e, z_e, bits, times, paths, states = module.replay(
        np.ascontiguousarray(z, dtype=float), float(t), float(t1), mode, CAP, *tab.args)
    for k in range(n):
        t_k = float(times[k])
        new_key, changed, dim = tab.paths[paths[k]]
        segments.append(Segment(t, t_k, key, z))
        events += [Event(t_k, name, state) for name, state in changed]
        logic.budget(events, t_k)
        key, z, t = new_key, states[k, :dim], t_k
        if progress is not None:
            progress(t)
    return key, z, t, (status, t_e, z_e, bits, n)
