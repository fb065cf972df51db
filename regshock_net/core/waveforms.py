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
from .limits import check_road_size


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


# --- ISO 8608 road profiles ------------------------------------------------------------------------

ISO8608_CLASSES = "ABCDEFGH"
ISO8608_N0 = 0.1                    # reference spatial frequency n0 [cycles/m]
ISO8608_BAND = (0.011, 2.83)        # spatial band of ISO 8608 [cycles/m]
ROAD_SPACINGS = ("log", "adaptive", "linear")
ROAD_SOURCES = {"displacement_source": 0, "velocity_source": 1}   # source types a road drives -> the
                                                                   # derivative of the height they take
PEAK_SHARE = 0.25                   # adaptive spacing: the fraction of the sines placed at the peaks


def iso8608_roughness(road_class: str) -> float:
    """Degree of roughness G_d(n0) [m^3] of an ISO 8608 class A-H: the class's geometric mean
    (Table 1, waviness 2): 16e-6 m^3 for A, each class 4 times the one before."""
    if not isinstance(road_class, str) or len(road_class) != 1 or road_class.upper() not in ISO8608_CLASSES:
        raise ParameterError(f"road class must be one of A-H (ISO 8608), got {road_class!r}")
    return 16e-6 * 4.0 ** ISO8608_CLASSES.index(road_class.upper())


def iso8608_psd(road_class: str, n) -> np.ndarray:
    """One-sided displacement PSD G_d(n) = G_d(n0) (n / n0)^-2 [m^3 = m^2 per cycle/m] at
    spatial frequencies n [cycles/m] (scalar or array)."""
    n = np.asarray(n, dtype=float)
    return iso8608_roughness(road_class) * (n / ISO8608_N0) ** -2.0


def iso8608_velocity_psd(road_class: str, speed: float) -> float:
    """The road's vertical velocity PSD at `speed` [m/s]: white, G_v = (2 pi n0)^2 G_d(n0) V
    [m^2/s^2 per Hz, one-sided] (the (n/n0)^-2 profile differentiated along the road)."""
    return (2 * math.pi * ISO8608_N0) ** 2 * iso8608_roughness(road_class) * float(speed)


@dataclass
class RoadProfile(Multisine):
    """An ISO 8608 road as a sum of sines: a Multisine that knows the PSD it stands for.

    The sines are a quadrature rule for the spectral integral over the band [n_lo, n_hi]
    (cycles/m): with a node density rho(n) (the ``spacing``) and its CDF U(n), sine k sits at
    U(n_k) = (k + 1/2) / N with weight w_k = 1 / (N rho(n_k)) and amplitude
    sqrt(2 G_d(n_k) w_k), a random phase; ``edges`` are the bin limits U = k / N. On a linear
    network the long-run mean of any quadratic response is exactly the rule's sum.
    ``derivative`` 0: the waveform is the road height [m] (for a displacement source);
    1: its vertical velocity [m/s] (for a velocity source), the exact derivative.
    """
    road_class: str = "C"
    speed: float = 10.0                     # [m/s]
    edges: tuple[float, ...] = ()           # bin edges [cycles/m]
    derivative: int = 0
    spacing: str = "log"
    length: float = 100.0                   # [m]
    seed: int = 0
    peaks: tuple[tuple[float, float], ...] = ()     # (f [Hz], half width [Hz]) refined by 'adaptive'

    @property
    def roughness(self) -> float:
        """G_d(n0) [m^3]."""
        return iso8608_roughness(self.road_class)

    @property
    def band(self) -> tuple[float, float]:
        """(n_lo, n_hi) [cycles/m] covered by the sines."""
        return self.edges[0], self.edges[-1]

    @property
    def n_frequencies(self) -> int:
        return len(self.components)

    def spatial_frequencies(self) -> np.ndarray:
        """Spatial frequency n_k [cycles/m] of each sine."""
        return np.array([c.frequency for c in self.components]) / self.speed

    def powers(self) -> np.ndarray:
        """Power A_k^2 / 2 of each sine, in the waveform's unit squared."""
        return np.array([0.5 * c.amplitude ** 2 for c in self.components])

    def psd(self, f_hz) -> np.ndarray:
        """One-sided PSD of the waveform's value at temporal frequencies f [Hz] (zero outside
        the band): G_d(f/V)/V [m^2/Hz], times (2 pi f)^2 for the velocity."""
        f = np.asarray(f_hz, dtype=float)
        lo, hi = self.band
        inside = (f >= lo * self.speed) & (f <= hi * self.speed)
        with np.errstate(divide="ignore", invalid="ignore"):
            g = iso8608_psd(self.road_class, f / self.speed) / self.speed * (2 * math.pi * f) ** (2 * self.derivative)
        return np.where(inside, g, 0.0)

    def psd_power(self, n_a: float, n_b: float) -> float:
        """Exact variance the PSD puts in [n_a, n_b] (cycles/m, cut to the band)."""
        lo, hi = self.band
        a, b = max(n_a, lo), min(n_b, hi)
        if b <= a:
            return 0.0
        g0n0 = self.roughness * ISO8608_N0 ** 2
        if self.derivative == 0:
            return g0n0 * (1.0 / a - 1.0 / b)
        return g0n0 * (2 * math.pi * self.speed) ** 2 * (b - a)

    def band_power(self, n_a: float, n_b: float) -> float:
        """Realised variance: the power of the sines with n_a <= n_k < n_b (cycles/m)."""
        n = self.spatial_frequencies()
        return float(self.powers()[(n >= n_a) & (n < n_b)].sum())

    def velocity(self) -> "RoadProfile":
        """The same road's vertical velocity [m/s] (exact derivative: cosines of amplitude
        A omega), for a velocity source."""
        if self.derivative != 0:
            raise ParameterError("this road profile is already a velocity")
        comps = [Cosine(amplitude=c.amplitude * 2 * math.pi * c.frequency, frequency=c.frequency, phase=c.phase)
                 for c in self.components]
        return _replace(self, comps, derivative=1)

    def with_n_frequencies(self, n_frequencies: int, seed: int | None = None) -> "RoadProfile":
        """The same road (class, speed, band, spacing, peaks) from `n_frequencies` sines."""
        road = iso8608(self.road_class, self.speed, self.length, self.seed if seed is None else seed,
                       n_frequencies, self.band, self.spacing, self.peaks)
        return road.velocity() if self.derivative else road


