"""Frequency domain (issue 4): impedance, mobility and transfer functions against independent
references: hand-derived closed forms, the numeric phasor solver in tests/reference (which
shares no code with regshock_net) on random networks, through lead screws and gears, and
lcapy (optional) on electrical analogues.

In the force-current analogy mobility = across / flow; for an electrical network that is
V / I, the circuit impedance, so lcapy's ``impedance`` is compared with our ``mobility``.
"""
from __future__ import annotations

import argparse
import contextlib
import copy
import io
import json
import math
import os

import numpy as np
import pytest
import sympy as sp
import yaml
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from reference.phasor import phasors
from reference.random_networks import linear_netlists, log_uniform
from regshock_net import AnalysisError, Network, RegshockError, Sine, loads_netlist
from regshock_net.cli.frequency_commands import add_frequency_commands
from regshock_net.components import (Damper, ForceSource, Gear, Inertia, Inerter, LeadScrew, Mass,
                                     Spring, VelocitySource)
from regshock_net.analyses.frequency import S, FrequencyAnalysis, impedance, mobility, transfer
from helpers import MODELS

RTOL = 1e-8
SETTINGS = dict(deadline=None, suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])
THROUGH = {"translational": "force_source", "electrical": "current_source", "rotational": "torque_source"}


def sym(name):
    return sp.Symbol(name)


def network_of(d: dict):
    return loads_netlist(yaml.safe_dump({"regshock": 1, "name": "random", "elements": d["elements"]}))


def silenced(d: dict, keep: str | None = None, f_drive: float | None = None) -> dict:
    """A copy whose sources are all at 977 Hz (zero at the test frequency) except `keep`,
    which gets a unit cosine at f_drive (phasor 1)."""
    d = copy.deepcopy(d)
    for el in d["elements"]:
        if "waveform" in el:
            if el["name"] == keep:
                el["waveform"] = {"shape": "cosine", "amplitude": 1.0, "frequency": f_drive}
            else:
                el["waveform"] = {"shape": "sine", "amplitude": 1.0, "frequency": 977.0}
    return d


def reference_mobility(d: dict, a: str, b: str, domain: str, f: float) -> complex:
    """x_a - x_b with a unit through source injecting at a and taking out at b."""
    ref = silenced(d)
    ref["elements"].append({"name": "probe", "type": THROUGH[domain], "nodes": [a, b],
                            "waveform": {"shape": "cosine", "amplitude": 1.0, "frequency": f}})
    x, _ = phasors(ref, 2 * math.pi * f)
    return x[a] - x[b]


def assert_close(got, want, rtol=RTOL, floor=1e-12):
    """Relative agreement. An exact zero of either side (a port shorted by a zeroed across
    source, an output cut off by an open) may meet the other's round-off (up to 1e-9 where a
    lead screw scales admittances by (2 pi / l)^2 ~ 1e6: a random geared network once gave
    6e-12 where the reference's phasor solve gave an exact 0)."""
    got, want = complex(got), complex(want)
    if (got == 0 and abs(want) < 1e-9) or (want == 0 and abs(got) < 1e-9):
        return
    assert abs(got - want) <= rtol * abs(want) + floor, f"got {got}, reference {want}"


# ---------------------------------------------------------------------------------------------
# closed forms
# ---------------------------------------------------------------------------------------------

def oscillator(source="force") -> Network:
    """Mass m on spring k and damper c to ground; a source at a second node behind a damper."""
    net = Network("osc", {"m": 2.0, "k": 800.0, "c": 3.0, "c2": 7.0})
    net.add(Mass("mass", ["x"], m=sym("m")), Spring("spring", ["x", "ground"], k=sym("k")),
            Damper("damper", ["x", "ground"], c=sym("c")), Damper("link", ["x", "y"], c=sym("c2")))
    if source == "force":
        net.add(ForceSource("drive", ["y", "ground"], waveform=Sine(1.0, 1.0)))
    else:
        net.add(VelocitySource("drive", ["y", "ground"], waveform=Sine(1.0, 1.0)))
    return net


