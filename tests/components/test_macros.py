"""Macro components (DESIGN section 3): the shipped `mmr`, `bridge_rectifier` and
`dc_generator` expand to the documented inner elements and nodes, behave exactly like the same
primitives wired by hand, and user macros written in YAML (`subcircuits:` and `include:`)
give the same results as the shipped ones. Linear cases are checked against phasor closed
forms derived here."""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

import regshock_net as rn
from regshock_net import ParameterError
from regshock_net.components import (BridgeRectifier, DcGenerator, DcMachine, Gear, Inductor,
                                     Inertia, Mmr, Resistor, RotationalDamper, RotationalInerter,
                                     SpragClutch, TorqueSource)
from regshock_net.components import macros
from regshock_net.core.elements import ELECTRICAL, REGISTRY, ROTATIONAL
from regshock_net.core.network import Macro

from helpers import NETLISTS, ROOT
MODELS = ROOT / "models"
FIXTURES = NETLISTS / "switching"


def flat(net: rn.Network) -> dict:
    return {e.name: e for e in net.flat_elements()}


# ---------------------------------------------------------------------------------------------
# expansion: inner names, nodes, values
# ---------------------------------------------------------------------------------------------

@pytest.mark.parametrize("cls,type_name,domains,terminals,params", [
    (macros.Mmr, "mmr", (ROTATIONAL,) * 4, ("in", "ref", "out", "ref_out"), [("J_in", "kg*m^2", "nonnegative", 0)]),
    (macros.BridgeRectifier, "bridge_rectifier", (ELECTRICAL,) * 4, ("ac_p", "ac_n", "dc_p", "dc_n"),
     [("v_f", "V", "nonnegative", 0), ("r_on", "ohm", "nonnegative", 0)]),
    (macros.DcGenerator, "dc_generator", (ROTATIONAL, ROTATIONAL, ELECTRICAL, ELECTRICAL), ("a", "b", "p", "n"),
     [("k", "V*s/rad", "nonzero", None), ("J", "kg*m^2", "nonnegative", 0), ("c_v", "N*m*s/rad", "nonnegative", 0),
      ("r_i", "ohm", "nonnegative", 0), ("l_i", "H", "nonnegative", 0)]),
], ids=["mmr", "bridge_rectifier", "dc_generator"])
def test_macro_declarations(cls, type_name, domains, terminals, params):
    """components/macros.py declares each macro's YAML type, terminals, domains and
    parameters (unit, range, default); `expand` gives the documented inner elements."""
    assert issubclass(cls, Macro) and REGISTRY[type_name] is cls and cls.type_name == type_name
    assert (cls.domains, cls.terminals) == (domains, terminals)
    assert [(p.name, p.unit, p.check, p.default) for p in cls.params] == params


def test_macro_expand_leaves_out_the_optional_elements_whose_value_is_zero():
    gen = macros.DcGenerator("gen", ["w", "ground", "p", "n"], k=0.3, r_i=0.5)
    assert [(e.name, e.type_name, list(e.nodes)) for e in gen.expand()] == [
        ("gen.machine", "dc_machine", ["w", "ground", "gen.e", "n"]), ("gen.winding", "resistor", ["gen.e", "p"])]
    mmr = macros.Mmr("r", ["i", "ground", "o", "ground"], J_in=0.05)
    assert [e.name for e in mmr.expand()] == ["r.direct", "r.forward", "r.reverser", "r.backward", "r.inertia_in"]
    assert [e.name for e in macros.Mmr("r", ["i", "ground", "o", "ground"]).expand()] == \
        ["r.direct", "r.forward", "r.reverser", "r.backward"]


def test_mmr_expansion():
    net = rn.Network("m")
    net.add(Mmr("rectifier", ["w_in", "ground", "w_g", "ground"]))
    els = flat(net)
    assert set(els) == {"rectifier.direct", "rectifier.forward", "rectifier.reverser", "rectifier.backward"}
    assert els["rectifier.direct"].type_name == "gear" and els["rectifier.reverser"].type_name == "gear"
    assert list(els["rectifier.direct"].nodes) == ["w_in", "ground", "rectifier.f", "ground"]
    assert list(els["rectifier.reverser"].nodes) == ["w_in", "ground", "rectifier.rv", "ground"]
    assert list(els["rectifier.forward"].nodes) == ["rectifier.f", "w_g"]
    assert list(els["rectifier.backward"].nodes) == ["rectifier.rv", "w_g"]
    assert els["rectifier.forward"].type_name == els["rectifier.backward"].type_name == "sprag_clutch"
    env = net.environment()
    assert els["rectifier.direct"].numeric("r", env) == 1
    assert els["rectifier.reverser"].numeric("r", env) == -1
    assert sorted(net.macro_members()["rectifier"]) == sorted(els)


