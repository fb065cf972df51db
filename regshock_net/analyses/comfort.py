"""Ride comfort and handling metrics, computed on a Result's trajectory exactly.

Within a segment of a run the augmented state obeys dz/dt = M z exactly, so a node's velocity
c z, acceleration c M z and jerk c M^2 z are known in closed form. The ISO 2631-1 weighting
(A_f, B_f, C_f, 0; relative degree 3, see ``weighting``) is added as extra linear dynamics fed
by the node's velocity: dw/dt = A_f w + B_f c z, weighted acceleration C_f A_f w, which equals
W(s) applied to the acceleration (C_f B_f = 0) and keeps w continuous at every event, also where
the acceleration jumps. The window integrals of squares are exact (Van Loan on [[M, 0],
[B_f c, A_f]], the inputs' sines split off: sim.propagator). In a transient the filter starts
at rest at t = 0; in a steady state it starts on its own periodic orbit.

Peaks are the extremes of the exact solution (interval ends and the zeros of the derivative,
located on the exact Taylor series over short intervals: ``exact_signals``). VDV needs the
fourth power, which has no Van Loan form: it is 12-point Gauss-Legendre quadrature on those
intervals (the signal is smooth inside a segment), and the same quadrature of the square is
compared with the exact mean square (``vdv_check``, about 1e-13).

Jerk is reported over the smooth parts; where a clutch engages the acceleration jumps (the
jerk is an impulse there) and the largest jump in the window is ``accel_step``. Travel is the
relative displacement of a two-terminal element's nodes: for a spring its deflection f / k
(zero when unstressed), for other elements x_a - x_b from the positions at t = 0 (in a steady
state, whose positions are known only up to a constant, about its window mean).
"""
from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field
from typing import Callable

import numpy as np

from ..core.elements import GROUND, ROTATIONAL, TRANSLATIONAL
from ..core.laws import stored
from ..core.errors import AnalysisError
from ..sim import kernels
from ..sim.unsplit_pieces import MOMENT_RHO
from .exact_signals import Piece, Signal, has_nan, mean, mean_square, peak, power_integrals, signal_cache, window
from .contact_metrics import (STOP_TYPES, TYRE_TYPES, contacts, element_flow_row, linear_tyre_pull, stop_metrics,
                              tyre_metrics)
from .results import Result
from .weighting import comfort_band, weighting_filter

UNITS = {TRANSLATIONAL: {"accel": "m/s^2", "jerk": "m/s^3", "vdv": "m/s^1.75", "travel": "m", "load": "N"},
         ROTATIONAL: {"accel": "rad/s^2", "jerk": "rad/s^3", "vdv": "rad/s^1.75", "travel": "rad", "load": "N*m"}}
ELECTRICAL_UNITS = {"accel": "V/s", "jerk": "V/s^2", "vdv": "V*s^-0.75", "travel": "V*s", "load": "A"}


# --- subjects ---------------------------------------------------------------------------------

def _check_node(model, node: str, translational: bool = False) -> str:
    """The node's domain; AnalysisError naming the nodes if there is no such node."""
    if node not in model.node_index:
        raise AnalysisError(f"no node '{node}' (ground does not move); nodes: {', '.join(model.nodes)}")
    domain = model.network.node_domains(model.env)[node]
    if translational and domain != TRANSLATIONAL:
        raise AnalysisError(f"node '{node}' is {domain}: the ISO 2631-1 weightings Wk and Wd apply to a "
                            f"translational acceleration [m/s^2]; pick a translational node")
    return domain


def _two_terminal(model) -> dict[str, list[str]]:
    """Every element (primitive or macro) with two terminals -> its nodes."""
    out = {e.name: list(e.nodes) for e in model.elements if len(e.nodes) == 2}
    for name, el in model.network.elements.items():
        if len(el.nodes) == 2:
            out.setdefault(name, list(el.nodes))
    return out


def _check_element(model, element: str) -> list[str]:
    known = _two_terminal(model)
    if element not in known:
        raise AnalysisError(f"no two-terminal element '{element}' for travel; two-terminal elements: "
                            f"{', '.join(known) or 'none'}")
    return known[element]