def test_mobility_closed_form_and_source_zeroing():
    m, k, c, c2 = sym("m"), sym("k"), sym("c"), sym("c2")
    # a zeroed force source is an open: the link damper dangles
    y = mobility(oscillator("force"), ("x", "ground"))
    assert sp.simplify(y.expression - s_over(m * S**2 + c * S + k)) == 0
    # a zeroed velocity source is a short: the link damper is a second damper to ground
    y = mobility(oscillator("velocity"), ("x", "ground"))
    assert sp.simplify(y.expression - s_over(m * S**2 + (c + c2) * S + k)) == 0
    # impedance computed directly is its inverse, exactly
    z = impedance(oscillator("velocity"), "x")
    assert sp.simplify(z.expression * y.expression - 1) == 0
    assert sp.simplify((z * y).expression - 1) == 0


def s_over(den):
    return S / den


def test_resonance_poles_and_numbers():
    net = oscillator("force")
    y = mobility(net, "x")
    fn = math.sqrt(800.0 / 2.0) / (2 * math.pi)
    # the mobility of a single oscillator peaks exactly at its undamped natural frequency
    res = y.resonances_hz()
    assert len(res) == 1 and abs(res[0] - fn) < 1e-8 * fn
    p = y.poles_hz()
    expect = np.roots([2.0, 3.0, 800.0]) / (2 * math.pi)
    assert np.allclose(np.sort_complex(p), np.sort_complex(expect), rtol=1e-12)
    assert np.allclose(y.zeros_hz(), [0.0])
    fn_, zeta = y.natural_frequencies_hz()
    assert np.allclose(fn_, [fn], rtol=1e-12) and np.allclose(zeta, [3.0 / (2 * math.sqrt(800.0 * 2.0))])
    f = np.array([0.1, 1.0, fn, 30.0])
    w = 2 * math.pi * f
    assert np.allclose(y.evaluate(f), 1j * w / (800 - 2 * w**2 + 3j * w), rtol=1e-13)
    # force -> displacement transfer (the drive is behind the link damper, so F reaches x)
    h = transfer(oscillator("force"), "drive", "x.x")
    d = 2 * S**2 + 3 * S + 800
    # x velocity per unit force at y: force source at y drives the dangling link, which
    # passes the whole force to x (no other path from y): V_x = F / (m s + c + k/s)
    assert sp.simplify(h.expression.subs({sym("m"): 2, sym("k"): 800, sym("c"): 3}) - 1 / d) == 0


def test_transfer_displacement_source_brings_s_and_outputs():
    net = Network("disp", {"m": 3.0, "k": 50.0})
    from regshock_net.components import DisplacementSource
    net.add(DisplacementSource("road", ["r", "ground"], waveform=Sine(0.01, 1.0)),
            Spring("tyre", ["r", "x"], k=sym("k")), Mass("body", ["x"], m=sym("m")))
    m, k = sym("m"), sym("k")
    fa = FrequencyAnalysis(net)
    assert sp.simplify(fa.transfer("road", "x").expression - k * S / (m * S**2 + k)) == 0
    assert sp.simplify(fa.transfer("road", "x.x").expression - k / (m * S**2 + k)) == 0
    assert sp.simplify(fa.transfer("road", "road.across").expression - S) == 0
    # spring force (flow r -> x) = k (X_r - X_x)
    assert sp.simplify(fa.transfer("road", "tyre.flow").expression - k * m * S**2 / (m * S**2 + k)) == 0
    # the source's own flow: it delivers the spring force, so its flow a -> b is -F
    assert sp.simplify(fa.transfer("road", "road.flow").expression + k * m * S**2 / (m * S**2 + k)) == 0


def test_lead_screw_and_gear_closed_forms():
    l, J, m, r, J2 = sym("l"), sym("J"), sym("m"), sym("r"), sym("J2")
    net = Network("screw", {"l": 0.025, "J": 0.01, "m": 5.0, "r": 3.0, "J2": 0.002})
    net.add(ForceSource("push", ["x", "ground"], waveform=Sine(1.0, 1.0)), Mass("rod", ["x"], m=m),
            LeadScrew("screw", ["x", "ground", "w", "ground"], l=l), Inertia("nut", ["w"], J=J),
            Gear("gear", ["w", "ground", "w2", "ground"], r=r), Inertia("rotor", ["w2"], J=J2))
    z = impedance(net, "x")
    n = 2 * sp.pi / l
    assert sp.simplify(z.expression - S * (m + n**2 * (J + r**2 * J2))) == 0
    # the port quantities of the two-port: w = n v, and the screw delivers the torque
    fa = FrequencyAnalysis(net)
    hv = fa.transfer("push", "x")
    hw = fa.transfer("push", "screw.port2.across")
    assert sp.simplify(hw.expression / hv.expression - n) == 0
    ht = fa.transfer("push", "screw.port1.flow")
    # force taken at port 1 = (J + r^2 J2) n^2 s V
    assert sp.simplify(ht.expression - n**2 * (J + r**2 * J2) * S * hv.expression) == 0
    z.evaluate([1.0])                      # numbers bound through the pi of the lead


