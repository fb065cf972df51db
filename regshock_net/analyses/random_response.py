"""Response of a linear network to a stationary random road (ISO 8608), without time simulation.

Spectral route (``random_response``): the road enters through one displacement or velocity
source with one-sided PSD G_u(f) in the source's own variable, G_u(f) = G_d(f / V) / V for a
displacement (f = n V, n in cycles/m) and (2 pi f)^2 G_d(f / V) / V for a velocity. With H_Q
the exact transfer function from the source's waveform to a quantity Q,

    mean power of a branch   P = int Re(H_across(f) conj(H_flow(f))) G_u(f) df
    mean square of Q         E[Q^2] = int |H_Q(f)|^2 G_u(f) df,

integrated over the band in log frequency by an adaptive Gauss-Legendre rule whose first
breakpoints are the network's poles (each resonance cut at its own half width).

Closed form (``white_road_response``): the (n/n0)^-2 ISO profile has a white vertical velocity,
G_v = (2 pi n0)^2 G_d(n0) V one-sided, i.e. intensity q = G_v / 2. With the source's across
a(t) white and dx/dt = A x + B a, the state covariance solves A P + P A^T + B q B^T = 0, the
variance of y = C x is C P C^T, and E[x a] = B q / 2 (the white input's half jump), so
E[f u] for f = c_f x + d_f a, u = c_u x + d_u a is c_f P c_u^T + (c_f B d_u + d_f c_u B) q / 2.

Sine roads (``road_for``, ``multisine_means``, ``road_convergence``): a random-phase multisine
on a linear network has the long-run mean sum_k of each sine's own mean (cross terms average
out), so its sine set is a quadrature rule for the spectral integral; ``road_for`` packs the
sines where the network's poles are, and the convergence figure is the same metric from half
as many sines.

Quantities: ``NODE``, ``NODE.x``, ``BRANCH.flow``, ``BRANCH.across`` as everywhere, and
``NODE.a`` (alias ``NODE.acceleration``), the derivative of the node's across. Frequencies in
Hz, spatial frequencies in cycles/m, powers in W.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Callable, Iterable, Mapping, Sequence

import numpy as np

from ..core.errors import AnalysisError, TopologyError
from ..core.network import as_network
from ..core.quantities import ACCELERATION_WHATS, resolve_quantity, split_metric_name
from ..core.waveforms import (ISO8608_BAND, ISO8608_N0, ROAD_SOURCES, RoadProfile, iso8608, iso8608_psd,
                              iso8608_roughness, iso8608_velocity_psd)
from ..sim.model import Model
from .frequency import FrequencyAnalysis

__all__ = ["RandomResponse", "random_response", "white_road_response", "road_for", "road_peaks",
           "multisine_means", "road_convergence", "ROAD_SOURCES"]

_GL = [np.polynomial.legendre.leggauss(k) for k in (10, 20)]      # the rule and its check
MAX_INTERVALS = 20000


@dataclass
class RandomResponse:
    """Mean powers [W] and RMS values of a linear network on a stationary road.

    ``mean_power``: every element (sources deliver: negative) and, under its own name, every
    macro; ``rms``: the requested quantities (inf where white input makes them unbounded);
    ``error``: estimated relative quadrature error of the spectral integral (0 for the
    closed form); ``convergence``: the sine road's long-run values from N and N/2 sines.
    """
    model: str
    source: str
    road_class: str
    speed: float
    band: tuple[float, float]                   # [cycles/m]
    method: str                                 # 'spectral' or 'lyapunov'
    mean_power: dict[str, float]
    rms: dict[str, float]
    error: float = 0.0
    convergence: dict | None = None
    input: str = "displacement"
    notes: list[str] = field(default_factory=list)

    @property
    def band_hz(self) -> tuple[float, float]:
        return self.band[0] * self.speed, self.band[1] * self.speed

    @property
    def dissipated(self) -> float:
        """Total mean power absorbed by the primitive elements that absorb it [W]."""
        return sum(p for name, p in self.mean_power.items() if name in self._primitive and p > 0)

    _primitive: set = field(default_factory=set, repr=False)

    def to_json(self) -> dict:
        """A JSON-ready dict (non-finite numbers as null)."""
        clean = lambda v: float(v) if math.isfinite(v) else None  # noqa: E731
        return {"model": self.model, "method": self.method, "source": self.source, "input": self.input,
                "road": {"class": self.road_class, "speed": self.speed, "roughness": iso8608_roughness(self.road_class),
                         "band": list(self.band), "band_hz": list(self.band_hz)},
                "elements": {k: {"mean_power": clean(v)} for k, v in self.mean_power.items()},
                "rms": {k: clean(v) for k, v in self.rms.items()},
                "dissipated": clean(self.dissipated), "relative_error": self.error,
                "convergence": self.convergence, "notes": list(self.notes)}


# --- the road source and its parameters ----------------------------------------------------------

def _road_source(elements: Sequence, source: str | None):
    """(element, derivative) of the source carrying the road: the one named, else the one
    displacement / velocity source with an ISO 8608 waveform, else the only such source."""
    by_name = {e.name: e for e in elements}
    candidates = [e for e in elements if e.type_name in ROAD_SOURCES]
    if source is not None:
        el = by_name.get(source)
        if el is None:
            raise AnalysisError(f"road source '{source}': no such element; road sources here: "
                                f"{', '.join(e.name for e in candidates) or 'none'}")
        if el.type_name not in ROAD_SOURCES:
            raise AnalysisError(f"road source '{source}' is a {el.type_name}; a road drives a displacement_source "
                                f"(the tyre's contact point) or a velocity_source")
        return el, ROAD_SOURCES[el.type_name]
    roads = [e for e in candidates if isinstance(e.waveform, RoadProfile)]
    pick = roads if roads else candidates
    if len(pick) != 1:
        raise AnalysisError(f"name the road source (source=...): {'road sources' if pick else 'none of the'} "
                            f"{', '.join(e.name for e in pick) or 'elements is a displacement or velocity source'}")
    return pick[0], ROAD_SOURCES[pick[0].type_name]


def _road_parameters(el, derivative: int, road_class: str | None, speed: float | None,
                     band: Sequence[float] | None) -> tuple[str, float, tuple[float, float], RoadProfile | None]:
    """(class, speed [m/s], band [cycles/m], the source's road waveform or None)."""
    road = el.waveform if isinstance(el.waveform, RoadProfile) else None
    if road is not None and road.derivative != derivative:
        want = "iso8608(...).velocity()" if derivative else "the height profile iso8608(...)"
        raise AnalysisError(f"source '{el.name}' is a {el.type_name} but its road waveform is the road's "
                            f"{'velocity' if road.derivative else 'height'}; give it {want}", element=el.name)
    road_class = road_class or (road.road_class if road else None)
    speed = speed if speed is not None else (road.speed if road else None)
    if road_class is None or speed is None:
        raise AnalysisError(f"source '{el.name}' carries no ISO 8608 road: give the road class and the speed")
    iso8608_roughness(road_class)
    if not (isinstance(speed, (int, float)) and math.isfinite(speed) and speed > 0):
        raise AnalysisError(f"vehicle speed must be a positive number of m/s, got {speed!r}")
    band = tuple(band) if band is not None else (road.band if road else ISO8608_BAND)
    if len(band) != 2 or not all(math.isfinite(float(b)) for b in band) or not 0 < band[0] < band[1]:
        raise AnalysisError(f"band must be (lo, hi) spatial frequencies in cycles/m with 0 < lo < hi, got {band!r}")
    return road_class.upper(), float(speed), (float(band[0]), float(band[1])), road


def _linear_analysis(network, mode, overrides) -> FrequencyAnalysis:
    fa = FrequencyAnalysis(network, mode, overrides)
    switches = [e.name for e in fa.all_elements if e.switching]
    if switches and not mode:
        raise AnalysisError(f"random_response needs a linear network: '{fa.network.name}' switches "
                            f"({', '.join(switches[:6])}); give mode={{...}} (--mode NAME=on|off,...) to analyse "
                            f"one mode, or simulate the road in time")
    return fa


# --- poles --------------------------------------------------------------------------------------

def _model(network, overrides) -> Model:
    """A Model of a Network, netlist or Model (a Model is reused unless overrides are given)."""
    if isinstance(network, Model) and not overrides:
        return network
    return Model(as_network(network), overrides)


def road_peaks(network, mode: Mapping[str, str] | None = None, overrides: Mapping[str, float] | None = None
               ) -> list[tuple[float, float]]:
    """(damped frequency [Hz], half width [Hz]) of every underdamped pole of the network:
    of the mode given, else of every mode the network can take (up to 16 combinations; more
    switches: all on and all at rest)."""
    model = _model(network, overrides)
    if mode:
        keys = [model.mode_key(mode)]
    else:
        states = [s.modes() for s in model.switches]
        if math.prod(len(s) for s in states) <= 16:
            import itertools
            keys = [tuple(sorted(zip((s.name for s in model.switches), combo)))
                    for combo in itertools.product(*states)]
        else:
            keys = [model.mode_key(None), model.mode_key({s.name: s.rest_state() for s in model.switches})]
    out: set[tuple[float, float]] = set()
    for key in keys:
        try:
            A = model.numeric(key).A
        except TopologyError:
            continue
        for lam in np.linalg.eigvals(A) if A.size else ():
            if lam.imag > 1e-9 * abs(lam) and lam.real < 0:
                out.add((round(float(lam.imag) / (2 * math.pi), 12), round(float(-lam.real) / (2 * math.pi), 12)))
    return sorted(out)


# --- transfer functions ------------------------------------------------------------------------

def _responses(fa: FrequencyAnalysis, source: str, quantities: Sequence[str]):
    """([(branch, element, H_across, H_flow)], [(quantity, H, times s?)])."""
    branches = [(b.name, b.element, fa.transfer(source, f"{b.name}.across"), fa.transfer(source, f"{b.name}.flow"))
                for b in fa.branches]
    outs = []
    for q in quantities:
        acc = resolve_quantity(q, fa.nodes, whats=ACCELERATION_WHATS)
        acc = acc.subject if acc is not None and acc.what else None
        try:
            outs.append((q, fa.transfer(source, acc or q), acc is not None))
        except AnalysisError as exc:
            raise AnalysisError(f"quantity '{q}': {exc.message.replace('--output: ', '')} (or NODE.a for an "
                                f"acceleration)") from None
    return branches, outs


def _integrand(branches, outs, psd: Callable[[np.ndarray], np.ndarray]) -> Callable[[np.ndarray], np.ndarray]:
    """f [Hz] -> rows: each branch's Re(H_a conj H_f) G_u, then each quantity's |H|^2 G_u."""
    def g(f: np.ndarray) -> np.ndarray:
        G = psd(f)
        rows = [np.real(ha.evaluate(f) * np.conj(hf.evaluate(f))) * G for _, _, ha, hf in branches]
        for _, h, acc in outs:
            v = h.evaluate(f) * (2j * math.pi * f if acc else 1.0)
            rows.append(np.abs(v) ** 2 * G)
        return np.array(rows).reshape(len(rows), -1)
    return g


def _log_edges(f_lo: float, f_hi: float, peaks: Iterable[tuple[float, float]]) -> np.ndarray:
    """Breakpoints in ln f: octaves, and each pole's centre and +-1, 3, 10, 30 half widths."""
    pts = list(np.linspace(math.log(f_lo), math.log(f_hi), max(2, int(math.log2(f_hi / f_lo)) + 2)))
    for fd, w in peaks:
        for k in (0, -30, -10, -3, -1, 1, 3, 10, 30):
            f = fd + k * w
            if f_lo < f < f_hi:
                pts.append(math.log(f))
    return np.unique(pts)


def _integrate(g: Callable[[np.ndarray], np.ndarray], edges: np.ndarray, groups: np.ndarray, rtol: float
               ) -> tuple[np.ndarray, float]:
    """int g(f) df over [e0, e_last] (edges in ln f), adaptively: each interval by 20-point
    Gauss-Legendre checked against 10 points, split until every component's error is within
    rtol of its group's scale. Returns (integrals, relative error estimate)."""
    a, b = edges[:-1], edges[1:]
    length = edges[-1] - edges[0]
    done, err = 0.0, 0.0
    for _ in range(60):
        est = []
        for x, w in _GL:
            u = 0.5 * (a + b)[:, None] + 0.5 * (b - a)[:, None] * x[None, :]
            f = np.exp(u)
            vals = g(f.ravel()).reshape(-1, *u.shape) * f
            est.append(((vals * w).sum(axis=2) * 0.5 * (b - a), (np.abs(vals) * w).sum(axis=2) * 0.5 * (b - a)))
        (coarse, _), (fine, magnitude) = est
        e = np.abs(fine - coarse)
        total = done + fine.sum(axis=1)
        scale = np.array([np.abs(total[groups == k]).max() for k in groups])
        scale = np.where(scale > 0, scale, 1e-300)
        # within its share of the tolerance, or at the rounding level of its own integrand
        ok = np.all((e <= rtol * scale[:, None] * ((b - a) / length)[None, :]) | (e <= 1e-13 * magnitude), axis=0)
        done = done + fine[:, ok].sum(axis=1)
        err = err + (e[:, ok] / scale[:, None]).sum(axis=1)
        if ok.all():
            return done, float(err.max(initial=0.0))
        if (~ok).sum() * 2 > MAX_INTERVALS:
            break
        mid = 0.5 * (a + b)[~ok]
        a, b = np.concatenate([a[~ok], mid]), np.concatenate([mid, b[~ok]])
    raise AnalysisError("the spectral integral does not converge (an undamped resonance inside the band?); "
                        "check the damping or narrow the band")


def _road_psd(road_class: str, speed: float, band: tuple[float, float], derivative: int):
    lo, hi = band[0] * speed, band[1] * speed

    def psd(f: np.ndarray) -> np.ndarray:
        g = iso8608_psd(road_class, f / speed) / speed * (2 * math.pi * f) ** (2 * derivative)
        return np.where((f >= lo) & (f <= hi), g, 0.0)
    return psd


def _collect(fa: FrequencyAnalysis, branches, values: np.ndarray) -> dict[str, float]:
    """Element (and macro) mean powers from branch values."""
    out: dict[str, float] = {e.name: 0.0 for e in fa.elements}
    for (_, element, _, _), v in zip(branches, values):
        out[element] += float(v)
    for macro, members in fa.macros.items():
        out[macro] = sum(out.get(m, 0.0) for m in members)
    return out


# --- public API --------------------------------------------------------------------------------

def random_response(network, source: str | None = None, *, road_class: str | None = None,
                    speed: float | None = None, band: Sequence[float] | None = None,
                    quantities: Sequence[str] = (), mode: Mapping[str, str] | str | None = None,
                    overrides: Mapping[str, float] | None = None, rtol: float = 1e-9,
                    convergence: bool = True) -> RandomResponse:
    """Mean power of every element and RMS of `quantities` of a linear network (or one
    `mode` of a switching one) on an ISO 8608 road, by spectral integration of its exact
    transfer functions. source: the displacement / velocity source of the road (default: the
    one with an iso8608 waveform); road_class A-H and speed [m/s] default to that waveform's;
    band [cycles/m] to its band (ISO 8608: 0.011 to 2.83). With ``convergence`` the result
    also holds the long-run values of the sine road on the source (or, without one, of
    ``road_for``'s default road) from N and N/2 sines."""
    fa = _linear_analysis(network, mode, overrides)
    el, derivative = _road_source(fa.elements, source)
    road_class, speed, band, road = _road_parameters(el, derivative, road_class, speed, band)
    branches, outs = _responses(fa, el.name, list(quantities))
    peaks = road_peaks(fa.network, fa.mode if mode else None, overrides)
    g = _integrand(branches, outs, _road_psd(road_class, speed, band, derivative))
    groups = np.array([0] * len(branches) + list(range(1, len(outs) + 1)))
    values, error = _integrate(g, _log_edges(band[0] * speed, band[1] * speed, peaks), groups, rtol)
    powers = _collect(fa, branches, values[:len(branches)])
    rms = {q: float(math.sqrt(max(v, 0.0))) for (q, _, _), v in zip(outs, values[len(branches):])}
    result = RandomResponse(fa.network.name, el.name, road_class, speed, band, "spectral", powers, rms, error,
                            input="velocity" if derivative else "displacement",
                            _primitive={e.name for e in fa.elements})
    if convergence:
        if road is None:
            road = road_for(fa.network, road_class, speed, source=el.name, band=band,
                            mode=fa.mode if mode else None, overrides=overrides)
        sines = iso8608(road_class, speed, road.length, road.seed, road.n_frequencies, band, road.spacing, road.peaks)
        result.convergence = _convergence(fa, branches, outs, sines.velocity() if derivative else sines, result)
    return result


def multisine_means(fa: FrequencyAnalysis, branches, outs, waveform) -> tuple[dict[str, float], dict[str, float]]:
    """Long-run (mean power per element, RMS per quantity) of a multisine on the source of
    `branches` (from ``_responses``): each sine's own mean, summed (exact for linear networks)."""
    sines, _ = waveform.terms()
    f = np.array([s.omega for s in sines]) / (2 * math.pi)
    a2 = np.array([0.5 * s.amplitude ** 2 for s in sines])
    vals = _integrand(branches, outs, lambda x: a2)(f).sum(axis=1)
    powers = _collect(fa, branches, vals[:len(branches)])
    return powers, {q: float(math.sqrt(max(v, 0.0))) for (q, _, _), v in zip(outs, vals[len(branches):])}


def _convergence(fa, branches, outs, road: RoadProfile, exact: RandomResponse) -> dict:
    """The road's long-run values from N and N/2 sines, and how far they sit from the
    spectral values (relative to the largest power, and to each RMS)."""
    n = road.n_frequencies
    full = multisine_means(fa, branches, outs, road)
    half = multisine_means(fa, branches, outs, road.with_n_frequencies(max(1, n // 2))) if n > 1 else full
    p_scale = max((abs(v) for v in exact.mean_power.values()), default=0.0) or 1.0

    def rel(a: dict, b: dict, scale=None) -> float:
        return max((abs(a[k] - b[k]) / (scale or abs(b[k]) or 1.0) for k in b), default=0.0)
    return {"n_frequencies": n, "half": max(1, n // 2), "spacing": road.spacing,
            "mean_power": {k: [full[0][k], half[0][k]] for k in full[0]},
            "rms": {k: [full[1][k], half[1][k]] for k in full[1]},
            "relative_change": max(rel(full[0], half[0], p_scale), rel(full[1], half[1])),
            "relative_error": max(rel(full[0], exact.mean_power, p_scale), rel(full[1], exact.rms))}


def road_for(network, road_class: str, speed: float, *, source: str | None = None, n_frequencies: int = 200,
             length: float = 100.0, seed: int = 0, band: Sequence[float] = ISO8608_BAND,
             spacing: str = "adaptive", mode: Mapping[str, str] | None = None,
             overrides: Mapping[str, float] | None = None) -> RoadProfile:
    """An ISO 8608 road for `network`'s road source: sines packed at the network's poles
    (spacing 'adaptive', see ``road_peaks``), the height for a displacement source and the
    velocity for a velocity source."""
    model = _model(network, overrides)
    el, derivative = _road_source(model.elements, source)
    peaks = road_peaks(model, mode) if spacing == "adaptive" else ()
    road = iso8608(road_class, speed, length, seed, n_frequencies, tuple(band), spacing, peaks)
    return road.velocity() if derivative else road


def road_convergence(network, metrics: Sequence[str | Callable] = (), *, source: str | None = None,
                     t_end: float | None = None, average_from: float | None = None,
                     overrides: Mapping[str, float] | None = None) -> dict:
    """The convergence figure of a road-driven result: `metrics` from the road on the source
    (N sines) and from the same road with N/2 sines. t_end None: the exact long-run means of
    a linear network ('ELEMENT.mean_power' or 'Q.rms'); with t_end: two time simulations
    (any network), a metric being 'ELEMENT.mean_power', 'Q.rms', 'Q.mean' or a callable of
    the Result. Returns {"n_frequencies", "half", "metrics": {name: {"value", "half",
    "relative_change"}}}."""
    model = _model(network, overrides)
    el, _ = _road_source(model.elements, source)
    road = el.waveform
    if not isinstance(road, RoadProfile):
        raise AnalysisError(f"source '{el.name}' carries no ISO 8608 road (use road: or an iso8608 waveform)")
    half_road = road.with_n_frequencies(max(1, road.n_frequencies // 2))
    names = [m if isinstance(m, str) else getattr(m, "__name__", "metric") for m in metrics]
    values = [_metric_values(model, el, w, metrics, t_end, average_from) for w in (road, half_road)]
    out = {}
    for name, v, h in zip(names, *values):
        out[name] = {"value": v, "half": h, "relative_change": abs(v - h) / abs(v) if v else abs(h)}
    return {"n_frequencies": road.n_frequencies, "half": half_road.n_frequencies, "metrics": out}


def _metric_values(model: Model, el, waveform, metrics, t_end, average_from) -> list[float]:
    """The metrics with `waveform` on source `el` (restored afterwards)."""
    original, el.waveform = el.waveform, waveform
    overrides = {str(k): v for k, v in model.env.items()}
    try:
        if t_end is not None:
            from .results import simulate
            result = simulate(model.network, t_end, average_from=average_from, overrides=overrides)
            return [float(m(result)) if callable(m) else _result_metric(result, m) for m in metrics]
        fa = _linear_analysis(model.network, None, overrides)
        if any(not isinstance(m, str) for m in metrics):
            raise AnalysisError("without t_end, metrics are names ('ELEMENT.mean_power', 'Q.rms')")
        rms_of = [m.subject for m in map(split_metric_name, metrics) if m is not None and m.stat == "rms"]
        powers, rms = multisine_means(fa, *_responses(fa, el.name, rms_of), waveform)
        known = {**{f"{k}.mean_power": v for k, v in powers.items()}, **{f"{k}.rms": v for k, v in rms.items()}}
        missing = [m for m in metrics if m not in known]
        if missing:
            raise AnalysisError(f"metric '{missing[0]}': use ELEMENT.mean_power or QUANTITY.rms")
        return [known[m] for m in metrics]
    finally:
        el.waveform = original


def _result_metric(result, metric: str) -> float:
    m = split_metric_name(metric, ("mean_power", "rms", "mean"))
    if m is not None and m.stat == "mean_power":
        return result.mean_power(m.subject)
    if m is not None:
        return getattr(result, m.stat)(m.subject)
    raise AnalysisError(f"metric '{metric}': use ELEMENT.mean_power, QUANTITY.rms or QUANTITY.mean")


# --- the closed form for a white road velocity ---------------------------------------------------

def white_road_response(network, source: str | None = None, *, road_class: str | None = None,
                        speed: float | None = None, quantities: Sequence[str] = (),
                        mode: Mapping[str, str] | None = None,
                        overrides: Mapping[str, float] | None = None) -> RandomResponse:
    """The same results for the unbounded ISO profile (white road velocity, G_v =
    (2 pi n0)^2 G_d(n0) V) in closed form, from the Lyapunov equation of the state equations
    (module doc). A quantity with white feedthrough reads inf; one that needs the road's
    height (a random walk) or its derivative is an AnalysisError."""
    model = _model(network, overrides)
    if model.switches and not mode:
        raise AnalysisError(f"white_road_response needs a linear network: '{model.network.name}' switches; "
                            f"give mode={{...}} to analyse one mode")
    el, derivative = _road_source(model.elements, source)
    road_class, speed, _, _ = _road_parameters(el, derivative, road_class, speed, None)
    num = model.numeric(model.mode_key(mode))
    q = iso8608_velocity_psd(road_class, speed) / 2          # two-sided intensity [m^2/s^2 s]
    signal = model.default_branches(el)[0].signal
    linear, B, P = _white_moments(num, el.name, signal.order, model.coef(signal.scale), q)
    powers: dict[str, float] = {e.name: 0.0 for e in model.elements}
    for br in num.system.branches:
        cf, df = linear(f"{br.name}.flow")
        cu, du = linear(f"{br.name}.across")
        value = math.inf if df * du != 0 else cf @ P @ cu + ((cf @ B) * du + df * (cu @ B)) * q / 2
        powers[br.element] += float(value)
    for macro, members in model.macro_members.items():
        powers[macro] = sum(powers.get(m, 0.0) for m in members)
    rms = {}
    for name in quantities:
        c, d = linear(name)
        rms[name] = math.inf if d != 0 else float(math.sqrt(max(c @ P @ c, 0.0)))
    return RandomResponse(model.network.name, el.name, road_class, speed, (0.0, math.inf), "lyapunov", powers, rms,
                          input="velocity" if derivative else "displacement",
                          notes=[f"white road velocity, G_v = {2 * q:.6g} m^2/s^2/Hz (n0 = {ISO8608_N0} cycles/m)"],
                          _primitive={e.name for e in model.elements})


CHOP = 1e-12     # a term below this fraction of a quantity's largest term is rounding of an exact zero


def _white_moments(num, channel: str, order: int, scale: float, q: float):
    """(linear, B, P) for dx/dt = A x + B a, a the source's across, white of intensity q:
    P the state covariance, linear(name) = (row over the states, coefficient of a) of a
    quantity (NODE, BRANCH.flow/.across, NODE.a) with rounding dust removed, judged by each
    term's size: |c_i| sqrt(P_ii), and |d| sqrt(q omega_max) for the input."""
    from scipy.linalg import solve_continuous_lyapunov
    s, A = num.system, num.A
    n = s.n_states
    x_col = {s.known_index[("x", i)]: i for i in range(n)}

    def split(row: np.ndarray, what: str) -> tuple[np.ndarray, float]:
        c, d = np.zeros(n), 0.0
        for j, v in enumerate(row):
            lab = s.known_labels[j]
            if v == 0 or lab[0] != "w" and j not in x_col:
                continue
            if j in x_col:
                c[x_col[j]] += v
            elif lab[1] == channel and lab[2] == order:
                d += v / scale
            elif lab[1] == channel:
                raise AnalysisError(f"{what} depends on the road's {'height' if lab[2] < order else 'acceleration'}"
                                    f": unbounded under a white road velocity; use random_response over a band")
        return c, d
    B = np.array([split(num.row(("d", i)), "the network")[1] for i in range(n)])
    eig = np.linalg.eigvals(A) if n else np.zeros(0)
    if n and np.max(eig.real) >= 0:
        raise AnalysisError("the network has an undamped, unstable or free mode: no stationary response to a "
                            "white road")
    P = solve_continuous_lyapunov(A, -q * np.outer(B, B)) if n else np.zeros((0, 0))
    sigma = np.sqrt(np.clip(np.diag(P), 0.0, None))
    a_scale = math.sqrt(q * max(np.abs(eig).max(initial=0.0), 1e-300))

    def chop(c: np.ndarray, d: float) -> tuple[np.ndarray, float]:
        mag = np.abs(c) * sigma
        ref = max(mag.max(initial=0.0), abs(d) * a_scale)
        return np.where(mag <= CHOP * ref, 0.0, c), (0.0 if abs(d) * a_scale <= CHOP * ref else d)

    def linear(name: str) -> tuple[np.ndarray, float]:
        acc = resolve_quantity(name, num.node_names, whats=ACCELERATION_WHATS)
        suffix = acc is not None and acc.what is not None
        row = num.row(("e", acc.subject)) if suffix else num.quantity_row(name)
        if row is None:
            raise AnalysisError(f"no quantity '{name}' for the white-road closed form; use NODE, NODE.a, "
                                f"BRANCH.flow or BRANCH.across")
        c, d = chop(*split(row, name))
        if suffix:
            if d != 0:
                return np.zeros(n), math.inf
            c, d = chop(c @ A, float(c @ B))
        return c, d
    return linear, B, P
