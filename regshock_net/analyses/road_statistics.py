"""Confidence intervals of a road-driven run's window statistics (issue 23 item 4).

A window mean over [t0, t1] of a random-phase multisine road is a random variable: the sines'
cross terms do not average out in a finite window. For the value the road's PSD dictates (the
ensemble, spectral value) a run gives ``value +- (1.96 sigma + q)``:

- sigma, the scatter of the window mean over the road's random phases. On a linear network it is
  exact from the sine amplitudes: with flow and across phasors F_k = A_k H_f(i w_k) and
  U_k = A_k H_u(i w_k) and S(W) = (1/T) int_{t0}^{t1} e^{iWt} dt, the window mean of p = f u is
  Re sum_jk (1/2) F_j conj(U_k) S(w_j - w_k) e^{i(th_j - th_k)} + Re sum_jk (1/2) F_j U_k
  S(w_j + w_k) e^{i(th_j + th_k)}; its diagonal is the sines' own mean, every other phase
  combination is uniform and uncorrelated with the rest, so the variance is the sum of |c|^2 / 2
  over the pairs (the two orders of a pair added first). The start from rest is not in it: the
  window should begin once it has died out. Where the network switches: batch means, the window
  cut into BATCHES equal parts, sigma their standard error and 2.262 (Student t, 9 degrees of
  freedom) in place of 1.96. A linear network on a road of several sources (delayed wheel paths,
  two tracks) gets batch means too: the exact form above reads one source's transfer functions.
- q, the road's quadrature error: |Q_N - Q_N/2|, the same long-run value from the road's N sines
  and from N/2 (random_response's convergence figure). Where the network switches there is no
  long-run closed form: a second run on the road of N/2 sines (same class, speed, seed, spacing)
  gives its window mean m_N/2 with its batch-means error, and q is the part of |m_N - m_N/2| that
  the two runs' scatter does not explain: max(0, |m_N - m_N/2| - 2.262 sqrt(se_N^2 + se_N/2^2));
  ``convergence`` then holds the two window means [m_N, m_N/2] (``quadrature=False`` skips the
  second run and reports q as None; so does a road on several sources, ``single_road``).

For a RMS the interval is that of the mean square, square-rooted. An interval wider than
WIDE (10 %) of the value of an element that moves a tenth or more of the largest mean power
says the window is too short for the road: ``advice`` says so.
"""
from __future__ import annotations

import copy
import math
from dataclasses import dataclass, field
from typing import Sequence

import numpy as np

from ..core.waveforms import RoadProfile
from .results import Result

Z95 = 1.959963984540054         # two-sided 95 % normal quantile
BATCHES = 10
T95_9 = 2.2621571627409915      # two-sided 95 % Student t quantile, 9 degrees of freedom
WIDE = 0.10                     # an interval wider than this fraction of the value: too short a window


@dataclass
class RoadStatistics:
    """95 % intervals of a road-driven run: ``mean_power`` {element: [lo, hi]} [W], ``rms``
    {quantity: [lo, hi]}; ``sigma`` and ``quadrature`` per name (None where not computed),
    ``method`` ('random phases' or 'batch means'), the road's ``source`` and
    ``n_frequencies``, ``convergence`` {name: [Q_N, Q_N/2]} and ``advice`` lines."""
    source: str
    n_frequencies: int
    method: str
    window: tuple[float, float]
    mean_power: dict[str, list[float]] = field(default_factory=dict)
    rms: dict[str, list[float]] = field(default_factory=dict)
    sigma: dict[str, float] = field(default_factory=dict)
    quadrature: dict[str, float | None] = field(default_factory=dict)
    convergence: dict[str, list[float]] = field(default_factory=dict)
    advice: list[str] = field(default_factory=list)

    def half_width(self, name: str) -> float:
        """Half the width of the interval of an element's mean power [W]."""
        lo, hi = self.mean_power[name]
        return 0.5 * (hi - lo)

    def to_json(self) -> dict:
        return {"source": self.source, "n_frequencies": self.n_frequencies, "method": self.method,
                "window": list(self.window), "sigma": self.sigma, "quadrature": self.quadrature,
                "convergence": self.convergence, "advice": self.advice}


def road_source(model):
    """The element whose waveform is an ISO 8608 road (a RoadProfile), or None."""
    return next((el for el in model.network.flat_elements() if isinstance(el.waveform, RoadProfile)), None)