def test_floating_isolator_mobility():
    """A spring-damper-inerter between two nodes with no path to ground (thesis Y_I)."""
    net = Network("iso", {"k": 16e3, "c": 980.0, "b": 500.0})
    net.add(Spring("k", ["u", "s"], k=sym("k")), Damper("c", ["u", "s"], c=sym("c")),
            Inerter("b", ["u", "s"], b=sym("b")))
    y = mobility(net, ("u", "s"))
    assert sp.simplify(y.expression - S / (sym("b") * S**2 + sym("c") * S + sym("k"))) == 0
    # driving flow into u with no way back: infinite mobility, reported
    with pytest.raises(AnalysisError, match="nowhere to go"):
        mobility(net, ("u", "ground"))
    # a level that nothing fixes is not a transfer function either
    net.add(ForceSource("f", ["u", "s"], waveform=Sine(1.0, 1.0)))
    fa = FrequencyAnalysis(net)
    assert sp.simplify(fa.transfer("f", "k.across").expression    # pushes u up, s down
                       - S / (sym("b") * S**2 + sym("c") * S + sym("k"))) == 0
    with pytest.raises(AnalysisError, match="floats"):
        fa.transfer("f", "u")


def test_latex_is_compact():
    net = Network("iso", {"k_s": 16e3, "c": 980.0, "b": 500.0})
    net.add(Spring("k", ["u", "s"], k=sym("k_s")), Damper("c", ["u", "s"], c=sym("c")),
            Inerter("b", ["u", "s"], b=sym("b")))
    tex = mobility(net, ("u", "s")).latex()
    assert tex == r"\frac{s}{b s^{2} + c s + k_{s}}"
    assert impedance(net, ("u", "s")).latex() == r"\frac{b s^{2} + c s + k_{s}}{s}"


def test_switch_modes_pick_branches():
    text = """
regshock: 1
parameters: {R1: 10, R2: 5}
elements:
  - {name: i, type: current_source, nodes: [a, ground], waveform: {shape: sine, amplitude: 1, frequency: 1}}
  - {name: r1, type: resistor, nodes: [a, ground], R: R1}
  - {name: d, type: diode, nodes: [a, m]}
  - {name: r2, type: resistor, nodes: [m, ground], R: R2}
"""
    nl = loads_netlist(text)
    on = mobility(nl, "a")                     # default: every switch on (the diode a short)
    off = mobility(nl, "a", mode="d=off")
    R1, R2 = sym("R1"), sym("R2")
    assert sp.simplify(on.expression - R1 * R2 / (R1 + R2)) == 0
    assert sp.simplify(off.expression - R1) == 0
    with pytest.raises(AnalysisError, match="no state 'maybe'"):
        mobility(nl, "a", mode={"d": "maybe"})
    with pytest.raises(AnalysisError, match="not a switching element"):
        mobility(nl, "a", mode="r1=on")
    # with the diode off, m has no path to ground but through r2: still fine; its across
    # from the diode off-state is determined by r2 (zero current)
    assert FrequencyAnalysis(nl, "d=off").transfer("i", "m").is_zero


def test_errors_name_the_culprit():
    net = oscillator("velocity")
    fa = FrequencyAnalysis(net)
    with pytest.raises(AnalysisError, match="no node 'q'"):
        fa.mobility(("q", "ground"))
    with pytest.raises(AnalysisError, match="no quantity 'mass.speed'"):
        fa.transfer("drive", "mass.speed")
    with pytest.raises(AnalysisError, match="quadratic"):
        fa.transfer("drive", "mass.power")
    with pytest.raises(AnalysisError, match="not a source.*drive"):
        fa.transfer("mass", "x")
    with pytest.raises(AnalysisError, match="shorted by an across source"):
        fa.impedance(("y", "ground"))
    assert fa.mobility(("y", "ground")).is_zero          # a short has zero mobility
    with pytest.raises(AnalysisError, match="itself"):
        fa.mobility(("x", "x"))
    assert issubclass(AnalysisError, RegshockError)


