"""`regshock draw FILE --out net.svg|pdf|png`: a schematic of a netlist (issue 24 item 4), drawn
with schemdraw (the optional `draw` extra).

Layout: a ladder. Every node is a horizontal bus, in the order the elements first reach it,
with `ground` as the bottom bus drawn with its ground symbol; every element stands in a column
of its own between the buses of its two terminals (a two-port or a macro of four terminals:
two columns joined by a box, port 1 then port 2), each column as wide as its label, so that
no two elements overlap and each label (name, then value with its unit) sits beside its
symbol; a bus is broken where a column crosses it without joining it. Mechanical elements have
their own symbols (spring zigzag, dashpot, inerter with its flywheel, mass block, one-way
clutch, friction pads, end stop, backlash fork, tyre on the road); electrical ones schemdraw's
(R, L, C, diode, sources). Macros are boxes
unless `expand`, which draws their members.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

from ..core.elements import GROUND, Element
from ..core.errors import RegshockError

DRAW_SUFFIXES = (".svg", ".pdf", ".png")
FLOW_SOURCES = ("force_source", "torque_source", "current_source")
BUS_GAP = 3.0          # vertical distance between buses [drawing units]
COLUMN = 3.8           # least horizontal distance between element columns
CHAR_WIDTH = 0.125     # width of a label character at fontsize 8 [drawing units]
LABEL_LEAD = 1.3       # the symbol's half width and the label's offset from it
PORT_LABEL = 1.0       # room left of a two-port's first column for its 'port 1' label
HOP = 0.18             # half width of the break in a bus where a column crosses it without joining


def _schemdraw():
    try:
        import schemdraw
        import schemdraw.elements as elm
        from schemdraw.segments import Segment, SegmentCircle, SegmentPoly
    except ImportError:
        raise RegshockError("drawing needs schemdraw: pip install 'regshock_net[draw]'") from None
    return schemdraw, elm, Segment, SegmentCircle, SegmentPoly


@dataclass
class Item:
    """One drawn element: its name, type, terminals and label."""
    name: str
    type_name: str
    nodes: list[str]
    label: str
    macro: bool = False


def items(network, env, expand: bool = False) -> list[Item]:
    """The elements to draw: the netlist's own (macros as one item) or, with `expand`, the
    flattened primitives; each labelled with its name and values with units."""
    elements = network.flat_elements(env) if expand else list(network.elements.values())
    return [Item(el.name, el.type_name, list(el.nodes), _label(el, env, len(el.nodes) == 4 or _is_macro(el)),
                 not expand and _is_macro(el)) for el in elements]


def _is_macro(el: Element) -> bool:
    return hasattr(el, "expand")


def _label(el: Element, env, boxed: bool = False) -> str:
    """Name (with the type of a box), then each value with its unit, then the waveform."""
    parts = [f"{el.name} ({el.type_name})" if boxed else el.name]
    for p in el.params:
        try:
            value = el.numeric(p.name, env)
        except RegshockError:
            continue
        if value == 0 and p.check == "nonnegative":
            continue                       # an optional member left out
        parts.append(f"{p.name} = {value:.4g} {_unit(p.unit)}".rstrip())
    if el.waveform is not None:
        parts.append(_wave_label(el))
    return "\n".join(parts)


def _unit(unit: str) -> str:
    return "" if unit == "1" else unit.replace("*", " ").replace("^2", "²")


def _wave_label(el: Element) -> str:
    w = el.waveform
    kind = type(w).__name__.lower()
    unit = _unit(getattr(el, "waveform_unit", "") or "")
    if kind in ("sine", "cosine"):
        return f"{kind} {w.amplitude:.4g} {unit}, {w.frequency:.4g} Hz"
    if kind == "constant":
        return f"{w.level:.4g} {unit}"
    if kind in ("multisine", "roadprofile"):
        return f"{kind}, {len(w.components)} sines"
    return kind


def layout(drawn: list[Item]) -> tuple[dict[str, int], list[float]]:
    """Bus rows (ground last) and the x [drawing units] of each item's first column: each column
    as wide as its label (CHAR_WIDTH per character of its longest line), at least COLUMN."""
    rows: dict[str, int] = {}
    for it in drawn:
        for n in it.nodes:
            if n != GROUND and n not in rows:
                rows[n] = len(rows)
    rows[GROUND] = len(rows)
    columns, x = [], 0.0
    for it in drawn:
        if len(it.nodes) == 4:
            x += PORT_LABEL                # a port's label stands to its left
        columns.append(x)
        x += column_width(it) * (2 if len(it.nodes) == 4 else 1)
    return rows, columns


def column_width(it: Item) -> float:
    """The width [drawing units] of one column of an item: its symbol and the label beside it."""
    text = it.label if not (it.macro or len(it.nodes) == 4) else "port 1"
    return max(COLUMN, LABEL_LEAD + CHAR_WIDTH * max(len(line) for line in text.split("\n")))


def draw(network, env, path: str, expand: bool = False) -> int:
    """Draw the network's schematic to `path` (.svg, .pdf or .png); the number of items drawn."""
    schemdraw, elm, *_ = _schemdraw()
    drawn = items(network, env, expand)
    rows, columns = layout(drawn)
    symbols = _symbols()
    with schemdraw.Drawing(show=False) as d:
        d.config(fontsize=9, unit=BUS_GAP)
        spans: dict[str, list[float]] = {}
        crossings: list[tuple[float, int, int]] = []        # (x, upper row, lower row) of each column
        for it, col in zip(drawn, columns):
            ports = _ports(it)
            width = column_width(it)
            for k, (a, b) in enumerate(ports):
                x = col + k * width
                spans.setdefault(a, []).append(x)
                spans.setdefault(b, []).append(x)
                crossings.append((x, *sorted((rows[a], rows[b]))))
                _column(d, elm, symbols, it, k, x, -rows[a] * BUS_GAP, -rows[b] * BUS_GAP, len(ports))
            if len(ports) == 2:               # the coupling of the two ports, labelled
                y = -rows[it.nodes[0]] * BUS_GAP - BUS_GAP / 2
                d.add(elm.Line(arrow="<->").at((col + 0.35, y)).to((col + width - 0.35, y))
                      .label(it.label, loc="top", fontsize=8))
        for node, xs in spans.items():
            row = rows[node]
            y = -row * BUS_GAP
            lo, hi = min(xs) - 0.4, max(xs) + 0.4
            hops = sorted(x for x, top, bottom in crossings if top < row < bottom and lo < x < hi)
            for start, end in zip([lo] + [h + HOP for h in hops], [h - HOP for h in hops] + [hi]):
                d.add(elm.Line().at((start, y)).to((end, y)).color("#555555"))   # broken where a column passes
            if node == GROUND:
                d.add(elm.Ground().at((lo - 0.4, y)))
            else:
                d.add(elm.Dot(open=True).at((lo - 0.4, y)).label(node, loc="left", fontsize=9))
        d.save(path)
    return len(drawn)