def road_statistics(result: Result, quantities: Sequence[str] | None = None,
                    quadrature: bool = True) -> RoadStatistics | None:
    """The 95 % intervals of `result`'s element mean powers and of the RMS of `quantities`
    (default: every node's across) over its window, when a road drives it; None otherwise.
    On a switching network `quadrature` runs the road of N/2 sines a second time (above)."""
    model = result.model
    el = road_source(model)
    if el is None or result.analysis != "transient":
        return None
    quantities = list(model.nodes) if quantities is None else list(quantities)
    w = result.window
    exact = not model.switches and single_road(model)     # one road source's transfer functions
    stats = RoadStatistics(el.name, el.waveform.n_frequencies, "random phases" if exact else
                           "batch means", (w.t0, w.t1))
    values = {n: e / (w.t1 - w.t0) for n, e in result.element_energies().items()}
    squares = {q: result.rms(q) ** 2 for q in quantities}
    if not exact:          # switching, or a road on several sources (delayed wheels, two tracks)
        sig_p, sig_q, z = _batch_sigmas(result, list(values), quantities)
        quad_p, quad_q = {n: None for n in values}, {q: None for q in quantities}
        if quadrature and single_road(model):
            quad_p, quad_q, stats.convergence = _switching_quadrature(result, values, squares, sig_p, sig_q)
    else:
        sig_p, sig_q, quad_p, quad_q, stats.convergence = _phase_sigmas(result, el, list(values), quantities)
        z = Z95
    for n, v in values.items():
        h = z * sig_p[n] + (quad_p[n] or 0.0)
        stats.mean_power[n], stats.sigma[n], stats.quadrature[n] = [v - h, v + h], sig_p[n], quad_p[n]
    for q, ms in squares.items():
        h = z * sig_q[q] + (quad_q[q] or 0.0)
        stats.rms[q] = [math.sqrt(max(ms - h, 0.0)), math.sqrt(ms + h)]
        stats.sigma[f"{q}.rms"], stats.quadrature[f"{q}.rms"] = sig_q[q], quad_q[q]
    stats.advice = _advice(stats, values)
    return stats


def _advice(stats: RoadStatistics, values: dict[str, float]) -> list[str]:
    """A line when the interval of an element that moves a tenth or more of the largest mean
    power (a source, a damper, a load: not a store, whose long-run mean is 0) is wider than WIDE
    of its value: the window is too short."""
    top = max((abs(v) for v in values.values()), default=0.0)
    wide = [(n, v) for n, v in values.items()
            if abs(v) >= 0.1 * top > 0 and stats.mean_power[n][1] - stats.mean_power[n][0] > 2 * WIDE * abs(v)]
    if not wide:
        return []
    shown = ", ".join(f"{n} {v:.4g} W ± {stats.half_width(n):.3g}" for n, v in wide)
    return [f"the 95 % interval is wider than {100 * WIDE:.0f} % of the value ({shown}): the window "
            f"[{stats.window[0]:g}, {stats.window[1]:g}] s is too short for this road; lengthen it (--t-end: the "
            f"scatter falls as 1/sqrt(window))"]


# --- linear networks: exact over the random phases -------------------------------------------------

def _window_factor(omega: np.ndarray, t0: float, t1: float) -> np.ndarray:
    """S(W) = (1/T) int_{t0}^{t1} e^{iWt} dt, elementwise (1 at W = 0)."""
    T = t1 - t0
    out = np.ones(omega.shape, dtype=complex)
    nz = np.abs(omega) * T > 1e-12
    W = omega[nz]
    out[nz] = (np.exp(1j * W * t1) - np.exp(1j * W * t0)) / (1j * W * T)
    return out


def phase_variance(F: np.ndarray, U: np.ndarray, omega: np.ndarray, t0: float, t1: float) -> float:
    """Variance over uniform random phases of the window mean of f u, f = Re sum F_k e^{i(w_k t +
    th_k)} and u the same with U (module docstring)."""
    S_diff = _window_factor(omega[:, None] - omega[None, :], t0, t1)
    S_sum = _window_factor(omega[:, None] + omega[None, :], t0, t1)
    M1 = 0.5 * F[:, None] * np.conj(U)[None, :] * S_diff
    M2 = 0.5 * F[:, None] * U[None, :] * S_sum
    upper = np.triu_indices(F.size, 1)
    c = M1[upper] + np.conj(M1.T[upper])
    d = M2[upper] + M2.T[upper]
    return float(0.5 * (np.sum(np.abs(c) ** 2) + np.sum(np.abs(d) ** 2) + np.sum(np.abs(np.diag(M2)) ** 2)))