def test_mmr_input_inertia_is_optional():
    net = rn.Network("m")
    net.add(Mmr("rectifier", ["w_in", "ground", "w_g", "ground"], J_in=0.05))
    els = flat(net)
    assert "rectifier.inertia_in" in els
    assert els["rectifier.inertia_in"].type_name == "rotational_inerter"
    assert list(els["rectifier.inertia_in"].nodes) == ["w_in", "ground"]
    with pytest.raises(ParameterError):                 # J_in >= 0 (DESIGN section 3)
        bad = rn.Network("bad")
        bad.add(Mmr("r", ["a", "ground", "b", "ground"], J_in=-1),
                TorqueSource("t", ["a", "ground"], waveform=rn.Sine(amplitude=1, frequency=1)),
                Inertia("g", ["b"], J=1))
        bad.check()


def test_bridge_expansion():
    net = rn.Network("b")
    net.add(BridgeRectifier("bridge", ["p", "n", "dc", "ground"], v_f=0.35, r_on=0.1))
    els = flat(net)
    expected = {"bridge.d1": ["p", "dc"], "bridge.d2": ["n", "dc"], "bridge.d3": ["ground", "p"],
                "bridge.d4": ["ground", "n"]}
    assert {n: list(e.nodes) for n, e in els.items()} == expected
    env = net.environment()
    for e in els.values():
        assert e.type_name == "diode"
        assert e.numeric("v_f", env) == 0.35 and e.numeric("r_on", env) == 0.1


@pytest.mark.parametrize("r_i,l_i,J,c_v", [(0, 0, 0, 0), (0.5, 0, 0, 0), (0, 1e-3, 0, 0), (0.5, 1e-3, 0.01, 0.2)])
def test_dc_generator_expansion(r_i, l_i, J, c_v):
    net = rn.Network("g")
    net.add(DcGenerator("gen", ["w", "ground", "p", "n"], k=0.3, r_i=r_i, l_i=l_i, J=J, c_v=c_v))
    els = flat(net)
    names = {"gen.machine"} | ({"gen.winding"} if r_i else set()) | ({"gen.coil"} if l_i else set()) \
        | ({"gen.rotor"} if J else set()) | ({"gen.loss"} if c_v else set())
    assert set(els) == names
    m = "gen.m" if l_i else "p"
    e = "gen.e" if r_i else m
    assert list(els["gen.machine"].nodes) == ["w", "ground", e, "n"]
    if r_i:
        assert list(els["gen.winding"].nodes) == [e, m]
    if l_i:
        assert list(els["gen.coil"].nodes) == [m, "p"]
    if J:
        assert list(els["gen.rotor"].nodes) == ["w", "ground"]
    if c_v:
        assert list(els["gen.loss"].nodes) == ["w", "ground"]


# ---------------------------------------------------------------------------------------------
# behaviour: macro == the same primitives, and phasor closed forms
# ---------------------------------------------------------------------------------------------

def _compare(ra, rb, names, rename=None, rel=1e-12, floor=1e-15):
    """Same mean powers (rel, or `floor` for values that are zero up to rounding) and the
    same events at the same instants; `rename` maps ra's switch names to rb's."""
    rename = rename or {}
    for n in names:
        a, b = ra.mean_power(n), rb.mean_power(n)
        assert abs(a - b) <= rel * max(abs(a), abs(b)) + floor, (n, a, b)
    ea = [(e.t, rename.get(e.element, e.element), e.state) for e in ra.events]
    eb = [(e.t, e.element, e.state) for e in rb.events]
    assert len(ea) == len(eb)
    for x, y in zip(ea, eb):
        assert x[1:] == y[1:] and abs(x[0] - y[0]) <= 1e-12 * max(1.0, x[0])