def _replace(road: RoadProfile, components: list, **changes) -> RoadProfile:
    fields = {k: getattr(road, k) for k in ("road_class", "speed", "edges", "derivative", "spacing", "length",
                                            "seed", "peaks")}
    return RoadProfile(components=components, **{**fields, **changes})


def iso8608(road_class: str, speed: float, length: float = 100.0, seed: int = 0,
            n_frequencies: int = 200, band: tuple[float, float] = ISO8608_BAND, spacing: str = "log",
            peaks: Sequence[tuple[float, float]] = ()) -> RoadProfile:
    """ISO 8608 road profile (displacement [m]) as a sum of `n_frequencies` sines with random
    phases (``seed``), the class's G_d(n) = G_d(n0) (n / n0)^-2, n0 = 0.1 cycles/m.

    road_class A-H; speed [m/s]; length [m] of road (the lowest spatial frequency is at least
    1 / length); band [cycles/m]. spacing: how the band is cut into one bin per sine:
    'log' (equal ratios, the default), 'linear' (equal widths: misses sharp modes), or
    'adaptive': a quarter of the sines shared among the ``peaks`` [(f Hz, half width Hz), ...]
    (the network's lightly damped poles, see ``analyses.random_response.road_for``), each
    packed at its own half width, the rest log-spaced, so that a mode of any damping is
    resolved. Nodes and weights are the midpoint rule of ``RoadProfile``.
    """
    gd0 = iso8608_roughness(road_class)
    speed, length = _finite(speed, "iso8608 speed"), _finite(length, "iso8608 length")
    if speed <= 0 or length <= 0:
        raise ParameterError(f"iso8608 speed and length must be > 0, got speed {speed}, length {length}")
    if not isinstance(n_frequencies, int) or isinstance(n_frequencies, bool) or not 1 <= n_frequencies <= 5000:
        raise ParameterError(f"iso8608 n_frequencies must be an integer from 1 to 5000, got {n_frequencies!r}")
    check_road_size(length, n_frequencies)
    if not isinstance(seed, int) or isinstance(seed, bool) or seed < 0:
        raise ParameterError(f"iso8608 seed must be a whole number >= 0, got {seed!r}")
    if spacing not in ROAD_SPACINGS:
        raise ParameterError(f"iso8608 spacing must be one of {', '.join(ROAD_SPACINGS)}, got {spacing!r}")
    lo, hi = _road_band(band, length)
    peaks = _road_peaks(peaks, speed)
    rule = _Density(lo, hi, spacing, [(f / speed, w / speed) for f, w in peaks])
    nodes = rule.quantile((np.arange(n_frequencies) + 0.5) / n_frequencies)
    weights = 1.0 / (n_frequencies * rule.density(nodes))        # midpoint rule in the CDF variable
    amplitude = np.sqrt(2 * gd0 * (nodes / ISO8608_N0) ** -2.0 * weights)
    edges = rule.quantile(np.arange(n_frequencies + 1) / n_frequencies)
    rng = np.random.default_rng(seed)
    comps = [Sine(amplitude=float(A), frequency=float(n * speed), phase=float(rng.uniform(0, 2 * math.pi)))
             for A, n in zip(amplitude, nodes)]
    return RoadProfile(components=comps, road_class=road_class.upper(), speed=speed, edges=tuple(edges.tolist()),
                       spacing=spacing, length=length, seed=seed, peaks=tuple(peaks))


