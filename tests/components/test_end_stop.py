"""The elastic end stop, a switch written from the protocol (components/contacts.py), against
closed forms: a mass coasting into a stop of gap g and stiffness k touches at t1 = g / v0, stays
in contact for half a period pi sqrt(m / k) and leaves at -v0, having lost nothing; between a
bump and a rebound stop it rattles with period 2 (g_1 + g_2) / v0 + 2 pi sqrt(m / k)."""
from __future__ import annotations

import math

import numpy as np
import pytest

import regshock_net as rn
from regshock_net.components import (AngularVelocitySource, EndStop, Mass, RotationalDamper, RotationalEndStop,
                                     TorsionalSpring)
from regshock_net.components.contacts import ElasticStop
from regshock_net.core.errors import ParameterError


def _coasting(m=2.0, k=800.0, gap=0.05, v0=0.5, t_end=0.5):
    net = rn.Network("stop")
    net.add(Mass("body", ["x"], m=m), EndStop("stop", ["x", "ground"], gap=gap, k=k))
    net.set_initial("body", v0)
    return rn.simulate(net, t_end=t_end)


@pytest.mark.parametrize("m, k, gap, v0", [(2.0, 800.0, 0.05, 0.5), (1e-3, 1e7, 1e-6, 3.0), (500.0, 2e5, 0.0, 0.2)])
def test_a_coasting_mass_bounces_off_the_stop_as_the_closed_form_says(m, k, gap, v0):
    w = math.sqrt(k / m)
    t1, t2 = gap / v0, gap / v0 + math.pi / w
    r = _coasting(m, k, gap, v0, t_end=t2 + 0.5 * t2 + 1e-3)
    events = [(e.t, e.element, e.state) for e in r.events]
    if gap > 0:
        assert events[0][1:] == ("stop", "closed") and events[0][0] == pytest.approx(t1, rel=1e-10)
    assert events[-1][1:] == ("stop", "open") and events[-1][0] == pytest.approx(t2, rel=1e-10)
    t = np.array([0.5 * t1, t1 + 0.3 * math.pi / w, t2 + 0.4 * t2])
    s = r.series(["x", "x.x", "stop.flow"], times=t)
    expected_x = [v0 * t[0], gap + v0 / w * math.sin(w * (t[1] - t1)), gap - v0 * (t[2] - t2)]
    assert s["x.x"] == pytest.approx(expected_x, rel=1e-9, abs=1e-12 * gap + 1e-15)
    assert s["x"][[0, 2]] == pytest.approx([v0, -v0], rel=1e-9)
    assert s["stop.flow"][1] == pytest.approx(k * v0 / w * math.sin(w * (t[1] - t1)), rel=1e-9)
    assert s["stop.flow"][[0, 2]] == pytest.approx([0.0, 0.0], abs=1e-12)
    assert r.energy_balance_residual < 1e-9


def test_between_a_bump_and_a_rebound_stop_the_mass_rattles_with_the_closed_form_period():
    m, k, g1, g2, v0 = 1.0, 1e4, 0.02, 0.03, 0.4
    net = rn.Network("rattle")
    net.add(Mass("body", ["x"], m=m), EndStop("bump", ["x", "ground"], gap=g1, k=k),
            EndStop("rebound", ["ground", "x"], gap=g2, k=k))
    net.set_initial("body", v0)
    period = 2 * (g1 + g2) / v0 + 2 * math.pi * math.sqrt(m / k)
    r = rn.simulate(net, t_end=3.2 * period)
    closes = [e.t for e in r.events if e.element == "bump" and e.state == "closed"]
    assert np.diff(closes) == pytest.approx([period] * (len(closes) - 1), rel=1e-9)
    assert len(closes) == 4
    assert r.energy_balance_residual < 1e-9


def test_a_rotational_stop_holds_a_driven_shaft_against_its_spring():
    """A velocity source winds a torsional spring onto an inertia-free node held by a stop:
    once the stop closes the node's angle stays at the gap while its spring force grows."""
    k_s, k_stop, gap, W = 10.0, 1e6, 0.1, 1.0
    net = rn.Network("rot")
    net.add(AngularVelocitySource("drive", ["w", "ground"], waveform=rn.Constant(level=W)),
            TorsionalSpring("shaft", ["w", "n"], k=k_s), RotationalDamper("bearing", ["n", "ground"], c=1e-3),
            RotationalEndStop("stop", ["n", "ground"], gap=gap, k=k_stop))
    r = rn.simulate(net, t_end=1.0)
    closes = [e.t for e in r.events if e.state == "closed"]
    assert len(closes) == 1
    s = r.series(["n.x", "stop.flow", "shaft.flow"], times=np.array([1.0]))
    assert s["stop.flow"][0] == pytest.approx(s["shaft.flow"][0], rel=1e-3)
    assert s["n.x"][0] == pytest.approx(gap + s["stop.flow"][0] / k_stop, rel=1e-6)


def test_both_stops_are_one_declaration():
    elastic = [type(cls("s", ["a", "b"], gap=0.0, k=1.0)) for cls in (EndStop, RotationalEndStop)]
    assert all(issubclass(v, ElasticStop) for v in elastic)
    assert elastic[0].states is elastic[1].states and elastic[0]("s", ["a", "b"], gap=0.0, k=1.0).rest_state() == "open"


def test_a_negative_gap_is_refused_by_name():
    with pytest.raises(ParameterError, match="gap"):
        rn.simulate(rn.Network("bad").add(Mass("body", ["x"], m=1.0),
                                          EndStop("stop", ["x", "ground"], gap=-0.1, k=1.0)), t_end=1.0)


def test_the_stop_reads_from_yaml_with_units():
    net = rn.loads_netlist("""
regshock: 1
name: stop
elements:
  - {name: body, type: mass, nodes: [x], m: 2 kg}
  - {name: stop, type: end_stop, nodes: [x, ground], gap: 5 cm, k: 800 N/m}
initial: {body: 0.5}
""")
    r = rn.simulate(net, t_end=0.3)
    assert [e.state for e in r.events] == ["closed", "open"]
    assert r.events[0].t == pytest.approx(0.1, rel=1e-10)
