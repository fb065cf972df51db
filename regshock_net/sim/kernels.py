"""Which implementation runs the event loop's hot kernels: the numpy reference or the numba
compiled ones (``compiled_kernels``, the optional extra ``regshock_net[fast]``).

The environment variable REGSHOCK_KERNELS chooses:

- ``numpy``: the reference path only; numba is never imported.
- ``numba``: the compiled kernels from the first event (a SimulationError if numba is absent).
- ``auto`` (the default): the compiled kernels once this process has located AUTO_EVENTS
  events on exact walks (modes whose guards see many states: a car on a many-sine road, where
  the compiled walk pays), if numba is installed. A short run (``regshock check``, a single
  short ``simulate``) never gets there and never imports numba (its import costs about 0.8 s,
  loading the cached compiled code about 0.3 s more); a long run, a sweep worker or a fit
  gets there within its first points and runs the rest compiled. The clutch rigs' modal walk
  never counts: compiled, it gains about 5 %, less than the import costs.

``use(name)`` sets the choice in the process (tests, benchmarks). The compiled code is cached
on disk (numba's ``cache=True``) in NUMBA_CACHE_DIR, which is set, when unset, to the user's
cache folder: $XDG_CACHE_HOME/regshock_net/numba (~/.cache/regshock_net/numba), writable even
where the package is installed read-only. The first run compiles (about 15 s of CPU) and writes it.
"""
from __future__ import annotations

import importlib.util
import os
from pathlib import Path

import numpy as np

from ..core.errors import SimulationError

CHOICES = ("numpy", "numba", "auto")
AUTO_EVENTS = 2000          # events located in this process before `auto` turns the compiled path on

_state = {"choice": None, "events": 0, "compiled": None}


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
    module = active()
    if module is None:
        return None
    c = np.ascontiguousarray
    return module.core_sine_integral(c(B, dtype=float), c(d, dtype=float), c(omega, dtype=float), c(w0, dtype=float),
                                     c(wT, dtype=float), c(a, dtype=complex), float(T))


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


class ModalGuards:
    """A mode's guards and slopes as exponential polynomials over modal coordinates, for the
    compiled walk: z(tau) = Re(V (c e^(lam tau))), rows GV = both @ V, from the split
    propagator's core eigenbasis plus one e^(j w tau) per sine (a sine block (s, c) is
    Re(a e^(j w t)), Re(j a e^(j w t)) with a = s - j c). Built for the exact walk only, the one
    that walks many chunks an event (a many-sine road, a network of many states); the modal
    walk of a few guard states (the torque rig: one chunk an event) gains nothing from it, and
    a Jordan block (no eigenbasis) keeps the numpy walk."""

    def __init__(self, GV: np.ndarray, rows: np.ndarray, lam: np.ndarray, coordinates, aug, chunk: int):
        self.GV, self.lam, self.coordinates, self.chunk = GV, lam, coordinates, chunk
        self.rows = rows                           # (guards, 3, modes): g, g', g'' on the modes
        eig = aug.eigenvalues
        self.fastest, self.min_real = aug.grid_ladder
        self.lam_abs, self.lam_real = np.abs(eig), np.ascontiguousarray(eig.real)

    @classmethod
    def build(cls, aug, kern, walker) -> "ModalGuards | None":
        """From the split propagator of an exact walk, or None: the modal walk (``guard_curves``)
        or a core without a trusted eigenbasis."""
        if getattr(walker, "cv", None) is not None:
            return None     # the guards' own modal form is a few states: numpy walks it in one chunk
        prop = aug.propagator
        basis = prop.eigenbasis if prop.ci.size else None
        if basis is None:
            return None
        lam, Vc, Vinv = basis
        d = prop.balanced[1]
        ci, si = prop.ci, prop.si
        K = prop.omega.size
        V = np.zeros((prop.dim, lam.size + K), dtype=complex)
        V[ci, :lam.size] = d[:, None] * Vc
        if K:
            V[ci, lam.size:] = prop.Y[:, 0::2] + 1j * prop.Y[:, 1::2]
            V[si[0::2], lam.size + np.arange(K)] = 1.0
            V[si[1::2], lam.size + np.arange(K)] = 1j

        def coordinates(z: np.ndarray) -> np.ndarray:
            xi = z[si]
            w = z[ci] - prop.Y @ xi
            return np.concatenate([Vinv @ (w / d), xi[0::2] - 1j * xi[1::2]])
        return cls(np.ascontiguousarray(kern.both @ V), np.ascontiguousarray(kern.rows @ V),
                   np.concatenate([lam, 1j * prop.omega]), coordinates, aug, walker.chunk)

    def skip(self, module, c: np.ndarray, tau_k: float, span: float, dk: np.ndarray,
             peak: np.ndarray) -> tuple[float, np.ndarray]:
        """(start of the first chunk that is not quiet, or span; running maxima): ``quiet_walk``."""
        return module.quiet_walk(self.GV, self.lam, c, tau_k, span, self.chunk, self.fastest,
                                 self.min_real, self.lam_abs, self.lam_real, dk, peak)


    def walk_data(self, aug, kern) -> tuple:
        """The mode's arrays for ``compiled_walk.walk`` (built on the first walk, once the
        walk's ``guard_bounds.SplitBounds`` exist): the guard rows over the core's free
        response and the sine states, the zero tolerance's sizes, the bounds' magnitudes, and
        the propagator's split and eigenbasis for the exact curve."""
        if getattr(self, "_walk_data", None) is None:
            prop, c = aug.propagator, np.ascontiguousarray
            ci, si = prop.ci, prop.si
            both_c = kern.both[:, ci]
            lam, Vc, Vinv = prop.eigenbasis
            self._walk_data = (c(both_c), c(both_c @ prop.Y + kern.both[:, si]), c(kern.size),
                               (c(kern.bounds.modal[0]), c(kern.bounds.q_norm)),
                               (c(ci), c(si), c(prop.Y), c(Vc), c(Vinv), c(lam), c(prop.balanced[1]),
                                c(prop.omega, dtype=float)), c(kern.rows))
        return self._walk_data


