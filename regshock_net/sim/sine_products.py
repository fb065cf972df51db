"""Window integrals of products of the inputs' sines, int xi xi^T dt, summed over many pieces
of a run at once.

Within a piece the sine states are rotations, xi_k(t) = Re(a_k e^(j w_k t)), so over a piece
from amplitudes A (start) to B = A e^(j w T) (end)

    int a_j a_k dt       = (B_j B_k - A_j A_k) / (j (w_j + w_k)),
    int a_j conj(a_k) dt = (B_j conj(B_k) - A_j conj(A_k)) / (j (w_j - w_k)),

and the sum over the pieces of one mode is two matrix products of the stacked amplitudes,
(B B^T - A A^T) and (B B^H - A A^H): a window of n pieces costs O(K^2 n) multiply-adds in one
product instead of K^2 exponentials per piece. The amplitudes come from the propagated sine
states, whose phases are accurate to eps w T per piece, so an entry carries a relative error
of about eps (w_j + w_k) / |w_j - w_k|. Pairs of frequencies closer than NEAR of the larger
(and every diagonal entry) take the closed form per piece instead, T e^(j nu T/2) sinc(nu T/2),
which is stable at nu = w_j - w_k -> 0.
"""
from __future__ import annotations

import threading
from typing import NamedTuple

import numpy as np

from . import kernels

NEAR = 1e-2      # |w_j - w_k| / max(w_j, w_k) under which a pair is integrated piece by piece
TELESCOPE = 64   # sines from which a window's busiest mode takes its sums by telescoping (``window_totals``)


class SineProducts:
    """Accumulates P = int xi xi^T dt of K sine blocks (states sin, cos per block, angular
    frequencies `omega` [rad/s]) over pieces given by their complex amplitudes."""

    def __init__(self, omega: np.ndarray):
        self.omega = np.asarray(omega, dtype=float)
        self._start: list[np.ndarray] = []
        self._end: list[np.ndarray] = []
        self._length: list[float] = []

    def add(self, start: np.ndarray, end: np.ndarray, T: float) -> None:
        """One piece of length T [s]: amplitudes a_k = xi_sin - j xi_cos at its start and end."""
        self._start.append(start)
        self._end.append(end)
        self._length.append(T)

    @property
    def pieces(self) -> int:
        return len(self._start)

    def outer_sums(self, scratch: bool = False) -> tuple[np.ndarray, np.ndarray]:
        """(sum of B B^T - A A^T, sum of B B^H - A A^H) over the pieces: the amplitudes' outer
        products at the pieces' ends less those at their starts (K x K each); `scratch`: into
        this thread's free K-square buffers (``scratch_square``), the caller to give them back."""
        A, B = np.array(self._start).T, np.array(self._end).T          # (K, pieces)
        K = self.omega.size
        bb, bh = (scratch_square(K), scratch_square(K)) if scratch else (None, None)
        # one product each of the stacked amplitudes: [B, jA][B, jA]^T and [B, A][B, -A]^H
        return _stacked_product(B, 1j * A, B, 1j * A, bb), _stacked_product(B, A, B.conj(), -A.conj(), bh)

    def integrals(self, sums: tuple[np.ndarray, np.ndarray] | None = None, in_place: bool = False
                  ) -> tuple[np.ndarray, np.ndarray]:
        """(int a a^T dt, int a a^H dt) summed over the pieces added (K x K complex; the second
        Hermitian); `sums`: their ``outer_sums`` where the caller has them (``window_sums``),
        overwritten by the integrals if `in_place` (the same numbers, no fresh K-square arrays)."""
        A = np.array(self._start).T                                    # (K, pieces)
        if sums is None:
            sums, in_place = self.outer_sums(), True
        bb, bh = sums
        over_plus, over_minus, j, k, nu_near = _divisors(self.omega)
        plus = np.multiply(bb, over_plus, out=bb if in_place else None)
        minus = np.multiply(bh, over_minus, out=bh if in_place else None)
        T = np.array(self._length)
        terms = A[j] * A[k].conj() * T                                 # (pairs, pieces)
        off = np.flatnonzero(nu_near)                                  # the diagonal's factor is 1
        if off.size:
            x = 0.5 * np.multiply.outer(nu_near[off], T)
            terms[off] = terms[off] * np.exp(1j * x) * np.sinc(x / np.pi)
        minus[j, k] = np.sum(terms, axis=1)
        return plus, minus

    def total(self, sums: tuple[np.ndarray, np.ndarray] | None = None) -> np.ndarray:
        """P (2K x 2K, the blocks' (sin, cos) order) summed over the pieces added; `sums`: their
        ``outer_sums`` where the caller has them (``window_totals``)."""
        K = self.omega.size
        if not self._start or K == 0:
            return np.zeros((2 * K, 2 * K))
        plus, minus = self.integrals(sums)
        P = np.empty((2 * K, 2 * K))
        # a_cos = j a_sin for every block, so the four (sin, cos) blocks follow from the two sums
        P[0::2, 0::2] = 0.5 * np.real(plus + minus)
        P[0::2, 1::2] = 0.5 * np.real(1j * (plus - minus))
        P[1::2, 0::2] = 0.5 * np.real(1j * (plus + minus))
        P[1::2, 1::2] = 0.5 * np.real(minus - plus)
        return 0.5 * (P + P.T)


