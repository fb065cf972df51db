"""One road seen by several wheels: a wheel behind another, and the parallel track of the other
side of the car, both exact on a road that is a sum of sines.

- **Delay.** A wheel a distance d behind another sees its road d / V later: z(t - d / V). On a
  sum of sines that is a phase shift of every sine, -2 pi f d / V = -2 pi n d (n its spatial
  frequency), exact at every time.
- **Two tracks.** The left and right wheel paths of a road are random processes with the same
  PSD G(n), correlated through a coherence gamma(n) (their co-spectrum is gamma G). The right
  track is the left one's sines with phases phi_k + s_k arccos(gamma(n_k)), s_k = +-1 drawn at
  random: each track keeps the sines' amplitudes, so each has the road's PSD as exactly as the
  left one does; the co-spectrum of every sine pair is gamma(n_k) times its power, exactly; the
  quad-spectrum +-sqrt(1 - gamma^2) has zero mean over the signs. So heave (the sum) and roll
  (the difference) get the exact PSDs 2 G (1 + gamma) and 2 G (1 - gamma).

Coherence models (``COHERENCE_MODELS``), track width B [m] between the wheel paths:

- ``isotropic``: the road surface is a homogeneous isotropic random field (Dodds and Robson
  1973; Robson 1979). For the ISO 8608 waviness w = 2 its two-dimensional spectrum goes as
  |k|^-3, and integrating it across the road gives, with x = 2 pi n B,
  gamma(n) = x K_1(x) (K_1 the modified Bessel function of the second kind; gamma -> 1 as
  n B -> 0, 0.39 at n B = 0.25, 0.63 at n = 0.1 cycles/m for B = 1.5 m).
- ``independent``: gamma = 0 (two unrelated tracks); ``identical``: gamma = 1 (no roll input).
"""
from __future__ import annotations

import math

import numpy as np

from .errors import ParameterError
from .waveforms import RoadProfile

COHERENCE_MODELS = ("isotropic", "independent", "identical")


def track_coherence(model: str, n, track_width: float) -> np.ndarray:
    """Coherence gamma(n) (real, in [0, 1]) between two wheel paths `track_width` [m] apart at
    spatial frequencies n [cycles/m] under coherence `model`."""
    n = np.asarray(n, dtype=float)
    if model == "independent":
        return np.zeros_like(n)
    if model == "identical":
        return np.ones_like(n)
    if model != "isotropic":
        raise ParameterError(f"coherence model must be one of {', '.join(COHERENCE_MODELS)}, got {model!r}")
    if not track_width > 0 or not math.isfinite(track_width):
        raise ParameterError(f"track width must be > 0 [m], got {track_width!r}")
    import scipy.special            # here: a netlist that only reads a road need not load it (start-up)
    x = 2 * math.pi * n * track_width
    with np.errstate(invalid="ignore", over="ignore"):
        out = np.where(x > 0, x * scipy.special.k1(np.where(x > 0, x, 1.0)), 1.0)
    return np.clip(out, 0.0, 1.0)


def delayed(road: RoadProfile, distance: float) -> RoadProfile:
    """The road a wheel `distance` [m] behind sees: z(t - distance / V), every sine's phase
    shifted by -2 pi f distance / V."""
    if not math.isfinite(distance):
        raise ParameterError(f"road distance must be finite [m], got {distance!r}")
    lag = distance / road.speed
    comps = [type(c)(amplitude=c.amplitude, frequency=c.frequency, phase=c.phase - 2 * math.pi * c.frequency * lag)
             for c in road.components]
    return _like(road, comps)


def parallel_track(road: RoadProfile, track_width: float, model: str = "isotropic") -> RoadProfile:
    """The other wheel path of `road`, `track_width` [m] to its side, with coherence `model`:
    the same sines, phases phi_k + s_k arccos(gamma(n_k)) with random signs s_k (from the
    road's seed)."""
    gamma = track_coherence(model, road.spatial_frequencies(), track_width)
    signs = np.random.default_rng([road.seed, 8608]).choice([-1.0, 1.0], size=len(road.components))
    comps = [type(c)(amplitude=c.amplitude, frequency=c.frequency, phase=c.phase + s * math.acos(g))
             for c, s, g in zip(road.components, signs, gamma)]
    return _like(road, comps)


def co_spectrum_ratio(left: RoadProfile, right: RoadProfile) -> np.ndarray:
    """Per sine pair, the co-spectrum over the power, cos(phi_right - phi_left), after checking
    that the two tracks have the same sines (frequencies and amplitudes)."""
    if len(left.components) != len(right.components) or any(
            a.frequency != b.frequency or a.amplitude != b.amplitude for a, b in zip(left.components, right.components)):
        raise ParameterError("the two tracks do not share their sines (frequencies and amplitudes)")
    return np.array([math.cos(b.phase - a.phase) for a, b in zip(left.components, right.components)])


def _like(road: RoadProfile, components: list) -> RoadProfile:
    fields = {k: getattr(road, k) for k in ("road_class", "speed", "edges", "derivative", "spacing", "length",
                                            "seed", "peaks", "offset")}
    return RoadProfile(components=components, **fields)

