"""The compiled per-event loop (issue 22): event location and mode selection of a run in
compiled code (``compiled_loop_kernels``) for the modes where that is exact, the numpy
reference (``SwitchingLogic``) everywhere else.

A run on a network of few modes revisits the same transitions thousands of times (the torque
rig: three modes, four transitions). Per mode, the guards' modal form, the propagator's
eigenbasis and the guard rows are packed in arrays once (``ModePack``); an event on such a mode
is located, refined and polished in one compiled call. Per transition (the mode and the bits of
the guards at their boundary), the first one is made by the numpy selection alone, the second
by the numpy selection while its candidates are recorded (``_Recorder``; a transition that
comes once, as most of a sweep point's do, costs no recording); each later one re-evaluates
the same candidates in compiled code (carried state, forced jumps, lexicographic guard signs)
and is taken only where every candidate's outcome is the recorded one, so that the numpy
pivoting would have made the same choices: the selection stays the exact one. Where an outcome
differs, the numpy selection decides. The caches live with the model's switching logic (``SwitchingLogic.loop_plans``).
Once a stretch of events has only recorded transitions to replay, ``Stepper.replay`` runs it
event to event in one compiled call (``replay``, ``compiled_replay``), with the same
decisions; Python then only appends the segments and events.

Modes without the guards' modal form (a Jordan block, a many-sine road: the exact walk) or
without a trusted core eigenbasis keep their own event location, but their transitions are
recorded and replayed as well (the car on its road). Not packed (the numpy path runs them):
rigid contacts (impacts), and a transition whose selection fell back on enumeration or failed.
A candidate's rates come from rows premultiplied by the mode's matrix once (R M, the
dependencies' rows times M), so a replay costs no product with the (n + 2K)-square M, and its
rows are kept sparse (``sparse_rows``: most have a few nonzeros over the n + 2K states), so a
replay sums only over their nonzeros (``compiled_candidates``).
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from . import kernels
from .mode_selection import Before, _carried_noise, _carry, time_tolerance
from .model import ModeKey
from .replay import Flat, replay
from .switching import SwitchingLogic

NONE, FALLBACK, LOCATED, STOPPED = 0, 2, 3, 4      # how a replayed stretch ends (``compiled_replay``)

MISSING = object()


@dataclass
class ModePack:
    """A mode's arrays for ``modal_event`` (``walk``; None where the mode has no modal form:
    its events are the numpy logic's, its transitions still replayed), ``boundary_rows``
    (``rows``) and the propagation's rounding there (``rounding``: ``compiled_candidates.rounding``'s
    split, ci, si, Y^T). Two parts are formed on first need, as most modes of a short run (a
    sweep's point) never need them: the boundary rows as flattened sparse rows (``boundary``,
    for ``compiled_replay.boundary_bits``) and the state before an event (``stores``:
    ``_before_arrays``, once a transition from the mode is recorded)."""
    walk: tuple | None
    rows: tuple
    rounding: tuple
    bounds: tuple | None = None
    before: tuple | None = None

    def boundary(self) -> tuple:
        """The boundary rows flattened (``_flat_rows``), formed on the first call."""
        if self.bounds is None:
            self.bounds = _flat_rows(*self.rows)
        return self.bounds

    def stores(self, aug) -> tuple:
        """``_before_arrays`` of this mode (`aug`, its ``AugmentedMode``), formed on the first call."""
        if self.before is None:
            self.before = _before_arrays(aug)
        return self.before


@dataclass
class Path:
    """A recorded transition: each candidate's arrays for ``compiled_candidates.candidate``
    (``_candidate_arrays``), the mode chosen, the switches it changed, the arrays of the mode
    it leaves (``ModePack.before``)."""
    candidates: list[tuple]
    key: ModeKey
    changed: tuple[tuple[str, str], ...]
    before: tuple = ()
    _flat: tuple = field(default=(None, ()), repr=False, compare=False)     # (candidates, their buffers)

    def buffers(self) -> tuple:
        """(floats, ints, bools, meta, number of candidates) for ``compiled_replay.transition``:
        the mode's arrays, then each candidate's; formed again where `candidates` was replaced."""
        if self._flat[0] is not self.candidates:
            flat = Flat()
            flat.add(self.before)
            for arrays in self.candidates:
                flat.add(arrays)
            F, _, I, B, meta = flat.buffers()
            self._flat = (self.candidates, (F, I, B, meta, len(self.candidates)))
        return self._flat[1]


class Stepper:
    """``next_event`` and ``transition`` of a run: compiled where the mode and the transition
    are packed and the compiled path is on (``kernels``), else the switching logic's own."""

    def __init__(self, logic: SwitchingLogic):
        self.logic = logic
        chosen = kernels.choice()
        self.usable = chosen != "numpy" and type(logic) is SwitchingLogic and logic.locator.modal \
            and not logic.rigid and not _switch_stores(logic.model)
        self.forced = chosen == "numba"         # compiled from the first event; `auto` asks each time
        self.loop = None                        # the kernels' module, once the compiled path is on
        self.replayer = None                    # ``compiled_replay``, once a transition is replayed
        self._event, self._bits = None, 0       # the last state modal_event returned, its boundary rows
        self._pending = None                    # (state, how ``replay`` ended there) for next_event
        self.plans = plans = logic.loop_plans
        self.modes = plans.setdefault("modes", {})
        self.paths = plans.setdefault("paths", {})
        # transitions seen once: recorded when they come again (a short run's, a sweep point's, seldom do)
        self.seen = plans.setdefault("seen", set())
        self.starts = plans.setdefault("starts", set())     # modes some path was replayed from, one event a call
        # events located compiled / handed back to the numpy walk; transitions replayed / made by numpy
        self.stats = plans.setdefault("stats", dict.fromkeys(("walked", "walk_fallbacks", "replayed", "selected"), 0))

    def replay(self, key: ModeKey, z: np.ndarray, t: float, t1: float, segments: list, events: list, progress):
        """(mode, state, time) after the events from z at t [s] before t1 [s] that replay
        recorded transitions, in one compiled call (``replay``) where the compiled path is on
        and mode `key` is packed; their segments and events appended to the run's."""
        self._pending = None
        if key not in self.starts:              # no transition from this mode replayed yet: nothing to pack
            return key, z, t
        pack = self._pack(key) if self.usable else None
        if pack is None or pack.walk is None or kernels.active() is None:
            return key, z, t
        self.loop = kernels.loop_module()
        key, z, t, end = replay(kernels.replay_module(), self.logic, self.plans, key, z, t, t1, segments, events,
                                progress)
        if end is not None:
            status = end[0]
            self.stats["replayed"] += end[4]
            self.stats["walked"] += end[4] + (status in (NONE, LOCATED))
            self.stats["walk_fallbacks"] += status == FALLBACK
            self._pending = None if status == STOPPED else (z, end)
        return key, z, t

    def next_event(self, key: ModeKey, z: np.ndarray, t0: float, t1: float):
        """(t_event, z_event) of the first guard crossing in (t0, t1], or None."""
        pending, self._pending = self._pending, None
        if pending is not None and pending[0] is z:       # where ``replay`` stopped
            status, t_e, z_e, bits = pending[1][:4]
            if status != FALLBACK:
                self._event, self._bits = z_e, bits
                return (t_e, z_e) if status == LOCATED else None
            return self.logic.next_event(key, z, t0, t1)
        pack = self._pack(key) if self.usable else None
        loop = self._compiled() if pack is not None and pack.walk is not None else None
        if loop is None:
            return self.logic.next_event(key, z, t0, t1)
        status, t_e, z_e, bits = loop.modal_event(np.ascontiguousarray(z, dtype=float), t0, t1, *pack.walk)
        if status != 2:
            self.stats["walked"] += 1
            self._event, self._bits = z_e, bits
            return (t_e, z_e) if status == 1 else None
        self.stats["walk_fallbacks"] += 1
        return self.logic.next_event(key, z, t0, t1)

    def transition(self, key: ModeKey, z: np.ndarray, t: float, impacts=None):
        """(mode, state, switches changed) after an event in mode `key` at state z."""
        if z is self._event:                    # located by modal_event: packed, compiled path on
            pack, bits = self.modes[key], self._bits
        else:
            pack = self._pack(key) if self.usable and kernels.active() is not None else None
            if pack is None:
                return self.logic.transition(key, z, t, impacts)
            self.loop = kernels.loop_module()
            if self.replayer is None:
                self.replayer = kernels.replay_module()
            z = np.ascontiguousarray(z, dtype=float)
            bits = self.replayer.boundary_bits(z, t, *pack.boundary())
        entry = (key, bits)
        path = self.paths.get(entry, MISSING)
        if path is MISSING:
            if entry in self.seen:
                return self._record(entry, pack, key, z, t, impacts)
            self.seen.add(entry)                # first seen: the numpy selection below; recorded if seen again
        elif path is not None:                  # the state's rounding as the numpy selection reads it, then each candidate
            if self.replayer is None:
                self.replayer = kernels.replay_module()
            same, zc = self.replayer.transition(z, t, *pack.rounding, *path.buffers())
            if same:
                self.stats["replayed"] += 1
                self.starts.add(key)            # a mode revisited: its stretches go to ``replay``
                return path.key, zc, path.changed
        self.stats["selected"] += 1
        return self.logic.transition(key, z, t, impacts)

    def _compiled(self):
        """The loop's kernels if the compiled path runs this event (``kernels.compiled``, which
        counts it for `auto`), else None."""
        if self.forced and self.loop is not None:
            return self.loop
        if kernels.compiled() is None:
            return None
        self.loop = kernels.loop_module()
        return self.loop

    # --- packing ---------------------------------------------------------------------------
    def _pack(self, key: ModeKey) -> ModePack | None:
        pack = self.modes.get(key, MISSING)
        if pack is MISSING:
            pack = self.modes[key] = _mode_pack(self.logic, key)
        return pack

    def _record(self, entry, pack: ModePack, key: ModeKey, z: np.ndarray, t: float, impacts):
        """The numpy transition, its candidates recorded; the path kept where it is exact to
        replay (every candidate had a state, no enumeration fallback)."""
        logic = self.logic
        self.stats["selected"] += 1
        fallbacks = logic.fallbacks
        with _Recorder(logic.selector) as seen:
            new_key, z_new, changed = logic.transition(key, z, t, impacts)
        ok = seen and logic.fallbacks == fallbacks and all(c.z is not None for _, _, c in seen) \
            and seen[-1][2].key == new_key and seen[-1][2].z is z_new
        before = logic._before(key, z, t, propagated=True)
        self.paths[entry] = Path([_candidate_arrays(logic, s, so, c, before) for s, so, c in seen], new_key,
                                 tuple(changed), pack.stores(logic.model.augmented(key))) if ok else None
        return new_key, z_new, changed