def _spring_branch(model, element: str):
    stores = model.store_branches.get(element, [])
    return stores[0] if len(stores) == 1 and stored(stores[0]) == "flow" else None


def _load_element(model, element: str) -> str:
    single = [e.name for e in model.elements if not e.switching and len(model.default_branches(e)) == 1
              and len(e.nodes) == 2] + contacts(model, TYRE_TYPES)
    if element not in single:
        raise AnalysisError(f"no one-branch element '{element}' whose flow is a load; such elements: "
                            f"{', '.join(single) or 'none'}")
    return element


def _units(model, nodes: list[str]) -> dict[str, str]:
    doms = model.network.node_domains(model.env)
    node = next((n for n in nodes if n != GROUND), None)
    return UNITS.get(doms.get(node), ELECTRICAL_UNITS)


def check_subjects(model, node: str | None = None, element: str | None = None,
                   tyre: str | None = None) -> dict[str, dict[str, str]]:
    """Check the subjects of a comfort report on a Model (before a run): AnalysisError naming
    the known nodes / elements otherwise. Returns the metric units of each subject."""
    out = {}
    if node is not None:
        _check_node(model, node)
        out["node"] = _units(model, [node])
    if element is not None:
        out["element"] = _units(model, _check_element(model, element))
    if tyre is not None:
        out["tyre"] = _units(model, model.element_of[_load_element(model, tyre)].nodes)
    return out


# --- metrics -----------------------------------------------------------------------------------

def _model(result: Result):
    if not isinstance(result, Result):
        raise AnalysisError(f"comfort metrics need the Result of simulate or steady_state, got "
                            f"{type(result).__name__}")
    return result.model


def _cache(result: Result):
    _model(result)
    return signal_cache(result)


def _rms(sig: Signal | None, offset: float = 0.0, cache=None) -> float:
    if sig is None or has_nan(sig):
        return math.nan
    ms = mean_square(sig) if cache is None else cache.mean_square(sig)
    return math.sqrt(max(ms - offset ** 2, 0.0))


def _peak(sig: Signal | None, offset: float = 0.0, cache=None) -> float:
    if sig is None or has_nan(sig):
        return math.nan
    return (peak(sig, offset) if cache is None else cache.peak(sig, offset))[0]


def _derivative(result: Result, node: str, order: int) -> Signal:
    """The order-th time derivative of the node's across (velocity): acceleration, jerk (kept
    on the result's cache, with its moments)."""
    _check_node(_model(result), node)
    return _cache(result).derivative(lambda aug: aug.output(node) @ np.linalg.matrix_power(aug.M, order),
                                     ("derivative", node, order))


def accel_rms(result: Result, node: str) -> float:
    """Exact RMS over the window of the node's acceleration [m/s^2]."""
    return _rms(_derivative(result, node, 1), cache=_cache(result))


def accel_peak(result: Result, node: str) -> float:
    """Largest |acceleration| over the window [m/s^2] (both sides of every jump)."""
    return _peak(_derivative(result, node, 1), cache=_cache(result))


def jerk_rms(result: Result, node: str) -> float:
    """Exact RMS of the jerk over the smooth parts of the window [m/s^3] (the impulses where
    the acceleration jumps are left out: see accel_step)."""
    return _rms(_derivative(result, node, 2), cache=_cache(result))


def jerk_peak(result: Result, node: str) -> float:
    """Largest |jerk| over the smooth parts of the window [m/s^3]."""
    return _peak(_derivative(result, node, 2), cache=_cache(result))


def accel_steps(result: Result, node: str) -> list[tuple[float, float]]:
    """(t [s], jump a(t+) - a(t-) [m/s^2]) of the node's acceleration at every segment boundary
    (switching event, table breakpoint) inside the window after t = 0."""
    _check_node(_model(result), node)
    t0, t1 = window(result)
    model, segs = result.model, result.trajectory.segments
    rows: dict[tuple, np.ndarray] = {}              # the acceleration's row per mode, formed once

    def accel_row(key: tuple) -> np.ndarray:
        if key not in rows:
            aug = model.augmented(key)
            rows[key] = aug.output(node) @ aug.M
        return rows[key]
    out = []
    for prev, seg in zip(segs, segs[1:]):
        if not (t0 <= seg.t0 <= t1) or seg.t0 <= 0:
            continue
        before = accel_row(prev.key) @ _end_state(model, prev)
        after = accel_row(seg.key) @ seg.z0
        out.append((float(seg.t0), float(after - before)))
    return out


