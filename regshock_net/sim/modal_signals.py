"""Peaks and power integrals of outputs y = row . z on pieces of one propagator, compiled
(``compiled_taylor``) where the compiled path is on and the propagator has the modal form the
kernels need (a core with a trusted eigenbasis, sines split off or none); None otherwise, and
the caller's numpy reference runs. The caller takes the compiled module from
``kernels.active_module("compiled_taylor")`` (numba is imported only through ``kernels``).
"""
from __future__ import annotations

import weakref

import numpy as np


_ROWS: "weakref.WeakKeyDictionary" = weakref.WeakKeyDictionary()   # propagator -> {rows' bytes: arguments}


def has_modal_form(prop) -> bool:
    """The propagator's core has a trusted eigenbasis (``Propagator.steps`` propagates it so)."""
    return prop.ci.size > 0 and prop.eigenbasis is not None


def _arguments(prop, rows: np.ndarray) -> tuple:
    """The kernels' fixed arguments for `rows` (m, dim) on `prop`, kept per propagator: the
    split (ci, si, Y), the core's eigenbasis (V^-1, balancing d, lam), the sines' omega, and the
    rows' modal weights (row_c D V over the core's modes, row_c Y + row_s over the sine pairs)."""
    store = _ROWS.setdefault(prop, {})
    key = rows.tobytes()
    args = store.get(key)
    if args is None:
        c = np.ascontiguousarray
        lam, V, Vinv = prop.eigenbasis
        d = prop.balanced[1]
        rc, rs = rows[:, prop.ci], rows[:, prop.si]
        RV = (rc * d[None, :]) @ V
        Bs = rc @ prop.Y + rs
        args = store[key] = (c(prop.ci, dtype=np.int64), c(prop.si, dtype=np.int64), c(prop.Y, dtype=float),
                             c(Vinv, dtype=complex), c(d, dtype=float), c(lam, dtype=complex),
                             c(prop.omega, dtype=float), c(RV, dtype=complex), c(Bs, dtype=float))
    return args


def peaks(module, prop, rows: np.ndarray, starts: np.ndarray, t0s: np.ndarray, Ts: np.ndarray, ns: np.ndarray,
          offsets: np.ndarray, best: np.ndarray, at: np.ndarray, order: int, rounds: int) -> None:
    """Raise best[j] (max |y_j - offsets[j]| so far) and at[j] [s] over the pieces starting at
    starts[q] (t0s[q], Ts[q] [s] long, ns[q] Taylor intervals), y_j = rows[j] . z."""
    c = np.ascontiguousarray
    module.peaks(c(starts, dtype=float), c(t0s, dtype=float), c(Ts, dtype=float), c(ns, dtype=np.int64),
                 *_arguments(prop, rows), c(offsets, dtype=float), best, at, int(order), int(rounds))


def power_integrals(module, prop, rows: np.ndarray, starts: np.ndarray, Ts: np.ndarray, ns: np.ndarray,
                    nodes: np.ndarray, weights: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(int y_j^2 dt, int y_j^4 dt) over the pieces (as ``peaks``) by the quadrature rule
    (`nodes` in [0, 1], `weights` summing to 1) on each of a piece's ns[q] intervals."""
    c = np.ascontiguousarray
    return module.power_integrals(c(starts, dtype=float), c(Ts, dtype=float), c(ns, dtype=np.int64),
                                  *_arguments(prop, rows), c(nodes, dtype=float), c(weights, dtype=float))
