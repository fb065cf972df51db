"""The quantity and SI unit of every name a file or a figure carries (issue 23): a node's across
and its displacement and acceleration by the node's domain, a branch's flow and across by its
element's domain, powers and energies, a metric by its statistic, a parameter by the element
values it reaches (``Param.unit``). Column headers read ``name [unit]``; ``split_header`` reads
one back, so a file written here is read as it was written (records, sweep resume)."""
from __future__ import annotations

import re
from typing import Mapping

from ..core.lazy_sympy import is_sympy, sympy as sp

from ..core.quantities import (canonical_quantity, ACCELERATION_UNITS, ACCELERATION_WHATS, ACROSS_UNITS, DISPLACEMENT_UNITS, FLOW_UNITS, BRANCH_WHATS, ENERGY_WHATS, QUANTITY_WHATS, resolve_quantity,
                               split_metric_name, split_quantity_name)

TIME = ("time", "s")
DIMENSIONLESS = "1"
ACROSS, FLOW, DISPLACEMENT, ACCELERATION = ACROSS_UNITS, FLOW_UNITS, DISPLACEMENT_UNITS, ACCELERATION_UNITS
COMFORT_UNITS = {"accel_rms": "m/s^2", "accel_peak": "m/s^2", "wk_rms": "m/s^2", "wd_rms": "m/s^2",
                 "vdv": "m/s^1.75", "jerk_rms": "m/s^3", "jerk_peak": "m/s^3", "accel_step": "s",
                 "travel_rms": "m", "travel_peak": "m", "load_rms": "N", "load_peak": "N"}
_HEADER = re.compile(r"\A(?P<name>[^\[\]]*?)\s*\[(?P<unit>[^\[\]]*)\]\s*\Z")


def quantity_unit(model, name: str) -> tuple[str, str]:
    """(quantity, SI unit) of a quantity name of `model` (a sim.model.Model): ``t``, ``NODE``,
    ``NODE.x``, ``NODE.a``, ``BRANCH.flow``, ``BRANCH.across``, ``ELEMENT.power``,
    ``ELEMENT.stored``; ('name', '') when the name is none of these."""
    if name == "t":
        return TIME
    domains = model.network.node_domains(model.env)
    name = canonical_quantity(name, domains)            # NODE.v is NODE
    if name in domains:
        return ACROSS.get(domains[name], ("across", ""))
    base, what = split_quantity_name(name, QUANTITY_WHATS + ACCELERATION_WHATS, domains)
    if base in domains and what == "x":
        return DISPLACEMENT.get(domains[base], ("displacement", ""))
    if base in domains and what in ACCELERATION_WHATS:
        return ACCELERATION.get(domains[base], ("acceleration", ""))
    if what in ENERGY_WHATS:
        return ("power", "W") if what == "power" else ("stored energy", "J")
    q = resolve_quantity(name, domains, model.element_of, whats=BRANCH_WHATS)
    domain = _branch_domain(model, q.element or q.subject) if q is not None else ""
    if what == "flow":
        return FLOW.get(domain, ("flow", ""))
    if what == "across":
        return ACROSS.get(domain, ("across", ""))
    return (name, "")


def _branch_domain(model, element: str) -> str:
    el = model.element_of.get(element)
    return el.domains[0] if el is not None and el.domains else ""


def metric_unit(model, metric: str) -> tuple[str, str]:
    """(quantity, SI unit) of a metric name (``load.mean_power``, ``body.rms``, ``body.wk_rms``,
    ``rectifier.forward.on_fraction``, an interval column ``damper.mean_power_ci95_lo``: its
    metric's); the unit '1' for a pure number."""
    for suffix, what in (("_ci95_lo", "95 % bound"), ("_ci95_hi", "95 % bound"),   # analyses.road_statistics
                         ("_convergence", "change from N/2 to N sines")):       # INTERVAL_SUFFIXES
        if metric.endswith(suffix):
            quantity, unit = metric_unit(model, metric[:-len(suffix)])
            return (f"{quantity} {what}", unit)
    m = split_metric_name(metric)
    if m is None:
        return (metric, "")
    if m.stat == "mean_power":
        return ("mean power", "W")
    if m.stat == "energy":
        return ("energy", "J")
    if m.stat in ("on_fraction", "events"):
        return ("on fraction" if m.stat == "on_fraction" else "events", DIMENSIONLESS)
    if m.stat in COMFORT_UNITS:
        return (m.stat.replace("_", " "), COMFORT_UNITS[m.stat])
    quantity, unit = quantity_unit(model, m.subject)
    return (f"{m.stat} {quantity}", unit)


def parameter_units(network) -> dict[str, str]:
    """{parameter: SI unit} of the netlist parameters that stand alone as an element value (a
    symbol, as the netlist reader leaves the parameters that reach element values only), from
    the element's declared ``Param.unit``."""
    units: dict[str, str] = {}
    for el in network.flat_elements():
        declared = {p.name: p.unit for p in el.params}
        for key, value in el.values.items():
            if is_sympy(value) and isinstance(value, sp.Symbol) and declared.get(key):
                units.setdefault(str(value), declared[key].replace("*", " "))
    return units


def header(name: str, unit: str) -> str:
    """A column header ``name [unit]`` (the name alone when the unit is not known)."""
    return f"{name} [{unit}]" if unit else name


def split_header(cell: str) -> tuple[str, str | None]:
    """(name, unit) of a header cell ``name [unit]``; (cell, None) when it has no unit."""
    m = _HEADER.match(cell)
    return (m["name"], m["unit"]) if m else (cell, None)


def units_of(model, names, metric: bool = False) -> Mapping[str, str]:
    """{name: unit} of quantity (or, with `metric`, metric) names, the known ones only."""
    of = metric_unit if metric else quantity_unit
    return {n: u for n in names for u in [of(model, n)[1]] if u}