def test_dc_generator_equals_primitives_and_phasor():
    """Torque T0 sin(w t) on a dc_generator (J, c_v, r_i, l_i) into a load R:
    W = T0 / (j w J + c_v + k^2 / Z_e), Z_e = r_i + R + j w l_i; P_R = |k W / Z_e|^2 R / 2."""
    T0, f, k, J, c_v, r_i, l_i, R = 0.8, 3.0, 0.4, 0.02, 0.15, 0.7, 0.01, 2.5

    def build(macro: bool) -> rn.Network:
        net = rn.Network("gen")
        net.add(TorqueSource("torque", ["w", "ground"], waveform=rn.Sine(amplitude=T0, frequency=f)))
        if macro:
            net.add(DcGenerator("gen", ["w", "ground", "p", "ground"], k=k, J=J, c_v=c_v, r_i=r_i, l_i=l_i))
        else:
            net.add(DcMachine("gen.machine", ["w", "ground", "e", "ground"], k=k),
                    Resistor("gen.winding", ["e", "m"], R=r_i), Inductor("gen.coil", ["m", "p"], L=l_i),
                    RotationalInerter("gen.rotor", ["w", "ground"], b=J),
                    RotationalDamper("gen.loss", ["w", "ground"], c=c_v))
        net.add(Resistor("load", ["p", "ground"], R=R))
        return net
    ra, rb = rn.steady_state(build(True)), rn.steady_state(build(False))
    _compare(ra, rb, ["load", "torque", "gen.winding", "gen.loss", "gen.machine"])
    w = 2 * math.pi * f
    Ze = r_i + R + 1j * w * l_i
    W = T0 / (1j * w * J + c_v + k**2 / Ze)
    I = k * W / Ze
    assert ra.mean_power("load") == pytest.approx(abs(I) ** 2 * R / 2, rel=1e-10)
    assert ra.mean_power("gen.winding") == pytest.approx(abs(I) ** 2 * r_i / 2, rel=1e-10)
    assert ra.mean_power("gen.loss") == pytest.approx(abs(W) ** 2 * c_v / 2, rel=1e-10)
    # the macro's total under its own name: its internal losses (machine and stores: zero mean)
    total = sum(ra.mean_power(n) for n in ("gen.machine", "gen.winding", "gen.coil", "gen.rotor", "gen.loss"))
    assert ra.mean_power("gen") == pytest.approx(total, rel=1e-12)
    assert ra.mean_power("gen") == pytest.approx((abs(I) ** 2 * r_i + abs(W) ** 2 * c_v) / 2, rel=1e-9)


def _torque_rig(macro: bool, J_in: float) -> rn.Network:
    net = rn.Network("torque")
    net.add(TorqueSource("torque", ["w_in", "ground"], waveform=rn.Sine(amplitude=1.0, frequency=10.0)),
            Inertia("primary", ["w_in"], J=0.105), RotationalDamper("mechanical", ["w_in", "ground"], c=15.0))
    if macro:
        net.add(Mmr("rectifier", ["w_in", "ground", "w_g", "ground"], J_in=J_in))
    else:
        net.add(Gear("rectifier.direct", ["w_in", "ground", "f", "ground"], r=1),
                SpragClutch("rectifier.forward", ["f", "w_g"]),
                Gear("rectifier.reverser", ["w_in", "ground", "rv", "ground"], r=-1),
                SpragClutch("rectifier.backward", ["rv", "w_g"]),
                RotationalInerter("rectifier.inertia_in", ["w_in", "ground"], b=J_in))
    net.add(Inertia("generator", ["w_g"], J=0.221), RotationalDamper("electrical", ["w_g", "ground"], c=1.0))
    return net


def test_mmr_input_inertia_equals_primitives():
    """J_in adds an inerter on the input: the same as wiring it by hand, exactly."""
    ra = rn.simulate(_torque_rig(True, 0.03), 0.4, average_from=0.2)
    rb = rn.simulate(_torque_rig(False, 0.03), 0.4, average_from=0.2)
    _compare(ra, rb, ["electrical", "mechanical", "torque"])
    assert len(ra.events) > 4
    # and it matters: without it the result differs
    rc = rn.simulate(_torque_rig(True, 0.0), 0.4, average_from=0.2)
    assert abs(rc.mean_power("electrical") - ra.mean_power("electrical")) > 1e-6


def test_macro_totals_in_json():
    r = rn.steady_state(rn.load_netlist(MODELS / "rectifier_bridge.yaml").network)
    doc = r.to_json()
    members = [f"bridge.d{i}" for i in range(1, 5)]
    assert all(m in doc["elements"] for m in members)
    total = sum(doc["elements"][m]["energy"] for m in members)
    assert doc["elements"]["bridge"]["energy"] == pytest.approx(total, rel=1e-12)
    # the bridge dissipates 2 v_f |i| while conducting: positive, and the balance closes
    assert doc["elements"]["bridge"]["mean_power"] > 0
    assert doc["elements"]["bridge"]["mean_power"] + doc["elements"]["load"]["mean_power"] == \
        pytest.approx(-doc["elements"]["shaft"]["mean_power"], rel=1e-10)


# ---------------------------------------------------------------------------------------------
# YAML user macros: subcircuits: and include:
# ---------------------------------------------------------------------------------------------

@pytest.fixture(scope="module")
def shipped_velocity():
    return rn.steady_state(rn.load_netlist(MODELS / "mmr_rig_velocity.yaml").network)