def _end_state(model, seg) -> np.ndarray:
    """The state at the segment's end: compiled where that is exact (``kernels.sample``, as a
    run's samples are), else the mode's propagation."""
    aug = model.augmented(seg.key)
    compiled = kernels.sample(aug, seg.z0, np.array([seg.t1 - seg.t0]), MOMENT_RHO)
    return compiled[:, 0] if compiled is not None else aug.propagate(seg.t1 - seg.t0, seg.z0)


def _largest_step(steps: list[tuple[float, float]]) -> tuple[float, float | None]:
    """(largest |jump|, its time); (nan, None) if the node floats at an event, (0, None) if none."""
    if any(not math.isfinite(s) for _, s in steps):
        return math.nan, None
    t, s = max(steps, key=lambda ts: abs(ts[1]), default=(None, 0.0))
    return abs(s), t


def accel_step(result: Result, node: str) -> float:
    """Largest |jump| of the acceleration at an event inside the window [m/s^2] (0 if none)."""
    return _largest_step(accel_steps(result, node))[0]


def _weighted(result: Result, node: str, weighting: str) -> Signal | None:
    _check_node(_model(result), node, translational=True)
    return _cache(result).filtered_acceleration(node, weighting, weighting_filter(weighting))


def weighted_rms(result: Result, node: str, weighting: str = "Wk") -> float:
    """Exact ISO 2631-1 frequency-weighted RMS acceleration a_w [m/s^2] over the window
    (weighting 'Wk' vertical or 'Wd' horizontal)."""
    sig = _weighted(result, node, weighting)
    if sig is None or has_nan(sig):
        return math.nan
    return math.sqrt(max(_cache(result).mean_square(sig), 0.0))


def vdv(result: Result, node: str, weighting: str = "Wk") -> float:
    """Vibration dose value (int a_w^4 dt)^(1/4) over the window [m/s^1.75] (quadrature)."""
    return vdv_with_check(result, node, weighting)[0]


def vdv_with_check(result: Result, node: str, weighting: str = "Wk") -> tuple[float, float]:
    """(VDV [m/s^1.75], relative error of the same quadrature's int a_w^2 dt against the exact
    value: the accuracy of the quadrature)."""
    sig = _weighted(result, node, weighting)
    if sig is None or has_nan(sig):
        return math.nan, math.nan
    i2, i4 = power_integrals(sig)
    exact = _cache(result).mean_square(sig) * sum(p.T for p, _ in sig)
    return float(max(i4, 0.0) ** 0.25), float(abs(i2 - exact) / max(abs(exact), 1e-300))


def _travel(result: Result, element: str) -> tuple[Signal, float]:
    """(travel signal, offset to subtract) of a two-terminal element."""
    model = result.model
    nodes = _check_element(model, element)
    cache = _cache(result)
    spring = _spring_branch(model, element)
    if spring is not None:                      # deflection f / k: zero when unstressed
        k_inv = model.coef(spring.coef)
        return cache.rows(lambda aug: k_inv * aug.output(f"{spring.name}.flow")), 0.0

    def relative(aug) -> np.ndarray:
        a, b = (aug.output(f"{n}.x") if n != GROUND else np.zeros(aug.dim) for n in nodes)
        return a - b
    sig = cache.rows(relative)
    if result.analysis != "steady_state" or has_nan(sig):
        return sig, 0.0

    def one(p: Piece) -> np.ndarray:          # z = [x; q; xi]: the constant is in xi
        r = np.zeros(p.z.size)
        r[-model.exo.size:] = model.exo.one_row()
        return r
    return sig, mean(sig, one)


def travel_rms(result: Result, element: str) -> float:
    """Exact RMS of the element's travel over the window [m]."""
    return _rms(*_travel(result, element))


def travel_peak(result: Result, element: str) -> float:
    """Largest |travel| of the element over the window [m]."""
    return _peak(*_travel(result, element))


