"""Random networks of masses, springs, dampers and rigid stops / backlash (hypothesis): the
engine never refuses them, and every run balances its energy, impacts included."""
from __future__ import annotations

import math

from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import regshock_net as rn
from regshock_net.components import Backlash, Damper, EndStop, ForceSource, Mass, Spring


@st.composite
def rattling_chains(draw):
    """A chain ground - m1 - m2 (- m3) of springs with dampers, a sine force on the last mass,
    and one to three rigid contacts between neighbours (or to ground) with random gaps and e."""
    n = draw(st.integers(1, 3))
    net = rn.Network()
    nodes = ["ground"] + [f"x{i}" for i in range(1, n + 1)]
    for i in range(1, n + 1):
        net.add(Mass(f"m{i}", [nodes[i]], m=draw(st.floats(0.1, 10.0))),
                Spring(f"k{i}", [nodes[i], nodes[i - 1]], k=draw(st.floats(10.0, 1e4))))
        if draw(st.booleans()):
            net.add(Damper(f"c{i}", [nodes[i], nodes[i - 1]], c=draw(st.floats(0.01, 20.0))))
    amplitude = draw(st.floats(1.0, 200.0))
    net.add(ForceSource("f", [nodes[n], "ground"], waveform=rn.Sine(amplitude, draw(st.floats(0.2, 5.0)))))
    for j in range(draw(st.integers(1, 3))):
        i = draw(st.integers(1, n))
        a, b = (nodes[i], nodes[i - 1]) if draw(st.booleans()) else (nodes[i - 1], nodes[i])
        e = draw(st.sampled_from([0.0, 0.3, 0.5, 0.8, 1.0]))
        size = draw(st.floats(1e-4, 0.2))
        if draw(st.booleans()):
            net.add(EndStop(f"s{j}", [a, b], gap=size, restitution=e))
        else:
            net.add(Backlash(f"s{j}", [a, b], play=size, restitution=e))
    return net


@settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.too_slow], derandomize=True)
@given(rattling_chains())
def test_random_rigid_contact_networks_are_never_refused(net):
    r = rn.simulate(net, t_end=2.0)
    assert math.isfinite(r.energy_balance_residual) and r.energy_balance_residual < 1e-8
