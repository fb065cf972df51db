"""The switch protocol (core/switch.py): what a declaration gives the engine, and a switch
declared here, in a few lines, that the engine runs with no change."""
from __future__ import annotations

import math

import numpy as np
import pytest

import regshock_net as rn
from regshock_net.components import Damper, Diode, Mass, VelocitySource
from regshock_net.components.switches import CoulombFriction, SpragClutch
from regshock_net.core.elements import REGISTRY, TRANSLATIONAL, Kind, Param, register
from regshock_net.core.errors import ParameterError
from regshock_net.core.switch import AcrossLaw, Guard, Open, Switch, SwitchState, parse_mode


def test_a_diode_is_its_declaration():
    d = Diode("d", ["a", "b"], v_f=0.7, r_on=0.0)
    assert d.modes() == ("on", "off") and d.rest_state() == "off" and d.conducting_states() == {"on"}
    assert d.guards("on", {"v_f": 0.7, "r_on": 0.0}) == [Guard(flow=1.0)]
    assert d.guards("off", {"v_f": 0.7, "r_on": 0.0}) == [Guard(across=-1.0, const=0.7)]   # v_f - u >= 0
    assert d.pivot("on", 0) == "off" and d.pivot("off", None) == "on"
    branch, = d.branches("on", {"v_f": 0.7, "r_on": 0.0})[0]
    assert branch.kind is Kind.ACROSS_SOURCE and branch.signal.channel == "d.v_f"
    branch, = d.branches("on", {"v_f": 0.7, "r_on": 2.0})[0]
    assert branch.kind is Kind.CONDUCTANCE                              # u = v_f + r_on i
    assert d.branches("off", {}) == ([], [])
    assert SpragClutch("s", ["a", "b"]).branches("on", {})[0][0].signal.scale == 0   # no drop: a structural zero


def test_the_impulse_rule_is_the_flow_guards_without_their_constants():
    d = Diode("d", ["a", "b"])
    assert d.holds_across("on") and not d.holds_across("off")
    assert d.impulse_guard("on", -1.0, 1e-9) == 0 and d.impulse_guard("on", 5.0, 1e-9) is None   # forward only
    f = CoulombFriction("f", ["a", "b"], f_c=2.0)
    assert f.impulse_guard("stick", 1.0, 1e-9) == 0 and f.impulse_guard("stick", -1.0, 1e-9) == 1   # none passes
    assert f.pivot("stick", 0) == "slip+" and f.pivot("stick", 1) == "slip-" and f.event_label("slip-") == "slip"
    assert d.restitution({}) is None                                     # impacts refused


@pytest.fixture
def ratchet():
    @register
    class TestRatchet(Switch):
        """Translational one-way coupling [driving, driven], declared in six lines."""
        type_name = "test_ratchet"
        terminals, domains, params = ("a", "b"), (TRANSLATIONAL, TRANSLATIONAL), ()
        level, rest = "", "free"
        states = (SwitchState("locked", AcrossLaw(level_scale=0.0), (Guard(flow=1.0),), ("free",), conducting=True),
                  SwitchState("free", Open(), (Guard(across=-1.0),), ("locked",)))
    yield TestRatchet
    del REGISTRY["test_ratchet"]


def test_a_switch_declared_in_a_test_runs_in_the_engine(ratchet):
    """A cart pushed through a ratchet by v = V sin(w t) against a damper c follows the input
    while the pawl pushes, m dv/dt + c v >= 0: until tan(w t1) = -m w / c. It then coasts,
    v1 exp(-c (t - t1) / m), until the input catches it again: closed forms for both instants."""
    V, w, m, c = 1.0, 2.0, 3.0, 0.5
    net = rn.Network("ratchet").add(
        VelocitySource("drive", ["in", "ground"], waveform=rn.Sine(amplitude=V, frequency=w / (2 * math.pi))),
        ratchet("pawl", ["in", "out"]), Mass("cart", ["out"], m=m), Damper("drag", ["out", "ground"], c=c))
    r = rn.simulate(net, t_end=4.0)
    t1 = (math.pi - math.atan(m * w / c)) / w
    v1 = V * math.sin(w * t1)
    events = [(e.t, e.state) for e in r.events]
    assert events[0][1] == "free" and events[0][0] == pytest.approx(t1, rel=1e-10)
    t = np.array([0.5 * t1, t1 + 0.1])
    v = r.series(["out"], times=t)["out"]
    assert v == pytest.approx([V * math.sin(w * t[0]), v1 * math.exp(-c * 0.1 / m)], rel=1e-10)
    from scipy.optimize import brentq
    t2 = brentq(lambda t: V * math.sin(w * t) - v1 * math.exp(-c * (t - t1) / m), 2 * math.pi / w, 2.5 * math.pi / w)
    assert events[1][1] == "locked" and events[1][0] == pytest.approx(t2, rel=1e-9)


