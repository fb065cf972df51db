"""Stretches of replayed events in one compiled call (``compiled_replay.replay``).

Once a mode is packed for the compiled walk and its transitions are recorded
(``compiled_loop``), the numpy selection has nothing left to decide until an outcome differs:
the event-to-event loop then runs compiled, from mode to mode, and Python only appends the
segments and events it returns, with the chatter budget and the progress of each. The packed
modes and recorded transitions are flattened once into a ``Table`` (kept with the switching
logic's ``loop_plans``, rebuilt when a mode or a transition is added).
"""
from __future__ import annotations

from typing import Callable

import numpy as np

from .model import ModeKey
from .segments import Event, Segment

CAP = 1024                  # events a call replays at most


class Flat:
    """Arrays and scalars flattened into float, complex, int and bool buffers, each item a row
    (offset, shape) of ``meta``; ``add`` returns an item list's first row."""

    def __init__(self):
        self.chunks: dict[str, list[np.ndarray]] = {"f": [], "c": [], "i": [], "b": []}
        self.sizes = dict.fromkeys(self.chunks, 0)
        self.meta: list[tuple[int, int, int, int]] = []

    def add(self, items) -> int:
        first = len(self.meta)
        for item in items:
            a = np.asarray(item)
            kind = {"f": "f", "c": "c", "i": "i", "u": "i", "b": "b" if a.ndim else "i"}[a.dtype.kind]
            shape = a.shape + (0,) * (3 - a.ndim)
            self.meta.append((self.sizes[kind], *shape))
            self.chunks[kind].append(a.ravel())
            self.sizes[kind] += a.size
        return first

    def buffers(self) -> tuple:
        """(floats, complexes, ints, bools, meta)."""
        dtypes = {"f": np.float64, "c": np.complex128, "i": np.int64, "b": np.bool_}
        out = tuple(np.ascontiguousarray(np.concatenate(self.chunks[k]) if self.chunks[k] else np.zeros(1), dtype=t)
                    for k, t in dtypes.items())
        return out + (np.array(self.meta, dtype=np.int64).reshape(-1, 4),)


class Table:
    """The packed modes with a compiled walk (``index``: mode -> number) and the replayable
    recorded transitions between them, as ``compiled_replay.replay``'s arguments (``args``);
    ``paths[p]``: the successor mode, the switches changed and the successor's state size."""

    def __init__(self, model, modes: dict, paths: dict):
        flat = Flat()
        self.index: dict[ModeKey, int] = {}
        walk_row = []
        for key, pack in modes.items():
            if pack is not None and pack.walk is not None:
                self.index[key] = len(walk_row)
                walk_row.append(flat.add(pack.walk))
        kept = [(entry, path) for entry, path in paths.items() if path is not None and entry[0] in self.index]
        path_of = np.full((max(len(walk_row), 1), 1 + max((bits for (_, bits), _ in kept), default=0)), -1,
                          dtype=np.int64)
        self.paths: list[tuple[ModeKey, tuple, int]] = []
        successor, first, rows = [], [0], []
        for (key, bits), path in kept:
            path_of[self.index[key], bits] = len(self.paths)
            successor.append(self.index.get(path.key, -1))
            rows += [flat.add(arrays) for arrays in path.candidates]
            first.append(len(rows))
            self.paths.append((path.key, path.changed, model.augmented(path.key).dim))
        ints = (np.array(v, dtype=np.int64) for v in (walk_row, successor, first, rows))
        width = max((dim for _, _, dim in self.paths), default=1)
        walk_row, successor, first, rows = ints
        self.args = flat.buffers() + (walk_row, path_of, successor, first, rows, width)


def table(plans: dict, model) -> Table:
    """The replay table of the switching logic's ``loop_plans`` (its packed modes and recorded
    paths), rebuilt when either has grown or a path's candidates were replaced."""
    modes, paths = plans["modes"], plans["paths"]
    records = [path.candidates for path in paths.values() if path is not None]
    held = plans.get("replay")
    if held is None or held[0] != len(modes) or len(held[1]) != len(records) \
            or any(a is not b for a, b in zip(records, held[1])):
        held = plans["replay"] = (len(modes), records, Table(model, modes, paths))
    return held[2]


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