def _load(result: Result, element: str) -> Signal:
    name = _load_element(_model(result), element)
    if name in contacts(result.model, TYRE_TYPES):     # its deviation force: load - preload
        return _cache(result).rows(lambda aug: element_flow_row(aug, name))
    return _cache(result).rows(lambda aug: aug.output(f"{name}.flow"))


def load_rms(result: Result, element: str) -> float:
    """Exact RMS of the element's flow (the dynamic tyre load) over the window [N]."""
    return _rms(_load(result, element))


def load_peak(result: Result, element: str) -> float:
    """Largest |flow| of the element over the window [N]."""
    return _peak(_load(result, element))


def wk_rms(result: Result, node: str) -> float:
    """ISO 2631-1 Wk-weighted (vertical) RMS acceleration [m/s^2]."""
    return weighted_rms(result, node, "Wk")


def wd_rms(result: Result, node: str) -> float:
    """ISO 2631-1 Wd-weighted (horizontal) RMS acceleration [m/s^2]."""
    return weighted_rms(result, node, "Wd")


COMFORT_METRICS: dict[str, Callable[[Result, str], float]] = {
    "accel_rms": accel_rms, "accel_peak": accel_peak, "wk_rms": wk_rms, "wd_rms": wd_rms, "vdv": vdv,
    "jerk_rms": jerk_rms, "jerk_peak": jerk_peak, "accel_step": accel_step,
    "travel_rms": travel_rms, "travel_peak": travel_peak,
    "load_rms": load_rms, "load_peak": load_peak,
}
"""Sweep metrics SUBJECT.SUFFIX: SUFFIX -> f(result, SUBJECT); node subjects for the
acceleration metrics, a two-terminal element for travel, a one-branch element for load."""


# --- the report ----------------------------------------------------------------------------------

@dataclass
class ComfortReport:
    """Every metric of `comfort_report` (None where it does not apply); units in `units`."""
    model: str
    analysis: str
    window: tuple[float, float]
    node: str
    units: dict
    accel_rms: float
    accel_peak: float
    jerk_rms: float
    jerk_peak: float
    accel_step: float
    accel_step_time: float | None
    wk_rms: float | None = None
    wk_band: str | None = None
    wd_rms: float | None = None
    wd_band: str | None = None
    vdv: float | None = None
    vdv_check: float | None = None
    element: str | None = None
    travel_rms: float | None = None
    travel_peak: float | None = None
    stroke: float | None = None
    stroke_exceeded: bool | None = None
    tyre: str | None = None
    load_rms: float | None = None
    load_peak: float | None = None
    static_load: float | None = None
    tyre_min_load: float | None = None
    tyre_pulls: bool | None = None
    tyre_pull_time: float | None = None
    tyres: dict = field(default_factory=dict)
    stops: dict = field(default_factory=dict)
    axis: str = "vertical"          # the node's axis: the band is of Wk (vertical) or Wd (horizontal)

    def to_json(self) -> dict:
        clean = lambda v: None if isinstance(v, float) and not math.isfinite(v) else v  # noqa: E731
        doc = {k: clean(v) for k, v in asdict(self).items()}
        for section in ("tyres", "stops"):
            doc[section] = {n: {k: clean(v) for k, v in m.items()} for n, m in getattr(self, section).items()}
        doc["window"] = list(self.window)
        return doc


AXES = ("vertical", "horizontal")


