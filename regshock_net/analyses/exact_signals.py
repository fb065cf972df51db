"""Exact scalar signals on a run's trajectory, for window metrics beyond the mean square.

A signal is y(t) = row . z(t) on pieces of segments, where dz/dt = M z holds exactly. Its mean
and mean square over the window are exact (Van Loan, ``Propagator.second_moment``). Its peak
and its fourth-power integral use the Taylor series of row . expm(M tau) z_k on intervals with
|B|_1 h <= 2 (B the balanced M, z_k exact at every interval start, 30 terms: the truncation
2^31 / 31! is far below rounding, and no term exceeds e^2 times the signal's scale): the peak is
the largest |y| over the interval ends and the zeros of the derivative (bisection on the
series), the integral is 12-point Gauss-Legendre on each interval (the signal is smooth inside
a segment; y^4 varies at most 8 radians over an interval, where the rule's error is ~1e-17).
On the compiled path the pieces of a propagator with a core eigenbasis run in one compiled call
per mode instead (``sim.modal_signals``, ``sim.compiled_taylor``): the same intervals and rule
for the peaks, in the propagator's modal form; the quadrature on intervals of rho h <= 2, rho
the modes' largest rate (at most |B|_1), which is what the argument above needs.
"""
from __future__ import annotations

import math
import weakref
from dataclasses import dataclass
from typing import Callable, Iterator

import numpy as np

from ..core.errors import AnalysisError
from ..sim import kernels, modal_signals
from ..sim.propagator import Propagator
from .results import Result
from . import filter_sweep
from .signal_moments import product_integrals

STEP_NORM = 2.0             # |B|_1 h of the Taylor intervals (B: the balanced mode matrix)
TAYLOR_ORDER = 30
GAUSS_X, GAUSS_W = np.polynomial.legendre.leggauss(12)
MAX_INTERVALS = 2_000_000   # per segment piece: beyond, the mode is too stiff for this window
CHUNK = 2048                # intervals expanded at a time (memory: CHUNK x state size)
BISECTIONS = 56             # locate a derivative's zero to 2^-56 of an interval


@dataclass
class Piece:
    """[t0, t0 + T] inside one segment: dz/dt = M z from z, propagated by `prop`."""
    t0: float
    T: float
    z: np.ndarray
    M: np.ndarray
    prop: Propagator
    _P: np.ndarray | None = None

    @property
    def P(self) -> np.ndarray:
        """Exact int z z^T dt over the piece."""
        if self._P is None:
            self._P = self.prop.second_moment(self.z, self.T)[0]
        return self._P

    def expansions(self, row: np.ndarray) -> Iterator[tuple[float, int, np.ndarray, bool]]:
        """Chunks (h, k0, C, last): on the intervals k0 + i of length h,
        y(t0 + (k0 + i) h + tau) = sum_j C[j, i] tau^j, the Taylor series of row . expm(M tau) z_k
        with z_k exact; `last` marks the chunk that ends the piece. With rows (m, dim), C is
        (m, TAYLOR_ORDER + 1, intervals): several signals on one propagation."""
        taylor = _taylor(self.prop, self.M)
        d = taylor.d
        n = self.intervals()
        h = self.T / n
        rows = taylor.rows(row) if row.ndim == 1 else np.stack([taylor.rows(r) for r in row])
        z = self.z
        for k0 in range(0, n, CHUNK):
            m = min(CHUNK, n - k0)
            Z = np.vstack([z, self.prop.steps(h, m, z)])      # starts of m intervals, and the next
            z = Z[-1]
            yield h, k0, rows @ (Z[:-1] / d).T, k0 + m == n

    def intervals(self) -> int:
        """The number of Taylor intervals (|B|_1 h <= STEP_NORM); AnalysisError beyond MAX_INTERVALS."""
        norm = _taylor(self.prop, self.M).norm
        n = max(1, math.ceil(self.T * norm / STEP_NORM))
        if n > MAX_INTERVALS:
            raise AnalysisError(_too_many(self.t0, self.T, n, norm))
        return n