class _Recorder:
    """Records every ``Selector.evaluate`` call (switches, stores_of, candidate) while active."""

    def __init__(self, selector):
        self.selector = selector
        self.seen: list = []

    def __enter__(self) -> list:
        inner = self.selector.evaluate

        def evaluate(key, before, switches, stores_of):
            cand = inner(key, before, switches, stores_of)
            self.seen.append((frozenset(switches), stores_of, cand))
            return cand
        self.selector.evaluate = evaluate
        return self.seen

    def __exit__(self, *exc) -> None:
        del self.selector.evaluate


def _switch_stores(model) -> bool:
    return any(model.element_of[n].switching for n in model.store_branches)


def _mode_pack(logic: SwitchingLogic, key: ModeKey) -> ModePack | None:
    """The arrays of mode `key`, or None where it has no guards; without the walk's arrays where
    the compiled walk would not be the numpy one's equal (no modal form, no core eigenbasis)."""
    gs = logic.guards(key) if logic.switches else None
    if gs is None or not gs.owners:
        return None
    aug = logic.model.augmented(key)
    kern = logic.locator.kernel(key, aug, gs.G)
    cv, prop = kern.curves, aug.propagator
    basis = prop.eigenbasis if prop.ci.size else None
    c = np.ascontiguousarray
    rows = (c(kern.G, dtype=float), c(kern.GM, dtype=float), c(kern.absG, dtype=float))
    Yt = c(np.asarray(prop.Y, dtype=float).T)
    rounding = (bool(prop.split), c(prop.ci, dtype=np.int64), c(prop.si, dtype=np.int64), Yt)
    if cv is None or basis is None or aug.eigenvalues.size == 0:       # the transition only (the car's exact walk)
        return ModePack(None, rows, rounding)
    lamc, Vc, Vcinv = basis
    both = np.vstack([cv.both, kern.GMM[:, cv.S]])
    GV = cv.G @ cv.V
    rates = np.stack([GV, GV * cv.lam, GV * cv.lam * cv.lam])
    eig = aug.eigenvalues
    fastest, min_real = aug.grid_ladder
    from .event_location import MODAL_CHUNK
    walk = (c(cv.S, dtype=np.int64), c(cv.lam, dtype=complex), c(cv.V, dtype=complex), c(cv.Vinv, dtype=complex),
            c(rates, dtype=complex), c(both, dtype=float), c(kern.size[:, cv.S], dtype=float),
            c(np.abs(GV), dtype=float), c(np.abs(cv.lam)), c(np.maximum(cv.lam.real, 0.0)), float(fastest),
            float(min_real), c(np.abs(eig)), c(eig.real), MODAL_CHUNK, bool(prop.split),
            c(prop.ci, dtype=np.int64), c(prop.si, dtype=np.int64), c(prop.Y, dtype=float),
            c(prop.balanced[1], dtype=float), c(lamc, dtype=complex), c(Vc, dtype=complex), c(Vcinv, dtype=complex),
            c(prop.omega, dtype=float))
    walk += rows
    return ModePack(walk, rows, rounding)