def _ports(it: Item) -> list[tuple[str, str]]:
    """The (upper, lower) terminal pairs an item stands on: one, or two for four terminals (a
    mass or inertia stands on its node and ground, the inertial frame)."""
    if len(it.nodes) == 4:
        return [(it.nodes[0], it.nodes[1]), (it.nodes[2], it.nodes[3])]
    return [(it.nodes[0], it.nodes[1] if len(it.nodes) > 1 else GROUND)]


def _column(d, elm, symbols, it: Item, port: int, x: float, ya: float, yb: float, n_ports: int) -> None:
    """One element (or one port of a two-port) standing between buses ya (top) and yb."""
    top, bottom = (ya, yb) if ya >= yb else (yb, ya)
    length = top - bottom
    make = symbols.get(it.type_name)
    if it.macro or n_ports == 2 or make is None:
        sym = elm.RBox(label="")
        text = f"port {port + 1}" if n_ports == 2 else it.label
    else:
        sym = make()
        text = it.label
    span = min(length, BUS_GAP)               # the symbol fills the gap below the upper bus; a plain
    sym = sym.at((x, top)).down().length(span)  # line crosses any bus further down (no dot: no joint)
    if (ya < yb) != (it.type_name in FLOW_SOURCES):   # drawn from a to b; a through source drives a
        sym = sym.reverse()
    side = "top" if n_ports == 2 else "bottom"        # a port's label to its left: the coupling is right
    d.add(sym.label(text, loc=side, ofst=0.3, fontsize=8))
    if length > span:
        d.add(elm.Line().at((x, top - span)).to((x, bottom)))
    if n_ports == 2 and port == 0:
        d.add(elm.Dot().at((x, ya)))


