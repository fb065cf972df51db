"""The structure stage (symbolic/structure.py): one flattening and validation that the time
domain (Model) and the Laplace domain (FrequencyAnalysis) share."""
from __future__ import annotations

import pytest
import sympy as sp

import regshock_net as rn
from regshock_net.components import Damper, Mass, Mmr, RotationalDamper, Inertia, AngularVelocitySource, Spring
from regshock_net.core.errors import ParameterError
from regshock_net.sim.model import Model
from regshock_net.symbolic.structure import Structure


def _rig(J_in=0.0):
    net = rn.Network("rig", parameters={"c_e": 2.0})
    net.add(AngularVelocitySource("shaft", ["w_in", "ground"], waveform=rn.Cosine(amplitude=1.0, frequency=1.0)),
            Mmr("rectifier", ["w_in", "ground", "w_g", "ground"], J_in=J_in),
            Inertia("generator", ["w_g"], J=1.21), RotationalDamper("load", ["w_g", "ground"], c=sp.Symbol("c_e")))
    return net


def test_flattened_once_with_values_nodes_switches_and_modes():
    st = Structure(_rig(), _rig().environment())
    assert [e.name for e in st.switches] == ["rectifier.forward", "rectifier.backward"]
    assert sorted(st.nodes) == ["rectifier.f", "rectifier.rv", "w_g", "w_in"] and st.node_index["w_in"] == 0
    assert st.macro_members["rectifier"] == ["rectifier.direct", "rectifier.forward", "rectifier.reverser",
                                             "rectifier.backward"]
    assert st.mode_key({"rectifier.backward": "off"}) == (("rectifier.backward", "off"), ("rectifier.forward", "on"))
    with pytest.raises(ParameterError, match="no switch 'nope'"):
        st.mode_key({"nope": "on"})
    br, cp = st.branches(st.mode_key({"rectifier.forward": "off", "rectifier.backward": "off"}))
    assert "rectifier.forward" not in {b.name for b in br} and len(cp) == 2


def test_a_symbolic_value_leaves_values_unbound_and_the_model_says_why():
    net = rn.Network("free").add(Mass("m", ["x"], m=sp.Symbol("m_s")), Spring("k", ["x", "ground"], k=1.0))
    st = Structure(net, {})
    assert st.values is None and isinstance(st.value_error, ParameterError)
    with pytest.raises(ParameterError, match="m_s"):
        Model(net)
    assert "m_s" in str(rn.mobility(net, "x,ground").expression)        # the Laplace domain needs none


def test_a_frequency_analysis_of_a_model_shares_its_structure():
    model = Model(_rig())
    fa = rn.FrequencyAnalysis(model)
    assert fa.structure is model.structure
    assert rn.FrequencyAnalysis(model, overrides={"c_e": 3.0}).structure is not model.structure
    assert fa.mobility("w_g,ground").expression == rn.FrequencyAnalysis(_rig()).mobility("w_g,ground").expression


def test_the_topology_key_is_shared_by_a_sweep_over_values():
    net = _rig()
    a, b = Model(net), Model(net, {"c_e": 7.0})
    assert a.topology == b.topology and a.topology in net.cache.topology_passed
