"""Network.set_parameter names a parameter the elements read (issue 23 item 5): a name no
element value or waveform reads is the typed error at the call (or, on a network that has no
elements yet, once the network is analysed)."""
from __future__ import annotations

import pytest
import sympy as sp

import regshock_net as rn
from regshock_net.components import Damper, Mass, VelocitySource
from regshock_net.core.errors import ParameterError

from helpers import MODELS


def test_an_unknown_parameter_is_the_typed_error_listing_the_known_ones():
    net = rn.load_netlist(MODELS / "mmr_rig_velocity.yaml").network
    assert net.parameter_symbols() == {sp.Symbol("c_e"), sp.Symbol("J_g")}
    net.set_parameter("c_e", 3.0)
    net.check_parameters()                                  # the netlist's own parameters are fine
    with pytest.raises(ParameterError, match=r"no parameter 'zz' in network 'mmr-rig-velocity'; parameters: "
                                             r"J_g, c_e"):
        net.set_parameter("zz", 3)                          # at the call, not at simulate
    assert sp.Symbol("zz") not in net.parameters
    rn.simulate(net, 0.1)                                   # the refused name left nothing behind


def test_a_builder_may_bind_first_unchecked():
    net = rn.Network("ladder").add(Mass("mass", ["x"], m=2.0))
    with pytest.raises(ParameterError, match="no parameter 'c'"):
        net.set_parameter("c", 3.0)
    net.set_parameter("c", 3.0, checked=False)
    net.add(Damper("d", ["x", "ground"], c=sp.Symbol("c")),
            VelocitySource("drive", ["x", "ground"], waveform=rn.Sine(amplitude=1.0, frequency=1.0)))
    assert rn.simulate(net, 0.5).mean_power("d") > 0


def test_on_an_empty_network_the_check_waits_for_the_analysis():
    net = rn.Network("empty")
    net.set_parameter("zz", 1.0)
    net.add(Mass("mass", ["x"], m=2.0), Damper("d", ["x", "ground"], c=1.0),
            VelocitySource("drive", ["x", "ground"], waveform=rn.Sine(amplitude=1.0, frequency=1.0)))
    with pytest.raises(ParameterError, match="no parameter 'zz' in network 'empty'"):
        rn.simulate(net, 0.1)


def test_a_parameter_may_be_bound_before_the_element_that_reads_it():
    net = rn.Network("bound first", parameters={"m": 2.0})
    net.set_parameter("c", 3.0)
    net.add(Mass("mass", ["x"], m=sp.Symbol("m")), Damper("d", ["x", "ground"], c=sp.Symbol("c")),
            VelocitySource("drive", ["x", "ground"], waveform=rn.Sine(amplitude=1.0, frequency=1.0)))
    net.check_parameters()
    assert rn.simulate(net, 0.5).mean_power("d") > 0
