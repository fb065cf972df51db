"""Which implementation runs the event loop's hot kernels: the numpy reference or the numba
compiled ones (``compiled_kernels``, the optional extra ``regshock_net[fast]``).

The environment variable REGSHOCK_KERNELS chooses:

- ``numpy``: the reference path only; numba is never imported.
- ``numba``: the compiled kernels from the first event (a SimulationError if numba is absent).
- ``auto`` (the default): the compiled kernels once this process has located AUTO_EVENTS
  events (on exact walks, a car on a many-sine road, and on the compiled loop's modal walks, the
  clutch rigs), if numba is installed. AUTO_EVENTS is where the compiled path pays: numba's
  import and the load of the cached compiled code cost 0.55-0.75 s of CPU (0.16 s import,
  0.4-0.6 s load; more on a cold disk), and the compiled path saves about 0.66 ms an event on
  the torque rig (1.3 ms on the road car), so 900-1,150 rig events repay it
  (``benchmarks/bench_kernels.py --auto``). A process that stops short of
  the threshold pays nothing; a longer one loses at most about the import's cost against having
  run compiled from its first event (the rent-or-buy rule). A short run (``regshock check``, a single short ``simulate``, a single 10 s run of
  the torque rig: 399 events) never gets there and never imports numba; a long run, a sweep
  worker, a fit or a benchmark's repeated runs get there within their first runs and run the
  rest compiled.

``use(name)`` sets the choice in the process (tests, benchmarks). The compiled code is cached
on disk (numba's ``cache=True``) in NUMBA_CACHE_DIR, which is set, when unset, to the user's
cache folder: $XDG_CACHE_HOME/regshock_net/numba (~/.cache/regshock_net/numba), writable even
where the package is installed read-only. The first run compiles (about 80 s of CPU) and writes it.
"""
from __future__ import annotations

import importlib
import importlib.util
import os
import weakref
from pathlib import Path

import numpy as np

from ..core.errors import SimulationError

CHOICES = ("numpy", "numba", "auto")
AUTO_EVENTS = 1000          # events located in this process before `auto` turns the compiled path on (about
                            # where numba's import and load, 0.55-0.75 s, are repaid at 0.66 ms an event)

_state = {"choice": None, "events": 0, "compiled": None, "loop": None}


def use(choice: str | None) -> None:
    """Force a path ("numpy", "numba", "auto"); None returns to REGSHOCK_KERNELS."""
    if choice is not None and choice not in CHOICES:
        raise ValueError(f"kernels: {choice!r} is not one of {', '.join(CHOICES)}")
    _state["choice"] = choice
    _state["events"] = 0


def choice() -> str:
    """The path asked for: use()'s, else REGSHOCK_KERNELS, else auto."""
    chosen = _state["choice"] or os.environ.get("REGSHOCK_KERNELS", "auto").strip().lower() or "auto"
    if chosen not in CHOICES:
        raise SimulationError(f"REGSHOCK_KERNELS={chosen!r}: use one of {', '.join(CHOICES)}")
    return chosen


def compiled():
    """The compiled kernels' module if they are to run for the next event, else None (counts the
    event for `auto`)."""
    chosen = choice()
    if chosen == "numpy":
        return None
    if chosen == "auto":
        _state["events"] += 1
        if _state["events"] <= AUTO_EVENTS or not numba_available():
            return None
    return _load()


def active():
    """The compiled kernels' module if the compiled path is on now (`numba`, or `auto` past its
    AUTO_EVENTS), else None; counts nothing (for the kernels called beside the event loop)."""
    chosen = choice()
    if chosen == "numpy" or chosen == "auto" and (_state["events"] <= AUTO_EVENTS or _state["compiled"] is None):
        return None
    return _load()


def loop_module():
    """The compiled per-event loop's kernels (``compiled_loop_kernels``), loaded with the other
    compiled kernels (numba's cache folder set first); only once the compiled path is on."""
    _load()
    if _state["loop"] is None:
        from . import compiled_loop_kernels
        _state["loop"] = compiled_loop_kernels
    return _state["loop"]


def active_module(name: str):
    """The compiled module `name` of this package (``compiled_taylor``, ``compiled_moment_sums``)
    if the compiled path is on now (``active``: numba loaded through ``_load``, its cache folder
    set first), else None: the one way the layers above reach a compiled module."""
    if active() is None:
        return None
    return importlib.import_module(f"{__package__}.{name}")


def replay_module():
    """``compiled_replay`` (stretches of replayed events in one call), once the compiled path is on."""
    _load()
    from . import compiled_replay
    return compiled_replay