def _symbols() -> dict:
    """type -> a maker of its schemdraw element (mechanical ones defined here)."""
    schemdraw, elm, Segment, SegmentCircle, SegmentPoly = _schemdraw()

    class Dashpot(elm.Element2Term):
        """A damper: a cylinder open at one end and a piston."""
        def __init__(self, **kw):
            super().__init__(**kw)
            w, h = 0.35, 0.5
            self.segments += [Segment([(0, 0), (0.25, 0)]), Segment([(0.25, -w), (0.25, w)]),
                              Segment([(0.15, -w - 0.1), (0.75, -w - 0.1), (0.75, w + 0.1), (0.15, w + 0.1)]),
                              Segment([(0.75, 0), (1.0, 0)])]
            del h

    class InerterSym(elm.Element2Term):
        """An inerter: a rod through a housing with a flywheel."""
        def __init__(self, **kw):
            super().__init__(**kw)
            self.segments += [Segment([(0, 0), (1.0, 0)]), Segment([(0.2, -0.3), (0.8, -0.3), (0.8, 0.3),
                                                                   (0.2, 0.3), (0.2, -0.3)]),
                              SegmentCircle((0.5, 0), 0.18)]

    class MassSym(elm.Element2Term):
        """A mass: a block, its lead to the inertial frame dashed."""
        def __init__(self, **kw):
            super().__init__(**kw)
            self.segments += [Segment([(0, 0), (0.1, 0)]),
                              SegmentPoly([(0.1, -0.4), (0.7, -0.4), (0.7, 0.4), (0.1, 0.4)], fill="#dddddd"),
                              Segment([(0.7, 0), (1.0, 0)], ls="--")]

    class Clutch(elm.Element2Term):
        """A one-way clutch: a ratchet tooth between two plates (driving side first)."""
        def __init__(self, **kw):
            super().__init__(**kw)
            self.segments += [Segment([(0, 0), (0.3, 0)]), Segment([(0.7, 0), (1.0, 0)]),
                              Segment([(0.3, -0.35), (0.3, 0.35)]), Segment([(0.7, -0.35), (0.7, 0.35)]),
                              SegmentPoly([(0.32, -0.25), (0.32, 0.25), (0.68, 0)], fill="#999999")]

    class Friction(elm.Element2Term):
        """Coulomb friction: two pads pressed together."""
        def __init__(self, **kw):
            super().__init__(**kw)
            self.segments += [Segment([(0, 0), (0.2, 0)]), Segment([(0.8, 0), (1.0, 0)]),
                              SegmentPoly([(0.2, -0.35), (0.48, -0.35), (0.48, 0.35), (0.2, 0.35)], fill="#bbbbbb"),
                              SegmentPoly([(0.52, -0.35), (0.8, -0.35), (0.8, 0.35), (0.52, 0.35)], fill="#bbbbbb")]

    class Stop(elm.Element2Term):
        """An end stop: a plate, the gap, and the bumper that meets it."""
        def __init__(self, **kw):
            super().__init__(**kw)
            self.segments += [Segment([(0, 0), (0.35, 0)]), Segment([(0.35, -0.4), (0.35, 0.4)], lw=2.5),
                              SegmentPoly([(0.55, -0.25), (0.7, -0.25), (0.7, 0.25), (0.55, 0.25)], fill="#444444"),
                              Segment([(0.7, 0), (1.0, 0)])]

    class Backlash(elm.Element2Term):
        """Backlash: a fork and the tooth that plays in it."""
        def __init__(self, **kw):
            super().__init__(**kw)
            self.segments += [Segment([(0, 0), (0.25, 0)]),
                              Segment([(0.75, 0.4), (0.25, 0.4), (0.25, -0.4), (0.75, -0.4)]),
                              SegmentPoly([(0.42, -0.18), (0.58, -0.18), (0.58, 0.18), (0.42, 0.18)], fill="#444444"),
                              Segment([(0.58, 0), (1.0, 0)])]

    class Tyre(elm.Element2Term):
        """A tyre contact: the road surface (hatched) and the wheel that can leave it."""
        def __init__(self, **kw):
            super().__init__(**kw)
            hatch = [Segment([(0.3, y), (0.2, y - 0.1)]) for y in (-0.3, -0.1, 0.1, 0.3)]
            self.segments += [Segment([(0, 0), (0.3, 0)]), Segment([(0.3, -0.4), (0.3, 0.4)], lw=2), *hatch,
                              SegmentCircle((0.6, 0), 0.27), SegmentCircle((0.6, 0), 0.08),
                              Segment([(0.87, 0), (1.0, 0)])]

    def spring():
        return elm.ResistorIEEE()

    def sine():
        return elm.SourceSin()

    return {"spring": spring, "torsional_spring": spring, "damper": Dashpot, "rotational_damper": Dashpot,
            "inerter": InerterSym, "rotational_inerter": InerterSym, "mass": MassSym, "inertia": MassSym,
            "sprag_clutch": Clutch, "coulomb_friction": Friction, "rotational_friction": Friction,
            "resistor": elm.ResistorIEC, "capacitor": elm.Capacitor, "inductor": elm.Inductor2,
            "diode": elm.Diode, "velocity_source": sine, "angular_velocity_source": sine,
            "displacement_source": sine, "voltage_source": elm.SourceV, "force_source": elm.SourceI,
            "torque_source": elm.SourceI, "current_source": elm.SourceI, "end_stop": Stop,
            "rotational_end_stop": Stop, "backlash": Backlash, "rotational_backlash": Backlash,
            "tyre_contact": Tyre}