def _too_many(t0: float, T: float, n: int, rate: float) -> str:
    return (f"peak / VDV over [{t0:g}, {t0 + T:g}] s would need {n:.3g} expansion intervals (the mode's fastest "
            f"rate is {rate:.3g} 1/s); shorten the averaging window")


class _Taylor:
    """A mode's balanced matrix B = D^-1 M D (D = diag(d)), its 1-norm, and the rows
    row M^j / j! (j <= TAYLOR_ORDER, balanced) of each row asked for, kept per propagator."""

    def __init__(self, M: np.ndarray):
        from scipy.linalg import matrix_balance
        self.B, (self.d, _) = matrix_balance(M, permute=False, separate=True)
        self.norm = float(np.linalg.norm(self.B, 1))
        self._rows: dict[bytes, np.ndarray] = {}

    def rows(self, row: np.ndarray) -> np.ndarray:
        key = row.tobytes()
        if key not in self._rows:
            rows = np.empty((TAYLOR_ORDER + 1, row.size))
            r = row * self.d
            for j in range(TAYLOR_ORDER + 1):
                rows[j] = r / math.factorial(j)
                r = r @ self.B
            self._rows[key] = rows
        return self._rows[key]


_TAYLOR: "weakref.WeakKeyDictionary[Propagator, _Taylor]" = weakref.WeakKeyDictionary()


def _taylor(prop: Propagator, M: np.ndarray) -> _Taylor:
    """The propagator's _Taylor (made on first use, dropped with the propagator). A propagator
    is shared by the Models whose mode matrix is the same to the bit (``AugmentedMode.propagator``),
    so M may be another Model's equal copy of prop.M: that one is kept too."""
    if prop.M is not M and not np.array_equal(prop.M, M):
        return _Taylor(M)
    if prop not in _TAYLOR:
        _TAYLOR[prop] = _Taylor(M)
    return _TAYLOR[prop]


def poly_values(C: np.ndarray, tau) -> np.ndarray:
    """sum_j C[j] tau^j per column (tau a scalar or one per column): the powers of tau at
    once (TAYLOR_ORDER + 1 terms, each at most e^2 times the signal's scale, so the order of
    the sum moves only the last bits)."""
    powers = np.power.outer(np.asarray(tau, dtype=float), np.arange(C.shape[0]))     # (..., J)
    if powers.ndim == 1:
        return powers @ C
    return np.einsum("ij,ji->i", powers, C)


Signal = list[tuple[Piece, np.ndarray]]         # (piece, row over its z)


def has_nan(sig: Signal) -> bool:
    """Whether some piece's row has a NaN (a node floating in its mode); each row object once
    (the pieces of a mode share theirs)."""
    rows = {id(row): row for _, row in sig}
    return any(np.any(np.isnan(row)) for row in rows.values())


def mean(sig: Signal, one: Callable[[Piece], np.ndarray]) -> float:
    """Exact window mean; `one(piece)` is the row giving the constant 1
    (``signal_moments.product_integrals``: the states the rows need, sine products per mode)."""
    total = sum(p.T for p, _ in sig)
    return product_integrals(sig, one) / total


def mean_square(sig: Signal, shared: dict | None = None) -> float:
    """Exact window mean square (``signal_moments.product_integrals``; `shared` as there)."""
    total = sum(p.T for p, _ in sig)
    return product_integrals(sig, shared=shared) / total


def mean_squares(sigs: list[Signal], shared: dict | None = None) -> list[float]:
    """``mean_square`` of several signals on the same pieces, on one moment of each piece."""
    if not sigs:
        return []
    total = sum(p.T for p, _ in sigs[0])
    stacks: dict[tuple, np.ndarray] = {}            # one stacked row per mode (its pieces share their rows)
    stacked = []
    for i, (p, _) in enumerate(sigs[0]):
        rows = [sig[i][1] for sig in sigs]
        key = tuple(map(id, rows))
        if key not in stacks:
            stacks[key] = np.array(rows)
        stacked.append((p, stacks[key]))
    return (np.asarray(product_integrals(stacked, shared=shared)) / total).tolist() if stacked else \
        [math.nan] * len(sigs)


