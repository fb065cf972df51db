"""`regshock export FILE --to modelica`: a Modelica model of a netlist on the Modelica Standard
Library 4 (Mechanics.Translational, Mechanics.Rotational, Electrical.Analog, Blocks.Sources).

Each primitive element becomes one MSL component whose connectors join at the netlist's nodes
(`connect` statements); `ground` is a Fixed flange per mechanical domain and an electrical
Ground. The inerters, which MSL lacks, are two small models defined in the file (two flanges
and f = b d(v_a - v_b)/dt). Sources are driven by RealExpression blocks of `time` holding the
waveform's sines and polynomial (a table: a TimeTable). Every element gets its absorbed power
`P_<name>` [W] (the sum over its connectors of flow times across) and its energy over the
averaging window `E_<name>` [J], so `E_<name> / (t_end - t0)` is the mean power that
`regshock simulate --json` reports. Stores start at the engine's consistent start (start values).
"""
from __future__ import annotations

import math
import re
from dataclasses import dataclass

from ..core.elements import ELECTRICAL, GROUND, ROTATIONAL, TRANSLATIONAL, Kind
from ..core.errors import ParameterError
from ..core.waveforms import Table
from .export_common import BACKLASH, CONTACTS, FRICTION, Exported, Part, rigid_refusal, table_points, \
    waveform_terms

T, R, E = "Modelica.Mechanics.Translational", "Modelica.Mechanics.Rotational", "Modelica.Electrical.Analog"
FLANGE = {TRANSLATIONAL: ("s", "f"), ROTATIONAL: ("phi", "tau"), ELECTRICAL: ("v", "i")}
# linear one-ports by (kind, domain): MSL class, parameter name, connectors [a, b]
ONE_PORTS = {
    (Kind.CONDUCTANCE, TRANSLATIONAL): (f"{T}.Components.Damper", "d", ("flange_a", "flange_b")),
    (Kind.CONDUCTANCE, ROTATIONAL): (f"{R}.Components.Damper", "d", ("flange_a", "flange_b")),
    (Kind.CONDUCTANCE, ELECTRICAL): (f"{E}.Basic.Resistor", "R", ("p", "n")),
    (Kind.FLOW_STORE, TRANSLATIONAL): (f"{T}.Components.Spring", "c", ("flange_a", "flange_b")),
    (Kind.FLOW_STORE, ROTATIONAL): (f"{R}.Components.Spring", "c", ("flange_a", "flange_b")),
    (Kind.FLOW_STORE, ELECTRICAL): (f"{E}.Basic.Inductor", "L", ("p", "n")),
    (Kind.ACROSS_STORE, TRANSLATIONAL): ("Inerter", "b", ("flange_a", "flange_b")),
    (Kind.ACROSS_STORE, ROTATIONAL): ("RotationalInerter", "b", ("flange_a", "flange_b")),
    (Kind.ACROSS_STORE, ELECTRICAL): (f"{E}.Basic.Capacitor", "C", ("p", "n")),
}
MASSES = {TRANSLATIONAL: (f"{T}.Components.Mass", "m"), ROTATIONAL: (f"{R}.Components.Inertia", "J")}
# sources by (kind, domain, derivative order of the waveform): class, input, connectors [a, b]
SOURCES = {
    (Kind.ACROSS_SOURCE, TRANSLATIONAL, 0): (f"{T}.Sources.Speed(exact=true, useSupport=true)", "v_ref", ("flange", "support")),
    (Kind.ACROSS_SOURCE, TRANSLATIONAL, 1): (f"{T}.Sources.Position(exact=true, useSupport=true)", "s_ref", ("flange", "support")),
    (Kind.ACROSS_SOURCE, ROTATIONAL, 0): (f"{R}.Sources.Speed(exact=true, useSupport=true)", "w_ref", ("flange", "support")),
    (Kind.ACROSS_SOURCE, ROTATIONAL, 1): (f"{R}.Sources.Position(exact=true, useSupport=true)", "phi_ref", ("flange", "support")),
    (Kind.ACROSS_SOURCE, ELECTRICAL, 0): (f"{E}.Sources.SignalVoltage", "v", ("p", "n")),
    (Kind.FLOW_SOURCE, TRANSLATIONAL, 0): (f"{T}.Sources.Force(useSupport=true)", "f", ("flange", "support")),
    (Kind.FLOW_SOURCE, ROTATIONAL, 0): (f"{R}.Sources.Torque(useSupport=true)", "tau", ("flange", "support")),
    # MSL's current source drives its current out of n: n is the regshock source's node a
    (Kind.FLOW_SOURCE, ELECTRICAL, 0): (f"{E}.Sources.SignalCurrent", "i", ("n", "p")),
}
# two-ports by type: class with its ratio parameter (as a function of n), connectors [a1, b1, a2, b2]
TWO_PORTS = {
    "gear": (f"{R}.Components.IdealGear(useSupport=true, ratio={{}})", lambda n: 1 / n,
             ("flange_a", "support", "flange_b", "support")),
    "lead_screw": (f"{R}.Components.IdealGearR2T(useSupportR=true, useSupportT=true, ratio={{}})", lambda n: n,
                   ("flangeT", "supportT", "flangeR", "supportR")),
    "dc_machine": (f"{E}.Basic.RotationalEMF(useSupport=true, k={{}})", lambda n: n, ("flange", "support", "p", "n")),
    "linear_machine": (f"{E}.Basic.TranslationalEMF(useSupport=true, k={{}})", lambda n: n,
                       ("flange", "support", "p", "n")),
}
# a switch: class, connectors [a, b]
SWITCHES = {
    # f_normalized = 0: the clutch part is free and only the freewheel acts: locked while
    # w_rel = w_b - w_a <= 0, free once the driven side b turns faster
    "sprag_clutch": (f"{R}.Components.OneWayClutch(fn_max=1, cgeo=1e-9)", ("flange_a", "flange_b")),
    "diode": (f"{E}.Ideal.IdealDiode", ("p", "n")),
    # MSL's Brake rubs its (rigidly joined) flanges on its support: flange_a at a, support at b
    "coulomb_friction": (f"{T}.Components.Brake(useSupport=true, mu_pos=[0, 1], peak=1, cgeo=1, fn_max={{}})",
                         ("flange_a", "support")),
    "rotational_friction": (f"{R}.Components.Brake(useSupport=true, mu_pos=[0, 1], peak=1, cgeo=1, fn_max={{}})",
                            ("flange_a", "support")),
}
GROUNDS = {TRANSLATIONAL: (f"{T}.Components.Fixed", "flange"), ROTATIONAL: (f"{R}.Components.Fixed", "flange"),
           ELECTRICAL: (f"{E}.Basic.Ground", "p")}
