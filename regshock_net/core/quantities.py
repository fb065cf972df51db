"""Quantity and metric names: the one grammar every layer reads (docs/reference.md).

A quantity is ``NODE`` (its across) or ``SUBJECT.WHAT`` with WHAT one word of ``SUFFIXES``:
``NODE.x``, ``BRANCH.flow``, ``BRANCH.across`` (BRANCH: an element, or a two-port's
``ELEMENT.port1`` / ``ELEMENT.port2``), ``ELEMENT.power``, ``ELEMENT.stored`` (an element or a
macro). A metric is ``SUBJECT.STAT`` with STAT one word of ``STATISTICS`` (SUBJECT a quantity,
an element, a switch, a node, a tyre_contact or a stop). '.' is also the macro scope separator (``rect.forward`` is
element ``forward`` of macro ``rect``), so a name is resolved against the network's own names,
the longest subject first: the whole name when it is a node (``rect.x`` is the node ``rect.x``
if there is one), else the name before its last '.' with that suffix (the displacement of node
``rect``). No suffix holds a '.', so these are the only two readings.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Collection, Iterable, NamedTuple

from .errors import AnalysisError


class Suffix(NamedTuple):
    subject: str      # what the name before it is: 'node', 'branch', 'element' (or macro), 'switch',
    meaning: str      # 'quantity' (a linear one), 'two-terminal element', 'one-branch element',
                      # 'tyre_contact', 'stop' (an end stop or backlash)


SUFFIXES: dict[str, Suffix] = {
    "v": Suffix("node", "the node's across (velocity, angular velocity, voltage): the same as NODE"),
    "x": Suffix("node", "displacement / angle / flux linkage: the integral of the node's across"),
    "a": Suffix("node", "acceleration: the derivative of the node's across"),
    "acceleration": Suffix("node", "the same as NODE.a"),
    "flow": Suffix("branch", "flow through the branch (force [N], torque [N m], current [A])"),
    "across": Suffix("branch", "across of the branch, x_a - x_b (velocity, angular velocity, voltage)"),
    "power": Suffix("element", "absorbed power p = f u [W] (summed over a macro's members)"),
    "stored": Suffix("element", "stored energy [J] (summed over a macro's members)"),
}
"""WHAT of a quantity ``SUBJECT.WHAT``; a bare ``NODE`` is the node's across."""

STATISTICS: dict[str, Suffix] = {
    "mean_power": Suffix("element", "mean absorbed power over the window [W]"),
    "energy": Suffix("element", "absorbed energy over the window [J]"),
    "on_fraction": Suffix("switch", "fraction of the window the switch conducts"),
    "events": Suffix("switch", "switching events in the window"),
    "mean": Suffix("quantity", "exact mean over the window of a linear quantity"),
    "rms": Suffix("quantity", "exact RMS over the window of a linear quantity"),
    "peak": Suffix("quantity", "largest magnitude at the result's points"),
    "min": Suffix("quantity", "smallest value at the result's points"),
    "max": Suffix("quantity", "largest value at the result's points"),
    **{s: Suffix("node", "ride comfort (analyses.comfort)") for s in
       ("accel_rms", "accel_peak", "wk_rms", "wd_rms", "vdv", "jerk_rms", "jerk_peak", "accel_step")},
    **{s: Suffix("two-terminal element", "suspension travel (analyses.comfort)")
       for s in ("travel_rms", "travel_peak")},
    **{s: Suffix("one-branch element", "tyre load: the element's flow (analyses.comfort)")
       for s in ("load_rms", "load_peak")},
    "dlc": Suffix("tyre_contact", "dynamic load coefficient RMS(load - preload) / preload (analyses.contact_metrics)"),
    "flight_time": Suffix("tyre_contact", "time in flight (zero load) in the window [s]"),
    "flight_fraction": Suffix("tyre_contact", "fraction of the window in flight"),
    "lift_offs": Suffix("tyre_contact", "lift-offs (contact to zero load) in the window"),
    "contacts": Suffix("stop", "closings of an end stop or backlash in the window (analyses.contact_metrics)"),
    "contact_time": Suffix("stop", "time closed in the window [s]"),
    "peak_force": Suffix("stop", "largest |force| while closed [N or N m]"),
    "impacts": Suffix("stop", "impacts of a rigid stop in the window"),
    "impact_energy": Suffix("stop", "energy the impacts of a rigid stop absorbed in the window [J]"),
}
"""STAT of a metric ``SUBJECT.STAT`` (analyses.metrics)."""

ACROSS_UNITS = {"translational": ("velocity", "m/s"), "rotational": ("angular velocity", "rad/s"),
                "electrical": ("voltage", "V")}
FLOW_UNITS = {"translational": ("force", "N"), "rotational": ("torque", "N m"), "electrical": ("current", "A")}
DISPLACEMENT_UNITS = {"translational": ("displacement", "m"), "rotational": ("angle", "rad"),
                      "electrical": ("flux linkage", "V s")}
ACCELERATION_UNITS = {"translational": ("acceleration", "m/s^2"), "rotational": ("angular acceleration", "rad/s^2"),
                      "electrical": ("voltage rate", "V/s")}
"""(quantity, SI unit) of a domain's across, flow, displacement and across derivative."""
RATIO_UNITS = {("translational", "mobility"): "m/(N s)", ("translational", "impedance"): "N s/m",
               ("rotational", "mobility"): "rad/(N m s)", ("rotational", "impedance"): "N m s/rad",
               ("electrical", "mobility"): "Ohm", ("electrical", "impedance"): "S"}