def peak(sig: Signal, offset: float = 0.0) -> tuple[float, float]:
    """(max |y - offset|, its time) over the signal's pieces: the interval ends and every zero
    of the derivative, located on the Taylor expansion (``_bracketed_zeros``)."""
    return peaks([sig], [offset])[0]


def peaks(sigs: list[Signal], offsets: list[float] | None = None) -> list[tuple[float, float]]:
    """``peak`` of several signals on the same pieces (one propagation of each piece for all)."""
    offsets = [0.0] * len(sigs) if offsets is None else offsets
    best = [(-1.0, math.nan)] * len(sigs)
    pieces = list(enumerate(sigs[0])) if sigs else []
    module = kernels.active_module("compiled_taylor") if pieces else None
    if module is not None:                          # the compiled path: the pieces of modal form there
        best, pieces = _compiled_peaks(module, sigs, offsets)
    for i, (p, _) in pieces:
        rows = np.array([sig[i][1] for sig in sigs])
        for h, k0, C, last in p.expansions(rows):
            for j, offset in enumerate(offsets):
                top, at = _chunk_peak(C[j], offset, h, p.t0, k0, last, best[j][0])
                if top > best[j][0]:
                    best[j] = (top, at)
    return [(max(top, 0.0), at) for top, at in best]


def _modal_groups(sigs: list[Signal]) -> tuple[list[tuple[Propagator, np.ndarray, list[int]]], list[int]]:
    """The pieces of several signals grouped by (propagator, rows) where the propagator has
    the compiled kernels' modal form (``modal_signals``) and the piece's M is its M, and the
    indices of the others. Pieces share their mode's arrays, so each is judged once."""
    groups: dict[tuple, tuple[Propagator, np.ndarray, list[int]] | None] = {}
    rest = []
    for i, (p, _) in enumerate(sigs[0]):
        key = (id(p.prop), id(p.M)) + tuple(id(sig[i][1]) for sig in sigs)
        if key not in groups:
            same = p.M is p.prop.M or np.array_equal(p.M, p.prop.M)
            groups[key] = (p.prop, np.array([sig[i][1] for sig in sigs]), []) \
                if same and modal_signals.has_modal_form(p.prop) else None
        if groups[key] is None:
            rest.append(i)
        else:
            groups[key][2].append(i)
    return [g for g in groups.values() if g is not None], rest