def van_loan(B: np.ndarray, scale: np.ndarray, z0: np.ndarray, T: float):
    """``propagator._van_loan`` compiled, for d >= 2 states, or None on the numpy path."""
    module = active()
    if module is None:
        return None
    as_array = np.ascontiguousarray
    return module.van_loan(as_array(B, dtype=float), as_array(scale, dtype=float), as_array(z0, dtype=float),
                           float(T))


def core_sine_integral(B, d, omega, w0, wT, a, T):
    """``propagator._core_sine_integral``'s solves compiled, or None on the numpy path."""
    if active() is None:
        return None
    from . import compiled_window as module          # the complex solves (a quarter of the real 2n ones)
    c = np.ascontiguousarray
    return module.core_sine_integral(c(B, dtype=float), c(d, dtype=float), c(omega, dtype=float), c(w0, dtype=float),
                                     c(wT, dtype=float), c(a, dtype=complex), float(T))


_MOMENT_ARGS: "weakref.WeakKeyDictionary" = weakref.WeakKeyDictionary()   # restriction -> its fixed arguments


def moment_parts(p, z0: np.ndarray, T: float, cross: bool = True):
    """``propagator._moment_parts`` of a split without a core eigenbasis compiled (one call a
    piece: ``compiled_window.moment_parts``; `cross` False: without the core-sine block, an
    empty one), or None on the numpy path."""
    if active() is None:
        return None
    from . import compiled_window
    B, d, ci, si, YT, omega, U, F, piv = _moment_args(p, compiled_window)
    return compiled_window.moment_parts(B, d, ci, si, YT, omega, np.ascontiguousarray(z0, dtype=float), float(T),
                                        U, F, piv, bool(cross))


def _moment_args(p, compiled_window) -> tuple:
    """A restriction's fixed arguments of ``compiled_window.moment_parts`` (its balanced core,
    split and kept eliminations), kept while it lives."""
    args = _MOMENT_ARGS.get(p)
    if args is None:
        c = np.ascontiguousarray
        B, d = (c(a, dtype=float) for a in p.balanced)
        omega = c(p.omega, dtype=float)
        args = _MOMENT_ARGS[p] = (B, d, c(p.ci), c(p.si), c(p.Y.T, dtype=float), omega) + \
            tuple(compiled_window.sine_factors(B, omega))
    return args


def summed_core_sine(p, rhs: np.ndarray):
    """``mode_moments.summed_core_sine`` of a restriction (no core eigenbasis) from the kept
    eliminations compiled (``compiled_window.summed_core_sine``), or None on the numpy path."""
    if active() is None:
        return None
    from . import compiled_window
    args = _moment_args(p, compiled_window)
    return compiled_window.summed_core_sine(*args[6:], args[1], np.ascontiguousarray(rhs, dtype=complex))


_SAMPLE_ARGS: "weakref.WeakKeyDictionary" = weakref.WeakKeyDictionary()   # propagator -> its arguments, or ()


def sample(prop, z0: np.ndarray, dts: np.ndarray, rho: float) -> np.ndarray | None:
    """``trajectory._sample`` (columns z(dts)) compiled for a split propagator with a core
    eigenbasis (``compiled_window.split_samples``), or None: the numpy path, another
    propagator, or a segment whose split form may cancel by more than rho
    (``unsplit_pieces.MOMENT_RHO``), which the numpy path may redo unsplit."""
    if active() is None:
        return None
    args = _sample_args(getattr(prop, "propagator", prop))
    if not args:
        return None
    from . import compiled_window
    ok, Z = compiled_window.split_samples(np.ascontiguousarray(z0, dtype=float), np.ascontiguousarray(dts, dtype=float),
                                          *args, float(rho))
    return Z if ok else None


def _sample_args(p) -> tuple:
    """A split propagator's fixed arguments of ``compiled_window.split_samples`` (its split and
    core eigenbasis), or () where it has none; kept while it lives."""
    args = _SAMPLE_ARGS.get(p)
    if args is None:
        basis = p.eigenbasis if p.split and p.ci.size else None
        c = np.ascontiguousarray
        args = _SAMPLE_ARGS[p] = () if basis is None else \
            (c(p.ci), c(p.si), c(p.Y, dtype=float), c(p.balanced[1], dtype=float), c(basis[0], dtype=complex),
             c(basis[1], dtype=complex), c(basis[2], dtype=complex), c(p.omega, dtype=float))
    return args


_STORE_ROWS: "weakref.WeakKeyDictionary" = weakref.WeakKeyDictionary()   # propagator -> (rows, their parts over u, Y^T)