def _road_band(band: Sequence[float], length: float) -> tuple[float, float]:
    """(n_lo, n_hi) [cycles/m]: the band, its lower end raised to 1 / length."""
    try:
        lo, hi = (_finite(x, "iso8608 band") for x in band)
    except (TypeError, ValueError):
        raise ParameterError(f"iso8608 band must be two spatial frequencies (lo, hi) in cycles/m, "
                             f"got {band!r}") from None
    lo = max(lo, 1.0 / length)
    if not 0 < lo < hi:
        raise ParameterError(f"iso8608 band must satisfy 0 < lo < hi (cycles/m, lo raised to 1/length = "
                             f"{1.0 / length:g}), got ({band[0]}, {band[1]})")
    return lo, hi


def _road_peaks(peaks: Sequence[tuple[float, float]], speed: float) -> list[tuple[float, float]]:
    """Validated (f [Hz], half width [Hz]) pairs, the width at least 1e-4 f."""
    out = []
    for p in peaks:
        try:
            f, w = (_finite(x, "iso8608 peak") for x in p)
        except (TypeError, ValueError):
            raise ParameterError(f"iso8608 peaks are (frequency Hz, half width Hz) pairs, got {p!r}") from None
        if f <= 0 or w < 0:
            raise ParameterError(f"iso8608 peak ({f}, {w}): the frequency must be > 0 and the half width >= 0")
        out.append((f, max(w, 1e-4 * f)))
    return out


class _Density:
    """The node density rho(n) over [lo, hi] (cycles/m) of a spacing and its quantile
    function: 'linear' uniform, 'log' log-uniform, 'adaptive' (1 - PEAK_SHARE) log-uniform plus
    PEAK_SHARE shared among Cauchy densities (centre c, half width g, cut to the band) at the
    peaks, so a resonance of width g gets sines packed at its own scale."""

    def __init__(self, lo: float, hi: float, spacing: str, peaks: Sequence[tuple[float, float]]):
        self.lo, self.hi, self.spacing = lo, hi, spacing
        inside = [(c, g) for c, g in peaks if lo < c < hi] if spacing == "adaptive" else []
        self.share = PEAK_SHARE if inside else 0.0
        self.c = np.array([p[0] for p in inside])[:, None]
        self.g = np.array([p[1] for p in inside])[:, None]
        self.a_lo, self.a_hi = np.arctan((lo - self.c) / self.g), np.arctan((hi - self.c) / self.g)

    def density(self, n: np.ndarray) -> np.ndarray:
        if self.spacing == "linear":
            return np.full(n.shape, 1.0 / (self.hi - self.lo))
        out = (1 - self.share) / (n * math.log(self.hi / self.lo))
        if self.share:
            cauchy = self.g / ((n[None, :] - self.c) ** 2 + self.g ** 2) / (self.a_hi - self.a_lo)
            out = out + self.share * cauchy.mean(axis=0)
        return out

    def cdf(self, n: np.ndarray) -> np.ndarray:
        out = (1 - self.share) * np.log(n / self.lo) / math.log(self.hi / self.lo)
        if self.share:
            peak = (np.arctan((n[None, :] - self.c) / self.g) - self.a_lo) / (self.a_hi - self.a_lo)
            out = out + self.share * peak.mean(axis=0)
        return out

    def quantile(self, u: np.ndarray) -> np.ndarray:
        """n with CDF(n) = u (closed form for linear and log, bisection in log n otherwise)."""
        if self.spacing == "linear":
            out = self.lo + (self.hi - self.lo) * u
        elif not self.share:
            out = np.exp(math.log(self.lo) + math.log(self.hi / self.lo) * u)
        else:
            left, right = np.full(u.shape, math.log(self.lo)), np.full(u.shape, math.log(self.hi))
            for _ in range(64):
                mid = 0.5 * (left + right)
                below = self.cdf(np.exp(mid)) < u
                left, right = np.where(below, mid, left), np.where(below, right, mid)
            out = np.exp(0.5 * (left + right))
        return np.clip(out, self.lo, self.hi)
