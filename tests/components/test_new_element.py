"""docs/design.md's worked example: a new element of an existing kind is one declaration.
A conductance G beside a capacitor C charged to V0 decays as V0 exp(-G t / C), dissipating
C V0^2 / 2 (independent closed form)."""
from __future__ import annotations

import math

import numpy as np
import pytest

import regshock_net as rn
from regshock_net.components import Capacitor
from regshock_net.core.elements import ELECTRICAL, REGISTRY, Kind, Param, two_terminal


@pytest.fixture
def conductance():
    cls = two_terminal("test_conductance", ELECTRICAL, Kind.CONDUCTANCE, Param("G", "S"), None,
                       "Conductance [a, b]: i = G (v_a - v_b); G [S] > 0.", dissipative=True)
    yield cls
    del REGISTRY["test_conductance"]          # keep the library's table as shipped


def test_a_conductance_declared_in_one_line_discharges_a_capacitor(conductance):
    G, C, V0 = 2e-3, 1e-6, 5.0
    net = rn.Network("rc").add(Capacitor("c", ["p", "ground"], C=C), conductance("g", ["p", "ground"], G=G))
    net.set_initial("c", V0)
    tau = C / G
    r = rn.simulate(net, t_end=20 * tau)
    t = np.array([0.5 * tau, 2 * tau])
    assert r.series(["p"], times=t)["p"] == pytest.approx(V0 * np.exp(-t / tau), rel=1e-10)
    assert r.energy("g") == pytest.approx(0.5 * C * V0 ** 2 * (1 - math.exp(-40)), rel=1e-10)


def test_the_declared_element_reads_from_yaml(conductance):
    net = rn.loads_netlist("""
regshock: 1
name: rc
elements:
  - {name: c, type: capacitor, nodes: [p, ground], C: 1 uF}
  - {name: g, type: test_conductance, nodes: [p, ground], G: 2 mS}
initial: {c: 5}
""")
    r = rn.simulate(net, t_end=1e-3)
    assert r.series(["p"], times=np.array([5e-4]))["p"][0] == pytest.approx(5 * math.exp(-1), rel=1e-10)