def store_sample(prop, rows: np.ndarray, z0: np.ndarray, dts: np.ndarray, rho: float) -> np.ndarray | None:
    """rows @ ``trajectory._sample`` (rows over z, fixed per mode: its ``store_rows``) compiled
    from the core's free response and the rotated sines alone (``compiled_window.store_samples``),
    or None where ``sample`` is None (the numpy path, another propagator, a cancelling segment)."""
    if active() is None:
        return None
    p = getattr(prop, "propagator", prop)
    args = _sample_args(p)
    if not args:
        return None
    kept = _STORE_ROWS.get(p)
    if kept is None or kept[0] is not rows:              # the rows' parts over u = [w; xi], once per mode
        c = np.ascontiguousarray
        core = rows[:, p.ci]
        kept = _STORE_ROWS[p] = (rows, c(core, dtype=float), c(core @ p.Y + rows[:, p.si], dtype=float),
                                 c(p.Y.T, dtype=float))
    from . import compiled_window
    ci, si, _, d, lam, V, Vinv, omega = args
    ok, values = compiled_window.store_samples(np.ascontiguousarray(z0, dtype=float),
                                               np.ascontiguousarray(dts, dtype=float), ci, si, kept[3], d, lam, V,
                                               Vinv, omega, float(rho), kept[1], kept[2])
    return values if ok else None


def sine_integrals(sums: list, divisors: tuple, ends: tuple | None = None, big: tuple | None = None,
                   parts: list | None = None) -> bool:
    """The upper-triangle sine integrals' products with the divisors (``sine_products.
    upper_integrals``) compiled, False on the numpy path: `sums` ((plus, minus) pairs) scaled
    in place; with `ends` (last, first) the window's: `sums` filled from the small modes' real
    `parts` (``sine_products.real_upper_parts``) and scaled, and the busiest mode's telescoped
    from the ends into `big` (``compiled_window.telescoped_integrals``). divisors: the
    divisors' imaginary parts (over_plus, over_minus), Fortran order."""
    if active() is None:
        return False
    from . import compiled_window
    if ends is None:
        for pair in sums:
            compiled_window.scale_upper(pair[0], pair[1], *divisors)
        return True
    compiled_window.telescoped_integrals(ends[0], ends[1], tuple(p[0] for p in parts), tuple(p[1] for p in parts),
                                         tuple(p[2] for p in parts), tuple(s[0] for s in sums),
                                         tuple(s[1] for s in sums), *divisors, *big)
    return True


def block_pairs(left: np.ndarray, right: np.ndarray, n_core: int, core: np.ndarray, cross: np.ndarray):
    """``moment_blocks.block_pairs`` of the core and core-sine blocks compiled, or None on the
    numpy path."""
    if active() is None:
        return None
    from . import compiled_window
    c = np.ascontiguousarray
    return compiled_window.block_pairs(c(left, dtype=float), c(right, dtype=float), int(n_core), c(core, dtype=float),
                                       c(cross, dtype=float))


def numba_available() -> bool:
    """numba importable (without importing it)."""
    return importlib.util.find_spec("numba") is not None


def cache_dir() -> Path:
    """Where numba keeps the compiled kernels: NUMBA_CACHE_DIR, else the user's cache folder."""
    set_dir = os.environ.get("NUMBA_CACHE_DIR")
    if set_dir:
        return Path(set_dir)
    base = os.environ.get("XDG_CACHE_HOME") or str(Path.home() / ".cache")
    return Path(base) / "regshock_net" / "numba"


def _load():
    module = _state["compiled"]
    if module is None:
        if not numba_available():
            raise SimulationError("REGSHOCK_KERNELS=numba but numba is not installed: "
                                  "pip install 'regshock_net[fast]', or set REGSHOCK_KERNELS=numpy")
        folder = cache_dir()
        folder.mkdir(parents=True, exist_ok=True)
        os.environ.setdefault("NUMBA_CACHE_DIR", str(folder))
        from . import compiled_kernels as module
        _state["compiled"] = module
    return module


TRIG_SLOTS = 8              # steps a mode's compiled walk keeps its cos/sin tables for (``compiled_walk._rotation``)


