"""Safety metrics of the unilateral contacts (issue 21): tyres that lift off and end stops.

For each ``tyre_contact`` (in deviations from the static equilibrium, its flow is the deviation
force F = load - preload): the static load is its preload, the dynamic load is F, and the
dynamic load coefficient DLC = RMS(F) / preload over the window (exact, Van Loan, as every
comfort RMS). Time in flight counts the ``flight`` and ``released`` states (zero load) from the
segments of the run; a lift-off is a passage from ``contact`` to either of them.

For each ``end_stop``, ``rotational_end_stop``, ``backlash`` and ``rotational_backlash``: the
contacts are the passages into a closed state and the impacts that rebound at once (a rigid
stop), the impacts and the energy they absorbed are counted apart, the peak force is the
largest |flow| while closed (an impact's impulse is not a force; exact
extremes of the solution; the flow is zero while open), and the peak deceleration the largest
|acceleration| of the report's node while that stop is closed.

Events count when their time t is in the window (t0 <= t <= t1, t > 0); in a steady state the
passage across the period's end (the last segment's mode into the first's) counts as well.
A linear tyre (a ``spring``) knows no static load in deviation coordinates: given one,
``linear_tyre_pull`` finds where its deviation force falls below -static load (the tyre would
pull the wheel down).
"""
from __future__ import annotations

import math
from typing import Callable

import numpy as np

from .exact_signals import Signal, has_nan, mean_square, peak, signal_cache, window
from .results import Result

TYRE_TYPES = ("tyre_contact",)
STOP_TYPES = ("end_stop", "rotational_end_stop", "backlash", "rotational_backlash")


def contacts(model, types: tuple[str, ...]) -> list[str]:
    """Names of the switches of the given element types, in network order."""
    return [sw.name for sw in model.switches if getattr(sw, "type_name", None) in types]


def element_flow_row(aug, element: str) -> np.ndarray:
    """Row over z of an element's total flow (the sum of its branches in this mode: zero when
    a switch is open)."""
    return sum((aug.output(f"{b.name}.flow") for b in aug.system.branches if b.element == element),
               np.zeros(aug.dim))


def _conducting(model, name: str, key) -> bool:
    return dict(key)[name] in model.element_of[name].conducting_states()


def passages(result: Result, name: str, into_conducting: bool) -> list[float]:
    """Times in the window where switch `name` starts (into_conducting) or stops conducting."""
    model, segs = result.model, result.trajectory.segments
    t0, t1 = window(result)
    pairs = [(prev.key, seg.key, float(seg.t0)) for prev, seg in zip(segs, segs[1:])]
    if result.analysis == "steady_state" and segs:
        pairs.append((segs[-1].key, segs[0].key, float(segs[-1].t1)))
    out = []
    for before, after, t in pairs:
        if not (t0 <= t <= t1 and t > 0):
            continue
        was, now = _conducting(model, name, before), _conducting(model, name, after)
        if now != was and now == into_conducting:
            out.append(t)
    return out


def _sub(sig: Signal, keys: list, keep) -> Signal:
    return [(p, row) for (p, row), key in zip(sig, keys) if keep(key)]


def _peak_at(sig: Signal) -> tuple[float | None, float | None]:
    if not sig:
        return None, None
    if has_nan(sig):
        return math.nan, None
    value, at = peak(sig)
    return value, (at if math.isfinite(at) else None)


def _closed(model, name: str):
    return lambda key: _conducting(model, name, key)


def flight_time(result: Result, name: str) -> float:
    """Time [s] the tyre_contact `name` carries no load (flight, released) in the window."""
    model = result.model
    return float(sum(p.T for p, key in signal_cache(result).pieces if not _conducting(model, name, key)))


def flight_fraction(result: Result, name: str) -> float:
    """Fraction of the window the tyre_contact `name` carries no load."""
    t0, t1 = window(result)
    return flight_time(result, name) / (t1 - t0)


def lift_offs(result: Result, name: str) -> int:
    """Passages of the tyre_contact `name` from contact to zero load in the window."""
    return len(passages(result, name, into_conducting=False))


def _dynamic_rms(sig: Signal) -> float:
    return math.sqrt(max(mean_square(sig), 0.0))


def dlc(result: Result, name: str) -> float:
    """Dynamic load coefficient RMS(load - preload) / preload of the tyre_contact `name`."""
    sig = signal_cache(result).rows(lambda aug: element_flow_row(aug, name))
    return _dynamic_rms(sig) / float(result.model.numeric_params[name]["preload"])