_DIVISORS: dict[bytes, tuple] = {}


def _divisors(omega: np.ndarray) -> tuple:
    """(1 / (j (w_j + w_k)), 1 / (j (w_j - w_k)) with the near pairs' entries 0, the near pairs'
    rows and columns, their w_j - w_k) of the angular frequencies `omega`, kept for the last few
    sets of sines (a window's modes and the next window's share them)."""
    key = omega.tobytes()
    if key not in _DIVISORS:
        if len(_DIVISORS) >= 4:
            _DIVISORS.pop(next(iter(_DIVISORS)))
        w = omega
        nu = w[:, None] - w[None, :]
        near = np.abs(nu) <= NEAR * np.maximum(w[:, None], w[None, :])
        with np.errstate(divide="ignore", invalid="ignore"):
            over_minus = np.where(near, 0.0, 1.0 / (1j * np.where(near, 1.0, nu)))
        j, k = np.nonzero(near)
        _DIVISORS[key] = (1.0 / (1j * (w[:, None] + w[None, :])), over_minus, j, k, nu[j, k])
    return _DIVISORS[key]


def _stacked_product(a: np.ndarray, b: np.ndarray, c: np.ndarray, d: np.ndarray,
                     out: np.ndarray | None = None) -> np.ndarray:
    """a c^T + b d^T as one product of the stacked [a, b] [c, d]^T (K x 2 pieces each), into
    `out` (K x K complex) if given."""
    return np.matmul(np.hstack([a, b]), np.hstack([c, d]).T, out=out)


SCRATCH_SIZES = 3    # (numbers of sines, layout, real) whose free buffers a thread keeps (the last used)
SCRATCH_FREE = 8     # free buffers kept per number of sines (a window of three modes uses 6)


class _Scratch(threading.local):
    """This thread's free K x K complex buffers, per K and layout: a warm window takes its
    K-square sums and integrals from them instead of fresh memory (at K = 400 a run's 2.6 MB
    arrays were about 4,400 minor page faults, a fifth of its time, each window's arrays fresh
    from the system). Only free buffers are held; a buffer in use belongs to its owner alone."""

    def __init__(self) -> None:
        self.free: dict[tuple[int, bool], list[np.ndarray]] = {}


_SCRATCH = _Scratch()


def scratch_square(K: int, fortran: bool = False, real: bool = False) -> np.ndarray:
    """A K x K complex (or `real`) buffer from this thread's free ones, else fresh: C order with
    undefined contents, or Fortran order (``upper_sums``), zero where no upper-triangle routine
    wrote."""
    free, key = _SCRATCH.free, (K, fortran, real)
    stack = free.pop(key, [])                   # re-inserted: the sizes in order of last use
    free[key] = stack
    while len(free) > SCRATCH_SIZES:
        free.pop(next(iter(free)))
    if stack:
        return stack.pop()
    dtype = float if real else complex
    return np.zeros((K, K), dtype=dtype, order="F") if fortran else np.empty((K, K), dtype=dtype)


def give_back(buffers) -> None:
    """Return buffers of ``scratch_square`` (each once, none still in use) to this thread's
    free ones, as far as they keep them."""
    for buf in {id(b): b for b in buffers}.values():
        if buf.base is not None or buf.ndim != 2 or buf.shape[0] != buf.shape[1]:
            continue
        stack = _SCRATCH.free.get((buf.shape[0], not buf.flags.c_contiguous, buf.dtype == np.float64))
        if stack is not None and len(stack) < SCRATCH_FREE:
            stack.append(buf)