def test_unbound_parameters_stay_symbolic():
    net = Network("free")                      # no parameter values at all
    net.add(Mass("m", ["x"], m=sym("m")), Spring("k", ["x", "ground"], k=sym("k")))
    y = mobility(net, "x")
    assert sp.simplify(y.expression - S / (sym("m") * S**2 + sym("k"))) == 0
    with pytest.raises(RegshockError, match="not all bound"):
        y.evaluate(1.0)


# ---------------------------------------------------------------------------------------------
# random networks against the phasor reference (also through lead screws and gears)
# ---------------------------------------------------------------------------------------------

@st.composite
def geared_netlists(draw):
    """A lead-screw network with a gear (ratio of either sign) to a second rotor."""
    d = draw(linear_netlists(domain="translational", lead_screw=True))
    r = draw(st.sampled_from([-1.0, 1.0])) * draw(log_uniform(0.2, 5.0))
    d["elements"] += [
        {"name": "gear", "type": "gear", "nodes": ["w", "ground", "w2", "ground"], "r": r},
        {"name": "rotor2", "type": "inertia", "nodes": ["w2"], "J": draw(log_uniform(1e-4, 1e-1))},
        {"name": "loss2", "type": "rotational_damper", "nodes": ["w2", "ground"], "c": draw(log_uniform(1e-3, 1e-1))},
    ]
    return d


def _check_network(d, data):
    net = network_of(d)
    fa = FrequencyAnalysis(net)
    doms = net.network.node_domains()
    nodes = fa.nodes
    a = data.draw(st.sampled_from(nodes), label="a")
    b = data.draw(st.sampled_from([n for n in nodes if n != a and doms[n] == doms[a]] + ["ground"]), label="b")
    srcs = [e for e in d["elements"] if "waveform" in e]
    src = data.draw(st.sampled_from(srcs), label="source")["name"]
    names = [e["name"] for e in d["elements"] if e["type"] not in ("lead_screw", "gear")]
    out_el = data.draw(st.sampled_from(names), label="element")
    out_node = data.draw(st.sampled_from(nodes), label="node")
    y = fa.mobility((a, b))
    h_node = fa.transfer(src, out_node)
    h_flow = fa.transfer(src, f"{out_el}.flow")
    h_across = fa.transfer(src, f"{out_el}.across")
    # a quantity that is zero is judged against the network's largest response times the
    # transformers' gain: the rounding of its terms, which a lead screw scales by (2 pi / l)^2,
    # is not a disagreement (draws met 3e-12 and 6e-12 against 0 or 6e-12 behind l = 5 mm)
    gain = max([1.0] + [(2 * math.pi / e["l"]) ** 2 for e in d["elements"] if e["type"] == "lead_screw"]
               + [max(e["r"] ** 2, e["r"] ** -2) for e in d["elements"] if e["type"] == "gear"])
    rounding = 4 * np.finfo(float).eps * gain
    for f in (0.23, 1.7, 6.1):
        assert_close(y.evaluate(f), reference_mobility(d, a, b, doms[a], f), floor=max(1e-12, rounding))
        x, el = phasors(silenced(d, keep=src, f_drive=f), 2 * math.pi * f)
        values = [*x.values()] + [v for e in el.values() for key in ("flow", "across")
                                  for v in (e[key] if isinstance(e[key], tuple) else (e[key],))]
        scale = max(1.0, max(abs(v) for v in values))
        floor = max(1e-12, rounding) * scale
        assert_close(h_node.evaluate(f), x[out_node], floor=floor)
        assert_close(h_flow.evaluate(f), el[out_el]["flow"], floor=floor)
        assert_close(h_across.evaluate(f), el[out_el]["across"], floor=floor)


@settings(max_examples=12, **SETTINGS)
@given(linear_netlists(), st.data())
def test_random_networks_match_phasor_reference(d, data):
    _check_network(d, data)


@settings(max_examples=6, **SETTINGS)
@given(geared_netlists(), st.data())
def test_lead_screw_and_gear_networks_match_phasor_reference(d, data):
    _check_network(d, data)