def stop_contacts(result: Result, name: str) -> int:
    """Passages of the stop `name` into a closed state in the window, and the impacts after
    which a rigid one rebounds at once."""
    t0, t1 = window(result)
    bounces = sum(1 for e in result.trajectory.events if e.element == name and e.state == "impact" and t0 <= e.t <= t1)
    return len(passages(result, name, into_conducting=True)) + bounces


def _impact_energies(result: Result, name: str) -> list[float]:
    t0, t1 = window(result)
    return [w for t, el, w, _ in result.trajectory.impact_energies if el == name and t0 <= t <= t1 and t > 0]


def impacts(result: Result, name: str) -> int:
    """Impacts of the rigid stop `name` in the window (t > 0)."""
    return len(_impact_energies(result, name))


def impact_energy(result: Result, name: str) -> float:
    """Energy [J] the impacts of the rigid stop `name` absorbed in the window."""
    return float(sum(_impact_energies(result, name)))


def contact_time(result: Result, name: str) -> float:
    """Time [s] the stop `name` is closed in the window."""
    closed = _closed(result.model, name)
    return float(sum(p.T for p, key in signal_cache(result).pieces if closed(key)))


def _stop_force(result: Result, name: str) -> tuple[float, float | None]:
    cache = signal_cache(result)
    keys = [key for _, key in cache.pieces]
    value, at = _peak_at(_sub(cache.rows(lambda aug: element_flow_row(aug, name)), keys,
                              _closed(result.model, name)))
    return (0.0, None) if value is None else (value, at)


def peak_force(result: Result, name: str) -> float:
    """Largest |force| [N, or N m] of the stop `name` while closed in the window (0 if never)."""
    return _stop_force(result, name)[0]


TYRE_METRICS: dict[str, Callable[[Result, str], float]] = {
    "dlc": dlc, "flight_time": flight_time, "flight_fraction": flight_fraction, "lift_offs": lift_offs}
"""Sweep metrics TYRE.STAT of a tyre_contact (core.quantities.STATISTICS)."""
STOP_METRICS: dict[str, Callable[[Result, str], float]] = {
    "contacts": stop_contacts, "contact_time": contact_time, "peak_force": peak_force, "impacts": impacts,
    "impact_energy": impact_energy}
"""Sweep metrics STOP.STAT of an end stop or backlash (the peak deceleration needs a node: it
is in the comfort report only)."""


def tyre_metrics(result: Result, name: str) -> dict:
    """Static load [N], dynamic load RMS and peak [N], DLC, flight time [s] and fraction,
    lift-offs and their times [s] of the tyre_contact `name` over the window."""
    static = float(result.model.numeric_params[name]["preload"])
    sig = signal_cache(result).rows(lambda aug: element_flow_row(aug, name))
    load_peak, load_peak_time = _peak_at(sig)
    rms = _dynamic_rms(sig)
    lifts = passages(result, name, into_conducting=False)
    return {"static_load": static, "dynamic_load_rms": rms, "dynamic_load_peak": load_peak,
            "dynamic_load_peak_time": load_peak_time, "dlc": rms / static, "flight_time": flight_time(result, name),
            "flight_fraction": flight_fraction(result, name), "lift_offs": len(lifts), "lift_off_times": lifts}


def stop_metrics(result: Result, name: str, node: str | None) -> dict:
    """Contacts, contact time [s], peak |force| [N or N m] and its time, and the peak
    |acceleration| of `node` while the stop is closed (None when it never is) of one stop."""
    f_peak, f_time = _stop_force(result, name)
    out = {"contacts": stop_contacts(result, name), "impacts": impacts(result, name),
           "impact_energy": impact_energy(result, name), "contact_time": contact_time(result, name),
           "peak_force": f_peak, "peak_force_time": f_time, "peak_decel": None, "peak_decel_time": None}
    if node is not None:
        cache = signal_cache(result)
        keys = [key for _, key in cache.pieces]
        accel = _sub(cache.rows(lambda aug: aug.output(node) @ aug.M), keys, _closed(result.model, name))
        out["peak_decel"], out["peak_decel_time"] = _peak_at(accel)
    return out


def linear_tyre_pull(result: Result, element: str, static_load: float) -> tuple[float, float | None]:
    """(smallest deviation force [N] of the linear tyre `element` over the window, the time of
    that minimum when it is below -static_load, else None): exact extremes of the solution."""
    sig = signal_cache(result).rows(lambda aug: aug.output(f"{element}.flow"))
    if has_nan(sig):
        return math.nan, None
    big, _ = peak(sig)
    offset = 2.0 * big + static_load                # max |F - offset| = offset - min F
    far, at = peak(sig, offset)
    lowest = offset - far
    return lowest, (at if lowest < -static_load else None)