def sparse_rows(A: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(start, column, value): the nonzeros of each row of the 2-D array A in increasing column
    order, row i's at start[i]:start[i + 1] (``compiled_candidates``' sums run over them)."""
    A = np.asarray(A, dtype=float)
    rows, cols = np.nonzero(A)                 # row-major: each row's columns increasing
    start = np.zeros(A.shape[0] + 1, dtype=np.int64)
    np.cumsum(np.bincount(rows, minlength=A.shape[0]), out=start[1:])
    return start, cols.astype(np.int64), np.ascontiguousarray(A[rows, cols])


def _flat_rows(*arrays: np.ndarray) -> tuple:
    """(floats, ints, meta): the 2-D arrays' sparse rows flattened (``Flat``), three items each."""
    flat = Flat()
    for A in arrays:
        flat.add(sparse_rows(A))
    floats, _, ints, _, meta = flat.buffers()
    return floats, ints, meta


def _before_arrays(aug) -> tuple:
    """``compiled_candidates.before_values``' arrays of a mode: its store rows R, their rates'
    rows R M and |R| as sparse rows, then where its node displacements and inputs start."""
    R = np.asarray(aug.model_store_rows, dtype=float)
    return sparse_rows(R) + sparse_rows(R @ aug.M) + sparse_rows(np.abs(R)) + (aug.qs.start, aug.xis.start)