class ModeWalk:
    """A mode's exact walk (``event_location._ExactWalk``) as one compiled call per event
    (``compiled_walk.next_event``): its guards' rows over the split propagator's coordinates
    (the core's free response and the sine states), over its modal form (the core's eigenbasis
    plus one e^(j w tau) per split sine, for the Newton refinement) and over the state (the
    exact curve of a guard on its boundary, the polish), the zero tolerance's sizes, and the
    bounds of ``guard_bounds.SplitBounds``. Built for the exact walk only, the one that walks
    many chunks an event (a many-sine road, a network of many states); the modal walk of a few
    guard states (the torque rig: one chunk an event) has its own (``compiled_loop_kernels``), and a Jordan block
    (no eigenbasis) keeps the numpy walk."""

    def __init__(self, aug, kern, bounds, chunk: int):
        prop, c = aug.propagator, np.ascontiguousarray
        lam, Vc, Vinv = prop.eigenbasis
        d, ci, si, K = prop.balanced[1], prop.ci, prop.si, prop.omega.size
        V = np.zeros((prop.dim, lam.size + K), dtype=complex)       # z(tau) = Re(V (c e^(lam tau)))
        V[ci, :lam.size] = d[:, None] * Vc
        if K:
            V[ci, lam.size:] = prop.Y[:, 0::2] + 1j * prop.Y[:, 1::2]
            V[si[0::2], lam.size + np.arange(K)] = 1.0
            V[si[1::2], lam.size + np.arange(K)] = 1j
        both_c = kern.both[:, ci]
        Q = both_c @ prop.Y + kern.both[:, si]                    # the rows over the sine states
        eig = aug.eigenvalues
        slots = TRIG_SLOTS + 1                      # the walk's kept cos/sin and core exponentials per step
        trig = (np.full(slots, np.nan), np.zeros((slots, K)), np.zeros((slots, K)),
                np.zeros((slots, int(chunk) + 1, lam.size), dtype=complex), np.ones(1, dtype=np.int64))
        self.args = (int(chunk), c(kern.both), tuple(map(float, aug.grid_ladder)),
                     (c(np.abs(eig)), c(eig.real)), c(both_c), (c(Q[:, 0::2]), c(Q[:, 1::2])),
                     _twins(Q), (c(prop.Y[:, 0::2]), c(prop.Y[:, 1::2])),
                     c(kern.size),
                     (c(bounds.modal[0]), c(bounds.q_norm)),
                     (c(ci), c(si), c(prop.Y), c(Vc), c(Vinv), c(lam), c(d), c(prop.omega, dtype=float)),
                     (c(kern.rows @ V), c(np.concatenate([lam, 1j * prop.omega]))), c(kern.rows), trig)

    @classmethod
    def build(cls, aug, kern, chunk: int) -> "ModeWalk | None":
        """For an exact walk (no guard curves) of a core with a trusted eigenbasis, else None."""
        prop = aug.propagator
        if kern.curves is not None or not prop.ci.size or prop.eigenbasis is None:
            return None
        from .guard_bounds import SplitBounds
        if not isinstance(kern.bounds, SplitBounds):
            kern.bounds = SplitBounds(prop, kern.G)
        return cls(aug, kern, kern.bounds, chunk)

    def next_event(self, module, z: np.ndarray, t0: float, span: float) -> tuple[float, np.ndarray] | None:
        """(t_event, z_event) of the first crossing in (t0, t0 + span] from z at t0, or None."""
        found, tau, z_hit = module.next_event(np.ascontiguousarray(z, dtype=float), float(t0), float(span),
                                              *self.args)
        return (t0 + tau, z_hit) if found else None


def _twins(rows: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(the earlier row each row equals, or is the exact negative of, else -1; +1 or -1), for
    ``compiled_walk._row_values``: over the sine states, the two slips of an overrunning clutch
    are one row's two signs."""
    at, sign = np.full(rows.shape[0], -1, dtype=np.int64), np.ones(rows.shape[0])
    for i in range(rows.shape[0]):
        for j in range(i):
            if at[j] < 0 and (np.array_equal(rows[i], rows[j]) or np.array_equal(rows[i], -rows[j])):
                at[i], sign[i] = j, 1.0 if np.array_equal(rows[i], rows[j]) else -1.0
                break
    return at, sign


def compiled_walk(locator, key, aug, kern, chunk: int) -> ModeWalk | None:
    """The compiled walk of this mode, or None (the numpy path, the modal walk, or no
    eigenbasis); kept per mode in the locator's `compiled` store. An exact walk's event counts
    towards `auto` here (a modal walk's counts in the compiled loop, ``compiled_loop.Stepper``)."""
    if kern.curves is not None or compiled() is None:
        return None
    store = locator.compiled
    if key not in store:
        store[key] = ModeWalk.build(aug, kern, chunk)
    return store[key]


def walk_module():
    """``compiled_walk`` (numba), once the compiled kernels are loaded (``_load``)."""
    _load()
    from . import compiled_walk as module
    return module