class SinePairs:
    """Row-pair quadratic forms left_i P right_i of a mode's summed sine products P (``total``)
    without forming the 2K-square P: with u~ = u_sin + j u_cos per block (rows over the 2K sine
    states in their (sin, cos) order), u P v = Re(u~ I_+ v~ + u~ I_- conj(v~)) / 2, I_+ and
    I_- the ``integrals``: O(rows K^2) in two complex products, against the assembly of P and
    its products. `upper` with at least TELESCOPE sines: the integrals' upper triangles alone
    (``upper_sums``, ``upper_integrals``, ``upper_forms``)."""

    def __init__(self, products: SineProducts, sums: tuple[np.ndarray, np.ndarray] | None = None,
                 owned: bool = False, upper: bool = False):
        """`owned`: the `sums` are this object's alone (``window_sums``' scratch): its integrals
        overwrite them, and they go back to the thread's free buffers with it. `upper`: the
        sums, if given, are upper triangles (``window_sums(..., upper=True)``)."""
        self.products, self.sums, self.owned = products, sums, owned or sums is None
        self.upper = upper and products.omega.size >= TELESCOPE
        self._integrals: tuple[np.ndarray, np.ndarray] | None = None

    def __del__(self) -> None:
        if self.owned:
            give_back([*(self.sums or ())[:2], *(self._integrals or ())[:2]])

    def __call__(self, left: np.ndarray, right: np.ndarray) -> np.ndarray:
        """left_i P right_i per row pair (left, right: (rows, 2K))."""
        if not self.products.pieces or self.products.omega.size == 0:
            return np.zeros(left.shape[0])
        if self._integrals is None:
            self._integrals = self._take_integrals()
        plus, minus = self._integrals
        # a row pair with either row zero on the sines (a flow or across the road does not
        # reach in this mode) has a zero form: only the others go through the K-square products
        live = np.flatnonzero(np.any(left != 0, axis=1) & np.any(right != 0, axis=1))
        out = np.zeros(left.shape[0])
        if live.size:
            u = left[live, 0::2] + 1j * left[live, 1::2]
            v = right[live, 0::2] + 1j * right[live, 1::2]
            if self.upper:
                out[live] = upper_forms(plus, minus, u, v)
            else:
                out[live] = 0.5 * np.real(np.sum((u @ plus) * v + (u @ minus) * v.conj(), axis=1))
        return out

    def _take_integrals(self) -> tuple[np.ndarray, np.ndarray]:
        p = self.products
        if self.upper:
            return upper_integrals(p, UpperSums(*self.sums) if self.sums is not None else upper_sums(p._start, p._end))
        sums = self.sums if self.sums is not None else p.outer_sums(scratch=True)
        return p.integrals(sums, in_place=self.owned)


# --- the upper-triangle path (at least TELESCOPE sines) ------------------------------------------
# The sums are symmetric (B B^T - A A^T) and Hermitian (B B^H - A A^H), and so are the
# integrals: BLAS forms and reads their upper triangles alone (zsyrk, zherk; zsymm, zhemm), half
# the products of the general ones, in Fortran-order scratch buffers whose lower triangle no
# routine writes (it stays 0). The quadratic forms' real parts are symmetric in their two rows
# (Re u P+ v = Re v P+ u, Re u I- conj(v) = Re v I- conj(u)), so the K-square products are
# taken with the side of fewer distinct rows (5-6 of the car's 7-13 live row pairs a mode).

_UPPER: dict[bytes, tuple] = {}


class UpperSums(NamedTuple):
    """A mode's sums' upper triangles (Fortran order); `scaled`: already times the divisors
    (its integrals but for the near pairs, ``kernels.sine_integrals``)."""
    plus: np.ndarray
    minus: np.ndarray
    scaled: bool = False


def upper_sums(start: list[np.ndarray], end: list[np.ndarray]) -> tuple[np.ndarray, np.ndarray]:
    """The upper triangles of (sum B B^T - A A^T, sum B B^H - A A^H) over pieces with the
    amplitudes `start` (A's columns) and `end` (B's), in this thread's scratch buffers."""
    from scipy.linalg import blas
    A, B = np.array(start).T, np.array(end).T                         # (K, pieces)
    K, n = A.shape
    X = np.empty((K, 2 * n), dtype=complex, order="F")
    X[:, :n], X[:, n:] = B, 1j * A
    plus = blas.zsyrk(1.0, X, beta=0.0, c=scratch_square(K, True), overwrite_c=1)
    minus = blas.zherk(1.0, np.asfortranarray(B), beta=0.0, c=scratch_square(K, True), overwrite_c=1)
    return UpperSums(plus, blas.zherk(-1.0, np.asfortranarray(A), beta=1.0, c=minus, overwrite_c=1))


