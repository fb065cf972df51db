"""Input waveforms.

Every analytic waveform is a finite sum of sinusoids and polynomial terms, so it is generated
exactly by a linear exosystem d(xi)/dt = S xi with value = h xi; its derivatives are h S^k xi.
The simulator stacks the exosystems of all sources and integrates them together with the
network: the solution stays exact for resonant inputs and singular A. ``Table`` is the only
non-analytic waveform (linear interpolation; the simulator uses an ODE solver for it).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Sequence

import numpy as np

from .errors import ParameterError


@dataclass(frozen=True)
class Sinusoid:
    """amplitude * sin(omega t + phase)."""
    amplitude: float
    omega: float          # [rad/s]
    phase: float = 0.0    # [rad]


@dataclass(frozen=True)
class Polynomial:
    """sum_k coefficients[k] * t**k."""
    coefficients: tuple[float, ...]


def _finite(value: object, what: str) -> float:
    """A waveform field as a finite float (ParameterError otherwise; text is never evaluated)."""
    if isinstance(value, bool) or isinstance(value, str):
        raise ParameterError(f"waveform {what} must be a number, got {value!r}")
    try:
        x = float(value)  # type: ignore[arg-type]
    except (TypeError, ValueError):
        raise ParameterError(f"waveform {what} must be a number, got {type(value).__name__}") from None
    if not math.isfinite(x):
        raise ParameterError(f"waveform {what} must be finite, got {x}")
    return x


class Waveform:
    """Base class: a scalar signal s(t) with exact derivatives."""

    def _validate(self, *names: str, nonnegative: tuple[str, ...] = ()) -> None:
        for name in names:
            x = _finite(getattr(self, name), f"{type(self).__name__.lower()} {name}")
            if name in nonnegative and x < 0:
                raise ParameterError(f"waveform {type(self).__name__.lower()} {name} must be >= 0, got {x}")
            object.__setattr__(self, name, x)

    def terms(self) -> tuple[list[Sinusoid], Polynomial]:
        """Sinusoids and polynomial whose sum is the waveform (analytic waveforms only)."""
        raise NotImplementedError

    @property
    def analytic(self) -> bool:
        return True

    def value(self, t, order: int = 0):
        """k-th time derivative at t (scalar or array)."""
        t = np.asarray(t, dtype=float)
        sines, poly = self.terms()
        out = np.zeros_like(t)
        for s in sines:
            out = out + s.amplitude * s.omega ** order * np.sin(s.omega * t + s.phase + order * math.pi / 2)
        coeffs = list(poly.coefficients)
        for _ in range(order):
            coeffs = [k * c for k, c in enumerate(coeffs)][1:]
        for k, c in enumerate(coeffs):
            out = out + c * t ** k
        return out

    def __call__(self, t):
        return self.value(t)


def common_period(omegas: Sequence[float], max_denominator: int = 10000) -> float | None:
    """Smallest T with omega_i T / 2 pi integer for all i (None if incommensurate); inf if empty."""
    if not omegas:
        return math.inf
    from fractions import Fraction
    base = min(omegas)
    ratios = [Fraction(w / base).limit_denominator(max_denominator) for w in omegas]
    if any(abs(float(r) - w / base) > 1e-9 * max(1.0, w / base) for r, w in zip(ratios, omegas)):
        return None
    den = 1
    for r in ratios:
        den = den * r.denominator // math.gcd(den, r.denominator)
    return den / (base / (2 * math.pi))


@dataclass
class _Harmonic(Waveform):
    """The fields of a sine or cosine: amplitude, frequency [Hz] >= 0, phase [rad], offset."""
    amplitude: float = 1.0
    frequency: float = 1.0
    phase: float = 0.0
    offset: float = 0.0

    def __post_init__(self):
        self._validate("amplitude", "frequency", "phase", "offset", nonnegative=("frequency",))

    def _terms(self, shift: float):
        return ([Sinusoid(self.amplitude, 2 * math.pi * self.frequency, self.phase + shift)],
                Polynomial((self.offset,)))


@dataclass
class Sine(_Harmonic):
    """amplitude * sin(2 pi frequency t + phase) + offset; frequency [Hz], phase [rad]."""

    def terms(self):
        return self._terms(0.0)


@dataclass
class Cosine(_Harmonic):
    """amplitude * cos(2 pi frequency t + phase) + offset."""

    def terms(self):
        return self._terms(math.pi / 2)


@dataclass
class Multisine(Waveform):
    """Sum of sines (and cosines): components are Sine or Cosine waveforms."""
    components: list = field(default_factory=list)
    offset: float = 0.0

    def __post_init__(self):
        self._validate("offset")
        for c in self.components:
            if not isinstance(c, (Sine, Cosine)):
                raise ParameterError(f"multisine components must be Sine or Cosine waveforms, got {type(c).__name__}")

    def terms(self):
        sines: list[Sinusoid] = []
        const = self.offset
        for c in self.components:
            s, p = c.terms()
            sines += s
            const += p.coefficients[0]
        return sines, Polynomial((const,))


@dataclass
class Constant(Waveform):
    """A constant value."""
    level: float = 0.0

    def __post_init__(self):
        self._validate("level", nonnegative=())

    def terms(self):
        return [], Polynomial((self.level,))


@dataclass
class Ramp(Waveform):
    """offset + slope * t."""
    slope: float = 1.0
    offset: float = 0.0

    def __post_init__(self):
        self._validate("slope", "offset", nonnegative=())

    def terms(self):
        return [], Polynomial((self.offset, self.slope))


@dataclass
class Table(Waveform):
    """Linear interpolation of (time, value) samples; held constant outside the table."""
    times: Sequence[float] = ()
    values: Sequence[float] = ()

    def __post_init__(self):
        try:
            self.times = np.asarray(self.times, dtype=float)
            self.values = np.asarray(self.values, dtype=float)
        except (TypeError, ValueError):
            raise ParameterError("table times and values must be numbers") from None
        if self.times.ndim != 1 or self.times.size < 2 or self.times.shape != self.values.shape:
            raise ParameterError("a table needs at least two (time, value) samples of equal length")
        bad = ~np.isfinite(self.times) | ~np.isfinite(self.values)
        if bad.any():
            i = int(np.argmax(bad))
            raise ParameterError(f"table sample {i + 1} is not finite (time {self.times[i]}, value {self.values[i]})")
        if np.any(np.diff(self.times) <= 0):
            raise ParameterError("table times must increase strictly")

    @property
    def analytic(self) -> bool:
        return False

    def terms(self):
        raise TypeError("a table waveform is not a finite sum of sinusoids and polynomials")

    def value(self, t, order: int = 0):
        t = np.asarray(t, dtype=float)
        if order == 0:
            return np.interp(t, self.times, self.values)
        if order == 1:
            slopes = np.diff(self.values) / np.diff(self.times)
            idx = np.clip(np.searchsorted(self.times, t, side="right") - 1, 0, slopes.size - 1)
            inside = (t >= self.times[0]) & (t < self.times[-1])
            return np.where(inside, slopes[idx], 0.0)
        return np.zeros_like(t)


def iso8608(road_class: str, speed: float, length: float = 100.0, seed: int = 0,
            n_frequencies: int = 200, band: tuple[float, float] = (0.011, 2.83)) -> Multisine:
    """ISO 8608 road profile (displacement [m]) as a sum of sines with random phases.

    road_class A-H; speed [m/s]; length [m] of road (sets the lowest spatial frequency);
    band [cycles/m] of spatial frequencies. Degree of roughness G_d(n0) with n0 = 0.1 /m and
    waviness 2 (ISO 8608 Table 1 geometric means).
    """
    classes = "ABCDEFGH"
    if not isinstance(road_class, str) or len(road_class) != 1 or road_class.upper() not in classes:
        raise ParameterError(f"road class must be one of A-H, got {road_class!r}")
    speed, length = _finite(speed, "iso8608 speed"), _finite(length, "iso8608 length")
    if speed <= 0 or length <= 0:
        raise ParameterError(f"iso8608 speed and length must be > 0, got speed {speed}, length {length}")
    if not isinstance(n_frequencies, int) or isinstance(n_frequencies, bool) or not 1 <= n_frequencies <= 5000:
        raise ParameterError(f"iso8608 n_frequencies must be an integer from 1 to 5000, got {n_frequencies!r}")
    gd0 = 16e-6 * 4 ** classes.index(road_class.upper())   # m^3, class A = 16e-6
    n0 = 0.1
    rng = np.random.default_rng(seed)
    n_lo = max(band[0], 1.0 / length)
    ns = np.linspace(n_lo, band[1], n_frequencies)
    dn = ns[1] - ns[0] if n_frequencies > 1 else n_lo
    comps = []
    for n in ns:
        amp = math.sqrt(2 * gd0 * (n / n0) ** -2 * dn)
        comps.append(Sine(amplitude=amp, frequency=n * speed, phase=float(rng.uniform(0, 2 * math.pi))))
    return Multisine(components=comps)