# an elastic contact: the Kelvin-Voigt unilateral law of components/contacts.py. Not MSL's
# ElastoGap / ElastoBacklash: those measure the gap on absolute flange positions and cap the
# damping force at the spring force (|f_d| <= |f_c|), where the engine's law is max(0, k p + c p')
CONTACT_MODEL = """  // flow a -> b: max(0, k (x - upper) + c der(x)) while x > upper, less max(0, k (lower - x) - c der(x))
  // while x < lower, less a constant preload; the flange force f = -flow (as a Spring's)
  model {name} "{what} elastic contact (regshock_net): Kelvin-Voigt, unilateral"
    extends {lib}.Interfaces.PartialCompliant;
    parameter Real k(unit="{k}") "stiffness";
    parameter Real c(unit="{c}") = 0 "damping";
    parameter Real upper(unit="{x}") "contact while x > upper";
    parameter Real lower(unit="{x}") = -Modelica.Constants.inf "and while x < lower (backlash)";
    parameter Real preload(unit="{f}") = 0 "a constant flow -preload (a tyre's static load)";
    Real x(unit="{x}", start=0, fixed=true) "x_a - x_b since the start";
    Real v(unit="{v}") "der(x)";
  equation
    v = -der({rel});
    der(x) = v;
    {force} = preload - (if x > upper then max(0, k*(x - upper) + c*v) else 0)
      + (if x < lower then max(0, k*(lower - x) - c*v) else 0);
  end {name};
"""
CONTACTS_MODELS = {
    TRANSLATIONAL: ("Contact", dict(what="Translational", lib=T, k="N/m", c="N.s/m", x="m", f="N", v="m/s",
                                    rel="s_rel", force="f")),
    ROTATIONAL: ("RotationalContact", dict(what="Rotational", lib=R, k="N.m/rad", c="N.m.s/rad", x="rad", f="N.m",
                                           v="rad/s", rel="phi_rel", force="tau")),
}
INERTERS = f"""  model Inerter "Translational inerter: f = b d(v_a - v_b)/dt, no mass of its own"
    extends {T}.Interfaces.PartialCompliant;
    parameter Modelica.Units.SI.Mass b "inertance";
    Modelica.Units.SI.Velocity v_rel(start=0) "v_b - v_a";
  equation
    v_rel = der(s_rel);
    f = b*der(v_rel);
  end Inerter;

  model RotationalInerter "Rotational inerter: tau = b d(w_a - w_b)/dt, no inertia of its own"
    extends {R}.Interfaces.PartialCompliant;
    parameter Modelica.Units.SI.Inertia b "inertance";
    Modelica.Units.SI.AngularVelocity w_rel(start=0) "w_b - w_a";
  equation
    w_rel = der(phi_rel);
    tau = b*der(w_rel);
  end RotationalInerter;
"""