def upper_integrals(products: SineProducts, sums: tuple[np.ndarray, np.ndarray]) -> tuple[np.ndarray, np.ndarray]:
    """``SineProducts.integrals``' upper triangles from the upper triangles of the sums,
    in place."""
    plus, minus, scaled = sums
    over_plus, over_minus, j, k, nu_near, imaginary = _upper_divisors(products.omega)
    if not (scaled or kernels.sine_integrals([(plus, minus)], imaginary)):
        np.multiply(plus, over_plus, out=plus)           # the lower triangles: 0 x 0
        np.multiply(minus, over_minus, out=minus)
    A, T = np.array(products._start).T, np.array(products._length)
    terms = A[j] * A.conj()[k] * T                                     # (pairs j <= k, pieces)
    off = np.flatnonzero(nu_near)
    if off.size:
        x = 0.5 * np.multiply.outer(nu_near[off], T)
        terms[off] = terms[off] * np.exp(1j * x) * np.sinc(x / np.pi)
    minus[j, k] = np.sum(terms, axis=1)
    return plus, minus


def upper_forms(plus: np.ndarray, minus: np.ndarray, u: np.ndarray, v: np.ndarray) -> np.ndarray:
    """Re(u_i I+ v_i + u_i I- conj(v_i)) / 2 per row pair from the integrals' upper triangles
    (u, v: (pairs, K) complex)."""
    from scipy.linalg import blas
    rows_u, at_u = _distinct(u)
    rows_v, at_v = _distinct(v)
    if rows_u.size < rows_v.size:                        # the forms' real parts are symmetric in u, v
        u, v, rows_v, at_v = v, u, rows_u, at_u
    side = v[rows_v].T                                   # (K, distinct rows)
    W = blas.zsymm(1.0, plus, side)
    W = blas.zhemm(1.0, minus, side.conj(), beta=1.0, c=W, overwrite_c=1)
    return 0.5 * np.real(np.sum(u * W[:, at_v].T, axis=1))