def test_symbolic_and_bound_forms_agree():
    """The symbolic solve (element symbols) and the bound one (exact rationals) are the same
    function: compare on a fixed network with every kind of branch and a lead screw."""
    d = {"elements": [
        {"name": "f", "type": "force_source", "nodes": ["x", "ground"],
         "waveform": {"shape": "sine", "amplitude": 1.0, "frequency": 1.0}},
        {"name": "m", "type": "mass", "nodes": ["x"], "m": 3.0},
        {"name": "k", "type": "spring", "nodes": ["x", "y"], "k": 120.0},
        {"name": "c", "type": "damper", "nodes": ["y", "ground"], "c": 4.0},
        {"name": "b", "type": "inerter", "nodes": ["x", "y"], "b": 0.7},
        {"name": "v", "type": "velocity_source", "nodes": ["z", "ground"],
         "waveform": {"shape": "sine", "amplitude": 1.0, "frequency": 2.0}},
        {"name": "c2", "type": "damper", "nodes": ["z", "y"], "c": 9.0},
        {"name": "ls", "type": "lead_screw", "nodes": ["y", "ground", "w", "ground"], "l": 0.02},
        {"name": "J", "type": "inertia", "nodes": ["w"], "J": 0.001},
        {"name": "cr", "type": "rotational_damper", "nodes": ["w", "ground"], "c": 0.01}]}
    fa = FrequencyAnalysis(network_of(d))
    for resp in (fa.mobility("y"), fa.transfer("v", "x"), fa.transfer("f", "ls.port2.flow")):
        expr = resp.symbolic.xreplace({k: sp.Float(v) for k, v in fa.values.items()})
        fn = sp.lambdify(S, expr.subs(sp.pi, math.pi), "numpy")
        f = np.array([0.3, 2.0, 11.0])
        assert np.allclose(fn(2j * np.pi * f), resp.evaluate(f), rtol=1e-10)


# ---------------------------------------------------------------------------------------------
# CLI: --json on held-out netlists, --latex, --plot
# ---------------------------------------------------------------------------------------------

def run_cli(argv) -> tuple[int, str]:
    parser = argparse.ArgumentParser(prog="regshock")
    sub = parser.add_subparsers(dest="command", required=True)
    add_frequency_commands(sub)
    args = parser.parse_args(argv)
    buf = io.StringIO()
    with contextlib.redirect_stdout(buf):
        rc = args.func(args)
    return rc, buf.getvalue()


@settings(max_examples=4, **SETTINGS)
@given(st.one_of(linear_netlists(), geared_netlists()), st.data())
def test_cli_json_matches_phasor_reference(tmp_path_factory, d, data):
    path = tmp_path_factory.mktemp("cli") / "net.yaml"
    path.write_text(yaml.safe_dump({"regshock": 1, "name": "held-out", "elements": d["elements"]}))
    fa = FrequencyAnalysis(network_of(d))
    doms = fa.network.node_domains()
    a = data.draw(st.sampled_from(fa.nodes))
    freqs = [0.31, 2.9]
    rc, out = run_cli(["mobility", str(path), "--port", f"{a},ground", "--at", ",".join(map(str, freqs)), "--json"])
    assert rc == 0
    js = json.loads(out)
    assert set(js) == {"expression", "values"}
    for (f, re, im), f0 in zip(js["values"], freqs):
        assert f == f0
        assert_close(complex(re, im), reference_mobility(d, a, "ground", doms[a], f))
    # the expression is sympy-parsable in s and gives the same numbers
    expr = sp.sympify(js["expression"], locals={"s": S})
    assert expr.free_symbols <= {S}
    for f, re, im in js["values"]:
        assert_close(complex(expr.subs(S, 2j * math.pi * f)), complex(re, im), rtol=1e-9)
    src = [e["name"] for e in d["elements"] if "waveform" in e][0]
    node = data.draw(st.sampled_from(fa.nodes))
    rc, out = run_cli(["transfer", str(path), "--input", src, "--output", node, "--at", "1.3", "--json"])
    (f, re, im), = json.loads(out)["values"]
    x, _ = phasors(silenced(d, keep=src, f_drive=1.3), 2 * math.pi * 1.3)
    assert_close(complex(re, im), x[node])


QUARTER = str(MODELS / "quarter_car_2dof.yaml")


