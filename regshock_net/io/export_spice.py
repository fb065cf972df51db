"""`regshock export FILE --to spice`: a self-contained ngspice deck of a netlist in the
force-current analogy (DESIGN section 2), whose `.control` block prints every element's mean
power over the run's window, one line `NAME.mean_power = VALUE` [W], named as
`simulate --json` names them (macros as the sum of their members).

Mapping: across store -> C, flow store -> L (coef 1/k), conductance -> R = 1/c, across source
-> B voltage source, flow source -> B current source (a through source injects into its first
node: the reverse of SPICE's `I n+ n-`), ideal two-port -> E (u2 = n u1) with F (f1 = -n f2),
diode and sprag clutch -> XSPICE `sidiode`, Coulomb friction -> a B source saturating at f_c both
ways, an elastic contact (stop, backlash, tyre) -> a B current source of its Kelvin-Voigt law on
its displacement, integrated on a 1 F node. Rigid contacts (restitution) are refused by name.
Every element has a 0 V ammeter in series, so its flow is a branch current. The run starts at
the engine's consistent start (IC= on every store, `uic`).
"""
from __future__ import annotations

import math
import re
from dataclasses import dataclass

from ..core.elements import GROUND, Kind
from ..core.errors import ParameterError
from ..core.waveforms import Table
from .export_common import BACKLASH, CONTACTS, FRICTION, ONE_WAY, STOPS, Exported, Part, rigid_refusal, \
    table_points, waveform_terms

RON_FRACTION = 1e-6      # r_on of an ideal switch: this fraction of the network's least impedance
ROFF_FACTOR = 1e6        # r_off: this multiple of its largest impedance
EPSILON_FRACTION = 1e-4  # the sidiode's blend width: this fraction of the network's across scale
CORNER_FACTOR = 1e3      # the blend's upper corner (epsilon / 2 r_on) lies beyond this multiple of the
                         # largest flow: ngspice 39's sidiode does not converge across that corner
STEPS_PER_PERIOD = 5000  # the largest time step: this fraction of the fastest input's period,
STEPS_PER_NATURAL_PERIOD = 3000   # and this fraction of the network's shortest natural period
TOL_FRACTION = 1e-9      # abstol, vntol: this fraction of the largest flow, across the engine's run shows
ROUNDING = 1e-13         # a current's rounding through r_on, relative to across / r_on (500 ulps)
RELTOL = 1e-6            # .options reltol (the SPICE default is 1e-3)
LETTERS = {Kind.ACROSS_STORE: "C", Kind.FLOW_STORE: "L", Kind.CONDUCTANCE: "R",
           Kind.ACROSS_SOURCE: "B", Kind.FLOW_SOURCE: "B"}
DOMAIN_UNITS = {"translational": "velocity [m/s], force [N]",
                "rotational": "angular velocity [rad/s], torque [N m]",
                "electrical": "voltage [V], current [A]"}


@dataclass(frozen=True)
class SwitchScale:
    """The near-ideal diode of an ideal switch: on and off resistances [across/flow], the
    default blend width [across] of the sidiode's corners (a switch's own: ``_epsilon``)."""
    r_on: float
    r_off: float
    epsilon: float


def num(x: float) -> str:
    """A number as SPICE reads it, to the last digit (no SPICE scale suffixes)."""
    return repr(float(x)).replace("inf", "1e308")


def switch_scale(ex: Exported) -> SwitchScale:
    """r_on, r_off and the blend width from the impedances of the network's passive parts at
    its fastest input frequency (R = 1/c, 1/(omega C), omega L) and its across scale."""
    w = ex.omega()
    z = []
    for p in ex.parts:
        if p.kind is Kind.CONDUCTANCE:
            z.append(1 / p.value)
        elif p.kind is Kind.ACROSS_STORE:
            z.append(1 / (w * p.value))
        elif p.kind is Kind.FLOW_STORE:
            z.append(w * p.value)
    z = [x for x in z if x > 0 and math.isfinite(x)] or [1.0]
    epsilon = EPSILON_FRACTION * ex.scales.across
    corners = [_epsilon(p, ex, epsilon) / (2 * CORNER_FACTOR * (ex.scales.switch_flow.get(p.name) or ex.scales.flow))
               for p in ex.parts if p.type_name in ONE_WAY]
    return SwitchScale(min([RON_FRACTION * min(z), *corners]), ROFF_FACTOR * max(z), epsilon)


