"""Network.set_parameter names a parameter the elements read (issue 23 item 5)."""
from __future__ import annotations

import pytest
import sympy as sp

import regshock_net as rn
from regshock_net.core.errors import ParameterError

from helpers import MODELS


def test_an_unknown_parameter_is_the_typed_error_listing_the_known_ones():
    net = rn.load_netlist(MODELS / "mmr_rig_velocity.yaml").network
    assert net.parameter_symbols() == {sp.Symbol("c_e"), sp.Symbol("J_g")}
    net.set_parameter("c_e", 3.0)
    assert net.parameters[sp.Symbol("c_e")] == 3.0
    with pytest.raises(ParameterError, match=r"no parameter 'zz' in network 'mmr-rig-velocity'; parameters: "
                                             r"J_g, W, c_e, f"):
        net.set_parameter("zz", 3)
    assert sp.Symbol("zz") not in net.parameters


def test_before_any_element_every_name_is_taken():
    net = rn.Network("empty", parameters={"k": 1.0})          # bound first, used by elements added later
    net.set_parameter("m", 2.0)
    assert set(map(str, net.parameters)) == {"k", "m"}