def _group_pieces(sig: Signal, members: list[int], spectral: bool = False
                  ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """(starts, t0s, Ts, intervals) of the pieces `members` of a signal, all of one propagator:
    the Taylor intervals of ``Piece.intervals`` (|B|_1 h <= STEP_NORM), or with `spectral`
    those of rho h <= STEP_NORM, rho the largest |eigenvalue| (at most |B|_1: the quadrature's
    argument needs the modes' rates, ``power_integrals``)."""
    pieces = [sig[i][0] for i in members]
    prop = pieces[0].prop
    rate = float(np.max(np.abs(prop.eigenvalues))) if spectral else _taylor(prop, pieces[0].M).norm
    Ts = np.array([p.T for p in pieces])
    ns = np.maximum(1, np.ceil(Ts * rate / STEP_NORM)).astype(np.int64)
    if ns.max() > MAX_INTERVALS:
        p = pieces[int(np.argmax(ns))]
        raise AnalysisError(_too_many(p.t0, p.T, int(ns.max()), rate))
    return np.array([p.z for p in pieces]), np.array([p.t0 for p in pieces]), Ts, ns


def _compiled_peaks(module, sigs: list[Signal], offsets: list[float]) -> tuple[list[tuple[float, float]], list]:
    """``peaks`` over the pieces of modal form, compiled (``modal_signals.peaks``): (the peaks
    so far, the (index, (piece, row)) of the pieces left to the numpy search)."""
    groups, rest = _modal_groups(sigs)
    top, at = np.full(len(sigs), -1.0), np.full(len(sigs), math.nan)
    for prop, rows, members in groups:
        starts, t0s, Ts, ns = _group_pieces(sigs[0], members)
        modal_signals.peaks(module, prop, rows, starts, t0s, Ts, ns, np.asarray(offsets, dtype=float), top, at,
                            TAYLOR_ORDER, BISECTIONS)
    return list(zip(top.tolist(), at.tolist())), [(i, sigs[0][i]) for i in rest]


def _chunk_peak(C: np.ndarray, offset: float, h: float, t0: float, k0: int, last: bool,
                floor: float = -1.0) -> tuple[float, float]:
    """(max |y - offset|, its time) over the intervals k0, k0 + 1, ... (from t0) of one chunk of
    Taylor series, where that maximum exceeds `floor` (the peak found so far): an interval whose
    bound sum_j |C_j| h^j on |y - offset| is at most the floor or the chunk's largest end cannot
    hold a larger value, so its derivative's zero is not searched."""
    C = C.copy()
    C[0] -= offset
    dC = C[1:] * np.arange(1, C.shape[0])[:, None]
    ends = np.concatenate([C[0], [poly_values(C[:, -1:], h)[0]]]) if last else C[0]
    times = t0 + h * (k0 + np.arange(ends.size))
    d0, d1 = dC[0], poly_values(dC, h)
    bound = poly_values(np.abs(C), h)
    k = np.nonzero((d0 * d1 < 0) & (bound > max(floor, float(np.max(np.abs(ends))))))[0]
    tau = _bracketed_zeros(dC[:, k], d0[k], h) if k.size else np.zeros(0)
    vals = np.concatenate([ends, poly_values(C[:, k], tau)])
    times = np.concatenate([times, t0 + (k0 + k) * h + tau])
    i = int(np.argmax(np.abs(vals)))
    return float(abs(vals[i])), float(times[i])


def _bracketed_zeros(dC: np.ndarray, d0: np.ndarray, h: float) -> np.ndarray:
    """Per column, the zero tau in (0, h) of sum_j dC[j] tau^j, whose value d0 at 0 and value
    at h differ in sign: Newton steps kept inside the shrinking bracket, bisection where a
    step would leave it, until the value is within its rounding or the step below 2^-50 h
    (a few roundings of tau); at most BISECTIONS rounds, as plain bisection takes."""
    lo, hi = np.zeros(d0.size), np.full(d0.size, h)
    d1 = poly_values(dC, h)
    tau = np.clip(h * d0 / (d0 - d1), 0.25 * h, 0.75 * h)           # the chord's zero, kept inside
    J = dC.shape[0]
    ddC = np.zeros_like(dC)
    ddC[:-1] = dC[1:] * np.arange(1, J)[:, None]
    stacked = np.stack([dC, ddC, np.abs(dC)])                       # (3, J, columns)
    tol = h * 2.0 ** -50
    done = np.zeros(d0.size, dtype=bool)
    for _ in range(BISECTIONS):
        powers = np.power.outer(tau, np.arange(J))                  # (columns, J), once for the three
        f, g, scale = np.einsum("ij,kji->ki", powers, stacked)
        noise = 64 * np.finfo(float).eps * scale                    # rounding of f at tau
        right = f * d0 > 0                          # the zero lies beyond tau
        lo, hi = np.where(right, tau, lo), np.where(right, hi, tau)
        with np.errstate(divide="ignore", invalid="ignore"):
            newton = tau - f / g
        inside = np.isfinite(newton) & (newton > lo) & (newton < hi)
        step = np.where(inside, newton, 0.5 * (lo + hi))
        done |= (np.abs(f) <= noise) | (np.abs(step - tau) <= tol)
        tau = np.where(done, tau, step)
        if np.all(done):
            break
    return tau


def power_integrals(sig: Signal) -> tuple[float, float]:
    """(int y^2 dt, int y^4 dt) by Gauss-Legendre quadrature on the Taylor intervals."""
    i2 = i4 = 0.0
    module = kernels.active_module("compiled_taylor") if sig else None
    if module is not None:                          # the compiled path: the pieces of modal form there
        groups, rest = _modal_groups([sig])
        for prop, rows, members in groups:
            starts, _, Ts, ns = _group_pieces(sig, members, spectral=True)
            q2, q4 = modal_signals.power_integrals(module, prop, rows, starts, Ts, ns, 0.5 * (GAUSS_X + 1.0),
                                                   0.5 * GAUSS_W)
            i2, i4 = i2 + float(q2[0]), i4 + float(q4[0])
        sig = [sig[i] for i in rest]
    for p, row in sig:
        for h, _, C, _ in p.expansions(row):
            Y = np.power.outer(0.5 * h * (GAUSS_X + 1.0), np.arange(C.shape[0])) @ C      # (nodes, intervals)
            Y2 = Y * Y
            i2 += 0.5 * h * float(GAUSS_W @ np.sum(Y2, axis=1))
            i4 += 0.5 * h * float(GAUSS_W @ np.sum(Y2 * Y2, axis=1))
    return i2, i4


# --- the run's pieces ------------------------------------------------------------------------

def window(result: Result) -> tuple[float, float]:
    """The result's averaging window [s]."""
    return result.window.t0, result.window.t1


def network_pieces(result: Result) -> list[tuple[Piece, tuple]]:
    """(piece, mode key) for every part of a segment inside the window."""
    t0, t1 = window(result)
    out = []
    for seg in result.trajectory.segments:
        a, b = max(seg.t0, t0), min(seg.t1, t1)
        if b <= a:
            continue
        aug = result.model.augmented(seg.key)
        z = aug.propagate(a - seg.t0, seg.z0) if a > seg.t0 else seg.z0
        out.append((Piece(a, b - a, z, aug.M, aug.propagator), seg.key))
    return out


Filter = tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]