def test_include_user_mmr_equals_shipped(shipped_velocity):
    nl = rn.load_netlist(FIXTURES / "mmr_velocity_include.yaml")
    assert {e.name for e in nl.network.flat_elements()} >= {"rectifier.up", "rectifier.fwd",
                                                            "rectifier.down", "rectifier.bwd"}
    r = rn.steady_state(nl.network)
    rename = {"rectifier.forward": "rectifier.fwd", "rectifier.backward": "rectifier.bwd"}
    _compare(shipped_velocity, r, ["load", "shaft", "generator", "rectifier"], rename)
    got = np.array(r.switching_instants("rectifier"))
    assert got.shape == (2, 2)
    assert np.max(np.abs(got - np.array(shipped_velocity.switching_instants("rectifier")))) <= 1e-12
    assert r.mean_power("load") == pytest.approx(0.2339402263113461, rel=1e-9)       # T3-3, c_e = 1


def test_inline_subcircuit_with_parameters_equals_shipped(shipped_velocity):
    nl = rn.load_netlist(FIXTURES / "mmr_velocity_subcircuit.yaml")
    names = {e.name for e in nl.network.flat_elements()}
    assert {"unit.rect.forward", "unit.rect.backward", "unit.rotor", "unit.load"} <= names
    r = rn.steady_state(nl.network)
    assert r.mean_power("unit.load") == pytest.approx(shipped_velocity.mean_power("load"), rel=1e-12)
    assert r.mean_power("unit") == pytest.approx(shipped_velocity.mean_power("load"), rel=1e-12)
    assert [(e.element, e.state) for e in r.events] == \
        [("unit." + e.element.replace("rectifier", "rect"), e.state) for e in shipped_velocity.events]
    assert max(abs(a.t - b.t) for a, b in zip(r.events, shipped_velocity.events)) <= 1e-12
    # parameters flow in: c_e = 10 at the top level reaches the macro's load (T3-3 c_e = 10)
    r10 = rn.steady_state(rn.load_netlist(FIXTURES / "mmr_velocity_subcircuit.yaml", {"c_e": 10}).network)
    assert r10.mean_power("unit.load") == pytest.approx(1.5486930242252255, rel=1e-9)


def test_bridge_subcircuit_equals_shipped():
    ra = rn.steady_state(rn.load_netlist(MODELS / "rectifier_bridge.yaml").network)
    rb = rn.steady_state(rn.load_netlist(FIXTURES / "bridge_subcircuit.yaml").network)
    _compare(ra, rb, ["load", "shaft", "bridge", "bridge.d1", "bridge.d2", "bridge.d3", "bridge.d4"])
    assert rb.mean("dc") == pytest.approx(ra.mean("dc"), rel=1e-12)
    assert len(rb.events) == 8


def test_include_file_without_elements_is_a_library_not_a_model():
    with pytest.raises(rn.NetlistError):
        rn.load_netlist(FIXTURES / "lib_mmr.yaml")


def test_two_port_across_without_port_is_not_silently_zero():
    r = rn.simulate(rn.load_netlist(MODELS / "rectifier_bridge.yaml").network, 0.05)
    ts = np.array([0.025])
    port1 = r.series(["generator.machine.port1.across"], ts)["generator.machine.port1.across"]
    assert abs(port1[0]) > 1
    try:
        got = r.series(["generator.machine.across"], ts)["generator.machine.across"]
    except rn.AnalysisError as exc:
        assert "port1" in str(exc)
        return
    assert got[0] == pytest.approx(port1[0])


def test_a_clutch_brings_no_drop_input_into_the_state_equations():
    """A sprag clutch has no forward drop: its modes' equations hold the road and nothing else
    (they once carried the clutch's always-zero drop channel and its derivative, as terms such
    as b_2 lead u'_{rectifier.backward.v_f} / (2 pi (b_1 + b_2 + m_s))). A diode keeps its drop."""
    import sympy as sp
    net = rn.load_netlist(ROOT / "models" / "quarter_car_mmr.yaml").network
    for forward, backward in (("on", "off"), ("off", "on"), ("off", "off")):
        eq = rn.state_equations(net, {"rectifier.forward": forward, "rectifier.backward": backward})
        assert all("rectifier" not in str(u) for u in eq.inputs), eq.inputs
        assert any("road" in str(u) for u in eq.inputs)
    halfwave = rn.loads_netlist("""
regshock: 1
name: halfwave
parameters: {R: 10 ohm, C: 1 mF}
elements:
  - {name: src, type: voltage_source, nodes: [a, ground], waveform: {shape: sine, amplitude: 5, frequency: 50}}
  - {name: d, type: diode, nodes: [a, out], v_f: 0.3, r_on: 0.1}
  - {name: cap, type: capacitor, nodes: [out, ground], C: C}
  - {name: load, type: resistor, nodes: [out, ground], R: R}
""").network
    eq = rn.state_equations(halfwave, {"d": "on"})
    assert any("d.v_f" in str(u) for u in eq.inputs), eq.inputs