class _Names:
    """SPICE names: nodes and elements get an index prefix (SPICE folds case) and keep a
    readable, sanitised tail; ground is node 0."""

    def __init__(self, ex: Exported):
        self.node = {GROUND: "0"}
        for i, n in enumerate(ex.nodes(), 1):
            self.node[n] = f"n{i}_{_clean(n)}"
        self.part = {p.name: f"{i}_{_clean(p.name)}" for i, p in enumerate(ex.parts, 1)}


def _clean(name: str) -> str:
    return re.sub(r"[^A-Za-z0-9_]", "_", name)[:40]


def spice_deck(ex: Exported, source: str = "") -> str:
    """The ngspice deck of an exported netlist (``export_common.export_view``); `source`
    names the netlist file in the header."""
    check_exportable(ex)
    names = _Names(ex)
    sw = switch_scale(ex)
    lines = _header(ex, names, sw, source)
    models: dict[str, str] = {}
    powers: list[tuple[str, str]] = []
    for p in ex.parts:
        body, power = _element(p, names, ex, sw, models)
        lines += body
        powers.append((p.name, power))
    lines += ["", *models.values(), ""]
    lines += _analysis(ex, powers, names)
    return "\n".join(lines) + "\n"


def _header(ex: Exported, names: _Names, sw: SwitchScale, source: str) -> list[str]:
    w = ex.window
    doms = ex.model.network.node_domains()
    out = [f"* {ex.name}: written by 'regshock export{' ' + source if source else ''} --to spice'",
           "*",
           "* Force-current (mobility) analogy, DESIGN section 2: a node voltage is the node's across",
           "* variable and a branch current the element's flow, in SI units by domain:",
           *[f"*   {d:<14} {u}" for d, u in DOMAIN_UNITS.items()],
           "* so capacitance = mass, inertance or inertia [kg, kg m^2] or capacitance [F]; inductance =",
           "* 1/stiffness [m/N, rad/(N m)] or inductance [H]; resistance = 1/damping [m/(N s), rad/(N m s)]",
           "* or resistance [ohm]; power v*i [W] in every domain. Ground (node 0) is every domain's",
           "* reference. A regshock through source [a, b] drives its waveform into node a.",
           "*",
           "* Nodes:"]
    out += [f"*   {names.node[n]:<24} {n} [{doms.get(n, '?')}]" for n in ex.nodes()]
    if any(p.type_name in ONE_WAY + FRICTION for p in ex.parts):
        out += ["*",
                "* Switches are XSPICE 'sidiode' models. An ideal switch (r_on = 0) conducts through",
                f"* r_on = {sw.r_on:.3g}: {RON_FRACTION:g} x the network's least impedance at its fastest input",
                f"* ({ex.omega():.6g} rad/s) or less, so that the sidiode's upper blend corner, epsilon / (2 r_on),",
                f"* lies beyond {CORNER_FACTOR:g} x the largest flow the engine shows through each switch (ngspice's",
                f"* sidiode does not converge across it); off it leaks through r_off = {sw.r_off:.3g}",
                f"* ({ROFF_FACTOR:g} x the largest impedance). epsilon is {EPSILON_FRACTION:g} x the largest |across| the",
                "* engine shows on the switch. A diode's own r_on is a resistor in series; Coulomb friction is a",
                "* B source, a stiff damper 1/r_on saturating at +-f_c. The engine's switches are exact",
                "* (complementarity); these choices bias the powers by about r_on/Z and epsilon/across."]
    out += ["*",
            f"* Run: 0 .. {w.t_end:.12g} s from the engine's consistent start (IC= on every store, uic);",
            f"* mean powers over [{w.t0:.12g}, {w.t_end:.12g}] s" +
            (" (the last period of a run long enough for the slowest transient to decay:" if w.steady else "."),
            *(["*  the steady state that 'regshock simulate' computes directly)."] if w.steady else []),
            "*     ngspice -b deck.cir     (prints NAME.mean_power = VALUE [W] lines)",
            ""]
    return out