def test_cli_text_latex_plot(tmp_path):
    rc, out = run_cli(["mobility", QUARTER, "--port", "wheel,body", "--omit", "unsprung,sprung,tyre,road",
                       "--latex"])
    assert rc == 0 and out.strip() == r"\frac{s}{b s^{2} + c s + k_{s}}"
    rc, out = run_cli(["transfer", QUARTER, "--input", "road", "--output", "body", "--at", "0.7,10"])
    assert rc == 0 and "poles [Hz]" in out and "resonances" in out and "0.72915" in out
    png = tmp_path / "bode.png"
    rc, _ = run_cli(["impedance", QUARTER, "--port", "wheel", "--plot", str(png), "--set", "b=200"])
    assert rc == 0 and png.stat().st_size > 1000
    assert sorted(p.name for p in tmp_path.iterdir()) == ["bode.png"]     # no temp file left
    with pytest.raises(RegshockError, match="no node 'nowhere'"):
        run_cli(["mobility", QUARTER, "--port", "nowhere"])
    with pytest.raises(Exception, match="not a frequency"):
        run_cli(["mobility", QUARTER, "--port", "wheel", "--at", "fast"])


def test_symbolic_json_and_set():
    rc, out = run_cli(["mobility", QUARTER, "--port", "wheel,body", "--omit", "unsprung,sprung,tyre,road",
                       "--json", "--symbolic", "--at", "1", "--set", "b=250"])
    js = json.loads(out)
    assert js["expression"] == "s/(b*s**2 + c*s + k_s)"
    w = 2 * math.pi
    want = 1j * w / (16e3 - 250 * w**2 + 980j * w)
    assert_close(complex(*js["values"][0][1:]), want, rtol=1e-12)


# ---------------------------------------------------------------------------------------------
# optional references: python-control and lcapy
# ---------------------------------------------------------------------------------------------

def test_python_control_export():
    control = pytest.importorskip("control")
    y = mobility(oscillator("force"), "x")
    tf = y.to_control()
    f = np.array([0.5, 3.0])
    got = np.array([complex(tf(2j * np.pi * x)) for x in f])
    assert np.allclose(got, y.evaluate(f), rtol=1e-12)
    ss = y.to_state_space()
    assert isinstance(ss, control.StateSpace)
    assert np.allclose(np.sort_complex(ss.poles()), np.sort_complex(2 * np.pi * y.poles_hz()), rtol=1e-9)


LCAPY_CASES = [
    # (lcapy netlist, our YAML elements, port)
    ("R1 1 2 R1\nL1 2 0 L1\nC1 2 0 C1\nC2 1 0 C2",
     [("resistor", ["n1", "n2"], "R", "R1"), ("inductor", ["n2", "ground"], "L", "L1"),
      ("capacitor", ["n2", "ground"], "C", "C1"), ("capacitor", ["n1", "ground"], "C", "C2")], "n1"),
    ("R1 1 0 R1\nL1 1 2 L1\nR2 2 3 R2\nC1 3 0 C1\nL2 2 0 L2",
     [("resistor", ["n1", "ground"], "R", "R1"), ("inductor", ["n1", "n2"], "L", "L1"),
      ("resistor", ["n2", "n3"], "R", "R2"), ("capacitor", ["n3", "ground"], "C", "C1"),
      ("inductor", ["n2", "ground"], "L", "L2")], "n1"),
]


@pytest.mark.parametrize("lc_net, ours, port", LCAPY_CASES)
def test_lcapy_electrical_analogue(lc_net, ours, port):
    lcapy = pytest.importorskip("lcapy")
    z_lc = lcapy.Circuit(lc_net).impedance(1, 0).sympy          # V / I
    params = {"R1": 3.0, "R2": 0.7, "L1": 0.2, "L2": 1.3, "C1": 0.05, "C2": 0.4}
    used = sorted({v for *_, v in ours})
    text = {"regshock": 1, "parameters": {k: params[k] for k in used},
            "elements": [{"name": v, "type": t, "nodes": n, p: v} for t, n, p, v in ours]}
    y = mobility(loads_netlist(yaml.safe_dump(text)), port)
    by_name = {str(s): s for s in z_lc.free_symbols}
    ours_expr = y.expression.xreplace({sym(k): by_name[k] for k in used if k in by_name})
    ours_expr = ours_expr.xreplace({S: by_name["s"]})
    assert sp.simplify(sp.cancel(ours_expr - z_lc)) == 0
    # and numerically with the bound values
    zn = z_lc.xreplace({by_name[k]: params[k] for k in used})
    for f in (0.1, 1.0, 7.0):
        sv = 2j * math.pi * f
        assert_close(y.evaluate(f), complex(zn.subs(by_name["s"], sv)), rtol=1e-12)