@dataclass
class _Component:
    name: str                           # Modelica instance name
    declaration: str
    pins: list[tuple[str, str, str]]    # (node, connector, domain)


def declare(spec: str, name: str, extra: str = "") -> str:
    """A component declaration from 'Class(modifiers)' (or 'Class'), its instance name and
    further modifiers: 'Class name(modifiers, extra);'."""
    cls, _, mods = spec.partition("(")
    mods = ", ".join(m for m in (mods.rstrip(")"), extra) if m)
    return f"{cls} {name}({mods});" if mods else f"{cls} {name};"


def num(x: float) -> str:
    return repr(float(x))


def ident(name: str) -> str:
    """A Modelica identifier of an engine name ('rectifier.forward' -> 'rectifier_forward')."""
    out = re.sub(r"[^A-Za-z0-9_]", "_", name)
    return out if re.match(r"[A-Za-z]", out) else "x_" + out


def modelica_model(ex: Exported, source: str = "") -> str:
    """The Modelica text of an exported netlist (``export_common.export_view``)."""
    doms = ex.model.network.node_domains()
    model = ident(ex.name)
    comps, blocks, equations = [], [], []
    names = _unique_names(ex)
    for p in ex.parts:
        comp, extra, eqs = _component(p, names[p.name], doms, ex)
        comps.append(comp)
        blocks += extra
        equations += eqs
    grounds = _grounds(comps)
    connects = _connects(comps + grounds)
    w = ex.window
    lines = [f"// {ex.name}: written by 'regshock export{' ' + source if source else ''} --to modelica'",
             "// Modelica Standard Library 4. Mean power of element X over the window [t0, t_end]:",
             f"// E_X / (t_end - t0) [W], t0 = {w.t0:.12g} s, t_end = {w.t_end:.12g} s.",
             f"model {model} \"{ex.name} (regshock_net export)\"", INERTERS, *_contact_models(ex, doms),
             f"  parameter Modelica.Units.SI.Time t0 = {num(w.t0)} \"start of the averaging window\";"]
    lines += [f"  {c.declaration}" for c in comps + grounds] + [f"  {b}" for b in blocks]
    lines += [f"  Modelica.Units.SI.Power P_{names[p.name]} \"absorbed power of {p.name}\";" for p in ex.parts]
    lines += [f"  Modelica.Units.SI.Energy E_{names[p.name]}(start=0, fixed=true) \"energy of {p.name} over "
              f"[t0, time]\";" for p in ex.parts]
    lines.append("equation")
    lines += [f"  {c}" for c in connects] + [f"  {e}" for e in equations]
    for p, c in zip(ex.parts, comps):
        lines.append(f"  P_{names[p.name]} = {_power(c)};")
        lines.append(f"  der(E_{names[p.name]}) = if time >= t0 then P_{names[p.name]} else 0;")
    lines += [f"  annotation(experiment(StartTime=0, StopTime={num(w.t_end)}, Interval={num(_interval(ex))}, "
              f"Tolerance=1e-08));", f"end {model};"]
    return "\n".join(lines) + "\n"


def _interval(ex: Exported) -> float:
    return min(2 * math.pi / ex.omega() / 1000, ex.window.t_end / 5000)


def _unique_names(ex: Exported) -> dict[str, str]:
    out, taken = {}, set()
    for p in ex.parts:
        base = ident(p.name)
        name, k = base, 2
        while name.lower() in taken:
            name, k = f"{base}_{k}", k + 1
        taken.add(name.lower())
        out[p.name] = name
    return out