def comfort_report(result: Result, node: str, element: str | None = None, tyre: str | None = None,
                   stroke: float | None = None, static_load: float | None = None,
                   progress: Callable[[float], None] | None = None, axis: str = "vertical") -> ComfortReport:
    """All ride comfort metrics of `node` (and the travel of `element`, the load of `tyre`) over
    the result's window. `stroke` is the allowed |travel| from the unstressed position [m, or rad
    for a rotational element]: a peak travel beyond it is flagged (``stroke_exceeded``), not an
    error, so that a sweep can map where it happens. ``tyres`` has the metrics of every
    tyre_contact (only `tyre` when it is one), ``stops`` those of every end stop and backlash
    (``contact_metrics``). `static_load` [N] is that of a linear `tyre` (a spring, in deviation
    coordinates): a deviation force below -static_load is flagged (``tyre_pulls``). `axis` is the
    direction of the node's motion: ISO 2631-1 weights vertical acceleration with Wk and
    horizontal with Wd, so the comfort band is given beside that weighting alone (both RMS
    values are reported). `progress(fraction)` is called as the report's parts are done, from 0
    to 1."""
    if axis not in AXES:
        raise AnalysisError(f"axis must be 'vertical' (Wk) or 'horizontal' (Wd), got {axis!r}")
    model = _model(result)
    units = check_subjects(model, node, element, tyre)
    if stroke is not None and (element is None or not (isinstance(stroke, (int, float)) and 0 < stroke < math.inf)):
        raise AnalysisError(f"a stroke limit needs an element for the travel and a finite value > 0 "
                            f"(got element {element!r}, stroke {stroke!r})")
    tyre_contacts = contacts(model, TYRE_TYPES)
    if static_load is not None and (tyre is None or tyre in tyre_contacts or not (
            isinstance(static_load, (int, float)) and 0 < static_load < math.inf)):
        raise AnalysisError(f"a static load needs a linear tyre element (a tyre_contact has its preload) and a "
                            f"finite value > 0 (got tyre {tyre!r}, static load {static_load!r})")
    domain = _check_node(_model(result), node)
    done = _Progress(progress, 6)
    derivatives = [_derivative(result, node, k) for k in (1, 2)]
    if not any(has_nan(sig) for sig in derivatives):
        _cache(result).prefetch(derivatives)       # acceleration and jerk in one pass each
    step, step_time = _largest_step(accel_steps(result, node))
    a_rms, a_peak = accel_rms(result, node), done(accel_peak(result, node))
    rep = ComfortReport(result.model.network.name, result.analysis, window(result), node, dict(units["node"]),
                        a_rms, a_peak, jerk_rms(result, node), done(jerk_peak(result, node)), step, step_time)
    if domain == TRANSLATIONAL:
        rep.wk_rms, rep.wd_rms = weighted_rms(result, node, "Wk"), done(weighted_rms(result, node, "Wd"))
        rep.axis = axis
        if axis == "vertical":
            rep.wk_band = comfort_band(rep.wk_rms) if math.isfinite(rep.wk_rms) else None
        else:
            rep.wd_band = comfort_band(rep.wd_rms) if math.isfinite(rep.wd_rms) else None
        rep.vdv, rep.vdv_check = done(vdv_with_check(result, node, "Wk"))
    if element is not None:
        rep.element = element
        rep.units["travel"] = units["element"]["travel"]
        rep.travel_rms, rep.travel_peak = travel_rms(result, element), travel_peak(result, element)
        if stroke is not None:
            rep.stroke, rep.stroke_exceeded = float(stroke), bool(rep.travel_peak > stroke)
    if tyre is not None:
        rep.tyre = tyre
        rep.units["load"] = units["tyre"]["load"]
        rep.load_rms, rep.load_peak = load_rms(result, tyre), load_peak(result, tyre)
        if static_load is not None:
            rep.static_load = float(static_load)
            rep.tyre_min_load, rep.tyre_pull_time = linear_tyre_pull(result, tyre, static_load)
            rep.tyre_pulls = rep.tyre_pull_time is not None
    done(None)
    for name in ([tyre] if tyre in tyre_contacts else tyre_contacts):
        rep.tyres[name] = tyre_metrics(result, name)
    for name in contacts(model, STOP_TYPES):
        rep.stops[name] = {**stop_metrics(result, name, node),
                           "force_unit": _units(model, list(model.element_of[name].nodes))["load"]}
    done.finish()
    return rep


class _Progress:
    """Calls progress(k / parts) as each of `parts` parts of the report is done (passing the
    part's value through), and progress(1) at the end."""

    def __init__(self, progress: Callable[[float], None] | None, parts: int):
        self.progress, self.parts, self.k = progress, parts, 0
        if progress is not None:
            progress(0.0)

    def __call__(self, value):
        self.k = min(self.k + 1, self.parts)
        if self.progress is not None:
            self.progress(self.k / self.parts)
        return value

    def finish(self) -> None:
        if self.progress is not None:
            self.progress(1.0)