def test_mode_text_parses_once_for_every_caller():
    assert parse_mode("rectifier.forward=on, d1=off,") == {"rectifier.forward": "on", "d1": "off"}
    assert parse_mode(None) == {} and parse_mode({"a": "on"}) == {"a": "on"}
    with pytest.raises(ParameterError, match="not NAME=STATE"):
        parse_mode("rectifier.forward")


@pytest.fixture
def zener():
    from regshock_net.core.elements import ELECTRICAL

    @register
    class TestZener(Switch):
        """Zener diode [anode, cathode]: forward drop v_f, reverse breakdown at v_z; a guard or
        law names the second level by param=."""
        type_name = "test_zener"
        terminals, domains = ("a", "b"), (ELECTRICAL, ELECTRICAL)
        params = (Param("v_f", "V", "nonnegative", 0), Param("v_z", "V"))
        level, rest = "v_f", "off"
        states = (SwitchState("on", AcrossLaw(), (Guard(flow=1.0),), ("off",), conducting=True),
                  SwitchState("off", Open(), (Guard(across=-1.0, level=1.0), Guard(across=1.0, level=1.0, param="v_z")),
                              ("on", "breakdown")),
                  SwitchState("breakdown", AcrossLaw(level_scale=-1.0, param="v_z"), (Guard(flow=-1.0),), ("off",)))
    yield TestZener
    del REGISTRY["test_zener"]


def test_a_zener_with_two_levels_clips_a_sine_at_both(zener):
    """A sine A sin(w t) through R onto a Zener: the diode conducts above v_f and breaks down
    below -v_z, so the events fall where A sin(w t) crosses v_f and -v_z, and the resistor
    dissipates the closed form of the clipped wave."""
    from scipy.integrate import quad
    from regshock_net.components import Resistor, VoltageSource
    A, f, R, v_f, v_z = 5.0, 50.0, 100.0, 0.7, 3.3
    w = 2 * math.pi * f
    net = rn.Network("zener").add(VoltageSource("mains", ["in", "ground"], waveform=rn.Sine(amplitude=A, frequency=f)),
                                  Resistor("r", ["in", "out"], R=R), zener("z", ["out", "ground"], v_f=v_f, v_z=v_z))
    r = rn.simulate(net, t_end=1 / f)
    on, off_, down = math.asin(v_f / A) / w, (math.pi - math.asin(v_f / A)) / w, (math.pi + math.asin(v_z / A)) / w
    assert [(round(e.t * w, 9), e.state) for e in r.events][:3] == [
        (round(on * w, 9), "on"), (round(off_ * w, 9), "off"), (round(down * w, 9), "breakdown")]
    clipped = lambda t: min(max(A * math.sin(w * t), -v_z), v_f)                     # noqa: E731
    up = (2 * math.pi - math.asin(v_z / A)) / w                                   # breakdown ends
    energy = quad(lambda t: (A * math.sin(w * t) - clipped(t)) ** 2 / R, 0, 1 / f, points=[on, off_, down, up],
                  limit=200, epsabs=0.0, epsrel=1e-13)[0]
    assert r.energy("r") == pytest.approx(energy, rel=1e-9)
    assert r.series(["out"], times=np.array([0.25 / f, 0.75 / f]))["out"] == pytest.approx([v_f, -v_z], rel=1e-12)