def _element(p: Part, names: _Names, ex: Exported, sw: SwitchScale, models: dict[str, str]
             ) -> tuple[list[str], str]:
    """The SPICE lines of one part and the expression of its absorbed power."""
    tag = names.part[p.name]
    meter = f"vf{tag}"
    a, b = (names.node[n] for n in p.nodes[:2])
    mid = f"m{tag}"
    lines = [f"* {p.name}: {p.type_name}" + (f" {p.params}" if p.params else "")]
    across = _across(a, b)
    flow = f"i({meter})"
    if p.two_port:
        a2, b2 = (names.node[n] for n in p.nodes[2:])
        lines += [f"E{tag} {a2} {mid} {a} {b} {num(p.value)}", f"{meter} {mid} {b2} 0",
                  f"F{tag} {a} {b} {meter} {num(-p.value)}"]
        return lines, f"({num(-p.value)}*{flow}*{across}+{flow}*{_across(a2, b2)})"
    if p.type_name in FRICTION:           # stick: a stiff damper 1/r_on; slip: +-f_c
        level = num(p.params.get("f_c", p.params.get("t_c")))
        lines.append(f"B{tag} {a} {mid} I=max(-{level},min({level},{_across(a, b)}/{num(sw.r_on)}))")
    elif p.type_name in CONTACTS:
        lines += _contact(p, tag, a, b, mid)
    elif p.type_name in ONE_WAY:
        r_on = p.params.get("r_on", 0.0)
        inner = f"r{tag}" if r_on > 0 else mid      # a diode's own r_on: a resistor in series
        lines.append(f"A{tag} {a} {inner} {_switch_model(p, sw, models, _epsilon(p, ex, sw.epsilon))}")
        if r_on > 0:
            lines.append(f"Rs{tag} {inner} {mid} {num(r_on)}")
    elif p.kind in (Kind.ACROSS_SOURCE, Kind.FLOW_SOURCE):
        lines += _source(p, tag, a, mid, ex)
    elif p.kind is Kind.ACROSS_STORE:
        lines.append(f"C{tag} {a} {mid} {num(p.value)} IC={num(ex.initial.get(p.name, 0.0))}")
    elif p.kind is Kind.FLOW_STORE:
        lines.append(f"L{tag} {a} {mid} {num(p.value)} IC={num(ex.initial.get(p.name, 0.0))}")
    elif p.kind is Kind.CONDUCTANCE:
        lines.append(f"R{tag} {a} {mid} {num(1 / p.value)}")
    else:
        raise ParameterError(f"{p.type_name} cannot be written as a SPICE element", element=p.name)
    lines.append(f"{meter} {mid} {b} 0")
    return lines, f"({flow}*{across})"


def _contact(p: Part, tag: str, a: str, b: str, mid: str) -> list[str]:
    """An elastic contact: its displacement x = x_a - x_b since the start is the voltage of a 1 F
    node fed by a current u_a - u_b (a 1e15 ohm leak gives it a DC path); its flow a -> b is the
    Kelvin-Voigt law on the penetration p: u(p) max(0, k p + c p') (a stop; backlash both ways;
    a tyre: p = x + preload/k, less the preload). A damped contact's force steps by c p' at a
    touch: its flow also charges a 1 F sensor node, so that ngspice's truncation-error control
    sees the step and shortens its steps there (measured on contacts.yaml: a third of the error without it)."""
    k, c = p.params["k"], p.params.get("c", 0.0)
    x, u = f"x{tag}", _across(a, b)
    lines = [f"Gx{tag} 0 {x} {a} {b} 1", f"Cx{tag} {x} 0 1 IC=0", f"Rx{tag} {x} 0 1e15"]
    if c > 0:
        lines += [f"Fy{tag} 0 y{tag} vf{tag} 1", f"Cy{tag} y{tag} 0 1 IC=0", f"Ry{tag} y{tag} 0 1e15"]

    def push(pen: str, rate: str) -> str:          # the force of penetration pen closing at rate
        return f"u({pen})*max(0,{num(k)}*({pen})+{num(c)}*({rate}))"
    if p.type_name in STOPS:
        law = push(f"v({x})-{num(p.params['gap'])}", u)
    elif p.type_name in BACKLASH:
        half = num(p.params["play"] / 2)
        law = f"{push(f'v({x})-{half}', u)}-{push(f'-v({x})-{half}', f'-{u}')}"
    else:
        preload = p.params["preload"]
        law = f"{push(f'v({x})+{num(preload / k)}', u)}-{num(preload)}"
    return lines + [f"B{tag} {a} {mid} I={law}"]


def _across(a: str, b: str) -> str:
    """The across of a branch from a to b as an ngspice vector expression."""
    va, vb = ("0" if n == "0" else f"v({n})" for n in (a, b))
    return f"({va}-{vb})" if vb != "0" else va