MMR_TEXT = """
regshock: 1
parameters: {Jin: 0, J: 1, c: 1}
elements:
  - {name: shaft, type: torque_source, nodes: [w, ground], waveform: {shape: sine, amplitude: 1, frequency: 1}}
  - {name: p, type: inertia, nodes: [w], J: J}
  - {name: rect, type: mmr, nodes: [w, ground, g, ground], J_in: Jin}
  - {name: gen, type: inertia, nodes: [g], J: J}
  - {name: load, type: rotational_damper, nodes: [g, ground], c: c}
"""


def test_mmr_modes_and_overrides_reach_macro_structure():
    from regshock_net import Model
    nl = loads_netlist(MMR_TEXT)
    J, c, Jin = sym("J"), sym("c"), sym("Jin")
    # forward clutch engaged, backward overrunning: the generator rides on the input
    y = mobility(nl, "w", mode="rect.backward=off")
    assert sp.simplify(y.expression - 1 / (2 * J * S + c)) == 0
    # both overrunning: the input inertia alone
    y = mobility(nl, "w", mode="rect.backward=off,rect.forward=off")
    assert sp.simplify(y.expression - 1 / (J * S)) == 0
    # both engaged locks w = g = -g: the input cannot move
    assert mobility(nl, "w", mode="rect.forward=on,rect.backward=on").is_zero
    # the default is the engaged direct path (forward on, backward off)
    assert sp.simplify(mobility(nl, "w").expression - 1 / (2 * J * S + c)) == 0
    # an override of an optional macro value brings its element in (J_in = 0 leaves it out)
    y = mobility(nl, "w", mode="rect.backward=off", overrides={"Jin": 0.5})
    assert sp.simplify(y.expression - 1 / ((2 * J + Jin) * S + c)) == 0
    assert abs(y.evaluate(0.0) - 1.0) < 1e-15
    # a Model works as input too
    assert sp.simplify(mobility(Model(nl.network), "w", mode="rect.backward=off").expression
                       - 1 / (2 * J * S + c)) == 0


def test_json_nonfinite_values_are_null():
    net = Network("mass", {"m": 2.0})
    net.add(Mass("m", ["x"], m=sym("m")))
    js = mobility(net, "x").to_json([0.0, 1.0])
    assert js["expression"] == "0.5/s"
    assert js["values"][0] == [0.0, None, None] and js["values"][1][1] == 0.0


def test_large_chain_is_evaluated_numerically_and_matches_a_hand_assembled_solve():
    """From 24 nodal unknowns the response is evaluated by a numeric solve per frequency; a
    30-mass chain against its nodal matrix written out by hand and solved with numpy."""
    from regshock_net.components import Damper, ForceSource, Mass, Spring as Spr
    n, m, k, k0, c = 30, 1.0, 1000.0, 10.0, 0.5
    net = Network("chain")
    net.add(ForceSource("F", ["x0", "ground"], waveform=Sine()))
    for i in range(n):
        net.add(Mass(f"m{i}", [f"x{i}"], m=m), Spr(f"g{i}", [f"x{i}", "ground"], k=k0))
        if i:
            net.add(Spr(f"k{i}", [f"x{i - 1}", f"x{i}"], k=k), Damper(f"c{i}", [f"x{i - 1}", f"x{i}"], c=c))
    y = mobility(net, "x0")
    assert y._direct is not None                     # the numeric route is the one taken
    f = np.geomspace(0.05, 50.0, 40)
    ref = []
    for fk in f:
        s = 2j * math.pi * fk
        A = np.zeros((n, n), dtype=complex)
        for i in range(n):
            A[i, i] += m * s + k0 / s
            if i:
                a = k / s + c
                A[i, i] += a
                A[i - 1, i - 1] += a
                A[i, i - 1] -= a
                A[i - 1, i] -= a
        ref.append(np.linalg.solve(A, np.eye(n)[0])[0])
    ref = np.array(ref)
    assert np.max(np.abs(y.evaluate(f) - ref) / np.abs(ref)) < 1e-9