def _component(p: Part, name: str, doms: dict[str, str], ex: Exported) -> tuple[_Component, list[str], list[str]]:
    """One part's component declaration and pins, with its signal blocks and equations."""
    dom = _domain(p, doms)
    if p.two_port:
        if p.type_name not in TWO_PORTS:
            raise ParameterError(f"{p.type_name} has no Modelica Standard Library counterpart here", element=p.name)
        cls, ratio, pins = TWO_PORTS[p.type_name]
        if p.type_name == "gear" and p.nodes[1] != p.nodes[3]:
            raise ParameterError("a gear whose two ports have different references has no single MSL IdealGear "
                                 "(one support); give both ports the same reference node", element=p.name)
        d2 = doms.get(p.nodes[2], GROUND_DOMAIN.get(p.type_name, dom))
        doms_of = [dom, dom, d2, d2]
        comp = _Component(name, declare(cls.format(num(ratio(p.value))), name),
                          [(n, c, d) for n, c, d in zip(p.nodes, pins, doms_of)])
        if p.type_name == "gear":
            comp.pins = comp.pins[:3]          # one support, at the common reference
        return comp, [], []
    if p.type_name in CONTACTS:
        return _contact(p, name, dom), [], []
    if p.switching:
        if p.type_name not in SWITCHES:
            raise ParameterError(f"{p.type_name} has no Modelica Standard Library counterpart here", element=p.name)
        cls, pins = SWITCHES[p.type_name]
        blocks, eqs = [], []
        if p.type_name == "diode":
            from .export_spice import switch_scale
            sw = switch_scale(ex)
            cls += f"(Ron={num(p.params.get('r_on', 0.0) or sw.r_on)}, Goff={num(1 / sw.r_off)}, " \
                   f"Vknee={num(p.params.get('v_f', 0.0))})"
        elif p.type_name in FRICTION:
            cls = cls.format(num(p.params.get("f_c", p.params.get("t_c"))))
            blocks.append(f"Modelica.Blocks.Sources.Constant press_{name}(k=1) \"friction always pressed\";")
            eqs.append(f"connect(press_{name}.y, {name}.f_normalized);")
        else:
            blocks.append(f"Modelica.Blocks.Sources.Constant free_{name}(k=0) \"only the freewheel acts\";")
            eqs.append(f"connect(free_{name}.y, {name}.f_normalized);")
        return _Component(name, declare(cls, name), [(n, c, dom) for n, c in zip(p.nodes, pins)]), blocks, eqs
    if p.kind in (Kind.ACROSS_SOURCE, Kind.FLOW_SOURCE):
        return _source(p, name, dom, ex)
    if p.kind is Kind.ACROSS_STORE and p.nodes[1] == GROUND and p.type_name in ("mass", "inertia") \
            and dom in MASSES:
        cls, par = MASSES[dom]
        start = _start(p, ex)
        return _Component(name, declare(cls, name, f"{par}={num(p.value)}{start}"),
                          [(p.nodes[0], "flange_a", dom)]), [], []
    cls, par, pins = ONE_PORTS[(p.kind, dom)]
    value = 1 / p.value if p.kind is Kind.FLOW_STORE and dom != ELECTRICAL else \
        1 / p.value if p.kind is Kind.CONDUCTANCE and dom == ELECTRICAL else p.value
    return _Component(name, declare(cls, name, f"{par}={num(value)}{_start(p, ex)}"),
                      [(n, c, dom) for n, c in zip(p.nodes, pins)]), [], []


def _contact_models(ex: Exported, doms: dict[str, str]) -> list[str]:
    """The contact models (one per mechanical domain) the file's contacts use."""
    used = {_domain(p, doms) for p in ex.parts if p.type_name in CONTACTS}
    return [CONTACT_MODEL.format(name=name, **fields) for d, (name, fields) in CONTACTS_MODELS.items() if d in used]


def _contact(p: Part, name: str, dom: str) -> _Component:
    """An elastic stop, backlash or tyre as the file's contact model; a rigid one is refused."""
    rigid = rigid_refusal(p, "Modelica")
    if rigid:
        raise ParameterError(rigid, element=p.name)
    k = p.params["k"]
    mods = [f"k={num(k)}", f"c={num(p.params.get('c', 0.0))}"]
    if p.type_name in BACKLASH:
        mods += [f"upper={num(p.params['play'] / 2)}", f"lower={num(-p.params['play'] / 2)}"]
    elif p.type_name == "tyre_contact":
        mods += [f"upper={num(-p.params['preload'] / k)}", f"preload={num(p.params['preload'])}"]
    else:
        mods.append(f"upper={num(p.params['gap'])}")
    cls = CONTACTS_MODELS[dom][0]
    return _Component(name, declare(cls, name, ", ".join(mods)), [(n, c, dom) for n, c in zip(p.nodes, ("flange_a", "flange_b"))])


