"""Network.set_parameter names a parameter the elements read (issue 23 item 5): a name no
element value or waveform reads is the typed error once the network is analysed."""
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
    net.set_parameter("zz", 3)
    with pytest.raises(ParameterError, match=r"no parameter 'zz' in network 'mmr-rig-velocity'; parameters: "
                                             r"J_g, c_e"):
        rn.simulate(net, 0.1)


def test_a_parameter_may_be_bound_before_the_element_that_reads_it():
    net = rn.Network("bound first", parameters={"m": 2.0})
    net.set_parameter("c", 3.0)
    net.add(Mass("mass", ["x"], m=sp.Symbol("m")), Damper("d", ["x", "ground"], c=sp.Symbol("c")),
            VelocitySource("drive", ["x", "ground"], waveform=rn.Sine(amplitude=1.0, frequency=1.0)))
    net.check_parameters()
    assert rn.simulate(net, 0.5).mean_power("d") > 0
