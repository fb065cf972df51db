"""sim/interaction.py: which switches interact. An across source (the ground class) and a
transformer whose other side is pinned pass no change on, so half-wave branches on one ideal
source are independent clusters; switches joined by a resistor or store share a cluster; a
store across the source is pinned (no cluster)."""
from __future__ import annotations

from regshock_net.core.elements import Branch, Coupling, Kind, Signal
from regshock_net.sim.interaction import Clusters, switch_clusters

A, F, G = Kind.ACROSS_STORE, Kind.FLOW_STORE, Kind.CONDUCTANCE


def br(name, a, b, kind, element=None):
    signal = Signal(name) if kind in (Kind.ACROSS_SOURCE, Kind.FLOW_SOURCE) else None
    return Branch(name, element or name, a, b, kind, coef=1.0, signal=signal)


def test_half_wave_branches_on_one_source_are_independent():
    branches = [br("src", "s", "ground", Kind.ACROSS_SOURCE), br("c0", "s", "ground", A),
                br("d1", "s", "n1", G), br("r1", "n1", "ground", G),
                br("d2", "s", "n2", G), br("c2", "n2", "ground", A),
                br("d3", "n1", "n3", G), br("l3", "n3", "ground", F)]    # d3 hangs on d1's resistor
    cl = switch_clusters(branches, [], ["d1", "d2", "d3"])
    assert isinstance(cl, Clusters)
    assert cl.of_switch["d1"] == cl.of_switch["d3"] != cl.of_switch["d2"]
    assert cl.members(["d3", "d2", "d1"]) == {cl.of_switch["d1"]: ["d3", "d1"], cl.of_switch["d2"]: ["d2"]}
    assert cl.of_store == {"c0": None, "c2": cl.of_switch["d2"], "l3": cl.of_switch["d1"]}


def test_a_flow_source_and_a_pinned_transformer_pass_no_change_on():
    # two switches fed by one flow source share nothing but the source: still two clusters
    flow = [br("i", "a", "ground", Kind.FLOW_SOURCE), br("ra", "a", "ground", G),
            br("s1", "p", "q", G), br("cq", "q", "ground", A), br("s2", "p2", "q2", G), br("cq2", "q2", "ground", A),
            br("ip", "p", "ground", Kind.FLOW_SOURCE), br("ip2", "p2", "ground", Kind.FLOW_SOURCE)]
    cl = switch_clusters(flow, [], ["s1", "s2"])
    assert cl.of_switch["s1"] != cl.of_switch["s2"]
    # a gear whose input is held by a velocity source pins its output: the switches behind it are apart
    gear = [br("v", "w", "ground", Kind.ACROSS_SOURCE), Branch("g.port1", "g", "w", "ground", None),
            Branch("g.port2", "g", "o", "ground", None),
            br("s1", "o", "x1", G), br("j1", "x1", "ground", A), br("s2", "o", "x2", G), br("j2", "x2", "ground", A)]
    coupling = [Coupling("g.port1", "g.port2", 3.0)]
    cl = switch_clusters(gear, coupling, ["s1", "s2"])
    assert cl.of_switch["s1"] != cl.of_switch["s2"]
    # without the source the gear's output floats with the switches' loads: one cluster
    free = [b for b in gear if b.name != "v"] + [br("jw", "w", "ground", A)]
    cl = switch_clusters(free, coupling, ["s1", "s2"])
    assert cl.of_switch["s1"] == cl.of_switch["s2"]
