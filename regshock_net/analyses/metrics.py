"""Scalar metrics of a Result, named as in `simulate --json` (for sweeps and studies).

A metric is ``SUBJECT.STATISTIC``:

- ``ELEMENT.mean_power`` [W], ``ELEMENT.energy`` [J] (an element or a macro);
- ``SWITCH.on_fraction`` [-], ``SWITCH.events`` [-];
- ``QUANTITY.mean``, ``QUANTITY.rms`` (exact over the window), ``QUANTITY.peak`` (largest
  magnitude), ``QUANTITY.min``, ``QUANTITY.max`` (sampled at the result's points) of a linear
  quantity: ``NODE``, ``NODE.x``, ``ELEMENT.flow``, ``ELEMENT.across``;
- ``energy_balance_residual``, ``steady_state_residual``, ``initial_jump_energy``;
- the ride-comfort metrics of ``analyses.comfort`` (``body.wk_rms``, ``suspension.travel_peak``, ...);
- the contact metrics of ``analyses.contact_metrics``: ``TYRE.dlc``, ``TYRE.flight_time``,
  ``TYRE.flight_fraction``, ``TYRE.lift_offs`` of a tyre_contact, ``STOP.contacts``,
  ``STOP.contact_time``, ``STOP.peak_force`` of an end stop or backlash.

Values are SI. Names are checked against the network before anything runs.
"""
from __future__ import annotations

from typing import Callable, Sequence

import numpy as np

from ..core.errors import AnalysisError
from ..core.quantities import LINEAR_WHATS, STATISTICS, resolve_quantity, split_metric_name
from .contact_metrics import STOP_METRICS, STOP_TYPES, TYRE_METRICS, TYRE_TYPES, contacts
from .results import Result

ELEMENT_STATS, SWITCH_STATS, QUANTITY_STATS = (tuple(k for k, v in STATISTICS.items() if v.subject == kind)
                                               for kind in ("element", "switch", "quantity"))
COMFORT_SUBJECTS = {"node": "node", "two-terminal element": "element", "one-branch element": "tyre"}
GLOBALS = ("energy_balance_residual", "steady_state_residual", "initial_jump_energy")
CONTACT_KINDS = {"tyre_contact": TYRE_TYPES, "stop": STOP_TYPES}
TYRE_STATS, STOP_STATS = (tuple(k for k, v in STATISTICS.items() if v.subject == kind)
                          for kind in ("tyre_contact", "stop"))


def contact_metrics_table() -> dict[str, Callable[[Result, str], float]]:
    """The tyre and stop metrics by suffix (analyses.contact_metrics)."""
    return {**TYRE_METRICS, **STOP_METRICS}


def comfort_metrics() -> dict[str, Callable[[Result, str], float]]:
    """The ride-comfort metrics by suffix (analyses.comfort)."""
    from .comfort import COMFORT_METRICS
    return COMFORT_METRICS


def default_metrics(model) -> list[str]:
    """Every element's (and macro's) mean power."""
    names = [e.name for e in model.elements] + list(model.macro_members)
    return [f"{n}.mean_power" for n in names]


def check_metrics(model, metrics: Sequence[str]) -> None:
    """AnalysisError naming the first metric the network cannot give, and what it can."""
    for name in metrics:
        _check_one(model, name)


def _check_one(model, name: str) -> None:
    if not isinstance(name, str) or not name:
        raise AnalysisError(f"a metric is a name such as 'load.mean_power', got {name!r}")
    if name in GLOBALS:
        return
    metric = split_metric_name(name)
    subject, stat = (metric.subject, metric.stat) if metric else ("", "")
    elements = set(model.element_of) | set(model.macro_members)
    switches = {s.name for s in model.switches}
    if stat in ELEMENT_STATS and subject in elements:
        return
    if stat in SWITCH_STATS and subject in switches:
        return
    if stat in QUANTITY_STATS and _is_quantity(model, subject):
        return
    if stat in TYRE_STATS + STOP_STATS:
        kind = STATISTICS[stat].subject
        known = contacts(model, CONTACT_KINDS[kind])
        if subject in known:
            return
        what = "tyre_contact" if kind == "tyre_contact" else "end stop or backlash"
        raise AnalysisError(f"metric '{name}': '{subject}' is no {what} ({stat} is a {what} metric); "
                            f"{'such elements: ' + ', '.join(known) if known else 'the network has none'}")
    if subject and stat in comfort_metrics():
        from .comfort import check_subjects
        check_subjects(model, **{COMFORT_SUBJECTS[STATISTICS[stat].subject]: subject})
        return
    raise AnalysisError(
        f"unknown metric '{name}': use ELEMENT.{'|'.join(ELEMENT_STATS)}, SWITCH.{'|'.join(SWITCH_STATS)}, "
        f"QUANTITY.{'|'.join(QUANTITY_STATS)} (QUANTITY = NODE, NODE.x, NODE.a, ELEMENT.flow, ELEMENT.across), a comfort "
        f"metric (NODE.{'|'.join(s for s in comfort_metrics() if not s.startswith(('travel', 'load')))}, "
        f"ELEMENT.travel_rms|travel_peak|load_rms|load_peak), TYRE.{'|'.join(TYRE_STATS)}, "
        f"STOP.{'|'.join(STOP_STATS)} or {', '.join(GLOBALS)}"
        + (f"; elements: {', '.join(sorted(elements)[:12])}" if elements else "")
        + (f"; switches: {', '.join(sorted(switches)[:12])}" if switches else ""))


def _is_quantity(model, name: str) -> bool:
    from .accelerations import acceleration_node
    return (resolve_quantity(name, model.node_index, model.element_of, whats=LINEAR_WHATS) is not None
            or acceleration_node(name, model.node_index) is not None)


def metric_value(result: Result, name: str) -> float:
    """The value [SI] of one metric of a result."""
    if name == "steady_state_residual":
        return float(result.steady_state_residual) if result.steady_state_residual is not None else float("nan")
    if name in GLOBALS:
        return float(getattr(result, name))
    metric = split_metric_name(name)
    subject, stat = (metric.subject, metric.stat) if metric else (name, "")
    if stat == "mean_power":
        return result.mean_power(subject)
    if stat == "energy":
        return result.energy(subject)
    if stat in SWITCH_STATS and subject in result.model.switch_index:
        return float(result.switch_summary()[subject][stat])
    if stat in ("mean", "rms"):
        return result.mean(subject) if stat == "mean" else result.rms(subject)
    if stat in ("peak", "min", "max"):
        w = result.window
        if stat == "peak":
            return result.peak(subject)
        values = result.series([subject], np.linspace(w.t0, w.t1, result.points))[subject]
        return float(np.min(values) if stat == "min" else np.max(values))
    if stat in TYRE_STATS + STOP_STATS:
        return float(contact_metrics_table()[stat](result, subject))
    return float(comfort_metrics()[stat](result, subject))