"""SI unit of a port's across/flow (mobility) and flow/across (impedance) by domain: at an
electrical port across/flow is an impedance in ohms and flow/across an admittance in siemens."""

NODE_WHATS = ("x",)
BRANCH_WHATS = ("flow", "across")
ENERGY_WHATS = ("power", "stored")
LINEAR_WHATS = NODE_WHATS + BRANCH_WHATS
QUANTITY_WHATS = LINEAR_WHATS + ENERGY_WHATS
ACCELERATION_WHATS = ("a", "acceleration")
PORTS = ("port1", "port2")


ALIASES = {"v": None, "acceleration": "a"}
"""Other spellings of a node quantity: ``NODE.v`` is ``NODE``, ``NODE.acceleration`` is ``NODE.a``."""


def canonical_quantity(text: str, nodes: Collection[str] = ()) -> str:
    """The one spelling of a quantity name: ``NODE.v`` -> ``NODE``, ``NODE.acceleration`` ->
    ``NODE.a`` (NODE one of `nodes`); any other name, or a name that is itself a node, unchanged."""
    if text in nodes:
        return text
    subject, dot, what = text.rpartition(".")
    if not dot or what not in ALIASES or subject not in nodes:
        return text
    short = ALIASES[what]
    return subject if short is None else f"{subject}.{short}"


class QuantityError(AnalysisError):
    """A name that is no quantity (or metric) of the network."""


@dataclass(frozen=True)
class Quantity:
    """A resolved quantity: ``subject`` is a node (``what`` None: its across; ``'x'``, ``'a'``),
    a branch (``'flow'``, ``'across'``) or an element or macro (``'power'``, ``'stored'``);
    ``element`` is the element a branch or energy quantity belongs to when it was resolved
    against element names (a two-port port's owner)."""
    subject: str
    what: str | None = None
    element: str | None = None

    @property
    def name(self) -> str:
        return self.subject if self.what is None else f"{self.subject}.{self.what}"

    @property
    def kind(self) -> str:
        """'node', 'branch' or 'element': what the subject is."""
        return "node" if self.what is None else SUFFIXES[self.what].subject


@dataclass(frozen=True)
class Metric:
    """A metric name split: ``subject`` (possibly empty) and ``stat``, a word of STATISTICS."""
    subject: str
    stat: str


def split_quantity_name(text: str, whats: Iterable[str] = QUANTITY_WHATS,
                        nodes: Collection[str] = ()) -> tuple[str, str | None]:
    """(subject, what) by syntax alone: (text, None) when text is one of `nodes` (the longest
    subject first) or does not end in '.WHAT' for a WHAT of `whats`."""
    if text in nodes:
        return text, None
    subject, dot, what = text.rpartition(".")
    return (subject, what) if dot and what in whats else (text, None)


def split_metric_name(text: str, stats: Iterable[str] = STATISTICS) -> Metric | None:
    """``SUBJECT.STAT`` split at its last '.' (the subject may be empty); None when the name
    does not end in a statistic of `stats`."""
    subject, _, stat = text.rpartition(".")
    return Metric(subject, stat) if stat in stats else None


def port_owner(subject: str, elements: Collection[str]) -> str | None:
    """The two-port element of a port name ``ELEMENT.port1`` / ``ELEMENT.port2``, if any."""
    owner, dot, port = subject.rpartition(".")
    return owner if dot and port in PORTS and owner in elements else None


def resolve_quantity(text: str, nodes: Collection[str] = (), elements: Collection[str] = (),
                     branches: Collection[str] = (), whats: Iterable[str] = QUANTITY_WHATS) -> Quantity | None:
    """The quantity `text` names among the network's `nodes`, `elements` (and macros) and
    `branches` (branch names, e.g. a mode's), or None; WHAT is limited to `whats`. A branch
    subject is one of `branches`, one of `elements` or an element's port. ``NODE.v`` is the node
    (``Quantity(NODE)``) whatever `whats` holds."""
    if canonical_quantity(text, nodes) in nodes:
        return Quantity(canonical_quantity(text, nodes))
    subject, what = split_quantity_name(text, whats, nodes)
    if what is None:
        return None
    kind = SUFFIXES[what].subject
    if kind == "node":
        return Quantity(subject, what) if subject in nodes else None
    if subject in elements:
        return Quantity(subject, what, subject)
    if kind == "branch":
        owner = port_owner(subject, elements)
        if owner is not None or subject in branches:
            return Quantity(subject, what, owner)
    return None


def parse_quantity_name(text: str, nodes: Collection[str] = (), elements: Collection[str] = (),
                        branches: Collection[str] = (), whats: Iterable[str] = QUANTITY_WHATS,
                        what_for: str = "quantity") -> Quantity:
    """``resolve_quantity``, or a QuantityError naming the forms allowed and what exists."""
    whats = tuple(whats)
    q = resolve_quantity(text, nodes, elements, branches, whats)
    if q is not None:
        return q
    raise QuantityError(f"no {what_for} '{text}': use " + ", ".join(["NODE (NODE.v)"] + [_form(w) for w in whats])
                        + _listing("nodes", nodes) + _listing("elements", elements))


def _form(what: str) -> str:
    return ("NODE." if SUFFIXES[what].subject == "node" else "ELEMENT.") + what


def _listing(label: str, names: Collection[str], most: int = 12) -> str:
    names = sorted(names)
    if not names:
        return ""
    return f"; {label}: {', '.join(names[:most])}" + (", ..." if len(names) > most else "")