def _source(p: Part, tag: str, a: str, mid: str, ex: Exported) -> list[str]:
    """A source as a B element on the waveform expression (a table: a PWL signal node)."""
    lines = []
    if isinstance(p.waveform, Table):
        pts = table_points(p.waveform, p.order, p.scale, ex.window.t_end)
        lines.append(f"Vs{tag} s{tag} 0 PWL(" + " ".join(f"{num(t)} {num(v)}" for t, v in pts) + ")")
        expr = f"v(s{tag})"
    elif not p.waveform.analytic:
        raise ParameterError(f"the {type(p.waveform).__name__} waveform cannot be written for SPICE", element=p.name)
    else:
        sines, poly = waveform_terms(p.waveform, p.order, p.scale)
        terms = [f"{num(amp)}*sin({num(om)}*time+{num(ph)})" for amp, om, ph in sines]
        terms += [f"{num(c)}*pwr(time,{k})" if k else num(c) for k, c in enumerate(poly) if c != 0.0]
        expr = "+".join(terms) or "0"
    if p.kind is Kind.ACROSS_SOURCE:
        lines.append(f"B{tag} {a} {mid} V={_wrap(expr)}")
    else:                                 # f (a -> b through it) = -s: s enters node a
        lines.append(f"B{tag} {a} {mid} I={_wrap('-(' + expr + ')')}")
    return lines


def _wrap(expr: str, width: int = 200) -> str:
    """A long B-source expression continued over '+' lines."""
    out, line = [], ""
    for piece in re.split(r"(?<=\))\+", expr):
        add = piece if not line else "+" + piece
        if line and len(line) + len(add) > width:
            out.append(line)
            line = "+" + piece
        else:
            line += add
    out.append(line)
    return "\n+ ".join(out)


def _epsilon(p: Part, ex: Exported, default: float) -> float:
    """A switch's blend width: EPSILON_FRACTION of the largest |across| the engine's run shows
    on it (the network's across scale if it shows none)."""
    seen = ex.scales.switch_across.get(p.name, 0.0)
    return float(f"{EPSILON_FRACTION * seen:.2g}") if seen > 0 else default


def _switch_model(p: Part, sw: SwitchScale, models: dict[str, str], epsilon: float) -> str:
    """The name of the sidiode model of a switch (made once per parameter set)."""
    text = (f"sidiode(ron={num(sw.r_on)} roff={num(sw.r_off)} vfwd={num(p.params.get('v_f', 0.0))} "
            f"epsilon={num(epsilon)} revepsilon={num(epsilon)})")
    for name, line in models.items():
        if line.split(" ", 2)[2] == text:
            return name
    name = f"sw{len(models) + 1}"
    models[name] = f".model {name} {text}"
    return name


def _analysis(ex: Exported, powers: list[tuple[str, str]], names: _Names) -> list[str]:
    w = ex.window
    step = min(2 * math.pi / ex.omega() / STEPS_PER_PERIOD, w.t_end / 10000)
    if ex.natural() > 0:
        step = min(step, 2 * math.pi / ex.natural() / STEPS_PER_NATURAL_PERIOD)
    tol, r_on = ex.scales, switch_scale(ex).r_on
    # abstol above the rounding of a current through r_on (across * 1e-16 / r_on), so Newton can converge
    abstol = max(TOL_FRACTION * tol.flow, ROUNDING * tol.across / r_on)
    lines = [f".options reltol={RELTOL:g} abstol={abstol:.3g} vntol={TOL_FRACTION * tol.across:.3g} method=gear",
             f".tran {num(step)} {num(w.t_end)} 0 {num(step)} uic",
             "", ".control", "set noaskquit", "run"]
    vec = {}
    for name, expr in powers:
        v = f"p{names.part[name]}"
        vec[name] = v
        lines.append(f"let {v} = {expr}")
    for macro, members in ex.macros.items():
        v = f"pm{len(vec) + 1}"
        lines.append(f"let {v} = " + "+".join(vec[m] for m in members if m in vec))
        vec[macro] = v
    span = num(w.t_end - w.t0)
    for name, v in vec.items():       # integ is trapezoidal on the time points; avg is first order
        lines += [f"meas tran e{v} integ {v} from={num(w.t0)} to={num(w.t_end)}", f"let m{v} = e{v}/{span}"]
    lines += [f'echo "{name}.mean_power = $&m{v}"' for name, v in vec.items()]
    lines += [".endc", ".end"]
    return lines


def refusals(ex: Exported) -> list[str]:
    """The parts SPICE cannot express here, each with why (empty: the deck is exact up to the
    switches' resistances)."""
    out = []
    for p in ex.parts:
        rigid = rigid_refusal(p, "SPICE")
        if rigid:
            out.append(rigid)
        elif not (p.type_name in ONE_WAY + FRICTION + CONTACTS or p.kind is not None or p.two_port):
            out.append(f"{p.name} ({p.type_name}): has no SPICE element here")
    return out


def check_exportable(ex: Exported) -> None:
    """ParameterError naming every part SPICE cannot express."""
    problems = refusals(ex)
    if problems:
        raise ParameterError("cannot export to SPICE: " + "; ".join(problems),
                             element=problems[0].split(" ", 1)[0])