def _distinct(rows: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(indices of the distinct rows, the index among those of each row)."""
    first: dict[bytes, int] = {}
    at = np.array([first.setdefault(r.tobytes(), len(first)) for r in rows], dtype=int)
    keep = np.zeros(len(first), dtype=int)
    keep[at[::-1]] = np.arange(rows.shape[0])[::-1]
    return keep, at


def _upper_divisors(omega: np.ndarray) -> tuple:
    """``_divisors`` in Fortran order with the near pairs j <= k alone (``upper_integrals``),
    and the divisors' imaginary parts (they are 1 / (j x)) for the compiled path; kept for the
    last two sets of sines."""
    key = omega.tobytes()
    entry = _UPPER.get(key)
    if entry is None:
        over_plus, over_minus, j, k, nu_near = _divisors(omega)
        on = j <= k
        plus, minus = np.asfortranarray(over_plus), np.asfortranarray(over_minus)
        entry = (plus, minus, j[on], k[on], nu_near[on], (np.asfortranarray(plus.imag), np.asfortranarray(minus.imag)))
        for oldest in list(_UPPER)[:len(_UPPER) - 1]:   # a list: another thread may insert meanwhile
            _UPPER.pop(oldest, None)
        _UPPER[key] = entry
    return entry


def window_sums(products: list[SineProducts], first: np.ndarray | None, last: np.ndarray | None,
                upper: bool = False) -> list[tuple[np.ndarray, np.ndarray] | None]:
    """The ``outer_sums`` to take each mode's total from (``window_totals``): None where the
    mode sums its own pieces; else in this thread's scratch buffers, one pair per mode (for a
    ``SinePairs`` that owns them, or left to the garbage collector); `upper`: their upper
    triangles alone (``upper_sums``, for ``SinePairs(..., upper=True)``)."""
    if len(products) < 2 or first is None or last is None or products[0].omega.size < TELESCOPE or \
            any(not np.array_equal(p.omega, products[0].omega) for p in products):
        return [None] * len(products)
    big = max(range(len(products)), key=lambda i: products[i].pieces)
    K = products[0].omega.size
    if upper:
        if kernels.active() is not None:
            return _compiled_window_sums(products, first, last, big)
        sums = {i: upper_sums(p._start, p._end) for i, p in enumerate(products) if i != big}
        bb, bh, _ = upper_sums([first], [last])        # the window's ends
    else:
        sums = {i: p.outer_sums(scratch=True) for i, p in enumerate(products) if i != big}
        ends, starts = last[:, None], first[:, None]        # the window's, as one stacked product each
        bb = _stacked_product(ends, 1j * starts, ends, 1j * starts, scratch_square(K))
        bh = _stacked_product(ends, starts, ends.conj(), -starts.conj(), scratch_square(K))
    for s_bb, s_bh, *_ in sums.values():       # in place: no fresh K-square arrays
        bb -= s_bb
        bh -= s_bh
    sums[big] = UpperSums(bb, bh) if upper else (bb, bh)
    return [sums[i] for i in range(len(products))]


def _compiled_window_sums(products: list[SineProducts], first: np.ndarray, last: np.ndarray, big: int
                          ) -> list[UpperSums]:
    """``window_sums(..., upper=True)`` on the compiled path, already times the divisors: the
    small modes' sums from their real parts (``real_upper_parts``, half the products of the
    complex ones), the busiest mode's telescoped from the window's ends, in one compiled pass
    (``kernels.sine_integrals``)."""
    K = products[0].omega.size
    small = [i for i in range(len(products)) if i != big]
    parts = [real_upper_parts(products[i]._start, products[i]._end) for i in small]
    sums = {i: UpperSums(scratch_square(K, True), scratch_square(K, True), True) for i in range(len(products))}
    kernels.sine_integrals([sums[i][:2] for i in small], _upper_divisors(products[0].omega)[5], (last, first),
                           sums[big][:2], parts)
    give_back([buf for part in parts for buf in part])
    return [sums[i] for i in range(len(products))]


def real_upper_parts(start: list[np.ndarray], end: list[np.ndarray]) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(Re B Re B^T - Re A Re A^T, Im B Im B^T - Im A Im A^T (upper triangles), Re B Im B^T -
    Re A Im A^T) of the pieces' amplitudes, real, in this thread's scratch buffers (Fortran
    order): B B^T - A A^T = P_rr - P_ii + j (Q + Q^T), B B^H - A A^H = P_rr + P_ii + j (Q^T - Q)."""
    from scipy.linalg import blas
    A, B = np.array(start).T, np.array(end).T                         # (K, pieces)
    K = A.shape[0]
    rr = blas.dsyrk(1.0, np.asfortranarray(B.real), beta=0.0, c=scratch_square(K, True, True), overwrite_c=1)
    rr = blas.dsyrk(-1.0, np.asfortranarray(A.real), beta=1.0, c=rr, overwrite_c=1)
    ii = blas.dsyrk(1.0, np.asfortranarray(B.imag), beta=0.0, c=scratch_square(K, True, True), overwrite_c=1)
    ii = blas.dsyrk(-1.0, np.asfortranarray(A.imag), beta=1.0, c=ii, overwrite_c=1)
    q = blas.dgemm(1.0, np.hstack([B.real, -A.real]), np.hstack([B.imag, A.imag]), trans_b=1, beta=0.0,
                   c=scratch_square(K, True, True), overwrite_c=1)
    return rr, ii, q


def window_totals(products: list[SineProducts], first: np.ndarray | None, last: np.ndarray | None
                  ) -> list[np.ndarray]:
    """``total`` of each mode's products over a window whose pieces (every piece of the window,
    in time order, each in one of `products`, all of the same sines) run from the amplitudes
    `first` at its start to `last` at its end. The ends of one piece are the start of the next,
    so the outer sums of all the modes together telescope to last last^T - first first^T: the
    mode with the most pieces takes its sums as that less the others' (half the products of a
    car whose overrunning mode alternates with the two engaged ones). first, last None: each
    mode on its own, as with fewer than TELESCOPE sines: there the products are cheap, and the
    difference rounds against the window's largest amplitudes rather than the mode's own (a
    heavy flywheel's 2e-13 J damper energy moved by 1e-11 of itself)."""
    return [p.total(s) for p, s in zip(products, window_sums(products, first, last))]