GROUND_DOMAIN = {"gear": ROTATIONAL, "lead_screw": ROTATIONAL, "dc_machine": ELECTRICAL, "linear_machine": ELECTRICAL}


def _domain(p: Part, doms: dict[str, str]) -> str:
    for n in p.nodes[:2]:
        if n != GROUND and n in doms:
            return doms[n]
    return {"lead_screw": TRANSLATIONAL, "linear_machine": TRANSLATIONAL}.get(p.type_name, ROTATIONAL)


def _start(p: Part, ex: Exported) -> str:
    """Start values of a store at the engine's consistent start (not fixed: a store that
    another element fixes, e.g. an inertia under a velocity source, stays consistent)."""
    v = ex.initial.get(p.name, 0.0)
    if p.kind is Kind.ACROSS_STORE:
        if p.type_name in ("mass", "inertia"):
            return f", {'v' if p.type_name == 'mass' else 'w'}(start={num(v)})"
        if p.type_name == "capacitor":
            return f", v(start={num(v)})"
        return f", {'v_rel' if p.type_name == 'inerter' else 'w_rel'}(start={num(-v)})"
    if p.kind is Kind.FLOW_STORE:
        if p.type_name == "inductor":
            return f", i(start={num(v)})"
        rel = "s_rel" if p.type_name == "spring" else "phi_rel"
        return f", {rel}(start={num(-v * p.value)})"       # f = c (s_rel - 0) at flange_b = -flow
    return ""


def _source(p: Part, name: str, dom: str, ex: Exported) -> tuple[_Component, list[str], list[str]]:
    wave, order = p.waveform, p.order
    key = (p.kind, dom, order)
    if isinstance(wave, Table) and order == 1:
        key, order = (p.kind, dom, 0), 1                  # a table's slope drives a speed source
    elif order == 1:
        order = 0                                         # a position source takes the waveform itself
    if key not in SOURCES:
        raise ParameterError(f"{p.type_name} has no Modelica source here", element=p.name)
    cls, signal, pins = SOURCES[key]
    block = f"wave_{name}"
    if isinstance(wave, Table):
        pts = table_points(wave, order, p.scale, ex.window.t_end)
        rows = "; ".join(f"{num(t)}, {num(v)}" for t, v in pts)
        decl = f"Modelica.Blocks.Sources.TimeTable {block}(table=[{rows}]);"
    else:
        sines, poly = waveform_terms(wave, order, p.scale)
        terms = [f"{num(a)}*sin({num(w)}*time + {num(ph)})" for a, w, ph in sines]
        terms += [f"{num(c)}*time^{k}" if k else num(c) for k, c in enumerate(poly) if c != 0.0]
        decl = f"Modelica.Blocks.Sources.RealExpression {block}(y={' + '.join(terms) or '0'});"
    comp = _Component(name, declare(cls, name), [(n, c, dom) for n, c in zip(p.nodes, pins)])
    return comp, [decl], [f"connect({block}.y, {name}.{signal});"]


def _grounds(comps: list[_Component]) -> list[_Component]:
    used = {d for c in comps for n, _, d in c.pins if n == GROUND}
    out = []
    for d in (TRANSLATIONAL, ROTATIONAL, ELECTRICAL):
        if d in used:
            cls, pin = GROUNDS[d]
            out.append(_Component(f"ground_{d}", declare(cls, f"ground_{d}"), [(GROUND, pin, d)]))
    return out


def _connects(comps: list[_Component]) -> list[str]:
    """connect() statements joining every connector at each node (ground per domain)."""
    at: dict[tuple[str, str], list[str]] = {}
    for c in comps:
        for node, pin, dom in c.pins:
            at.setdefault((node, dom if node == GROUND else ""), []).append(f"{c.name}.{pin}")
    out = []
    for pins in at.values():
        out += [f"connect({pins[0]}, {other});" for other in pins[1:]]
    return out


def _power(c: _Component) -> str:
    """Absorbed power: the sum over a component's connectors of flow times across rate."""
    terms = []
    seen = set()
    for _, pin, dom in c.pins:
        if pin in seen:
            continue
        seen.add(pin)
        across, flow = FLANGE[dom]
        rate = f"{c.name}.{pin}.{across}" if dom == ELECTRICAL else f"der({c.name}.{pin}.{across})"
        terms.append(f"{c.name}.{pin}.{flow}*{rate}")
    return " + ".join(terms)
