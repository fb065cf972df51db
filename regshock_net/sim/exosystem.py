"""Exact generation of the inputs: a linear exosystem d(xi)/dt = S xi for all waveforms.

Sinusoids of one angular frequency share a (sin, cos) block, polynomials a chain of
integrators (t^k / k!); a table channel has a (value, slope) block whose slope is reset at
the table's breakpoints (time events), so piecewise-linear inputs are exact too. The k-th
derivative of channel c is ``row(c, k) @ xi``.
"""
from __future__ import annotations

import math

import numpy as np

from ..core.waveforms import Table, Waveform


class Exosystem:
    """Stacked generator of every input channel."""

    def __init__(self, channels: dict[str, Waveform]):
        self.channels = dict(channels)
        self._omega_block: dict[float, int] = {}
        self._poly_degree = 0
        self._base: dict[str, np.ndarray] = {}
        analytic = {c: w for c, w in self.channels.items() if w.analytic}
        for w in analytic.values():
            sines, poly = w.terms()
            for s in sines:
                if s.omega != 0 and s.amplitude != 0:
                    self._omega_block.setdefault(self._key(s.omega), len(self._omega_block))
            self._poly_degree = max(self._poly_degree, len(poly.coefficients) - 1)
        n_sin = 2 * len(self._omega_block)
        n_poly = self._poly_degree + 1
        tables = [c for c, w in self.channels.items() if not w.analytic]
        self.size = n_sin + n_poly + 2 * len(tables)
        S = np.zeros((self.size, self.size))
        xi0 = np.zeros(self.size)
        self._omegas = sorted(self._omega_block, key=self._omega_block.get)
        for i, om in enumerate(self._omegas):
            S[2 * i, 2 * i + 1] = om        # d/dt sin = w cos
            S[2 * i + 1, 2 * i] = -om       # d/dt cos = -w sin
            xi0[2 * i + 1] = 1.0
        p0 = n_sin
        for k in range(1, n_poly):
            S[p0 + k, p0 + k - 1] = 1.0     # d/dt t^k/k! = t^(k-1)/(k-1)!
        xi0[p0] = 1.0
        self._table_block: dict[str, int] = {}
        for j, c in enumerate(tables):
            i = n_sin + n_poly + 2 * j
            self._table_block[c] = i
            S[i, i + 1] = 1.0
            tab: Table = self.channels[c]
            xi0[i] = float(tab.value(0.0))
            xi0[i + 1] = float(tab.value(0.0, 1))
        self.S, self.xi0 = S, xi0
        for c, w in analytic.items():
            self._base[c] = self._analytic_row(w, n_sin)
        for c, i in self._table_block.items():
            r = np.zeros(self.size)
            r[i] = 1.0
            self._base[c] = r
        self._rows: dict[tuple[str, int], np.ndarray] = {}
        nonzero = S != 0                  # every row of S has at most one entry (``rate``)
        assert nonzero.sum(axis=1).max(initial=0) <= 1
        self._rate_col = np.argmax(nonzero, axis=1)
        self._rate_coef = S[np.arange(self.size), self._rate_col] * nonzero.any(axis=1)

    @staticmethod
    def _key(omega: float) -> float:
        return float(f"{omega:.15g}")

    def _analytic_row(self, w: Waveform, p0: int) -> np.ndarray:
        r = np.zeros(self.size)
        sines, poly = w.terms()
        for s in sines:
            if s.omega == 0 or s.amplitude == 0:
                r[p0] += s.amplitude * math.sin(s.phase)
                continue
            i = 2 * self._omega_block[self._key(s.omega)]
            r[i] += s.amplitude * math.cos(s.phase)
            r[i + 1] += s.amplitude * math.sin(s.phase)
        for k, c in enumerate(poly.coefficients):
            r[p0 + k] += c * math.factorial(k)
        return r

    @property
    def omegas(self) -> np.ndarray:
        """Angular frequencies [rad/s] of the sine blocks, in block order (states 2k, 2k+1)."""
        return np.array(self._omegas, dtype=float)

    def one_row(self) -> np.ndarray:
        """Row vector whose product with xi is the constant 1."""
        r = np.zeros(self.size)
        r[2 * len(self._omega_block)] = 1.0
        return r

    def row(self, channel: str, order: int = 0) -> np.ndarray:
        """Row vector giving the order-th derivative of a channel from xi."""
        key = (channel, order)
        if key not in self._rows:
            r = self._base[channel]
            for _ in range(order):
                r = r @ self.S
            self._rows[key] = r
        return self._rows[key]

    def rate(self, xi: np.ndarray) -> np.ndarray:
        """S xi in O(size): a sine block's rate is its rotation (w cos, -w sin), a polynomial's
        the next state of its chain, a table's its slope; each row of S has one entry at most."""
        return self._rate_coef * xi[self._rate_col]

    def state_at(self, t: float) -> np.ndarray:
        """xi(t) (exact; table slopes as they are on the interval holding t)."""
        xi = self.xi0.copy()
        if t:
            ang = self.omegas * t                        # sine blocks: rotations
            n = 2 * ang.size
            sn, cs = xi[0:n:2].copy(), xi[1:n:2].copy()
            xi[0:n:2] = sn * np.cos(ang) + cs * np.sin(ang)
            xi[1:n:2] = cs * np.cos(ang) - sn * np.sin(ang)
            p0, deg = n, self._poly_degree               # polynomial chain: t^k / k!
            xi[p0:p0 + deg + 1] = [xi[p0] * t ** k / math.factorial(k) for k in range(deg + 1)]
        for c, i in self._table_block.items():
            tab = self.channels[c]
            xi[i] = float(tab.value(t))
            xi[i + 1] = float(tab.value(t, 1))
        return xi

    def breakpoints(self, t0: float, t1: float) -> list[float]:
        """Times in (t0, t1) where a table input changes slope."""
        pts = set()
        for c in self._table_block:
            ts = np.asarray(self.channels[c].times)
            pts.update(float(t) for t in ts if t0 < t < t1)
        return sorted(pts)

    def reset(self, xi: np.ndarray, t: float) -> np.ndarray:
        """At a breakpoint: set the table slopes of the interval that starts at t."""
        xi = xi.copy()
        for c, i in self._table_block.items():
            tab = self.channels[c]
            xi[i] = float(tab.value(t))
            xi[i + 1] = float(tab.value(t, 1))
        return xi

    def drifts(self) -> bool:
        """Whether a table or a ramp (a polynomial beyond its constant) is among the inputs: then
        no period exists."""
        if self._table_block:
            return True
        return self._poly_degree > 0 and any(any(abs(c) > 0 for c in w.terms()[1].coefficients[1:])
                                             for w in self.channels.values() if w.analytic)

    def periodic(self) -> bool:
        """Whether the inputs repeat with a finite common period (constants alone do not)."""
        return self.period() not in (None, float("inf"))

    def period(self) -> float | None:
        """Common period of the inputs, inf when constant, None if aperiodic."""
        from ..core.waveforms import common_period
        return None if self.drifts() else common_period(self._omegas)