def _phase_sigmas(result: Result, el, elements: list[str], quantities: list[str]):
    """(sigma per element, per quantity's mean square, quadrature per element, per quantity,
    convergence) of a linear network on the road of source `el`."""
    from .random_response import _linear_analysis, _responses, multisine_means
    model = result.model
    fa = _linear_analysis(model.network, None, {str(k): v for k, v in model.env.items()})
    branches, outs = _responses(fa, el.name, quantities)
    sines, _ = el.waveform.terms()
    omega = np.array([s.omega for s in sines])
    amp = np.array([s.amplitude for s in sines])
    f = omega / (2 * math.pi)
    w = result.window
    phasors: dict[str, list[tuple[np.ndarray, np.ndarray]]] = {}
    for _, element, h_across, h_flow in branches:
        phasors.setdefault(element, []).append((amp * h_flow.evaluate(f), amp * h_across.evaluate(f)))
    members = {**{e.name: [e.name] for e in fa.elements}, **fa.macros}
    sig_p = {}
    for n in elements:
        pairs = [p for m in members.get(n, [n]) for p in phasors.get(m, [])]
        sig_p[n] = math.sqrt(_summed_variance(pairs, omega, w.t0, w.t1)) if pairs else 0.0
    sig_q = {}
    for q, h, acc in outs:
        Y = amp * h.evaluate(f) * (1j * omega if acc else 1.0)
        sig_q[q] = math.sqrt(phase_variance(Y, Y, omega, w.t0, w.t1))
    full = multisine_means(fa, branches, outs, el.waveform)
    half = multisine_means(fa, branches, outs, el.waveform.with_n_frequencies(max(1, el.waveform.n_frequencies // 2)))
    quad_p = {n: abs(full[0].get(n, 0.0) - half[0].get(n, 0.0)) for n in elements}
    quad_q = {q: abs(full[1][q] ** 2 - half[1][q] ** 2) for q in quantities}
    convergence = {**{f"{n}.mean_power": [full[0].get(n, 0.0), half[0].get(n, 0.0)] for n in elements},
                   **{f"{q}.rms": [full[1][q], half[1][q]] for q in quantities}}
    return sig_p, sig_q, quad_p, quad_q, convergence


def _summed_variance(pairs, omega, t0, t1) -> float:
    """Variance of the window mean of a sum of f u products (an element's branches): the
    coefficients are added before squaring, as phase_variance does for one."""
    S_diff = _window_factor(omega[:, None] - omega[None, :], t0, t1)
    S_sum = _window_factor(omega[:, None] + omega[None, :], t0, t1)
    M1 = sum(0.5 * F[:, None] * np.conj(U)[None, :] for F, U in pairs) * S_diff
    M2 = sum(0.5 * F[:, None] * U[None, :] for F, U in pairs) * S_sum
    upper = np.triu_indices(omega.size, 1)
    c = M1[upper] + np.conj(M1.T[upper])
    d = M2[upper] + M2.T[upper]
    return float(0.5 * (np.sum(np.abs(c) ** 2) + np.sum(np.abs(d) ** 2) + np.sum(np.abs(np.diag(M2)) ** 2)))


# --- switching networks: batch means ---------------------------------------------------------------

def _batch_sigmas(result: Result, elements: list[str], quantities: list[str]):
    """(standard error per element's mean power, per quantity's mean square, the t quantile)
    from BATCHES equal parts of the window."""
    w = result.window
    edges = np.linspace(w.t0, w.t1, BATCHES + 1)
    macros = result.model.macro_members
    powers = {n: [] for n in elements}
    squares = {q: [] for q in quantities}
    for a, b in zip(edges[:-1], edges[1:]):
        part = result.trajectory.window(a, b)
        for n in elements:
            e = sum(part.energy.get(m, 0.0) for m in macros[n]) if n in macros else part.energy.get(n, 0.0)
            powers[n].append(e / (b - a))
        if quantities:
            moments = result.trajectory.window_moments(quantities, a, b)
            for q in quantities:
                squares[q].append(moments[q][1])
    se = lambda v: float(np.std(v, ddof=1) / math.sqrt(len(v)))  # noqa: E731
    return {n: se(v) for n, v in powers.items()}, {q: se(v) for q, v in squares.items()}, T95_9


def single_road(model) -> bool:
    """True when one source carries the road: a road on several sources (delayed wheel paths,
    two tracks) is not rebuilt from N/2 sines by ``RoadProfile.with_n_frequencies``, so its
    switching quadrature term is not computed (None)."""
    return sum(isinstance(getattr(el, "waveform", None), RoadProfile) for el in model.network.flat_elements()) == 1


def half_road_result(result: Result) -> Result:
    """The run of `result` again with every road source's sines halved (N/2: same class, speed,
    seed, band and spacing), the same values, window and points; the Models share a cache. The
    halved model is kept as the model's ``half_road_model`` (a snapshot of the disk cache holds
    it too, io.netlist_snapshot)."""
    from .results import simulate
    model = getattr(result.model, "half_road_model", None)
    if model is None:
        model = result.model.half_road_model = _half_road_model(result.model)
    return simulate(model, result.t_end, average_from=result.window.t0, points=result.points)


def _half_road_model(full):
    """The Model of ``half_road_result``: `full`'s network with every road's sines halved."""
    from ..core.network import Network
    from ..sim.model import Model
    net = full.network
    half = Network(net.name)
    for k, v in net.parameters.items():
        half.set_parameter(k, v, checked=False)           # as the netlist bound them (some feed the road alone)
    half.initial, half.derived = dict(net.initial), list(net.derived)
    for el in net.elements.values():
        if isinstance(getattr(el, "waveform", None), RoadProfile):
            el = copy.copy(el)
            el.waveform = el.waveform.with_n_frequencies(max(1, el.waveform.n_frequencies // 2))
        half.add(el)
    return Model(half, {str(k): v for k, v in full.env.items()}, cache=full.cache)


def _switching_quadrature(result: Result, values: dict, squares: dict, sig_p: dict, sig_q: dict):
    """(q per element, per quantity's mean square, convergence) of a switching network from the
    run on N/2 sines (module docstring)."""
    other = half_road_result(result)
    w = other.window
    half_p = {n: e / (w.t1 - w.t0) for n, e in other.element_energies().items()}
    half_q = {q: other.rms(q) ** 2 for q in squares}
    sig_hp, sig_hq, z = _batch_sigmas(other, list(half_p), list(squares))
    excess = lambda d, a, b: max(0.0, abs(d) - z * math.hypot(a, b))  # noqa: E731
    quad_p = {n: excess(v - half_p.get(n, 0.0), sig_p[n], sig_hp.get(n, 0.0)) for n, v in values.items()}
    quad_q = {q: excess(ms - half_q[q], sig_q[q], sig_hq[q]) for q, ms in squares.items()}
    convergence = {**{f"{n}.mean_power": [v, half_p.get(n, 0.0)] for n, v in values.items()},
                   **{f"{q}.rms": [math.sqrt(max(ms, 0.0)), math.sqrt(max(half_q[q], 0.0))]
                      for q, ms in squares.items()}}
    return quad_p, quad_q, convergence


# --- studies: the interval columns -------------------------------------------------------------------

CI_SUFFIXES = ("_ci95_lo", "_ci95_hi")
CONVERGENCE_SUFFIX = "_convergence"
INTERVAL_SUFFIXES = CI_SUFFIXES + (CONVERGENCE_SUFFIX,)
INTERVAL_STATS = ("mean_power", "rms")


def strip_interval_metrics(names: Sequence[str]) -> tuple[str, ...]:
    """The metric names without the interval columns ``METRIC_ci95_lo`` / ``_hi`` and the
    convergence column ``METRIC_convergence``."""
    return tuple(n for n in names if not n.endswith(INTERVAL_SUFFIXES))


def interval_metrics(model, analysis, names: Sequence[str]) -> tuple[str, ...]:
    """`names` with ``METRIC_ci95_lo``, ``METRIC_ci95_hi`` and ``METRIC_convergence`` (the
    road's convergence figure: the value from N sines minus the value from N/2, long-run values
    on a linear network, the two runs' window means where it switches) after each
    ELEMENT.mean_power and QUANTITY.rms when a road drives the model's transient."""
    from ..core.quantities import split_metric_name
    if road_source(model) is None or getattr(analysis, "type", None) != "transient":
        return tuple(names)
    out: list[str] = []
    for n in names:
        out.append(n)
        m = split_metric_name(n)
        if m is not None and m.stat in INTERVAL_STATS:
            out += [n + s for s in INTERVAL_SUFFIXES]
    return tuple(out)


def metric_values(result: Result, names: Sequence[str]) -> dict[str, float]:
    """{metric: value} of a result (analyses.metrics.metric_value), the interval columns from
    one ``road_statistics`` of the run."""
    from ..core.quantities import split_metric_name
    from .metrics import metric_value
    plain = strip_interval_metrics(names)
    energies = [m.subject for m in map(split_metric_name, plain) if m and m.stat in ("mean_power", "energy")]
    known = [n for n in energies if n in result.model.element_of or n in result.model.macro_members]
    if known:
        result.energies(known)           # in one pass over the window (its elements' rows alone, if pending)
    out = {n: metric_value(result, n) for n in plain}
    wanted = [n for n in names if n.endswith(INTERVAL_SUFFIXES)]
    if not wanted:
        return out
    bases = {n: n[:-len(next(x for x in INTERVAL_SUFFIXES if n.endswith(x)))] for n in wanted}
    metrics = {b: split_metric_name(b) for b in bases.values()}
    stats = road_statistics(result, sorted({m.subject for m in metrics.values() if m.stat == "rms"}))
    for n, base in bases.items():
        m = metrics[base]
        if stats is None:
            out[n] = math.nan
        elif n.endswith(CONVERGENCE_SUFFIX):
            pair = stats.convergence.get(base)
            out[n] = float(pair[0] - pair[1]) if pair else math.nan
        else:
            table = stats.mean_power if m.stat == "mean_power" else stats.rms
            out[n] = float(table[m.subject][0 if n.endswith(CI_SUFFIXES[0]) else 1])
    return out


# --- comfort: the weighted RMS ------------------------------------------------------------------------

def weighted_intervals(result: Result, node: str, weightings: Sequence[str] = ("Wk", "Wd")) -> dict[str, list[float]]:
    """{weighting: [lo, hi]}: 95 % intervals of the node's ISO 2631-1 weighted RMS acceleration
    [m/s^2] on a road-driven transient ({} without a road), by the method of ``road_statistics``:
    on a linear network the weighted acceleration's phasors A_k W(i w_k) i w_k H_v(i w_k), where
    it switches batch means of the weighted mean square over BATCHES parts of the window, plus
    the quadrature term from the run on N/2 sines (``road_statistics``)."""
    from .comfort import weighted_rms
    model = result.model
    el = road_source(model)
    if el is None or result.analysis != "transient":
        return {}
    w = result.window
    out = {}
    other = half_road_result(result) if model.switches and single_road(model) else None
    exact = not model.switches and single_road(model)
    for name in weightings:
        ms = weighted_rms(result, node, name) ** 2
        if not exact:
            se = _weighted_batch_error(result, node, name)
            h = T95_9 * se
            if other is not None:
                ms_half = weighted_rms(other, node, name) ** 2
                h += max(0.0, abs(ms - ms_half) - T95_9 * math.hypot(se, _weighted_batch_error(other, node, name)))
        else:
            h = Z95 * math.sqrt(_weighted_variance(result, el, node, name, w.t0, w.t1)) \
                + _weighted_quadrature(result, el, node, name)
        out[name] = [math.sqrt(max(ms - h, 0.0)), math.sqrt(ms + h)]
    return out


def _weighted_batch_error(result: Result, node: str, weighting: str) -> float:
    """Standard error of the weighted mean square from BATCHES equal parts of the window."""
    from .comfort import weighted_rms
    w = result.window
    edges = np.linspace(w.t0, w.t1, BATCHES + 1)
    parts = [weighted_rms(Result(result.trajectory, result.trajectory.window(a, b), result.analysis,
                                 points=result.points), node, weighting) ** 2 for a, b in zip(edges[:-1], edges[1:])]
    return float(np.std(parts, ddof=1) / math.sqrt(BATCHES))


def _weighted_phasors(result: Result, el, node: str, weighting: str, road) -> tuple[np.ndarray, np.ndarray]:
    from .random_response import _linear_analysis
    from .weighting import weighting_response
    model = result.model
    fa = _linear_analysis(model.network, None, {str(k): v for k, v in model.env.items()})
    sines, _ = road.terms()
    omega = np.array([s.omega for s in sines])
    f = omega / (2 * math.pi)
    h = fa.transfer(el.name, node).evaluate(f)
    amp = np.array([s.amplitude for s in sines])
    return amp * weighting_response(weighting, f) * 1j * omega * h, omega


def _weighted_variance(result, el, node, weighting, t0, t1) -> float:
    Y, omega = _weighted_phasors(result, el, node, weighting, el.waveform)
    return phase_variance(Y, Y, omega, t0, t1)


def _weighted_quadrature(result, el, node, weighting) -> float:
    """|Q_N - Q_N/2| of the weighted mean square (the long-run sums of N and N/2 sines)."""
    road = el.waveform
    full, _ = _weighted_phasors(result, el, node, weighting, road)
    half, _ = _weighted_phasors(result, el, node, weighting, road.with_n_frequencies(max(1, road.n_frequencies // 2)))
    return abs(0.5 * float(np.sum(np.abs(full) ** 2)) - 0.5 * float(np.sum(np.abs(half) ** 2)))