class CompiledWalk:
    """The compiled pieces of one walk along a mode from one state: the whole ``walk`` (the
    exact walk of a split propagator: ``compiled_walk``), ``skip`` over quiet chunks and the
    guards' ``curve`` for the Newton refinement."""

    def __init__(self, module, modal: ModalGuards, c: np.ndarray):
        self.module, self.modal, self.c = module, modal, c

    def walk(self, aug, kern, z: np.ndarray, gk, dk, ek, span: float, t0: float, chunk: int, h_guard: float,
             growth: float) -> tuple[float, int] | None:
        """(tau from the walk's start, guard) of the first crossing in (0, span], or None:
        ``compiled_walk.walk`` from the state z and its start values gk, dk, ek."""
        from . import compiled_walk
        both_c, Q, size, bound_data, split, rows = self.modal.walk_data(aug, kern)
        ci, si, Y = split[0], split[1], split[2]
        z = np.ascontiguousarray(z, dtype=float)
        w0 = z[ci] - Y @ z[si]
        modal = (self.modal.rows, self.modal.lam, self.c)
        cv = (modal, (z, *split, w0), rows)
        found, tau, row = compiled_walk.walk(
            np.ascontiguousarray(gk, dtype=float), np.ascontiguousarray(dk, dtype=float),
            np.ascontiguousarray(ek, dtype=float), float(span), float(t0), int(chunk), float(h_guard),
            float(growth), (self.modal.fastest, self.modal.min_real), (self.modal.lam_abs, self.modal.lam_real),
            both_c, Q, size, bound_data, cv)
        return (float(tau), int(row)) if found else None

    def skip(self, tau_k: float, span: float, dk: np.ndarray, peak: np.ndarray) -> tuple[float, np.ndarray]:
        return self.modal.skip(self.module, self.c, tau_k, span, dk, peak)

    def curve(self, i: int):
        """tau -> (g, g', g'') of guard i [per s^k]."""
        rows, lam, c, at = self.modal.rows[i], self.modal.lam, self.c, self.module.modal_curve
        return lambda tau: at(rows, lam, c, float(tau))


def compiled_walk(locator, key, aug, kern, walker, z) -> CompiledWalk | None:
    """The compiled pieces for this mode and start state z, or None (the numpy path, or no
    modal form); the mode's modal rows are kept in the locator's `compiled` store. Only the
    exact walk counts towards `auto` (the modal walk gains nothing: ``ModalGuards``)."""
    if getattr(walker, "cv", None) is not None:
        return None
    module = compiled()
    if module is None:
        return None
    store = locator.compiled
    entry = (key, walker.__class__)
    if entry not in store:
        store[entry] = ModalGuards.build(aug, kern, walker)
    modal = store[entry]
    if modal is None:
        return None
    return CompiledWalk(module, modal, np.ascontiguousarray(modal.coordinates(z), dtype=complex))