def check_velocity_fed(filt: Filter) -> None:
    """A filter W(s) = C (sI - A)^-1 B + D of an acceleration can be fed the velocity, as
    s W(s) = C A (sI - A)^-1 B, when D = 0 and C B = 0 (relative degree >= 2)."""
    A, B, C, D = filt
    scale = float(np.linalg.norm(C) * np.linalg.norm(B))
    if np.any(D != 0) or abs(float((C @ B).item())) > 1e-14 * scale:
        raise ValueError("the filter must have D = 0 and C B = 0 (relative degree 2 or more)")


class SignalCache:
    """Per-Result cache of the window's pieces and of filtered accelerations."""

    def __init__(self, result: Result):
        self.result = result
        self.pieces = network_pieces(result)
        self.filtered: dict[tuple[str, str], Signal | None] = {}
        self.squares: dict[int, tuple[Signal, float]] = {}
        self.peaks: dict[tuple[int, float], tuple[Signal, tuple[float, float]]] = {}
        self.derived: dict[tuple, Signal] = {}
        self.sine_totals: dict[tuple, np.ndarray] = {}     # the modes' summed sine products (``product_integrals``)

    def rows(self, make: Callable[[object], np.ndarray]) -> Signal:
        """The signal whose row in each piece is make(the mode's AugmentedMode), made once per mode."""
        per_mode: dict[tuple, np.ndarray] = {}
        for _, key in self.pieces:
            if key not in per_mode:
                per_mode[key] = make(self.result.model.augmented(key))
        return [(p, per_mode[key]) for p, key in self.pieces]

    def mean_square(self, sig: Signal) -> float:
        """``mean_square(sig)``, remembered for a signal this cache keeps (a filtered one)."""
        memo = self.squares.get(id(sig))
        if memo is None or memo[0] is not sig:
            memo = self.squares[id(sig)] = (sig, mean_square(sig, self.sine_totals))
        return memo[1]

    def peak(self, sig: Signal, offset: float = 0.0) -> tuple[float, float]:
        """``peak(sig, offset)``, remembered as ``mean_square``."""
        memo = self.peaks.get((id(sig), offset))
        if memo is None or memo[0] is not sig:
            memo = self.peaks[(id(sig), offset)] = (sig, peak(sig, offset))
        return memo[1]

    def prefetch(self, sigs: list[Signal]) -> None:
        """Mean squares and peaks of signals on this cache's pieces, each kind in one pass
        over the pieces (one moment, one Taylor propagation of each piece for all)."""
        self.prefetch_mean_squares(sigs)
        for sig, top in zip(sigs, peaks(sigs)):
            self.peaks[(id(sig), 0.0)] = (sig, top)

    def prefetch_mean_squares(self, sigs: list[Signal]) -> None:
        """Mean squares of signals on this cache's pieces (or on the same pieces of a filter
        system) in one pass over the pieces, remembered (each alone where they do not share
        their pieces: filters made one by one)."""
        if not sigs:
            return
        if any(len(sig) != len(sigs[0]) or any(p is not q for (p, _), (q, _) in zip(sig, sigs[0])) for sig in sigs):
            for sig in sigs:
                self.mean_square(sig)
            return
        for sig, ms in zip(sigs, mean_squares(sigs, self.sine_totals)):
            self.squares[id(sig)] = (sig, ms)

    def derivative(self, row: Callable[[object], np.ndarray], key: tuple) -> Signal:
        """``rows(row)`` kept under `key`, so that its moments are remembered."""
        if key not in self.derived:
            self.derived[key] = self.rows(row)
        return self.derived[key]

    def filtered_acceleration(self, node: str, name: str, filt: Filter) -> Signal | None:
        """The node's acceleration through the filter `filt` (cached under `name`); the filter
        starts at rest at t = 0, or on its periodic orbit in a steady state. None if the node
        floats somewhere in the run."""
        if (node, name) not in self.filtered:
            self.filtered_accelerations(node, {name: filt})
        return self.filtered[(node, name)]

    def filtered_accelerations(self, node: str, filters: dict[str, Filter]) -> dict[str, Signal | None]:
        """``filtered_acceleration`` of several filters at once, on one system carrying them all
        (``filter_sweep``: one sweep of the run; the signals share their pieces, so their
        moments and peaks are taken in one pass)."""
        todo = {name: f for name, f in filters.items() if (node, name) not in self.filtered}
        if todo:
            for name, sig in zip(todo, self._filter(node, list(todo.values()))):
                self.filtered[(node, name)] = sig
        return {name: self.filtered[(node, name)] for name in filters}

    def _filter(self, node: str, filters: list[Filter]) -> list[Signal | None]:
        for filt in filters:
            check_velocity_fed(filt)
        res = self.result
        carriers = {}
        for seg in res.trajectory.segments:
            if seg.key not in carriers:
                carriers[seg.key] = filter_sweep.carrier(res, seg.key, node, filters)
                if carriers[seg.key] is None:
                    return [None] * len(filters)
        w0 = np.zeros(sum(f[0].shape[0] for f in filters))
        segments = res.trajectory.segments
        if res.analysis == "steady_state":            # w0 = expm(A L) w0 + w_L(from rest)
            from scipy.linalg import block_diag, expm
            A = block_diag(*[f[0] for f in filters])
            w_end = filter_sweep.sweep(segments, carriers, w0)[-1]
            w0 = np.linalg.solve(np.eye(A.shape[0]) - expm(A * res.t_end), w_end)
        t0, t1 = window(res)
        inside = [seg for seg in segments if seg.t0 < t1] or segments[:1]
        pieces = []
        for seg, w in zip(inside, filter_sweep.sweep(inside, carriers, w0)):
            a, b = max(seg.t0, t0), min(seg.t1, t1)
            if b > a:
                car = carriers[seg.key]
                Z = np.concatenate([seg.z0[car.car], w])
                Za = car.prop.propagate(a - seg.t0, Z) if a > seg.t0 else Z
                pieces.append((Piece(a, b - a, Za, car.prop.M, car.prop), car.rows))
        return [[(p, rows[i]) for p, rows in pieces] for i in range(len(filters))]


def signal_cache(result: Result) -> SignalCache:
    """The result's SignalCache (made on first use and kept on the result)."""
    if result._signal_cache is None:
        result._signal_cache = SignalCache(result)
    return result._signal_cache