def _candidate_arrays(logic: SwitchingLogic, switches: frozenset, stores_of, cand, before: Before) -> tuple:
    """``candidate``'s arrays for a recorded candidate and the outcome it had (its guards'
    signs read as the numpy selection read them, within the rounding of the state `before`)."""
    t = before.t
    model = logic.model
    aug = model.augmented(cand.key)
    carry = _carry(model, cand.key)
    care = np.array([stores_of is None or n in stores_of for n in carry.names], dtype=bool)
    jump = np.array([n in cand.impacts for n in carry.names], dtype=bool)
    logic.selector.violations(aug, cand.key, cand.z, set(switches), t)     # builds the lexicographic rows
    rows, lex = logic.selector._rows[(cand.key, frozenset(switches))]
    if rows:
        negative = np.array(lex.signs(cand.z, time_tolerance(t), _carried_noise(model, cand.key, before))) < 0
        value, size, levels = lex.value, lex.size, lex.levels
    else:
        negative, value, size, levels = np.zeros(0, dtype=bool), np.zeros((0, aug.dim)), np.zeros((0, aug.dim)), 0
    c = np.ascontiguousarray
    rest = carry.rest if carry.rest is not None else np.zeros(0, dtype=int)
    rest_q = carry.rest_q if carry.rest_q is not None else np.zeros((0, len(model.nodes)))
    rest_c = carry.rest_c if carry.rest_c is not None else np.zeros(0)
    D = carry.rows
    return (c(carry.source, dtype=np.int64), c(rest, dtype=np.int64), c(rest_q, dtype=float).reshape(rest.size, -1)
            if rest.size else np.zeros((0, len(model.nodes))), c(rest_c, dtype=float),
            c(carry.dependent, dtype=np.int64)) + sparse_rows(D) + sparse_rows(carry.terms) + \
        (care, jump, aug.xs.stop) + sparse_rows(D @ aug.M) + sparse_rows(D[:, aug.xis] @ aug.M[aug.xis, aug.xis]) + \
        sparse_rows(value) + sparse_rows(size) + (int(levels), c(negative, dtype=bool))
